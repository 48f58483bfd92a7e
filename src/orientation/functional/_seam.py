"""The backend seam: numpy arrays go on to the compiled kernels, arrays of any other
array-API library (torch, JAX, CuPy, ``array_api_strict``) to the function of the same
name in :mod:`orientation.xp`, which keeps them in their library, dtype and device.

``@array_api`` on a functional function costs a numpy call one type check per array
argument; under ``@c_twin`` (which finds its C twin by the function's name, kept here)
a single numpy item never reaches it at all.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from .._backend import foreign
from .._xp_slot import xp

__all__: list[str] = []

_F = TypeVar("_F", bound=Callable[..., Any])
# numpy arrays and the plain values passed beside arrays (sequences, flags, options):
# never another library's arrays, told apart by one set lookup rather than a call
_NATIVE = frozenset({np.ndarray, str, bool, int, float, type(None), tuple, list, dict})


def array_api(f: _F) -> _F:
    """``f`` for numpy input; :mod:`orientation.xp`'s function of the same name as soon
    as one positional argument is an array of another library."""
    name = f.__name__

    @functools.wraps(f)
    def dispatch(*args: Any, **kwargs: Any) -> Any:
        for a in args:
            if type(a) not in _NATIVE and foreign(a):
                if kwargs.get("out") is not None:
                    raise TypeError(
                        f"{name}: out= takes numpy arrays (tensors are not written in place), got a "
                        f"{type(a).__module__}.{type(a).__name__} input"
                    )
                kwargs.pop("out", None)
                return getattr(xp(), name)(*args, **kwargs)
        return f(*args, **kwargs)

    return dispatch  # type: ignore[return-value]
