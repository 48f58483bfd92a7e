"""Geometry of rotations: shortest arcs, frames from two directions, optimal alignment of
vector sets (Wahba's problem), swing-twist decomposition and distance metrics.

Functions take and return plain arrays: vectors ``(..., 3)`` (array_like, checked here),
unit quaternions ``(..., 4)`` scalar-first ``(w, x, y, z)`` (float arrays). Rotations are
active on column vectors: the rotation returned by ``between(u, v)`` satisfies
``R u / |u| = v / |v|``. Batch shapes broadcast. Formulas: ``orientation._kernels.geometry``
(shortest arcs, frames, swing-twist, distances, Davenport's q-method).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._kernels import geometry as _kg
from .._validate import as_array, choice, warn
from ._plumbing import map_rows
from ._seam import array_api
from .matrix import matrix_from_quat
from .quaternion import quat_multiply

__all__ = [
    "between", "look_at", "quat_from_basis", "align_vectors", "swing_twist", "distance", "group_reduce", "DEGENERATE_GAP",
]

_EPS = float(np.finfo(np.float64).eps)
#: A top-eigenvalue gap below this multiple of eps times the problem's scale cannot be
#: told from zero: the solution is then not unique (or not determined by the data).
DEGENERATE_GAP = 64.0 * _EPS


def _vectors(v: Any, name: str) -> np.ndarray:
    a = as_array(v, (3,), name)
    if not np.isfinite(a).all():
        raise ValueError(f"expected finite {name}, got NaN or infinity")
    return a


def between(u: ArrayLike, v: ArrayLike) -> NDArray[np.floating]:
    """The shortest-arc rotation taking direction ``u`` to direction ``v`` ``(..., 3)``.

    Returns unit quaternions ``(..., 4)`` with ``w >= 0``. The angle is Kahan's
    ``2 atan2(|u - v|, |u + v|)`` of the normalised vectors, accurate at every angle.
    Exactly antiparallel vectors have no unique shortest arc; they get the half turn
    about ``u x e``, normalised, where ``e`` is the coordinate axis least aligned with
    ``u`` (the first on ties). Zero or non-finite vectors are a ValueError.
    """
    a = as_array(u, (3,), "vectors u")
    b = as_array(v, (3,), "vectors v")
    return map_rows(_kg.shortest_arc, _kg.shortest_arc_rows, [(a, 1), (b, 1)], [(4,)], "vector", status=True)[0]


_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def _axis(a: Any, name: str) -> np.ndarray:
    if isinstance(a, str):
        sign = -1.0 if a.startswith("-") else 1.0
        key = a.lstrip("+-")
        if key not in _AXES:
            raise ValueError(f"expected {name} as 'x', 'y', 'z' (optionally signed) or a vector, got {a!r}")
        return sign * np.array(_AXES[key])
    return _vectors(a, name)


def look_at(
    forward: ArrayLike, up: ArrayLike, *, forward_axis: Any = "x", up_axis: Any = "z"
) -> NDArray[np.floating]:
    """The rotation that points ``forward_axis`` along ``forward`` and tilts ``up_axis``
    toward ``up``, as unit quaternions ``(..., 4)``.

    The body's ``forward_axis`` is mapped exactly onto ``forward``; its ``up_axis`` goes
    to the direction in the plane of ``forward`` and ``up`` closest to ``up``
    (Gram-Schmidt on the cross product, so ``up`` need not be perpendicular). The default
    body axes are x forward, z up (vehicles, ROS REP 103); for an OpenGL camera use
    ``forward_axis="-z", up_axis="y"``, for an OpenCV camera ``forward_axis="z",
    up_axis="-y"``. Axes are ``"x"``, ``"-y"``, ... or vectors ``(..., 3)``.

    ValueError when ``forward`` and ``up`` (or the two body axes) are parallel up to
    rounding, zero, or not finite.
    """
    f = _vectors(forward, "forward vectors")
    u = _vectors(up, "up vectors")
    fa = _axis(forward_axis, "forward_axis")
    ua = _axis(up_axis, "up_axis")
    return map_rows(
        _kg.frame_quat, _kg.frame_quat_rows, [(f, 1), (u, 1), (fa, 1), (ua, 1)], [(4,)], "look-at pair", status=True
    )[0]


def quat_from_basis(
    x: ArrayLike | None = None, y: ArrayLike | None = None, z: ArrayLike | None = None
) -> NDArray[np.floating]:
    """The rotation whose matrix has the given directions as columns: exactly two of the
    images ``x, y, z`` ``(..., 3)`` of the body axes. The first given is kept exactly,
    the second is made perpendicular to it (as :func:`look_at`). For three columns use
    ``Rotation.from_matrix``, which finds the nearest rotation.
    """
    given = [(k, v) for k, v in (("x", x), ("y", y), ("z", z)) if v is not None]
    if len(given) != 2:
        raise ValueError(f"expected exactly two of x, y, z, got {len(given)}")
    (k1, v1), (k2, v2) = given
    return look_at(v1, v2, forward_axis=k1, up_axis=k2)


def pair_weights(weights: Any, n: int, what: str) -> np.ndarray:
    """Weights ``(..., n)`` of ``n`` pairs (each a ``what``), checked for their shape only."""
    w = as_array(weights, (), "weights")
    if w.ndim == 0 or w.shape[-1] != n:
        raise ValueError(f"expected weights of shape (..., {n}), one per {what}, got {w.shape}")
    return w


def pair_batch(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> tuple[int, ...]:
    """The batch shape of problems of pairs ``a``, ``b`` ``(..., n, 3)`` with weights ``(..., n)``."""
    try:
        return np.broadcast_shapes(a.shape[:-2], b.shape[:-2], w.shape[:-1])
    except ValueError:
        raise ValueError(
            f"batch shapes of a {a.shape[:-2]}, b {b.shape[:-2]} and weights {w.shape[:-1]} do not broadcast"
        ) from None


def vector_pairs(va: Any, vb: Any) -> tuple[Any, Any, int]:
    """Vectors ``a``, ``b`` ``(..., n, 3)`` (one vector ``(3,)`` is one pair) of any array
    library, and ``n``; ValueError where the numbers of vectors differ or are 0."""
    if va.ndim == 1:
        va = va[None]
    if vb.ndim == 1:
        vb = vb[None]
    if va.shape[-2] != vb.shape[-2]:
        raise ValueError(
            f"expected as many vectors in a as in b, got shapes {tuple(va.shape)} and {tuple(vb.shape)} "
            "(axis -2 differs)"
        )
    n = int(va.shape[-2])
    if n == 0:
        raise ValueError("expected at least one pair of vectors, got none")
    return va, vb, n


def _align_inputs(a: Any, b: Any, weights: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[int, ...]]:
    va, vb, n = vector_pairs(as_array(a, (3,), "vectors a"), as_array(b, (3,), "vectors b"))
    if weights is None:
        w = np.broadcast_to(np.float64(1.0), (n,))
    else:
        w = pair_weights(weights, n, "vector pair")
        if not (w >= 0).all():
            raise ValueError("expected nonnegative weights, got negative or NaN values")
    batch = pair_batch(va, vb, w)
    wb = np.broadcast_to(w, batch + (n,))
    if weights is not None:
        inf = np.isinf(wb)
        if inf.any() and (inf.sum(axis=-1) > 1).any():
            raise ValueError("expected at most one infinite weight per problem")
        if n == 1 and not np.all(wb > 0):
            raise ValueError("expected a positive weight for the single pair, got 0")
        if n > 1 and not np.all(np.any(wb > 0, axis=-1)):
            raise ValueError("expected some positive weight in every problem, got all-zero weights")
    return va, vb, wb, batch


@array_api
def align_vectors(
    a: ArrayLike, b: ArrayLike, weights: ArrayLike | None = None, *, return_sensitivity: bool = False
) -> tuple[NDArray[np.floating], ...]:
    """The rotations ``R`` minimising ``sum_i w_i |a_i - R b_i|^2`` (Wahba's problem).

    Parameters
    ----------
    a, b : array_like, shape (..., n, 3)
        Corresponding vectors: ``R`` takes frame B to frame A, as in
        ``scipy.spatial.transform.Rotation.align_vectors``. Leading batch axes broadcast
        and give independent problems. Vectors are used as given (not normalised).
    weights : array_like, shape (..., n), optional
        Nonnegative; ones by default. One ``inf`` per problem aligns that pair exactly
        (its directions; the shortest arc) and then turns about it to fit the others best.
        A single pair (``n == 1``) is always the shortest arc.
    return_sensitivity : bool
        Also return the sensitivity matrices ``(..., 3, 3)``: ``mean(w) (tr(B R^T) I -
        B R^T)^-1`` with ``B = sum w a b^T``, the covariance of the rotation-vector error
        in frame A per unit observation variance (Markley & Crassidis, "Fundamentals of
        Spacecraft Attitude Determination and Control", 2014, sec. 5.5.3; as scipy).

    Returns
    -------
    quat : ndarray, shape (..., 4)
        Unit quaternions with ``w >= 0``.
    rms : ndarray, shape (...)
        Weighted RMS residual ``sqrt(sum w |a - R b|^2 / sum w)``, summed directly (scipy's
        ``rssd`` is ``rms * sqrt(sum w)``). With an infinite weight, over the other pairs.
    sensitivity : ndarray, shape (..., 3, 3)
        Only with ``return_sensitivity=True``.

    Davenport's q-method (eigenvector of the largest eigenvalue of the 4x4 matrix ``K``,
    by Jacobi rotations in a compiled kernel). Problems whose solution is not unique (all
    vectors parallel) are reported with an OrientationWarning; ValueError for zero
    vectors, non-finite values, mismatched shapes, negative or all-zero weights.
    """
    va, vb, wb, batch = _align_inputs(a, b, weights)
    n = va.shape[-2]
    if return_sensitivity and (n == 1 or np.isinf(wb).any()):
        raise ValueError("the sensitivity matrix is infinite for a single pair or an infinite weight")
    rows_a = np.ascontiguousarray(np.broadcast_to(va, batch + (n, 3)), dtype=np.float64).reshape(-1, 3)
    rows_b = np.ascontiguousarray(np.broadcast_to(vb, batch + (n, 3)), dtype=np.float64).reshape(-1, 3)
    rows_w = wb.reshape(-1) if wb.ndim == 1 else np.ascontiguousarray(wb, dtype=np.float64).reshape(-1)
    if rows_w.dtype != np.float64:
        rows_w = rows_w.astype(np.float64)
    p = rows_a.shape[0] // n
    quat, bmat = np.empty((p, 4)), np.empty((p, 9))
    rms, gap, lam, scale = np.empty(p), np.empty(p), np.empty(p), np.empty(p)
    bad = _align_kernel(p, n)(rows_a, rows_b, rows_w, n, quat, rms, gap, bmat, lam, scale)
    if bad >= 0:
        where = tuple(map(int, np.unravel_index(bad, batch + (n,))))
        name = "a" if not np.any(rows_a[bad] != 0) else "b"
        raise ValueError(f"expected nonzero vectors, got a zero vector in {name} at index {where}")
    # Problems whose sums leave the comfortable float range (vectors of 1e-200 or 1e200,
    # huge weights, a and b of very different sizes) are solved again as unit vectors
    # with weights w |a| |b| relative to the largest: the same rotation.
    sens_factor = None
    if p == 1:  # a single problem: no numpy calls on the hot path
        redo = None if _SCALE_MIN <= float(scale[0]) <= _SCALE_MAX else np.ones(1, dtype=bool)
    else:
        redo = ~((scale >= _SCALE_MIN) & (scale <= _SCALE_MAX))
        redo = redo if redo.any() else None
    if redo is not None:
        rows_w, sens_factor = _align_rescaled(rows_a, rows_b, rows_w, n, redo, (quat, rms, gap, bmat, lam, scale))
    if not (np.isfinite(quat).all() and np.isfinite(scale).all()):
        bad_rows = ~(np.isfinite(rows_a).all(axis=-1) & np.isfinite(rows_b).all(axis=-1))
        if bad_rows.any():
            where = tuple(map(int, np.unravel_index(int(np.argmax(bad_rows)), batch + (n,))))
            raise ValueError(f"expected finite vectors, got NaN or infinity at index {where}")
        raise ValueError("the vectors are too large: their weighted sums overflow")
    degenerate = gap <= DEGENERATE_GAP * scale
    k = int(np.count_nonzero(degenerate))
    if k:
        warn_not_unique(k, p)
    dtype = np.float32 if va.dtype == np.float32 and vb.dtype == np.float32 else np.float64
    q_out = quat.reshape(batch + (4,)).astype(dtype, copy=False)
    rms_out = rms.reshape(batch).astype(dtype, copy=False)
    if not batch:  # a single problem: a numpy scalar, as every single-item result
        rms_out = rms_out[()]
    if not return_sensitivity:
        return q_out, rms_out
    bm = bmat.reshape(p, 3, 3)
    c = matrix_from_quat(quat)
    s = bm @ np.swapaxes(c, -1, -2)
    s = 0.5 * (s + np.swapaxes(s, -1, -2))
    h = lam[:, None, None] * np.eye(3) - s
    if degenerate.any() or (np.linalg.det(h) <= 0).any():
        raise ValueError("the sensitivity matrix is infinite: the vectors do not determine the rotation")
    with np.errstate(over="ignore"):  # inf where the sensitivity is beyond the float range
        sens = np.mean(rows_w.reshape(p, n), axis=-1)[:, None, None] * np.linalg.inv(h)
    if sens_factor is not None:
        with np.errstate(over="ignore"):  # back from rescaled problems; inf beyond the float range
            sens = sens * sens_factor[:, None, None]
    return q_out, rms_out, sens.reshape(batch + (3, 3)).astype(dtype, copy=False)


def warn_not_unique(k: int, p: int) -> None:
    """The warning for ``k`` of ``p`` alignment problems without a unique solution."""
    warn(
        f"{k} of {p} alignment problems have no unique optimal rotation (the vectors are all "
        "parallel, or only the primary pair has weight); one optimal rotation was returned"
    )


# The range of sqrt(sum w |a|^2 sum w |b|^2) in which the sums, Davenport's matrix and
# its eigen-solve neither underflow nor overflow.
_SCALE_MIN, _SCALE_MAX = 1e-100, 1e100


def _align_kernel(p: int, n: int) -> Any:
    """The compiled loop, or for one small problem the loop as Python (as single rotations
    stay in Python), quiet about float overflow as the compiled loop is."""
    if p == 1 and n <= 4:
        def quiet(*args: Any) -> int:
            with np.errstate(all="ignore"):
                return _kg.align_rows.py(*args)

        return quiet
    return _kg.align_rows


def _unit_rows(v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit vectors along the nonzero rows of ``v (..., 3)`` and their norms as
    ``|v| = m 2^k`` (``m`` in [0.5, 1)), with no overflow or underflow on the way: each
    row is first scaled by a power of two (exactly) so that its largest entry is near 1."""
    e = np.frexp(np.abs(v).max(axis=-1))[1]
    s = np.ldexp(v, -e[..., None])
    norm = np.sqrt((s * s).sum(axis=-1))
    m, k = np.frexp(norm)
    return s / norm[..., None], m, k + e


def _align_rescaled(
    a: np.ndarray, b: np.ndarray, w: np.ndarray, n: int, redo: np.ndarray, out: tuple
) -> tuple[np.ndarray, np.ndarray]:
    """Solve the ``redo`` problems again on rescaled copies with the same rotation, and
    recompute their RMS from the residuals in the caller's units.

    First, exactly: the vectors a, the vectors b and the weights of a problem each scaled
    by a power of two (``sum w a.(R b)`` only changes by the product). Problems still out
    of range (pairs of very different sizes) then as unit vectors weighted by ``w |a| |b|``
    relative to the largest, rounded once. Either way B here is exactly ``2^-T`` times the
    caller's. Fills ``out`` (quat, rms, gap, bmat, lam, scale) for those problems, with
    gap, bmat, lam and scale in the rescaled units; returns the weights with the rescaled
    ones in place and, per problem, the factor that brings the sensitivity computed from
    them back to the caller's units. Problems with non-finite entries are left for the
    caller's error.
    """
    p = redo.shape[0]
    factor = np.ones(p)
    sa, sb = a.reshape(p, n, 3), b.reshape(p, n, 3)
    sw = np.broadcast_to(w, (p * n,)).reshape(p, n)
    idx = np.flatnonzero(redo)
    ra, rb, rw = sa[idx], sb[idx], sw[idx]
    finite = np.isfinite(ra).all(axis=(1, 2)) & np.isfinite(rb).all(axis=(1, 2))
    idx, ra, rb, rw = idx[finite], ra[finite], rb[finite], rw[finite]
    if idx.size == 0:
        return w, factor
    primary = np.isinf(rw)
    keep = ~primary & (rw > 0)
    ea = np.frexp(np.abs(ra).max(axis=(1, 2)))[1]
    eb = np.frexp(np.abs(rb).max(axis=(1, 2)))[1]
    ew = np.frexp(np.where(keep, rw, 0.0).max(axis=1))[1]
    ua, ub = np.ldexp(ra, -ea[:, None, None]), np.ldexp(rb, -eb[:, None, None])
    ww = np.where(primary, np.inf, np.ldexp(rw, -ew[:, None]))
    top = ea + eb + ew
    # a pair far smaller than the problem's largest can vanish in this scaling
    still = ((ua == 0).all(axis=-1) | (ub == 0).all(axis=-1)).any(axis=1)
    solved = [np.empty((idx.size, 4)), np.empty(idx.size), np.empty((idx.size, 9)), np.empty(idx.size), np.empty(idx.size)]
    if not still.all():
        for part, new in zip(solved, _align_solve(ua[~still], ub[~still], ww[~still], n)):
            part[~still] = new
        still |= ~((solved[4] >= _SCALE_MIN) & (solved[4] <= _SCALE_MAX))
    if still.any():
        ua[still], ma, ka = _unit_rows(ra[still])  # zero vectors were rejected before
        ub[still], mb, kb = _unit_rows(rb[still])
        kp, kq = keep[still], primary[still]
        mw, kw = np.frexp(np.where(kp, rw[still], 1.0))
        k = kw + ka + kb
        top[still] = np.where(kp.any(axis=1), np.where(kp, k, -(10**6)).max(axis=1), 0)  # 0: only the primary
        shift = np.where(kp, np.maximum(k - top[still][:, None], -1100), -1100)
        unit_w = np.where(kp, np.ldexp(mw * ma * mb, shift), 0.0)
        ww[still] = np.where(kq, np.inf, unit_w)
        again = _align_solve(ua[still], ub[still], ww[still], n)
        for part, new in zip(solved, again):
            part[still] = new
    q2, g2, b2, l2, s2 = solved
    quat, rms, gap, bmat, lam, scale = out
    quat[idx], gap[idx], bmat[idx], lam[idx], scale[idx] = q2, g2, b2, l2, s2
    # the RMS residual, summed directly in the caller's units: a and b scaled by one power
    # of two so that nothing overflows, the residuals by their largest over weighted pairs
    e = np.maximum(ea, eb)
    d = np.ldexp(ra, -e[:, None, None]) - np.einsum(
        "pij,pnj->pni", matrix_from_quat(q2), np.ldexp(rb, -e[:, None, None])
    )
    counted = np.ones_like(keep) if n == 1 else keep
    dmax = np.where(counted, np.abs(d).max(axis=-1), 0.0).max(axis=1)
    d = np.where(counted[..., None], d / np.where(dmax > 0, dmax, 1.0)[:, None, None], 0.0)
    d2 = (d * d).sum(axis=-1)
    if n > 1:
        wk = np.where(keep, np.ldexp(rw, -ew[:, None]), 0.0)
        total = wk.sum(axis=1)
        d2 = (wk * d2).sum(axis=1, keepdims=True) / np.where(total > 0, total, 1.0)[:, None]
    with np.errstate(over="ignore"):  # inf where the RMS itself is beyond the float range
        rms[idx] = np.ldexp(dmax * np.sqrt(d2[:, 0]), e)
    # the caller's sensitivity mean(w) (lam I - S)^-1 is mean(w) 2^-top / mean(ww) times
    # the one computed from the rescaled values
    with np.errstate(over="ignore", under="ignore", invalid="ignore", divide="ignore"):
        ratio = np.mean(np.ldexp(rw, -ew[:, None]), axis=1) / np.mean(ww, axis=1)
        factor[idx] = np.ldexp(ratio, ew - top)
    out_w = np.array(sw)
    out_w[idx] = ww
    return out_w.reshape(-1), factor


def _align_solve(a: np.ndarray, b: np.ndarray, w: np.ndarray, n: int) -> list[np.ndarray]:
    """The kernel on ``m`` problems ``a, b (m, n, 3)``, ``w (m, n)``: quat, gap, bmat, lam, scale."""
    m = a.shape[0]
    q, bm = np.empty((m, 4)), np.empty((m, 9))
    rms, gap, lam, scale = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    bad = _align_kernel(m, n)(
        np.ascontiguousarray(a).reshape(-1, 3), np.ascontiguousarray(b).reshape(-1, 3),
        np.ascontiguousarray(w).reshape(-1), n, q, rms, gap, bm, lam, scale,
    )  # fmt: skip
    if bad >= 0:  # rescaled vectors are never zero
        raise ValueError(f"alignment problem {bad // n} could not be rescaled into the float range")
    return [q, gap, bm, lam, scale]


def swing_twist(q: np.ndarray, axis: ArrayLike) -> tuple[NDArray[np.floating], NDArray[np.floating]]:
    """Split rotations into ``q = swing twist``: ``twist`` about ``axis`` ``(..., 3)``
    (applied first), then ``swing`` about an axis perpendicular to it.

    Returns ``(swing, twist)`` unit quaternions ``(..., 4)``; the twist angle lies in
    [-pi, pi]. A half turn about an axis perpendicular to ``axis`` has no twist part and
    gets the identity twist. Used for joint limits: clamp the twist angle about the
    bone and the swing cone separately (Dobrowolski, "Swing-twist decomposition in
    Clifford algebra", arXiv:1506.05481, 2015, eq. 28).
    """
    n = _vectors(axis, "axes")
    # scale by the largest component first, so tiny and huge axes are directions too
    big = np.max(np.abs(n), axis=-1, keepdims=True)
    if (big == 0).any():
        raise ValueError("expected nonzero twist axes, got a zero vector")
    n = n / big
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    swing, twist = map_rows(_kg.swing_twist, _kg.swing_twist_rows, [(q, 1), (n, 1)], [(4,), (4,)])
    return swing, twist


Metric = Literal["geodesic", "chordal_quaternion", "chordal_matrix"]


@array_api
def distance(p: np.ndarray, q: np.ndarray, metric: Metric = "geodesic") -> NDArray[np.floating]:
    """Distance ``(...)`` between rotations given as unit quaternions ``(..., 4)``,
    broadcasting; each metric is a metric on SO(3).

    ``"geodesic"``: the angle ``t`` in [0, pi] of ``p* q`` (the Riemannian distance).
    ``"chordal_quaternion"``: ``min(|p - q|, |p + q|) = 2 sin(t/4)``, in [0, sqrt 2].
    ``"chordal_matrix"``: ``|R_p - R_q|_F = 2 sqrt(2) sin(t/2)``, in [0, 2 sqrt 2].
    All three are functions of ``t`` that grow with it, so they order pairs alike
    (Hartley et al., "Rotation averaging", IJCV 103, 2013, sec. 2.3; Huynh, "Metrics for
    3D rotations", J. Math. Imaging Vis. 35, 2009).
    """
    choice(metric, "metric", ("geodesic", "chordal_quaternion", "chordal_matrix"))
    if metric == "geodesic":
        return map_rows(_kg.geodesic, _kg.geodesic_rows, [(p, 1), (q, 1)], [()])[0]
    t, cq, cm = map_rows(_kg.distances, _kg.distances_rows, [(p, 1), (q, 1)], [(), (), ()])
    return cq if metric == "chordal_quaternion" else cm


@array_api
def group_reduce(
    q: np.ndarray, left: np.ndarray | None = None, right: np.ndarray | None = None
) -> tuple[NDArray[np.floating], NDArray[np.intp], NDArray[np.intp]]:
    """``l q r`` with ``l`` from the unit quaternions ``left`` ``(m, 4)`` and ``r`` from
    ``right`` ``(k, 4)`` (the identity alone where None) chosen to give the smallest angle,
    for each of ``q`` ``(..., 4)``; and the chosen indices into ``left`` and ``right``,
    ``(n,)`` over ``q`` flattened. Ties go to the first ``l``, then the first ``r`` (as
    scipy's ``Rotation.reduce``)."""
    p = q.reshape(-1, 4)
    ql = np.array([[1.0, 0, 0, 0]]) if left is None else left
    qr = np.array([[1.0, 0, 0, 0]]) if right is None else right
    # |w| of l p r for every l, p, r; the largest is the smallest angle
    lpr = quat_multiply(quat_multiply(ql[:, None, None], p[None, :, None]), qr[None, None, :])
    best = np.argmax(np.abs(np.moveaxis(lpr[..., 0], 1, 0)).reshape(p.shape[0], -1), axis=1)
    li, ri = best // qr.shape[0], best % qr.shape[0]
    return lpr[li, np.arange(p.shape[0]), ri].reshape(q.shape), li, ri
