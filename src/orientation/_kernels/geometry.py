"""Geometry and statistics kernels: shortest arcs, frames, Wahba's problem, averaging.

Quaternions are scalar-first ``(w, x, y, z)``, Hamilton; rotations are active on column
vectors. Wahba's problem and quaternion averaging both reduce to the eigenvector of the
largest eigenvalue of a symmetric 4x4 matrix, found here by cyclic Jacobi rotations,
which give eigenvectors to within ``eps |A| / gap`` (Demmel & Veselić, "Jacobi's method is
more accurate than QR", SIAM J. Matrix Anal. Appl. 13(4), 1992).
"""

from __future__ import annotations

import math

import numpy as np

from . import kernel, rows, scalar
from .matrix import matrix_from_quat as matrix_of
from .matrix import shepperd
from .quaternion import geodesic, hypot, multiply, norm3, rotate, unit3
from .status import NONFINITE, OK, PARALLEL, ZERO
from .trig import atan2


_JACOBI_SWEEPS = 32
# stop once the off-diagonal mass is below (1e-18 |A|_F)^2: far below rounding
_JACOBI_OFF = 1e-36
# two unit vectors that are parallel in exact arithmetic have a computed cross product
# of at most about 2 eps; below twice that, they are treated as parallel
PARALLEL_SINE = 4.0 * 2.220446049250313e-16


@scalar
def _finite3(x, y, z):
    return math.isfinite(x) and math.isfinite(y) and math.isfinite(z)


@scalar
def perpendicular(x, y, z):
    """A unit vector perpendicular to the unit vector ``(x, y, z)``.

    The cross product with the coordinate axis least aligned with it (the first such axis
    on ties), normalised: a fixed, documented choice.
    """
    ax, ay, az = abs(x), abs(y), abs(z)
    if ax <= ay and ax <= az:
        px, py, pz = 0.0, z, -y  # (x, y, z) x e_x
    elif ay <= az:
        px, py, pz = -z, 0.0, x  # (x, y, z) x e_y
    else:
        px, py, pz = y, -x, 0.0  # (x, y, z) x e_z
    n = norm3(px, py, pz)
    return px / n, py / n, pz / n


@scalar
def shortest_arc(ux, uy, uz, vx, vy, vz):
    """Unit quaternion of the smallest rotation taking direction ``u`` to direction ``v``.

    With unit ``u, v``, ``m = u + v`` and ``d = u - v``: the angle is
    ``t = 2 atan2(|d|, |m|)`` (Kahan's formula, accurate at every angle), so
    ``q = (|m|, |d| n) / sqrt(|m|^2 + |d|^2)`` with axis ``n = u x v / |u x v|``. Exactly
    antiparallel vectors get a half turn about :func:`perpendicular` of ``u``. Also
    returns a status (ZERO, NONFINITE or OK).
    """
    if not (_finite3(ux, uy, uz) and _finite3(vx, vy, vz)):
        return 0.0, 0.0, 0.0, 0.0, NONFINITE
    ux, uy, uz = unit3(ux, uy, uz)
    vx, vy, vz = unit3(vx, vy, vz)
    if (ux == 0.0 and uy == 0.0 and uz == 0.0) or (vx == 0.0 and vy == 0.0 and vz == 0.0):
        return 0.0, 0.0, 0.0, 0.0, ZERO
    cx, cy, cz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    s = norm3(cx, cy, cz)
    m = norm3(ux + vx, uy + vy, uz + vz)
    d = norm3(ux - vx, uy - vy, uz - vz)
    if s == 0.0:
        if ux * vx + uy * vy + uz * vz >= 0.0:
            return 1.0, 0.0, 0.0, 0.0, OK
        px, py, pz = perpendicular(ux, uy, uz)
        return 0.0, px, py, pz, OK
    r = 1.0 / math.sqrt(m * m + d * d)
    k = d * r / s
    return m * r, k * cx, k * cy, k * cz, OK


@scalar
def frame_quat(px, py, pz, sx, sy, sz, bpx, bpy, bpz, bsx, bsy, bsz):
    """The rotation taking direction ``bp`` to ``p`` exactly and ``bs`` into the half-plane
    of ``p`` and ``s`` (the TRIAD construction: Shuster & Oh, "Three-axis attitude
    determination from vector observations", J. Guid. Control 4(1), 1981, eqs. 1-4).

    ``R = sum_k e_k f_k^T`` over the orthonormal triads ``e = (p, p x s, p x (p x s))``
    (normalised) and ``f`` likewise from ``bp, bs``; then the quaternion of ``R``.
    Status ZERO, NONFINITE, PARALLEL (a pair has ``|p x s| <= PARALLEL_SINE``) or OK.
    """
    if not (_finite3(px, py, pz) and _finite3(sx, sy, sz) and _finite3(bpx, bpy, bpz) and _finite3(bsx, bsy, bsz)):
        return 1.0, 0.0, 0.0, 0.0, NONFINITE
    e = _triad(px, py, pz, sx, sy, sz)
    f = _triad(bpx, bpy, bpz, bsx, bsy, bsz)
    if e[9] != OK:
        return 1.0, 0.0, 0.0, 0.0, e[9]
    if f[9] != OK:
        return 1.0, 0.0, 0.0, 0.0, f[9]
    m00 = e[0] * f[0] + e[3] * f[3] + e[6] * f[6]
    m01 = e[0] * f[1] + e[3] * f[4] + e[6] * f[7]
    m02 = e[0] * f[2] + e[3] * f[5] + e[6] * f[8]
    m10 = e[1] * f[0] + e[4] * f[3] + e[7] * f[6]
    m11 = e[1] * f[1] + e[4] * f[4] + e[7] * f[7]
    m12 = e[1] * f[2] + e[4] * f[5] + e[7] * f[8]
    m20 = e[2] * f[0] + e[5] * f[3] + e[8] * f[6]
    m21 = e[2] * f[1] + e[5] * f[4] + e[8] * f[7]
    m22 = e[2] * f[2] + e[5] * f[5] + e[8] * f[8]
    w, x, y, z = shepperd(m00, m01, m02, m10, m11, m12, m20, m21, m22)
    return w, x, y, z, OK


@scalar
def _triad(px, py, pz, sx, sy, sz):
    np_ = norm3(px, py, pz)
    ns = norm3(sx, sy, sz)
    if np_ == 0.0 or ns == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, ZERO
    px, py, pz = px / np_, py / np_, pz / np_
    sx, sy, sz = sx / ns, sy / ns, sz / ns
    cx, cy, cz = py * sz - pz * sy, pz * sx - px * sz, px * sy - py * sx
    nc = norm3(cx, cy, cz)
    if nc <= PARALLEL_SINE:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, PARALLEL
    cx, cy, cz = cx / nc, cy / nc, cz / nc
    # c x p completes the right-handed triad (p, c x p, c) with s on the side of c x p
    tx, ty, tz = cy * pz - cz * py, cz * px - cx * pz, cx * py - cy * px
    return px, py, pz, tx, ty, tz, cx, cy, cz, OK


@scalar
def swing_twist(w, x, y, z, nx, ny, nz):
    """``q = swing twist`` with ``twist`` about the unit axis ``n`` and ``swing`` about an
    axis perpendicular to ``n`` (twist applied first).

    ``twist = (w, (v.n) n) / |.|`` after choosing ``w >= 0``, so its angle lies in
    [-pi, pi]; a half turn about an axis perpendicular to ``n`` (``w = v.n = 0``) has no
    twist, and gets the identity.
    """
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    d = x * nx + y * ny + z * nz
    t = hypot(w, d)
    if t == 0.0:
        return w, x, y, z, 1.0, 0.0, 0.0, 0.0
    tw, tx, ty, tz = w / t, d * nx / t, d * ny / t, d * nz / t
    sw, sx, sy, sz = multiply(w, x, y, z, tw, -tx, -ty, -tz)
    return sw, sx, sy, sz, tw, tx, ty, tz


@scalar
def distances(pw, px, py, pz, qw, qx, qy, qz):
    """Geodesic angle ``t`` between the rotations of ``p`` and ``q`` (:func:`geodesic`),
    chordal quaternion distance ``min |p -+ q| = 2 sin(t/4)`` and chordal matrix distance
    ``|R_p - R_q|_F = 2 sqrt(2) sin(t/2)``, as functions of ``t`` (Hartley, Trumpf, Dai &
    Li, "Rotation averaging", Int. J. Comput. Vis. 103, 2013, sec. 2.3, eqs. 6-9).
    """
    t = geodesic(pw, px, py, pz, qw, qx, qy, qz)
    return t, 2.0 * math.sin(0.25 * t), 2.0 * math.sqrt(2.0) * math.sin(0.5 * t)


@scalar
def sym4_top(a00, a01, a02, a03, a11, a12, a13, a22, a23, a33):
    """Largest and second largest eigenvalue of a symmetric 4x4 matrix, and a unit
    eigenvector of the largest, by cyclic Jacobi rotations (Golub & Van Loan, "Matrix
    Computations", 4th ed., 2013, alg. 8.5.3, with the stable rotation of sec. 8.5.2).
    The iteration count is bounded.
    """
    a = np.empty((4, 4))
    a[0, 0], a[0, 1], a[0, 2], a[0, 3] = a00, a01, a02, a03
    a[1, 0], a[1, 1], a[1, 2], a[1, 3] = a01, a11, a12, a13
    a[2, 0], a[2, 1], a[2, 2], a[2, 3] = a02, a12, a22, a23
    a[3, 0], a[3, 1], a[3, 2], a[3, 3] = a03, a13, a23, a33
    v = np.eye(4)
    fro2 = 0.0
    for i in range(4):
        for j in range(4):
            fro2 += a[i, j] * a[i, j]
    for _ in range(_JACOBI_SWEEPS):
        off = 0.0
        for i in range(4):
            for j in range(i + 1, 4):
                off += a[i, j] * a[i, j]
        if not off > _JACOBI_OFF * fro2:
            break
        for p in range(3):
            for q in range(p + 1, 4):
                apq = a[p, q]
                if apq == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * apq)
                if abs(theta) > 1e150:
                    t = 0.5 / theta
                else:
                    t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                    if theta < 0.0:
                        t = -t
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(4):
                    akp, akq = a[k, p], a[k, q]
                    a[k, p] = c * akp - s * akq
                    a[k, q] = s * akp + c * akq
                for k in range(4):
                    apk, aqk = a[p, k], a[q, k]
                    a[p, k] = c * apk - s * aqk
                    a[q, k] = s * apk + c * aqk
                for k in range(4):
                    vkp, vkq = v[k, p], v[k, q]
                    v[k, p] = c * vkp - s * vkq
                    v[k, q] = s * vkp + c * vkq
    top = 0
    for i in range(1, 4):
        if a[i, i] > a[top, top]:
            top = i
    second = -math.inf
    for i in range(4):
        if i != top and a[i, i] > second:
            second = a[i, i]
    x0, x1, x2, x3 = v[0, top], v[1, top], v[2, top], v[3, top]
    n = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2 + x3 * x3)
    return a[top, top], second, x0 / n, x1 / n, x2 / n, x3 / n


@scalar
def davenport_top(b00, b01, b02, b10, b11, b12, b20, b21, b22):
    """Davenport's q-method for the attitude profile matrix ``B = sum w a b^T``: the
    largest and second largest eigenvalue of ``K = [[tr B, z^T], [z, B + B^T - tr(B) I]]``,
    ``z = (B21 - B12, B02 - B20, B10 - B01)``, and the unit quaternion of the largest,
    which maximises ``sum w a.(R b) = q^T K q`` over rotations (Markley & Mortari 2000,
    eqs. 8-12, for active Hamilton quaternions; see :func:`align_rows`)."""
    tr = b00 + b11 + b22
    return sym4_top(
        tr, b21 - b12, b02 - b20, b10 - b01,
        2.0 * b00 - tr, b01 + b10, b02 + b20,
        2.0 * b11 - tr, b12 + b21,
        2.0 * b22 - tr,
    )  # fmt: skip


shortest_arc_rows = rows(shortest_arc, (3, 3), (4,), status=True)


frame_quat_rows = rows(frame_quat, (3, 3, 3, 3), (4,), status=True)


swing_twist_rows = rows(swing_twist, (4, 3), (4, 4))


distances_rows = rows(distances, (4, 4), (0, 0, 0))


geodesic_rows = rows(geodesic, (4, 4), (0,))


@scalar
def _primary_twist(ax, ay, az, q0, q1, q2, q3, a, b, w, start, n, primary):
    """Angle about the unit axis ``(ax, ay, az)`` that best aligns the secondary pairs
    after ``q`` aligned the primary one: ``atan2(sum w a.(n x b'), sum w (a.b' - (n.a)(n.b')))``
    with ``b' = q b`` maximises ``sum w a.R(n, phi) b'`` in closed form. Also returns the
    amplitude of that objective in phi, 0 when every angle is as good (no unique answer)."""
    ys = 0.0
    xs = 0.0
    for i in range(start, start + n):
        if i == primary:
            continue
        bx, by, bz = rotate(q0, q1, q2, q3, b[i, 0], b[i, 1], b[i, 2])
        cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        na = ax * a[i, 0] + ay * a[i, 1] + az * a[i, 2]
        nb = ax * bx + ay * by + az * bz
        ys += w[i] * (a[i, 0] * cx + a[i, 1] * cy + a[i, 2] * cz)
        xs += w[i] * (a[i, 0] * bx + a[i, 1] * by + a[i, 2] * bz - na * nb)
    return atan2(ys, xs), hypot(xs, ys)


_ZERO13 = (0.0,) * 13


@scalar
def _add13(p, q):
    return (
        p[0] + q[0], p[1] + q[1], p[2] + q[2], p[3] + q[3], p[4] + q[4], p[5] + q[5], p[6] + q[6],
        p[7] + q[7], p[8] + q[8], p[9] + q[9], p[10] + q[10], p[11] + q[11], p[12] + q[12],
    )  # fmt: skip


@scalar
def _zero_pair(a, b, i):
    """1.0 if ``a[i]`` or ``b[i]`` is the zero vector, else 0.0 (a select, not a branch)."""
    za = (a[i, 0] == 0.0) & (a[i, 1] == 0.0) & (a[i, 2] == 0.0)
    zb = (b[i, 0] == 0.0) & (b[i, 1] == 0.0) & (b[i, 2] == 0.0)
    return 1.0 if za | zb else 0.0


@scalar
def _align_terms(a, b, w, i):
    """Row ``i``'s terms of the sums of Wahba's problem: whether a vector is zero, ``w``,
    ``w |a|^2``, ``w |b|^2`` and ``w a b^T`` row-major."""
    wi = w[i]
    x0, x1, x2 = a[i, 0], a[i, 1], a[i, 2]
    y0, y1, y2 = b[i, 0], b[i, 1], b[i, 2]
    a0, a1, a2 = wi * x0, wi * x1, wi * x2
    return (
        _zero_pair(a, b, i), wi, wi * (x0 * x0 + x1 * x1 + x2 * x2), wi * (y0 * y0 + y1 * y1 + y2 * y2),
        a0 * y0, a0 * y1, a0 * y2, a1 * y0, a1 * y1, a1 * y2, a2 * y0, a2 * y1, a2 * y2,
    )  # fmt: skip


@scalar
def _moment_terms(q, w, i):
    """Row ``i``'s terms of ``M = sum w q q^T`` (``w``, then the upper triangle row by
    row), padded to the thirteen sums of :func:`_align_terms`."""
    wi = w[i]
    c0, c1, c2, c3 = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
    d0, d1, d2, d3 = wi * c0, wi * c1, wi * c2, wi * c3
    return (
        wi, d0 * c0, d0 * c1, d0 * c2, d0 * c3, d1 * c1, d1 * c2, d1 * c3, d2 * c2, d2 * c3, d3 * c3, 0.0, 0.0,
    )  # fmt: skip


@scalar
def _terms(a, b, w, i, moments):
    return _moment_terms(a, w, i) if moments else _align_terms(a, b, w, i)


@scalar
def _row_sums(a, b, w, lo, hi, moments):
    """:func:`_align_terms` (or with ``moments``, :func:`_moment_terms` of ``a``) summed
    over rows ``lo`` to ``hi - 1``, with eight running sums of each quantity, one per row
    modulo 8: strict floating-point sums cannot be vectorised, independent ones can."""
    s0 = _ZERO13
    blocks = lo + 8 * ((hi - lo) // 8)
    if hi - lo >= 8:
        s1 = s2 = s3 = s4 = s5 = s6 = s7 = _ZERO13
        for i in range(lo, blocks, 8):
            s0 = _add13(s0, _terms(a, b, w, i, moments))
            s1 = _add13(s1, _terms(a, b, w, i + 1, moments))
            s2 = _add13(s2, _terms(a, b, w, i + 2, moments))
            s3 = _add13(s3, _terms(a, b, w, i + 3, moments))
            s4 = _add13(s4, _terms(a, b, w, i + 4, moments))
            s5 = _add13(s5, _terms(a, b, w, i + 5, moments))
            s6 = _add13(s6, _terms(a, b, w, i + 6, moments))
            s7 = _add13(s7, _terms(a, b, w, i + 7, moments))
        s0 = _add13(_add13(_add13(s0, s1), _add13(s2, s3)), _add13(_add13(s4, s5), _add13(s6, s7)))
    for i in range(blocks, hi):
        s0 = _add13(s0, _terms(a, b, w, i, moments))
    return s0


@scalar
def _residual2(m, a, b, w, i, weighted):
    """``w |a_i - M b_i|^2`` for the row-major matrix ``m`` (weight 1 unless ``weighted``)."""
    wi = w[i] if weighted else 1.0
    x0, x1, x2 = b[i, 0], b[i, 1], b[i, 2]
    d0 = a[i, 0] - (m[0] * x0 + m[1] * x1 + m[2] * x2)
    d1 = a[i, 1] - (m[3] * x0 + m[4] * x1 + m[5] * x2)
    d2 = a[i, 2] - (m[6] * x0 + m[7] * x1 + m[8] * x2)
    return wi * (d0 * d0 + d1 * d1 + d2 * d2)


@scalar
def _residual_sum(m, a, b, w, lo, hi, weighted):
    """:func:`_residual2` summed over rows ``lo`` to ``hi - 1``, eight running sums."""
    r0 = r1 = r2 = r3 = r4 = r5 = r6 = r7 = 0.0
    blocks = lo + 8 * ((hi - lo) // 8)
    for i in range(lo, blocks, 8):
        r0 += _residual2(m, a, b, w, i, weighted)
        r1 += _residual2(m, a, b, w, i + 1, weighted)
        r2 += _residual2(m, a, b, w, i + 2, weighted)
        r3 += _residual2(m, a, b, w, i + 3, weighted)
        r4 += _residual2(m, a, b, w, i + 4, weighted)
        r5 += _residual2(m, a, b, w, i + 5, weighted)
        r6 += _residual2(m, a, b, w, i + 6, weighted)
        r7 += _residual2(m, a, b, w, i + 7, weighted)
    for i in range(blocks, hi):
        r0 += _residual2(m, a, b, w, i, weighted)
    return ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))


@kernel
def align_rows(a, b, w, n, quat, rms, gap, bmat, lam, scale):
    """Wahba's problem ``min_R sum_i w_i |a_i - R b_i|^2`` for ``P`` problems of ``n`` pairs.

    ``a, b`` are ``(P n, 3)``, ``w`` is ``(P n,)`` (nonnegative; at most one ``inf`` per
    problem, validated by the caller). Fills ``quat (P, 4)``, the weighted RMS residual
    ``rms (P,)``, ``gap (P,)`` (the top eigenvalue gap of Davenport's matrix, 0 when the
    solution is not unique; inf for one pair), the attitude profile matrix ``B = sum w a
    b^T`` row-major ``bmat (P, 9)``, the top eigenvalue ``lam (P,)`` and the problem's
    scale ``sqrt(sum w |a|^2 sum w |b|^2)`` (an upper bound of ``lam``). Returns the index
    of the first zero vector in ``a`` or ``b``, or -1.

    Davenport's q-method (Markley & Mortari, "Quaternion attitude estimation using vector
    observations", J. Astronaut. Sci. 48(2-3), 2000, eqs. 8-12), written for active
    Hamilton quaternions: ``sum w a.(R b) = q^T K q`` with
    ``K = [[tr B, z^T], [z, B + B^T - tr(B) I]]``, ``z = (B21 - B12, B02 - B20, B10 - B01)``.
    One pair is the shortest arc; an infinite weight aligns its pair exactly (shortest arc)
    and then turns about that direction by the closed-form best angle for the others.
    """
    for p in range(quat.shape[0]):
        start = p * n
        primary = -1
        for i in range(start, start + n):
            if w[i] == math.inf:
                primary = i
        # the primary pair (aligned exactly) stays out of the sums: the rows around it
        end = start + n
        if primary >= 0:
            s0 = _add13(_row_sums(a, b, w, start, primary, False), _row_sums(a, b, w, primary + 1, end, False))
        else:
            s0 = _row_sums(a, b, w, start, end, False)
        zeros, total, saa, sbb, b00, b01, b02, b10, b11, b12, b20, b21, b22 = s0
        if primary >= 0:
            zeros += _zero_pair(a, b, primary)
        if zeros > 0.0:
            for i in range(start, start + n):
                if _zero_pair(a, b, i) > 0.0:
                    return i
        if n == 1 or primary >= 0:
            k = start if n == 1 else primary
            q0, q1, q2, q3, status = shortest_arc(b[k, 0], b[k, 1], b[k, 2], a[k, 0], a[k, 1], a[k, 2])
            g = math.inf
            if n > 1:
                na = norm3(a[k, 0], a[k, 1], a[k, 2])
                ax, ay, az = a[k, 0] / na, a[k, 1] / na, a[k, 2] / na
                phi, g = _primary_twist(ax, ay, az, q0, q1, q2, q3, a, b, w, start, n, primary)
                h = 0.5 * phi
                ch, sh = math.cos(h), math.sin(h)
                q0, q1, q2, q3 = multiply(ch, sh * ax, sh * ay, sh * az, q0, q1, q2, q3)
            lmax = math.nan
        else:
            lmax, l2, q0, q1, q2, q3 = davenport_top(b00, b01, b02, b10, b11, b12, b20, b21, b22)
            g = lmax - l2
        if q0 < 0.0:
            q0, q1, q2, q3 = -q0, -q1, -q2, -q3
        quat[p, 0] = q0
        quat[p, 1] = q1
        quat[p, 2] = q2
        quat[p, 3] = q3
        gap[p] = g
        lam[p] = lmax
        scale[p] = math.sqrt(saa * sbb)
        bmat[p, 0], bmat[p, 1], bmat[p, 2] = b00, b01, b02
        bmat[p, 3], bmat[p, 4], bmat[p, 5] = b10, b11, b12
        bmat[p, 6], bmat[p, 7], bmat[p, 8] = b20, b21, b22
        # ssd = sum w (|a|^2 + |b|^2) - 2 lam carries the rounding of its terms, about
        # eps (saa + sbb); summing the residuals directly costs a second pass but is
        # accurate relative to ssd itself. The direct sum is taken unless ssd is at least
        # an eighth of saa + sbb, where the two agree to within a few eps of ssd.
        ssd = saa + sbb - 2.0 * lmax
        if not ssd >= 0.125 * (saa + sbb):
            m = matrix_of(q0, q1, q2, q3)
            if primary >= 0 and n > 1:
                ssd = _residual_sum(m, a, b, w, start, primary, True)
                ssd += _residual_sum(m, a, b, w, primary + 1, end, True)
            else:
                ssd = _residual_sum(m, a, b, w, start, end, n > 1)
        if n == 1:
            rms[p] = math.sqrt(ssd)
        else:
            rms[p] = math.sqrt(ssd / total) if total > 0.0 else 0.0
    return -1


@kernel
def mean_rows(q, w, n, out, gap):
    """Chordal L2 mean of ``P`` sets of ``n`` unit quaternions ``q (P n, 4)``, weights ``w``.

    The eigenvector of the largest eigenvalue of ``M = sum w q q^T`` (Markley, Cheng,
    Crassidis & Oshman, "Averaging quaternions", J. Guid. Control Dyn. 30(4), 2007,
    eqs. 12-13), insensitive to the sign of each ``q``. ``gap`` gets
    ``(lambda_1 - lambda_2) / sum w``, 0 when the mean is not unique.
    """
    for p in range(out.shape[0]):
        sums = _row_sums(q, q, w, p * n, p * n + n, True)
        total, m00, m01, m02, m03, m11, m12, m13, m22, m23, m33 = sums[:11]
        x0, x1, x2, x3, g = mean_of_moments(m00, m01, m02, m03, m11, m12, m13, m22, m23, m33, total)
        out[p, 0] = x0
        out[p, 1] = x1
        out[p, 2] = x2
        out[p, 3] = x3
        gap[p] = g


@scalar
def mean_of_moments(m00, m01, m02, m03, m11, m12, m13, m22, m23, m33, total):
    """The chordal mean (``w >= 0``) and the relative eigenvalue gap from the upper
    triangle of ``M = sum w q q^T`` and ``total = sum w``."""
    l1, l2, x0, x1, x2, x3 = sym4_top(m00, m01, m02, m03, m11, m12, m13, m22, m23, m33)
    if x0 < 0.0:
        x0, x1, x2, x3 = -x0, -x1, -x2, -x3
    return x0, x1, x2, x3, (l1 - l2) / total


@kernel
def mean_of_moments_rows(m, total, out, gap):
    """:func:`mean_of_moments` of ``P`` matrices ``m (P, 4, 4)`` (upper triangles read)."""
    for p in range(out.shape[0]):
        x0, x1, x2, x3, g = mean_of_moments(
            m[p, 0, 0], m[p, 0, 1], m[p, 0, 2], m[p, 0, 3], m[p, 1, 1],
            m[p, 1, 2], m[p, 1, 3], m[p, 2, 2], m[p, 2, 3], m[p, 3, 3], total[p],
        )  # fmt: skip
        out[p, 0] = x0
        out[p, 1] = x1
        out[p, 2] = x2
        out[p, 3] = x3
        gap[p] = g
