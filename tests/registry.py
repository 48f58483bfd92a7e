"""The public operations, one entry each: the one table every per-operation test and the
benchmarks run from.

An entry names an operation and says how to call it on a batch of inputs built from the
edge bank: ``inputs(q)`` turns ``(n, 4)`` unit quaternions into the operation's
arguments (each an array or a facade whose first axis is the batch), and ``call`` maps
those arguments to the operation's results (an array, a tuple of arrays, or facades).
Row ``i`` of a batch call must equal the call on row ``i``: the single/batch parity test
(tests/test_single_batch.py) checks exactly that, bit for bit.

Optional facets say what else runs from the entry:

- ``accuracy``: :class:`Accuracy` cases, each an input set, the library call and the
  error measure against the mpmath oracle with its budget in eps
  (tests/test_accuracy.py, single and batch paths);
- ``scipy``: a :class:`Scipy` pair, the operation through ours and through
  ``scipy.spatial.transform``, with the bytes any implementation must read and write and
  the speed-ups asked for (``python -m benchmarks`` times it; tests/test_benchmarks_smoke.py
  checks the two agree);
- ``twin``: the functional function whose single-item path has a C twin in
  ``orientation._single`` (tests/test_single.py binds the two bit for bit).

Nothing here needs a test-only package: the benchmarks import this table, and the oracle
(mpmath) is imported only when an accuracy case measures an error. tests/test_registry.py
fails when a public operation has no entry.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial.transform import RigidTransform as ScipyTransform
from scipy.spatial.transform import Rotation as ScipyRotation

from orientation import (
    PoseSlerp, PoseSpline, Quaternion, RigidTransform, Rotation, RotationSpline, Slerp, Squad, calculus, conventions,
    geometry, lerp, nlerp,
    normalize_dual_quat, ops, pose_slerp, slerp,
)  # fmt: skip
from orientation.euler import EulerSequence
from orientation import functional as F
from orientation.functional import euler as functional_euler

from . import edge_cases

__all__ = ["Operation", "OPERATIONS", "SEQUENCES", "Accuracy", "Scipy", "BUDGET", "ROUND_TRIP_BUDGET",
           "QUAT", "MATRIX", "VEC", "SCALAR", "POSE", "POSE_MATRIX", "TWIST", "DUAL", "KEYS"]  # fmt: skip

_TAIT_BRYAN = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
_PROPER = ("xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
#: Every Euler sequence: 12 axis orders, extrinsic (lower case) and intrinsic (upper case).
SEQUENCES = tuple(s for base in _TAIT_BRYAN + _PROPER for s in (base, base.upper()))

EPS64 = float(np.finfo(np.float64).eps)

BUDGET = 4.0
"""Worst error allowed for one conversion, in eps (the foundation requirement)."""

ROUND_TRIP_BUDGET = 2 * BUDGET
"""A round trip is two conversions, each within :data:`BUDGET`."""

# Bytes per item of each float64 representation, for the benchmarks' copy limit.
QUAT, MATRIX, VEC, SCALAR = 32, 72, 24, 8
POSE, POSE_MATRIX, TWIST, DUAL = 56, 128, 48, 64  # quaternion + translation, 4x4, 6-vector, 8-vector
KEYS = 1_000  # key frames of the benchmarked interpolators

Pair = tuple[Callable[[], Any], Callable[[], Any]]


@dataclass(frozen=True)
class Accuracy:
    """One accuracy case: ``inputs() -> (arrays, labels)`` (rows of the bank in some
    representation); ``run(*arrays) -> (given, outputs)``, where ``given`` are the arrays
    the operation itself received (for an export, the stored quaternions) and ``outputs``
    its results; ``error(given_row, output_row)``, the error of one row in eps, at most
    ``budget``."""

    name: str
    inputs: Callable[[], tuple[tuple[np.ndarray, ...], list[str]]]
    run: Callable[..., tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]]
    error: Callable[..., float]
    budget: float = BUDGET


@dataclass(frozen=True)
class Scipy:
    """The operation through ours and through scipy.

    ``setup``'s parameters name inputs of ``benchmarks.ops.Inputs`` (built for a batch
    size N, each library in its own layout: our quaternions scalar-first, scipy's
    scalar-last); it returns two zero-argument callables, ours and scipy's, that perform
    the operation once. ``reads`` and ``writes`` are the bytes per item any
    implementation must read and write (float64), the copy limit of a memory-bound
    operation. ``result`` says how the two results are compared: ``"rotation"`` (``q ~
    -q``), ``"quaternion"`` (our ``(w, x, y, z)`` against scipy's ``(x, y, z, w)``, ``q ~
    -q``) or ``"array"`` (elementwise), to ``tol`` (64 eps unless the two libraries solve
    an iteration to different tolerances), or ``"transform"`` (rigid transforms, or a
    tuple of one and arrays, compared as 4x4 matrices) or ``"dual_quat"`` (both
    scalar-last, ``d ~ -d``). ``single_target`` and
    ``large_target`` are the speed-ups over scipy an issue asks for at N = 1 and
    N = 1 000 000 (``single_target=None``: the issue names none). ``label`` is the
    benchmark's row name (the entry's name unless given). ``group`` says which table
    times it: ``"rotation"`` (``python -m benchmarks``) or ``"pose"``
    (``python -m benchmarks.pose_bench``, ``RigidTransform`` against scipy's).
    """

    setup: Callable[..., Pair]
    reads: int
    writes: int
    result: str
    memory_bound: bool = False
    single_target: float | None = 4.0
    large_target: float | None = 3.0
    tol: float = 64 * EPS64
    label: str | None = None
    group: str = "rotation"

    def __post_init__(self) -> None:
        if self.result not in ("rotation", "quaternion", "array", "transform", "dual_quat"):
            raise ValueError(
                f"expected result 'rotation', 'quaternion', 'array', 'transform' or 'dual_quat', got {self.result!r}"
            )
        if self.group not in ("rotation", "pose"):
            raise ValueError(f"expected group 'rotation' or 'pose', got {self.group!r}")

    def build(self, inputs: Any) -> Pair:
        """``(ours, scipy)`` callables on ``inputs``, every input already built."""
        args = {name: getattr(inputs, name) for name in inspect.signature(self.setup).parameters}
        return self.setup(**args)


@dataclass(frozen=True)
class Operation:
    name: str
    inputs: Callable[[np.ndarray], tuple[Any, ...]]
    call: Callable[..., Any]
    #: whether float32 inputs are meaningful (they are for every conversion)
    float32: bool = True
    kwargs: dict[str, Any] = field(default_factory=dict)
    #: accuracy cases against the oracle (see :class:`Accuracy`)
    accuracy: tuple[Accuracy, ...] = ()
    #: the same operation through scipy, compared and benchmarked (see :class:`Scipy`)
    scipy: Scipy | None = None
    #: the functional function with a C twin of its single-item path
    twin: Callable[..., Any] | None = None


def _rot(q: np.ndarray) -> tuple[Any, ...]:
    return (Rotation.from_quat(q),)


def _two(q: np.ndarray) -> tuple[Any, ...]:
    return Rotation.from_quat(q), Rotation.from_quat(np.roll(q, 1, axis=0))


def _vectors(q: np.ndarray) -> np.ndarray:
    """Vectors of varied sizes and directions, one per row, derived from the bank."""
    scale = np.geomspace(1e-9, 1e6, len(q)).astype(q.dtype)
    return (q[:, 1:] + q[:, :1] * q[:, 2:3]) * scale[:, None]


def _rotvecs(q: np.ndarray) -> tuple[Any, ...]:
    return (Rotation.from_quat(q).as_rotvec(),)


def _matrices(q: np.ndarray) -> tuple[Any, ...]:
    m = Rotation.from_quat(q).as_matrix()
    # some off the rotation group, to reach the polar-decomposition path
    return (m * np.linspace(1.0, 1.001, len(q)).astype(q.dtype)[:, None, None],)


def _times(q: np.ndarray) -> np.ndarray:
    return np.linspace(-0.25, 1.25, len(q)).astype(q.dtype)


# -- accuracy: the bank in each representation, rounded from the oracle ---------------------


class _Oracle:
    """tests/oracle.py, imported on first use: only an accuracy case measuring an error
    needs mpmath, and the benchmarks import this table without it."""

    def __getattr__(self, name: str) -> Any:
        from . import oracle

        return getattr(oracle, name)


oracle = _Oracle()
_SEED = edge_cases.SEED + 1


@functools.cache
def bank() -> tuple[tuple[np.ndarray, ...], list[str]]:
    return (edge_cases.quaternions(),), edge_cases.labels()


@functools.cache
def matrices() -> tuple[tuple[np.ndarray, ...], list[str]]:
    """Correctly rounded matrices of the bank's rotations."""
    q, = bank()[0]
    m = np.array([[oracle.to_float(row) for row in oracle.quat_to_matrix(r)] for r in q])
    return (m,), bank()[1]


@functools.cache
def non_orthonormal_matrices() -> tuple[tuple[np.ndarray, ...], list[str]]:
    """Bank matrices plus noise of 8 eps (under the library's exactness threshold), 1e-9
    and 1e-3 (projected), and times 3 (a scaled rotation)."""
    (m,), names = matrices()
    g = np.random.default_rng(_SEED)
    parts, labels = [], []
    for size in (8 * EPS64, 1e-9, 1e-3):
        parts.append(m + size * g.standard_normal(m.shape))
        labels += [f"noise {size:.3g}/{n}" for n in names]
    parts.append(3.0 * m)
    labels += [f"times 3/{n}" for n in names]
    return (np.concatenate(parts),), labels


@functools.cache
def rotvecs() -> tuple[tuple[np.ndarray, ...], list[str]]:
    """Rotation vectors of the bank as written: angle in [0, pi] for ``w >= 0`` and in
    (pi, 2 pi] for ``w < 0`` (the same rotations, the long way round)."""
    q, = bank()[0]
    return (np.array([oracle.to_float(oracle.quat_to_rotvec(r, shortest=False)) for r in q]),), bank()[1]


@functools.cache
def axis_angles() -> tuple[tuple[np.ndarray, ...], list[str]]:
    """Unit axes and angles of the bank as written (angle in [0, 2 pi]), then the same
    with each axis scaled by a random power of ten in [1e-3, 1e3] and the angle negated
    with the axis (the same rotation)."""
    q, = bank()[0]
    axes, angles = [], []
    for r in q:
        axis, angle = oracle.quat_to_axis_angle(r, shortest=False)
        axes.append(oracle.to_float(axis))
        angles.append(float(angle))
    axes, angles = np.array(axes), np.array(angles)
    g = np.random.default_rng(_SEED)
    scale = 10.0 ** g.uniform(-3, 3, size=(len(q), 1))
    names = bank()[1]
    return (
        (np.concatenate([axes, -scale * axes]), np.concatenate([angles, -angles])),
        names + [f"scaled axis, negated/{n}" for n in names],
    )


@functools.cache
def mrps() -> tuple[tuple[np.ndarray, ...], list[str]]:
    """MRPs of the bank as written: norm at most 1 for ``w >= 0``, the shadow set
    (norm above 1, up to ~1e12 near ``w = -1``) for ``w < 0``; ``w = -1`` has no MRP."""
    q, = bank()[0]
    keep = [i for i, r in enumerate(q) if r[0] != -1.0]
    p = np.array([oracle.to_float(oracle.quat_to_mrp(q[i], shortest=False)) for i in keep])
    return (p,), [bank()[1][i] for i in keep]


@functools.cache
def quat_pairs() -> tuple[tuple[np.ndarray, ...], list[str]]:
    """Each bank quaternion with a shuffled partner, and with its own inverse."""
    q, = bank()[0]
    names = bank()[1]
    perm = np.random.default_rng(_SEED).permutation(len(q))
    inverse = q * np.array([1.0, -1.0, -1.0, -1.0])
    return (
        (np.concatenate([q, q]), np.concatenate([q[perm], inverse])),
        [f"{a} * {names[j]}" for a, j in zip(names, perm)] + [f"{a} * inverse" for a in names],
    )


@functools.cache
def quat_vectors() -> tuple[tuple[np.ndarray, ...], list[str]]:
    """Each bank rotation with a random vector, and with a basis vector."""
    q, = bank()[0]
    names = bank()[1]
    v = np.random.default_rng(_SEED).standard_normal(q.shape[:-1] + (3,))
    e = np.eye(3)[np.arange(len(q)) % 3]
    return (np.concatenate([q, q]), np.concatenate([v, e])), [f"{n} / random v" for n in names] + [
        f"{n} / e{i % 3}" for i, n in enumerate(names)
    ]


# -- accuracy: what the library is asked, and what its answers stand for --------------------


def _stored(q):
    """A rotation from quaternions, and the stored quaternions an export works on."""
    r = Rotation.from_quat(q)
    return r, r.as_quat()


def _as(method: str):
    def run(q):
        r, given = _stored(q)
        out = getattr(r, method)()
        return (given,), out if isinstance(out, tuple) else (out,)

    return run


def _from(method: str):
    def run(*args):
        return args, (getattr(Rotation, method)(*args).as_quat(),)

    return run


def _round_trip(export: str, build: str):
    def run(q):
        r, given = _stored(q)
        out = getattr(r, export)()
        back = getattr(Rotation, build)(*(out if isinstance(out, tuple) else (out,)))
        return (given,), (back.as_quat(),)

    return run


def _compose(p, q):
    (r1, a), (r2, b) = _stored(p), _stored(q)
    return (a, b), ((r1 * r2).as_quat(),)


def _apply(q, v):
    r, given = _stored(q)
    return (given, v), (r.apply(v),)


def _magnitude(q):
    r, given = _stored(q)
    return (given,), (r.magnitude(),)


def _rotation_error(exact: Callable, rotation: Callable) -> Callable[..., float]:
    """Error in eps between the exact rotation of the inputs and that of the outputs."""

    def error(given, out):
        return oracle.angle_in_eps(exact(*given), rotation(*out))

    return error


# the exact rotation (a quaternion of the oracle) each representation stands for
def _quat(q):
    return oracle.unit(q)


def _matrix_quat(m):
    return oracle.matrix_to_quat(np.asarray(m).reshape(3, 3).tolist())


def _rotvec_quat(v):
    return oracle.rotvec_to_quat(v)


def _axis_angle_quat(axis, angle):
    return oracle.axis_angle_to_quat(axis, angle)


def _mrp_quat(p):
    return oracle.mrp_to_quat(p)


def _product_quat(p, q):
    return oracle.multiply(oracle.unit(p), oracle.unit(q))


def _apply_error(given, out):
    """``|v_lib - R v| / |v|`` in eps."""
    q, v = given
    exact = oracle.rotate(q, v)
    return float(oracle.norm([oracle.mpf(a) - b for a, b in zip(out[0], exact)]) / oracle.norm([oracle.mpf(c) for c in v])) / EPS64


def _magnitude_error(given, out):
    return float(abs(oracle.mpf(out[0]) - oracle.rotation_angle(given[0]))) / EPS64


def _export(name: str, stands_for: Callable, build: str) -> tuple[Accuracy, ...]:
    """An export's cases: the conversion, and the round trip through ``build``."""
    return (
        Accuracy(name, bank, _as(name), _rotation_error(_quat, stands_for)),
        Accuracy(f"round trip/{name[3:]}", bank, _round_trip(name, build), _rotation_error(_quat, _quat), ROUND_TRIP_BUDGET),
    )


# -- scipy counterparts: ours and scipy's, on the benchmarks' inputs --------------------------


def _methods(name: str) -> Callable[..., Pair]:
    """The same zero-argument method of our rotation and of scipy's."""

    def setup(rotation: Rotation, scipy_rotation: ScipyRotation) -> Pair:
        return getattr(rotation, name), getattr(scipy_rotation, name)

    return setup


def _vs_from_quat(quat: np.ndarray, quat_xyzw: np.ndarray) -> Pair:
    return lambda: Rotation.from_quat(quat), lambda: ScipyRotation.from_quat(quat_xyzw)


def _vs_from_matrix(matrix: np.ndarray) -> Pair:
    return lambda: Rotation.from_matrix(matrix), lambda: ScipyRotation.from_matrix(matrix)


def _vs_from_rotvec(rotvec: np.ndarray) -> Pair:
    return lambda: Rotation.from_rotvec(rotvec), lambda: ScipyRotation.from_rotvec(rotvec)


def _vs_compose(
    rotation: Rotation, rotation_b: Rotation, scipy_rotation: ScipyRotation, scipy_rotation_b: ScipyRotation
) -> Pair:
    return lambda: rotation * rotation_b, lambda: scipy_rotation * scipy_rotation_b


def _vs_apply(rotation: Rotation, scipy_rotation: ScipyRotation, vectors: np.ndarray) -> Pair:
    return lambda: rotation.apply(vectors), lambda: scipy_rotation.apply(vectors)


def _vs_from_euler_zyx(euler_zyx: np.ndarray) -> Pair:
    return lambda: Rotation.from_euler("ZYX", euler_zyx), lambda: ScipyRotation.from_euler("ZYX", euler_zyx)


def _vs_from_euler_zxz(euler_zxz: np.ndarray) -> Pair:
    return lambda: Rotation.from_euler("ZXZ", euler_zxz), lambda: ScipyRotation.from_euler("ZXZ", euler_zxz)


#: the benchmarked Euler sequences, a Tait-Bryan and a proper one, with their angles' setups
_VS_FROM_EULER = {"ZYX": _vs_from_euler_zyx, "ZXZ": _vs_from_euler_zxz}


def _vs_as_euler(seq: str) -> Callable[..., Pair]:
    def setup(rotation: Rotation, scipy_rotation: ScipyRotation) -> Pair:
        return lambda: rotation.as_euler(seq), lambda: scipy_rotation.as_euler(seq)

    return setup


def _vs_slerp(
    rotation: Rotation, rotation_b: Rotation, scipy_rotation: ScipyRotation, scipy_rotation_b: ScipyRotation, t: Any
) -> Pair:
    """One t per pair. scipy has no pairwise slerp: for one pair, the cost of building and
    calling its ``Slerp``; for a batch, the same great arc from rotation vectors."""
    from scipy.spatial.transform import Slerp as ScipySlerp

    if np.ndim(t) == 0:
        pair = ScipyRotation.concatenate([scipy_rotation, scipy_rotation_b])
        return lambda: slerp(rotation, rotation_b, t), lambda: ScipySlerp([0.0, 1.0], pair)(t)
    a, b = scipy_rotation, scipy_rotation_b
    return lambda: slerp(rotation, rotation_b, t), lambda: a * ScipyRotation.from_rotvec((a.inv() * b).as_rotvec() * t[:, None])


def _vs_slerp_keys(keys: tuple[np.ndarray, np.ndarray], key_queries: Any) -> Pair:
    """Evaluation only (both interpolators are built once, outside the timing)."""
    from scipy.spatial.transform import Slerp as ScipySlerp

    times, quats = keys
    ours = Slerp(times, Rotation.from_quat(quats))
    theirs = ScipySlerp(times, ScipyRotation.from_quat(quats, scalar_first=True))
    return lambda: ours(key_queries), lambda: theirs(key_queries)


def _vs_spline_keys(keys: tuple[np.ndarray, np.ndarray], key_queries: Any) -> Pair:
    """Evaluation only; scipy solves for the knot rates to 1e-9, orientation to 1e-14."""
    from scipy.spatial.transform import RotationSpline as ScipySpline

    times, quats = keys
    ours = RotationSpline(times, Rotation.from_quat(quats))
    theirs = ScipySpline(times, ScipyRotation.from_quat(quats, scalar_first=True))
    return lambda: ours(key_queries), lambda: theirs(key_queries)


def _vs_align(vectors: np.ndarray, vectors_b: np.ndarray) -> Pair:
    """One problem with N pairs (N = 1 is the exact one-pair case)."""
    return (
        lambda: Rotation.align_vectors(vectors_b, vectors)[0],
        lambda: ScipyRotation.align_vectors(vectors_b, vectors)[0],
    )


def _vs_exp(rotvec: np.ndarray) -> Pair:
    return lambda: calculus.exp(rotvec), lambda: ScipyRotation.from_rotvec(rotvec).as_quat()


def _vs_log(quat: np.ndarray, quat_xyzw: np.ndarray) -> Pair:
    return lambda: calculus.log(quat), lambda: ScipyRotation.from_quat(quat_xyzw).as_rotvec()


@functools.cache
def _key_rotations() -> tuple[np.ndarray, Rotation]:
    """Seven key times, unevenly spaced, and seven key rotations."""
    g = np.random.default_rng(5)
    return np.cumsum(g.uniform(0.1, 1.0, 7)), Rotation.random(7, rng=g)


@functools.cache
def _interpolator(cls: type) -> Any:
    return cls(*_key_rotations())


def _key_times(q: np.ndarray) -> tuple[Any, ...]:
    """Query times strictly inside the key times, one per row."""
    times = _key_rotations()[0]
    return (np.linspace(times[0], times[-1], len(q) + 2)[1:-1].astype(q.dtype),)


OPERATIONS: list[Operation] = [
    Operation("from_quat", lambda q: (q * 3.0,), lambda q: Rotation.from_quat(q),
              accuracy=(Accuracy("from_quat", bank, _from("from_quat"), _rotation_error(_quat, _quat)),),
              scipy=Scipy(_vs_from_quat, reads=QUAT, writes=QUAT, memory_bound=True, result="rotation")),  # fmt: skip
    Operation("from_quat_any_norm", lambda q: (q * np.geomspace(1e-200, 1e200, len(q))[:, None],),
              lambda q: Rotation.from_quat(q)),  # fmt: skip
    Operation("from_quat_xyzw", lambda q: (q,), lambda q: Rotation.from_quat(q, scalar_first=False)),
    Operation("as_quat", _rot, lambda r: r.as_quat(),
              scipy=Scipy(_methods("as_quat"), reads=QUAT, writes=QUAT, memory_bound=True, result="quaternion")),
    Operation("as_quat_canonical_xyzw", _rot, lambda r: r.as_quat(canonical=True, scalar_first=False)),
    Operation("as_matrix", _rot, lambda r: r.as_matrix(), twin=ops.matrix_from_quat,
              accuracy=_export("as_matrix", _matrix_quat, "from_matrix"),
              scipy=Scipy(_methods("as_matrix"), reads=QUAT, writes=MATRIX, memory_bound=True, result="array")),
    Operation("from_matrix", _matrices, lambda m: Rotation.from_matrix(m),
              accuracy=(Accuracy("from_matrix", matrices, _from("from_matrix"), _rotation_error(_matrix_quat, _quat)),
                        Accuracy("from_matrix/non-orthonormal", non_orthonormal_matrices, _from("from_matrix"),
                                 _rotation_error(_matrix_quat, _quat))),
              scipy=Scipy(_vs_from_matrix, reads=MATRIX, writes=QUAT, result="rotation")),
    Operation("as_rotvec", _rot, lambda r: r.as_rotvec(), twin=ops.rotvec_from_quat,
              accuracy=_export("as_rotvec", _rotvec_quat, "from_rotvec"),
              scipy=Scipy(_methods("as_rotvec"), reads=QUAT, writes=VEC, result="array")),
    Operation("as_rotvec_degrees", _rot, lambda r: r.as_rotvec(degrees=True)),
    Operation("from_rotvec", _rotvecs, lambda v: Rotation.from_rotvec(v), twin=ops.quat_from_rotvec,
              accuracy=(Accuracy("from_rotvec", rotvecs, _from("from_rotvec"), _rotation_error(_rotvec_quat, _quat)),),
              scipy=Scipy(_vs_from_rotvec, reads=VEC, writes=QUAT, result="rotation")),
    Operation("from_rotvec_large", lambda q: (_vectors(q),), lambda v: Rotation.from_rotvec(v)),
    Operation("as_axis_angle", _rot, lambda r: r.as_axis_angle(), twin=ops.axis_angle_from_quat,
              accuracy=_export("as_axis_angle", _axis_angle_quat, "from_axis_angle")),
    Operation("from_axis_angle", lambda q: (q[:, 1:] + 1e-3, _times(q) * 7),
              lambda a, t: Rotation.from_axis_angle(a, t),
              accuracy=(Accuracy("from_axis_angle", axis_angles, _from("from_axis_angle"),
                                 _rotation_error(_axis_angle_quat, _quat)),)),  # fmt: skip
    Operation("as_mrp", _rot, lambda r: r.as_mrp(), accuracy=_export("as_mrp", _mrp_quat, "from_mrp")),
    Operation("from_mrp", lambda q: (Rotation.from_quat(q).as_mrp() * 1.5,), lambda p: Rotation.from_mrp(p),
              accuracy=(Accuracy("from_mrp", mrps, _from("from_mrp"), _rotation_error(_mrp_quat, _quat)),)),
    Operation("magnitude", _rot, lambda r: r.magnitude(), twin=ops.quat_angle,
              accuracy=(Accuracy("magnitude", bank, _magnitude, _magnitude_error),),
              scipy=Scipy(_methods("magnitude"), reads=QUAT, writes=SCALAR, result="array")),
    Operation("inv", _rot, lambda r: r.inv(),
              scipy=Scipy(_methods("inv"), reads=QUAT, writes=QUAT, memory_bound=True, result="rotation")),
    Operation("compose", _two, lambda r, s: r * s, twin=ops.quat_compose,
              accuracy=(Accuracy("compose", quat_pairs, _compose, _rotation_error(_product_quat, _quat)),),
              scipy=Scipy(_vs_compose, reads=2 * QUAT, writes=QUAT, memory_bound=True, result="rotation")),
    # products off the unit sphere by more than the renormalising tolerance, in both dtypes
    Operation("quat_compose_renormalised", lambda q: (q * (1 + 2.0**-19), np.roll(q, 1, axis=0)), ops.quat_compose,
              twin=ops.quat_compose),
    Operation("apply", lambda q: (Rotation.from_quat(q), _vectors(q)), lambda r, v: r.apply(v), twin=ops.quat_rotate,
              accuracy=(Accuracy("apply", quat_vectors, _apply, _apply_error),),
              scipy=Scipy(_vs_apply, reads=QUAT + VEC, writes=VEC, memory_bound=True, result="array")),
    Operation("apply_inverse", lambda q: (Rotation.from_quat(q), _vectors(q)), lambda r, v: r.apply(v, inverse=True)),
    Operation("angle_to", _two, lambda r, s: r.angle_to(s)),
    Operation("power", lambda q: (Rotation.from_quat(q), _times(q)), lambda r, t: r ** t),
    Operation("log", _rot, lambda r: r.log(),
              scipy=Scipy(_vs_log, reads=QUAT, writes=VEC, result="array", single_target=None)),
    Operation("exp", _rotvecs, lambda v: Rotation.exp(v),
              scipy=Scipy(_vs_exp, reads=VEC, writes=QUAT, result="quaternion", single_target=None)),
    Operation("distance_chordal_matrix", _two, lambda r, s: r.distance(s, "chordal_matrix")),
    Operation("distance_chordal_quaternion", _two, lambda r, s: r.distance(s, "chordal_quaternion")),
    Operation("distance_geodesic", _two, lambda r, s: r.distance(s)),
    Operation("swing_twist", lambda q: (Rotation.from_quat(q), q[:, 1:] + [0.5, 0.7, 0.3]), lambda r, a: r.swing_twist(a)),
    Operation("between", lambda q: (q[:, 1:] + 0.25, np.roll(q[:, 1:], 1, axis=0) - 0.125), lambda u, v: Rotation.between(u, v)),
    Operation("look_at", lambda q: (q[:, 1:] + 0.25, np.cross(q[:, 1:] + 0.25, [0.3, -0.5, 0.8])),
              lambda f, u: Rotation.look_at(f, u)),  # fmt: skip
    Operation("angular_velocity", _two, lambda r, s: r.angular_velocity(s, 0.25)),
    Operation("integrate", lambda q: (Rotation.from_quat(q), _vectors(q) * 1e-3),
              lambda r, w: r.integrate(w, 0.5)),  # fmt: skip
    Operation("slerp", lambda q: (*_two(q), _times(q)), lambda a, b, t: slerp(a, b, t), twin=F.quat_slerp,
              scipy=Scipy(_vs_slerp, reads=2 * QUAT + SCALAR, writes=QUAT, result="rotation")),
    Operation("slerp_long", lambda q: (*_two(q), _times(q)), lambda a, b, t: slerp(a, b, t, path="long")),
    Operation("nlerp", lambda q: (*_two(q), _times(q)), lambda a, b, t: nlerp(a, b, t)),
    Operation("lerp", lambda q: (*_two(q), _times(q)), lambda a, b, t: lerp(a, b, t)),
    Operation("slerp_keys", _key_times, lambda t: _interpolator(Slerp)(t), twin=F.slerp_keys,
              scipy=Scipy(_vs_slerp_keys, reads=SCALAR, writes=QUAT, result="rotation", single_target=None,
                          label=f"Slerp {KEYS} keys")),
    Operation("squad_keys", _key_times, lambda t: _interpolator(Squad)(t)),
    Operation("rotation_spline_keys", _key_times, lambda t: _interpolator(RotationSpline)(t),
              scipy=Scipy(_vs_spline_keys, reads=SCALAR, writes=QUAT, result="rotation", tol=1e-8, single_target=None,
                          label=f"RotationSpline {KEYS} keys")),
    Operation("left_jacobian", _rotvecs, calculus.left_jacobian),
    Operation("left_jacobian_inv", _rotvecs, calculus.left_jacobian_inv),
    Operation("right_jacobian", _rotvecs, calculus.right_jacobian),
    Operation("right_jacobian_inv", _rotvecs, calculus.right_jacobian_inv),
    Operation("quaternion_multiply", lambda q: (Quaternion.from_array(q * 2), Quaternion.from_array(np.roll(q, 1, 0))),
              lambda p, q: p * q),  # fmt: skip
    Operation("quaternion_exp", lambda q: (Quaternion.from_array(q * 2),), lambda p: p.exp()),
    Operation("quaternion_log", lambda q: (Quaternion.from_array(q * 2),), lambda p: p.log()),
    Operation("quaternion_inverse", lambda q: (Quaternion.from_array(q * 2),), lambda p: p.inverse()),
    Operation("quaternion_norm", lambda q: (Quaternion.from_array(q * 2),), lambda p: p.norm()),
    Operation("quaternion_power", lambda q: (Quaternion.from_array(q * 2),), lambda p: p ** 0.3),
    Operation("quaternion_polar", lambda q: (Quaternion.from_array(q * 2),), lambda p: p.polar()),
]

for _seq in SEQUENCES:
    _bench = _seq in _VS_FROM_EULER
    OPERATIONS.append(
        Operation(f"as_euler_{_seq}", _rot, lambda r, s=_seq: r.as_euler(s, gimbal="ignore"),
                  twin=functional_euler.euler_from_quat_one,
                  scipy=Scipy(_vs_as_euler(_seq), reads=QUAT, writes=VEC, result="array", large_target=5.0,
                              label=f"as_euler {_seq}") if _bench else None)  # fmt: skip
    )
    OPERATIONS.append(
        Operation(f"as_euler_{_seq}_degrees", _rot, lambda r, s=_seq: r.as_euler(s, degrees=True, gimbal="ignore"))
    )
    OPERATIONS.append(
        Operation(f"from_euler_{_seq}", lambda q, s=_seq: (Rotation.from_quat(q).as_euler(s, gimbal="ignore"),),
                  lambda a, s=_seq: Rotation.from_euler(s, a), twin=functional_euler.quat_from_euler_one,
                  scipy=Scipy(_VS_FROM_EULER[_seq], reads=VEC, writes=QUAT, result="rotation", large_target=5.0,
                              label=f"from_euler {_seq}") if _bench else None)  # fmt: skip
    )
    OPERATIONS.append(Operation(f"gimbal_lock_{_seq}", _rot, lambda r, s=_seq: r.gimbal_lock(s)))

def _pairs(q: np.ndarray) -> tuple[Any, ...]:
    """Five vector pairs a problem, one problem a row: b, and a = R b slightly perturbed."""
    g = np.random.default_rng(len(q))
    b = g.standard_normal((len(q), 5, 3)).astype(q.dtype)
    a = Rotation.from_quat(q)[:, None].apply(b) + (1e-3 * g.standard_normal(b.shape)).astype(q.dtype)
    return a, b


def _sets(q: np.ndarray) -> tuple[Any, ...]:
    """Three rotations a set, one set a row: each row's rotation and two near it."""
    r = Rotation.from_quat(q)
    near = Rotation.from_rotvec(np.array([[0.0, 0.0, 0.0], [0.1, -0.2, 0.05], [-0.3, 0.1, 0.2]], q.dtype))
    return (r[:, None] * near,)


OPERATIONS += [
    Operation("align_vectors", _pairs, lambda a, b: Rotation.align_vectors(a, b),
              scipy=Scipy(_vs_align, reads=2 * VEC, writes=SCALAR, result="rotation", tol=1e-12, single_target=None)),
    Operation("mean", _sets, lambda r: r.mean(axis=-1),
              scipy=Scipy(_methods("mean"), reads=QUAT, writes=SCALAR, result="rotation", tol=1e-12, single_target=None)),
    Operation("mean_weighted", _sets, lambda r: r.mean([1.0, 2.0, 0.5], axis=-1)),
    Operation("mean_geodesic", _sets, lambda r: r.mean(axis=-1, method="geodesic")),
    Operation("as_euler_hint", lambda q: (Rotation.from_quat(q), np.roll(q[:, :3], 1, 0) * 3),
              lambda r, h: r.as_euler("ZYX", hint=h)),  # fmt: skip
]

_DAVENPORT_AXES = np.array([[1.0, 0.0, 0.0], [0.0, 0.6, 0.8], [1.0, 0.0, 0.0]])
OPERATIONS += [
    Operation("as_davenport", _rot, lambda r: r.as_davenport(_DAVENPORT_AXES, "intrinsic", gimbal="ignore")),
    Operation("from_davenport", lambda q: (Rotation.from_quat(q).as_euler("xyz", gimbal="ignore"),),
              lambda a: Rotation.from_davenport(_DAVENPORT_AXES, "extrinsic", a)),  # fmt: skip
    Operation("as_euler_sequence_object", _rot, lambda r: r.as_euler(EulerSequence("ZYX", "intrinsic"), gimbal="ignore")),
]


def _quaternion(q: np.ndarray) -> tuple[Any, ...]:
    return (Quaternion.from_array(q * 2),)


def _quaternions(q: np.ndarray) -> tuple[Any, ...]:
    return Quaternion.from_array(q * 2), Quaternion.from_array(np.roll(q, 1, 0))


def _basis(q: np.ndarray) -> tuple[Any, ...]:
    """The images of the first two body axes, the second skewed towards the first."""
    m = Rotation.from_quat(q).as_matrix()
    return m[..., 0], m[..., 1] + 0.25 * m[..., 0]


def _euler_rates(q: np.ndarray) -> tuple[Any, ...]:
    """ZYX angles of each rotation, and a turn rate of varied size."""
    return Rotation.from_quat(q).as_euler("ZYX", gimbal="ignore"), _vectors(q)


OPERATIONS += [
    Operation("quaternion_from_array", lambda q: (q * 2,), lambda a: Quaternion.from_array(a)),
    Operation("quaternion_from_scalar_vector", lambda q: (q[:, 0] * 2, q[:, 1:]),
              lambda w, v: Quaternion.from_scalar_vector(w, v)),  # fmt: skip
    Operation("quaternion_add", _quaternions, lambda p, q: p + q),
    Operation("quaternion_subtract", _quaternions, lambda p, q: p - q),
    Operation("quaternion_negate", _quaternion, lambda p: -p),
    Operation("quaternion_scale", _quaternion, lambda p: 2.5 * p),
    Operation("quaternion_divide", _quaternions, lambda p, q: p / q),
    Operation("quaternion_conjugate", _quaternion, lambda p: p.conjugate()),
    Operation("quaternion_dot", _quaternions, lambda p, q: p.dot(q)),
    Operation("quaternion_normalized", _quaternion, lambda p: p.normalized()),
    Operation("quaternion_equal", _quaternions, lambda p, q: (p == q, p == p)),
    Operation("as_quaternion", _rot, lambda r: r.as_quaternion()),
    Operation("from_basis", _basis, lambda x, y: Rotation.from_basis(x, y)),
    Operation("matrix_residual", _matrices, ops.matrix_residual),
    Operation("from_6d_columns", lambda q: (Rotation.from_quat(q).as_6d("columns") * 1.5,),
              lambda x: Rotation.from_6d(x, "columns")),  # fmt: skip
    Operation("from_6d_rows", lambda q: (Rotation.from_quat(q).as_6d("rows"),), lambda x: Rotation.from_6d(x, "rows")),
    Operation("as_6d_rows", _rot, lambda r: r.as_6d("rows")),
    Operation("from_procrustes", _matrices, lambda m: Rotation.from_procrustes(m)),
    Operation("quat_largest_positive", lambda q: (q * 0.5,), F.quat_largest_positive),
    Operation("hat", lambda q: (_vectors(q),), F.hat),
    Operation("vee", lambda q: (F.hat(_vectors(q)) + _matrices(q)[0],), F.vee),
    Operation("angular_velocity_from_euler_rates", _euler_rates,
              lambda a, w: F.angular_velocity_from_euler_rates(a, w, "ZYX")),  # fmt: skip
    Operation("euler_rates_from_angular_velocity", _euler_rates,
              lambda a, w: F.euler_rates_from_angular_velocity(a, w, "ZYX", gimbal="ignore")),  # fmt: skip
    # the reduced rotations only: the chosen indices are over the batch flattened, not per row
    Operation("group_reduce", lambda q: (q,), lambda q: F.group_reduce(q, np.eye(4), np.array([[1.0, 0, 0, 0], [0.5] * 4]))[0]),
    Operation("interpolate_euler", lambda q: (_euler_rates(q)[0], np.roll(_euler_rates(q)[0], 1, 0), _times(q)),
              lambda a, b, t: F.interpolate_euler(a, b, t)),  # fmt: skip
]

# -- rigid transforms -----------------------------------------------------------------------


def _translations(q: np.ndarray) -> np.ndarray:
    """Translations from 1e-9 to 1e9, one per row, in varied directions."""
    scale = np.geomspace(1e-9, 1e9, len(q)).astype(q.dtype)
    return (np.roll(q[:, 1:], 1, axis=0) - 0.5 * q[:, :3]) * scale[:, None]


def _pose(q: np.ndarray) -> RigidTransform:
    return RigidTransform.from_components(_translations(q), Rotation.from_quat(q))


def _pose_arrays(p: RigidTransform) -> tuple[np.ndarray, np.ndarray]:
    """A transform as its stored arrays: (unit quaternions, translations)."""
    return p.rotation.as_quat(), p.translation


def _poses(q: np.ndarray) -> tuple[Any, ...]:
    return (_pose(q),)


def _pose_pair(q: np.ndarray) -> tuple[Any, ...]:
    a = _pose(q)
    return a, RigidTransform.from_components(np.roll(_translations(q), 3, axis=0), Rotation.from_quat(np.roll(q, 1, axis=0)))


def _pose_matrices(q: np.ndarray) -> tuple[Any, ...]:
    m = _pose(q).as_matrix()
    # some rotation blocks off the rotation group, to reach the polar-decomposition path
    m[:, :3, :3] *= np.linspace(1.0, 1.001, len(q)).astype(q.dtype)[:, None, None]
    return (m,)


def _pose_sets(q: np.ndarray) -> tuple[Any, ...]:
    """Three transforms a set, one set a row: each row's transform and two near it."""
    near = RigidTransform.from_exp_coords(np.array([[0.0] * 6, [0.1, -0.2, 0.05, 1.0, 0.0, 2.0],
                                                    [-0.3, 0.1, 0.2, -0.5, 0.25, 0.0]], q.dtype))  # fmt: skip
    return (_pose(q)[:, None] * near,)


def _pose_pair_scipy(name: str) -> Callable[..., Pair]:
    """The same method through both classes, on the first transforms (``"compose"``: the product of both)."""

    def setup(pose: RigidTransform, pose_b: RigidTransform, scipy_pose: Any, scipy_pose_b: Any) -> Pair:
        if name == "compose":
            return lambda: pose * pose_b, lambda: scipy_pose * scipy_pose_b
        return getattr(pose, name), getattr(scipy_pose, name)

    return setup


def _vs_pose_from_matrix(pose_matrix: np.ndarray) -> Pair:
    return lambda: RigidTransform.from_matrix(pose_matrix), lambda: ScipyTransform.from_matrix(pose_matrix)


def _vs_pose_from_components(translation: np.ndarray, rotation: Rotation, scipy_rotation: Any) -> Pair:
    return (lambda: RigidTransform.from_components(translation, rotation),
            lambda: ScipyTransform.from_components(translation, scipy_rotation))  # fmt: skip


def _vs_pose_apply(pose: RigidTransform, scipy_pose: Any, vectors: np.ndarray) -> Pair:
    return lambda: pose.apply(vectors), lambda: scipy_pose.apply(vectors)


def _vs_pose_from_exp_coords(pose_twist: np.ndarray) -> Pair:
    return lambda: RigidTransform.from_exp_coords(pose_twist), lambda: ScipyTransform.from_exp_coords(pose_twist)


def _vs_pose_from_dual_quat(pose_dual_xyzw: np.ndarray) -> Pair:
    return (lambda: RigidTransform.from_dual_quat(pose_dual_xyzw, scalar_first=False),
            lambda: ScipyTransform.from_dual_quat(pose_dual_xyzw))  # fmt: skip


def _vs_pose_as_dual_quat(pose: RigidTransform, scipy_pose: Any) -> Pair:
    return lambda: pose.as_dual_quat(scalar_first=False), scipy_pose.as_dual_quat


def _vs_twist(pose: RigidTransform, pose_b: RigidTransform, scipy_pose: Any, scipy_pose_b: Any) -> Pair:
    """The body twist from one pose to the next over 0.01 s, as a scipy user writes it."""
    return (lambda: calculus.twist(pose, pose_b, 0.01),
            lambda: (scipy_pose.inv() * scipy_pose_b).as_exp_coords() / 0.01)  # fmt: skip


def _vs_align_points(cloud_a: np.ndarray, cloud_b: np.ndarray) -> Pair:
    """One problem of N point pairs; scipy's way: centroids, align_vectors on the centred sets, t."""

    def kabsch() -> tuple[Any, float]:
        ca, cb = cloud_a.mean(axis=0), cloud_b.mean(axis=0)
        r, rssd = ScipyRotation.align_vectors(cloud_a - ca, cloud_b - cb)
        return ScipyTransform.from_components(ca - r.apply(cb), r), rssd / np.sqrt(len(cloud_a))

    return lambda: RigidTransform.align_points(cloud_a, cloud_b), kabsch


def _pose_scipy(setup: Callable[..., Pair], reads: int, writes: int, result: str = "transform", **more: Any) -> Scipy:
    return Scipy(setup, reads=reads, writes=writes, result=result, group="pose", single_target=None,
                 large_target=None, **more)  # fmt: skip


OPERATIONS += [
    Operation("pose_from_matrix", _pose_matrices, lambda m: _pose_arrays(RigidTransform.from_matrix(m)),
              scipy=_pose_scipy(_vs_pose_from_matrix, POSE_MATRIX, POSE, label="from_matrix")),
    Operation("pose_as_matrix", _poses, lambda p: p.as_matrix(),
              scipy=_pose_scipy(_pose_pair_scipy("as_matrix"), POSE, POSE_MATRIX, "array", label="as_matrix")),
    Operation("pose_from_components", lambda q: (_translations(q), Rotation.from_quat(q)),
              lambda t, r: _pose_arrays(RigidTransform.from_components(t, r)),
              scipy=_pose_scipy(_vs_pose_from_components, POSE, POSE, label="from_components")),  # fmt: skip
    Operation("pose_as_components", _poses, lambda p: p.as_components()),
    Operation("pose_from_translation", lambda q: (_translations(q),),
              lambda t: _pose_arrays(RigidTransform.from_translation(t))),  # fmt: skip
    Operation("pose_from_rotation", _rot, lambda r: _pose_arrays(RigidTransform.from_rotation(r))),
    Operation("pose_as_dual_quat", _poses, lambda p: p.as_dual_quat(),
              scipy=_pose_scipy(_vs_pose_as_dual_quat, POSE, DUAL, "dual_quat", label="as_dual_quat")),
    Operation("pose_as_dual_quat_xyzw_canonical", _poses, lambda p: p.as_dual_quat(scalar_first=False, canonical=True)),
    Operation("pose_from_dual_quat", lambda q: (_pose(q).as_dual_quat(),),
              lambda d: _pose_arrays(RigidTransform.from_dual_quat(d)),
              scipy=_pose_scipy(_vs_pose_from_dual_quat, DUAL, POSE, label="from_dual_quat")),  # fmt: skip
    Operation("pose_from_dual_quat_xyzw_drifted", lambda q: (_pose(q).as_dual_quat(scalar_first=False) * 1.01 + 1e-3,),
              lambda d: _pose_arrays(RigidTransform.from_dual_quat(d, scalar_first=False, non_unit="normalize"))),
    Operation("normalize_dual_quat", lambda q: (_pose(q).as_dual_quat() * 1.01 + 1e-3,), normalize_dual_quat),
    Operation("pose_as_exp_coords", _poses, lambda p: p.as_exp_coords(),
              scipy=_pose_scipy(_pose_pair_scipy("as_exp_coords"), POSE, TWIST, "array", tol=1e-12, label="as_exp_coords")),
    Operation("pose_from_exp_coords", lambda q: (_pose(q).as_exp_coords(),),
              lambda e: _pose_arrays(RigidTransform.from_exp_coords(e)),
              scipy=_pose_scipy(_vs_pose_from_exp_coords, TWIST, POSE, label="from_exp_coords")),  # fmt: skip
    Operation("pose_compose", _pose_pair, lambda a, b: _pose_arrays(a * b),
              scipy=_pose_scipy(_pose_pair_scipy("compose"), 2 * POSE, POSE, label="compose")),
    Operation("pose_compose_rotation", lambda q: (_pose(q), Rotation.from_quat(np.roll(q, 1, axis=0))),
              lambda a, r: (_pose_arrays(a * r), _pose_arrays(r @ a))),  # fmt: skip
    Operation("pose_inv", _poses, lambda p: _pose_arrays(p.inv()),
              scipy=_pose_scipy(_pose_pair_scipy("inv"), POSE, POSE, label="inv")),
    Operation("pose_power", lambda q: (_pose(q), _times(q) * 3), lambda p, s: _pose_arrays(p ** s)),
    Operation("pose_apply", lambda q: (_pose(q), _vectors(q)), lambda p, v: p.apply(v),
              scipy=_pose_scipy(_vs_pose_apply, POSE + VEC, VEC, "array", label="apply")),
    Operation("pose_apply_inverse", lambda q: (_pose(q), _vectors(q)), lambda p, v: p.apply(v, inverse=True)),
    Operation("pose_apply_vectors", lambda q: (_pose(q), _vectors(q)), lambda p, v: p.apply(v, translate=False)),
    Operation("pose_apply_vectors_inverse", lambda q: (_pose(q), _vectors(q)),
              lambda p, v: p.apply(v, translate=False, inverse=True)),  # fmt: skip
    Operation("pose_mean", _pose_sets, lambda p: _pose_arrays(p.mean(axis=-1)),
              scipy=_pose_scipy(_pose_pair_scipy("mean"), POSE, POSE, tol=1e-12, label="mean")),
    Operation("pose_mean_weighted", _pose_sets, lambda p: _pose_arrays(p.mean([1.0, 2.0, 0.5], axis=-1))),
    Operation("pose_angle_to", _pose_pair, lambda a, b: a.angle_to(b)),
    Operation("pose_translation_distance", _pose_pair, lambda a, b: a.translation_distance(b)),
    Operation("pose_distance", _pose_pair, lambda a, b: a.distance(b, 0.25)),
    Operation("pose_approx_equal", _pose_pair, lambda a, b: (a.approx_equal(b), a.approx_equal(a), a == b)),
    Operation("pose_slerp", lambda q: (*_pose_pair(q), _times(q)), lambda a, b, t: _pose_arrays(pose_slerp(a, b, t))),
    Operation("pose_slerp_screw", lambda q: (*_pose_pair(q), _times(q)),
              lambda a, b, t: _pose_arrays(pose_slerp(a, b, t, path="screw"))),  # fmt: skip
]

def _key_frames(path: str) -> PoseSlerp:
    """Five key poses, unevenly spaced, extrapolated beyond both ends."""
    poses = RigidTransform.from_exp_coords(np.random.default_rng(7).standard_normal((5, 6)) * 2.0)
    return PoseSlerp([0.0, 0.3, 1.0, 1.1, 2.0], poses, path=path, extrapolate=True)


OPERATIONS += [
    Operation(f"pose_slerp_keys_{path}", lambda q: (np.linspace(-0.5, 2.5, len(q)).astype(q.dtype),),
              lambda x, path=path: _pose_arrays(_key_frames(path)(x)))
    for path in ("decoupled", "screw")
]  # fmt: skip

# -- SE(3) calculus ------------------------------------------------------------------------


def _twist_inputs(q: np.ndarray) -> tuple[Any, ...]:
    return (_pose(q).as_exp_coords(),)


OPERATIONS += [
    Operation(f"se3_{name}", _twist_inputs, getattr(calculus, f"se3_{name}"))
    for name in ("left_jacobian", "right_jacobian", "left_jacobian_inv", "right_jacobian_inv", "hat")
] + [
    Operation("se3_vee", lambda q: (calculus.se3_hat(_twist_inputs(q)[0]),), calculus.se3_vee),
    Operation("se3_adjoint", _poses, calculus.se3_adjoint),
    Operation("se3_log", _poses, calculus.se3_log),
    Operation("twist_body", _pose_pair, lambda a, b: calculus.twist(a, b, 0.25),
              scipy=_pose_scipy(_vs_twist, 2 * POSE, TWIST, "array", tol=1e-9, label="twist")),
    Operation("twist_spatial", _pose_pair, lambda a, b: calculus.twist(a, b, 0.25, "spatial")),
    Operation("integrate_twist", lambda q: (_pose(q), np.roll(_pose(q).as_exp_coords(), 1, axis=0)),
              lambda p, xi: _pose_arrays(calculus.integrate_twist(p, xi, 0.5))),  # fmt: skip
    Operation("integrate_twist_spatial", lambda q: (_pose(q), np.roll(_pose(q).as_exp_coords(), 1, axis=0)),
              lambda p, xi: _pose_arrays(calculus.integrate_twist(p, xi, 0.5, "spatial"))),  # fmt: skip
]  # fmt: skip


def _point_sets(q: np.ndarray) -> tuple[Any, ...]:
    """Six point pairs a problem, one problem a row: b, and a = T b slightly perturbed."""
    g = np.random.default_rng(len(q) + 1)
    b = (g.standard_normal((len(q), 6, 3)) * 3.0 + 10.0).astype(q.dtype)
    # translations of moderate size: at 1e9 a float32 set of spread 3 is one point
    pose = RigidTransform.from_components(np.roll(q[:, 1:], 1, axis=0) * 5.0, Rotation.from_quat(q))
    a = pose[:, None].apply(b) + (1e-3 * g.standard_normal(b.shape)).astype(q.dtype)
    return a, b


OPERATIONS += [
    Operation("pose_align_points", _point_sets,
              lambda a, b: (_pose_arrays(RigidTransform.align_points(a, b)[0]), RigidTransform.align_points(a, b)[1]),
              scipy=_pose_scipy(_vs_align_points, 2 * VEC, SCALAR, tol=1e-12, label="align_points")),
    Operation("pose_align_points_scaled", _point_sets,
              lambda a, b: (lambda r: (_pose_arrays(r[0]), r[1], r[2]))(RigidTransform.align_points(a, b, scale=True))),
]  # fmt: skip


def _pose_spline() -> PoseSpline:
    """Six key poses, unevenly spaced, extrapolated beyond both ends."""
    poses = RigidTransform.from_exp_coords(np.random.default_rng(8).standard_normal((6, 6)) * 1.5)
    return PoseSpline([0.0, 0.3, 1.0, 1.1, 2.0, 2.2], poses, extrapolate=True)


def _spline_times(q: np.ndarray) -> tuple[Any, ...]:
    return (np.linspace(-0.5, 2.7, len(q)).astype(q.dtype),)


OPERATIONS += [Operation("pose_spline", _spline_times, lambda x: _pose_arrays(_pose_spline()(x)))] + [
    Operation(f"pose_spline_rates_{order}_{frame}", _spline_times,
              lambda x, order=order, frame=frame: _pose_spline()(x, order, frame=frame))
    for order in (1, 2) for frame in ("body", "spatial", "world")
]  # fmt: skip

# -- pose conventions -----------------------------------------------------------------------

OPERATIONS += [
    Operation("convert_pose_ros_unreal", _poses,
              lambda p: _pose_arrays(conventions.convert_pose(p, from_="ros", to="unreal"))),
    Operation("convert_pose_array_unity_mujoco", lambda q: (conventions.UNITY.pose_to_array(_pose(q)),),
              lambda v: conventions.convert_pose_array(v, from_="unity", to="mujoco")),
    Operation("convert_camera_opengl_opencv", _poses,
              lambda p: _pose_arrays(conventions.convert_camera(p, from_="opengl", to="opencv",
                                                                to_direction="world_to_camera"))),
]  # fmt: skip
