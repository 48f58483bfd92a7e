"""Euler and Davenport angle kernels: angles to quaternions and back.

Axes are indices 0, 1, 2 for x, y, z. Angles are in the caller's order: for an
intrinsic sequence ``(i, j, k)`` the rotation is ``R_i(a1) R_j(a2) R_k(a3)``, for an
extrinsic one it is ``R_k(a3) R_j(a2) R_i(a1)`` (``a1`` applied first, about a fixed
axis). Active rotations, Hamilton quaternions ``(w, x, y, z)``.

Quaternion to angles follows Bernardes & Viollet, "Quaternion to Euler angles
conversion: a direct, general and computationally efficient method", PLoS ONE 17(11),
e0276302, 2022 (doi:10.1371/journal.pone.0276302), with every angle from ``atan2`` and
no threshold: the formulas stay exact arbitrarily close to gimbal lock, and only
within ``lock_tol`` of it (where the split of the first and third angle is not
determined at all) is the free angle set by the documented rule.
"""

from __future__ import annotations

import math

import numpy as np

from . import kernel, rows, scalar
from .quaternion import multiply
from .status import NONFINITE, OK
from .trig import RAD_PER_DEG, atan2, atan2_nonneg

_SQRT_HALF = math.sqrt(0.5)
_HALF_PI = 0.5 * math.pi


@scalar
def reduce_degrees(a):
    """``a`` minus a multiple of 360, in [-180, 180] up to one rounding of ``a / 360``; exact.

    Below 2**52, ``360 n`` is exact (``n < 2**44``) and so is ``a - 360 n``: both are
    multiples of ``ulp(a)`` and the difference is below 256 <= ``2**53 ulp(a)`` whenever
    ``n != 0`` (then ``|a| >= 128``). Above, ``a`` is an integer ``m 2**e`` reduced in
    integer arithmetic.
    """
    if abs(a) < 4503599627370496.0:
        return a - 360.0 * round(a / 360.0)
    m, e = math.frexp(a)
    r = int(m * 9007199254740992.0) % 360
    for _ in range(e - 53):
        r = (2 * r) % 360
    return float(r) - 360.0 if r > 180 else float(r)


@scalar
def half_sincos(angle, degrees):
    """``(cos(angle/2), sin(angle/2))``.

    Degrees are reduced exactly before any conversion (:func:`reduce_degrees`), and the
    difference ``90 - |h|`` is exact too (Sterbenz' lemma), so half-angles that
    are multiples of 45 degrees give exact 0, 1 and correctly rounded sqrt(1/2) pairs, and
    half-angles above 45 degrees are computed as the sine of the small complement.
    """
    if not degrees:
        h = 0.5 * angle
        return math.cos(h), math.sin(h)
    h = 0.5 * reduce_degrees(angle)
    a = abs(h)
    if a == 45.0:
        return _SQRT_HALF, math.copysign(_SQRT_HALF, h)
    if a > 45.0:
        t = (90.0 - a) * RAD_PER_DEG
        return math.sin(t), math.copysign(math.cos(t), h)
    t = h * RAD_PER_DEG
    return math.cos(t), math.sin(t)


@scalar
def axis_quat(axis, c, s):
    """Quaternion ``(c, s e_axis)`` of a rotation about a basis axis; axis -1 is the identity."""
    if axis == 0:
        return c, s, 0.0, 0.0
    if axis == 1:
        return c, 0.0, s, 0.0
    if axis == 2:
        return c, 0.0, 0.0, s
    return 1.0, 0.0, 0.0, 0.0


@scalar
def quat_from_euler(a1, a2, a3, i, j, k, intrinsic, degrees):
    """Quaternion of Euler angles about basis axes ``(i, j, k)`` (``k = -1``, ``j = -1``
    for shorter sequences), and a status.

    ``q = q_i q_j q_k`` (intrinsic) or ``q_k q_j q_i`` (extrinsic): products of exact
    elementary quaternions, so exact half-angle values give exact products.
    """
    if not (math.isfinite(a1) and math.isfinite(a2) and math.isfinite(a3)):
        return 0.0, 0.0, 0.0, 0.0, NONFINITE
    c, s = half_sincos(a1, degrees)
    w1, x1, y1, z1 = axis_quat(i, c, s)
    c, s = half_sincos(a2, degrees)
    w2, x2, y2, z2 = axis_quat(j, c, s)
    c, s = half_sincos(a3, degrees)
    w3, x3, y3, z3 = axis_quat(k, c, s)
    w, x, y, z = chain(w1, x1, y1, z1, w2, x2, y2, z2, w3, x3, y3, z3, intrinsic)
    return w, x, y, z, OK


@scalar
def chain(w1, x1, y1, z1, w2, x2, y2, z2, w3, x3, y3, z3, intrinsic):
    """The rotation of three successive elementary rotations, the first applied first.

    Intrinsic (about the moving axes): ``q1 q2 q3``; extrinsic (about the fixed axes):
    ``q3 q2 q1``, as column-vector matrices compose.
    """
    if intrinsic:
        w, x, y, z = multiply(w1, x1, y1, z1, w2, x2, y2, z2)
        return multiply(w, x, y, z, w3, x3, y3, z3)
    w, x, y, z = multiply(w3, x3, y3, z3, w2, x2, y2, z2)
    return multiply(w, x, y, z, w1, x1, y1, z1)


@scalar
def axis_angle_quat(nx, ny, nz, angle, degrees):
    c, s = half_sincos(angle, degrees)
    return c, s * nx, s * ny, s * nz


@scalar
def quat_from_davenport(a1, a2, a3, n1x, n1y, n1z, n2x, n2y, n2z, n3x, n3y, n3z, intrinsic, degrees):
    """Quaternion of Davenport angles about unit axes ``n1, n2, n3``, and a status."""
    if not (math.isfinite(a1) and math.isfinite(a2) and math.isfinite(a3)):
        return 0.0, 0.0, 0.0, 0.0, NONFINITE
    w1, x1, y1, z1 = axis_angle_quat(n1x, n1y, n1z, a1, degrees)
    w2, x2, y2, z2 = axis_angle_quat(n2x, n2y, n2z, a2, degrees)
    w3, x3, y3, z3 = axis_angle_quat(n3x, n3y, n3z, a3, degrees)
    w, x, y, z = chain(w1, x1, y1, z1, w2, x2, y2, z2, w3, x3, y3, z3, intrinsic)
    return w, x, y, z, OK


@scalar
def double_angle(y, x):
    """``2 atan2(y, x)`` reduced to (-pi, pi], as one ``atan2`` (no rounding of a 2 pi shift)."""
    t = atan2(2.0 * x * y, (x - y) * (x + y))
    return math.pi if t == -math.pi else t


@scalar(inline=True)
def middle_angle(a, b, c, d, lam, flip_middle, lock_tol):
    """The middle angle ``2 atan2(|c + id|, |a + ib|) - lam`` (negated if ``flip_middle``), and
    whether the rotation is within ``lock_tol`` of gimbal lock: ``tan(distance / 2) <= lock_tol / 2``."""
    hab = math.sqrt(a * a + b * b)
    hcd = math.sqrt(c * c + d * d)
    middle = 2.0 * atan2_nonneg(hcd, hab) - lam
    if flip_middle:
        middle = -middle
    return middle, min(hab, hcd) <= 0.5 * lock_tol * max(hab, hcd)


@scalar(inline=True)
def first_angle(a, b, c, d):
    """``t1 = arg((a + ib) conj(c + id))`` in (-pi, pi]."""
    t = atan2(b * c - a * d, a * c + b * d)
    return math.pi if t == -math.pi else t


@scalar(inline=True)
def third_angle(a, b, c, d, sign3):
    """``t3 = sign3 arg((a + ib)(c + id))`` in (-pi, pi]."""
    t = atan2(b * c + a * d, a * c - b * d)
    if t == -math.pi:
        t = math.pi
    t = sign3 * t
    return math.pi if t == -math.pi else t


@scalar
def locked_angles(a, b, c, d, sign3, intrinsic):
    """``(t1, t3)`` at gimbal lock: the third angle in the caller's order is 0."""
    if math.sqrt(c * c + d * d) <= math.sqrt(a * a + b * b):
        # only (t1 + t3) / 2 = atan2(b, a) is determined
        if intrinsic:
            t1, t3 = 0.0, sign3 * double_angle(b, a)
        else:
            t1, t3 = double_angle(b, a), 0.0
    elif intrinsic:
        # only (t3 - t1) / 2 = atan2(d, c) is determined
        t1, t3 = 0.0, sign3 * double_angle(d, c)
    else:
        t1, t3 = -double_angle(d, c), 0.0
    if t1 == -math.pi:
        t1 = math.pi
    if t3 == -math.pi:
        t3 = math.pi
    return t1, t3


@scalar
def in_caller_order(t1, t2, t3, intrinsic, scale):
    """Angles of the extrinsic form ``(t1, t2, t3)`` in the caller's order, times ``scale``."""
    if intrinsic:
        return t3 * scale, t2 * scale, t1 * scale
    return t1 * scale, t2 * scale, t3 * scale


@scalar
def angles_from_abcd(a, b, c, d, lam, sign3, flip_middle, intrinsic, scale, lock_tol):
    """Angles ``(first, middle, third)`` in the caller's order from the paper's ``a, b, c, d``,
    and whether the rotation is within ``lock_tol`` of gimbal lock.

    For the extrinsic proper sequence ``(i, j, i)``, ``a + ib = cos(t2/2) e^{i (t1 + t3)/2}``
    and ``c + id = sin(t2/2) e^{i (t3 - t1)/2}`` (Bernardes & Viollet 2022, Sect. 2), so

    * ``t2 = 2 atan2(|c + id|, |a + ib|)``, accurate for every ``t2`` (``acos`` is not);
    * ``t1 = arg((a + ib) conj(c + id))`` and ``t3 = arg((a + ib)(c + id))``, each one
      ``atan2`` already in (-pi, pi], with no 2 pi shift to round.

    Near lock one of ``|a + ib|``, ``|c + id|`` is tiny and the angle it carries is
    inaccurate, but it is weighted by that same tiny factor in the rotation, so the
    triple still reproduces the rotation to rounding. Only when
    ``tan(distance / 2) <= lock_tol / 2`` is the split not determined; then the third
    angle (in the caller's order) is set to 0 and the first carries the whole rotation
    about the locked axis. Tait-Bryan and Davenport sequences reach this form through a
    rotation of the quaternion by ``lam`` about the middle axis (``t2 = t2' - lam``).

    Each step is its own small function holding one ``atan2``, inlined into the loops
    (``inline=True``: LLVM's own inliner leaves them as calls, and a loop left with a
    call does not vectorise; see :func:`euler_from_quat_rows`).
    """
    middle, locked = middle_angle(a, b, c, d, lam, flip_middle, lock_tol)
    if locked:
        t1, t3 = locked_angles(a, b, c, d, sign3, intrinsic)
    else:
        t1, t3 = first_angle(a, b, c, d), third_angle(a, b, c, d, sign3)
    u1, u2, u3 = in_caller_order(t1, middle, t3, intrinsic, scale)
    return u1, u2, u3, locked


@scalar
def pick(x, y, z, axis):
    """``(x, y, z)[axis]``, written as selects: a tuple indexed at run time stops a loop
    from vectorising."""
    if axis == 0:
        return x
    return y if axis == 1 else z


@scalar
def euler_abcd(w, x, y, z, i, j, k):
    """The paper's ``a, b, c, d`` and ``lam, sign3`` for the extrinsic basis sequence ``(i, j, k)``.

    Proper (``k == i``): ``a, b, c, d = w, q_i, q_j, e q_m`` with ``m`` the unused axis and
    ``e = +-1`` the sign of the permutation ``(i, j, m)``. Tait-Bryan: the quaternion is
    first rotated by pi/2 about ``e_j``; up to a common factor 1/sqrt(2), which ``atan2``
    ignores, that is ``a, b, c, d = w - q_j, q_i + e q_k, w + q_j, e q_k - q_i``, exact
    sums and differences, with ``t2 = t2' - pi/2`` and ``t3 = e t3'``.
    """
    proper = k == i
    m = 3 - i - j if proper else k
    e = 1.0 if (j - i) % 3 == 1 else -1.0
    vi, vj, vm = pick(x, y, z, i), pick(x, y, z, j), pick(x, y, z, m)
    if proper:
        return w, vi, vj, e * vm, 0.0, 1.0
    return w - vj, vi + e * vm, w + vj, e * vm - vi, _HALF_PI, e


@scalar
def euler_from_quat(w, x, y, z, i, j, k, intrinsic, scale, lock_tol):
    """Euler angles about basis axes ``(i, j, k)`` in the caller's order, and the lock flag."""
    if intrinsic:
        i, k = k, i
    a, b, c, d, lam, sign3 = euler_abcd(w, x, y, z, i, j, k)
    return angles_from_abcd(a, b, c, d, lam, sign3, False, intrinsic, scale, lock_tol)


@scalar
def davenport_abcd(w, x, y, z, n1x, n1y, n1z, n2x, n2y, n2z, lam):
    """``a, b, c, d`` for unit axes ``n1 -> n2`` (extrinsic order) and ``lam`` in [0, pi].

    The quaternion is rotated by ``lam`` about ``n2`` and projected on ``n1``, ``n2`` and
    ``n1 x n2`` (Shuster & Markley, "Generalization of the Euler angles", J. Astronaut.
    Sci. 51(2), 2003; the quaternion form of Bernardes & Viollet 2022, Sect. 3).
    """
    cl, sl = math.cos(0.5 * lam), math.sin(0.5 * lam)
    pw, px, py, pz = multiply(cl, sl * n2x, sl * n2y, sl * n2z, w, x, y, z)
    cx = n1y * n2z - n1z * n2y
    cy = n1z * n2x - n1x * n2z
    cz = n1x * n2y - n1y * n2x
    return (
        pw,
        px * n1x + py * n1y + pz * n1z,
        px * n2x + py * n2y + pz * n2z,
        px * cx + py * cy + pz * cz,
    )


@scalar
def davenport_from_quat(
    w, x, y, z, n1x, n1y, n1z, n2x, n2y, n2z, lam, flip, intrinsic, scale, lock_tol
):
    """Davenport angles in the caller's order and the lock flag; ``n1, n2`` and ``lam``
    are already in extrinsic order, with ``n2`` negated and ``flip`` set when the signed
    angle from ``n1`` to ``n3`` is negative."""
    a, b, c, d = davenport_abcd(w, x, y, z, n1x, n1y, n1z, n2x, n2y, n2z, lam)
    return angles_from_abcd(a, b, c, d, lam, 1.0, flip, intrinsic, scale, lock_tol)


@scalar
def lock_distance(a, b, c, d):
    """Angle in [0, pi/2] between the middle angle and the nearest singular value."""
    hab = math.sqrt(a * a + b * b)
    hcd = math.sqrt(c * c + d * d)
    return 2.0 * atan2_nonneg(min(hab, hcd), max(hab, hcd))


@scalar
def euler_lock_distance(w, x, y, z, i, j, k, intrinsic):
    if intrinsic:
        i, k = k, i
    a, b, c, d, lam, sign3 = euler_abcd(w, x, y, z, i, j, k)
    return lock_distance(a, b, c, d)


@scalar
def nearest_equivalent(t1, t2, t3, h1, h2, h3, proper, sign3, half, lock_tol):
    """Of the triples equal as rotations to ``(t1, t2, t3)``, the one nearest to ``(h1, h2, h3)``.

    The equivalents of a basis-axis Euler triple are its 2 pi shifts and those of
    ``(t1 + pi, -t2, t3 + pi)`` (proper) or ``(t1 + pi, pi - t2, t3 + pi)`` (Tait-Bryan);
    ``half`` is pi, or 180 for degrees. Within ``lock_tol`` of gimbal lock the rotation
    only fixes ``t1 - s t3`` for a sign ``s``, and the point of that line nearest the
    hint is returned.
    """
    period = 2.0 * half
    m = t2 - period * round(t2 / period)
    if proper:
        at_zero = abs(m) <= lock_tol
        locked = at_zero or half - abs(m) <= lock_tol
    else:
        at_zero = abs(m + 0.5 * half) <= lock_tol
        locked = at_zero or abs(m - 0.5 * half) <= lock_tol
    if locked:
        s = -sign3 if at_zero else sign3
        u2 = t2 + period * round((h2 - t2) / period)
        u1 = t1 + period * round(((h1 - t1) - s * (h3 - t3)) / period)
        delta = 0.5 * ((h1 - u1) + s * (h3 - t3))
        return u1 + delta, u2, t3 + s * delta
    best1, best2, best3, best = t1, t2, t3, math.inf
    for alt in range(2):
        a1, a2, a3 = t1, t2, t3
        if alt == 1:
            a1, a3 = t1 + half, t3 + half
            a2 = -t2 if proper else half - t2
        a1 += period * round((h1 - a1) / period)
        a2 += period * round((h2 - a2) / period)
        a3 += period * round((h3 - a3) / period)
        dist = (a1 - h1) ** 2 + (a2 - h2) ** 2 + (a3 - h3) ** 2
        if dist < best:
            best1, best2, best3, best = a1, a2, a3, dist
    return best1, best2, best3


quat_from_euler_rows = rows(quat_from_euler, (3,), (4,), status=True, params=('i', 'j', 'k', 'intrinsic', 'degrees'))


@kernel
def quat_from_davenport_rows(angles, out, n, intrinsic, degrees):
    """Index of the first non-finite row, or -1; ``n`` holds the unit axes as rows."""
    for r in range(angles.shape[0]):
        w, x, y, z, status = quat_from_davenport(
            angles[r, 0], angles[r, 1], angles[r, 2],
            n[0, 0], n[0, 1], n[0, 2], n[1, 0], n[1, 1], n[1, 2], n[2, 0], n[2, 1], n[2, 2],
            intrinsic, degrees,
        )  # fmt: skip
        if status != OK:
            return r
        out[r, 0] = w
        out[r, 1] = x
        out[r, 2] = y
        out[r, 3] = z
    return -1


@kernel
def euler_from_quat_rows(q, out, i, j, k, intrinsic, scale, lock_tol):
    """Angles of each row into ``out`` (C-contiguous); the number of rows at gimbal lock.

    The first pass takes every row as unlocked and only flags the locked ones: its body
    is then free of branches (the axes are loop-invariant selects), so it vectorises.
    The second pass redoes the flagged rows with :func:`euler_from_quat`, lock rule included.
    The flat views give the loads and stores constant strides, which vectorising needs.
    """
    n = q.shape[0]
    flat, angles = q.ravel(), out.reshape(-1)
    flags = np.empty(n, np.bool_)
    ei, ek = (k, i) if intrinsic else (i, k)
    locked = 0
    for r in range(n):
        w, x, y, z = flat[4 * r], flat[4 * r + 1], flat[4 * r + 2], flat[4 * r + 3]
        a, b, c, d, lam, sign3 = euler_abcd(w, x, y, z, ei, j, ek)
        middle, lk = middle_angle(a, b, c, d, lam, False, lock_tol)
        t1, t3 = first_angle(a, b, c, d), third_angle(a, b, c, d, sign3)
        t1, t2, t3 = in_caller_order(t1, middle, t3, intrinsic, scale)
        angles[3 * r] = t1
        angles[3 * r + 1] = t2
        angles[3 * r + 2] = t3
        flags[r] = lk
        locked += lk
    if locked:
        for r in range(n):
            if flags[r]:
                t1, t2, t3, lk = euler_from_quat(q[r, 0], q[r, 1], q[r, 2], q[r, 3], i, j, k, intrinsic, scale, lock_tol)
                out[r, 0] = t1
                out[r, 1] = t2
                out[r, 2] = t3
    return locked


@kernel
def davenport_from_quat_rows(q, out, n1, n2, lam, flip, intrinsic, scale, lock_tol):
    """Davenport angles of each row into ``out``; the number of rows at gimbal lock."""
    locked = 0
    for r in range(q.shape[0]):
        t1, t2, t3, lk = davenport_from_quat(
            q[r, 0], q[r, 1], q[r, 2], q[r, 3],
            n1[0], n1[1], n1[2], n2[0], n2[1], n2[2], lam, flip, intrinsic, scale, lock_tol,
        )  # fmt: skip
        out[r, 0] = t1
        out[r, 1] = t2
        out[r, 2] = t3
        locked += lk
    return locked


euler_lock_distance_rows = rows(euler_lock_distance, (4,), (0,), params=('i', 'j', 'k', 'intrinsic'))


nearest_rows = rows(nearest_equivalent, (3, 3), (3,), params=('proper', 'sign3', 'half', 'lock_tol'))


@kernel
def unwrap_rows(t, out, length, proper, sign3, half, lock_tol):
    """Each run of ``length`` rows made continuous: every row the equivalent nearest the last."""
    for r in range(t.shape[0]):
        if r % length == 0:
            out[r, 0] = t[r, 0]
            out[r, 1] = t[r, 1]
            out[r, 2] = t[r, 2]
        else:
            a, b, c = nearest_equivalent(
                t[r, 0], t[r, 1], t[r, 2], out[r - 1, 0], out[r - 1, 1], out[r - 1, 2],
                proper, sign3, half, lock_tol,
            )  # fmt: skip
            out[r, 0] = a
            out[r, 1] = b
            out[r, 2] = c
