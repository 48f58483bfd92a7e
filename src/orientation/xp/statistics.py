"""Means of rotations on arrays of any array-API library: the chordal mean of
:func:`orientation._kernels.geometry.mean_rows` (the top eigenvector of ``sum w q q^T``,
by ``eigh``) and the geodesic and median refinements of
:func:`orientation.functional.statistics.mean`, branch-free.

Same names, arguments and results as :mod:`orientation.functional.statistics`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._backend import asarray_like, check, eps, is_foreign, is_lazy, iterate, namespace, poison, safe_norm, sign_nonneg
from .._validate import as_array, choice
from ..functional.sixd import _transpose
from ..functional.statistics import MeanInfo, _axes, no_unique_mean, warn_unconverged
from ._ops import amax, count, permute
from .geometry import top_eigh
from .quaternion import quat_compose, quat_conjugate, quat_multiply
from .rotvec import _constant, quat_from_rotvec, rotvec_from_quat

__all__ = ["mean"]


def mean(
    q: Any, weights: Any = None, *, axis: int | tuple[int, ...] | None = None, method: str = "chordal",
    max_iterations: int = 64, tol: float | None = None, return_info: bool = False,
) -> Any:
    """The mean rotation over the batch axes ``axis`` (all by default): see
    :func:`orientation.functional.statistics.mean` (the same arguments, results, warnings
    and errors; ``MeanInfo`` holds arrays of ``q``'s library).

    The chordal mean is the top eigenvector of ``M = sum w q q^T`` (Markley et al. 2007,
    eq. 13) by :func:`orientation.xp.geometry.top_eigh`, with ``w >= 0`` as the kernel
    returns it; the weights are first divided by their largest in each set (a constant:
    the mean does not change), so that no sum leaves the float range. A set whose top
    two eigenvalues coincide (within ``64 eps`` of ``sum w``, eps of ``q``'s dtype) has
    no unique mean: eager input raises numpy's ValueError; traced input gets NaN for that
    set, with gradient 0. The geodesic and median iterations run on eager arrays until
    every set has converged (one boolean read per step) and under tracing for
    ``max_iterations`` steps, converged sets held fixed by ``where``; their gradients are
    those of the unrolled iteration.
    """
    choice(method, "method", ("chordal", "geodesic", "median"))
    xp = namespace(q, weights)
    batch = tuple(int(d) for d in q.shape[:-1])
    if math.prod(q.shape) == 0:
        raise ValueError("the mean of an empty set of rotations is undefined")
    group = grouping(batch, axis)
    out_batch, n = group[2], group[3]
    sets = grouped(xp, q, group, (4,))
    bad = None
    w = set_weights(xp, weights, q, group)
    subject = w if w is not None and is_lazy(w) else q
    lazy = is_lazy(subject)
    if w is not None:
        negative = ~(xp.isfinite(w) & (w >= 0.0))
        check(subject, negative, lambda i: "expected finite nonnegative weights")
        w = xp.where(negative, xp.zeros_like(w), w)
        top = _constant(xp, amax(xp, w, -1, keepdims=True))
        none = top[..., 0] <= 0.0
        check(subject, none, lambda i: "expected some positive weight in every set, got all-zero weights")
        bad = xp.any(negative, axis=-1) | none
        w = w / xp.where(none[..., None], xp.ones_like(top), top)
    if n == 1:  # each set is one rotation, its own mean; M = w q q^T has gap (w - 0) / w = 1
        m = sets[..., 0, :] * sign_nonneg(xp, sets[..., 0, :1])
        gap = xp.ones_like(m[..., 0])
    else:
        weighted = sets if w is None else sets * w[..., None]
        total = float(n) if w is None else xp.sum(w, axis=-1)
        l1, l2, v = top_eigh(xp, _transpose(xp, weighted) @ sets)
        m = v * sign_nonneg(xp, v[..., :1])
        gap = (l1 - l2) / total
        flat = gap <= 64.0 * eps(m)

        def message(index: Any) -> str:
            where = f" (set {index})" if out_batch else ""
            k = count(xp, flat)
            g = float(gap[index] if index else gap)
            return no_unique_mean(k, math.prod(out_batch), where, g)

        check(subject, flat, message)
        bad = flat if bad is None else bad | flat
    iterations = xp.zeros_like(m[..., 0], dtype=xp.int64)
    converged = xp.ones_like(m[..., 0], dtype=xp.bool)
    if method != "chordal":
        limit = math.sqrt(eps(m)) if tol is None else float(tol)
        if w is None:
            w = xp.ones_like(sets[..., 0])
        m, iterations, converged = _refine(xp, m, sets, w, method, int(max_iterations), limit, lazy)
        short = math.prod(out_batch) - count(xp, converged) if not lazy else 0
        if short and not return_info:
            warn_unconverged(short, math.prod(out_batch), int(max_iterations), method, limit)
    if bad is not None:
        m = poison(xp, bad, m)
    if not return_info:
        return m
    return m, MeanInfo(gap, iterations, converged)


def grouping(batch: tuple[int, ...], axis: Any) -> tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...], int]:
    """``(kept axes, averaged axes, the result's batch shape, the size of each set)``."""
    axes = _axes(axis, len(batch))
    keep = tuple(i for i in range(len(batch)) if i not in axes)
    # a list: torch.compile cannot pass a generator to math.prod (a graph break)
    return keep, axes, tuple(batch[i] for i in keep), math.prod([batch[i] for i in axes])


def grouped(xp: Any, x: Any, group: tuple[Any, ...], tail: tuple[int, ...]) -> Any:
    """``x`` ``batch + tail`` as sets ``out_batch + (n,) + tail`` (the averaged axes last)."""
    keep, axes, out_batch, n = group
    rest = tuple(range(len(keep) + len(axes), len(keep) + len(axes) + len(tail)))
    return xp.reshape(permute(xp, x, keep + axes + rest), out_batch + (n,) + tail)


def set_weights(xp: Any, weights: Any, ref: Any, group: tuple[Any, ...]) -> Any:
    """The weights (None, or broadcastable to the batch shape) as sets ``out_batch + (n,)``,
    in ``ref``'s library; ValueError for a shape that does not broadcast."""
    if weights is None:
        return None
    batch = tuple(int(d) for d in ref.shape[:-1])
    w = weights if is_foreign(weights) else asarray_like(xp, as_array(weights, (), "weights"), ref)
    try:
        fits = tuple(np.broadcast_shapes(tuple(w.shape), batch)) == batch
    except ValueError:
        fits = False
    if not fits:
        raise ValueError(f"expected weights broadcastable to the batch shape {batch}, got {tuple(w.shape)}")
    return grouped(xp, xp.broadcast_to(w, batch), group, ())


def _refine(
    xp: Any, m: Any, q: Any, w: Any, method: str, max_iterations: int, tol: float, lazy: bool
) -> tuple[Any, Any, Any]:
    """The geodesic (Gauss-Newton) or median (Weiszfeld) iteration of
    :func:`orientation.functional.statistics._refine` from the chordal means ``m (..., 4)``
    of the sets ``q (..., n, 4)`` with weights ``w (..., n)``: each step
    ``m <- m exp(step)`` for the sets still moving, converged ones held by ``where``.
    Traced, the steps are one loop body to compile (:func:`orientation._backend.iterate`);
    eager input stops once every set has converged."""

    def advance(m: Any, iterations: Any, converged: Any) -> tuple[Any, Any, Any]:
        v = rotvec_from_quat(quat_multiply(quat_conjugate(m)[..., None, :], q))
        if method == "geodesic":
            step = xp.sum(w[..., None] * v, axis=-2) / xp.sum(w, axis=-1)[..., None]
        else:
            t = safe_norm(xp, xp.sum(v * v, axis=-1))
            # Weiszfeld weights w / t; samples at the current estimate (t ~ 0) are skipped,
            # as in Hartley et al. 2011, alg. 1
            near = t <= 1e-12
            inv = xp.where(near, xp.zeros_like(t), w / xp.where(near, xp.ones_like(t), t))
            den = xp.sum(inv, axis=-1)
            step = xp.sum(inv[..., None] * v, axis=-2) / xp.where(den > 0.0, den, xp.ones_like(den))[..., None]
        moving = ~converged
        m = xp.where(moving[..., None], quat_compose(m, quat_from_rotvec(step)), m)
        iterations = iterations + xp.where(moving, xp.ones_like(iterations), xp.zeros_like(iterations))
        converged = converged | (moving & (safe_norm(xp, xp.sum(step * step, axis=-1)) <= tol))
        return m, iterations, converged

    state = (m, xp.zeros_like(m[..., 0], dtype=xp.int64), xp.zeros_like(m[..., 0], dtype=xp.bool))
    state = iterate(lazy, max_iterations, advance, state, lambda m, iterations, converged: xp.all(converged))
    m, iterations, converged = state
    return m * sign_nonneg(xp, m[..., :1]), iterations, converged
