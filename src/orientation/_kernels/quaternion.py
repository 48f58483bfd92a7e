"""Quaternion kernels, scalar-first ``(w, x, y, z)``, Hamilton product.

Scalar functions (``@scalar``) hold the formulas; loop kernels (``@kernel``) apply them to
rows of ``(n, 4)`` float64 arrays.
"""

from __future__ import annotations

import math

from . import kernel, rows, scalar
from .exact import fma, square, two_sum
from .status import NONFINITE, OK, ZERO
from .trig import atan2, atan2_nonneg

# Squared norms inside [_N2_MIN, _N2_MAX] are computed without overflow or harmful
# underflow: the largest square is a normal number and 1/sqrt(n2) stays below 1e150.
_N2_MIN = 1e-300
_N2_MAX = 1e300



@scalar(inline=True)
def norm3(x, y, z):
    """Euclidean norm, safe against overflow and underflow of the squares."""
    s = x * x + y * y + z * z
    if _N2_MIN <= s <= _N2_MAX:
        return math.sqrt(s)
    ax, ay, az = abs(x), abs(y), abs(z)
    m = max(ax, max(ay, az))
    if not (0.0 < m < math.inf):
        return ax + ay + az  # 0, inf or nan, as the components say
    x, y, z = x / m, y / m, z / m
    return m * math.sqrt(x * x + y * y + z * z)


@scalar(inline=True)
def _norm3_unscaled(x, y, z):
    """``sqrt(x^2 + y^2 + z^2)`` with no branch, and whether it is :func:`norm3` (the
    squares neither overflow nor underflow, or the vector is zero: a square of 0 may come
    from a nonzero subnormal component)."""
    s = x * x + y * y + z * z
    safe = ((s >= _N2_MIN) & (s <= _N2_MAX)) | ((x == 0.0) & (y == 0.0) & (z == 0.0))
    return math.sqrt(s), safe


@scalar(inline=True)
def norm3_split(x, y, z):
    """``(t, t_lo, t_lo / t)``: ``|v| = t + t_lo`` with ``t`` the rounded norm and
    ``t_lo`` its rounding error to about eps^2 relative.

    Rotation angles are norms, and an angle's rounding error is a rotation error of the
    same size: ``|v|`` rounded once costs up to ``|v| eps`` (4 eps at ``|v| = 4``), which
    alone would spend the whole accuracy budget. With ``t_lo`` the formulas below use the
    exact angle to first order. The squares are summed exactly (Dekker, Knuth) and the
    square root corrected by one Newton step ``t_lo = (s - t^2) / 2t``, where ``s - t^2``
    is exact (by fma). Outside the range where the squares neither overflow nor underflow, the
    plain norm is returned with ``t_lo = 0``.
    """
    t, t_lo, s, rel = norm3_exact(x, y, z)
    if not (_N2_MIN <= s <= _N2_MAX):
        return norm3(x, y, z), 0.0, 0.0
    return t, t_lo, rel


@scalar(inline=True)
def norm3_exact(x, y, z):
    """:func:`norm3_split` without its range check: ``(t, t_lo, s, t_lo / t)`` with
    ``s`` the rounded sum of squares, valid when ``_N2_MIN <= s <= _N2_MAX``."""
    p1, e1 = square(x)
    p2, e2 = square(y)
    p3, e3 = square(z)
    s, c1 = two_sum(p1, p2)
    s, c2 = two_sum(s, p3)
    lo = ((e1 + e2) + e3) + (c1 + c2)
    t = math.sqrt(s)
    r = 1.0 / t if t > 0.0 else 0.0
    # s - t^2 is exact for t = sqrt(s) rounded
    t_lo = (fma(-t, t, s) + lo) * (0.5 * r)
    return t, t_lo, s, t_lo * r


@scalar(inline=True)
def hypot(a, b):
    """``sqrt(a^2 + b^2)`` to about half an ulp, without overflow or underflow: the
    compensated norm :func:`norm3_split` rounded once."""
    t, t_lo, _ = norm3_split(a, b, 0.0)
    return t + t_lo


@scalar
def unit3(x, y, z):
    """``v / |v|`` for any nonzero finite ``v``, subnormal or near the float limit, by
    scaling with the largest component first; ``(0, 0, 0)`` for ``v = 0``."""
    m = max(abs(x), max(abs(y), abs(z)))
    if not m > 0.0:
        return 0.0, 0.0, 0.0
    x, y, z = x / m, y / m, z / m
    n = math.sqrt(x * x + y * y + z * z)
    return x / n, y / n, z / n


@scalar
def norm4(w, x, y, z):
    """``|q|``, safe against overflow and underflow."""
    return hypot(w, norm3(x, y, z))


@scalar
def conjugate(w, x, y, z):
    return w, -x, -y, -z


@scalar
def unit_fast(w, x, y, z):
    """Normalise assuming a safe squared norm; also returns that squared norm."""
    n2 = w * w + x * x + y * y + z * z
    r = 1.0 / math.sqrt(n2) if n2 > 0.0 else math.inf
    return w * r, x * r, y * r, z * r, n2


@scalar
def normalize(w, x, y, z):
    """``q / |q|`` and a status: OK, ZERO (all components 0) or NONFINITE."""
    if not (math.isfinite(w) and math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return w, x, y, z, NONFINITE
    n2 = w * w + x * x + y * y + z * z
    if not (_N2_MIN <= n2 <= _N2_MAX):
        m = max(abs(w), abs(x), abs(y), abs(z))
        if m == 0.0:
            return w, x, y, z, ZERO
        w, x, y, z = w / m, x / m, y / m, z / m
    a, b, c, d, n2 = unit_fast(w, x, y, z)
    return a, b, c, d, OK


@scalar
def multiply(aw, ax, ay, az, bw, bx, by, bz):
    """Hamilton product ``a b = (s s' - v.v', s v' + s' v + v x v')``."""
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


# A product of unit quaternions has |q|^2 within a few eps of 1, but the error is
# carried into every later product and grows with them: r = r * s * r squares the norm
# each time, so its error doubles. compose renormalises a product whose |q|^2 is more
# than COMPOSE_TOL from 1 (8 eps of the result's dtype). Every rotation the library
# stores has |q|^2 within 6.5 eps of 1 (slerp's results come nearest), so composing one
# with the identity leaves it as it is, bit for bit, and composition never drifts
# further than 4 eps from the unit sphere.
COMPOSE_TOL64 = 8.0 * 2.220446049250313e-16
COMPOSE_TOL32 = 8.0 * 1.1920928955078125e-07


@scalar
def compose(aw, ax, ay, az, bw, bx, by, bz, tol):
    """:func:`multiply` of unit quaternions, renormalised where ``| |q|^2 - 1 | > tol``."""
    w, x, y, z = multiply(aw, ax, ay, az, bw, bx, by, bz)
    if abs(w * w + x * x + y * y + z * z - 1.0) > tol:
        w, x, y, z, _ = unit_fast(w, x, y, z)
    return w, x, y, z


@scalar
def rotate(w, x, y, z, vx, vy, vz):
    """``q v q* / |q|^2`` as ``v + s (w (u x v) + u (u.v) - v (u.u))`` with ``s = 2 / |q|^2``.

    This is the matrix of :func:`orientation._kernels.matrix.matrix_from_quat` applied to ``v``
    (``R = I + s (w [u]x + [u]x^2)``), so ``apply`` agrees with ``as_matrix() @ v``,
    quarter turns move basis vectors exactly, and the rounding of a stored unit
    quaternion cancels; it also stays within 3 eps where ``v + w t + u x t`` with
    ``t = 2 u x v`` reaches 4.3 eps.
    """
    cx = y * vz - z * vy
    cy = z * vx - x * vz
    cz = x * vy - y * vx
    d = x * vx + y * vy + z * vz
    uu = x * x + y * y + z * z
    s = 2.0 / (w * w + uu)
    return (
        vx + s * (w * cx + x * d - vx * uu),
        vy + s * (w * cy + y * d - vy * uu),
        vz + s * (w * cz + z * d - vz * uu),
    )


@scalar(inline=True)
def rotation_angle(w, x, y, z):
    """Angle in [0, pi] of the rotation a unit quaternion stands for.

    ``2 atan2(|v|, |w|)`` is accurate for every angle, unlike ``2 acos(|w|)`` near 0.
    """
    return 2.0 * atan2_nonneg(norm3(x, y, z), abs(w))


@scalar(inline=True)
def _wedge(a, b, c, d):
    """``a b - c d`` to about an eps of itself, and exactly ``-(c d - a b)``: both products
    split exactly (``fma``), their heads subtracted exactly where they are close
    (Sterbenz), then their tails."""
    h1 = a * b
    h2 = c * d
    return (h1 - h2) + (fma(a, b, -h1) - fma(c, d, -h2))


@scalar(inline=True)
def geodesic(pw, px, py, pz, qw, qx, qy, qz):
    """The angle in [0, pi] of the rotation taking ``p`` to ``q`` (of ``p* q``), to a few
    eps *relative* at every angle, 1e-12 rad included, whatever the norms of ``p``, ``q``.

    Half of it is the angle between the lines of ``p`` and ``q`` in R^4,
    ``atan2(|p ^ q|, |p . q|)``, with the six components ``p_i q_j - p_j q_i`` of the wedge
    product each accurate to an eps of itself. The usual forms lose the small angles to
    cancellation: the vector part of ``p* q`` (sums of three such differences, 7e11 eps
    relative at 1e-12 rad) and ``|p - q|`` (which counts the stored quaternions' radial
    difference, about an eps, as angle: 1e8 eps there). Exactly 0 for ``q = p`` and
    ``q = -p``, and symmetric in ``p`` and ``q`` bit for bit.
    """
    b01 = _wedge(pw, qx, px, qw)
    b02 = _wedge(pw, qy, py, qw)
    b03 = _wedge(pw, qz, pz, qw)
    b12 = _wedge(px, qy, py, qx)
    b13 = _wedge(px, qz, pz, qx)
    b23 = _wedge(py, qz, pz, qy)
    # quaternions of size about 1 (the callers' are unit): plain sums of squares neither
    # overflow nor lose more than an eps relative
    sine = math.sqrt(((b01 * b01 + b02 * b02) + (b03 * b03 + b12 * b12)) + (b13 * b13 + b23 * b23))
    cosine = abs((pw * qw + px * qx) + (py * qy + pz * qz))
    return 2.0 * atan2_nonneg(sine, cosine)


@scalar
def canonical(w, x, y, z):
    """The one of ``q, -q`` whose first nonzero component of (w, x, y, z) is positive."""
    if w < 0.0 or (w == 0.0 and (x < 0.0 or (x == 0.0 and (y < 0.0 or (y == 0.0 and z < 0.0))))):
        return -w, -x, -y, -z
    return w, x, y, z


@scalar
def largest_positive(w, x, y, z):
    """The one of ``q, -q`` whose component largest in magnitude is positive, ties going to
    the first of (x, y, z, w): the sign scipy's ``from_matrix`` gives (it takes the square
    root of the largest of its four candidates, in that order, with a positive sign)."""
    ax, ay, az, aw = abs(x), abs(y), abs(z), abs(w)
    if ax >= ay and ax >= az and ax >= aw:
        big = x
    elif ay >= az and ay >= aw:
        big = y
    elif az >= aw:
        big = z
    else:
        big = w
    if big < 0.0:
        return -w, -x, -y, -z
    return w, x, y, z


@scalar
def exp(w, x, y, z):
    """``e^q = e^w (cos|v| + v/|v| sin|v|)``."""
    t = norm3(x, y, z)
    # ln of the largest double: above it e^w is inf in Python as it is compiled
    e = math.exp(w) if w <= 709.782712893384 else math.inf
    if t > 0.0:
        k = e * (math.sin(t) / t)
        return e * math.cos(t), k * x, k * y, k * z
    return e, x, y, z


@scalar
def log(w, x, y, z):
    """``log q = log|q| + v/|v| atan2(|v|, w)`` and a status (ZERO for q = 0).

    For negative reals (v = 0, w < 0) the axis is undetermined; the x axis is used,
    giving ``log|q| + pi i``.
    """
    t = norm3(x, y, z)
    n = hypot(w, t)
    if not math.isfinite(n):
        return w, x, y, z, NONFINITE
    if n == 0.0:
        return w, x, y, z, ZERO
    # near |q| = 1, log|q| = log1p(|q|^2 - 1) / 2 with |q|^2 - 1 = (w - 1)(w + 1) + t^2,
    # whose first product is exact there (Sterbenz), keeps log|q| accurate to the last bit
    # where log(n) would round it to 0
    lognorm = 0.5 * math.log1p((w - 1.0) * (w + 1.0) + t * t) if 0.5 < n < 2.0 else math.log(n)
    if t > 0.0:
        k = atan2(t, w) / t
        return lognorm, k * x, k * y, k * z, OK
    if w > 0.0:
        return lognorm, 0.0, 0.0, 0.0, OK
    return lognorm, math.pi, 0.0, 0.0, OK


@scalar
def polar(w, x, y, z):
    """``(|q|, angle, axis)`` with ``q = |q| (cos angle + axis sin angle)``, angle in [0, pi]."""
    t = norm3(x, y, z)
    n = hypot(w, t)
    if t == 0.0:
        return n, (0.0 if w >= 0.0 else math.pi), 1.0, 0.0, 0.0
    return n, atan2(t, w), x / t, y / t, z / t


# The loop kernels below that check their rows' widths do so for speed, not only safety:
# once the check has passed, LLVM knows the row stride of a C-contiguous array is the
# constant 4 (or 3) and vectorises the loop across rows, which roughly halves its time at
# a million rows. Without it the stride is a runtime value and the loop stays scalar.
# Strided and broadcast inputs run as before. No operation is reordered, so the results
# are the same bits either way.
_WIDTH_ERROR = "expected rows of 4 quaternion components (and 3 vector components)"


polar_rows = rows(polar, (4,), (0, 0, 3))


@kernel
def normalize_fast_rows(q, out):
    """Normalise rows assuming safe norms; False if any row needs the careful path."""
    if q.shape[1] != 4 or out.shape[1] != 4:
        raise ValueError(_WIDTH_ERROR)
    safe = True
    for i in range(q.shape[0]):
        a, b, c, d, n2 = unit_fast(q[i, 0], q[i, 1], q[i, 2], q[i, 3])
        out[i, 0] = a
        out[i, 1] = b
        out[i, 2] = c
        out[i, 3] = d
        safe &= (n2 >= _N2_MIN) & (n2 <= _N2_MAX)
    return safe


@kernel
def normalize_fast_xyzw_rows(q, out):
    """:func:`normalize_fast_rows` reading ``(x, y, z, w)`` rows, writing ``(w, x, y, z)``."""
    if q.shape[1] != 4 or out.shape[1] != 4:
        raise ValueError(_WIDTH_ERROR)
    safe = True
    for i in range(q.shape[0]):
        a, b, c, d, n2 = unit_fast(q[i, 3], q[i, 0], q[i, 1], q[i, 2])
        out[i, 0] = a
        out[i, 1] = b
        out[i, 2] = c
        out[i, 3] = d
        safe &= (n2 >= _N2_MIN) & (n2 <= _N2_MAX)
    return safe


@kernel
def xyzw_from_quat_rows(q, out):
    """``(w, x, y, z)`` rows as ``(x, y, z, w)``: one pass, where a gather takes several."""
    if q.shape[1] != 4 or out.shape[1] != 4:
        raise ValueError(_WIDTH_ERROR)
    for i in range(q.shape[0]):
        out[i, 0] = q[i, 1]
        out[i, 1] = q[i, 2]
        out[i, 2] = q[i, 3]
        out[i, 3] = q[i, 0]


normalize_rows = rows(normalize, (4,), (4,), status=True)


multiply_rows = rows(multiply, (4, 4), (4,))


compose_rows = rows(compose, (4, 4), (4,), params=("tol",))
conjugate_rows = rows(conjugate, (4,), (4,))


rotate_rows = rows(rotate, (4, 3), (3,))


@kernel
def rotation_angle_rows(q, out):
    """:func:`rotation_angle` of each row, in two passes: the first takes every vector
    part's norm unscaled (so it has no branch and vectorises) and counts the rows where
    that is not :func:`norm3`, which the second redoes with its scaling: the same
    results."""
    if q.shape[1] != 4:
        raise ValueError(_WIDTH_ERROR)
    n = q.shape[0]
    flat = q.ravel()
    redo = 0
    for r in range(n):
        w = flat[4 * r]
        t, safe = _norm3_unscaled(flat[4 * r + 1], flat[4 * r + 2], flat[4 * r + 3])
        out[r] = 2.0 * atan2_nonneg(t, abs(w))
        redo += not safe
    if redo:
        for r in range(n):
            t, safe = _norm3_unscaled(q[r, 1], q[r, 2], q[r, 3])
            if not safe:
                out[r] = rotation_angle(q[r, 0], q[r, 1], q[r, 2], q[r, 3])


canonical_rows = rows(canonical, (4,), (4,))


largest_positive_rows = rows(largest_positive, (4,), (4,))


exp_rows = rows(exp, (4,), (4,))


log_rows = rows(log, (4,), (4,), status=True)


norm_rows = rows(norm4, (4,), (0,))
