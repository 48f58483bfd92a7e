"""Rigid transform kernels: a pose is a unit quaternion ``(w, x, y, z)`` and a translation
``(tx, ty, tz)``, acting on column vectors as ``p' = R p + t``.

Every rotation formula here is one of the rotation kernels (:mod:`.quaternion`,
:mod:`.matrix`, :mod:`.rotvec`, :mod:`.interpolation`) and every Jacobian one of
:mod:`.calculus`; this module only puts rotations and translations together:

* composition ``(q1, t1)(q2, t2) = (q1 q2, R1 t2 + t1)``, inverse ``(q*, -R^T t)``;
* the homogeneous matrix ``[[R, t], [0, 0, 0, 1]]``, row-major as 16 floats;
* the se(3) exponential, ``(phi, rho) -> (Exp(phi), J_l(phi) rho)``, and its principal
  logarithm ``rho = J_l(phi)^-1 t`` (Sola, Deray & Atchuthan, "A micro Lie theory for
  state estimation in robotics", arXiv:1812.01537, eqs. 172-173; scipy's order, rotation
  vector first). ``J_l`` and ``J_l^-1`` are :func:`.calculus.left_jacobian` and
  :func:`.calculus.left_jacobian_inv`: closed forms in the half angle, exact at
  ``theta = pi``, with Taylor series below ``theta = 0.5`` where the closed forms would
  cancel (the threshold's derivation is beside :data:`.calculus.THETA_SERIES`);
* unit dual quaternions ``r + e d`` with ``r = q`` and ``d = (0, t) q / 2`` (Kavan et al.,
  "Dual quaternions for rigid transformation blending", tech. report TCD-CS-2006-46,
  Trinity College Dublin, 2006), so
  ``t = 2 vec(d r*)``;
* point-set registration (Kabsch, Umeyama): the rotation of the centred sets by
  Davenport's q-method, as :func:`.geometry.align_rows` finds it for vectors;
* the translation of the pose spline: the cubic spline of the rotation spline's
  construction with the identity for its Jacobian (:func:`cubic_rates`);
* the screw path ``a (a^-1 b)^s``: the rotation by :func:`.interpolation.slerp` (the
  same bits as the rotation slerp), the translation along the constant twist of
  ``a^-1 b``. This is ScLERP, the dual quaternion power ``q0 (q0* q1)^s`` of Kavan et al.,
  computed through the twist instead of the screw parameters.

Scalar functions whose input can be invalid take that input first and return a status
last, so the functional layer's error names the right array.
"""

from __future__ import annotations

import math

from . import kernel, rows, scalar
from .calculus import left_jacobian, left_jacobian_inv
from .geometry import _residual_sum, _row_sums, davenport_top
from .interpolation import SHORT, locate, slerp
from .matrix import matrix_from_quat, quat_from_matrix
from .quaternion import geodesic, multiply, norm3, norm4, normalize, rotate, unit_fast
from .rotvec import quat_from_rotvec, rotvec_from_quat
from .status import LAST_ROW, NONFINITE, OK

DECOUPLED, SCREW = 0, 1
"""Paths of :func:`pose_slerp`: slerp and a straight line, or the screw."""

APPLY, ROTATE, APPLY_INVERSE, ROTATE_INVERSE = 0, 1, 2, 3
"""Modes of :func:`pose_apply`: ``R p + t``, ``R p``, ``R^T (p - t)``, ``R^T p``."""

# A product of two stored unit quaternions has |q|^2 within a few eps of 1; a long chain
# of products drifts (|p q| = |p| |q|, so the errors multiply). Past this bound (16 eps)
# the product is renormalised, so compositions never drift, while products of fresh
# quaternions are left as they are (then the rotation of a composition is exactly the
# product of the rotations, as Rotation composes them).
_DRIFT = 16.0 * 2.220446049250313e-16


@scalar(inline=True)
def _matvec(m, x, y, z):
    """``M v`` for a row-major 3x3 ``m`` (9 floats)."""
    return (
        m[0] * x + m[1] * y + m[2] * z,
        m[3] * x + m[4] * y + m[5] * z,
        m[6] * x + m[7] * y + m[8] * z,
    )


@scalar(inline=True)
def _undrifted(w, x, y, z):
    """``q`` unchanged, or normalised if its squared norm is more than :data:`_DRIFT` from 1."""
    n2 = w * w + x * x + y * y + z * z
    if abs(n2 - 1.0) <= _DRIFT:
        return w, x, y, z
    a, b, c, d, _ = unit_fast(w, x, y, z)
    return a, b, c, d


# -- matrices ----------------------------------------------------------------------------


@scalar
def pose_from_matrix(
    m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23, m30, m31, m32, m33
):  # fmt: skip
    """Quaternion, translation, the rotation block's orthonormality residual and a status
    of a 4x4 homogeneous matrix: NONFINITE, LAST_ROW (not exactly ``[0, 0, 0, 1]``) or a
    status of :func:`.matrix.quat_from_matrix` (REFLECTION, SINGULAR)."""
    if not (
        math.isfinite(m03) and math.isfinite(m13) and math.isfinite(m23)
        and math.isfinite(m30) and math.isfinite(m31) and math.isfinite(m32) and math.isfinite(m33)
    ):  # fmt: skip
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, math.inf, NONFINITE
    if not (m30 == 0.0 and m31 == 0.0 and m32 == 0.0 and m33 == 1.0):
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, math.inf, LAST_ROW
    w, x, y, z, res, status = quat_from_matrix(m00, m01, m02, m10, m11, m12, m20, m21, m22)
    return w, x, y, z, m03, m13, m23, res, status


@scalar
def matrix_from_pose(w, x, y, z, tx, ty, tz):
    """``[[R, t], [0, 0, 0, 1]]`` row-major, ``R`` by :func:`.matrix.matrix_from_quat`."""
    a, b, c, d, e, f, g, h, k = matrix_from_quat(w, x, y, z)
    return a, b, c, tx, d, e, f, ty, g, h, k, tz, 0.0, 0.0, 0.0, 1.0


# -- the group -----------------------------------------------------------------------------


@scalar
def pose_multiply(aw, ax, ay, az, atx, aty, atz, bw, bx, by, bz, btx, bty, btz):
    """``a b``: ``b`` applied first, ``(qa qb, Ra tb + ta)``."""
    w, x, y, z = multiply(aw, ax, ay, az, bw, bx, by, bz)
    w, x, y, z = _undrifted(w, x, y, z)
    px, py, pz = rotate(aw, ax, ay, az, btx, bty, btz)
    return w, x, y, z, px + atx, py + aty, pz + atz


@scalar
def pose_inverse(w, x, y, z, tx, ty, tz):
    """``(q*, -R^T t)``."""
    px, py, pz = rotate(w, -x, -y, -z, tx, ty, tz)
    return w, -x, -y, -z, -px, -py, -pz


@scalar
def pose_apply(px, py, pz, w, x, y, z, tx, ty, tz, mode):
    """A point or vector moved by the pose (``mode``: :data:`APPLY` and its relatives),
    and a status (NONFINITE for a NaN or infinite ``p``)."""
    if not (math.isfinite(px) and math.isfinite(py) and math.isfinite(pz)):
        return 0.0, 0.0, 0.0, NONFINITE
    if mode == APPLY:
        a, b, c = rotate(w, x, y, z, px, py, pz)
        return a + tx, b + ty, c + tz, OK
    if mode == ROTATE:
        a, b, c = rotate(w, x, y, z, px, py, pz)
        return a, b, c, OK
    if mode == APPLY_INVERSE:
        px, py, pz = px - tx, py - ty, pz - tz
    a, b, c = rotate(w, -x, -y, -z, px, py, pz)
    return a, b, c, OK


@scalar
def pose_from_translation(tx, ty, tz, w, x, y, z):
    """A translation checked to be finite, and a status; the rotation passes through."""
    if not (math.isfinite(tx) and math.isfinite(ty) and math.isfinite(tz)):
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, NONFINITE
    return w, x, y, z, tx, ty, tz, OK


# -- exponential coordinates ---------------------------------------------------------------


@scalar
def pose_from_exp_coords(px, py, pz, rx, ry, rz):
    """``Exp`` of the twist ``(phi, rho)``: ``(Exp(phi), J_l(phi) rho)`` and a status."""
    if not (math.isfinite(rx) and math.isfinite(ry) and math.isfinite(rz)):
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, NONFINITE
    w, x, y, z, status = quat_from_rotvec(px, py, pz)
    if status != OK:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, status
    tx, ty, tz = _matvec(left_jacobian(px, py, pz), rx, ry, rz)
    return w, x, y, z, tx, ty, tz, OK


@scalar
def exp_coords_from_pose(w, x, y, z, tx, ty, tz):
    """The principal ``Log``: ``phi`` (angle in [0, pi]) and ``rho = J_l(phi)^-1 t``."""
    px, py, pz = rotvec_from_quat(w, x, y, z)
    rx, ry, rz = _matvec(left_jacobian_inv(px, py, pz), tx, ty, tz)
    return px, py, pz, rx, ry, rz


# -- dual quaternions ------------------------------------------------------------------------


@scalar
def dual_quat_from_pose(w, x, y, z, tx, ty, tz, scalar_first):
    """``(r, d)`` with ``r = q`` and ``d = (0, t) q / 2``, both halves ``(w, x, y, z)``
    if ``scalar_first`` else ``(x, y, z, w)``."""
    dw, dx, dy, dz = multiply(0.0, tx, ty, tz, w, x, y, z)
    dw, dx, dy, dz = 0.5 * dw, 0.5 * dx, 0.5 * dy, 0.5 * dz
    if scalar_first:
        return w, x, y, z, dw, dx, dy, dz
    return x, y, z, w, dx, dy, dz, dw


@scalar(inline=True)
def _dual_parts(a0, a1, a2, a3, b0, b1, b2, b3, scalar_first):
    """A dual quaternion's halves as ``(w, x, y, z)``, and a status: NONFINITE, or ZERO
    (from :func:`.quaternion.normalize`) for a zero real part. The real part comes back
    normalised, with its norm; the dual part divided by that norm."""
    r0, r1, r2, r3, d0, d1, d2, d3 = a0, a1, a2, a3, b0, b1, b2, b3
    if not scalar_first:
        r0, r1, r2, r3, d0, d1, d2, d3 = a3, a0, a1, a2, b3, b0, b1, b2
    if not (math.isfinite(d0) and math.isfinite(d1) and math.isfinite(d2) and math.isfinite(d3)):
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, NONFINITE
    w, x, y, z, status = normalize(r0, r1, r2, r3)
    if status != OK:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, status
    n = norm4(r0, r1, r2, r3)
    return w, x, y, z, d0 / n, d1 / n, d2 / n, d3 / n, n, OK


@scalar
def pose_from_dual_quat(a0, a1, a2, a3, b0, b1, b2, b3, scalar_first):
    """Quaternion, translation ``2 vec(d r*) / |r|^2``, how far the input is from a unit
    dual quaternion (``|r| - 1``, and ``<r, d> / (|r| |d|)``, 0 for ``d = 0``) and a status.

    Taking the vector part drops the component of ``d`` along ``r`` (``<r, d> r r*`` is
    real), so the pose is the one of the nearest unit dual quaternion
    (:func:`normalize_dual_quat`).
    """
    w, x, y, z, dw, dx, dy, dz, n, status = _dual_parts(a0, a1, a2, a3, b0, b1, b2, b3, scalar_first)
    if status != OK:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, status
    _, tx, ty, tz = multiply(dw, dx, dy, dz, w, -x, -y, -z)
    size = norm4(dw, dx, dy, dz)
    cosine = (w * dw + x * dx + y * dy + z * dz) / size if size > 0.0 else 0.0
    return w, x, y, z, 2.0 * tx, 2.0 * ty, 2.0 * tz, n - 1.0, cosine, OK


@scalar
def normalize_dual_quat(a0, a1, a2, a3, b0, b1, b2, b3, scalar_first):
    """The unit dual quaternion nearest to ``r + e d``: ``r / |r|`` and
    ``d / |r| - <r, d> r / |r|^3`` (the dual part made orthogonal to the real part), in
    the input's layout; and a status."""
    w, x, y, z, dw, dx, dy, dz, n, status = _dual_parts(a0, a1, a2, a3, b0, b1, b2, b3, scalar_first)
    if status != OK:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, status
    k = w * dw + x * dx + y * dy + z * dz
    dw, dx, dy, dz = dw - k * w, dx - k * x, dy - k * y, dz - k * z
    if scalar_first:
        return w, x, y, z, dw, dx, dy, dz, OK
    return x, y, z, w, dx, dy, dz, dw, OK


# -- interpolation -----------------------------------------------------------------------------


@scalar
def pose_slerp(aw, ax, ay, az, atx, aty, atz, bw, bx, by, bz, btx, bty, btz, s, path):
    """The pose a fraction ``s`` of the way from ``a`` to ``b``.

    The rotation is :func:`.interpolation.slerp` on the short arc. The translation goes
    along a straight line (``DECOUPLED``: exact at both ends, ``ta + s (tb - ta)`` for
    ``s <= 1/2`` and ``tb - (1 - s) (tb - ta)`` beyond), or along the screw of
    ``a^-1 b`` (``SCREW``): ``ta + Ra J_l(s phi) s rho`` with ``(phi, rho)`` the principal
    twist of ``a^-1 b``, whose rotation vector is on the same side of a half turn as
    slerp's arc (both negate ``qa* qb`` when its ``w``, the dot product ``qa . qb``, is
    negative).
    """
    w, x, y, z = slerp(aw, ax, ay, az, bw, bx, by, bz, s, SHORT)
    dx, dy, dz = btx - atx, bty - aty, btz - atz
    if path == DECOUPLED:
        if s <= 0.5:
            return w, x, y, z, atx + s * dx, aty + s * dy, atz + s * dz
        u = 1.0 - s
        return w, x, y, z, btx - u * dx, bty - u * dy, btz - u * dz
    rw, rx, ry, rz = multiply(aw, -ax, -ay, -az, bw, bx, by, bz)
    vx, vy, vz = rotate(aw, -ax, -ay, -az, dx, dy, dz)
    px, py, pz, hx, hy, hz = exp_coords_from_pose(rw, rx, ry, rz, vx, vy, vz)
    ux, uy, uz = _matvec(left_jacobian(s * px, s * py, s * pz), s * hx, s * hy, s * hz)
    ux, uy, uz = rotate(aw, ax, ay, az, ux, uy, uz)
    return w, x, y, z, atx + ux, aty + uy, atz + uz


@scalar
def pose_power(w, x, y, z, tx, ty, tz, s):
    """``T^s = Exp(s Log T)``: the screw from the identity, :func:`pose_slerp`."""
    return pose_slerp(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, w, x, y, z, tx, ty, tz, s, SCREW)


# -- distances -------------------------------------------------------------------------------


@scalar
def pose_distance(aw, ax, ay, az, atx, aty, atz, bw, bx, by, bz, btx, bty, btz, length_scale):
    """``(angle, |tb - ta|, hypot(|tb - ta|, length_scale * angle))``: the rotation angle of
    ``qa* qb`` in [0, pi] (:func:`geodesic`, as ``Rotation.angle_to``), the translation
    distance (the norm of the translation of ``a^-1 b`` too), and the two combined with a
    length per radian."""
    a = geodesic(aw, ax, ay, az, bw, bx, by, bz)
    d = norm3(btx - atx, bty - aty, btz - atz)
    return a, d, norm3(d, length_scale * a, 0.0)


# -- point-set registration --------------------------------------------------------------------


@kernel
def align_points_rows(a, b, w, n, with_scale, ac, bc, q, t, s, rms, gap, spread):
    """``min sum_i w_i |a_i - (s R b_i + t)|^2`` over rigid motions (``s = 1``) or, with
    ``with_scale``, similarities, for ``P`` problems of ``n`` point pairs.

    ``a, b, ac, bc`` are ``(P n, 3)`` (``ac, bc`` scratch for the centred points), ``w``
    ``(P n,)`` finite and nonnegative with a positive sum per problem (validated by the
    caller). Fills ``q (P, 4)`` (``w >= 0``), ``t (P, 3)``, ``s (P,)``, the weighted RMS
    residual ``rms (P,)``, the top eigenvalue gap of Davenport's matrix ``gap (P,)`` (0 when
    the rotation is not unique, collinear or coincident points) and ``spread (P, 3)``: the
    weighted mean squared distances of ``a`` and ``b`` to their centroids and
    ``sqrt(sum w |a_c|^2 sum w |b_c|^2)``, the scale ``gap`` is measured against.

    The centroids are removed first (Arun, Huang & Blostein, "Least-squares fitting of two
    3-D point sets", IEEE TPAMI 9(5), 1987): the rotation is then Wahba's problem for the
    centred points (here by Davenport's q-method, which returns a proper rotation; Kabsch's
    SVD needs its determinant correction for that), ``s = lambda_max / sum w |b_c|^2``
    (Umeyama, "Least-squares estimation of transformation parameters between two point
    patterns", IEEE TPAMI 13(4), 1991, eq. 42, the trace of ``D S`` being lambda_max) and
    ``t = mean(a) - s R mean(b)``. Centroids are summed relative to the first point, so
    sets far from the origin keep the digits of their spread; the residual is summed
    directly over the centred points.
    """
    for p in range(q.shape[0]):
        start = p * n
        end = start + n
        a0x, a0y, a0z = a[start, 0], a[start, 1], a[start, 2]
        b0x, b0y, b0z = b[start, 0], b[start, 1], b[start, 2]
        total, sax, say, saz, sbx, sby, sbz = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        for i in range(start, end):
            wi = w[i]
            total += wi
            sax += wi * (a[i, 0] - a0x)
            say += wi * (a[i, 1] - a0y)
            saz += wi * (a[i, 2] - a0z)
            sbx += wi * (b[i, 0] - b0x)
            sby += wi * (b[i, 1] - b0y)
            sbz += wi * (b[i, 2] - b0z)
        cax, cay, caz = a0x + sax / total, a0y + say / total, a0z + saz / total
        cbx, cby, cbz = b0x + sbx / total, b0y + sby / total, b0z + sbz / total
        for i in range(start, end):
            ac[i, 0], ac[i, 1], ac[i, 2] = a[i, 0] - cax, a[i, 1] - cay, a[i, 2] - caz
            bc[i, 0], bc[i, 1], bc[i, 2] = b[i, 0] - cbx, b[i, 1] - cby, b[i, 2] - cbz
        sums = _row_sums(ac, bc, w, start, end, False)
        saa, sbb = sums[2], sums[3]
        lmax, l2, q0, q1, q2, q3 = davenport_top(
            sums[4], sums[5], sums[6], sums[7], sums[8], sums[9], sums[10], sums[11], sums[12]
        )
        if q0 < 0.0:
            q0, q1, q2, q3 = -q0, -q1, -q2, -q3
        k = lmax / sbb if with_scale and sbb > 0.0 else 1.0
        m = matrix_from_quat(q0, q1, q2, q3)
        ms = (k * m[0], k * m[1], k * m[2], k * m[3], k * m[4], k * m[5], k * m[6], k * m[7], k * m[8])
        q[p, 0], q[p, 1], q[p, 2], q[p, 3] = q0, q1, q2, q3
        rx, ry, rz = _matvec(ms, cbx, cby, cbz)
        t[p, 0], t[p, 1], t[p, 2] = cax - rx, cay - ry, caz - rz
        s[p] = k
        rms[p] = math.sqrt(_residual_sum(ms, ac, bc, w, start, end, True) / total)
        gap[p] = lmax - l2
        spread[p, 0] = saa / total
        spread[p, 1] = sbb / total
        spread[p, 2] = math.sqrt(saa * sbb)


# -- the translation spline ----------------------------------------------------------------------
#
# On segment k the translation is the cubic Hermite curve through t_k and t_k+1 with rates
# v_k and v_k+1 at its ends. The inner rates make the acceleration continuous: continuity
# at key j is 2 v_j-1 / h_j-1 + 4 (1/h_j-1 + 1/h_j) v_j + 2 v_j+1 / h_j
# = 6 (d_j-1 / h_j-1^2 + d_j / h_j^2) with d_k = t_k+1 - t_k, the rotation spline's system
# (.interpolation.spline_rates) with J = I, and the end rates are the end segments' mean
# rates d / h, as the rotation spline's are.


@kernel
def cubic_rates(y, h, rates, scratch):
    """Rates ``rates (m + 1, 3)`` at the keys ``y (m + 1, 3)`` (intervals ``h (m,)``) of the
    C2 cubic spline whose end rates are the end segments' mean rates, by the Thomas
    algorithm (the system is strictly diagonally dominant: no pivoting). ``scratch (m, 4)``."""
    m = h.shape[0]
    for r in range(3):
        rates[0, r] = (y[1, r] - y[0, r]) / h[0]
        rates[m, r] = (y[m, r] - y[m - 1, r]) / h[m - 1]
    # forward sweep over the inner keys 1 .. m - 1: scratch[j] holds the eliminated
    # super-diagonal and right-hand sides of row j
    for j in range(1, m):
        lo, up = 2.0 / h[j - 1], 2.0 / h[j]
        diag = 4.0 * (1.0 / h[j - 1] + 1.0 / h[j])
        rhs0 = 6.0 * ((y[j, 0] - y[j - 1, 0]) / h[j - 1] ** 2 + (y[j + 1, 0] - y[j, 0]) / h[j] ** 2)
        rhs1 = 6.0 * ((y[j, 1] - y[j - 1, 1]) / h[j - 1] ** 2 + (y[j + 1, 1] - y[j, 1]) / h[j] ** 2)
        rhs2 = 6.0 * ((y[j, 2] - y[j - 1, 2]) / h[j - 1] ** 2 + (y[j + 1, 2] - y[j, 2]) / h[j] ** 2)
        if j == 1:
            rhs0 -= lo * rates[0, 0]
            rhs1 -= lo * rates[0, 1]
            rhs2 -= lo * rates[0, 2]
        else:
            diag -= lo * scratch[j - 1, 0]
            rhs0 -= lo * scratch[j - 1, 1]
            rhs1 -= lo * scratch[j - 1, 2]
            rhs2 -= lo * scratch[j - 1, 3]
        if j == m - 1:
            rhs0 -= up * rates[m, 0]
            rhs1 -= up * rates[m, 1]
            rhs2 -= up * rates[m, 2]
            up = 0.0
        scratch[j, 0] = up / diag
        scratch[j, 1] = rhs0 / diag
        scratch[j, 2] = rhs1 / diag
        scratch[j, 3] = rhs2 / diag
    for j in range(m - 1, 0, -1):
        for r in range(3):
            x = scratch[j, 1 + r]
            if j < m - 1:
                x -= scratch[j, 0] * rates[j + 1, r]
            rates[j, r] = x


@kernel
def cubic_keys_rows(y, rates, times, x, order, out):
    """The cubic Hermite spline through ``y (n, 3)`` with ``rates (n, 3)`` at ``times``:
    its value (``order`` 0), rate (1) or acceleration (2) at each ``x``; before the first
    key and after the last, the end segments' cubics continue."""
    k = 0
    for i in range(out.shape[0]):
        k = locate(times, x[i], k)
        h = times[k + 1] - times[k]
        tau = x[i] - times[k]
        for r in range(3):
            v0, v1 = rates[k, r], rates[k + 1, r]
            slope = (y[k + 1, r] - y[k, r]) / h
            c1 = (3.0 * slope - 2.0 * v0 - v1) / h
            c0 = (v0 + v1 - 2.0 * slope) / (h * h)
            if order == 0:
                out[i, r] = y[k, r] + ((c0 * tau + c1) * tau + v0) * tau
            elif order == 1:
                out[i, r] = (3.0 * c0 * tau + 2.0 * c1) * tau + v0
            else:
                out[i, r] = 6.0 * c0 * tau + 2.0 * c1


# -- loops -------------------------------------------------------------------------------------


@scalar(inline=True)
def _store(q, t, i, w, x, y, z, a, b, c):
    """Row ``i`` of the output arrays ``q`` ``(n, 4)`` and ``t`` ``(n, 3)``."""
    q[i, 0] = w
    q[i, 1] = x
    q[i, 2] = y
    q[i, 3] = z
    t[i, 0] = a
    t[i, 1] = b
    t[i, 2] = c


pose_from_matrix_rows = rows(pose_from_matrix, (16,), (4, 3, 0), status=True)


matrix_from_pose_rows = rows(matrix_from_pose, (4, 3), (16,))


pose_multiply_rows = rows(pose_multiply, (4, 3, 4, 3), (4, 3))


pose_inverse_rows = rows(pose_inverse, (4, 3), (4, 3))


pose_apply_rows = rows(pose_apply, (3, 4, 3), (3,), status=True, params=("mode",))


pose_from_translation_rows = rows(pose_from_translation, (3, 4), (4, 3), status=True)


pose_from_exp_coords_rows = rows(pose_from_exp_coords, (6,), (4, 3), status=True)


exp_coords_from_pose_rows = rows(exp_coords_from_pose, (4, 3), (6,))


dual_quat_from_pose_rows = rows(dual_quat_from_pose, (4, 3), (8,), params=("scalar_first",))


pose_from_dual_quat_rows = rows(pose_from_dual_quat, (8,), (4, 3, 0, 0), status=True, params=("scalar_first",))


normalize_dual_quat_rows = rows(normalize_dual_quat, (8,), (8,), status=True, params=("scalar_first",))


pose_slerp_rows = rows(pose_slerp, (4, 3, 4, 3, 0), (4, 3), params=("path",))


pose_power_rows = rows(pose_power, (4, 3, 0), (4, 3))


pose_distance_rows = rows(pose_distance, (4, 3, 4, 3, 0), (0, 0, 0))


@kernel
def mean_translation_rows(t, w, n, out):
    """Weighted means of ``P = len(t) / n`` sets of ``n`` consecutive translations, the
    weights of each set scaled by its largest first (so no sum leaves the float range)."""
    for p in range(out.shape[0]):
        top = 0.0
        for k in range(p * n, (p + 1) * n):
            top = max(top, w[k])
        total, sx, sy, sz = 0.0, 0.0, 0.0, 0.0
        for k in range(p * n, (p + 1) * n):
            v = w[k] / top
            total += v
            sx += v * t[k, 0]
            sy += v * t[k, 1]
            sz += v * t[k, 2]
        out[p, 0] = sx / total
        out[p, 1] = sy / total
        out[p, 2] = sz / total


@kernel
def pose_slerp_keys_rows(q, t, times, x, path, out_q, out_t):
    """Piecewise :func:`pose_slerp` through key poses ``(q, t)`` at ``times``, at ``x``;
    before the first key and after the last, the end segments extend."""
    k = 0
    last = times.shape[0] - 2
    for i in range(x.shape[0]):
        s = x[i]
        if s < times[0]:
            k = 0
        elif s > times[last + 1]:
            k = last
        else:
            k = locate(times, s, k)
        u = (s - times[k]) / (times[k + 1] - times[k])
        w, a, b, c, tx, ty, tz = pose_slerp(
            q[k, 0], q[k, 1], q[k, 2], q[k, 3], t[k, 0], t[k, 1], t[k, 2],
            q[k + 1, 0], q[k + 1, 1], q[k + 1, 2], q[k + 1, 3], t[k + 1, 0], t[k + 1, 1], t[k + 1, 2], u, path,
        )  # fmt: skip
        _store(out_q, out_t, i, w, a, b, c, tx, ty, tz)
