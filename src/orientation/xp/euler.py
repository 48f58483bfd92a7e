"""Euler angles on arrays of any array-API library: the formulas of
:mod:`orientation._kernels.euler` (products of elementary quaternions; back by
Bernardes & Viollet 2022, every angle one ``atan2``), branch-free.

Davenport angles (three unit axes, each orthogonal to the next) take the same path: the
quaternion rotated by ``lam`` about the middle axis and projected on the axes is the
Euler form (:func:`orientation._kernels.euler.davenport_abcd`). Their axes may be numpy
(checked on the host as the numpy path checks them; under ``torch.compile``, which traces
numpy arrays as tensors, as tensor axes are) or arrays of the data's library, then also
batched ``(..., 3, 3)`` and checked on the device (NaN where invalid when traced).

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

import numpy as np

from ..functional.euler import _KINDS, _davenport_axes, _davenport_name, _plan, _report
from .._backend import (
    as_float, asarray_like, check, eps, is_foreign, is_lazy, is_torch, namespace, parts, poison, row_text, safe_norm,
    stack, torch_tracing, where_text,
)
from .._validate import choice
from .quaternion import multiply

__all__ = ["quat_from_euler", "euler_from_quat", "quat_from_davenport", "davenport_from_quat"]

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
    a, bad = _half_angles(xp, angles, n, degrees, "Euler angles")
    qs = [_axis_quat(xp, axis, xp.cos(t), xp.sin(t)) for axis, t in zip((i, j, k), a)]
    return poison(xp, bad, stack(xp, _chain(qs, intrinsic)))


def _half_angles(xp: Any, angles: Any, n: int, degrees: bool, name: str) -> tuple[list[Any], Any]:
    """The ``n`` half-angles in radians, and where an angle is not finite (ValueError if eager)."""
    a = parts(angles, n)
    bad = ~xp.isfinite(sum(a[1:], a[0]))
    check(angles, bad, lambda ix: f"{name}{where_text(ix)} is not finite (contains NaN or infinity): got "
                                  f"{row_text(angles, ix, 1)}")
    scale = 0.5 * (_RAD_PER_DEG if degrees else 1.0)
    return [t * scale for t in a], bad


def _chain(qs: list[list[Any]], intrinsic: bool) -> list[Any]:
    """The rotation of successive rotations, the first applied first: ``q1 q2 q3``
    (intrinsic) or ``q3 q2 q1`` (extrinsic), as :func:`orientation._kernels.euler.chain`."""
    q = qs[0]
    for r in qs[1:]:
        q = multiply(q, r) if intrinsic else multiply(r, q)
    return q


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
    out, locked = _angles_from_abcd(xp, a, b, c, d, lam, sign3, None, intrinsic, degrees, tol)
    if gimbal != "ignore" and not is_lazy(q):
        _report(_count(xp, locked, out[1]), math.prod(tuple(q.shape)[:-1]), s, gimbal)
    return stack(xp, out)


def _count(xp: Any, locked: Any, like: Any) -> int:
    """How many rotations are at the lock, summed as floats of ``like`` (shape, dtype and
    device of ``locked``: no integer dtype JAX may lack)."""
    return int(xp.sum(xp.where(locked, xp.ones_like(like), xp.zeros_like(like))))


def _angles_from_abcd(
    xp: Any, a: Any, b: Any, c: Any, d: Any, lam: Any, sign3: float, flip: Any, intrinsic: bool, degrees: bool,
    tol: float,
) -> tuple[list[Any], Any]:
    """Angles in the caller's order from the paper's ``a, b, c, d`` and where the rotation
    is at gimbal lock: :func:`orientation._kernels.euler.angles_from_abcd` (``lam`` a
    number or an array, the middle angle negated where ``flip``, a boolean array or None)."""
    hab = safe_norm(xp, a * a + b * b)
    hcd = safe_norm(xp, c * c + d * d)
    middle = 2.0 * xp.atan2(hcd, hab) - lam
    if flip is not None:
        middle = xp.where(flip, -middle, middle)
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
    return [o * scale for o in out], locked


# -- Davenport angles ----------------------------------------------------------------------


def _host(a: Any) -> np.ndarray | None:
    """Axes ``(3, 3)`` of another library as numbers on the host, read one by one (as
    the eager checks read their booleans) only to word an error or a warning: not a
    conversion of the array, which a device array may refuse. None for batched axes."""
    if tuple(a.shape) != (3, 3):
        return None
    if hasattr(a, "detach"):
        a = a.detach()
    return np.array([[float(a[i, j]) for j in range(3)] for i in range(3)])


def _axes_text(axes: Any) -> str:
    """The numpy path's words about invalid axes ``axes``."""
    single = _host(axes)
    try:
        if single is not None:
            _davenport_axes(single)
    except ValueError as exc:
        return str(exc)
    return "expected Davenport axes with the second orthogonal to the first and to the third (to 16 eps of their dtype)"


def _in_library(xp: Any, a: Any, axes: Any) -> Any:
    """``a`` as a floating array of ``xp``: numpy data beside axes of another library joins
    their library, dtype and device."""
    return as_float(xp, a) if is_foreign(a) else asarray_like(xp, a, as_float(xp, axes))


def _unit_axes(xp: Any, axes: Any, ref: Any) -> tuple[list[list[Any]], Any]:
    """The three unit axes as component lists in ``ref``'s library and dtype, and where
    they are invalid (None for numpy axes, checked on the host by the numpy path's rule).
    Axes of another library may be batched ``(..., 3, 3)``; they are checked in their own
    dtype to 16 of its eps (ValueError in the numpy path's words when eager)."""
    if not is_foreign(axes):
        if not (is_torch(xp) and torch_tracing()):
            n = asarray_like(xp, _davenport_axes(axes), ref)
            return [parts(n[r, :], 3) for r in range(3)], None
        # torch.compile traces numpy arrays as tensors (torch._numpy): their values cannot be
        # read, so they are checked as tensor axes are (the same unit axes, NaN where invalid)
        if np.shape(axes) != (3, 3):
            raise ValueError(f"expected three axes as an array of shape (3, 3), got {np.shape(axes)}")
        axes = xp.as_tensor(axes, dtype=xp.float64, device=ref.device)
    a = as_float(namespace(axes), axes)
    if a.ndim < 2 or tuple(a.shape[-2:]) != (3, 3):
        raise ValueError(f"expected three axes as an array of shape (3, 3) (or (..., 3, 3)), got {tuple(a.shape)}")
    rows = [parts(a[..., r, :], 3) for r in range(3)]
    n2 = [_dot(u, u) for u in rows]
    tol = 16.0 * eps(a)
    dot01, dot12 = _dot(rows[0], rows[1]), _dot(rows[1], rows[2])
    bad = ~xp.isfinite(n2[0] + n2[1] + n2[2]) | (n2[0] == 0.0) | (n2[1] == 0.0) | (n2[2] == 0.0)
    bad = bad | (xp.abs(dot01) > tol * xp.sqrt(n2[0] * n2[1])) | (xp.abs(dot12) > tol * xp.sqrt(n2[1] * n2[2]))
    check(axes, bad, lambda ix: _axes_text(axes))
    unit = [[asarray_like(xp, c / xp.sqrt(s), ref) for c in u] for u, s in zip(rows, n2)]
    return unit, bad


def quat_from_davenport(axes: Any, kind: str, angles: Any, *, degrees: bool = False) -> Any:
    """Unit quaternions ``(..., 4)`` of Davenport angles ``(..., 3)`` about ``axes``
    (``(3, 3)``, one per row), as :func:`orientation.functional.quat_from_davenport`."""
    xp = namespace(angles, axes)
    angles = _in_library(xp, angles, axes)
    n, bad_axes = _unit_axes(xp, axes, angles)
    intrinsic = choice(kind, "kind", _KINDS) == "intrinsic"
    if angles.ndim == 0 or angles.shape[-1] != 3:
        raise ValueError(f"expected angles of shape (..., 3), got {tuple(angles.shape)}")
    h, bad = _half_angles(xp, angles, 3, degrees, "Davenport angles")
    qs = []
    for u, t in zip(n, h):
        s = xp.sin(t)
        qs.append([xp.cos(t), s * u[0], s * u[1], s * u[2]])
    q = poison(xp, bad, stack(xp, _chain(qs, intrinsic)))
    return q if bad_axes is None else poison(xp, bad_axes, q)


def davenport_from_quat(
    q: Any, axes: Any, kind: str, *, degrees: bool = False, gimbal: str = "warn", lock_tol: float | None = None
) -> Any:
    """Davenport angles ``(..., 3)`` about ``axes`` of unit quaternions ``(..., 4)``: ranges,
    the gimbal-lock rule and ``gimbal`` as :func:`orientation.functional.davenport_from_quat`
    (the count for the warning is read only from eager input)."""
    xp = namespace(q, axes)
    q = _in_library(xp, q, axes)
    n, bad_axes = _unit_axes(xp, axes, q)
    intrinsic = choice(kind, "kind", _KINDS) == "intrinsic"
    choice(gimbal, "gimbal", ("warn", "raise", "ignore"))
    tol = 4.0 * eps(q) if lock_tol is None else float(lock_tol)
    n1, n2, n3 = (n[2], n[1], n[0]) if intrinsic else (n[0], n[1], n[2])
    # the signed angle from n1 to n3 about n2; where negative, n2 and the middle angle are negated
    cross = _cross(n1, n2)
    lam = xp.atan2(_dot(cross, n3), _dot(n1, n3))
    flip = lam < 0.0
    n2 = [xp.where(flip, -c, c) for c in n2]
    lam = xp.abs(lam)
    a, b, c, d = _davenport_abcd(xp, parts(q, 4), n1, n2, lam)
    out, locked = _angles_from_abcd(xp, a, b, c, d, lam, 1.0, flip, intrinsic, degrees, tol)
    if gimbal != "ignore" and not is_lazy(q):
        n_locked = _count(xp, locked, out[1])
        if n_locked:
            _report(n_locked, math.prod(tuple(q.shape)[:-1]), _davenport_text(axes, kind), gimbal)
    angles = stack(xp, out)
    return angles if bad_axes is None else poison(xp, bad_axes, angles)


def _cross(u: list[Any], v: list[Any]) -> list[Any]:
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def _dot(u: list[Any], v: list[Any]) -> Any:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _davenport_abcd(xp: Any, q: list[Any], n1: list[Any], n2: list[Any], lam: Any) -> list[Any]:
    """:func:`orientation._kernels.euler.davenport_abcd`: ``q`` rotated by ``lam`` about
    ``n2`` and projected on ``n1``, ``n2`` and ``n1 x n2``."""
    sl = xp.sin(0.5 * lam)
    p = multiply([xp.cos(0.5 * lam)] + [sl * c for c in n2], q)
    v = p[1:]
    return [p[0], _dot(v, n1), _dot(v, n2), _dot(v, _cross(n1, n2))]


def _davenport_text(axes: Any, kind: str) -> str:
    """The axes as the numpy path names them in its warning (read from the host only then)."""
    a = _host(axes) if is_foreign(axes) else axes
    if a is None or np.shape(a) != (3, 3):
        return f"the batched Davenport axes ({kind})"
    return _davenport_name(_davenport_axes(a), kind)
