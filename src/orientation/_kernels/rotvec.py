"""Rotation vector, axis/angle and modified Rodrigues parameter kernels.

All exporters first pick the quaternion with ``w >= 0``, so angles lie in [0, pi] and
MRPs have norm at most 1 (the "shortest" set).
"""

from __future__ import annotations

import math

import numpy as np

from . import kernel, rows, scalar
from .quaternion import _N2_MAX, _N2_MIN, _WIDTH_ERROR, norm3, norm3_exact, norm3_split, unit3
from .status import NONFINITE, OK, OVERFLOW, ZERO
from .trig import atan2_nonneg, sincos


@scalar
def quat_from_axis_angle(ax, ay, az, angle):
    """Quaternion of a rotation by ``angle`` about ``axis`` (normalised here); a status."""
    if not (math.isfinite(ax) and math.isfinite(ay) and math.isfinite(az) and math.isfinite(angle)):
        return 0.0, 0.0, 0.0, 0.0, NONFINITE
    ux, uy, uz = unit3(ax, ay, az)
    if ux == 0.0 and uy == 0.0 and uz == 0.0:
        return 0.0, 0.0, 0.0, 0.0, ZERO
    h = 0.5 * angle
    s = math.sin(h)
    return math.cos(h), s * ux, s * uy, s * uz, OK


# Above this angle the rounding of the norm, d = t_lo / 2 <= t eps / 4, is too large for
# the first-order terms of :func:`quat_from_rotvec`: the neglected d^2 / 2 exceeds eps / 32
# there (from 1e15 rad it exceeds 1, and the quaternion's norm goes with it).
FIRST_ORDER_MAX = 2.0**26


@scalar(inline=True)
def quat_from_rotvec(x, y, z):
    """Quaternion of the rotation vector ``theta n``: ``(cos(theta/2), sin(theta/2) n)``.

    ``sin(theta/2) / theta`` is evaluated directly: it has no cancellation, and the only
    special point is theta = 0 exactly, where its limit is 1/2. The angle is
    ``theta = t + t_lo`` (:func:`.quaternion.norm3_split`); with ``h = t/2`` and ``d = t_lo/2``,
    first-order Taylor terms give ``cos(h + d) = cos h - d sin h``,
    ``sin(h + d) = sin h + d cos h`` and ``1/theta = (1 - t_lo/t) / t``, whose neglected
    terms are of order ``d^2 < (theta eps)^2``; above :data:`FIRST_ORDER_MAX` rad, where
    that is no longer small, ``d`` is added by the angle sum formulas instead.
    """
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return 0.0, 0.0, 0.0, 0.0, NONFINITE
    w, a, b, c, common = quat_from_rotvec_common(x, y, z)
    if common:
        return w, a, b, c, OK
    # squares beyond the float range, or a half angle beyond SINCOS_MAX: libm's sin and cos
    t, t_lo, rel = norm3_split(x, y, z)
    if not t > 0.0:
        return 1.0, 0.5 * x, 0.5 * y, 0.5 * z, OK
    if t == math.inf:
        return 0.0, 0.0, 0.0, 0.0, OVERFLOW
    h = 0.5 * t
    sn, c = math.sin(h), math.cos(h)
    if t > FIRST_ORDER_MAX:
        # the half angle's rounding d = t_lo / 2 is added exactly, by the angle sum
        # formulas, so the result stays a unit quaternion whatever its size
        d = 0.5 * t_lo
        sd, cd = math.sin(d), math.cos(d)
        sn, c = sn * cd + c * sd, c * cd - sn * sd
        t_lo = 0.0
    w, a, b, c = _rotvec_combine(x, y, z, t, t_lo, rel, sn, c)
    return w, a, b, c, OK


@scalar(inline=True)
def _rotvec_combine(x, y, z, t, t_lo, rel, sn, c):
    """The quaternion from ``sin`` and ``cos`` of ``t/2``, the angle's ``t_lo`` and
    ``rel = t_lo / t``."""
    d = 0.5 * t_lo
    s = (sn + (d * c - sn * rel)) / t
    return c - d * sn, s * x, s * y, s * z


@scalar(inline=True)
def quat_from_rotvec_common(x, y, z):
    """:func:`quat_from_rotvec` for the common rows, without a branch, and whether the row
    was one: a norm whose squares neither overflow nor underflow (so also finite and
    nonzero) and a half angle within :data:`trig.SINCOS_MAX`. Other rows need
    :func:`quat_from_rotvec` itself."""
    t, t_lo, s, rel = norm3_exact(x, y, z)
    common = (s >= _N2_MIN) & (s <= _N2_MAX)
    t = t if common else 1.0  # other rows are redone by the caller; no division by 0 here
    sn, c, exact = sincos(0.5 * t)
    w, a, b, cc = _rotvec_combine(x, y, z, t, t_lo, rel, sn, c)
    return w, a, b, cc, common & exact


@scalar(inline=True)
def axis_angle_from_quat(w, x, y, z):
    """Unit axis and angle in [0, pi]; the identity gets the x axis."""
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    s = norm3(x, y, z)
    if s == 0.0:
        return 1.0, 0.0, 0.0, 0.0
    return x / s, y / s, z / s, 2.0 * atan2_nonneg(s, w)


@scalar(inline=True)
def rotvec_from_quat(w, x, y, z):
    """Rotation vector ``theta n`` with theta in [0, pi].

    ``theta / sin(theta/2) = 2 atan2(s, w) / s`` with ``s = |v|``: no cancellation for
    any s > 0, and the limit 2/w = 2 at s = 0.
    """
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    s, s_lo, _ = norm3_split(x, y, z)
    if not s > 0.0:
        return 2.0 * x, 2.0 * y, 2.0 * z
    # The norm's rounding error s_lo changes the angle by s_lo w / (s^2 + w^2) and the
    # divisor by s_lo / s (first-order Taylor terms, see quat_from_rotvec): near pi the
    # angle barely moves while the division by s would carry s_lo / s into every component.
    a = atan2_nonneg(s, w)
    k = 2.0 * (a + s_lo * (w / (s * s + w * w) - a / s)) / s
    return k * x, k * y, k * z


@scalar
def quat_from_mrp(x, y, z):
    """Quaternion of modified Rodrigues parameters ``p = n tan(theta/4)``.

    ``q = ((1 - |p|^2), 2p) / (1 + |p|^2)`` (Shuster, "A survey of attitude
    representations", J. Astronaut. Sci. 41(4), 1993, eq. 253). Where ``|p|^2`` would
    overflow, the shadow set ``-p / |p|^2`` (the same rotation) is used instead.
    """
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return 0.0, 0.0, 0.0, 0.0, NONFINITE
    n = norm3(x, y, z)
    if n > 1e150:
        x, y, z = -x / n / n, -y / n / n, -z / n / n
        n = 1.0 / n
    p2 = n * n
    d = 1.0 / (1.0 + p2)
    return (1.0 - p2) * d, 2.0 * x * d, 2.0 * y * d, 2.0 * z * d, OK


@scalar
def mrp_from_quat(w, x, y, z):
    """Modified Rodrigues parameters ``v / (1 + w)`` with ``w >= 0`` (norm at most 1)."""
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    d = 1.0 / (1.0 + w)
    return x * d, y * d, z * d


quat_from_axis_angle_rows = rows(quat_from_axis_angle, (3, 0), (4,), status=True)


@kernel
def quat_from_rotvec_rows(v, out):
    """Index of the first invalid row, or -1.

    A first pass, free of branches and early exits and with constant strides (flat views),
    so that it vectorises, converts the common rows (:func:`quat_from_rotvec_common`) and
    flags the others; a second pass converts the flagged ones with
    :func:`quat_from_rotvec`, which also reports invalid rows (skipped when the first
    pass counted none).
    """
    if v.shape[1] != 3 or out.shape[1] != 4:
        raise ValueError(_WIDTH_ERROR)
    n = v.shape[0]
    flat, q = v.ravel(), out.reshape(-1)
    common = np.empty(n, np.bool_)
    others = 0
    for r in range(n):
        w, x, y, z, ok = quat_from_rotvec_common(flat[3 * r], flat[3 * r + 1], flat[3 * r + 2])
        q[4 * r] = w
        q[4 * r + 1] = x
        q[4 * r + 2] = y
        q[4 * r + 3] = z
        common[r] = ok
        others += 0 if ok else 1
    if others == 0:
        return -1
    for r in range(n):
        if not common[r]:
            w, x, y, z, status = quat_from_rotvec(v[r, 0], v[r, 1], v[r, 2])
            if status != OK:
                return r
            out[r, 0] = w
            out[r, 1] = x
            out[r, 2] = y
            out[r, 3] = z
    return -1


quat_from_mrp_rows = rows(quat_from_mrp, (3,), (4,), status=True)


axis_angle_from_quat_rows = rows(axis_angle_from_quat, (4,), (3, 0))


rotvec_from_quat_rows = rows(rotvec_from_quat, (4,), (3,))


mrp_from_quat_rows = rows(mrp_from_quat, (4,), (3,))
