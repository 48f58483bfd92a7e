"""Calculus on SO(3) and SE(3) on arrays of any array-API library: hat and vee, the
Jacobians of the exponential maps and the adjoint of a pose, with the coefficients of
:mod:`orientation._kernels.calculus` (its series and thresholds), branch-free.

Same names, arguments and results as :mod:`orientation.functional.calculus`.

Gradients: every coefficient is a function of ``t^2 = |phi|^2`` taken from its Taylor
series below the kernels' thresholds, selected by the double ``where`` (the closed form
is evaluated at a harmless angle there), so the Jacobians have finite, correct
derivatives at the identity; half turns are ordinary points (no ``1 / sin t`` but in
``J^-1``'s coefficient, which is finite up to ``t = 2 pi``, where ``J^-1`` is infinite).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._backend import (
    _broadcast_shape, _is_f32, as_float, asarray_like, check, eps, horner, is_foreign, is_lazy, is_torch, namespace, parts,
    poison, row_text, sqrt_where, torch_tracing, where_text,
)
from .._kernels.calculus import _B, _C, THETA_SERIES
from .._validate import as_array, choice
from ..functional._plumbing import RAD_PER_DEG
from ..functional.calculus import _dt, _euler_rate_matrix, _report_rates_lock, overflow_text
from ._ops import cat, count, recip
from .matrix import matrix_from_quat
from .quaternion import product, sinc_cos
from .rotvec import quat_from_rotvec

__all__ = [
    "hat", "vee", "left_jacobian", "right_jacobian", "left_jacobian_inv", "right_jacobian_inv",
    "se3_hat", "se3_vee", "se3_left_jacobian", "se3_right_jacobian", "se3_left_jacobian_inv",
    "se3_right_jacobian_inv", "se3_adjoint", "integrate_series", "angular_velocity_from_euler_rates",
    "euler_rates_from_angular_velocity",
]  # fmt: skip

#: below this angle the SE(3) coefficients b2 and c3 are series (the kernels' ``t < 2``)
_Q_SERIES = 2.0


def series_coefficients(a: int, weighted: bool) -> tuple[float, ...]:
    """The coefficients in ``t^2`` of :func:`orientation._kernels.calculus.series`:
    ``(-1)^j k_j / (2j + a)!``, ``k_j = 2j + 2`` if ``weighted`` else 1, twelve terms."""
    return tuple((-1) ** j * ((2 * j + 2) if weighted else 1) / math.factorial(2 * j + a) for j in range(12))


_B2_SERIES = series_coefficients(4, False)  # (t^2/2 + cos t - 1) / t^4
_D1_SERIES = series_coefficients(4, True)  # (2 - 2 cos t - t sin t) / t^4
_D2_SERIES = tuple(-c for c in series_coefficients(5, True))  # (3 sin t - 2 t - t cos t) / t^5


def jacobian_coefficients(xp: Any, t2: Any, inverse: bool) -> tuple[Any, Any]:
    """``(a, b)`` of ``J = I + a [phi]x + b [phi]x^2`` at ``t2 = |phi|^2``: for ``J_l``,
    ``a = (1 - cos t)/t^2 = (sin(t/2)/(t/2))^2 / 2`` and ``b = (t - sin t)/t^3``; for
    ``J_l^-1`` (``inverse``), ``a = -1/2`` and ``b = 1/t^2 - cos(t/2) / (2 t sin(t/2))``;
    ``b`` by its series below ``t = 0.5``, as the kernels."""
    small = t2 < THETA_SERIES * THETA_SERIES
    t = sqrt_where(xp, small, t2)
    if inverse:
        h = 0.5 * t
        return -0.5, xp.where(small, horner(t2, _C), 1.0 / (t * t) - xp.cos(h) / (2.0 * t * xp.sin(h)))
    k, _ = sinc_cos(xp, 0.25 * t2)
    return 0.5 * k * k, xp.where(small, horner(t2, _B), (t - xp.sin(t)) / (t * t * t))


def rate_coefficients(xp: Any, t2: Any) -> tuple[Any, Any]:
    """``(d1, d2)`` of :func:`orientation._kernels.calculus.jacobian_rate_coefficients` at
    ``t2 = |phi|^2``: ``d1 = (2 - 2 cos t - t sin t) / t^4``, ``d2 = (3 sin t - 2 t - t cos t)
    / t^5``, by their series below ``t = 2``, as the kernels."""
    series = t2 < _Q_SERIES * _Q_SERIES
    t = sqrt_where(xp, series, t2)  # 1 where the series are taken: the closed forms stay finite
    sn, co, tt = xp.sin(t), xp.cos(t), t * t
    d1 = xp.where(series, horner(t2, _D1_SERIES), (2.0 - 2.0 * co - t * sn) / (tt * tt))
    d2 = xp.where(series, horner(t2, _D2_SERIES), (3.0 * sn - 2.0 * t - t * co) / (tt * tt * t))
    return d1, d2


def _checked(v: Any, width: int, what: str) -> tuple[Any, Any]:
    """``v`` checked to be ``(..., width)`` real and finite: ValueError (eager), or the
    rows to poison with NaN (traced)."""
    v = as_array(v, (width,), what)
    cs = parts(v, width)
    bad = ~namespace(v).isfinite(sum(cs[1:], cs[0]))
    check(v, bad, lambda i: f"expected finite {what}, got {row_text(v, i, 1)}{where_text(i)}")
    return v, bad


def _matrix(xp: Any, rows: list[list[Any]]) -> Any:
    """Components ``rows[i][j]`` (arrays of one batch shape) as matrices ``(..., n, m)``."""
    return xp.stack([xp.stack(r, axis=-1) for r in rows], axis=-2)


def _skew(x: Any, y: Any, z: Any, zero: Any) -> list[list[Any]]:
    return [[zero, -z, y], [z, zero, -x], [-y, x, zero]]


def hat(v: Any) -> Any:
    """Skew matrices ``[v]x`` ``(..., 3, 3)`` with ``[v]x u = v x u``."""
    v = as_array(v, (3,), "vectors")
    x, y, z = parts(v, 3)
    return _matrix(namespace(v), _skew(x, y, z, namespace(v).zeros_like(x)))


def vee(m: Any) -> Any:
    """``(m21 - m12, m02 - m20, m10 - m01) / 2`` of matrices ``(..., 3, 3)``."""
    m = as_array(m, (3, 3), "matrices")
    x = m[..., 2, 1] - m[..., 1, 2]
    y = m[..., 0, 2] - m[..., 2, 0]
    z = m[..., 1, 0] - m[..., 0, 1]
    return 0.5 * namespace(m).stack([x, y, z], axis=-1)


def _jacobian(xp: Any, phi: Any, inverse: bool) -> Any:
    """``I + a [phi]x + b [phi]x^2`` ``(..., 3, 3)`` as the kernels' ``_compose``, with
    ``[phi]x^2 = phi phi^T - t^2 I``."""
    x, y, z = parts(phi, 3)
    t2 = x * x + y * y + z * z
    a, b = jacobian_coefficients(xp, t2, inverse)
    e = 1.0 - b * t2
    return _matrix(xp, [[e + b * x * x, b * x * y - a * z, b * x * z + a * y],
                        [b * y * x + a * z, e + b * y * y, b * y * z - a * x],
                        [b * z * x - a * y, b * z * y + a * x, e + b * z * z]])  # fmt: skip


def _so3(rotvec: Any, inverse: bool, sign: float) -> Any:
    v, bad = _checked(rotvec, 3, "rotation vectors")
    xp = namespace(v)
    return poison(xp, bad[..., None], _jacobian(xp, v if sign > 0 else -v, inverse))


def left_jacobian(rotvec: Any) -> Any:
    """``J_l(phi)`` ``(..., 3, 3)``."""
    return _so3(rotvec, False, 1.0)


def right_jacobian(rotvec: Any) -> Any:
    """``J_r(phi) = J_l(-phi)`` ``(..., 3, 3)``."""
    return _so3(rotvec, False, -1.0)


def left_jacobian_inv(rotvec: Any) -> Any:
    """``J_l(phi)^-1`` ``(..., 3, 3)``; infinite at ``|phi| = 2 pi``."""
    return _so3(rotvec, True, 1.0)


def right_jacobian_inv(rotvec: Any) -> Any:
    """``J_r(phi)^-1 = J_l(-phi)^-1`` ``(..., 3, 3)``."""
    return _so3(rotvec, True, -1.0)


# -- SE(3): twists (phi, rho), rotation vector first ------------------------------------


def se3_hat(xi: Any) -> Any:
    """``[[ [phi]x, rho ], [0, 0, 0, 0]]`` ``(..., 4, 4)`` of twists ``(..., 6)``."""
    xi = as_array(xi, (6,), "twists")
    px, py, pz, rx, ry, rz = parts(xi, 6)
    zero = namespace(xi).zeros_like(px)
    k = _skew(px, py, pz, zero)
    return _matrix(namespace(xi), [k[0] + [rx], k[1] + [ry], k[2] + [rz], [zero, zero, zero, zero]])


def se3_vee(m: Any) -> Any:
    """:func:`vee` of the rotation block, then the translation column ``(..., 6)``."""
    m = as_array(m, (4, 4), "se(3) matrices")
    return cat(namespace(m), [vee(m[..., :3, :3]), m[..., :3, 3]])


def _block6(xp: Any, a: Any, b: Any, c: Any) -> Any:
    """``[[A, 0], [C, B]]`` ``(..., 6, 6)`` from ``(..., 3, 3)`` blocks of one shape."""
    return cat(xp, [cat(xp, [a, xp.zeros_like(a)]), cat(xp, [c, b])], axis=-2)


def _se3_q(xp: Any, phi: Any, rho: Any) -> Any:
    """``Q(phi, rho)`` ``(..., 3, 3)``, the kernels' ``se3_q``: ``P/2 + a (KP + PK + KPK) +
    b2 (K^2 P + P K^2 - 3 KPK) + c3 (KPK^2 + K^2 PK)``, ``K = [phi]x``, ``P = [rho]x``,
    with ``b2`` and ``c3`` by their series below ``t = 2``."""
    t2 = xp.sum(phi * phi, axis=-1)
    _, a = jacobian_coefficients(xp, t2, False)
    small = t2 < _Q_SERIES * _Q_SERIES
    t = sqrt_where(xp, small, t2)  # 1 where the series are taken: the closed forms stay finite
    tt, h = t * t, xp.sin(0.5 * t)
    b2 = xp.where(small, horner(t2, _B2_SERIES), (0.5 * tt - 2.0 * h * h) / (tt * tt))
    _, d2 = rate_coefficients(xp, t2)
    a, b2, c3 = a[..., None, None], b2[..., None, None], -0.5 * d2[..., None, None]
    k, p = hat(phi), hat(rho)
    kp, pk = k @ p, p @ k
    kpk = k @ pk
    return 0.5 * p + a * (kp + pk + kpk) + b2 * (k @ kp + pk @ k - 3.0 * kpk) + c3 * (kpk @ k + k @ kpk)


def _se3(twist: Any, inverse: bool, sign: float) -> Any:
    xi, bad = _checked(twist, 6, "twists")
    xp = namespace(xi)
    xi = xi if sign > 0 else -xi
    phi, rho = xi[..., :3], xi[..., 3:]
    j, q = _jacobian(xp, phi, inverse), _se3_q(xp, phi, rho)
    out = _block6(xp, j, j, -(j @ (q @ j)) if inverse else q)
    return poison(xp, bad[..., None], out)


def se3_left_jacobian(xi: Any) -> Any:
    """``J_l(xi) = [[J_l(phi), 0], [Q, J_l(phi)]]`` ``(..., 6, 6)``."""
    return _se3(xi, False, 1.0)


def se3_right_jacobian(xi: Any) -> Any:
    """``J_r(xi) = J_l(-xi)`` ``(..., 6, 6)``."""
    return _se3(xi, False, -1.0)


def se3_left_jacobian_inv(xi: Any) -> Any:
    """``J_l(xi)^-1 = [[J^-1, 0], [-J^-1 Q J^-1, J^-1]]`` ``(..., 6, 6)``."""
    return _se3(xi, True, 1.0)


def se3_right_jacobian_inv(xi: Any) -> Any:
    """``J_r(xi)^-1 = J_l(-xi)^-1`` ``(..., 6, 6)``."""
    return _se3(xi, True, -1.0)


def se3_adjoint(q: Any, t: Any) -> Any:
    """``[[R, 0], [[t]x R, R]]`` ``(..., 6, 6)`` of poses ``(q, t)``, broadcasting."""
    xp = namespace(q, t)
    r = matrix_from_quat(q)
    c = hat(t) @ r
    r = xp.broadcast_to(r, tuple(c.shape)) if tuple(r.shape) != tuple(c.shape) else r
    return _block6(xp, r, r, c)


# -- integration and Euler angle kinematics ---------------------------------------------


def _joined(xp: Any, a: Any, like: Any) -> Any:
    """``a`` (checked already) in the library of ``like``, if it is not there yet."""
    return a if is_foreign(a) else asarray_like(xp, a, like)


def _to_dtype(xp: Any, a: Any, f32: bool) -> Any:
    """``a`` (a floating array of ``xp``) as float32 if ``f32``, else float64."""
    want = xp.float32 if f32 else xp.float64
    if a.dtype == want:
        return a
    return a.to(want) if is_torch(xp) else xp.astype(a, want)


def _time_steps(xp: Any, dt: Any, like: Any) -> tuple[Any, Any]:
    """Time steps as an array of ``like``'s library and dtype, and where they are not
    finite and positive: eager input raises (numpy's by
    :func:`orientation.functional.calculus._dt`), traced input (a tensor, or a number
    ``torch.compile`` traces) gives those rows to poison."""
    if type(dt) in (float, int):
        if not torch_tracing():
            return asarray_like(xp, _dt(dt), like), None
        d = asarray_like(xp, dt, like)  # its value is not known while tracing
    elif not is_foreign(dt):
        return asarray_like(xp, _dt(dt), like), None
    else:
        d = as_array(dt, (), "time steps")
    bad = ~(xp.isfinite(d) & (d > 0.0))
    check(d, bad, lambda i: f"expected finite positive time steps, got {row_text(d, i, 0)}{where_text(i)}")
    return asarray_like(xp, d, like), bad  # checked before rounding to the dtype of the rest


def integrate_series(q: Any, omega: Any, dt: Any, frame: str = "body") -> Any:
    """Orientations ``(n + 1, ..., 4)`` from unit quaternions ``q`` through the ``n`` steps
    of ``omega`` ``(n, ..., 3)`` with time steps ``dt`` (a scalar or ``(n, ...)``), as
    :func:`orientation.functional.calculus.integrate_series`: each step the exact
    ``q exp(omega dt)`` (body) or ``exp(omega dt) q`` (world), renormalised; float32 when
    ``q`` and ``omega`` are both float32, else float64 (the time steps' dtype does not
    count), in the library of the first of ``omega``, ``q``, ``dt`` that is not numpy.

    The steps' exponentials are taken at once, and their running products in ``log2(n)``
    rounds of whole-array products (each renormalised), a tree whose rounding grows with
    ``log n``, as the numpy kernel's scan (10^4 random steps: 3.0-3.25 eps, largest
    component, from the exact running product on torch, the kernel 2.5-2.75). Invalid
    input raises (eager) or makes NaN the orientations from its step on (traced)."""
    choice(frame, "frame", ("body", "world"))
    w, _ = _checked(omega, 3, "angular velocities")
    if w.ndim < 2:
        raise ValueError(f"expected angular velocities of shape (n, ..., 3), got {tuple(w.shape)}")
    q = as_array(q, (4,), "quaternions")
    xp = namespace(q, w, dt)
    first = next(x for x in (w, q, dt) if is_foreign(x))
    like = _to_dtype(xp, as_float(xp, first), _is_f32(q) and _is_f32(w))
    q, w = asarray_like(xp, q, like), asarray_like(xp, w, like)
    d, bad = _time_steps(xp, dt, w)
    if d.ndim:  # (n,) or (n, ...): its first axis along the steps
        aligned = tuple(d.shape) + (1,) * (w.ndim - 1 - d.ndim)
        d, bad = xp.reshape(d, aligned), None if bad is None else xp.reshape(bad, aligned)
    v = w * d[..., None]
    x, y, z = parts(v, 3)
    over = ~(xp.isfinite(x) & xp.isfinite(y) & xp.isfinite(z))  # omega and dt are finite: their product overflows

    def message(i: Any) -> str:
        shape = tuple(v.shape)
        step_dt = xp.broadcast_to(d, shape[:-1])[i]
        return overflow_text(i[0], tuple(i[1:]), row_text(xp.broadcast_to(w, shape), i, 1), row_text(step_dt, (), 0))

    check(v, over, message)
    steps = quat_from_rotvec(v)
    if bad is not None:
        steps = poison(xp, bad, steps)
    n = w.shape[0]
    batch = _broadcast_shape([tuple(q.shape[:-1]), tuple(steps.shape[1:-1])])
    q0 = xp.broadcast_to(q, batch + (4,))
    steps = xp.broadcast_to(steps, (n,) + batch + (4,))
    world = frame == "world"

    def step(cur: Any, e: Any) -> Any:
        p = product(xp, e, cur) if world else product(xp, cur, e)
        return p * recip(xp, xp.sqrt(xp.sum(p * p, axis=-1, keepdims=True)))

    # the running products by doubling (Hillis and Steele 1986): after the round of offset
    # s, item k holds the product of steps k - 2s + 1 .. k (renormalised), so log2(n)
    # rounds of whole-array operations rather than n rounds of one item each
    x = steps
    s = 1
    while s < n:
        head, tail = x[:s, ...], x[s:, ...]
        earlier = x[: n - s, ...]
        x = xp.concat([head, step(earlier, tail)], axis=0)  # the earlier steps act first
        s *= 2
    return xp.concat([q0[None, ...], step(xp.broadcast_to(q0, tuple(x.shape)), x)], axis=0)


def _euler_args(angles: Any, other: Any, what: str, degrees: bool) -> tuple[Any, Any, Any, Any]:
    """The namespace, and the angles and rates (or velocities) checked, in one library,
    in radians and broadcast; the rows to poison for invalid traced input."""
    a, abad = _checked(angles, 3, "Euler angles")
    r, rbad = _checked(other, 3, what)
    xp = namespace(a, r)
    # a numpy array beside a traced one has been checked eagerly: only the other's rows can be bad
    masks = [m for x, m in ((a, abad), (r, rbad)) if is_foreign(x)]
    bad = masks[0] if len(masks) == 1 else masks[0] | masks[1]
    a, r = _joined(xp, a, r), _joined(xp, r, a)
    if degrees:
        a = a * RAD_PER_DEG
        r = r * RAD_PER_DEG if what == "Euler angle rates" else r
    shape = _broadcast_shape([tuple(a.shape), tuple(r.shape)])
    return xp, xp.broadcast_to(a, shape), xp.broadcast_to(r, shape), bad


def angular_velocity_from_euler_rates(
    angles: Any, rates: Any, seq: Any, *, frame: str = "body", degrees: bool = False
) -> Any:
    """:func:`orientation.functional.calculus.angular_velocity_from_euler_rates`: ``E rates``."""
    choice(frame, "frame", ("body", "world"))
    xp, a, r, bad = _euler_args(angles, rates, "Euler angle rates", degrees)
    e, _ = _euler_rate_matrix(a, seq, frame)
    return poison(xp, bad, xp.sum(e * r[..., None, :], axis=-1))


def euler_rates_from_angular_velocity(
    angles: Any, omega: Any, seq: Any, *, frame: str = "body", degrees: bool = False, gimbal: str = "warn",
    lock_tol: float | None = None,
) -> Any:  # fmt: skip
    """:func:`orientation.functional.calculus.euler_rates_from_angular_velocity`: ``E^-1
    omega`` by ``linalg.solve``, NaN where ``|det E| <= lock_tol`` (4 eps of the dtype by
    default). Eager input counts those and warns or raises as ``gimbal`` says; traced
    input cannot count them and gives the NaN alone. The locked rows are solved with the
    identity in place of ``E``, so the gradient elsewhere is untouched and finite there."""
    choice(frame, "frame", ("body", "world"))
    choice(gimbal, "gimbal", ("warn", "raise", "ignore"))
    xp, a, w, bad = _euler_args(angles, omega, "angular velocities", degrees)
    e, _ = _euler_rate_matrix(a, seq, frame)
    det = xp.linalg.det(e)
    locked = xp.abs(det) <= (4.0 * eps(e) if lock_tol is None else float(lock_tol))  # as lock_tolerance
    eye = xp.broadcast_to(asarray_like(xp, np.eye(3), e), tuple(e.shape))
    safe = xp.where(locked[..., None, None], eye, e)
    rates = xp.linalg.solve(safe, w[..., None])[..., 0]
    rates = xp.where(locked[..., None], math.nan, rates)
    if gimbal != "ignore" and not is_lazy(rates):
        _report_rates_lock(count(xp, locked), math.prod(tuple(locked.shape)), seq, gimbal)
    rates = poison(xp, bad, rates)
    return rates / RAD_PER_DEG if degrees else rates
