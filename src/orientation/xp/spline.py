"""The C2 rotation spline on arrays of any array-API library: the construction of
:mod:`orientation._kernels.interpolation` (scipy's ``RotationSpline``), branch-free, on
the right Jacobians of :mod:`.pose` (``J_r(phi) = J_l(-phi)``); and the pose spline of
:mod:`orientation.functional.pose` (this rotation spline, and the C2 cubic through the key
translations).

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

The pose spline's translation rates solve the same system with ``J = I`` (scalar
tridiagonal, symmetric and strictly diagonally dominant): the kernel's Thomas sweep is
here one ``linalg.solve`` of the dense ``(p, p)`` matrix, whose partial pivoting never
swaps rows for such a matrix (the same elimination, summed in another order); no
iteration, so no tolerance enters.
"""

from __future__ import annotations

import contextlib
import math
from typing import Any

import numpy as np

from .._backend import (
    asarray_like, batch_shape, check, eps, is_foreign, is_lazy, is_torch, iterate, join_queries, namespace, parts,
)  # fmt: skip
from .._validate import choice
from .._kernels.interpolation import SHORT
from ..functional.interpolation import _SPLINE_MAX_ITER, _SPLINE_TOL, _time_exponent
from ._ops import cat, cross, stack
from .interpolation import _log_arc, key_quats, locate, take
from .calculus import jacobian_coefficients, rate_coefficients
from .pose import _jacobian_apply
from .quaternion import product, quat_conjugate, quat_rotate
from .rotvec import quat_from_rotvec

__all__ = [
    "spline_time_exponent", "spline_times", "spline_coefficients", "spline_keys", "pose_spline_coefficients",
    "pose_spline_keys",
]  # fmt: skip


def _jr(xp: Any, phi: Any, v: Any, inverse: bool = False, coefficients: Any = None) -> Any:
    """``J_r(phi) v`` (or ``J_r(phi)^-1 v``) ``= J_l(-phi) v``, broadcasting (``coefficients``
    as :func:`.pose._jacobian_apply` takes them, of ``phi``'s ``|phi|^2``)."""
    if tuple(phi.shape) != tuple(v.shape):
        shape = batch_shape((phi, 1), (v, 1)) + (3,)
        phi, v = xp.broadcast_to(phi, shape), xp.broadcast_to(v, shape)
    return _jacobian_apply(xp, -phi, v, inverse, coefficients)


def _quadratic_coefficients(xp: Any, t2: Any) -> tuple[Any, Any, Any]:
    """``(b, d1, d2)`` of :func:`_quadratic` at ``t2 = |r|^2`` ``(..., 1)``."""
    _, b = jacobian_coefficients(xp, t2, False)
    d1, d2 = rate_coefficients(xp, t2)
    return b, d1, d2


def _quadratic(xp: Any, r: Any, v: Any, coefficients: Any = None) -> Any:
    """The part of the angular acceleration quadratic in ``v = r'``: ``(r.v) (d1 r x v +
    d2 r x (r x v)) + b v x (r x v)`` (the kernels' ``quadratic_term``, the same series;
    ``coefficients`` those of :func:`_quadratic_coefficients` computed before)."""
    if coefficients is None:
        coefficients = _quadratic_coefficients(xp, xp.sum(r * r, axis=-1, keepdims=True))
    b, d1, d2 = coefficients
    c = cross(xp, r, v)
    dp = xp.sum(r * v, axis=-1, keepdims=True)
    return dp * (d1 * c + d2 * cross(xp, r, c)) + b * cross(xp, v, c)


def _quiet(xp: Any) -> Any:
    """``np.errstate(all="ignore")`` for every library but torch, whose arithmetic never
    warns and whose compiler cannot trace numpy's error state (a graph break)."""
    return contextlib.nullcontext() if is_torch(xp) else np.errstate(all="ignore")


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
    with _quiet(xp):  # (numpy-backed arrays) a diverged iteration is reported below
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

    # the arcs' coefficients are the same at every step: computed once, not in each step of
    # the loop torch.compile unrolls (its graph for 8 keys: 3818 nodes, not 18967)
    t2 = xp.sum(lo_rv * lo_rv, axis=-1, keepdims=True)
    inverse_jr, quadratic = jacobian_coefficients(xp, t2, True), _quadratic_coefficients(xp, t2)

    def step(x: Any, done: Any) -> tuple[Any, Any]:  # once converged, x stays (as the numpy path stops)
        y = b0 - _quadratic(xp, lo_rv, _jr(xp, lo_rv, x, True, inverse_jr), quadratic)
        new = xp.reshape(xp.matmul(xp.reshape(y, (1, 3 * p)), inv_t), (p, 3))
        moved = xp.all(xp.abs(new - x) <= tol * (unit + xp.abs(new)))
        return xp.where(done, x, new), done | moved

    x, done = hi_rv / hi_d, xp.zeros_like(unit) > 0.0
    # converged, or diverged beyond the float range (iterates that are not finite stay
    # so). Unrolled under torch.compile (about 6 s to compile): with torch's while_loop
    # here, Dynamo (torch 2.13) drops the attributes that the constructor of the spline
    # being built sets after it (an AttributeError at its first call)
    x, done = iterate(is_lazy(x) or is_lazy(inv_t), _SPLINE_MAX_ITER, step, (x, done),
                      lambda x, done: done | ~xp.all(xp.isfinite(x)), torch_loop=False)  # fmt: skip
    return x, done


def spline_keys(keys: Any, coefficients: Any, times: Any, t: Any, order: int = 0, exponent: int = 0) -> Any:
    """The rotation spline at ``t`` of any shape: unit quaternions ``t.shape + (4,)``
    (``order=0``), body-frame angular velocities (1) or accelerations (2) ``t.shape +
    (3,)``; ``times`` and ``coefficients`` scaled by ``2^exponent``, ``t`` and the rates in
    the original unit. At a key, the segment after it (the curve is C2 there)."""
    xp = namespace(keys, coefficients, times, t)
    if not is_foreign(keys):  # a numpy curve at queries of another library
        t, keys, coefficients, times = join_queries(xp, t, keys, coefficients, times)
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


# -- the pose spline -------------------------------------------------------------------------


def pose_spline_coefficients(q: Any, t: Any, times: Any) -> tuple[Any, ...]:
    """The pose spline through key poses ``q (n, 4)``, ``t (n, 3)`` at strictly increasing
    ``times (n,)``, as :func:`pose_spline_keys` takes it: the rotation spline of
    :func:`spline_coefficients` and the C2 cubic through the translations whose rates at
    the end keys are the end segments' mean rates, both in the time unit
    :func:`spline_time_exponent` chooses (``functional.pose``'s construction). Eager keys
    the numpy path rejects raise its ValueErrors; traced ones give NaN coefficients."""
    xp = namespace(q, t, times)
    ref = next((a for a in (q, t, times) if is_foreign(a)), q)  # the library, dtype and device of the result
    q, t, times = (asarray_like(xp, a, ref) for a in (q, t, times))
    keys = key_quats(q)
    exponent = spline_time_exponent(times)
    scaled = spline_times(times, exponent)
    rotation = spline_coefficients(keys, scaled)
    with _quiet(xp):  # (numpy-backed arrays) overflow is reported below
        rates = _cubic_rates(xp, t, scaled[1:] - scaled[:-1])
    bad = ~xp.all(xp.isfinite(rates))
    check(bad, bad, lambda _: "expected key translations a cubic spline can represent: its rates overflow the float range")
    if is_lazy(rates) or is_lazy(bad):
        rates = xp.where(bad, xp.full_like(rates, math.nan), rates)
    return keys, scaled, exponent, rotation, t, rates


def _cubic_rates(xp: Any, y: Any, h: Any) -> Any:
    """The rates ``(m + 1, 3)`` at the keys ``y (m + 1, 3)`` (intervals ``h (m,)``) of the
    C2 cubic spline whose end rates are the end segments' mean rates: the kernel's
    ``cubic_rates`` system, row ``j`` ``2 v_j-1 / h_j-1 + 4 (1/h_j-1 + 1/h_j) v_j + 2 v_j+1
    / h_j = 6 (d_j-1 / h_j-1^2 + d_j / h_j^2)``, solved densely."""
    d, hc = y[1:, :] - y[:-1, :], h[:, None]
    first, last = d[:1, :] / hc[:1, :], d[-1:, :] / hc[-1:, :]
    p = h.shape[0] - 1
    if p == 0:
        return cat(xp, [first, last], axis=0)
    lo, up = 2.0 / h[:-1], 2.0 / h[1:]
    diag = 4.0 * (1.0 / h[:-1] + 1.0 / h[1:])
    r, c = xp.reshape(xp.arange(p), (p, 1)), xp.reshape(xp.arange(p), (1, p))
    none = xp.zeros((p, p), dtype=h.dtype, **({"device": h.device} if is_torch(xp) else {}))
    a = xp.where(r == c, diag[:, None], xp.where(c == r - 1, lo[:, None], xp.where(c == r + 1, up[:, None], none)))
    k, zero = r, xp.zeros_like(d[1:, :])
    b = (6.0 * (d[:-1, :] / hc[:-1, :] ** 2 + d[1:, :] / hc[1:, :] ** 2)
         - xp.where(k == 0, lo[:1, None] * first, zero) - xp.where(k == p - 1, up[-1:, None] * last, zero))  # fmt: skip
    return cat(xp, [first, xp.linalg.solve(a, b), last], axis=0)


def _cubic(xp: Any, spline: tuple[Any, ...], x: Any, order: int) -> Any:
    """The translation spline's value, rate or acceleration ``x.shape + (3,)`` at ``x`` (in
    the caller's time unit: rates converted back from the spline's); the kernel's
    ``cubic_keys_rows``, the end segments' cubics continuing beyond the keys."""
    _, times, exponent, _, y, rates = spline
    flat = xp.reshape(_ldexp(xp, x, exponent), (-1,))
    seg = locate(xp, times, flat)
    nxt = seg + 1
    t0 = take(xp, times, seg)
    h, tau = (take(xp, times, nxt) - t0)[:, None], (flat - t0)[:, None]
    v0, v1 = take(xp, rates, seg), take(xp, rates, nxt)
    y0 = take(xp, y, seg)
    slope = (take(xp, y, nxt) - y0) / h
    c1 = (3.0 * slope - 2.0 * v0 - v1) / h
    c0 = (v0 + v1 - 2.0 * slope) / (h * h)
    if order == 0:
        out = y0 + ((c0 * tau + c1) * tau + v0) * tau
    elif order == 1:
        out = (3.0 * c0 * tau + 2.0 * c1) * tau + v0
    else:
        out = 6.0 * c0 * tau + 2.0 * c1
    return xp.reshape(_ldexp(xp, out, exponent * order), tuple(x.shape) + (3,))


def pose_spline_keys(spline: tuple[Any, ...], x: Any, order: int = 0, frame: str = "body") -> Any:
    """The pose spline of :func:`pose_spline_coefficients` at times ``x (...)``: poses
    ``(q, t)`` (``order=0``), or twists ``x.shape + (6,)`` (1) or their time derivatives
    (2), rotation part first, in ``frame`` ``"body"``, ``"spatial"`` or ``"world"`` (the
    six numbers of :func:`orientation.functional.pose.pose_spline_keys`). Differentiable in
    the keys and in ``x``."""
    choice(frame, "frame", ("body", "spatial", "world"))
    xp = namespace(spline[0], x)
    if not is_foreign(spline[0]):  # numpy's spline (float64) at queries of another library joins their library
        x, *joined = join_queries(xp, x, *spline)
        spline = tuple(joined)
    keys, times, exponent, rotation = spline[:4]
    x = asarray_like(xp, x, keys)
    q = spline_keys(keys, rotation, times, x, 0, exponent)
    if order == 0:
        return q, _cubic(xp, spline, x, 0)
    omega = spline_keys(keys, rotation, times, x, 1, exponent)
    v = _cubic(xp, spline, x, 1)
    if order == 1:
        if frame == "body":
            return cat(xp, [omega, quat_rotate(quat_conjugate(q), v)])
        omega_s = quat_rotate(q, omega)
        linear = v if frame == "world" else v - cross(xp, omega_s, _cubic(xp, spline, x, 0))
        return cat(xp, [omega_s, linear])
    alpha = spline_keys(keys, rotation, times, x, 2, exponent)
    acc = _cubic(xp, spline, x, 2)
    if frame == "body":
        qc = quat_conjugate(q)
        return cat(xp, [alpha, quat_rotate(qc, acc) - cross(xp, omega, quat_rotate(qc, v))])
    alpha_s = quat_rotate(q, alpha)
    if frame == "world":
        return cat(xp, [alpha_s, acc])
    omega_s = quat_rotate(q, omega)
    return cat(xp, [alpha_s, acc - cross(xp, alpha_s, _cubic(xp, spline, x, 0)) - cross(xp, omega_s, v)])
