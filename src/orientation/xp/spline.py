"""The C2 rotation spline on arrays of any array-API library: the construction of
:mod:`orientation._kernels.interpolation` (scipy's ``RotationSpline``), branch-free, on
the right Jacobians of :mod:`.pose` (``J_r(phi) = J_l(-phi)``).

The angular rates at the inner keys solve ``A w = b - Q(w)``: ``A`` block tridiagonal
(blocks ``2 J_j / dt_j``, ``4 (1/dt_j + 1/dt_j+1) I``, ``2 J^-1_j+1 / dt_j+1``), ``Q`` the
part of the angular acceleration quadratic in the rates. As on the numpy path, ``w`` is
iterated, ``w <- A^-1 (b - Q(w))``, from the end segments' mean rates; here ``A`` is
formed densely, ``(3p, 3p)`` for ``p`` inner keys, and inverted once (``linalg.inv``:
for the few hundred keys of a key-frame curve its cost is the iterations'), and the
iteration count is fixed at the numpy path's bound when traced (eager arrays stop where
the numpy path does, reading one boolean per step). Traced keys whose iteration has not
converged by then give NaN coefficients; eager ones raise numpy's ValueError.

Gradients flow through the iterations: at convergence they are those of the solution
(the derivatives converge at the same rate). The Jacobians' coefficients and ``Q``'s are
series in ``|phi|^2`` near 0 (the kernels' thresholds), selected by the double ``where``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._backend import asarray_like, batch_shape, check, eps, is_lazy, is_torch, namespace, parts
from .._kernels.interpolation import SHORT
from ..functional.interpolation import _SPLINE_MAX_ITER, _SPLINE_TOL, _time_exponent
from ._ops import cat, cross, stack
from .interpolation import _log_arc, locate, take
from .calculus import jacobian_coefficients, rate_coefficients
from .pose import _jacobian_apply
from .quaternion import product
from .rotvec import quat_from_rotvec

__all__ = ["spline_time_exponent", "spline_times", "spline_coefficients", "spline_keys"]




def _jr(xp: Any, phi: Any, v: Any, inverse: bool = False) -> Any:
    """``J_r(phi) v`` (or ``J_r(phi)^-1 v``) ``= J_l(-phi) v``, broadcasting."""
    if tuple(phi.shape) != tuple(v.shape):
        shape = batch_shape((phi, 1), (v, 1)) + (3,)
        phi, v = xp.broadcast_to(phi, shape), xp.broadcast_to(v, shape)
    return _jacobian_apply(xp, -phi, v, inverse=inverse)


def _quadratic(xp: Any, r: Any, v: Any) -> Any:
    """The part of the angular acceleration quadratic in ``v = r'``: ``(r.v) (d1 r x v +
    d2 r x (r x v)) + b v x (r x v)`` (the kernels' ``quadratic_term``, the same series)."""
    t2 = xp.sum(r * r, axis=-1, keepdims=True)
    _, b = jacobian_coefficients(xp, t2, False)
    d1, d2 = rate_coefficients(xp, t2)
    c = cross(xp, r, v)
    dp = xp.sum(r * v, axis=-1, keepdims=True)
    return dp * (d1 * c + d2 * cross(xp, r, c)) + b * cross(xp, v, c)


def _swap01(xp: Any, a: Any) -> Any:
    """``a (n, m, k)`` as ``(m, n, k)``."""
    return a.permute(1, 0, 2) if is_torch(xp) else xp.permute_dims(a, (1, 0, 2))


def _ldexp(xp: Any, a: Any, k: int) -> Any:
    """``a * 2^k``, exact (two factors where ``2^k`` alone is beyond the float range)."""
    if not k:
        return a
    half = k // 2
    return (a * 2.0**half) * 2.0 ** (k - half) if abs(k) > 1000 else a * 2.0**k


def spline_time_exponent(times: Any) -> int:
    """The numpy path's exponent of the key times' scaling, from the smallest and largest
    key intervals (two numbers read from the device). Traced key times cannot be read:
    0, the time unit as given (key intervals within ``[2^-64, 2^64]`` need no other)."""
    xp = namespace(times)
    if is_lazy(times):
        return 0
    dt = times[1:] - times[:-1]
    halved = 0
    if not bool(xp.all(xp.isfinite(dt))):  # an interval beyond the float range: its half is not
        dt, halved = 0.5 * times[1:] - 0.5 * times[:-1], 1
    return _time_exponent(float(xp.min(dt)), float(xp.max(dt)), halved)


def spline_times(times: Any, exponent: int) -> Any:
    """Key times ``times * 2^exponent``, exact."""
    return _ldexp(namespace(times), times, exponent)


def spline_coefficients(keys: Any, times: Any) -> Any:
    """The rotation spline's cubic coefficients ``(n - 1, 9)`` through sign-continuous keys
    ``(n, 4)`` at key times ``(n,)`` scaled as :func:`spline_time_exponent` says: on
    segment ``k``, ``q_k exp(r(tau))`` with ``r = ((c0 tau + c1) tau + c2) tau``."""
    xp = namespace(keys, times)
    times = asarray_like(xp, times, keys)
    rv = 2.0 * stack(xp, _log_arc(xp, parts(keys[:-1, :], 4), parts(keys[1:, :], 4), SHORT))
    dt = times[1:] - times[:-1]
    d = dt[:, None]
    m = dt.shape[0]
    first, last = rv[:1, :] / d[:1, :], rv[-1:, :] / d[-1:, :]
    with np.errstate(all="ignore"):  # (numpy-backed arrays) a diverged iteration is reported below
        inner, done = _inner_rates(xp, rv, d) if m > 1 else (rv[:0, :], None)
        rates = cat(xp, [first, inner, last], axis=0)
        w = rates[:-1, :]
        rdot = _jr(xp, rv, rates[1:, :], inverse=True)
        coefficients = cat(xp, [(-2.0 * rv + d * w + d * rdot) / d**3, (3.0 * rv - 2.0 * d * w - d * rdot) / d**2, w])
    bad = ~xp.all(xp.isfinite(coefficients))
    if done is not None:
        bad = bad | ~done
    check(bad, bad, lambda _: (
        "expected key times and rotations a rotation spline can be fitted through: the iteration for its "
        f"angular rates at the keys did not converge in {_SPLINE_MAX_ITER} steps (key intervals from "
        f"{float(xp.min(dt)):.3g} to {float(xp.max(dt)):.3g}); keys this unevenly spaced for the angles between "
        "them have no such spline (scipy's fails too), Slerp and Squad interpolate them"))  # fmt: skip
    if is_lazy(coefficients) or is_lazy(bad):
        coefficients = xp.where(bad, xp.full_like(coefficients, math.nan), coefficients)
    return coefficients


def _inner_rates(xp: Any, rv: Any, d: Any) -> tuple[Any, Any]:
    """The rates ``(p, 3)`` at the ``p = m - 1`` inner keys, of rotation vectors ``rv (m,
    3)`` over durations ``d (m, 1)``, and whether the iteration converged (the numpy
    path's test: no rate moved by more than its tolerance relative to the largest mean
    rate)."""
    p = rv.shape[0] - 1
    lo_rv, hi_rv, lo_d, hi_d = rv[:-1, :], rv[1:, :], d[:-1, :], d[1:, :]
    diag = 4.0 * (1.0 / lo_d + 1.0 / hi_d)

    # A^T, rows (c, i) over columns (r, :): row (c, i) is A e_(c,i), whose block r is column
    # i of A's block (r, c): D_c (r = c), 2 J_r / dt_r (r = c + 1), 2 J^-1_r / dt_r+1 (r = c - 1)
    place = {"dtype": rv.dtype, **({"device": rv.device} if is_torch(xp) else {})}
    basis = xp.broadcast_to(xp.eye(3, **place), (p, 3, 3))
    diag_t = diag[:, :, None] * basis
    lo_t = _swap01(xp, (2.0 / lo_d)[:, :, None] * _jr(xp, lo_rv[:, None, :], basis))
    hi_t = _swap01(xp, (2.0 / hi_d)[:, :, None] * _jr(xp, hi_rv[:, None, :], basis, inverse=True))
    c, r = xp.reshape(xp.arange(p), (p, 1, 1, 1)), xp.reshape(xp.arange(p), (1, 1, p, 1))
    none = xp.zeros((p, 3, p, 3), **place)
    a_t = xp.where(c == r, diag_t[:, :, None, :], xp.where(r == c + 1, lo_t[None, :, :, :],
                   xp.where(r == c - 1, hi_t[None, :, :, :], none)))  # fmt: skip
    inv_t = xp.linalg.inv(xp.reshape(a_t, (3 * p, 3 * p)))
    k = xp.reshape(xp.arange(p), (p, 1))
    start = (2.0 / d[:1, :]) * _jr(xp, rv[:1, :], rv[:1, :] / d[:1, :])
    end = (2.0 / d[-1:, :]) * _jr(xp, rv[-1:, :], rv[-1:, :] / d[-1:, :], inverse=True)
    zero = xp.zeros_like(lo_rv)
    b0 = 6.0 * (lo_rv / lo_d**2 + hi_rv / hi_d**2) - xp.where(k == 0, start, zero) - xp.where(k == p - 1, end, zero)
    unit = xp.max(xp.abs(rv / d))
    # the numpy path's tolerance is for float64: float32 iterates move by a few of their
    # eps at the fixed point (torch's float32 ones cycle there), so the bound is 8 eps at least
    tol = max(_SPLINE_TOL, 8.0 * eps(rv))

    def step(x: Any, done: Any) -> tuple[Any, Any]:  # once converged, x stays (as the numpy path stops)
        y = b0 - _quadratic(xp, lo_rv, _jr(xp, lo_rv, x, inverse=True))
        new = xp.reshape(xp.matmul(xp.reshape(y, (1, 3 * p)), inv_t), (p, 3))
        moved = xp.all(xp.abs(new - x) <= tol * (unit + xp.abs(new)))
        return xp.where(done, x, new), done | moved

    x, done = hi_rv / hi_d, xp.zeros_like(unit) > 0.0
    if not (is_lazy(x) or is_lazy(inv_t)):
        for _ in range(_SPLINE_MAX_ITER):
            x, done = step(x, done)
            if bool(done | ~xp.all(xp.isfinite(x))):  # converged, or diverged beyond the float range
                break
    elif type(x).__module__.startswith("jax"):
        import jax  # one loop body to compile (the iterations unrolled take 34 s to compile), reverse-differentiable

        x, done = jax.lax.fori_loop(0, _SPLINE_MAX_ITER, lambda _, c: step(*c), (x, done))
    else:
        for _ in range(_SPLINE_MAX_ITER):
            x, done = step(x, done)
    return x, done


def spline_keys(keys: Any, coefficients: Any, times: Any, t: Any, order: int = 0, exponent: int = 0) -> Any:
    """The rotation spline at ``t`` of any shape: unit quaternions ``t.shape + (4,)``
    (``order=0``), body-frame angular velocities (1) or accelerations (2) ``t.shape +
    (3,)``; ``times`` and ``coefficients`` scaled by ``2^exponent``, ``t`` and the rates in
    the original unit. At a key, the segment after it (the curve is C2 there)."""
    xp = namespace(keys, coefficients, times, t)
    times = asarray_like(xp, times, keys)
    t = asarray_like(xp, t, keys)
    flat = xp.reshape(_ldexp(xp, t, exponent), (-1,))
    seg = locate(xp, times, flat)
    tau = (flat - take(xp, times, seg))[:, None]
    c = take(xp, coefficients, seg)
    c0, c1, c2 = c[:, 0:3], c[:, 3:6], c[:, 6:9]
    r = ((c0 * tau + c1) * tau + c2) * tau
    if order == 0:
        bad = ~xp.isfinite(xp.sum(r * r, axis=-1))
        check(bad, bad, lambda i: f"the rotation spline at time {float(xp.reshape(t, (-1,))[i[0]])!r} is beyond the "
              "float range: its rotation vector overflows, extrapolated that far from the key times")  # fmt: skip
        out = product(xp, take(xp, keys, seg), quat_from_rotvec(r))
    else:
        v = (3.0 * c0 * tau + 2.0 * c1) * tau + c2
        if order == 1:
            out = _jr(xp, r, v)
        else:
            out = _jr(xp, r, 6.0 * c0 * tau + 2.0 * c1) + _quadratic(xp, r, v)
        out = _ldexp(xp, out, exponent * order)
    return xp.reshape(out, tuple(t.shape) + (out.shape[-1],))
