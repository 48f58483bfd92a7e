"""Rotation matrices ``(..., 3, 3)``, active, acting on column vectors: from and to unit
quaternions, and how far a matrix is from orthonormal. Formulas:
``orientation._kernels.matrix``.
"""

from __future__ import annotations

import numpy as np

from .._kernels import matrix as _km
from ._seam import array_api
from ._plumbing import c_twin, map1, map_rows

__all__ = ["matrix_from_quat", "quat_from_matrix", "matrix_residual"]


@c_twin
@array_api
def matrix_from_quat(q: np.ndarray, *, out: np.ndarray | None = None) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions ``(..., 4)``.

    ``out``: an array of the result's shape and dtype to write it into and return (numpy
    only; see the module docstring of :mod:`orientation.functional`)."""
    return map1(_km.matrix_from_quat, _km.matrix_from_quat_rows, q, 1, (3, 3), out=out)


@array_api
def quat_from_matrix(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit quaternions ``(..., 4)`` of the rotations nearest (Frobenius) to matrices
    ``(..., 3, 3)``, and each matrix's orthonormality residual ``|M^T M - I|_F`` ``(...)``.

    ValueError for a non-finite, singular or reflecting (det < 0) matrix.
    """
    q, res = map_rows(_km.quat_from_matrix, _km.quat_from_matrix_rows, [(m, 2)], [(4,), ()], "matrix", status=True)
    return q, res


@array_api
def matrix_residual(m: np.ndarray) -> np.ndarray:
    """Orthonormality residual ``|M^T M - I|_F`` ``(...)`` of matrices ``(..., 3, 3)``."""
    return map1(_km.residual, _km.residual_rows, m, 2, ())
