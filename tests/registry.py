"""The public operations, one entry each, for tests that run every operation the same way.

An entry names an operation and says how to call it on a batch of inputs built from the
edge bank: ``inputs(q)`` turns ``(n, 4)`` unit quaternions into the operation's
arguments (each an array or a facade whose first axis is the batch), and ``call`` maps
those arguments to the operation's results (an array, a tuple of arrays, or facades).
Row ``i`` of a batch call must equal the call on row ``i``: the single/batch parity test
(tests/test_single_batch.py) checks exactly that, bit for bit.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from orientation import (
    PoseSlerp, PoseSpline, Quaternion, RigidTransform, Rotation, calculus, conventions, geometry, lerp, nlerp,
    normalize_dual_quat, ops, pose_slerp, slerp,
)  # fmt: skip
from orientation.euler import EulerSequence

__all__ = ["Operation", "OPERATIONS", "SEQUENCES"]

_TAIT_BRYAN = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
_PROPER = ("xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
#: Every Euler sequence: 12 axis orders, extrinsic (lower case) and intrinsic (upper case).
SEQUENCES = tuple(s for base in _TAIT_BRYAN + _PROPER for s in (base, base.upper()))


@dataclass(frozen=True)
class Operation:
    name: str
    inputs: Callable[[np.ndarray], tuple[Any, ...]]
    call: Callable[..., Any]
    #: whether float32 inputs are meaningful (they are for every conversion)
    float32: bool = True
    kwargs: dict[str, Any] = field(default_factory=dict)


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


OPERATIONS: list[Operation] = [
    Operation("from_quat", lambda q: (q * 3.0,), lambda q: Rotation.from_quat(q)),
    Operation("from_quat_any_norm", lambda q: (q * np.geomspace(1e-200, 1e200, len(q))[:, None],),
              lambda q: Rotation.from_quat(q)),  # fmt: skip
    Operation("from_quat_xyzw", lambda q: (q,), lambda q: Rotation.from_quat(q, scalar_first=False)),
    Operation("as_quat", _rot, lambda r: r.as_quat()),
    Operation("as_quat_canonical_xyzw", _rot, lambda r: r.as_quat(canonical=True, scalar_first=False)),
    Operation("as_matrix", _rot, lambda r: r.as_matrix()),
    Operation("from_matrix", _matrices, lambda m: Rotation.from_matrix(m)),
    Operation("as_rotvec", _rot, lambda r: r.as_rotvec()),
    Operation("as_rotvec_degrees", _rot, lambda r: r.as_rotvec(degrees=True)),
    Operation("from_rotvec", _rotvecs, lambda v: Rotation.from_rotvec(v)),
    Operation("from_rotvec_large", lambda q: (_vectors(q),), lambda v: Rotation.from_rotvec(v)),
    Operation("as_axis_angle", _rot, lambda r: r.as_axis_angle()),
    Operation("from_axis_angle", lambda q: (q[:, 1:] + 1e-3, _times(q) * 7),
              lambda a, t: Rotation.from_axis_angle(a, t)),  # fmt: skip
    Operation("as_mrp", _rot, lambda r: r.as_mrp()),
    Operation("from_mrp", lambda q: (Rotation.from_quat(q).as_mrp() * 1.5,), lambda p: Rotation.from_mrp(p)),
    Operation("magnitude", _rot, lambda r: r.magnitude()),
    Operation("inv", _rot, lambda r: r.inv()),
    Operation("compose", _two, lambda r, s: r * s),
    # products off the unit sphere by more than the renormalising tolerance, in both dtypes
    Operation("quat_compose_renormalised", lambda q: (q * (1 + 2.0**-19), np.roll(q, 1, axis=0)), ops.quat_compose),
    Operation("apply", lambda q: (Rotation.from_quat(q), _vectors(q)), lambda r, v: r.apply(v)),
    Operation("apply_inverse", lambda q: (Rotation.from_quat(q), _vectors(q)), lambda r, v: r.apply(v, inverse=True)),
    Operation("angle_to", _two, lambda r, s: r.angle_to(s)),
    Operation("power", lambda q: (Rotation.from_quat(q), _times(q)), lambda r, t: r ** t),
    Operation("log", _rot, lambda r: r.log()),
    Operation("exp", _rotvecs, lambda v: Rotation.exp(v)),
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
    Operation("slerp", lambda q: (*_two(q), _times(q)), lambda a, b, t: slerp(a, b, t)),
    Operation("slerp_long", lambda q: (*_two(q), _times(q)), lambda a, b, t: slerp(a, b, t, path="long")),
    Operation("nlerp", lambda q: (*_two(q), _times(q)), lambda a, b, t: nlerp(a, b, t)),
    Operation("lerp", lambda q: (*_two(q), _times(q)), lambda a, b, t: lerp(a, b, t)),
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
    OPERATIONS.append(
        Operation(f"as_euler_{_seq}", _rot, lambda r, s=_seq: r.as_euler(s, gimbal="ignore"))
    )
    OPERATIONS.append(
        Operation(f"as_euler_{_seq}_degrees", _rot, lambda r, s=_seq: r.as_euler(s, degrees=True, gimbal="ignore"))
    )
    OPERATIONS.append(
        Operation(f"from_euler_{_seq}", lambda q, s=_seq: (Rotation.from_quat(q).as_euler(s, gimbal="ignore"),),
                  lambda a, s=_seq: Rotation.from_euler(s, a))  # fmt: skip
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
    Operation("align_vectors", _pairs, lambda a, b: Rotation.align_vectors(a, b)),
    Operation("mean", _sets, lambda r: r.mean(axis=-1)),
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


OPERATIONS += [
    Operation("pose_from_matrix", _pose_matrices, lambda m: _pose_arrays(RigidTransform.from_matrix(m))),
    Operation("pose_as_matrix", _poses, lambda p: p.as_matrix()),
    Operation("pose_from_components", lambda q: (_translations(q), Rotation.from_quat(q)),
              lambda t, r: _pose_arrays(RigidTransform.from_components(t, r))),  # fmt: skip
    Operation("pose_as_components", _poses, lambda p: p.as_components()),
    Operation("pose_from_translation", lambda q: (_translations(q),),
              lambda t: _pose_arrays(RigidTransform.from_translation(t))),  # fmt: skip
    Operation("pose_from_rotation", _rot, lambda r: _pose_arrays(RigidTransform.from_rotation(r))),
    Operation("pose_as_dual_quat", _poses, lambda p: p.as_dual_quat()),
    Operation("pose_as_dual_quat_xyzw_canonical", _poses, lambda p: p.as_dual_quat(scalar_first=False, canonical=True)),
    Operation("pose_from_dual_quat", lambda q: (_pose(q).as_dual_quat(),),
              lambda d: _pose_arrays(RigidTransform.from_dual_quat(d))),  # fmt: skip
    Operation("pose_from_dual_quat_xyzw_drifted", lambda q: (_pose(q).as_dual_quat(scalar_first=False) * 1.01 + 1e-3,),
              lambda d: _pose_arrays(RigidTransform.from_dual_quat(d, scalar_first=False, non_unit="normalize"))),
    Operation("normalize_dual_quat", lambda q: (_pose(q).as_dual_quat() * 1.01 + 1e-3,), normalize_dual_quat),
    Operation("pose_as_exp_coords", _poses, lambda p: p.as_exp_coords()),
    Operation("pose_from_exp_coords", lambda q: (_pose(q).as_exp_coords(),),
              lambda e: _pose_arrays(RigidTransform.from_exp_coords(e))),  # fmt: skip
    Operation("pose_compose", _pose_pair, lambda a, b: _pose_arrays(a * b)),
    Operation("pose_compose_rotation", lambda q: (_pose(q), Rotation.from_quat(np.roll(q, 1, axis=0))),
              lambda a, r: (_pose_arrays(a * r), _pose_arrays(r @ a))),  # fmt: skip
    Operation("pose_inv", _poses, lambda p: _pose_arrays(p.inv())),
    Operation("pose_power", lambda q: (_pose(q), _times(q) * 3), lambda p, s: _pose_arrays(p ** s)),
    Operation("pose_apply", lambda q: (_pose(q), _vectors(q)), lambda p, v: p.apply(v)),
    Operation("pose_apply_inverse", lambda q: (_pose(q), _vectors(q)), lambda p, v: p.apply(v, inverse=True)),
    Operation("pose_apply_vectors", lambda q: (_pose(q), _vectors(q)), lambda p, v: p.apply(v, translate=False)),
    Operation("pose_apply_vectors_inverse", lambda q: (_pose(q), _vectors(q)),
              lambda p, v: p.apply(v, translate=False, inverse=True)),  # fmt: skip
    Operation("pose_mean", _pose_sets, lambda p: _pose_arrays(p.mean(axis=-1))),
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
    Operation("se3_adjoint", _poses, calculus.se3_adjoint),
    Operation("se3_log", _poses, calculus.se3_log),
    Operation("twist_body", _pose_pair, lambda a, b: calculus.twist(a, b, 0.25)),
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
              lambda a, b: (_pose_arrays(RigidTransform.align_points(a, b)[0]), RigidTransform.align_points(a, b)[1])),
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
