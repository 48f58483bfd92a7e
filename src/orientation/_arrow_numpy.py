"""Arrow arrays read as numpy arrays straight from their buffers.

pyarrow's ``to_numpy`` imports pandas on its first call (0.4 s, a third of the
command's start on a small file), even for a float array without nulls, whose data
buffer numpy can view as it is; the readers of the command line and
:mod:`orientation.arrow` read columns through here instead.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["float_view", "floats", "numbers", "valid"]

_DTYPES = {"double": np.float64, "float": np.float32}


def float_view(a: Any) -> np.ndarray:
    """The data buffer of a float64 or float32 array, null slots included, without copying."""
    dtype = _DTYPES.get(str(a.type))
    if dtype is None:
        raise TypeError(f"expected float64 or float32 values, got {a.type}")
    buf = a.buffers()[1]
    if buf is None:  # an empty array may have no buffer
        return np.empty(0, dtype)
    return np.frombuffer(buf, dtype=dtype, count=a.offset + len(a))[a.offset :]


def valid(a: Any) -> np.ndarray:
    """Row validity of ``a``, as bools (all true when it has no null)."""
    if a.null_count == 0:
        return np.ones(len(a), dtype=bool)
    bitmap = a.buffers()[0]
    if bitmap is None:  # an array of type null: no bitmap, every slot null
        return np.zeros(len(a), dtype=bool)
    bits = np.frombuffer(bitmap, dtype=np.uint8)
    return np.unpackbits(bits, count=a.offset + len(a), bitorder="little")[a.offset :].astype(bool)


def floats(a: Any) -> np.ndarray:
    """A float array's values, NaN at its nulls (as ``a.to_numpy(zero_copy_only=False)``); a view if it has none."""
    values = float_view(a)
    if a.null_count:
        values = np.where(valid(a), values, np.nan)
    return values


def numbers(a: Any) -> np.ndarray:
    """A numeric array's values as floats, NaN at its nulls: :func:`floats` for float
    arrays, integers cast to float64 by Arrow first; any other type as ``to_numpy`` gives it."""
    if str(a.type) in _DTYPES:
        return floats(a)
    if str(a.type).startswith(("int", "uint")):
        return floats(a.cast("float64"))
    return a.to_numpy(zero_copy_only=False)
