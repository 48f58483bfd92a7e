"""The operations compared with scipy, as the benchmarks see them, and their inputs.

The operations come from the one registry of operations, tests/registry.py: every entry
with a ``scipy`` facet (a :class:`~tests.registry.Scipy` pair: ours and scipy's, the
bytes read and written, the speed-ups asked for) is one row here, under its label.
Adding a benchmarked operation is giving its entry there a facet::

    Operation("from_euler_xyz", ..., scipy=Scipy(_vs_from_euler_xyz, reads=VEC, writes=QUAT, result="rotation"))

with a setup whose parameters name inputs of :class:`Inputs` (add a property here if no
existing input fits). The registry needs neither mpmath nor hypothesis.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.spatial.transform import RigidTransform as ScipyTransform
from scipy.spatial.transform import Rotation as ScipyRotation

from orientation import RigidTransform, Rotation
from tests.registry import KEYS, MATRIX, OPERATIONS, QUAT, SCALAR, VEC, Scipy

__all__ = ["OPS", "POSE_OPS", "ALL_OPS", "Inputs", "QUAT", "MATRIX", "VEC", "SCALAR"]


def _group(group: str) -> dict[str, Scipy]:
    """label -> the scipy pair, in the registry's order, for one table."""
    return {op.scipy.label or op.name: op.scipy for op in OPERATIONS if op.scipy is not None and op.scipy.group == group}


#: the rotations' table (``python -m benchmarks``)
OPS: dict[str, Scipy] = _group("rotation")
#: the rigid transforms' table (``python -m benchmarks.pose_bench``)
POSE_OPS: dict[str, Scipy] = _group("pose")
#: every pair, each under a name unique across both tables
ALL_OPS: dict[str, Scipy] = {**OPS, **{f"pose {label}": entry for label, entry in POSE_OPS.items()}}


class Inputs:
    """Random inputs for N items, built on first use and kept.

    N = 1 is a single item (batch shape ``()``), as a caller converting one rotation
    passes it; any other N is a batch of shape ``(N,)``. Matrices and rotation vectors
    are made by scipy, so building them compiles none of our kernels.
    """

    def __init__(self, n: int, seed: int = 20261213) -> None:
        self.n = n
        self.batch: tuple[int, ...] = () if n == 1 else (n,)
        self._rng = np.random.default_rng([seed, n])

    def _unit_quat(self) -> np.ndarray:
        q = self._rng.standard_normal(self.batch + (4,))
        return q / np.linalg.norm(q, axis=-1, keepdims=True)

    @functools.cached_property
    def quat(self) -> np.ndarray:
        """Unit quaternions ``(w, x, y, z)``."""
        return self._unit_quat()

    @functools.cached_property
    def quat_xyzw(self) -> np.ndarray:
        """:attr:`quat` in scipy's layout ``(x, y, z, w)``."""
        return np.ascontiguousarray(self.quat[..., [1, 2, 3, 0]])

    @functools.cached_property
    def quat_b(self) -> np.ndarray:
        """A second set of unit quaternions ``(w, x, y, z)``."""
        return self._unit_quat()

    @functools.cached_property
    def rotation(self) -> Rotation:
        return Rotation.from_quat(self.quat)

    @functools.cached_property
    def scipy_rotation(self) -> ScipyRotation:
        return ScipyRotation.from_quat(self.quat_xyzw)

    @functools.cached_property
    def rotation_b(self) -> Rotation:
        return Rotation.from_quat(self.quat_b)

    @functools.cached_property
    def scipy_rotation_b(self) -> ScipyRotation:
        return ScipyRotation.from_quat(self.quat_b, scalar_first=True)

    @functools.cached_property
    def matrix(self) -> np.ndarray:
        """Rotation matrices ``(..., 3, 3)`` of :attr:`quat`."""
        return self.scipy_rotation.as_matrix()

    @functools.cached_property
    def rotvec(self) -> np.ndarray:
        """Rotation vectors of :attr:`quat`, angles in [0, pi]."""
        return self.scipy_rotation.as_rotvec()

    @functools.cached_property
    def vectors(self) -> np.ndarray:
        """Vectors ``(..., 3)`` to rotate."""
        return self._rng.standard_normal(self.batch + (3,))

    @functools.cached_property
    def vectors_b(self) -> np.ndarray:
        """:attr:`vectors` rotated by a fixed rotation and perturbed: an alignment problem."""
        turn = ScipyRotation.from_rotvec([0.3, -0.2, 0.9])
        noise = 1e-3 * self._rng.standard_normal(self.batch + (3,))
        return turn.apply(self.vectors) + noise

    @functools.cached_property
    def t(self) -> np.ndarray:
        """Interpolation parameters in [0, 1], one per item."""
        return self._rng.uniform(0.0, 1.0, self.batch)

    @functools.cached_property
    def euler_zyx(self) -> np.ndarray:
        """Intrinsic ZYX angles of :attr:`quat` (no gimbal lock in random data)."""
        return self.scipy_rotation.as_euler("ZYX")

    @functools.cached_property
    def euler_zxz(self) -> np.ndarray:
        """Intrinsic ZXZ angles of :attr:`quat`."""
        return self.scipy_rotation.as_euler("ZXZ")

    @functools.cached_property
    def translation(self) -> np.ndarray:
        """Translations ``(..., 3)``, one per item."""
        return self._rng.standard_normal(self.batch + (3,)) * 10.0

    @functools.cached_property
    def scipy_pose(self) -> ScipyTransform:
        """Rigid transforms of :attr:`scipy_rotation` and :attr:`translation`."""
        return ScipyTransform.from_components(self.translation, self.scipy_rotation)

    @functools.cached_property
    def scipy_pose_b(self) -> ScipyTransform:
        """Second transforms: :attr:`scipy_rotation_b` and the translations in another order."""
        return ScipyTransform.from_components(self.translation[..., ::-1] - 1.0, self.scipy_rotation_b)

    @functools.cached_property
    def pose(self) -> RigidTransform:
        """:attr:`scipy_pose` as ours."""
        return RigidTransform.from_components(self.translation, self.rotation)

    @functools.cached_property
    def pose_b(self) -> RigidTransform:
        """:attr:`scipy_pose_b` as ours."""
        return RigidTransform.from_components(self.translation[..., ::-1] - 1.0, self.rotation_b)

    @functools.cached_property
    def pose_matrix(self) -> np.ndarray:
        """The 4x4 matrices of :attr:`scipy_pose`."""
        return self.scipy_pose.as_matrix()

    @functools.cached_property
    def pose_twist(self) -> np.ndarray:
        """The exponential coordinates ``(rotation vector, translation part)`` of :attr:`scipy_pose`."""
        return self.scipy_pose.as_exp_coords()

    @functools.cached_property
    def pose_dual_xyzw(self) -> np.ndarray:
        """The unit dual quaternions of :attr:`scipy_pose`, scipy's scalar-last layout."""
        return self.scipy_pose.as_dual_quat()

    @functools.cached_property
    def cloud_b(self) -> np.ndarray:
        """N points (at least 8: too few pairs have no unique rigid motion)."""
        return np.random.default_rng(3).standard_normal((max(self.n, 8), 3))

    @functools.cached_property
    def cloud_a(self) -> np.ndarray:
        """:attr:`cloud_b` moved by one rigid transform, with noise of 1e-3."""
        move = ScipyTransform.from_components([0.5, -2.0, 1.0], ScipyRotation.from_rotvec([0.3, -0.2, 0.9]))
        return move.apply(self.cloud_b) + 1e-3 * np.random.default_rng(4).standard_normal(self.cloud_b.shape)

    @functools.cached_property
    def keys(self) -> tuple[np.ndarray, np.ndarray]:
        """1 000 key times (non-uniform, increasing) and key quaternions ``(w, x, y, z)``,
        each key a modest turn from the previous one, as in a sampled trajectory."""
        g = np.random.default_rng(7)
        times = np.cumsum(g.uniform(0.5, 1.5, KEYS))
        steps = ScipyRotation.from_rotvec(0.4 * g.standard_normal((KEYS, 3)))
        quats = np.empty((KEYS, 4))
        r = ScipyRotation.identity()
        for n in range(KEYS):
            r = steps[n] * r
            quats[n] = r.as_quat(scalar_first=True)
        return times, quats

    @functools.cached_property
    def key_queries(self) -> np.ndarray:
        """Query times inside the key times, one per item, unsorted."""
        times = self.keys[0]
        return self._rng.uniform(times[0], times[-1], self.batch)
