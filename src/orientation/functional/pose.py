"""Rigid transforms (poses) on arrays. A pose is a pair of arrays: unit quaternions ``q``
``(..., 4)`` scalar-first ``(w, x, y, z)`` and translations ``t`` ``(..., 3)``, of one batch
shape, acting on column vectors as ``p' = R p + t``; ``a b`` applies ``b`` first. Formulas:
``orientation._kernels.pose``, built on the rotation kernels.

Layouts: homogeneous matrices ``(..., 4, 4)`` ``[[R, t], [0, 0, 0, 1]]``; exponential
coordinates ``(..., 6)``, the twist ``(phi, rho)``: rotation vector first, then the
translational part ``rho = J_l(phi)^-1 t`` (not the translation), as scipy orders them;
dual quaternions ``(..., 8)``, the real part ``q`` then the dual part ``(0, t) q / 2``.

Inputs are float32 or float64 numpy arrays with the trailing axes named (the facades
validate shapes); results are float32 only if every input is. Bad items (NaN or infinity,
a last row other than ``[0, 0, 0, 1]``, a reflection, a zero dual quaternion) are one
ValueError naming the first of them.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from .._backend import foreign
from .._kernels import pose as _kp
from .._validate import as_array, choice, warn
from .._kernels.status import NONFINITE
from ._plumbing import F32, F64, OK, as_rows, fail, map_rows, out_dtype, shaped
from .._xp_slot import xp
from ._seam import array_api
from .matrix import matrix_from_quat
from .quaternion import quat_conjugate, quat_rotate
from .geometry import DEGENERATE_GAP, pair_batch, pair_weights
from .interpolation import key_quats, spline_coefficients, spline_keys, spline_time_exponent
from .statistics import _axes, mean

__all__ = [
    "pose_from_matrix", "matrix_from_pose", "pose_from_components", "pose_multiply", "pose_inverse", "pose_apply",
    "pose_from_exp_coords", "exp_coords_from_pose", "pose_from_dual_quat", "dual_quat_from_pose",
    "normalize_dual_quat", "pose_power", "pose_slerp", "pose_slerp_keys", "pose_mean", "pose_distance",
    "pose_align_points", "pose_spline_coefficients", "pose_spline_keys",
]  # fmt: skip

Path = Literal["decoupled", "screw"]
_IDENTITY = {F64: np.eye(4), F32: np.eye(4, dtype=F32)}
_CONJUGATE = np.array([1.0, -1.0, -1.0, -1.0])
_PATHS = {"decoupled": _kp.DECOUPLED, "screw": _kp.SCREW}


def _dtype(a: np.ndarray, b: np.ndarray) -> np.dtype:
    return F32 if a.dtype == F32 and b.dtype == F32 else F64


def _pose(values: tuple[float, ...], dtype: np.dtype) -> tuple[np.ndarray, np.ndarray]:
    """A single pose's arrays from a scalar kernel's ``(w, x, y, z, tx, ty, tz, ...)``."""
    return np.array(values[:4], dtype), np.array(values[4:7], dtype)


# A single item (every input 1-D) skips map_rows' bookkeeping where that is a large part
# of its cost: it calls the same scalar function map_rows would.


def _coded(fn: Any, loop: Any, code: int) -> tuple[Any, Any]:
    """``fn`` and its ``loop`` with the integer option ``code`` bound: both take it last
    (the loop after its output arrays, as :func:`orientation._kernels.rows` makes it)."""
    return (lambda *v: fn(*v, code)), (lambda *a: loop(*a, code))


@array_api
def pose_from_matrix(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poses ``(q, t)`` of homogeneous matrices ``(..., 4, 4)``, and the orthonormality
    residual ``|M^T M - I|_F`` ``(...)`` of each rotation block.

    The rotation is that of :func:`.matrix.quat_from_matrix` (the nearest rotation,
    Frobenius); ValueError for a matrix with NaN or infinity, a last row other than
    exactly ``[0, 0, 0, 1]``, or a singular or reflecting rotation block.
    """
    dtype = F32 if m.dtype == F32 else F64
    if m.ndim == 2:
        values = _kp.pose_from_matrix(*m.ravel().tolist())
        if values[-1] != OK:
            raise fail("transformation matrix", (), 0, m, values[-1])
        return np.array(values[:4], dtype), np.array(values[4:7], dtype), dtype.type(values[7])
    batch = m.shape[:-2]
    rows = as_rows(m, 2)
    n = rows.shape[0]
    q, t, res = np.empty((n, 4)), np.empty((n, 3)), np.empty(n)
    bad = _kp.pose_from_matrix_rows(rows, q, t, res)
    if bad >= 0:
        status = _kp.pose_from_matrix(*rows[bad].tolist())[-1]
        raise fail("transformation matrix", batch, bad, rows[bad].reshape(4, 4), status)
    return shaped(q, batch, (4,), dtype), shaped(t, batch, (3,), dtype), shaped(res, batch, (), dtype)


@array_api
def matrix_from_pose(q: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Homogeneous matrices ``(..., 4, 4)`` ``[[R, t], [0, 0, 0, 1]]`` of poses."""
    if q.ndim == 1 and t.ndim == 1:
        # the kernel's entries: the rotation block by matrix_from_quat (its C twin where
        # built, the same bits), the translation and last row as they are
        dtype = _dtype(q, t)
        out = _IDENTITY[dtype].copy()
        out[:3, :3] = matrix_from_quat(q if q.dtype == dtype else q.astype(dtype))
        out[:3, 3] = t
        return out
    return map_rows(_kp.matrix_from_pose, _kp.matrix_from_pose_rows, [(q, 1), (t, 1)], [(4, 4)])[0]


@array_api
def pose_from_components(t: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Poses ``(q, t)`` of translations ``(..., 3)`` and unit quaternions ``(..., 4)``,
    broadcast to one batch shape (copies); ValueError naming a NaN or infinite translation."""
    return tuple(
        map_rows(_kp.pose_from_translation, _kp.pose_from_translation_rows, [(t, 1), (q, 1)], [(4,), (3,)],
                 "translation", status=True)  # fmt: skip
    )


@array_api
def pose_multiply(qa: np.ndarray, ta: np.ndarray, qb: np.ndarray, tb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The composition ``a b`` (``b`` applied first): ``(qa qb, Ra tb + ta)``, broadcasting."""
    if qa.ndim == 1 and ta.ndim == 1 and qb.ndim == 1 and tb.ndim == 1:
        f32 = qa.dtype == F32 and ta.dtype == F32 and qb.dtype == F32 and tb.dtype == F32
        return _pose(_kp.pose_multiply(*qa.tolist(), *ta.tolist(), *qb.tolist(), *tb.tolist()), F32 if f32 else F64)
    return tuple(
        map_rows(_kp.pose_multiply, _kp.pose_multiply_rows, [(qa, 1), (ta, 1), (qb, 1), (tb, 1)], [(4,), (3,)])
    )


@array_api
def pose_inverse(q: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The inverse poses ``(q*, -R^T t)``."""
    if q.ndim == 1 and t.ndim == 1:
        return _pose(_kp.pose_inverse(*q.tolist(), *t.tolist()), _dtype(q, t))
    return tuple(map_rows(_kp.pose_inverse, _kp.pose_inverse_rows, [(q, 1), (t, 1)], [(4,), (3,)]))


@array_api
def pose_apply(
    q: np.ndarray, t: np.ndarray, p: np.ndarray, *, translate: bool = True, inverse: bool = False
) -> np.ndarray:
    """Points ``p`` ``(..., 3)`` moved by the poses: ``R p + t``, or ``R^T (p - t)`` with
    ``inverse``; with ``translate=False``, free vectors, ``R p`` or ``R^T p``.
    Broadcasting; ValueError naming a NaN or infinite point."""
    mode = (_kp.APPLY_INVERSE if inverse else _kp.APPLY) if translate else (_kp.ROTATE_INVERSE if inverse else _kp.ROTATE)
    if q.ndim == 1 and t.ndim == 1 and p.ndim == 1:
        # the kernel's operations in its order, the rotation by quat_rotate (its C twin
        # where built, the same bits): R p + t, R p, R^T (p - t) or R^T p
        x, y, z = p.tolist()
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
            raise fail("point" if translate else "vector", (), 0, p, NONFINITE)
        dtype = F32 if p.dtype == F32 and _dtype(q, t) == F32 else F64
        if q.dtype != F64 or t.dtype != F64 or p.dtype != F64:  # float64 arithmetic, as map_rows
            q, t, p = q.astype(F64), t.astype(F64), p.astype(F64)
        if inverse:
            out = quat_rotate(q * _CONJUGATE, p - t if translate else p)
        else:
            out = quat_rotate(q, p) + t if translate else quat_rotate(q, p)
        return out if dtype == F64 else out.astype(F32)
    fn, loop = _coded(_kp.pose_apply, _kp.pose_apply_rows, mode)
    return map_rows(fn, loop, [(p, 1), (q, 1), (t, 1)], [(3,)], "point" if translate else "vector", status=True)[0]


@array_api
def pose_from_exp_coords(e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Poses ``Exp(phi, rho) = (Exp(phi), J_l(phi) rho)`` of twists ``(..., 6)``, rotation
    vector first; ValueError for a non-finite twist."""
    return tuple(
        map_rows(_kp.pose_from_exp_coords, _kp.pose_from_exp_coords_rows, [(e, 1)], [(4,), (3,)],
                 "exponential coordinates", status=True)  # fmt: skip
    )


@array_api
def exp_coords_from_pose(q: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The principal logarithm ``(..., 6)``: rotation vector ``phi`` (angle in [0, pi],
    from the ``w >= 0`` quaternion) then ``rho = J_l(phi)^-1 t``."""
    if q.ndim == 1 and t.ndim == 1:
        return np.array(_kp.exp_coords_from_pose(*q.tolist(), *t.tolist()), _dtype(q, t))
    return map_rows(_kp.exp_coords_from_pose, _kp.exp_coords_from_pose_rows, [(q, 1), (t, 1)], [(6,)])[0]


@array_api
def dual_quat_from_pose(q: np.ndarray, t: np.ndarray, *, scalar_first: bool = True) -> np.ndarray:
    """Unit dual quaternions ``(..., 8)``: the real part ``q``, then the dual part
    ``(0, t) q / 2``; each half ``(w, x, y, z)``, or ``(x, y, z, w)`` (scipy's layout)
    with ``scalar_first=False``. The sign is the stored quaternion's."""
    if q.ndim == 1 and t.ndim == 1:
        return np.array(_kp.dual_quat_from_pose(*q.tolist(), *t.tolist(), scalar_first), _dtype(q, t))
    fn, loop = _coded(_kp.dual_quat_from_pose, _kp.dual_quat_from_pose_rows, int(scalar_first))
    return map_rows(fn, loop, [(q, 1), (t, 1)], [(8,)])[0]


@array_api
def pose_from_dual_quat(
    d: np.ndarray, *, scalar_first: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Poses ``(q, t)`` of dual quaternions ``(..., 8)``, and how far each is from unit:
    ``|r| - 1`` and the cosine of the angle between the real and dual parts (0 for a
    unit one, whose parts are orthogonal).

    The pose is that of the nearest unit dual quaternion (:func:`normalize_dual_quat`).
    ValueError for a zero real part or NaN or infinity.
    """
    fn, loop = _coded(_kp.pose_from_dual_quat, _kp.pose_from_dual_quat_rows, int(scalar_first))
    return tuple(map_rows(fn, loop, [(d, 1)], [(4,), (3,), (), ()], "dual quaternion", status=True))


@array_api
def normalize_dual_quat(d: np.ndarray, *, scalar_first: bool = True) -> np.ndarray:
    """The unit dual quaternions ``(..., 8)`` nearest to ``d``: both parts divided by the
    real part's norm, then the dual part's component along the real part removed (scipy's
    normalisation), in the input's layout. ValueError for a zero real part or NaN or
    infinity (scipy silently returns the identity for a zero real part)."""
    fn, loop = _coded(_kp.normalize_dual_quat, _kp.normalize_dual_quat_rows, int(scalar_first))
    return map_rows(fn, loop, [(d, 1)], [(8,)], "dual quaternion", status=True)[0]


@array_api
def pose_power(q: np.ndarray, t: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``T^s = Exp(s Log T)`` for real ``s`` ``(...)``, broadcasting: the screw motion from
    the identity. The rotation part is :func:`.interpolation.quat_power` (the principal,
    at most pi, arc; an exact half turn keeps the axis of its stored quaternion)."""
    return tuple(map_rows(_kp.pose_power, _kp.pose_power_rows, [(q, 1), (t, 1), (s, 0)], [(4,), (3,)]))


@array_api
def pose_slerp(
    qa: np.ndarray, ta: np.ndarray, qb: np.ndarray, tb: np.ndarray, s: np.ndarray, path: Path = "decoupled"
) -> tuple[np.ndarray, np.ndarray]:
    """Poses a fraction ``s`` ``(...)`` of the way from ``a`` to ``b``, broadcasting.

    The rotation is :func:`.interpolation.quat_slerp` on the short arc either way. With
    ``path="decoupled"`` the translation moves on the straight line from ``ta`` to ``tb``
    (exactly ``ta`` and ``tb`` at ``s = 0`` and 1); with ``path="screw"`` the pose moves
    along the constant twist of ``a^-1 b``, ``a (a^-1 b)^s`` (ScLERP: the dual quaternion
    interpolation ``q0 (q0* q1)^s``), a helix about the screw axis. Values of ``s`` outside
    [0, 1] extrapolate along the same path.
    """
    fn, loop = _coded(_kp.pose_slerp, _kp.pose_slerp_rows, _PATHS[choice(path, "path", tuple(_PATHS))])
    return tuple(map_rows(fn, loop, [(qa, 1), (ta, 1), (qb, 1), (tb, 1), (s, 0)], [(4,), (3,)]))


@array_api
def pose_slerp_keys(
    q: np.ndarray, t: np.ndarray, times: np.ndarray, x: np.ndarray, path: Path = "decoupled"
) -> tuple[np.ndarray, np.ndarray]:
    """Piecewise :func:`pose_slerp` through key poses ``q`` ``(n, 4)``, ``t`` ``(n, 3)``
    (float64, contiguous) at strictly increasing ``times`` ``(n,)``, evaluated at ``x``
    ``(...)``: ``x.shape + (4,)`` and ``x.shape + (3,)``, float64. Before the first key and
    after the last the end segments extend (the facade decides whether that is asked for)."""
    code = _PATHS[choice(path, "path", tuple(_PATHS))]
    flat = np.ascontiguousarray(x.reshape(-1), dtype=np.float64)
    oq, ot = np.empty((flat.shape[0], 4)), np.empty((flat.shape[0], 3))
    if flat.shape[0]:
        _kp.pose_slerp_keys_rows(q, t, times, flat, code, oq, ot)
    return oq.reshape(x.shape + (4,)), ot.reshape(x.shape + (3,))


@array_api
def pose_mean(
    q: np.ndarray, t: np.ndarray, weights: Any = None, *, axis: int | tuple[int, ...] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Mean poses over the batch axes ``axis`` (all by default), weights broadcastable to
    the batch shape: the rotation is the chordal mean :func:`.statistics.mean` (its
    checks of the weights and of a unique mean apply), the translation the weighted
    arithmetic mean."""
    qm = mean(q, weights, axis=axis)
    batch = q.shape[:-1]
    axes = _axes(axis, len(batch))
    out_batch = tuple(batch[i] for i in range(len(batch)) if i not in axes)
    n = math.prod(batch[i] for i in axes)
    if n == 1:  # sets of one pose: each its own mean (the loop's w t / w is t, exactly)
        return qm, t.reshape(out_batch + (3,)).astype(out_dtype(q, t))
    last = tuple(range(len(batch) - len(axes), len(batch)))
    tr = np.ascontiguousarray(np.moveaxis(t, axes, last), dtype=np.float64).reshape(-1, 3)
    if weights is None:
        w = np.broadcast_to(1.0, tr.shape[:1])
    else:
        wb = np.broadcast_to(as_array(weights, (), "weights"), batch)
        w = np.ascontiguousarray(np.moveaxis(wb, axes, last), dtype=np.float64).reshape(-1)
    out = np.empty((tr.shape[0] // n, 3))
    # one small set: the loop as Python, quicker than a call of the compiled loop (as mean's)
    (_kp.mean_translation_rows.py if len(out) == 1 and n <= 4 else _kp.mean_translation_rows)(tr, w, n, out)
    return qm, shaped(out, out_batch, (3,), out_dtype(q, t))


@array_api
def pose_distance(
    qa: np.ndarray, ta: np.ndarray, qb: np.ndarray, tb: np.ndarray, length_scale: Any = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(angle, translation distance, combined)``, each ``(...)``, broadcasting: the
    rotation angle in [0, pi] between the poses' rotations, ``|tb - ta|``, and
    ``sqrt(|tb - ta|^2 + (length_scale * angle)^2)``, ``length_scale`` a length per radian."""
    s = np.asarray(length_scale, dtype=np.float64 if qa.dtype != F32 else F32)
    return tuple(
        map_rows(_kp.pose_distance, _kp.pose_distance_rows, [(qa, 1), (ta, 1), (qb, 1), (tb, 1), (s, 0)],
                 [(), (), ()])  # fmt: skip
    )


# A set's RMS spread about its centroid below this multiple of the input's eps times its
# largest coordinate is within the rounding of the coordinates: coincident points.
_COINCIDENT = 64.0


@array_api
def pose_align_points(
    a: Any, b: Any, weights: Any = None, *, scale: bool = False, degenerate: str = "warn"
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rigid motions ``(q, t)`` (with ``scale``, similarities ``s R b + t``) that best
    map points ``b`` onto points ``a``: ``min sum_i w_i |a_i - (s R b_i + t)|^2``.

    Parameters
    ----------
    a, b : array_like, shape (..., n, 3)
        Corresponding points; leading batch axes broadcast and give independent problems.
    weights : array_like, shape (..., n), optional
        Finite and nonnegative, some positive in each problem; ones by default.
    scale : bool
        Also fit a uniform scale ``s > 0`` (Umeyama); otherwise ``s = 1`` (Kabsch).
    degenerate : {"warn", "raise", "ignore"}
        What to do about problems whose rotation is not determined: coincident points
        (in ``a`` or ``b``: any rotation fits, the identity is returned) or collinear ones
        (the turn about the line is free; one optimal rotation is returned).

    Returns
    -------
    q, t, s, rms : arrays of shapes (..., 4), (..., 3), (...), (...)
        Unit quaternions (``w >= 0``, always a proper rotation: a mirrored set is fitted
        by the best rotation, never a reflection), translations, scales (ones without
        ``scale``) and the weighted RMS residuals ``sqrt(sum w |a - s R b - t|^2 / sum w)``.
    """
    choice(degenerate, "degenerate", ("warn", "raise", "ignore"))
    pa, pb = as_array(a, (3,), "points a"), as_array(b, (3,), "points b")
    if pa.ndim < 2 or pb.ndim < 2 or pa.shape[-2] != pb.shape[-2]:
        raise ValueError(f"expected point sets a and b of shapes (..., n, 3) with the same n, got {pa.shape} and {pb.shape}")
    n = pa.shape[-2]
    if n == 0:
        raise ValueError("expected at least one pair of points, got none")
    for name, v in (("a", pa), ("b", pb)):
        if not np.isfinite(v).all():
            where = tuple(int(i) for i in np.argwhere(~np.isfinite(v).all(axis=-1))[0])
            raise ValueError(f"expected finite points, got NaN or infinity in {name} at index {where}")
    if weights is None:
        w = np.ones(n)
    else:
        w = pair_weights(weights, n, "point pair")
        if not (np.isfinite(w).all() and (w >= 0).all()):
            raise ValueError("expected finite nonnegative weights, got negative, infinite or NaN values")
    batch = pair_batch(pa, pb, w)
    wb = np.ascontiguousarray(np.broadcast_to(w, batch + (n,)), dtype=np.float64).reshape(-1)
    ra = np.ascontiguousarray(np.broadcast_to(pa, batch + (n, 3)), dtype=np.float64).reshape(-1, 3)
    rb = np.ascontiguousarray(np.broadcast_to(pb, batch + (n, 3)), dtype=np.float64).reshape(-1, 3)
    p = ra.shape[0] // n
    if not np.all(wb.reshape(p, n).any(axis=-1)):
        raise ValueError("expected some positive weight in every problem, got all-zero weights")
    q, t, s, rms, gap, spread = np.empty((p, 4)), np.empty((p, 3)), np.empty(p), np.empty(p), np.empty(p), np.empty((p, 3))
    loop = _kp.align_points_rows
    if p == 1 and n <= 4:  # one tiny problem: the loop as Python (as align_vectors'), no compiling
        loop = loop.py
    with np.errstate(all="ignore"):  # as the compiled loop: overflow is inf, checked below
        loop(ra, rb, wb, n, bool(scale), np.empty_like(ra), np.empty_like(rb), q, t, s, rms, gap, spread)
    if not (np.isfinite(t).all() and np.isfinite(rms).all() and np.isfinite(spread).all()):
        raise ValueError("the points are too large: their weighted sums overflow")
    dtype = out_dtype(pa, pb)
    if degenerate != "ignore":
        _report_degenerate(ra, rb, spread, gap, batch, n, degenerate, float(np.finfo(dtype).eps))
    s_out, rms_out = shaped(s, batch, (), dtype), shaped(rms, batch, (), dtype)
    if not batch:  # a single problem: numpy scalars, as every single-item result
        s_out, rms_out = s_out[()], rms_out[()]
    return shaped(q, batch, (4,), dtype), shaped(t, batch, (3,), dtype), s_out, rms_out


def _report_degenerate(
    a: np.ndarray, b: np.ndarray, spread: np.ndarray, gap: np.ndarray, batch: tuple[int, ...], n: int, mode: str,
    eps: float,
) -> None:
    """Count the problems whose rotation the points do not determine, and warn or raise."""
    p = gap.shape[0]
    size_a = np.abs(a.reshape(p, n, 3)).max(axis=(1, 2))
    size_b = np.abs(b.reshape(p, n, 3)).max(axis=(1, 2))
    tol = _COINCIDENT * eps
    coincident = (np.sqrt(spread[:, 0]) <= tol * size_a) | (np.sqrt(spread[:, 1]) <= tol * size_b)
    collinear = ~coincident & (gap <= DEGENERATE_GAP * spread[:, 2])
    k_same, k_line = int(np.count_nonzero(coincident)), int(np.count_nonzero(collinear))
    if k_same or k_line:
        first = np.unravel_index(int(np.argmax(coincident | collinear)), batch) if batch else ()
        degenerate_report(k_same, k_line, p, first, mode)


def degenerate_report(k_same: int, k_line: int, p: int, first: tuple[int, ...], mode: str) -> None:
    """Warn or raise (``mode``) about ``k_same`` problems of coincident and ``k_line`` of
    collinear points among ``p``, the first at batch index ``first`` (``()`` for one)."""
    parts = []
    if k_same:
        parts.append(f"{k_same} with coincident points (any rotation fits; the one returned is arbitrary)")
    if k_line:
        parts.append(f"{k_line} with collinear points (the turn about their line is not determined)")
    where = f", the first at index {tuple(map(int, first))}" if first != () else ""
    message = f"{k_same + k_line} of {p} point-set alignments have no unique rotation: " + " and ".join(parts) + where
    if mode == "raise":
        raise ValueError(message + "; degenerate='warn' or 'ignore' returns one optimal motion instead")
    warn(message + "; degenerate='ignore' silences this, degenerate='raise' makes it an error")


# -- the pose spline -------------------------------------------------------------------------

SplineFrame = Literal["body", "spatial", "world"]


@array_api
def pose_spline_coefficients(q: np.ndarray, t: np.ndarray, times: np.ndarray) -> tuple[Any, ...]:
    """The pose spline through key poses ``q (n, 4)``, ``t (n, 3)`` at strictly increasing
    float64 ``times (n,)``, as :func:`pose_spline_keys` takes it.

    The rotation is the rotation spline (:func:`.interpolation.spline_coefficients`, the
    same curve as :class:`orientation.RotationSpline`); the translation is the C2 cubic
    spline whose rates at the end keys are the end segments' mean rates, the rotation
    spline's construction with the identity for its Jacobian (``_kernels.pose``). Both
    are computed in the time unit :func:`.interpolation.spline_time_exponent` chooses.
    ValueError where the rotation spline has none, or the translations overflow.
    """
    keys = key_quats(q)
    exponent = spline_time_exponent(times)
    scaled = np.ldexp(times, exponent) if exponent else times
    rotation = spline_coefficients(keys, scaled)
    y = np.ascontiguousarray(t, dtype=np.float64)
    rates = np.empty_like(y)
    with np.errstate(all="ignore"):  # overflow is reported below
        _kp.cubic_rates(y, np.diff(scaled), rates, np.empty((len(y) - 1, 4)))
    if not np.isfinite(rates).all():
        raise ValueError("expected key translations a cubic spline can represent: its rates overflow the float range")
    return keys, scaled, exponent, rotation, y, rates


def _cubic(spline: tuple[Any, ...], x: np.ndarray, order: int) -> np.ndarray:
    """The translation spline's value, rate or acceleration ``x.shape + (3,)`` at float64
    ``x`` (in the caller's time unit: rates converted back from the spline's)."""
    _, scaled, exponent, _, y, rates = spline
    flat = np.ascontiguousarray((np.ldexp(x, exponent) if exponent else x).reshape(-1), dtype=np.float64)
    out = np.empty((flat.shape[0], 3))
    if flat.shape[0]:
        _kp.cubic_keys_rows(y, rates, scaled, flat, order, out)
    out = out.reshape(x.shape + (3,))
    if not (exponent and order):
        return out
    with np.errstate(over="ignore"):
        return np.ldexp(out, exponent * order)


def pose_spline_keys(
    spline: tuple[Any, ...], x: np.ndarray, order: int = 0, frame: SplineFrame = "body"
) -> Any:
    """The pose spline of :func:`pose_spline_coefficients` at float64 times ``x (...)``:
    poses ``(q, t)`` (``order=0``), or twists ``x.shape + (6,)`` (1) or their time
    derivatives (2), rotation part first. Outside the key times the end segments continue.

    ``frame`` for the rates: ``"body"``, the body twist ``T^-1 dT/dt = (omega_b, R^T t')``;
    ``"spatial"``, the spatial twist ``dT/dt T^-1 = (omega_s, t' - omega_s x t)`` with
    ``omega_s = R omega_b``; ``"world"``, ``(omega_s, t')``: the angular velocity in world
    axes and the velocity of the body's origin. ``order=2`` gives the time derivative of
    the same six numbers: body ``(alpha_b, R^T t'' - omega_b x R^T t')``, spatial
    ``(alpha_s, t'' - alpha_s x t - omega_s x t')`` with ``alpha_s = R alpha_b``, world
    ``(alpha_s, t'')``.

    A spline of keys held in another array-API library (or queries ``x`` of one) is
    evaluated there, by :func:`orientation.xp.pose_spline_keys`.
    """
    if foreign(spline[0]) or foreign(x):  # (the seam looks at positional arrays, not into the tuple)
        return xp().pose_spline_keys(spline, x, order, frame)
    choice(frame, "frame", ("body", "spatial", "world"))
    keys, scaled, exponent, rotation = spline[:4]
    q = spline_keys(keys, rotation, scaled, x, 0, exponent)
    if order == 0:
        return q, _cubic(spline, x, 0)
    omega = spline_keys(keys, rotation, scaled, x, 1, exponent)
    v = _cubic(spline, x, 1)
    if order == 1:
        if frame == "body":
            return np.concatenate([omega, quat_rotate(quat_conjugate(q), v)], axis=-1)
        omega_s = quat_rotate(q, omega)
        linear = v if frame == "world" else v - np.cross(omega_s, _cubic(spline, x, 0))
        return np.concatenate([omega_s, linear], axis=-1)
    alpha = spline_keys(keys, rotation, scaled, x, 2, exponent)
    acc = _cubic(spline, x, 2)
    if frame == "body":
        qc = quat_conjugate(q)
        linear = quat_rotate(qc, acc) - np.cross(omega, quat_rotate(qc, v))
        return np.concatenate([alpha, linear], axis=-1)
    alpha_s = quat_rotate(q, alpha)
    if frame == "world":
        return np.concatenate([alpha_s, acc], axis=-1)
    omega_s = quat_rotate(q, omega)
    linear = acc - np.cross(alpha_s, _cubic(spline, x, 0)) - np.cross(omega_s, v)
    return np.concatenate([alpha_s, linear], axis=-1)
