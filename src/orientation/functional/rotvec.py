"""Rotation vectors (axis times angle), axis/angle pairs and modified Rodrigues parameters
(``axis tan(angle / 4)``), from and to unit quaternions. Formulas:
``orientation._kernels.rotvec``.

Exported angles are in [0, pi]: the ``w >= 0`` quaternion of each rotation is used, so
MRPs have norm at most 1.
"""

from __future__ import annotations

import numpy as np

from .._kernels import rotvec as _kr
from ._seam import array_api
from ._plumbing import c_twin, map1, map_rows

__all__ = ["quat_from_rotvec", "rotvec_from_quat", "quat_from_axis_angle", "axis_angle_from_quat",
           "quat_from_mrp", "mrp_from_quat"]  # fmt: skip


@c_twin
@array_api
def quat_from_rotvec(v: np.ndarray, *, out: np.ndarray | None = None) -> np.ndarray:
    """Unit quaternions ``(..., 4)`` of rotation vectors ``(..., 3)`` (the exponential map);
    ValueError for a non-finite vector or a norm beyond the float range. ``out``: as
    :func:`matrix_from_quat`'s."""
    return map1(_kr.quat_from_rotvec, _kr.quat_from_rotvec_rows, v, 1, (4,), "rotation vector", out=out)


@c_twin
@array_api
def rotvec_from_quat(q: np.ndarray, *, out: np.ndarray | None = None) -> np.ndarray:
    """Rotation vectors ``(..., 3)``, angle in [0, pi], of unit quaternions (the logarithm
    map). ``out``: as :func:`matrix_from_quat`'s."""
    return map1(_kr.rotvec_from_quat, _kr.rotvec_from_quat_rows, q, 1, (3,), out=out)


@array_api
def quat_from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(..., 4)`` of rotations by ``angle`` ``(...)`` about ``axis``
    ``(..., 3)`` (normalised here), broadcasting; ValueError for a zero or non-finite axis."""
    return map_rows(
        _kr.quat_from_axis_angle, _kr.quat_from_axis_angle_rows, [(axis, 1), (angle, 0)], [(4,)], "axis", status=True
    )[0]


@c_twin
@array_api
def axis_angle_from_quat(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit axes ``(..., 3)`` and angles ``(...)`` in [0, pi] of unit quaternions; the
    identity gets the x axis."""
    axis, angle = map_rows(_kr.axis_angle_from_quat, _kr.axis_angle_from_quat_rows, [(q, 1)], [(3,), ()])
    return axis, angle


@array_api
def quat_from_mrp(p: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(..., 4)`` of modified Rodrigues parameters ``(..., 3)``;
    ValueError for non-finite ones."""
    return map1(_kr.quat_from_mrp, _kr.quat_from_mrp_rows, p, 1, (4,), "MRP")


@array_api
def mrp_from_quat(q: np.ndarray) -> np.ndarray:
    """Modified Rodrigues parameters ``(..., 3)`` of unit quaternions, norm at most 1."""
    return map1(_kr.mrp_from_quat, _kr.mrp_from_quat_rows, q, 1, (3,))
