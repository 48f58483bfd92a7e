"""Rotation vectors, axis/angle pairs and modified Rodrigues parameters on arrays of any
array-API library: the formulas of :mod:`orientation._kernels.rotvec`, branch-free.

Exporters pick the ``w >= 0`` quaternion (angles in [0, pi], MRP norms at most 1), by a
sign selected with ``where``. Same names, arguments and results as
:mod:`orientation.functional.rotvec`.

Gradients: every map here is smooth where the rotation is (the exponential at 0 and the
logarithm at the identity included: their ``sin(theta/2)/theta`` and
``atan2(s, w)/s`` are series in ``theta^2`` there, selected by the double ``where``).
Where no gradient exists the value returned is finite and documented: the axis of the
identity (any axis serves; the x axis is returned, with gradient 0) and its angle (the
cone ``|v|``: gradient 0, the least-norm subgradient); at an exact half turn
(``w = 0``) the rotation vector jumps from ``pi n`` to ``-pi n``, and the gradient is
the one-sided one of the ``w >= 0`` side.
"""

from __future__ import annotations

import math
from typing import Any

from .._backend import (
    asarray_like, check, check_rows, eps, horner, is_lazy, is_torch, namespace, parts, poison, row_text, safe_norm,
    sign_nonneg, sqrt_where, where_text,
)  # fmt: skip
from ._ops import parts as components
from ._ops import stack
from .quaternion import atan2_over

__all__ = ["quat_from_rotvec", "rotvec_from_quat", "quat_from_axis_angle", "axis_angle_from_quat",
           "quat_from_mrp", "mrp_from_quat"]  # fmt: skip


def _finite(xp: Any, a: Any, what: str) -> Any:
    cs = parts(a, 3)
    bad = ~xp.isfinite(cs[0] + cs[1] + cs[2])
    check(a, bad, lambda i: f"{what}{where_text(i)} is not finite (contains NaN or infinity): got {row_text(a, i, 1)}")
    return bad


def quat_from_rotvec(v: Any) -> Any:
    """Unit quaternions ``(cos(theta/2), v sin(theta/2)/theta)`` of rotation vectors;
    ValueError (eager) or NaN (traced) for non-finite ones or norms beyond the float range.

    ``sin(h)/h`` and ``cos h`` of the half angle ``h`` are series in ``h^2`` below
    ``h^2 < 1e-4`` (4 terms each: the first neglected is below 1e-21 there). Above it, in
    float64, the angle is ``t + t_lo`` (:func:`_norm_error`) and its rounding ``d = t_lo / 2`` enters by
    the first-order terms of the kernel (:func:`orientation._kernels.rotvec.quat_from_rotvec`):
    ``cos(h + d) = cos h - d sin h``, ``sin(h + d) / (t + t_lo) = (sin h + d cos h - sin h
    t_lo / t) / t``."""
    xp = namespace(v)
    cs = components(v, 3)
    ps = [c * c for c in cs]
    s1 = ps[0] + ps[1]
    t2 = s1 + ps[2]

    def message(i: Any) -> str:
        row = v[i + (...,)] if i else v
        finite = bool(xp.all(xp.isfinite(row)))
        what = "has a norm beyond the float range" if finite else "is not finite (contains NaN or infinity)"
        return f"rotation vector{where_text(i)} {what}: got {row_text(v, i, 1)}"

    lazy = is_lazy(v)
    if lazy:
        bad, series = check_rows(xp, True, v, t2, message), True
    else:
        # eager: one sum tells whether every vector is finite, and the least |v|^2 whether
        # any needs the series (most batches none: the series and their selection are
        # then skipped, to the same bits). Not both from one aminmax: JAX's max and min on
        # the CPU ignore a NaN among 4096 entries or more (jax 0.10.2)
        bad = check_rows(xp, False, v, t2, message)
        # (a test, not a value to differentiate: torch warns at a number read from a
        # tensor that requires its gradient)
        lo = xp.min(t2.detach() if is_torch(xp) else t2) if math.prod(t2.shape) else math.inf
        series = 0.25 * float(lo) < _HALF_SERIES
    h2 = 0.25 * t2 if series else None
    small = h2 < _HALF_SERIES if series else None
    t = sqrt_where(xp, small, t2) if series else xp.sqrt(t2)
    h = 0.5 * t
    sn, co = xp.sin(h), xp.cos(h)
    if eps(t) > 1e-10:
        # float32: the angle rounded once (2.3 eps worst against 0.94 with the correction,
        # which costs four times the conversion at 10^6 rows)
        k, c = sn / t, co
    else:
        d, rel = _norm_error(xp, cs, ps, s1, t2, t, small)
        k, c = (sn + (d * co - sn * rel)) / t, co - d * sn
    if series:
        k = xp.where(small, 0.5 * horner(h2, _SINC4), k)
        c = xp.where(small, horner(h2, _COS4), c)
    return poison(xp, bad, stack(xp, [c, k * cs[0], k * cs[1], k * cs[2]]))


_HALF_SERIES = 1e-4
_SINC4 = (1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0)
_COS4 = (1.0, -0.5, 1.0 / 24.0, -1.0 / 720.0)
_FIRST_ORDER_MAX = 2.0**26
"""Above this angle the first-order correction is dropped, as in the kernel
(``_kernels.rotvec.FIRST_ORDER_MAX``: its neglected ``d^2 / 2`` exceeds eps / 32)."""


def _norm_error(xp: Any, cs: list[Any], ps: list[Any], s1: Any, s: Any, t: Any, small: Any) -> tuple[Any, Any]:
    """``(t_lo / 2, t_lo / t)`` with ``t_lo`` the rounding error of the norm ``t`` of the
    vector of components ``cs`` (squares ``ps``, ``s1 = p0 + p1``, ``s = s1 + p2``):
    ``|v| = t + t_lo`` to about eps^2 relative (the kernel's
    ``_kernels.quaternion.norm3_exact``, without fma). Rounded once, ``|v|`` is off by up
    to ``|v| eps`` (3 eps of rotation at 2 pi). The squares are split exactly by Veltkamp's
    splitting (Dekker 1971, "A floating-point technique for extending the available
    precision", Numer. Math. 18: ``x = hi + lo``, ``hi`` of half the digits, so ``hi^2`` and
    ``hi lo`` are exact), summed with Knuth's TwoSum (TAOCP vol. 2, 4.2.2, Theorem B), and
    ``s - t^2`` is found the same way (exact by Sterbenz: ``t^2`` is within a factor 2 of
    ``s``). The correction is a constant for differentiation (its derivative is 0
    analytically, and computing it costs the backward pass); it is 0 where ``small``
    (the series serve there, and squares may underflow; None: no row is small) and above
    :data:`_FIRST_ORDER_MAX`. A compiler that contracts ``a b - c`` into an fma (the C++
    kernels of ``torch.compile`` may) makes the split inexact and the correction only
    approximate; eager operations are each rounded (tests/test_xp_accuracy.py measures
    eager torch and JAX)."""
    cs, t = [_constant(xp, c) for c in cs], _constant(xp, t)
    p0, p1, p2 = (_constant(xp, p) for p in ps)
    s1, s = _constant(xp, s1), _constant(xp, s)
    split = 134217729.0  # 2^27 + 1: float64
    e = []
    for c, p in zip(cs, (p0, p1, p2)):  # the squares' rounding errors
        u = c * split
        hi = u - (u - c)
        e.append((hi * hi - p) + (c - hi) * (hi + c))
    b1 = s1 - p0
    b2 = s - s1
    e = (e[0] + e[1] + e[2]) + ((p0 - (s1 - b1)) + (p1 - b1)) + ((s1 - (s - b2)) + (p2 - b2))
    u = t * split
    th = u - (u - t)
    r = ((s - th * th) - (t - th) * (th + t) + e) / (t * t)
    far = t > _FIRST_ORDER_MAX
    r = xp.where(far if small is None else small | far, xp.zeros_like(r), 0.5 * r)
    return r * t * 0.5, r


def _constant(xp: Any, a: Any) -> Any:
    """``a`` without a derivative (for terms whose derivative is 0 analytically)."""
    if is_torch(xp):
        return a.detach()
    if getattr(xp, "__name__", "").startswith("jax"):
        import jax

        return jax.lax.stop_gradient(a)
    return a

def rotvec_from_quat(q: Any) -> Any:
    """Rotation vectors ``2 atan2(|v|, w) / |v| v`` (``w >= 0``), angle in [0, pi]."""
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    g = sign_nonneg(xp, w)
    w, x, y, z = w * g, x * g, y * g, z * g
    k = 2.0 * atan2_over(xp, x * x + y * y + z * z, w)
    return stack(xp, [k * x, k * y, k * z])


def quat_from_axis_angle(axis: Any, angle: Any) -> Any:
    """Unit quaternions of rotations by ``angle`` ``(...)`` about ``axis`` ``(..., 3)``
    (normalised here); ValueError (eager) or NaN for a zero or non-finite axis."""
    xp = namespace(axis, angle)
    angle = asarray_like(xp, angle, axis)
    ax, ay, az = parts(axis, 3)
    n2 = ax * ax + ay * ay + az * az
    bad = ~((n2 > 0.0) & xp.isfinite(n2) & xp.isfinite(angle))

    def message(i: Any) -> str:
        return f"axis{where_text(i)} is zero or not finite: got {row_text(axis, i, 1)}"

    check(axis, bad, message)
    r = 1.0 / xp.sqrt(xp.where(bad, xp.ones_like(n2), n2))
    h = 0.5 * angle
    s = xp.sin(h) * r
    return poison(xp, bad, stack(xp, [xp.cos(h), s * ax, s * ay, s * az]))


def axis_angle_from_quat(q: Any) -> tuple[Any, Any]:
    """Unit axes ``(..., 3)`` and angles ``(...)`` in [0, pi]; the identity gets the x
    axis (gradient 0 there: no axis is preferred)."""
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    g = sign_nonneg(xp, w)
    w, x, y, z = w * g, x * g, y * g, z * g
    s2 = x * x + y * y + z * z
    zero = s2 <= 0.0
    s = safe_norm(xp, s2)
    r = 1.0 / xp.where(zero, xp.ones_like(s), s)
    zeros = xp.zeros_like(x)
    axis = stack(xp, [xp.where(zero, xp.ones_like(x), x * r), xp.where(zero, zeros, y * r), xp.where(zero, zeros, z * r)])
    return axis, 2.0 * xp.atan2(s, w)


def quat_from_mrp(p: Any) -> Any:
    """Unit quaternions ``((1 - |p|^2), 2p) / (1 + |p|^2)`` of MRPs (Shuster 1993,
    eq. 253); the shadow set ``-p / |p|^2`` where ``|p| > 1`` (the same rotation), so
    the squares of large MRPs do not overflow."""
    xp = namespace(p)
    bad = _finite(xp, p, "MRP")
    x, y, z = parts(p, 3)
    n2 = x * x + y * y + z * z
    shadow = n2 > 1.0
    k = xp.where(shadow, -1.0 / xp.where(shadow, n2, xp.ones_like(n2)), xp.ones_like(n2))
    x, y, z = x * k, y * k, z * k
    n2 = xp.where(shadow, 1.0 / xp.where(shadow, n2, xp.ones_like(n2)), n2)
    d = 1.0 / (1.0 + n2)
    return poison(xp, bad, stack(xp, [(1.0 - n2) * d, 2.0 * x * d, 2.0 * y * d, 2.0 * z * d]))


def mrp_from_quat(q: Any) -> Any:
    """MRPs ``v / (1 + w)`` with ``w >= 0`` (norm at most 1)."""
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    g = sign_nonneg(xp, w)
    d = g / (1.0 + w * g)
    return stack(xp, [x * d, y * d, z * d])
