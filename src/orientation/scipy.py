"""A drop-in for ``scipy.spatial.transform``: ``Rotation``, ``Slerp``, ``RotationSpline``
and ``RigidTransform`` with scipy 1.17's signatures, defaults and shapes, computed by
``orientation``.

``from orientation.scipy import Rotation, Slerp, RotationSpline, RigidTransform`` in
place of the scipy import keeps code running: quaternions are scalar-last ``(x, y, z,
w)`` unless ``scalar_first=True``, a rotation built from one item (``(4,)``, ``(3, 3)``,
...) is ``single`` with shape ``()``, Euler sequences follow scipy's case rule (UPPER
CASE intrinsic, lower case extrinsic), angles are radians unless ``degrees=True``, and
gimbal lock warns (a ``UserWarning`` beginning "Gimbal lock detected") unless
``suppress_warnings=True``. Errors are scipy's exception classes with scipy's phrase at
the start of the message, and quaternions derived from matrices have scipy's sign.

Each class stores an :class:`orientation.Rotation` (scalar-first inside) or an
:class:`orientation.RigidTransform` (``RigidTransform``) and hands
every call to orientation's functional layer (:mod:`orientation.functional`) after
adapting the arguments. The deliberate differences from scipy (non-finite input raises
ValueError, quaternions are always normalised, degenerate means and alignments raise,
...) are listed in ``docs/scipy.md``.

Arrays of other libraries (torch, JAX, CuPy, ``array_api_strict``) follow scipy's
``SCIPY_ARRAY_API`` switch, read once at import as scipy reads it: without it they become
numpy float64 arrays, as in scipy's default; with it they stay in their library and dtype
and go through :mod:`orientation.xp` with no host copy, every operation included
(``mean``, ``align_vectors``, ``reduce``, Davenport angles, ``RotationSpline``), and
under ``jax.jit`` too, where the drop-in's own checks of values are skipped as scipy's
are (invalid traced input gives NaN).
"""

from ._scipy_rigid import RigidTransform
from ._scipy_rotation import Rotation, RotationSpline, Slerp

for _cls in (Rotation, Slerp, RotationSpline, RigidTransform):
    _cls.__module__ = __name__  # where users import them from (and pickles name them)
del _cls

__all__ = ["Rotation", "Slerp", "RotationSpline", "RigidTransform"]
