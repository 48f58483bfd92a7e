"""The registry of operations compared with scipy: one entry per operation.

An entry is a setup function registered with :func:`op`. Its parameters name inputs of
:class:`Inputs` (built for a batch size N, each library in its own default layout: our
quaternions are scalar-first, scipy's scalar-last), and it returns two zero-argument
callables, ours and scipy's, that perform the operation once. Inputs are built before
the callables run, so the first call of a callable times only the operation itself
(including any compilation it triggers). Adding an operation is a few lines::

    @op("from_euler", reads=VEC, writes=QUAT, result="rotation")
    def _(euler):
        return lambda: Rotation.from_euler("xyz", euler), lambda: ScipyRotation.from_euler("xyz", euler)

with an ``euler`` property added to :class:`Inputs` if no existing input fits.

``reads`` and ``writes`` are the bytes per item that any implementation must read and
write (float64); they give the copy limit of a memory-bound operation. ``result`` says
how the two results are compared: ``"rotation"`` (as rotations, ``q ~ -q``),
``"quaternion"`` (our ``(w, x, y, z)`` against scipy's ``(x, y, z, w)``, ``q ~ -q``) or
``"array"`` (elementwise).
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation as ScipyRotation

from orientation import Rotation

__all__ = ["OPS", "Op", "Inputs", "op", "QUAT", "MATRIX", "VEC", "SCALAR"]

# Bytes per item of each float64 representation.
QUAT, MATRIX, VEC, SCALAR = 32, 72, 24, 8
KEYS = 1_000  # key frames of the interpolators

Pair = tuple[Callable[[], Any], Callable[[], Any]]


@dataclass(frozen=True)
class Op:
    """One benchmarked operation (see the module docstring)."""

    name: str
    setup: Callable[..., Pair]
    reads: int
    writes: int
    memory_bound: bool
    result: str
    single_target: float | None = 4.0
    large_target: float = 3.0
    tol: float = 64 * 2.220446049250313e-16

    def build(self, inputs: Inputs) -> Pair:
        """``(ours, scipy)`` callables on ``inputs``, every input already built."""
        args = {name: getattr(inputs, name) for name in inspect.signature(self.setup).parameters}
        return self.setup(**args)


OPS: dict[str, Op] = {}


def op(
    name: str,
    *,
    reads: int,
    writes: int,
    result: str,
    memory_bound: bool = False,
    single_target: float | None = 4.0,
    large_target: float = 3.0,
    tol: float | None = None,
) -> Callable[..., Any]:
    """Register a setup function under ``name`` in :data:`OPS`.

    ``single_target`` and ``large_target`` are the speed-ups over scipy an issue asks
    for at N = 1 and N = 1 000 000 (``single_target=None``: the issue names none);
    ``tol`` is how closely the smoke tests require the two results to agree (64 eps
    unless the two libraries solve an iteration to different tolerances).
    """
    if result not in ("rotation", "quaternion", "array"):
        raise ValueError(f"expected result 'rotation', 'quaternion' or 'array', got {result!r}")

    def register(setup: Callable[..., Pair]) -> Callable[..., Pair]:
        if name in OPS:
            raise ValueError(f"operation {name!r} is registered twice")
        extra = {} if tol is None else {"tol": tol}
        OPS[name] = Op(name, setup, reads, writes, memory_bound, result, single_target, large_target, **extra)
        return setup

    return register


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


# -- the operations of the foundation issue ----------------------------------------------


@op("from_quat", reads=QUAT, writes=QUAT, memory_bound=True, result="rotation")
def _from_quat(quat: np.ndarray, quat_xyzw: np.ndarray) -> Pair:
    return lambda: Rotation.from_quat(quat), lambda: ScipyRotation.from_quat(quat_xyzw)


@op("as_quat", reads=QUAT, writes=QUAT, memory_bound=True, result="quaternion")
def _as_quat(rotation: Rotation, scipy_rotation: ScipyRotation) -> Pair:
    return rotation.as_quat, scipy_rotation.as_quat


@op("from_matrix", reads=MATRIX, writes=QUAT, result="rotation")
def _from_matrix(matrix: np.ndarray) -> Pair:
    return lambda: Rotation.from_matrix(matrix), lambda: ScipyRotation.from_matrix(matrix)


@op("as_matrix", reads=QUAT, writes=MATRIX, memory_bound=True, result="array")
def _as_matrix(rotation: Rotation, scipy_rotation: ScipyRotation) -> Pair:
    return rotation.as_matrix, scipy_rotation.as_matrix


@op("from_rotvec", reads=VEC, writes=QUAT, result="rotation")
def _from_rotvec(rotvec: np.ndarray) -> Pair:
    return lambda: Rotation.from_rotvec(rotvec), lambda: ScipyRotation.from_rotvec(rotvec)


@op("as_rotvec", reads=QUAT, writes=VEC, result="array")
def _as_rotvec(rotation: Rotation, scipy_rotation: ScipyRotation) -> Pair:
    return rotation.as_rotvec, scipy_rotation.as_rotvec


@op("compose", reads=2 * QUAT, writes=QUAT, memory_bound=True, result="rotation")
def _compose(
    rotation: Rotation, rotation_b: Rotation, scipy_rotation: ScipyRotation, scipy_rotation_b: ScipyRotation
) -> Pair:
    return lambda: rotation * rotation_b, lambda: scipy_rotation * scipy_rotation_b


@op("inv", reads=QUAT, writes=QUAT, memory_bound=True, result="rotation")
def _inv(rotation: Rotation, scipy_rotation: ScipyRotation) -> Pair:
    return rotation.inv, scipy_rotation.inv


@op("apply", reads=QUAT + VEC, writes=VEC, memory_bound=True, result="array")
def _apply(rotation: Rotation, scipy_rotation: ScipyRotation, vectors: np.ndarray) -> Pair:
    return lambda: rotation.apply(vectors), lambda: scipy_rotation.apply(vectors)


@op("magnitude", reads=QUAT, writes=SCALAR, result="array")
def _magnitude(rotation: Rotation, scipy_rotation: ScipyRotation) -> Pair:
    return rotation.magnitude, scipy_rotation.magnitude


# -- Euler angles --------------------------------------------------------------------------


@op("from_euler ZYX", reads=VEC, writes=QUAT, result="rotation", large_target=5.0)
def _from_euler_zyx(euler_zyx: np.ndarray) -> Pair:
    return lambda: Rotation.from_euler("ZYX", euler_zyx), lambda: ScipyRotation.from_euler("ZYX", euler_zyx)


@op("from_euler ZXZ", reads=VEC, writes=QUAT, result="rotation", large_target=5.0)
def _from_euler_zxz(euler_zxz: np.ndarray) -> Pair:
    return lambda: Rotation.from_euler("ZXZ", euler_zxz), lambda: ScipyRotation.from_euler("ZXZ", euler_zxz)


@op("as_euler ZYX", reads=QUAT, writes=VEC, result="array", large_target=5.0)
def _as_euler_zyx(rotation: Rotation, scipy_rotation: ScipyRotation) -> Pair:
    return lambda: rotation.as_euler("ZYX"), lambda: scipy_rotation.as_euler("ZYX")


@op("as_euler ZXZ", reads=QUAT, writes=VEC, result="array", large_target=5.0)
def _as_euler_zxz(rotation: Rotation, scipy_rotation: ScipyRotation) -> Pair:
    return lambda: rotation.as_euler("ZXZ"), lambda: scipy_rotation.as_euler("ZXZ")


# -- interpolation --------------------------------------------------------------------------


@op("slerp", reads=2 * QUAT + SCALAR, writes=QUAT, result="rotation")
def _slerp(
    rotation: Rotation, rotation_b: Rotation, scipy_rotation: ScipyRotation, scipy_rotation_b: ScipyRotation, t: Any
) -> Pair:
    """One t per pair. scipy has no pairwise slerp: for one pair, the cost of building and
    calling its ``Slerp``; for a batch, the same great arc from rotation vectors."""
    from scipy.spatial.transform import Slerp as ScipySlerp

    from orientation import slerp

    if np.ndim(t) == 0:
        pair = ScipyRotation.concatenate([scipy_rotation, scipy_rotation_b])
        return lambda: slerp(rotation, rotation_b, t), lambda: ScipySlerp([0.0, 1.0], pair)(t)
    a, b = scipy_rotation, scipy_rotation_b
    return lambda: slerp(rotation, rotation_b, t), lambda: a * ScipyRotation.from_rotvec((a.inv() * b).as_rotvec() * t[:, None])


@op(f"Slerp {KEYS} keys", reads=SCALAR, writes=QUAT, result="rotation", single_target=None)
def _slerp_keys(keys: tuple[np.ndarray, np.ndarray], key_queries: Any) -> Pair:
    """Evaluation only (both interpolators are built once, outside the timing)."""
    from scipy.spatial.transform import Slerp as ScipySlerp

    from orientation import Slerp

    times, quats = keys
    ours = Slerp(times, Rotation.from_quat(quats))
    theirs = ScipySlerp(times, ScipyRotation.from_quat(quats, scalar_first=True))
    return lambda: ours(key_queries), lambda: theirs(key_queries)


@op(f"RotationSpline {KEYS} keys", reads=SCALAR, writes=QUAT, result="rotation", tol=1e-8, single_target=None)
def _spline_keys(keys: tuple[np.ndarray, np.ndarray], key_queries: Any) -> Pair:
    """Evaluation only; scipy solves for the knot rates to 1e-9, orientation to 1e-14."""
    from scipy.spatial.transform import RotationSpline as ScipySpline

    from orientation import RotationSpline

    times, quats = keys
    ours = RotationSpline(times, Rotation.from_quat(quats))
    theirs = ScipySpline(times, ScipyRotation.from_quat(quats, scalar_first=True))
    return lambda: ours(key_queries), lambda: theirs(key_queries)


# -- geometry, statistics, calculus -----------------------------------------------------------


@op("align_vectors", reads=2 * VEC, writes=SCALAR, result="rotation", tol=1e-12, single_target=None)
def _align(vectors: np.ndarray, vectors_b: np.ndarray) -> Pair:
    """One problem with N pairs (N = 1 is the exact one-pair case)."""
    return (
        lambda: Rotation.align_vectors(vectors_b, vectors)[0],
        lambda: ScipyRotation.align_vectors(vectors_b, vectors)[0],
    )


@op("mean", reads=QUAT, writes=SCALAR, result="rotation", tol=1e-12, single_target=None)
def _mean(rotation: Rotation, scipy_rotation: ScipyRotation) -> Pair:
    return rotation.mean, scipy_rotation.mean


@op("exp", reads=VEC, writes=QUAT, result="quaternion", single_target=None)
def _exp(rotvec: np.ndarray) -> Pair:
    from orientation import calculus

    return lambda: calculus.exp(rotvec), lambda: ScipyRotation.from_rotvec(rotvec).as_quat()


@op("log", reads=QUAT, writes=VEC, result="array", single_target=None)
def _log(quat: np.ndarray, quat_xyzw: np.ndarray) -> Pair:
    from orientation import calculus

    return lambda: calculus.log(quat), lambda: ScipyRotation.from_quat(quat_xyzw).as_rotvec()
