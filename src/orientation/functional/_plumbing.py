"""The array plumbing every functional module shares: no formula, nothing public.

A scalar kernel (``orientation._kernels``) takes an item's components as Python floats
and returns the result's components (then a status where an item can be bad); its loop
kernel does the same over the rows of 2-D float64 arrays. :func:`map_rows` (and its fast
cases :func:`map1`, :func:`map2`) gives a functional function both: a single item (no
batch axes) goes to the scalar kernel, with no numpy call but building the result; a
batch is broadcast, flattened to rows and handed to the loop. Bad items become one
ValueError that names the first of them (:func:`fail`, :data:`STATUS_TEXT`).
:func:`c_twin` puts the C twin of ``orientation._single`` in front of a function where
one was built.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from .._kernels import status as _status
from .._kernels.trig import DEG_PER_RAD, RAD_PER_DEG
from .._validate import as_array as asarray

try:
    from .._single import NAMES as _C_NAMES
    from .._single import Single as _Single
except ImportError:  # built without a C compiler: single items take the Python path
    _Single, _C_NAMES = None, ()

__all__: list[str] = []  # shared by the functional modules only


F64 = np.dtype(np.float64)
F32 = np.dtype(np.float32)
OK = _status.OK
STATUS_TEXT = _status.TEXT


def out_dtype(*arrays: np.ndarray) -> np.dtype:
    return F32 if all(a.dtype == F32 for a in arrays) else F64


def as_rows(a: np.ndarray, tail_ndim: int, batch: tuple[int, ...] | None = None) -> np.ndarray:
    """``a`` as a float64 ``(n, k)`` array of rows, broadcast to ``batch`` if given."""
    tail = a.shape[a.ndim - tail_ndim :]
    if batch is not None and a.shape[: a.ndim - tail_ndim] != batch:
        a = np.broadcast_to(a, batch + tail)
    rows = a.reshape(-1, math.prod(tail)) if tail_ndim else a.reshape(-1)
    return rows if rows.dtype == F64 else rows.astype(F64)


def shaped(out: np.ndarray, batch: tuple[int, ...], tail: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
    """``out`` in the batch's shape and ``dtype``; a float64 value beyond float32's range
    rounds to infinity without a warning (a residual of a matrix with huge entries)."""
    out = out.reshape(batch + tail)
    if dtype == F64:
        return out
    with np.errstate(over="ignore"):
        return out.astype(dtype)


def out_rows(out: Any, batch: tuple[int, ...], tail: tuple[int, ...], dtype: np.dtype, *inputs: Any) -> np.ndarray | None:
    """``out`` checked to take a result of shape ``batch + tail`` and ``dtype``: its
    float64 rows ``(n, k)`` for a loop to write into, or None where the result is
    computed apart and copied in (:func:`put`: a float32 result, or a strided ``out``)."""
    if not isinstance(out, np.ndarray):
        raise TypeError(f"out must be a numpy array, got {type(out).__module__}.{type(out).__name__}")
    shape = batch + tail
    if out.shape != shape or out.dtype != dtype:
        raise ValueError(
            f"out must have the result's shape {shape} and dtype {dtype}, got shape {out.shape} and dtype {out.dtype}"
        )
    if not out.flags.writeable:
        raise ValueError("out is read-only")
    for a in inputs:
        if np.may_share_memory(out, a):
            raise ValueError("out overlaps an input: give an array of its own")
    if dtype != F64 or not out.flags.c_contiguous or (batch and not out.size):
        return None
    rows = np.asarray(out)  # a memmap's memory, as a plain array
    return rows.reshape(-1, math.prod(tail)) if tail else rows.reshape(-1)


def put(out: np.ndarray, result: Any) -> np.ndarray:
    """``result`` copied into ``out`` (checked by :func:`out_rows`); ``out``."""
    out[...] = result
    return out


def c_twin(f: Callable[..., Any]) -> Any:
    """``f``, served for single float items by its C twin in ``orientation._single``
    (the same bits, a tenth of the time) when that module was built (and is not older
    than ``f``: tests/test_single.py checks every twin is there); every other input, and
    every error, goes to ``f`` itself (``__wrapped__``). The twin is found by name."""
    return _Single(f) if f.__name__ in _C_NAMES else f


def fail(what: str, batch: tuple[int, ...], i: int, row: Any, status: int) -> ValueError:
    where = f" at index {tuple(map(int, np.unravel_index(i, batch))) if len(batch) > 1 else i}" if batch else ""
    return ValueError(f"{what}{where} {STATUS_TEXT[status]}: got {np.asarray(row).tolist()}")


def batch_shape(*arrays_and_tails: tuple[np.ndarray, int]) -> tuple[int, ...]:
    shapes = [a.shape[: a.ndim - t] for a, t in arrays_and_tails]
    if all(shape == shapes[0] for shape in shapes):
        return shapes[0]
    try:
        return np.broadcast_shapes(*shapes)
    except ValueError:
        raise ValueError(f"batch shapes {' and '.join(map(str, shapes))} do not broadcast") from None


def map_rows(
    fn: Callable[..., tuple[float, ...]],
    loop: Any,
    args: list[tuple[np.ndarray, int]],
    out_tails: list[tuple[int, ...]],
    what: str = "",
    status: bool = False,
    out: np.ndarray | None = None,
) -> list[np.ndarray]:
    """Apply a scalar kernel (single item) or its loop kernel (batch) to broadcast inputs.

    ``args`` pairs each input with the number of its trailing representation axes; the
    scalar function takes their flattened components in order and returns the outputs'
    components in order, then a status if ``status``. ``out`` (one output only) is
    written and returned in place of a new array (:func:`out_rows`).
    """
    target = None
    if out is not None:
        inputs = [a for a, _ in args]
        target = out_rows(out, batch_shape(*args), out_tails[0], out_dtype(*inputs), *inputs)
        if target is None or all(a.ndim == t for a, t in args):  # copied in: a float32 or strided out, one item
            return [put(out, map_rows(fn, loop, args, out_tails, what, status)[0])]
    # A single item takes a microsecond or two, so its path is kept free of numpy calls
    # other than building the outputs.
    if len(args) == 1:
        a, t = args[0]
        single = a.ndim == t
        dtype = F32 if a.dtype == F32 else F64
        if single:
            values = fn(*(a.tolist() if t == 1 else a.ravel().tolist()))
    else:
        single, f32 = True, True
        for a, t in args:
            single = single and a.ndim == t
            f32 = f32 and a.dtype == F32
        dtype = F32 if f32 else F64
        if single:
            components: list[float] = []
            for a, t in args:
                components += a.tolist() if t == 1 else a.ravel().tolist()
            values = fn(*components)
    if single:
        if status and values[-1] != OK:
            raise fail(what, (), 0, args[0][0], values[-1])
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
    batch = batch_shape(*args)
    rows = [as_rows(a, t, batch) for a, t in args]
    n = rows[0].shape[0]
    outs = [target] if target is not None else [np.empty((n, math.prod(tail)) if tail else (n,)) for tail in out_tails]
    bad = loop(*rows, *outs)
    if status and bad >= 0:
        values = fn(*[v for r in rows for v in np.atleast_1d(r[bad]).tolist()])
        raise fail(what, batch, bad, rows[0][bad], values[-1])
    if target is not None:
        return [out]
    return [shaped(o, batch, tail, dtype) for o, tail in zip(outs, out_tails)]


def map1(
    fn: Callable[..., Any], loop: Any, a: np.ndarray, t: int, out_tail: tuple[int, ...], what: str = "",
    out: np.ndarray | None = None,
) -> Any:  # fmt: skip
    """:func:`map_rows` for one input and one output, the commonest case.

    ``fn`` returns the output's components as a tuple (then a status if ``what`` names
    the input for error messages), or a float for ``out_tail == ()``. Skipping the
    general bookkeeping (broadcasting, dtype conversion) saves 0.4 to 2 microseconds a
    call: most of the cost of a single item, and half that of a batch of a thousand.
    """
    if out is not None:
        return map_rows(fn, loop, [(a, t)], [out_tail], what, status=bool(what), out=out)[0]
    if a.ndim != t:
        if a.dtype != F64:
            return map_rows(fn, loop, [(a, t)], [out_tail], what, status=bool(what))[0]
        batch = a.shape[: a.ndim - t]
        rows = a.reshape(-1, math.prod(a.shape[a.ndim - t :])) if t else a.reshape(-1)
        out = np.empty((rows.shape[0], math.prod(out_tail)) if out_tail else rows.shape[0])
        bad = loop(rows, out)
        if what and bad >= 0:
            raise fail(what, batch, bad, rows[bad], fn(*np.atleast_1d(rows[bad]).tolist())[-1])
        return out.reshape(batch + out_tail)
    values = fn(*(a.tolist() if t == 1 else a.ravel().tolist()))
    if what:
        if values[-1] != OK:
            raise fail(what, (), 0, a, values[-1])
        values = values[:-1]
    dtype = F32 if a.dtype == F32 else F64
    if not out_tail:
        return dtype.type(values)
    out = np.array(values, dtype)
    return out.reshape(out_tail) if len(out_tail) > 1 else out


def map2(fn: Callable[..., Any], loop: Any, a: np.ndarray, b: np.ndarray, out_tail: tuple[int, ...], *extra: Any) -> Any:
    """:func:`map1` for two inputs of one trailing axis each (broadcasting). ``extra``
    (scalars) follow the components in ``fn``'s arguments and ``out`` in ``loop``'s (as
    :func:`orientation._kernels.rows` orders a loop's ``params``)."""
    if a.ndim != 1 or b.ndim != 1:
        if a.shape[:-1] != b.shape[:-1] or a.dtype != F64 or b.dtype != F64:
            if not extra:
                return map_rows(fn, loop, [(a, 1), (b, 1)], [out_tail])[0]
            return map_rows(
                lambda *v: fn(*v, *extra), lambda p, q, out: loop(p, q, out, *extra), [(a, 1), (b, 1)], [out_tail]
            )[0]
        rows_a, rows_b = a.reshape(-1, a.shape[-1]), b.reshape(-1, b.shape[-1])
        out = np.empty((rows_a.shape[0], out_tail[0]))
        loop(rows_a, rows_b, out, *extra)
        return out.reshape(a.shape[:-1] + out_tail)
    values = fn(*a.tolist(), *b.tolist(), *extra)
    return np.array(values, F32 if a.dtype == F32 and b.dtype == F32 else F64)
