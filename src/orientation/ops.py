"""Quaternions, matrices, rotation vectors, axis/angle and MRP on arrays: the functions of
:mod:`orientation.functional`'s ``quaternion``, ``matrix`` and ``rotvec`` modules, under
the names this module has always given them (``quat_to_xyzw`` is ``xyzw_from_quat``).

Every function takes float32 or float64 arrays whose trailing axes are the
representation (``(..., 4)`` scalar-first quaternions, ``(..., 3, 3)`` matrices,
``(..., 3)`` vectors) and returns arrays of the same float type with the same batch
shape; :func:`asarray` validates anything else into such an array. Conventions:
quaternions ``(w, x, y, z)``, Hamilton product, active rotations of column vectors
(``v' = R v``), angles in radians.

The formulas and their loops are in ``orientation._kernels`` (the README's Design section
says which module holds which).
"""

from __future__ import annotations

from ._validate import as_array as asarray
from .functional.matrix import matrix_from_quat, matrix_residual, quat_from_matrix
from .functional.quaternion import (
    quat_angle, quat_canonical, quat_compose, quat_conjugate, quat_dot, quat_exp, quat_log, quat_multiply, quat_norm,
    quat_normalize, quat_polar, quat_rotate, xyzw_from_quat,
)  # fmt: skip
from .functional.rotvec import (
    axis_angle_from_quat, mrp_from_quat, quat_from_axis_angle, quat_from_mrp, quat_from_rotvec, rotvec_from_quat,
)  # fmt: skip

__all__ = [
    "asarray", "quat_normalize", "quat_to_xyzw", "quat_dot", "quat_multiply", "quat_compose", "quat_conjugate", "quat_rotate",
    "quat_angle", "quat_canonical", "quat_polar", "quat_exp", "quat_log", "quat_norm",
    "matrix_from_quat", "quat_from_matrix", "matrix_residual",
    "quat_from_rotvec", "rotvec_from_quat", "quat_from_axis_angle", "axis_angle_from_quat",
    "quat_from_mrp", "mrp_from_quat",
]  # fmt: skip

quat_to_xyzw = xyzw_from_quat
