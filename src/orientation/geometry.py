"""Geometry of rotations: shortest arcs, frames from two directions, optimal alignment of
vector sets (Wahba's problem), swing-twist decomposition and distance metrics.

The functions of :mod:`orientation.functional.geometry`, where each is documented;
``swing_twist`` and ``distance`` here also take a :class:`~orientation.Rotation`
wherever they take quaternions (array_like quaternions are normalised first).
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike, NDArray

from .functional import geometry as _fg
from .functional.geometry import DEGENERATE_GAP, align_vectors, between, look_at
from .rotation import as_unit_quats

__all__ = ["between", "look_at", "from_basis", "align_vectors", "swing_twist", "distance", "DEGENERATE_GAP"]

from_basis = _fg.quat_from_basis


def swing_twist(quat: Any, axis: ArrayLike) -> tuple[NDArray[Any], NDArray[Any]]:
    """:func:`orientation.functional.geometry.swing_twist` of a Rotation or quaternions."""
    return _fg.swing_twist(as_unit_quats(quat), axis)


def distance(p: Any, q: Any, metric: _fg.Metric = "geodesic") -> NDArray[Any]:
    """:func:`orientation.functional.geometry.distance` of Rotations or quaternions."""
    return _fg.distance(as_unit_quats(p), as_unit_quats(q), metric)
