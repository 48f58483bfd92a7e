"""Euler angles on arrays of any array-API library: the formulas of
:mod:`orientation._kernels.euler` (products of elementary quaternions; back by
Bernardes & Viollet 2022, every angle one ``atan2``), branch-free.

Sequences are parsed as the numpy path parses them (:class:`orientation.EulerSequence`).
Degrees are converted by one multiplication (the numpy path reduces them exactly first,
so multiples of 90 degrees may differ from it in the last bit). Gradients exist and are
returned away from gimbal lock; at the lock (within ``lock_tol``) the split of the first
and third angles is not determined and the documented rule (third angle 0) is applied,
whose gradient is that of the rule.
"""

from __future__ import annotations

import math
from typing import Any

from ..functional.euler import _plan, _report
from .._backend import check, eps, is_lazy, namespace, parts, poison, row_text, safe_norm, stack, where_text
from .quaternion import multiply

__all__ = ["quat_from_euler", "euler_from_quat"]

_RAD_PER_DEG = math.pi / 180.0
_DEG_PER_RAD = 180.0 / math.pi


def _axis_quat(xp: Any, axis: int, c: Any, s: Any) -> list[Any]:
    z = xp.zeros_like(c)
    return [c] + [s if axis == n else z for n in range(3)]


def quat_from_euler(seq: Any, angles: Any, *, degrees: bool = False) -> Any:
    """Unit quaternions ``(..., 4)`` of Euler angles ``(..., n)`` (``(...)`` for one axis)."""
    s, i, j, k, intrinsic = _plan(seq)
    xp = namespace(angles)
    n = len(s.axes)
    if n == 1:
        angles = angles[..., None]
    elif angles.ndim == 0 or angles.shape[-1] != n:
        raise ValueError(f"expected angles of shape (..., {n}) for the {n}-axis sequence {s}, got {tuple(angles.shape)}")
    a = parts(angles, n)
    bad = ~xp.isfinite(sum(a[1:], a[0]))
    check(angles, bad, lambda ix: f"Euler angles{where_text(ix)} is not finite (contains NaN or infinity): got "
                                  f"{row_text(angles, ix, 1)}")
    scale = 0.5 * (_RAD_PER_DEG if degrees else 1.0)
    qs = [_axis_quat(xp, axis, xp.cos(t * scale), xp.sin(t * scale)) for axis, t in zip((i, j, k), a)]
    q = qs[0]
    for r in qs[1:]:
        q = multiply(q, r) if intrinsic else multiply(r, q)
    return poison(xp, bad, stack(xp, q))


def _wrap_pi(xp: Any, t: Any) -> Any:
    return xp.where(t == -math.pi, xp.full_like(t, math.pi), t)


def _double_angle(xp: Any, y: Any, x: Any) -> Any:
    return _wrap_pi(xp, xp.atan2(2.0 * x * y, (x - y) * (x + y)))


def euler_from_quat(
    q: Any, seq: Any, degrees: bool = False, gimbal: str = "warn", lock_tol: float | None = None
) -> Any:
    """Euler angles ``(..., 3)`` of unit quaternions, in the sequence's order; ranges,
    the gimbal-lock rule and ``gimbal`` as :func:`orientation.functional.euler_from_quat`
    (the count for the warning is read only from eager input)."""
    s, i, j, k, intrinsic = _plan(seq)
    if k < 0:
        s.three_axes("as_euler")
    xp = namespace(q)
    tol = 4.0 * eps(q) if lock_tol is None else float(lock_tol)  # as lock_tolerance: 4 eps of the dtype
    if intrinsic:
        i, k = k, i
    w, x, y, z = parts(q, 4)
    proper = k == i
    m = 3 - i - j if proper else k
    e = 1.0 if (j - i) % 3 == 1 else -1.0
    v = (x, y, z)
    vi, vj, vm = v[i], v[j], v[m]
    if proper:
        a, b, c, d, lam, sign3 = w, vi, vj, e * vm, 0.0, 1.0
    else:
        a, b, c, d, lam, sign3 = w - vj, vi + e * vm, w + vj, e * vm - vi, 0.5 * math.pi, e
    hab = safe_norm(xp, a * a + b * b)
    hcd = safe_norm(xp, c * c + d * d)
    middle = 2.0 * xp.atan2(hcd, hab) - lam
    locked = xp.minimum(hab, hcd) <= 0.5 * tol * xp.maximum(hab, hcd)
    t1 = _wrap_pi(xp, xp.atan2(b * c - a * d, a * c + b * d))
    t3 = _wrap_pi(xp, sign3 * _wrap_pi(xp, xp.atan2(b * c + a * d, a * c - b * d)))
    # at the lock: the third angle in the caller's order is 0, the first carries the rest
    sum_known = hcd <= hab
    if intrinsic:
        l1 = xp.zeros_like(t1)
        l3 = _wrap_pi(xp, sign3 * xp.where(sum_known, _double_angle(xp, b, a), _double_angle(xp, d, c)))
    else:
        l1 = _wrap_pi(xp, xp.where(sum_known, _double_angle(xp, b, a), -_double_angle(xp, d, c)))
        l3 = xp.zeros_like(t3)
    t1 = xp.where(locked, l1, t1)
    t3 = xp.where(locked, l3, t3)
    scale = _DEG_PER_RAD if degrees else 1.0
    out = [t3, middle, t1] if intrinsic else [t1, middle, t3]
    if gimbal != "ignore" and not is_lazy(q):
        n_locked = int(xp.sum(xp.where(locked, xp.ones_like(t1), xp.zeros_like(t1))))
        _report(n_locked, math.prod(tuple(q.shape)[:-1]), s, gimbal)
    return stack(xp, [o * scale for o in out])
