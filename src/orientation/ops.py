"""The functional layer for numpy arrays: arrays in, arrays out, no classes.

Every function takes float32 or float64 arrays whose trailing axes are the
representation (``(..., 4)`` scalar-first quaternions, ``(..., 3, 3)`` matrices,
``(..., 3)`` vectors) and returns arrays of the same float type with the same batch
shape. A single item (no batch axes) is computed in plain Python by the scalar
kernels (the commonest ones by their C twins in ``orientation._single``, which give the
same bits); a batch is flattened to rows and handed to a compiled loop kernel. The
formulas are the kernels'; this module only moves data and reports bad rows.

Conventions: quaternions ``(w, x, y, z)``, Hamilton product, active rotations of
column vectors (``v' = R v``), angles in radians.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ._kernels import geometry as _kg
from ._kernels import matrix as _km
from ._kernels import quaternion as _kq
from ._kernels import rotvec as _kr
from ._validate import as_array as asarray

try:
    from ._single import NAMES as _C_NAMES
    from ._single import Single as _Single
except ImportError:  # built without a C compiler: single items take the Python path
    _Single, _C_NAMES = None, ()

__all__ = [
    "asarray", "quat_normalize", "quat_to_xyzw", "quat_dot", "quat_multiply", "quat_compose", "quat_conjugate", "quat_rotate",
    "quat_angle", "quat_canonical", "quat_polar", "quat_exp", "quat_log", "quat_norm",
    "matrix_from_quat", "quat_from_matrix", "matrix_residual",
    "quat_from_rotvec", "rotvec_from_quat", "quat_from_axis_angle", "axis_angle_from_quat",
    "quat_from_mrp", "mrp_from_quat",
]  # fmt: skip

_XYZW = np.array([1, 2, 3, 0])
_F64 = np.dtype(np.float64)
_F32 = np.dtype(np.float32)
_STATUS_TEXT = {
    _kq.ZERO: "is zero",
    _kq.NONFINITE: "is not finite (contains NaN or infinity)",
    _kq.OVERFLOW: "has a norm beyond the float64 range",
    _km.REFLECTION: "is a reflection (determinant < 0), not a rotation",
    _km.SINGULAR: "is singular (determinant 0), not a rotation",
    _kg.PARALLEL: "has parallel primary and secondary directions",
}


def _out_dtype(*arrays: np.ndarray) -> np.dtype:
    return _F32 if all(a.dtype == _F32 for a in arrays) else _F64


def _rows(a: np.ndarray, tail_ndim: int, batch: tuple[int, ...] | None = None) -> np.ndarray:
    """``a`` as a float64 ``(n, k)`` array of rows, broadcast to ``batch`` if given."""
    tail = a.shape[a.ndim - tail_ndim :]
    if batch is not None and a.shape[: a.ndim - tail_ndim] != batch:
        a = np.broadcast_to(a, batch + tail)
    rows = a.reshape(-1, math.prod(tail)) if tail_ndim else a.reshape(-1)
    return rows if rows.dtype == _F64 else rows.astype(_F64)


def _shaped(out: np.ndarray, batch: tuple[int, ...], tail: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
    out = out.reshape(batch + tail)
    return out if dtype == _F64 else out.astype(dtype)


def _c_twin(f: Callable[..., Any]) -> Any:
    """``f``, served for single float items by its C twin in ``orientation._single``
    (the same bits, a tenth of the time) when that module was built (and is not older
    than ``f``: tests/test_single.py checks every twin is there); every other input, and
    every error, goes to ``f`` itself (``__wrapped__``)."""
    return _Single(f) if f.__name__ in _C_NAMES else f


def _fail(what: str, batch: tuple[int, ...], i: int, row: Any, status: int) -> ValueError:
    where = f" at index {tuple(map(int, np.unravel_index(i, batch))) if len(batch) > 1 else i}" if batch else ""
    return ValueError(f"{what}{where} {_STATUS_TEXT[status]}: got {np.asarray(row).tolist()}")


def _batch(*arrays_and_tails: tuple[np.ndarray, int]) -> tuple[int, ...]:
    shapes = [a.shape[: a.ndim - t] for a, t in arrays_and_tails]
    if all(shape == shapes[0] for shape in shapes):
        return shapes[0]
    try:
        return np.broadcast_shapes(*shapes)
    except ValueError:
        raise ValueError(f"batch shapes {' and '.join(map(str, shapes))} do not broadcast") from None


def _map(
    fn: Callable[..., tuple[float, ...]],
    loop: Any,
    args: list[tuple[np.ndarray, int]],
    out_tails: list[tuple[int, ...]],
    what: str = "",
    status: bool = False,
) -> list[np.ndarray]:
    """Apply a scalar kernel (single item) or its loop kernel (batch) to broadcast inputs.

    ``args`` pairs each input with the number of its trailing representation axes; the
    scalar function takes their flattened components in order and returns the outputs'
    components in order, then a status if ``status``.
    """
    # A single item takes a microsecond or two, so its path is kept free of numpy calls
    # other than building the outputs.
    if len(args) == 1:
        a, t = args[0]
        single = a.ndim == t
        dtype = _F32 if a.dtype == _F32 else _F64
        if single:
            values = fn(*(a.tolist() if t == 1 else a.ravel().tolist()))
    else:
        single, f32 = True, True
        for a, t in args:
            single = single and a.ndim == t
            f32 = f32 and a.dtype == _F32
        dtype = _F32 if f32 else _F64
        if single:
            components: list[float] = []
            for a, t in args:
                components += a.tolist() if t == 1 else a.ravel().tolist()
            values = fn(*components)
    if single:
        if status and values[-1] != _kq.OK:
            raise _fail(what, (), 0, args[0][0], values[-1])
        if len(out_tails) == 1:
            tail = out_tails[0]
            if not tail:
                return [dtype.type(values[0] if type(values) is tuple else values)]
            out = np.array(values[: math.prod(tail)], dtype)
            return [out.reshape(tail) if len(tail) > 1 else out]
        if type(values) is not tuple:
            values = (values,)
        outs, k = [], 0
        for tail in out_tails:
            if tail:
                width = math.prod(tail)
                out = np.array(values[k : k + width], dtype)
                outs.append(out.reshape(tail) if len(tail) > 1 else out)
            else:
                width = 1
                outs.append(dtype.type(values[k]))
            k += width
        return outs
    batch = _batch(*args)
    rows = [_rows(a, t, batch) for a, t in args]
    n = rows[0].shape[0]
    outs = [np.empty((n, math.prod(tail)) if tail else (n,)) for tail in out_tails]
    bad = loop(*rows, *outs)
    if status and bad >= 0:
        values = fn(*[v for r in rows for v in np.atleast_1d(r[bad]).tolist()])
        raise _fail(what, batch, bad, rows[0][bad], values[-1])
    return [_shaped(o, batch, tail, dtype) for o, tail in zip(outs, out_tails)]


def _map1(fn: Callable[..., Any], loop: Any, a: np.ndarray, t: int, out_tail: tuple[int, ...], what: str = "") -> Any:
    """:func:`_map` for one input and one output, the commonest case.

    ``fn`` returns the output's components as a tuple (then a status if ``what`` names
    the input for error messages), or a float for ``out_tail == ()``. Skipping the
    general bookkeeping (broadcasting, dtype conversion) saves 0.4 to 2 microseconds a
    call: most of the cost of a single item, and half that of a batch of a thousand.
    """
    if a.ndim != t:
        if a.dtype != _F64:
            return _map(fn, loop, [(a, t)], [out_tail], what, status=bool(what))[0]
        batch = a.shape[: a.ndim - t]
        rows = a.reshape(-1, math.prod(a.shape[a.ndim - t :])) if t else a.reshape(-1)
        out = np.empty((rows.shape[0], math.prod(out_tail)) if out_tail else rows.shape[0])
        bad = loop(rows, out)
        if what and bad >= 0:
            raise _fail(what, batch, bad, rows[bad], fn(*np.atleast_1d(rows[bad]).tolist())[-1])
        return out.reshape(batch + out_tail)
    values = fn(*(a.tolist() if t == 1 else a.ravel().tolist()))
    if what:
        if values[-1] != _kq.OK:
            raise _fail(what, (), 0, a, values[-1])
        values = values[:-1]
    dtype = _F32 if a.dtype == _F32 else _F64
    if not out_tail:
        return dtype.type(values)
    out = np.array(values, dtype)
    return out.reshape(out_tail) if len(out_tail) > 1 else out


def _map2(fn: Callable[..., Any], loop: Any, a: np.ndarray, b: np.ndarray, out_tail: tuple[int, ...]) -> Any:
    """:func:`_map1` for two inputs of one trailing axis each (broadcasting)."""
    if a.ndim != 1 or b.ndim != 1:
        if a.shape[:-1] != b.shape[:-1] or a.dtype != _F64 or b.dtype != _F64:
            return _map(fn, loop, [(a, 1), (b, 1)], [out_tail])[0]
        rows_a, rows_b = a.reshape(-1, a.shape[-1]), b.reshape(-1, b.shape[-1])
        out = np.empty((rows_a.shape[0], out_tail[0]))
        loop(rows_a, rows_b, out)
        return out.reshape(a.shape[:-1] + out_tail)
    values = fn(*a.tolist(), *b.tolist())
    return np.array(values, _F32 if a.dtype == _F32 and b.dtype == _F32 else _F64)


# -- quaternions -----------------------------------------------------------------------


def quat_normalize(q: np.ndarray, *, scalar_first: bool = True) -> np.ndarray:
    """Unit quaternions ``q / |q|`` ``(w, x, y, z)``; ValueError naming the first zero or
    non-finite one. ``scalar_first=False`` reads ``(x, y, z, w)`` (and still returns
    scalar-first quaternions), in the same single pass."""
    if q.ndim == 1:
        c = q.tolist()
        w, x, y, z, status = _kq.normalize(*c) if scalar_first else _kq.normalize(c[3], c[0], c[1], c[2])
        if status != _kq.OK:
            raise _fail("quaternion", (), 0, q, status)
        return np.array((w, x, y, z), _F32 if q.dtype == _F32 else _F64)
    rows = _rows(q, 1)
    out = np.empty_like(rows)
    if not (_kq.normalize_fast_rows if scalar_first else _kq.normalize_fast_xyzw_rows)(rows, out):
        if not scalar_first:
            rows = rows[:, [3, 0, 1, 2]]
        bad = _kq.normalize_rows(rows, out)
        if bad >= 0:
            raise _fail("quaternion", q.shape[:-1], bad, rows[bad], _kq.normalize(*rows[bad].tolist())[-1])
    return _shaped(out, q.shape[:-1], (4,), _out_dtype(q))


def quat_to_xyzw(q: np.ndarray) -> np.ndarray:
    """``(w, x, y, z)`` quaternions as ``(x, y, z, w)``, copied."""
    if q.ndim == 1:
        return q[_XYZW]
    rows = _rows(q, 1)
    out = np.empty_like(rows)
    _kq.to_xyzw_rows(rows, out)
    return _shaped(out, q.shape[:-1], (4,), _out_dtype(q))


def quat_dot(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Euclidean dot product of quaternions over the last axis, broadcasting."""
    return np.sum(p * q, axis=-1)


def quat_multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product ``p q`` of general quaternions, broadcasting."""
    return _map2(_kq.multiply, _kq.multiply_rows, p, q, (4,))


def quat_compose(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Product ``p q`` of unit quaternions (``q`` acts first).

    The Hamilton product, not renormalised: the product of unit quaternions is unit to
    within a few eps, and leaving it alone keeps ``q * identity == q`` exact.
    """
    return _map2(_kq.multiply, _kq.multiply_rows, p, q, (4,))


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    """``(w, -x, -y, -z)``."""
    return _map1(_kq.conjugate, _kq.conjugate_rows, q, 1, (4,))


@_c_twin
def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``q v q*`` for unit quaternions ``(..., 4)`` and vectors ``(..., 3)``, broadcasting;
    ValueError for a NaN or infinite vector."""
    if q.ndim == 1 and v.ndim == 1:
        x, y, z = c = v.tolist()
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
            raise ValueError(f"expected finite vectors, got {c}")
        return np.array(_kq.rotate(*q.tolist(), x, y, z), _F32 if q.dtype == _F32 and v.dtype == _F32 else _F64)
    if not np.isfinite(v).all():
        raise ValueError("expected finite vectors, got NaN or infinity")
    return _map2(_kq.rotate, _kq.rotate_rows, q, v, (3,))


@_c_twin
def quat_angle(q: np.ndarray) -> np.ndarray:
    """Rotation angle in [0, pi] of unit quaternions."""
    return _map1(_kq.rotation_angle, _kq.rotation_angle_rows, q, 1, ())


def quat_canonical(q: np.ndarray) -> np.ndarray:
    """Of ``q`` and ``-q``, the one whose first nonzero component is positive."""
    return _map1(_kq.canonical, _kq.canonical_rows, q, 1, (4,))


def quat_norm(q: np.ndarray) -> np.ndarray:
    """``|q|``, safe against overflow and underflow."""
    return _map1(_kq.norm4, _kq.norm_rows, q, 1, ())


def quat_exp(q: np.ndarray) -> np.ndarray:
    """Quaternion exponential."""
    return _map1(_kq.exp, _kq.exp_rows, q, 1, (4,))


def quat_log(q: np.ndarray) -> np.ndarray:
    """Quaternion logarithm (principal value); ValueError for zero or non-finite input."""
    return _map1(_kq.log, _kq.log_rows, q, 1, (4,), "quaternion")


def quat_polar(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(|q|, angle, axis)`` with ``q = |q| (cos angle + axis sin angle)``."""
    n, angle, axis = _map(_kq.polar, _kq.polar_rows, [(q, 1)], [(), (), (3,)])
    return n, angle, axis


# -- matrices ---------------------------------------------------------------------------


@_c_twin
def matrix_from_quat(q: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions."""
    return _map1(_km.from_quat, _km.from_quat_rows, q, 1, (3, 3))


def quat_from_matrix(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit quaternions of the rotations nearest (Frobenius) to matrices, and each
    matrix's orthonormality residual ``|M^T M - I|_F``.

    ValueError for a non-finite, singular or reflecting (det < 0) matrix.
    """
    q, res = _map(_km.to_quat, _km.to_quat_rows, [(m, 2)], [(4,), ()], "matrix", status=True)
    return q, res


def matrix_residual(m: np.ndarray) -> np.ndarray:
    """Orthonormality residual ``|M^T M - I|_F`` of matrices ``(..., 3, 3)``."""
    return _map1(_km.residual, _km.residual_rows, m, 2, ())


# -- rotation vectors, axis/angle, MRP -----------------------------------------------


@_c_twin
def quat_from_rotvec(v: np.ndarray) -> np.ndarray:
    return _map1(_kr.rotvec_to_quat, _kr.rotvec_to_quat_rows, v, 1, (4,), "rotation vector")


@_c_twin
def rotvec_from_quat(q: np.ndarray) -> np.ndarray:
    return _map1(_kr.quat_to_rotvec, _kr.quat_to_rotvec_rows, q, 1, (3,))


def quat_from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    return _map(
        _kr.axis_angle_to_quat, _kr.axis_angle_to_quat_rows, [(axis, 1), (angle, 0)], [(4,)], "axis", status=True
    )[0]


def axis_angle_from_quat(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    axis, angle = _map(_kr.quat_to_axis_angle, _kr.quat_to_axis_angle_rows, [(q, 1)], [(3,), ()])
    return axis, angle


def quat_from_mrp(p: np.ndarray) -> np.ndarray:
    return _map1(_kr.mrp_to_quat, _kr.mrp_to_quat_rows, p, 1, (4,), "MRP")


def mrp_from_quat(q: np.ndarray) -> np.ndarray:
    return _map1(_kr.quat_to_mrp, _kr.quat_to_mrp_rows, q, 1, (3,))
