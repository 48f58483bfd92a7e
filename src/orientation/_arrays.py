"""The few array operations the facades make themselves (copies, reshapes, joins,
comparisons), for numpy arrays and for the arrays of other array-API libraries alike:
numpy's call for numpy, the array's own namespace otherwise, so a facade carries a
torch tensor or a JAX array through untouched (no host copy)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ._backend import asarray_like, foreign, namespace

__all__: list[str] = []


def copy(a: Any) -> Any:
    """A copy of ``a`` that keeps autograd history (torch) or ``a`` itself (JAX, immutable)."""
    if type(a) is np.ndarray or not foreign(a):
        return a.copy()
    xp = namespace(a)
    if getattr(xp, "__name__", "") == "torch":
        return a.clone()
    if type(a).__module__.startswith("jax"):
        return a
    return xp.asarray(a, copy=True)


def like(values: Any, ref: Any) -> Any:
    """``values`` (numbers or a numpy array) as an array of ``ref``'s library, dtype and device."""
    if type(ref) is np.ndarray or not foreign(ref):
        return np.asarray(values, ref.dtype)
    return asarray_like(namespace(ref), np.asarray(values, np.float64), ref)


def zeros(ref: Any, shape: tuple[int, ...]) -> Any:
    """Zeros of ``shape`` in ``ref``'s library, dtype and device."""
    if type(ref) is np.ndarray or not foreign(ref):
        return np.zeros(shape, ref.dtype)
    xp = namespace(ref)
    return xp.broadcast_to(like(0.0, ref), shape) * 1.0  # a fresh array (the product), not a view


def norm_last(a: Any) -> Any:
    """The Euclidean norm along the last axis."""
    if type(a) is np.ndarray or not foreign(a):
        return np.linalg.norm(a, axis=-1)
    xp = namespace(a)
    return xp.sqrt(xp.sum(a * a, axis=-1))


def reshape(a: Any, shape: tuple[int, ...]) -> Any:
    return a.reshape(shape) if type(a) is np.ndarray or not foreign(a) else namespace(a).reshape(a, shape)


def concat(arrays: list[Any], axis: int) -> Any:
    if not any(foreign(a) for a in arrays):
        return np.concatenate(arrays, axis=axis)
    xp = namespace(arrays[0])
    return xp.cat(arrays, dim=axis) if getattr(xp, "__name__", "") == "torch" else xp.concat(arrays, axis=axis)


def all_last(cond: Any) -> Any:
    """``cond.all(axis=-1)``."""
    return np.all(cond, axis=-1) if type(cond) is np.ndarray or not foreign(cond) else namespace(cond).all(cond, axis=-1)


def shape(a: Any) -> tuple[int, ...]:
    return tuple(a.shape)


def size(a: Any) -> int:
    return math.prod(tuple(a.shape))


def eps(dtype: Any) -> float:
    """The machine epsilon of a numpy dtype or of another library's float dtype."""
    if str(dtype).endswith("float32"):
        return float(np.finfo(np.float32).eps)
    if str(dtype).endswith("float16"):
        return float(np.finfo(np.float16).eps)
    return float(np.finfo(np.float64).eps)


def count_and_max(over: Any, values: Any) -> tuple[int, float]:
    """How many of ``over`` hold and the largest of ``values`` (read from eager arrays)."""
    if type(over) is np.ndarray or not foreign(over):
        return int(np.count_nonzero(over)), float(np.max(values))
    xp = namespace(over)
    ones = xp.where(over, xp.ones_like(values), xp.zeros_like(values))
    return int(xp.sum(ones)), float(xp.max(values))


def first_index(cond: Any) -> tuple[int, ...]:
    """The index of the first True of ``cond`` (read from an eager array), as a tuple."""
    if type(cond) is np.ndarray or not foreign(cond):
        return tuple(int(i) for i in np.unravel_index(int(np.argmax(np.ravel(cond))), cond.shape))
    xp = namespace(cond)
    flat = xp.reshape(cond, (-1,))
    i = int(xp.argmax(flat.to(xp.int32) if getattr(xp, "__name__", "") == "torch" else xp.astype(flat, xp.int32)))
    index = []
    for n in reversed(tuple(cond.shape)):
        index.append(i % n)
        i //= n
    return tuple(reversed(index))


def text(a: Any) -> str:
    """``a``'s values for a repr: numpy's printing, or the library's own repr."""
    if type(a) is np.ndarray or not foreign(a):
        return repr(a.tolist()) if a.ndim == 1 else np.array2string(a, separator=", ", threshold=24, max_line_width=1000)
    return repr(a)
