"""Statistics of rotations: means (chordal, geodesic, robust) and sampling around a mean.

Functions take and return plain arrays of unit quaternions ``(..., 4)``, scalar-first
``(w, x, y, z)``. Every mean is insensitive to the sign of each quaternion (``q`` and
``-q`` are one rotation) and returns ``w >= 0``. Formulas: ``orientation._kernels.geometry``
(``mean_rows``, Markley's matrix and its top eigenvector); the geodesic and median
refinements are written here in terms of :mod:`.quaternion` and :mod:`.rotvec`. Arrays
of other array-API libraries go to :func:`orientation.xp.statistics.mean`.
"""

from __future__ import annotations

from typing import Any, Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._kernels import geometry as _kg
from .._validate import ConvergenceWarning, as_array, as_shape, choice, warn
from ._seam import array_api
from .geometry import DEGENERATE_GAP
from .quaternion import quat_compose, quat_conjugate, quat_multiply
from .rotvec import quat_from_rotvec, rotvec_from_quat

__all__ = ["mean", "MeanInfo", "sample"]

Method = Literal["chordal", "geodesic", "median"]


class MeanInfo(NamedTuple):
    """How a mean was found.

    gap : ndarray, shape (...)
        ``(lambda_1 - lambda_2) / sum w`` of Markley's matrix, in [0, 1]: 0 when the
        chordal mean is not unique; the chordal mean is determined to about ``eps / gap``.
    iterations : ndarray of int, shape (...)
        Iterations of the geodesic or median refinement (0 for ``"chordal"``).
    converged : ndarray of bool, shape (...)
        Whether the last step was below ``tol`` within ``max_iterations``.
    """

    gap: NDArray[np.floating]
    iterations: NDArray[np.integer]
    converged: NDArray[np.bool_]


def _axes(axis: Any, ndim: int) -> tuple[int, ...]:
    if axis is None:
        return tuple(range(ndim))
    axes = (axis,) if isinstance(axis, int | np.integer) else tuple(axis)
    out = []
    for a in axes:
        if not -ndim <= a < ndim:
            raise ValueError(f"axis {a} is out of bounds for a batch of {ndim} dimensions")
        out.append(int(a) % ndim)
    return tuple(sorted(set(out)))


def _chordal(q: np.ndarray, w: np.ndarray | None, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Chordal means and eigenvalue gaps of the ``P = len(q) / n`` sets of ``q``;
    ``w`` None for unit weights."""
    p = q.shape[0] // n
    if n == 1:  # each set is one rotation, its own mean; M = w q q^T has gap (w - 0) / w = 1
        return np.where(q[:, :1] < 0, -q, q), np.ones(p)
    out, gap = np.empty((p, 4)), np.empty(p)
    if p == 1 and n >= _MATMUL_MIN and w is None:
        # one large unweighted set: M = q^T q as one matrix product (BLAS), quicker than
        # the summing loop when q is not in cache (weighted sets take the loop, which
        # needs no scaled copy)
        _kg.mean_of_moments_rows((q.T @ q)[None], np.array([float(n)]), out, gap)
        return out, gap
    kern = _kg.mean_rows.py if p == 1 and n <= 4 else _kg.mean_rows
    kern(q, np.broadcast_to(1.0, q.shape[:1]) if w is None else w, n, out, gap)
    return out, gap


_MATMUL_MIN = 4096


@array_api
def mean(
    q: np.ndarray,
    weights: ArrayLike | None = None,
    *,
    axis: int | tuple[int, ...] | None = None,
    method: Method = "chordal",
    max_iterations: int = 64,
    tol: float | None = None,
    return_info: bool = False,
) -> NDArray[np.floating] | tuple[NDArray[np.floating], MeanInfo]:
    """Mean rotation over the batch axes ``axis`` (all by default).

    Parameters
    ----------
    q : ndarray, shape (..., 4)
        Unit quaternions.
    weights : array_like, shape broadcastable to the batch shape, optional
        Nonnegative, some positive in every set; ones by default.
    axis : int or tuple of int, optional
        Batch axes to average over; the others stay.
    method : {"chordal", "geodesic", "median"}
        ``"chordal"``: the minimiser of ``sum w |R - R_i|_F^2``, the eigenvector of the
        largest eigenvalue of ``M = sum w q q^T`` (Markley, Cheng, Crassidis & Oshman,
        "Averaging quaternions", J. Guid. Control Dyn. 30(4), 2007, eq. 13), as scipy's
        ``Rotation.mean``. ``"geodesic"``: the Karcher mean, minimiser of
        ``sum w t_i^2`` with ``t_i`` the angle to ``R_i``, by the Gauss-Newton iteration
        ``m <- m exp(sum w log(m* q_i) / sum w)`` from the chordal mean (Hartley et al.,
        "Rotation averaging", IJCV 103, 2013, alg. 1). ``"median"``: the robust L1 mean,
        minimiser of ``sum w t_i``, by Weiszfeld's iteration on SO(3) (Hartley, Aftab &
        Trumpf, "L1 rotation averaging using the Weiszfeld algorithm", CVPR 2011, alg. 1).
    max_iterations, tol : int, float
        Bounds of the iterations; ``tol`` (rad, default ``sqrt(eps)``) on the step angle.
        Sets whose iteration is still moving after ``max_iterations`` steps get their last
        iterate, and a :class:`~orientation.ConvergenceWarning` says how many there are
        (unless ``return_info``, whose ``converged`` says which).
    return_info : bool
        Also return a :class:`MeanInfo`.

    A set whose chordal mean is not unique (eigenvalue gap below ``DEGENERATE_GAP``,
    for instance two rotations half a turn apart) is a ValueError naming it, rather than
    an arbitrary answer.
    """
    choice(method, "method", ("chordal", "geodesic", "median"))
    batch = q.shape[:-1]
    if q.size == 0:
        raise ValueError("the mean of an empty set of rotations is undefined")
    axes = _axes(axis, len(batch))
    keep = tuple(i for i in range(len(batch)) if i not in axes)
    out_batch = tuple(batch[i] for i in keep)
    n = int(np.prod([batch[i] for i in axes])) if axes else 1
    last = tuple(range(len(batch) - len(axes), len(batch)))
    qr = np.ascontiguousarray(np.moveaxis(q, axes, last), dtype=np.float64).reshape(-1, 4)
    wr = None
    if weights is not None:
        w = as_array(weights, (), "weights")
        try:
            w = np.broadcast_to(w, batch)
        except ValueError:
            raise ValueError(f"expected weights broadcastable to the batch shape {batch}, got {w.shape}") from None
        if not (np.isfinite(w).all() and (w >= 0).all()):
            raise ValueError("expected finite nonnegative weights")
        wr = np.ascontiguousarray(np.moveaxis(w, axes, last), dtype=np.float64).reshape(-1)
        with np.errstate(over="ignore"):  # an infinite total is rescaled below
            totals = wr.reshape(-1, n).sum(axis=-1)
        if not (totals > 0).all():
            raise ValueError("expected some positive weight in every set, got all-zero weights")
        far = ~((totals >= 1e-150) & (totals <= 1e150))  # sums that would leave the float range
        if far.any():  # the mean does not change when a set's weights are scaled: by 2^-k, exactly
            sets = wr.reshape(-1, n).copy()
            sets[far] = np.ldexp(sets[far], -np.frexp(sets[far].max(axis=1))[1][:, None])
            wr = sets.reshape(-1)
    m, gap = _chordal(qr, wr, n)
    bad = np.flatnonzero(gap <= DEGENERATE_GAP)
    if bad.size:
        where = f" (set {tuple(map(int, np.unravel_index(bad[0], out_batch)))})" if out_batch else ""
        raise ValueError(no_unique_mean(bad.size, gap.size, where, float(gap[bad[0]])))
    iterations = np.zeros(m.shape[0], dtype=int)
    converged = np.ones(m.shape[0], dtype=bool)
    if method != "chordal":
        limit = float(np.sqrt(np.finfo(np.float64).eps)) if tol is None else float(tol)
        sets = qr.reshape(-1, n, 4)
        set_weights = np.broadcast_to(1.0 if wr is None else wr, qr.shape[:1]).reshape(-1, n)
        m, iterations, converged = _refine(m, sets, set_weights, method, int(max_iterations), limit)
        short = int(converged.size - np.count_nonzero(converged))
        if short and not return_info:
            warn_unconverged(short, converged.size, int(max_iterations), method, limit)
    dtype = np.float32 if q.dtype == np.float32 else np.float64
    out = m.reshape(out_batch + (4,)).astype(dtype, copy=False)
    if not return_info:
        return out
    return out, MeanInfo(gap.reshape(out_batch), iterations.reshape(out_batch), converged.reshape(out_batch))


def no_unique_mean(k: int, p: int, where: str, gap: float) -> str:
    """The error of ``k`` of ``p`` sets whose chordal mean is not unique, the first at ``where``."""
    return (
        f"{k} of {p} sets have no unique mean{where}: the top two eigenvalues "
        f"of sum w q q^T coincide (gap {gap:.3g})"
    )


def warn_unconverged(short: int, p: int, max_iterations: int, method: str, limit: float) -> None:
    """The warning for ``short`` of ``p`` sets whose iteration did not converge."""
    warn(
        f"{short} of {p} sets did not converge within max_iterations={max_iterations} "
        f"(the {method} mean's last step was above tol={limit:.3g} rad), so they are the last iterate: "
        "raise max_iterations or tol, pass return_info=True to check MeanInfo.converged instead, or "
        "warnings.simplefilter('ignore' or 'error', orientation.ConvergenceWarning) to silence or escalate this",
        ConvergenceWarning,
    )


def _refine(
    m: np.ndarray, q: np.ndarray, w: np.ndarray, method: str, max_iterations: int, tol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    iterations = np.zeros(m.shape[0], dtype=int)
    converged = np.zeros(m.shape[0], dtype=bool)
    active = np.arange(m.shape[0])
    for _ in range(max_iterations):
        if active.size == 0:
            break
        cur = m[active]
        v = rotvec_from_quat(quat_multiply(quat_conjugate(cur)[:, None, :], q[active]))
        wa = w[active]
        if method == "geodesic":
            step = np.einsum("pn,pnk->pk", wa, v) / wa.sum(axis=-1)[:, None]
        else:
            t = np.linalg.norm(v, axis=-1)
            # Weiszfeld weights w / t; samples at the current estimate (t ~ 0) are skipped,
            # as in Hartley et al. 2011, alg. 1
            near = t <= 1e-12
            inv = np.where(near, 0.0, wa / np.where(near, 1.0, t))
            den = inv.sum(axis=-1)
            step = np.einsum("pn,pnk->pk", inv, v) / np.where(den > 0, den, 1.0)[:, None]
        m[active] = quat_compose(cur, quat_from_rotvec(step))
        iterations[active] += 1
        done = np.linalg.norm(step, axis=-1) <= tol
        converged[active[done]] = True
        active = active[~done]
    m = np.where(m[:, :1] < 0, -m, m)
    return m, iterations, converged


def sample(
    q: np.ndarray, spread: ArrayLike, shape: int | tuple[int, ...] = (), rng: Any = None
) -> NDArray[np.floating]:
    """Random rotations ``shape + (...) + (4,)`` around unit quaternions ``q`` ``(..., 4)``.

    ``m exp(spread e)`` with ``e`` standard normal in R^3: an isotropic Gaussian in the
    tangent space at ``m`` (body-frame perturbation), ``spread`` ``(...)`` the standard
    deviation per axis in radians (so the angle from ``m`` has RMS ``sqrt(3) spread``).
    Meant for spreads well below pi, where the wrapped distribution is close to Gaussian.
    """
    s = as_array(spread, (), "spread")
    if not (np.isfinite(s).all() and (s >= 0).all()):
        raise ValueError("expected finite nonnegative spread (radians)")
    g = np.random.default_rng(rng)
    batch = np.broadcast_shapes(q.shape[:-1], s.shape)
    e = g.standard_normal(as_shape(shape) + batch + (3,)) * s[..., None]
    return quat_compose(q, quat_from_rotvec(e))
