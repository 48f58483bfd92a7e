"""orientation: 3D rotations in every representation, exact conversions between them.

Conventions: quaternions are scalar-first ``(w, x, y, z)``; products are Hamilton's;
rotations are active on column vectors (``v' = R v``); ``r1 * r2`` applies ``r2`` first;
angles are radians unless ``degrees=True``.

Importing this package compiles nothing: single rotations are computed in plain
Python, and batches compile (or load from numba's disk cache) on first use.

Layers, each importing only those below it: ``_kernels`` (every formula) <-
``functional`` (arrays in, arrays out) <- ``Quaternion`` <- ``Rotation`` <- the modules
built on it (``interpolation``, ``geometry``, ``statistics``, ``calculus``,
``conventions``, ``pose``, ``trajectory``, ``scipy``, ``cli``). ``RigidTransform`` (``orientation.pose``)
acts on column vectors, ``p' = R p + t``, and ``T1 * T2`` applies ``T2`` first.
Arrays of other array-API libraries (torch, JAX, CuPy) take ``xp``, the same formulas
written for any namespace, at the functional layer's seam.
"""

from . import functional
from ._validate import ConvergenceWarning, OrientationWarning
from .functional.euler import EulerSequence, interpolate_euler, unwrap_euler
from .quaternion import Quaternion
from .rotation import Rotation, orthonormality_residual, orthonormalize

# modules built on Rotation
from . import calculus, conventions, euler, geometry, ops, statistics, trajectory  # noqa: E402  isort: skip
from .interpolation import RotationSpline, Slerp, Squad, lerp, nlerp, sign_continuous, slerp  # noqa: E402
from .pose import PoseSlerp, PoseSpline, RigidTransform, normalize_dual_quat, pose_slerp  # noqa: E402
from .statistics import MeanInfo  # noqa: E402

# the array-API formulas beside the functional layer (they import no tensor library)
from . import xp  # noqa: E402  isort: skip

__all__ = [
    "Quaternion", "Rotation", "OrientationWarning", "ConvergenceWarning", "orthonormalize", "orthonormality_residual",
    "EulerSequence", "unwrap_euler", "interpolate_euler",
    "lerp", "nlerp", "slerp", "sign_continuous", "Slerp", "Squad", "RotationSpline",
    "MeanInfo", "functional", "calculus", "conventions", "geometry", "statistics", "trajectory",
    "RigidTransform", "pose_slerp", "PoseSlerp", "PoseSpline", "normalize_dual_quat",
]  # fmt: skip
__version__ = "0.1.0"
