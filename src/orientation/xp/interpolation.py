"""Slerp and powers of rotations on arrays of any array-API library: the formulas of
:mod:`orientation._kernels.interpolation` (the arc ``a^-1 b`` from the small difference
``e b - a``, the increment ``(cos h + n sin h)^t - 1 = (-2 sin^2(t h/2), n sin(t h))``
free of cancellation, then ``a + a p``), branch-free, and the key-frame curves built on
them: piecewise slerp and Squad through keys.

Gradients are finite everywhere, at equal ends too: ``n sin(t h) = v t sinc(t h) h / |v|``
with ``h / |v| = atan2(|v|, d) / |v|`` a series in ``|v|^2`` near 0. Where ``a`` and ``b``
are a half turn apart the short path is not unique (``b`` as given is followed, as on
the numpy path) and the gradient is that of the path taken.
"""

from __future__ import annotations

import math
from typing import Any

from ..functional.interpolation import _PATHS
from .._validate import choice
from .._kernels.interpolation import GIVEN, LONG, SHORT
from .._backend import asarray_like, is_foreign, is_torch, join_queries, namespace, parts, safe_norm, stack
from ._ops import cat
from .quaternion import atan2_over, multiply, sinc_cos
from .rotvec import quat_from_rotvec

__all__ = ["quat_slerp", "quat_power", "key_quats", "slerp_arcs", "slerp_keys", "squad_controls", "squad_keys"]


def _arc(xp: Any, a: list[Any], b: list[Any], path: int) -> tuple[list[Any], Any, Any, Any]:
    """The arc of ``a^-1 b`` (``b``'s sign set by ``path``, as the kernel's ``arc``): its
    vector part ``v`` from the small difference, ``h / |v|`` and ``h = atan2(|v|, d)`` in
    [0, pi], and where it is ``-1`` exactly (no axis: the x axis, as the kernel)."""
    d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
    one = xp.ones_like(d)
    e = xp.where(d >= 0.0, one, -one)  # the sign of b nearer to a
    if path == SHORT:
        g = xp.where(d < 0.0, -one, one)
    elif path == LONG:
        g = xp.where(d > 0.0, -one, one)
    else:
        g = one
    diff = [e * bc - ac for ac, bc in zip(a, b)]
    _, vx, vy, vz = multiply([a[0], -a[1], -a[2], -a[3]], diff)
    ge = g * e
    vx, vy, vz, d = ge * vx, ge * vy, ge * vz, g * d
    s2 = vx * vx + vy * vy + vz * vz
    # h / s with h = atan2(s, d) in [0, pi]: a series near s = 0 for d > 0
    pos = atan2_over(xp, s2, xp.abs(d))
    s = safe_norm(xp, s2)
    s_safe = xp.where(s > 0.0, s, one)
    h_over_s = xp.where(d >= 0.0, pos, (math.pi - xp.atan2(s, xp.abs(d))) / s_safe)
    h = h_over_s * s
    antipodal = (s2 <= 0.0) & (d < 0.0)
    h = xp.where(antipodal, xp.full_like(h, math.pi), h)
    return [vx, vy, vz], h_over_s, h, antipodal


def _slerp(xp: Any, a: list[Any], b: list[Any], t: Any, path: int) -> list[Any]:
    (vx, vy, vz), h_over_s, h, antipodal = _arc(xp, a, b, path)
    th = t * h
    k_sinc, _ = sinc_cos(xp, th * th)
    k = t * k_sinc * h_over_s  # sin(t h) / s
    sh = xp.sin(0.5 * th)
    px = xp.where(antipodal, xp.sin(th), k * vx)
    p = [-2.0 * sh * sh, px, k * vy, k * vz]
    w, x, y, z = multiply(a, p)
    return [a[0] + w, a[1] + x, a[2] + y, a[3] + z]


def _log_arc(xp: Any, a: list[Any], b: list[Any], path: int = GIVEN) -> list[Any]:
    """``log(a^-1 b) = h n`` (a pure quaternion's vector part), ``b``'s sign set by ``path``."""
    (vx, vy, vz), h_over_s, h, antipodal = _arc(xp, a, b, path)
    zero = xp.zeros_like(h)
    return [xp.where(antipodal, h, h_over_s * vx), xp.where(antipodal, zero, h_over_s * vy),
            xp.where(antipodal, zero, h_over_s * vz)]  # fmt: skip


def quat_slerp(a: Any, b: Any, t: Any, path: str = "short") -> Any:
    """``a (a^-1 b)^t`` for unit quaternions ``a, b (..., 4)`` and ``t (...)``, broadcasting."""
    code = _PATHS[choice(path, "path", tuple(_PATHS))]
    xp = namespace(a, b, t)
    ref = a if hasattr(a, "dtype") and not _is_numpy(a) else b
    a, b = asarray_like(xp, a, ref), asarray_like(xp, b, ref)
    t = asarray_like(xp, t, ref)
    return stack(xp, _slerp(xp, parts(a, 4), parts(b, 4), t, code))


def _is_numpy(a: Any) -> bool:
    return type(a).__module__.startswith("numpy")


def quat_power(q: Any, t: Any) -> Any:
    """``q^t`` along the principal arc: slerp from the identity to ``q``."""
    xp = namespace(q, t)
    t = asarray_like(xp, t, q)
    w = q[..., 0]
    one = [xp.ones_like(w), xp.zeros_like(w), xp.zeros_like(w), xp.zeros_like(w)]
    return stack(xp, _slerp(xp, one, parts(q, 4), t, SHORT))


def key_quats(quats: Any) -> Any:
    """Key quaternions ``(n, 4)``, sign-continuous (each one's dot with its predecessor
    non-negative; the first keeps its sign), by a cumulative count of the flips."""
    xp = namespace(quats)
    d = xp.sum(quats[1:, :] * quats[:-1, :], axis=-1)
    flips = xp.where(d < 0.0, xp.ones_like(d), xp.zeros_like(d))
    total = xp.cumsum(flips, axis=0) if hasattr(xp, "cumsum") else xp.cumulative_sum(flips, axis=0)
    odd = (total % 2.0) == 1.0
    sign = xp.where(odd, -xp.ones_like(d), xp.ones_like(d))
    sign = xp.concat([xp.ones_like(d[:1]), sign], axis=0) if hasattr(xp, "concat") else xp.cat([xp.ones_like(d[:1]), sign])
    return quats * sign[:, None]


def slerp_arcs(keys: Any) -> Any:
    """What :func:`slerp_keys` needs of each segment besides its first key: its last
    (the numpy path precomputes the arcs; here slerp computes them where it runs)."""
    return keys[1:, :]


def _segments(xp: Any, keys: Any, times: Any, queries: Any) -> tuple[Any, Any, Any]:
    """The segment of each query ``(m,)`` (``queries`` flattened; the end segments
    extrapolate), by ``searchsorted``, and the fraction of it elapsed; and the key times
    and queries as arrays of ``keys``' library."""
    times = asarray_like(xp, times, keys)
    queries = asarray_like(xp, queries, keys)
    flat = xp.reshape(queries, (-1,))
    seg = locate(xp, times, flat)
    t0, t1 = take(xp, times, seg), take(xp, times, seg + 1)
    return seg, (flat - t0) / (t1 - t0), queries


def locate(xp: Any, times: Any, flat: Any) -> Any:
    """The segment ``k`` of each of the times ``flat (m,)``, ``times[k] <= t <
    times[k + 1]`` (the last segment from the last key on, the first before the first)."""
    return xp.clip(xp.searchsorted(times, flat, side="right") - 1, 0, times.shape[0] - 2)


def slerp_keys(keys: Any, ends: Any, times: Any, queries: Any) -> Any:
    """Piecewise slerp through sign-continuous key quaternions ``(n, 4)`` (``ends`` =
    ``keys[1:]``) at increasing key times ``(n,)``, at ``queries`` of any shape: the
    segment by ``searchsorted``, its ends by ``take``, then slerp along the keys as
    given. Differentiable in the keys, the key times and the queries."""
    xp = namespace(keys, ends, times, queries)
    if not is_foreign(keys):  # a numpy curve at queries of another library (its ends: the numpy path's arcs)
        queries, keys, times = join_queries(xp, queries, keys, times)
        ends = keys[1:, :]
    seg, u, queries = _segments(xp, keys, times, queries)
    a, b = take(xp, keys, seg), take(xp, ends, seg)
    out = stack(xp, _slerp(xp, parts(a, 4), parts(b, 4), u, GIVEN))
    return xp.reshape(out, tuple(queries.shape) + (4,))


def squad_controls(keys: Any) -> Any:
    """Shoemake's inner control points ``s_k = q_k exp(-(log(q_k^-1 q_k+1) +
    log(q_k^-1 q_k-1)) / 4)`` of sign-continuous keys ``(n, 4)``, the end keys their own.
    Gradients are finite at identical neighbours (zero arcs: :func:`_arc`'s series and
    :func:`~orientation.xp.rotvec.quat_from_rotvec`'s)."""
    xp = namespace(keys)
    q = parts(keys[1:-1, :], 4)
    after = _log_arc(xp, q, parts(keys[2:, :], 4))
    before = _log_arc(xp, q, parts(keys[:-2, :], 4))
    # exp(u) of a pure quaternion u is the rotation by the rotation vector 2u
    e = quat_from_rotvec(stack(xp, [-0.5 * (p + m) for p, m in zip(after, before)]))
    inner = stack(xp, multiply(q, parts(e, 4)))
    return cat(xp, [keys[:1, :], inner, keys[-1:, :]], axis=0)


def squad_keys(keys: Any, controls: Any, times: Any, queries: Any) -> Any:
    """Squad through ``keys`` with ``controls`` (:func:`squad_controls`) at ``queries`` of
    any shape: ``slerp(slerp(q_k, q_k+1; u), slerp(s_k, s_k+1; u); 2u(1 - u))`` along the
    quaternions as given, ``u`` the fraction of the segment elapsed. Differentiable in the
    keys, the key times and the queries (at a key, the segment after it is taken: the
    derivative in time is that side's)."""
    xp = namespace(keys, controls, times, queries)
    if not is_foreign(keys):  # a numpy curve at queries of another library
        queries, keys, controls, times = join_queries(xp, queries, keys, controls, times)
    seg, u, queries = _segments(xp, keys, times, queries)
    nxt = seg + 1
    a = _slerp(xp, parts(take(xp, keys, seg), 4), parts(take(xp, keys, nxt), 4), u, GIVEN)
    b = _slerp(xp, parts(take(xp, controls, seg), 4), parts(take(xp, controls, nxt), 4), u, GIVEN)
    out = stack(xp, _slerp(xp, a, b, 2.0 * u * (1.0 - u), GIVEN))
    return xp.reshape(out, tuple(queries.shape) + (4,))


def take(xp: Any, a: Any, index: Any) -> Any:
    """``a[index]`` along the first axis (torch's ``take`` has no axis)."""
    return xp.index_select(a, 0, index) if is_torch(xp) else xp.take(a, index, axis=0)
