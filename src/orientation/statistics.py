"""Statistics of rotations: means (chordal, geodesic, robust) and sampling around a mean.

The functions of :mod:`orientation.functional.statistics`, where each is documented,
taking a :class:`~orientation.Rotation` or array_like quaternions ``(..., 4)``
(normalised first) wherever they take quaternions.
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike, NDArray

from .functional import statistics as _fs
from .functional.statistics import MeanInfo
from .rotation import as_unit_quats

__all__ = ["mean", "MeanInfo", "sample"]


def mean(
    quat: Any,
    weights: ArrayLike | None = None,
    *,
    axis: int | tuple[int, ...] | None = None,
    method: _fs.Method = "chordal",
    max_iterations: int = 64,
    tol: float | None = None,
    return_info: bool = False,
) -> NDArray[Any] | tuple[NDArray[Any], MeanInfo]:
    """:func:`orientation.functional.statistics.mean` of a Rotation or quaternions."""
    return _fs.mean(
        as_unit_quats(quat), weights, axis=axis, method=method, max_iterations=max_iterations, tol=tol,
        return_info=return_info,
    )  # fmt: skip


def sample(quat: Any, spread: ArrayLike, shape: int | tuple[int, ...] = (), rng: Any = None) -> NDArray[Any]:
    """:func:`orientation.functional.statistics.sample` around a Rotation or quaternions."""
    return _fs.sample(as_unit_quats(quat), spread, shape, rng)
