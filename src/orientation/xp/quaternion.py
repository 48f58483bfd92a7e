"""Quaternion algebra on arrays of any array-API library, scalar-first ``(w, x, y, z)``,
Hamilton's product: the formulas of :mod:`orientation._kernels.quaternion`, written
branch-free (``where``) so that they trace, compile and differentiate.

Same names, arguments and results as :mod:`orientation.functional.quaternion`.
"""

from __future__ import annotations

import math
from typing import Any

from .._backend import (
    batch_shape, check, check_rows, eps, extremes, horner, is_lazy, is_torch, namespace, parts, poison, row_text, safe_norm,
    require, sqrt_where, stack, sum_last, where_text,
)  # fmt: skip
from ._ops import cat, cross, floor, recip

__all__ = [
    "quat_normalize", "xyzw_from_quat", "quat_dot", "quat_multiply", "quat_compose", "quat_conjugate",
    "quat_rotate", "quat_angle", "quat_canonical", "quat_largest_positive", "quat_norm", "quat_exp", "quat_log",
    "multiply", "norm2",
]  # fmt: skip

# squared norms in [_N2_MIN, _N2_MAX] neither overflow nor underflow harmfully (as the kernels)
_N2_MIN = 1e-300
_N2_MAX = 1e300
_N2_MIN32 = 1e-36
_N2_MAX32 = 1e36


def norm2(cs: list[Any]) -> Any:
    s = cs[0] * cs[0]
    for c in cs[1:]:
        s = s + c * c
    return s


def multiply(a: list[Any], b: list[Any]) -> list[Any]:
    """Hamilton product of component lists ``(w, x, y, z)``."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]


def _bad_quat_text(q: Any, n2: Any) -> Any:
    def message(index: Any) -> str:
        row = q[index + (...,)] if index else q
        zero = not bool(namespace(row).any(row != 0.0))
        what = "is zero" if zero else "is not finite (contains NaN or infinity)"
        return f"quaternion{where_text(index)} {what}: got {row_text(q, index, 1)}"

    return message


def quat_normalize(q: Any, *, scalar_first: bool = True) -> Any:
    """Unit quaternions ``q / |q|``; ValueError (eager) or NaN (traced) for zero or
    non-finite ones. ``scalar_first=False`` reads ``(x, y, z, w)``."""
    xp = namespace(q)
    cs = parts(q, 4)
    if not scalar_first:
        cs = [cs[3], cs[0], cs[1], cs[2]]
    n2 = norm2(cs)
    lo, hi = (_N2_MIN32, _N2_MAX32) if eps(q) > 1e-10 else (_N2_MIN, _N2_MAX)
    safe = (n2 >= lo) & (n2 <= hi)
    # outside the safe range, divide by the largest component first (as the kernel does)
    m = xp.maximum(xp.maximum(xp.abs(cs[0]), xp.abs(cs[1])), xp.maximum(xp.abs(cs[2]), xp.abs(cs[3])))
    scale = xp.where(safe | (m == 0.0), xp.ones_like(m), m)
    cs = [c / scale for c in cs]
    n2 = xp.where(safe, n2, norm2(cs))
    bad = ~((n2 > 0.0) & (n2 < math.inf))
    check(q, bad, _bad_quat_text(q, n2))
    r = 1.0 / xp.sqrt(xp.where(bad, xp.ones_like(n2), n2))
    out = stack(xp, [c * r for c in cs])
    return poison(xp, bad, out)


def xyzw_from_quat(q: Any) -> Any:
    """``(w, x, y, z)`` quaternions as ``(x, y, z, w)``."""
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    return stack(xp, [x, y, z, w])


def quat_dot(p: Any, q: Any) -> Any:
    """Euclidean dot product ``(...)`` over the last axis, broadcasting."""
    xp = namespace(p, q)
    return sum_last(xp, p * q)


def product(xp: Any, p: Any, q: Any) -> Any:
    """Hamilton product of arrays ``(..., 4)``, ``(s s' - v.v', s v' + s' v + v x v')``,
    written on whole vectors: a few large operations, as an eager library launches each
    (torch: 10-40% faster than by components). JAX arrays take :func:`multiply`'s
    components, which XLA fuses into one loop: under ``jax.jit`` at 10^6, compose took a
    third of the time of the whole-vector form, forward and backward."""
    if type(p).__module__.startswith("jax"):
        return stack(xp, multiply(parts(p, 4), parts(q, 4)))
    pw, pv = p[..., :1], p[..., 1:]
    qw, qv = q[..., :1], q[..., 1:]
    w = pw * qw - sum_last(xp, pv * qv, keepdims=True)
    v = pw * qv + qw * pv + cross(xp, pv, qv)
    return cat(xp, [w, v])


def quat_multiply(p: Any, q: Any) -> Any:
    """Hamilton product ``p q``, broadcasting, not renormalised."""
    xp = namespace(p, q)
    return product(xp, *_broadcast(xp, p, q))


def _broadcast(xp: Any, p: Any, q: Any) -> tuple[Any, Any]:
    require(p, 4)
    require(q, 4)
    if tuple(p.shape) == tuple(q.shape):
        return p, q
    shape = batch_shape((p, 1), (q, 1)) + (4,)
    return xp.broadcast_to(p, shape), xp.broadcast_to(q, shape)


def quat_compose(p: Any, q: Any) -> Any:
    """The rotation ``p q`` (``q`` first) of unit quaternions: their product, renormalised
    where ``|p q|^2`` is more than 8 eps from 1 (as the kernel: the identity composes
    bit for bit, and chains stay on the unit sphere). The renormalisation is selected
    with ``where``; its gradient is that of the formula each item took."""
    xp = namespace(p, q)
    out = product(xp, *_broadcast(xp, p, q))
    n2 = sum_last(xp, out * out, keepdims=True)
    tol = 8.0 * max(eps(p), eps(q)) if hasattr(q, "dtype") else 8.0 * eps(p)
    if not is_lazy(out) and not _off_sphere(xp, n2, tol):  # eager, none off the sphere: out as it is
        return out
    off = xp.abs(n2 - 1.0) > tol
    # the floor keeps a zero product (of invalid input) finite, value and gradient
    r = xp.where(off, recip(xp, xp.sqrt(floor(xp, n2, 1e-30))), xp.ones_like(n2))
    return out * r


def _off_sphere(xp: Any, n2: Any, tol: float) -> bool:
    """Whether some squared norm of ``n2`` is more than ``tol`` from 1 (or NaN), from its
    least and greatest (:func:`orientation._backend.extremes`): four operations fewer
    than ``any(|n2 - 1| > tol)`` (half the guard's time at N = 1000). The same test:
    ``n2 - 1`` is exact near 1, and ``1 +- tol`` are exact."""
    if math.prod(n2.shape) == 0:
        return False
    lo, hi = extremes(xp, n2)
    return not (1.0 - tol <= lo and hi <= 1.0 + tol)


def quat_conjugate(q: Any) -> Any:
    """``(w, -x, -y, -z)``."""
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    return stack(xp, [w, -x, -y, -z])


def quat_rotate(q: Any, v: Any) -> Any:
    """``q v q* / |q|^2`` as ``v + s (w (u x v) + u (u.v) - v (u.u))``, ``s = 2 / |q|^2``
    (the matrix of :func:`orientation.xp.matrix.matrix_from_quat` applied to ``v``);
    ValueError (eager) for non-finite vectors."""
    xp = namespace(q, v)
    w, x, y, z = parts(q, 4)
    vx, vy, vz = parts(v, 3)
    check_rows(xp, is_lazy(v), v, vx + vy + vz, lambda i: f"expected finite vectors, got {row_text(v, i, 1)}{where_text(i)}")
    cx = y * vz - z * vy
    cy = z * vx - x * vz
    cz = x * vy - y * vx
    d = x * vx + y * vy + z * vz
    uu = x * x + y * y + z * z
    s = 2.0 / (w * w + uu)
    return stack(xp, [
        vx + s * (w * cx + x * d - vx * uu),
        vy + s * (w * cy + y * d - vy * uu),
        vz + s * (w * cz + z * d - vz * uu),
    ])  # fmt: skip


def quat_angle(q: Any) -> Any:
    """Rotation angle ``(...)`` in [0, pi]: ``2 atan2(|v|, |w|)``.

    Gradient: where none exists (the identity, the bottom of the cone ``|v|``; and the
    half turns, where ``|w|`` has its kink) the value returned is 0 in the offending
    direction, the least-norm subgradient, never NaN.
    """
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    s = safe_norm(xp, x * x + y * y + z * z)
    return 2.0 * xp.atan2(s, xp.abs(w))


def quat_canonical(q: Any) -> Any:
    """Of ``q`` and ``-q``, the one whose first nonzero component is positive."""
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    neg = (w < 0.0) | ((w == 0.0) & ((x < 0.0) | ((x == 0.0) & ((y < 0.0) | ((y == 0.0) & (z < 0.0))))))
    k = xp.where(neg, -xp.ones_like(w), xp.ones_like(w))
    return stack(xp, [w * k, x * k, y * k, z * k])


def quat_largest_positive(q: Any) -> Any:
    """Of ``q`` and ``-q``, the one whose component largest in magnitude is positive, ties
    going to the first of (x, y, z, w): the sign scipy's ``from_matrix`` gives (the kernel's
    ``largest_positive``, its chain of comparisons as nested ``where``)."""
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    ax, ay, az, aw = xp.abs(x), xp.abs(y), xp.abs(z), xp.abs(w)
    big = xp.where(
        (ax >= ay) & (ax >= az) & (ax >= aw), x, xp.where((ay >= az) & (ay >= aw), y, xp.where(az >= aw, z, w))
    )
    k = xp.where(big < 0.0, -xp.ones_like(w), xp.ones_like(w))
    return stack(xp, [w * k, x * k, y * k, z * k])


def quat_norm(q: Any) -> Any:
    """``|q|`` ``(...)`` (gradient 0 at q = 0)."""
    xp = namespace(q)
    return safe_norm(xp, norm2(parts(q, 4)))


def quat_exp(q: Any) -> Any:
    """``e^q = e^w (cos|v|, v sin|v| / |v|)``, ``sin t / t`` by its series below
    ``t^2 < 1e-2`` (4 terms: truncation below eps/2 there)."""
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    t2 = x * x + y * y + z * z
    k, c = sinc_cos(xp, t2)
    e = xp.exp(w)
    ek = e * k
    return stack(xp, [e * c, ek * x, ek * y, ek * z])


_SINC = (1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0)
_COS = (1.0, -0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0)
SERIES_T2 = 1e-2
"""Below this squared angle the series in ``t^2`` are used (5 and 6 terms: the first
neglected term is below 1e-20 relative there), above it the closed forms, whose
autograd derivatives lose at most ``eps / t`` there."""


def sinc_cos(xp: Any, t2: Any) -> tuple[Any, Any]:
    """``(sin t / t, cos t)`` of ``t = sqrt(t2)``, with finite, correct derivatives in
    ``t2`` down to 0 (the double ``where``)."""
    small = t2 < SERIES_T2
    t = sqrt_where(xp, small, t2)
    k = xp.where(small, horner(t2, _SINC), xp.sin(t) / t)
    c = xp.where(small, horner(t2, _COS), xp.cos(t))
    return k, c


_ATAN = (1.0, -1.0 / 3.0, 1.0 / 5.0, -1.0 / 7.0, 1.0 / 9.0, -1.0 / 11.0, 1.0 / 13.0)


def atan2_over(xp: Any, s2: Any, w: Any) -> Any:
    """``atan2(s, w) / s`` with ``s = sqrt(s2) >= 0``, ``w >= 0`` (the identity's
    neighbourhood of the logarithm): ``(1/w) atan(u)/u`` with ``u^2 = s2 / w^2`` by its
    series below ``u^2 < 1e-2`` (7 terms, truncation below 1e-15 * 1e-2^7), the closed form
    above; finite, correct derivatives at ``s = 0``."""
    ww = w * w
    small = s2 < SERIES_T2 * ww
    s = sqrt_where(xp, small, s2)
    w_safe = xp.where(small, w, xp.ones_like(w))
    u2 = xp.where(small, s2 / (w_safe * w_safe), xp.zeros_like(s2))
    return xp.where(small, horner(u2, _ATAN) / w_safe, xp.atan2(s, w) / s)


def quat_log(q: Any) -> Any:
    """``log q = (log|q|, v atan2(|v|, w) / |v|)`` (principal); ValueError (eager) or NaN
    for zero or non-finite ``q``. For negative reals the x axis is used."""
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    s2 = x * x + y * y + z * z
    n2 = w * w + s2
    bad = ~((n2 > 0.0) & (n2 < math.inf))
    check(q, bad, _bad_quat_text(q, n2))
    # near |q| = 1, log1p of the exact-ish |q|^2 - 1 keeps log|q| to the last bit (as the kernel)
    near = (n2 > 0.25) & (n2 < 4.0)
    n2_safe = xp.where(bad | near, xp.ones_like(n2), n2)
    lognorm = xp.where(near, 0.5 * xp.log1p((w - 1.0) * (w + 1.0) + s2), 0.5 * xp.log(n2_safe))
    # for w < 0 the angle atan2(s, w) = pi - atan2(s, |w|); near the negative reals the
    # vector part's factor (pi - atan2(s,|w|)) / s has no series: select its own form
    pos = atan2_over(xp, s2, xp.abs(w))
    s = safe_norm(xp, s2)
    s_safe = xp.where(s > 0.0, s, xp.ones_like(s))
    k = xp.where(w >= 0.0, pos, (math.pi - xp.atan2(s, xp.abs(w))) / s_safe)
    neg_real = (w < 0.0) & (s2 == 0.0)
    out = stack(xp, [
        lognorm,
        xp.where(neg_real, xp.full_like(x, math.pi), k * x),
        xp.where(neg_real, xp.zeros_like(y), k * y),
        xp.where(neg_real, xp.zeros_like(z), k * z),
    ])  # fmt: skip
    return poison(xp, bad, out)
