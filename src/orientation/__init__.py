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

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from . import _xp_slot

if TYPE_CHECKING:  # what the names below are, for type checkers; at run time each loads on first use
    from . import calculus, conventions, euler, functional, geometry, ops, statistics, trajectory, xp
    from ._validate import ConvergenceWarning, OrientationWarning
    from .functional.euler import EulerSequence, interpolate_euler, unwrap_euler
    from .interpolation import RotationSpline, Slerp, Squad, lerp, nlerp, sign_continuous, slerp
    from .pose import PoseSlerp, PoseSpline, RigidTransform, normalize_dual_quat, pose_slerp
    from .quaternion import Quaternion
    from .rotation import Rotation, orthonormality_residual, orthonormalize
    from .statistics import MeanInfo

__all__ = [
    "Quaternion", "Rotation", "OrientationWarning", "ConvergenceWarning", "orthonormalize", "orthonormality_residual",
    "EulerSequence", "unwrap_euler", "interpolate_euler",
    "lerp", "nlerp", "slerp", "sign_continuous", "Slerp", "Squad", "RotationSpline",
    "MeanInfo", "functional", "calculus", "conventions", "geometry", "statistics", "trajectory",
    "RigidTransform", "pose_slerp", "PoseSlerp", "PoseSpline", "normalize_dual_quat",
]  # fmt: skip

# Each public name is loaded from its module on first use (PEP 562), so that a program
# using a part of the package, the command line above all, imports only that part:
# importing every module took 140 ms, half the command's start on a small file.
_HOMES = {
    "._validate": ("ConvergenceWarning", "OrientationWarning"),
    ".functional.euler": ("EulerSequence", "interpolate_euler", "unwrap_euler"),
    ".quaternion": ("Quaternion",),
    ".rotation": ("Rotation", "orthonormality_residual", "orthonormalize"),
    ".interpolation": ("RotationSpline", "Slerp", "Squad", "lerp", "nlerp", "sign_continuous", "slerp"),
    ".pose": ("PoseSlerp", "PoseSpline", "RigidTransform", "normalize_dual_quat", "pose_slerp"),
    ".statistics": ("MeanInfo",),
}
_HOME = {name: module for module, names in _HOMES.items() for name in names}
_SUBMODULES = ("functional", "calculus", "conventions", "euler", "geometry", "ops", "statistics", "trajectory", "xp")


# the array-API formulas load when the first array of another library reaches the
# functional layer's seam (orientation._xp_slot)
_xp_slot.LOAD.append(lambda: importlib.import_module(".xp", __name__))


def __getattr__(name: str) -> Any:
    if name in _HOME:
        value = getattr(importlib.import_module(_HOME[name], __name__), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOME) | set(_SUBMODULES))


__version__ = "0.1.0"
