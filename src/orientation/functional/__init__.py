"""The functional layer: arrays in, arrays of the same library out, no classes of the library.

numpy arrays run on the compiled kernels; arrays of other array-API libraries (torch,
JAX, CuPy) go, at the seam ``_seam.array_api``, to :mod:`orientation.xp`: the same
formulas written for any namespace, branch-free, differentiable.

``from orientation import functional as F``; every function is also reachable flat,
``F.matrix_from_quat(q)``. Conventions: quaternions ``(..., 4)`` scalar-first
``(w, x, y, z)``, Hamilton product, active rotations of column vectors (``v' = R v``),
radians; float32 in gives float32 out, anything else float64. Conversions are named
``<to>_from_<from>``. The facades (``Rotation``, ``Quaternion``, the interpolators,
``orientation.scipy``) validate their input, call one function here and wrap the result.

Where each concept's formulas are: every formula is a scalar function in
``orientation._kernels`` (its loop kernel beside it runs it over rows); the module here
moves arrays to and from it.

==================  ==============================================  =========================
module              functions                                       kernels
==================  ==============================================  =========================
``quaternion``      ``quat_normalize``, ``quat_multiply``,          ``_kernels.quaternion``
                    ``quat_compose``, ``quat_rotate``,
                    ``quat_angle``, ``quat_log``, ``quat_exp``,
                    ..., ``xyzw_from_quat``
``matrix``          ``matrix_from_quat``, ``quat_from_matrix``,     ``_kernels.matrix``
                    ``matrix_residual``
``rotvec``          rotation vectors, axis/angle, MRP               ``_kernels.rotvec``
``euler``           ``EulerSequence``, ``quat_from_euler``,         ``_kernels.euler``
                    ``euler_from_quat``, Davenport, gimbal lock,
                    ``nearest_euler``, ``unwrap_euler``
``interpolation``   ``quat_slerp``, ``quat_lerp``, ``quat_nlerp``,  ``_kernels.interpolation``
                    ``quat_power``, key-frame curves
``geometry``        ``between``, ``look_at``, ``quat_from_basis``,  ``_kernels.geometry``
                    ``align_vectors``, ``swing_twist``,
                    ``distance``
``statistics``      ``mean``, ``sample``                            ``_kernels.geometry``
``calculus``        ``hat``, ``vee``, Jacobians, angular velocity,  ``_kernels.calculus``
                    integration, Euler-rate kinematics
``pose``            rigid transforms as ``(q, t)`` pairs:           ``_kernels.pose``
                    matrices, composition, exp coordinates, dual
                    quaternions, ScLERP, means, distances
``sixd``            ``matrix_from_6d``, ``sixd_from_matrix``        (none: one formula for
                    (layout ``"columns"`` or ``"rows"``),           numpy and every array-
                    ``special_procrustes`` (9D, SVD)                API library)
``_plumbing``       single item to the scalar kernel, batch to the  (none: no formula)
                    loop; error messages for bad rows; C twins
==================  ==============================================  =========================

The commonest single-item paths (``matrix_from_quat``, ``rotvec_from_quat``,
``quat_angle``, ``quat_from_rotvec``, ``quat_rotate`` and the Euler conversions of one
item) are served by C twins in ``orientation._single``, which write out the same scalar
kernels in the same order.

Writing into an array of one's own: the batch conversions ``quat_normalize``,
``matrix_from_quat``, ``quat_from_euler``, ``euler_from_quat``, ``quat_from_rotvec`` and
``rotvec_from_quat`` take ``out=``, a numpy array of the result's shape and dtype, write
the result there and return it. A caller converting a stream chunk by chunk thus reuses
one buffer instead of new memory for every chunk, whose pages the system must map and
zero on first touch (at 10^6 rotations, ``matrix_from_quat`` into a reused array takes
about half the time of one into a new array: the README's table). ``out`` may not
overlap an input; a float32 result, or a strided ``out``, is computed apart and copied
in; tensors take no ``out`` (TypeError), as JAX's arrays cannot be written in place.
"""

from . import calculus, euler, geometry, interpolation, matrix, pose, quaternion, rotvec, statistics
from . import sixd  # noqa: E402  isort: skip
from ._plumbing import DEG_PER_RAD, RAD_PER_DEG
from .calculus import *  # noqa: F403
from .euler import *  # noqa: F403
from .geometry import *  # noqa: F403
from .interpolation import *  # noqa: F403
from .matrix import *  # noqa: F403
from .pose import *  # noqa: F403
from .quaternion import *  # noqa: F403
from .rotvec import *  # noqa: F403
from .sixd import *  # noqa: F403
from .statistics import *  # noqa: F403

__all__ = ["RAD_PER_DEG", "DEG_PER_RAD"] + [
    name
    for module in (quaternion, matrix, rotvec, euler, interpolation, geometry, statistics, calculus, pose, sixd)
    for name in module.__all__
]
