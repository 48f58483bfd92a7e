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

from .._backend import foreign, joined
from .._xp_slot import xp

__all__: list[str] = []

_F = TypeVar("_F", bound=Callable[..., Any])
# numpy arrays and the plain values passed beside arrays (sequences, flags, options):
# never another library's arrays, told apart by one set lookup rather than a call
_NATIVE = frozenset({np.ndarray, str, bool, int, float, type(None), tuple, list, dict})


_JOIN = frozenset({
    "quat_multiply", "quat_compose", "quat_rotate", "quat_dot", "quat_slerp", "distance", "matrix_from_pose",
    "pose_from_components", "pose_multiply", "pose_apply", "pose_slerp", "pose_distance",
})  # fmt: skip
"""The functions of two or more operands of one kind (rotations, points), where numpy
operands beside another library's arrays join that library (a numpy rotation composed
with a tensor one, tensor rotations applied to numpy points), and float32 and float64
operands meet in float64, numpy's rule. The others take numpy data beside tensors on
purpose (Davenport axes checked on the host, numpy key frames at tensor query times)
or take one array."""


def array_api(f: _F) -> _F:
    """``f`` for numpy input; :mod:`orientation.xp`'s function of the same name as soon
    as one positional argument is an array of another library."""
    name = f.__name__
    join = name in _JOIN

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
                return getattr(xp(), name)(*(joined(args, a) if join else args), **kwargs)
        return f(*args, **kwargs)

    return dispatch  # type: ignore[return-value]
