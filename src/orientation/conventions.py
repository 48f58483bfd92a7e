"""Named conventions of real tools: axes, Euler angles and quaternions, side by side.

Each :class:`Convention` states separately what a tool means by its numbers:

* ``axes``: the physical direction (forward, back, left, right, up, down) of its +x, +y
  and +z, and so its handedness;
* ``sequence``: its Euler sequence on its own raw coordinates, in scipy's notation
  (upper case = intrinsic, lower case = extrinsic), with ``order`` and ``signs`` saying
  how the angles it stores (``angle_names``, in storage order) feed that sequence;
* ``degrees``: its angle unit;
* ``meaning``: whether its matrices are active (alibi: they move vectors, body to world)
  or passive (alias: they re-express a fixed vector, world to body);
* ``quat_order``, ``quat_product``, ``quat_meaning``: its quaternion layout, product
  (Hamilton ``ij = k`` or JPL ``ij = -k``) and meaning;
* ``length_unit``: metres per unit of its positions (Unreal's centimetres are 0.01);
* ``sources``: where each fact was read, and ``status``: how it was checked.

Poses (:class:`~orientation.RigidTransform`) convert between tools as rotations do, with
their translations mapped to the other tool's axes and units (:func:`convert_pose`; a
tool's pose as numbers is its position then its quaternion, :meth:`Convention.pose_from_array`).
Camera frames are a separate question, the axes of the camera body itself (OpenCV
x right, y down, z forward; OpenGL x right, y up, looking down -z), and so is the direction
of a camera pose: ``"camera_to_world"`` (``T_world_camera``, the camera's pose) or
``"world_to_camera"`` (``T_camera_world``, extrinsics, a view matrix); both are arguments
of :func:`convert_camera`.

``Rotation.from_euler(conventions.UNITY, angles)`` and ``convert_euler(angles,
from_="unity", to="ros")`` both go through :meth:`Convention.to_rotation`, which gives the
active rotation of the tool's raw coordinates; a passive tool's matrix is the transpose
of that rotation's. Conversions between tools map each tool's axes onto the same physical
directions, so the identity of one tool is the identity of the other, and a left-handed
tool's rotations are conjugated by a reflection. The full table with sources is
``docs/conventions.md`` (also :func:`table`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import as_array
from .functional.quaternion import quat_multiply
from .pose import RigidTransform
from .rotation import Rotation

__all__ = [
    "Convention", "get", "names", "describe", "table", "convert_rotation", "convert_euler", "convert_quat",
    "hamilton_to_jpl", "jpl_to_hamilton", "jpl_multiply", "active_to_passive", "passive_to_active",
    "convert_pose", "convert_pose_array", "CAMERA_AXES", "camera_axes_change", "convert_camera",
    "AEROSPACE", "ROS", "URDF", "SDF", "PYBULLET", "MATLAB_EUL2ROTM", "MATLAB_ANGLE2DCM", "EIGEN", "MUJOCO",
    "UNITY", "UNREAL", "GODOT", "BLENDER", "THREEJS", "PANDA3D", "DIRECTXMATH", "GLTF", "LECTURE",
    "GOLDSTEIN", "BUNGE", "JPL",
]  # fmt: skip

_DIRECTIONS = {
    "forward": (1, 0, 0), "back": (-1, 0, 0),
    "left": (0, 1, 0), "right": (0, -1, 0),
    "up": (0, 0, 1), "down": (0, 0, -1),
}  # fmt: skip
_STATUSES = ("tool", "documentation", "unconfirmed")
_WXYZ_FROM = {"wxyz": [0, 1, 2, 3], "xyzw": [3, 0, 1, 2]}
_TO_LAYOUT = {"wxyz": [0, 1, 2, 3], "xyzw": [1, 2, 3, 0]}


@dataclass(frozen=True, repr=False)
class Convention:
    """One tool's convention for orientations; see the module docstring for the fields.

    Parameters
    ----------
    name : str
        Registry key, lower case (``"unity"``).
    title : str
        The tool and the API the facts are about.
    axes : tuple of 3 str, or None
        Physical direction of the tool's +x, +y, +z, each one of forward, back, left,
        right, up, down. ``None`` for a purely mathematical convention (Eigen, Goldstein):
        converting to or from it keeps the other tool's coordinates.
    world : str
        The tool's world frame in words (``"ENU"``, ``"NED"``, ``"x right, y up, z forward"``).
    sequence : str or None
        Euler sequence on the tool's raw coordinates in scipy notation, or ``None``.
    angle_names : tuple of 3 str
        The tool's names of its angles, in the order it stores them.
    order : tuple of 3 int
        ``order[k]`` is the storage index of the angle applied ``k``-th in ``sequence``.
    signs : tuple of 3 int
        Per stored angle, ``-1`` where the tool's positive sense is the opposite of the
        right-hand rule on its raw coordinates (Unreal's pitch and roll).
    degrees : bool
        Whether the tool's angles are degrees.
    meaning : {"active", "passive"}
        Whether the tool's matrix for the angles is the rotation (active) or its transpose.
    quat_order : {"wxyz", "xyzw"} or None
        Component layout of the tool's quaternions, ``None`` if it has none.
    quat_product : {"hamilton", "jpl"}
    quat_meaning : {"active", "passive"}
    sources : tuple of str
        URLs the facts were read from.
    status : {"tool", "documentation", "unconfirmed"}
        ``"tool"``: checked against the tool's own code in ``tests/test_conventions.py``;
        ``"documentation"``: read in its documentation; ``"unconfirmed"``: some field rests
        on secondary sources, see ``notes``.
    notes : str
        Traps and unconfirmed points.
    length_unit : float
        Metres per unit of the tool's positions (1 for metres, 0.01 for Unreal's cm).
    """

    name: str
    title: str
    axes: tuple[str, str, str] | None
    world: str
    sequence: str | None
    angle_names: tuple[str, ...] = ()
    order: tuple[int, int, int] = (0, 1, 2)
    signs: tuple[int, int, int] = (1, 1, 1)
    degrees: bool = False
    meaning: str = "active"
    quat_order: str | None = "wxyz"
    quat_product: str = "hamilton"
    quat_meaning: str = "active"
    sources: tuple[str, ...] = field(default=())
    status: str = "documentation"
    notes: str = ""
    length_unit: float = 1.0

    def __post_init__(self) -> None:
        if self.axes is not None:
            if len(self.axes) != 3 or any(a not in _DIRECTIONS for a in self.axes):
                raise ValueError(f"{self.name}: expected 3 axes from {sorted(_DIRECTIONS)}, got {self.axes}")
            if round(abs(np.linalg.det(self._basis_of(self.axes)))) != 1:
                raise ValueError(f"{self.name}: axes {self.axes} do not span space")
        if self.sequence is not None:
            s = self.sequence
            if len(s) != 3 or not (s.isupper() or s.islower()) or set(s.lower()) - set("xyz"):
                raise ValueError(f"{self.name}: expected a scipy Euler sequence like 'xyz' or 'ZXZ', got {s!r}")
            if len(self.angle_names) != 3 or sorted(self.order) != [0, 1, 2]:
                raise ValueError(f"{self.name}: expected 3 angle names and a permutation order")
        for value, options, what in (
            (self.meaning, ("active", "passive"), "meaning"),
            (self.quat_order, ("wxyz", "xyzw", None), "quat_order"),
            (self.quat_product, ("hamilton", "jpl"), "quat_product"),
            (self.quat_meaning, ("active", "passive"), "quat_meaning"),
            (self.status, _STATUSES, "status"),
        ):
            if value not in options:
                raise ValueError(f"{self.name}: expected {what} in {options}, got {value!r}")
        if not (np.isfinite(self.length_unit) and self.length_unit > 0):
            raise ValueError(f"{self.name}: expected a positive length_unit, got {self.length_unit!r}")

    @staticmethod
    def _basis_of(axes: tuple[str, str, str]) -> NDArray[np.float64]:
        return np.array([_DIRECTIONS[a] for a in axes], dtype=float).T

    # -- what it says -------------------------------------------------------------------

    @property
    def basis(self) -> NDArray[np.float64] | None:
        """Signed permutation ``B`` (3, 3): ``B @ v`` gives ``(forward, left, up)`` of ``v``.

        ``None`` when the convention has no physical axes.
        """
        return None if self.axes is None else self._basis_of(self.axes)

    @property
    def handedness(self) -> str | None:
        """``"right"``, ``"left"``, or ``None`` (no physical axes: right-handed maths)."""
        if self.axes is None:
            return None
        return "right" if np.linalg.det(self._basis_of(self.axes)) > 0 else "left"

    @property
    def intrinsic(self) -> bool | None:
        """Whether ``sequence`` turns about the moving (body) axes; ``None`` without Euler angles."""
        return None if self.sequence is None else self.sequence.isupper()

    def describe(self) -> str:
        """The convention in words: matrix product, axes, units and quaternion layout."""
        lines = [f"{self.name}: {self.title}"]
        lines.append(f"  axes: {self._axes_text()}" + (f"; {self.world}" if self.world else ""))
        if self.sequence is not None:
            lines.append(f"  euler: {self.product()}")
            kind = "intrinsic (about the body's moving axes)" if self.intrinsic else "extrinsic (about fixed axes)"
            applied = "-".join(self.sequence[k] for k in range(3))
            lines.append(f"  sequence: {kind} {applied}; scipy {self.sequence!r}")
            lines.append(f"  stored as: ({', '.join(self.angle_names)}) in {'degrees' if self.degrees else 'radians'}")
            if self.meaning == "passive":
                lines.append("  matrix: passive (alias): M is the transpose of the active rotation R")
        if self.quat_order is not None:
            lines.append(
                f"  quaternion: ({', '.join(self.quat_order)}), {self.quat_product} product "
                f"({'ij = k' if self.quat_product == 'hamilton' else 'ij = -k'}), {self.quat_meaning}"
            )
        lines.append(f"  checked: {self.status}")
        lines.extend(f"  source: {s}" for s in self.sources)
        return "\n".join(lines)

    def product(self) -> str:
        """The matrix product the Euler angles stand for, as text: ``R = Rz(yaw)·Ry(pitch)·Rx(roll)``.

        A passive convention's matrix is written ``M = (...)ᵀ``.
        """
        if self.sequence is None:
            raise ValueError(f"{self.name} has no Euler angles")
        factors = []
        for k in range(3):
            i = self.order[k]
            sign = "−" if self.signs[i] < 0 else ""
            factors.append(f"R{self.sequence[k].lower()}({sign}{self.angle_names[i]})")
        if not self.intrinsic:
            factors.reverse()
        body = "·".join(factors)
        return f"M = ({body})ᵀ" if self.meaning == "passive" else f"R = {body}"

    def _axes_text(self) -> str:
        if self.axes is None:
            return "right-handed, no physical directions"
        return f"{self.handedness}-handed, " + ", ".join(f"{c} {d}" for c, d in zip("xyz", self.axes))

    def __repr__(self) -> str:
        hand = self._axes_text()
        euler = "no Euler angles" if self.sequence is None else self.product()
        units = "degrees" if self.degrees else "radians"
        quat = "no quaternion" if self.quat_order is None else f"quat {self.quat_order} {self.quat_product}"
        return f"<Convention {self.name!r}: {euler}, {units}, {self.meaning}, {hand}, {quat}>"

    # -- Euler angles ---------------------------------------------------------------------

    def _need_euler(self) -> str:
        if self.sequence is None:
            raise ValueError(f"convention {self.name!r} has no Euler angles")
        return self.sequence

    def to_rotation(self, angles: ArrayLike) -> Rotation:
        """The active rotation of the tool's raw coordinates that the tool's angles stand for.

        Parameters
        ----------
        angles : array_like, shape (..., 3)
            In the tool's storage order (``angle_names``) and units.
        """
        seq = self._need_euler()
        a = as_array(angles, (3,), "Euler angles").astype(np.float64, copy=False)
        if self.degrees:
            a = np.deg2rad(a)
        applied = np.stack([self.signs[i] * a[..., i] for i in self.order], axis=-1)
        return Rotation.from_euler(seq, applied)

    def from_rotation(self, rotation: Rotation, *, gimbal: str = "warn") -> NDArray[np.floating]:
        """The tool's angles ``(..., 3)``, in storage order and units, for active rotations.

        ``gimbal`` is passed to :meth:`Rotation.as_euler` ("warn", "raise", "ignore").
        """
        seq = self._need_euler()
        applied = np.asarray(rotation.as_euler(seq, gimbal=gimbal))
        out = np.empty_like(applied)
        for k, i in enumerate(self.order):
            out[..., i] = self.signs[i] * applied[..., k]
        return np.rad2deg(out) if self.degrees else out

    def matrix(self, angles: ArrayLike) -> NDArray[np.floating]:
        """The tool's own matrix ``(..., 3, 3)`` for its angles (transposed if passive)."""
        m = self.to_rotation(angles).as_matrix()
        return np.swapaxes(m, -1, -2) if self.meaning == "passive" else m

    # -- quaternions -------------------------------------------------------------------

    def _need_quat(self) -> str:
        if self.quat_order is None:
            raise ValueError(f"convention {self.name!r} has no quaternion type")
        return self.quat_order

    def quat_to_rotation(self, quat: ArrayLike) -> Rotation:
        """The active rotation of the tool's raw coordinates for the tool's quaternions ``(..., 4)``."""
        q = as_array(quat, (4,), "quaternions").astype(np.float64, copy=False)
        q = q[..., _WXYZ_FROM[self._need_quat()]]
        if self.quat_product == "jpl":
            q = jpl_to_hamilton(q)
        if self.quat_meaning == "passive":
            q = passive_to_active(q)
        return Rotation.from_quat(q)

    def rotation_to_quat(self, rotation: Rotation) -> NDArray[np.floating]:
        """The tool's quaternions ``(..., 4)`` for active rotations of its raw coordinates."""
        order = self._need_quat()
        q = rotation.as_quat()
        if self.quat_meaning == "passive":
            q = active_to_passive(q)
        if self.quat_product == "jpl":
            q = hamilton_to_jpl(q)
        return q[..., _TO_LAYOUT[order]]

    # -- poses ----------------------------------------------------------------------------

    def pose_from_array(self, values: ArrayLike) -> RigidTransform:
        """The transforms of the tool's poses as numbers ``(..., 7)``: its position (in its
        axes and ``length_unit``) then its quaternion (in its layout, product and meaning),
        as ROS ``geometry_msgs/Pose`` (position, orientation x y z w), a glTF node
        (translation, rotation x y z w), MuJoCo (pos, quat w x y z) or Unity (position,
        rotation x y z w) hold them. The result is in the tool's raw axes and units:
        :func:`convert_pose` takes it to another tool's."""
        v = as_array(values, (7,), "poses (position, quaternion)")
        return RigidTransform.from_components(v[..., :3], self.quat_to_rotation(v[..., 3:]))

    def pose_to_array(self, pose: RigidTransform) -> NDArray[np.floating]:
        """The tool's numbers ``(..., 7)`` for transforms in its raw axes and units: position,
        then quaternion in its layout (:meth:`pose_from_array`'s inverse)."""
        t, r = _transform(pose).as_components()
        return np.concatenate([t, self.rotation_to_quat(r)], axis=-1)


def _transform(pose: Any) -> RigidTransform:
    if not isinstance(pose, RigidTransform):
        raise TypeError(f"expected a RigidTransform, got {type(pose).__name__}")
    return pose


# -- the registry ------------------------------------------------------------------------

_REGISTRY: dict[str, Convention] = {}


def _add(c: Convention) -> Convention:
    _REGISTRY[c.name] = c
    return c


_REP103 = "https://www.ros.org/reps/rep-0103.html"

AEROSPACE = _add(Convention(
    "aerospace", "Aircraft yaw-pitch-roll (3-2-1), body FRD in NED", ("forward", "right", "down"),
    "NED (x north, y east, z down)", "ZYX", ("yaw", "pitch", "roll"),
    quat_order="wxyz",
    sources=(
        "https://help.agi.com/stk/subsystems/dataproviders/Content/html/dataProviders/Flight_Attitude.htm",
        "https://docs.px4.io/main/en/msg_docs/VehicleAttitude",
    ),
    notes="R maps body FRD coordinates to NED (PX4 q, Hamilton, w first); the DCM NED->body is R^T. "
    "Yaw 0 is north, clockwise seen from above.",
))  # fmt: skip
ROS = _add(Convention(
    "ros", "ROS REP-103 / tf2 fixed-axis roll, pitch, yaw", ("forward", "left", "up"), "ENU (x east, y north, z up)",
    "xyz", ("roll", "pitch", "yaw"), quat_order="xyzw",
    sources=(_REP103, "https://github.com/ros2/geometry2/blob/rolling/tf2/include/tf2/LinearMath/Matrix3x3.hpp"),
    notes="tf2 setRPY; yaw 0 is east, counter-clockwise. tf2 Quaternion::setEuler(yaw, pitch, roll) is a different, "
    "Bullet-legacy Y-X-Z convention.",
))  # fmt: skip
URDF = _add(Convention(
    "urdf", "URDF origin rpy", ("forward", "left", "up"), "as ROS", "xyz", ("roll", "pitch", "yaw"),
    quat_order=None, sources=("https://wiki.ros.org/urdf/XML/joint", _REP103),
    status="unconfirmed", notes="The URDF wiki text was read second-hand; PyBullet, which implements it, is checked.",
))  # fmt: skip
SDF = _add(Convention(
    "sdf", "SDFormat pose (x y z roll pitch yaw)", ("forward", "left", "up"), "as ROS", "xyz",
    ("roll", "pitch", "yaw"), quat_order="xyzw",
    sources=("http://sdformat.org/tutorials?tut=specify_pose", "https://github.com/gazebosim/sdformat/pull/581"),
))  # fmt: skip
PYBULLET = _add(Convention(
    "pybullet", "PyBullet getQuaternionFromEuler / getEulerFromQuaternion", ("forward", "left", "up"), "z up",
    "xyz", ("roll", "pitch", "yaw"), quat_order="xyzw",
    sources=("https://github.com/bulletphysics/bullet3/blob/master/examples/pybullet/pybullet.c",),
    status="tool",
))  # fmt: skip
MATLAB_EUL2ROTM = _add(Convention(
    "matlab_eul2rotm", "MATLAB Robotics/Navigation Toolbox eul2rotm, quaternion", None, "",
    "ZYX", ("z", "y", "x"),
    sources=("https://uk.mathworks.com/help/robotics/ref/eul2rotm.html", "https://mathworks.com/help/nav/ref/quat2eul.html"),
    notes="Default sequence 'ZYX'; eul = [zAngle yAngle xAngle]; rotm premultiplies column vectors. "
    "quaternion rotatepoint is v' = q v q*, rotateframe is v' = q* v q.",
))  # fmt: skip
MATLAB_ANGLE2DCM = _add(Convention(
    "matlab_angle2dcm", "MATLAB Aerospace Toolbox angle2dcm (passive)", None, "", "ZYX",
    ("yaw", "pitch", "roll"), meaning="passive", quat_meaning="passive",
    sources=("https://uk.mathworks.com/help/aerotbx/ug/angle2dcm.html",),
    status="unconfirmed",
    notes="'right-hand intrinsic passive rotations from frame A to frame B': dcm = eul2rotm(...)^T. "
    "The Aerospace quaternion functions' layout and meaning (w first, passive) are unconfirmed.",
))  # fmt: skip
EIGEN = _add(Convention(
    "eigen", "Eigen Matrix3::eulerAngles(2, 1, 0) and Quaternion", None, "", "ZYX",
    ("yaw", "pitch", "roll"), quat_order="xyzw",
    sources=("https://eigen.tuxfamily.org/dox/group__Geometry__Module.html", "https://gitlab.com/libeigen/eigen/-/issues/2926"),
    status="tool",
    notes="eulerAngles(a0, a1, a2) returns [e0, e1, e2] with mat = AA(e0, a0)·AA(e1, a1)·AA(e2, a2) (intrinsic); "
    "its legacy range keeps e0 in [0, pi], so yaw folds. Quaternion(w, x, y, z) constructor, coeffs() (x, y, z, w).",
))  # fmt: skip
MUJOCO = _add(Convention(
    "mujoco", "MuJoCo MJCF euler with the default eulerseq='xyz' and angle='degree'", ("forward", "left", "up"),
    "z up (default gravity 0 0 -9.81)", "XYZ", ("x", "y", "z"), degrees=True,
    sources=("https://mujoco.readthedocs.io/en/stable/modeling.html#corientation",
             "https://mujoco.readthedocs.io/en/stable/XMLreference.html#compiler"),
    status="tool",
    notes="MuJoCo's case rule is scipy's reversed: lower case eulerseq is intrinsic. URDF rpy is MJCF 'XYZ'. "
    "quat='w x y z'. x forward is a modelling habit, not an engine rule.",
))  # fmt: skip
UNITY = _add(Convention(
    "unity", "Unity Transform.eulerAngles / Quaternion.Euler", ("right", "up", "forward"),
    "", "zxy", ("pitch", "yaw", "roll"), order=(2, 0, 1), degrees=True,
    quat_order="xyzw",
    sources=("https://docs.unity3d.com/6/Documentation/ScriptReference/Quaternion.Euler.html",
             "https://docs.unity.cn/2023.1/Documentation/Manual/QuaternionAndEulerRotationsInUnity.html"),
    notes="Stored by axis: Vector3(x = pitch, y = yaw, z = roll); applied z, then x, then y about the world axes.",
))  # fmt: skip
UNREAL = _add(Convention(
    "unreal", "Unreal Engine FRotator(Pitch, Yaw, Roll)", ("forward", "right", "up"),
    "", "ZYX", ("pitch", "yaw", "roll"), order=(1, 0, 2), signs=(-1, 1, -1),
    degrees=True, quat_order="xyzw", length_unit=0.01,
    sources=("https://dev.epicgames.com/documentation/en-us/unreal-engine/API/Runtime/Core/TRotator",
             "https://dev.epicgames.com/documentation/unreal-engine/units-of-measurement-in-unreal-engine"),
    notes="Yaw is clockwise seen from above, pitch is nose up and roll clockwise seen along +x, so pitch and roll "
    "turn against the right-hand rule on UE's raw axes. Blueprint MakeRotator takes (Roll, Pitch, Yaw). "
    "Positions are in centimetres. FTransform A * B applies A first, then B (the opposite of RigidTransform's *).",
))  # fmt: skip
GODOT = _add(Convention(
    "godot", "Godot Node3D.rotation, Basis.from_euler with the default EULER_ORDER_YXZ", ("right", "up", "back"),
    "cameras look down -z", "YXZ", ("x", "y", "z"), order=(1, 0, 2), quat_order="xyzw",
    sources=("https://docs.godotengine.org/en/stable/classes/class_basis.html",
             "https://github.com/godotengine/godot/blob/3.2/doc/classes/Basis.xml"),
    status="tool",
    notes="Checked against Godot 3's Basis(Vector3), whose only order is the YXZ that Godot 4 keeps as default.",
))  # fmt: skip
PANDA3D = _add(Convention(
    "panda3d", "Panda3D setHpr / LQuaternion.setHpr (default zup-right)", ("right", "forward", "up"),
    "", "ZXY", ("h", "p", "r"), degrees=True,
    sources=("https://github.com/panda3d/panda3d/blob/master/panda/src/linmath/compose_matrix_src.cxx",
             "https://github.com/panda3d/panda3d/blob/master/panda/src/linmath/lquaternion_src.cxx"),
    status="tool",
    notes="Heading about up z, pitch about right x, roll about forward y. LQuaternion is (r, i, j, k), Hamilton "
    "components, but a * b applies a first (row vectors).",
))  # fmt: skip
DIRECTXMATH = _add(Convention(
    "directxmath", "DirectXMath XMQuaternionRotationRollPitchYaw(Pitch, Yaw, Roll)", ("right", "up", "forward"),
    "left-handed by custom; right-handed functions exist too", "zxy", ("pitch", "yaw", "roll"), order=(2, 0, 1), quat_order="xyzw",
    sources=("https://learn.microsoft.com/en-us/windows/win32/api/directxmath/"
             "nf-directxmath-xmquaternionrotationrollpitchyaw",),
    notes="Roll first, then pitch, then yaw, all about the global axes: the same as Unity, in radians.",
))  # fmt: skip
GLTF = _add(Convention(
    "gltf", "glTF 2.0 node.rotation", ("left", "up", "forward"), "+z is the asset's front",
    None, quat_order="xyzw",
    sources=("https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html#coordinate-system-and-units",),
))  # fmt: skip
LECTURE = _add(Convention(
    "lecture", "The lecture's vehicle angles: yaw about y, pitch about x, roll about z", ("left", "up", "forward"),
    "", "YXZ", ("yaw", "pitch", "roll"), quat_order=None, status="unconfirmed",
    notes="Roll about z (forward), pitch about x, yaw about y (up), applied yaw, then pitch, then roll about the "
    "moving axes. Right-handed (x left) is assumed; with x right it is Unity's.",
))  # fmt: skip
GOLDSTEIN = _add(Convention(
    "goldstein", "Goldstein's x-convention Z-X'-Z'' (phi, theta, psi), passive", None, "space to body",
    "ZXZ", ("phi", "theta", "psi"), meaning="passive", quat_order=None,
    sources=("https://mathworld.wolfram.com/EulerAngles.html",
             "https://pages.nist.gov/feasst/plugin/math/doc/Euler_arguments.html"),
    status="unconfirmed", notes="A = B(psi) C(theta) D(phi) maps space to body coordinates; read in secondary sources.",
))  # fmt: skip
BUNGE = _add(Convention(
    "bunge", "Bunge (phi1, Phi, phi2), texture analysis, passive", None, "sample (RD, TD, ND) to crystal",
    "ZXZ", ("phi1", "Phi", "phi2"), degrees=True, meaning="passive", quat_order=None,
    sources=("https://www.ctcms.nist.gov/~langer/oof2man/RegisteredClass-Bunge.html",),
    notes="g rotates the sample frame onto the crystal frame: g = R^T with R the active Z-X'-Z''.",
))  # fmt: skip
JPL = _add(Convention(
    "jpl", "JPL quaternions (Trawny & Roumeliotis; Breckenridge): q4 last, ij = -k, global to local", None,
    "", None, quat_order="xyzw", quat_product="jpl", quat_meaning="passive",
    sources=("https://www.mdpi.com/2226-4310/5/3/72", "https://arxiv.org/abs/1711.02508"),
    notes="Same numbers as an active Hamilton quaternion, in another order: the flipped product and the passive "
    "meaning cancel. NASA's SPICE is w first and Hamilton.",
))  # fmt: skip


def _modes(prefix: str, title: str, intrinsic: bool, **kw: Any) -> dict[str, Convention]:
    out = {}
    for mode in ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"):
        seq = mode if intrinsic else mode.lower()
        name = prefix if mode == "XYZ" else f"{prefix}_{mode.lower()}"
        order = tuple("XYZ".index(c) for c in mode)
        out[mode] = _add(Convention(name, f"{title} {mode!r}", sequence=seq, order=order, **kw))  # type: ignore[arg-type]
    return out


BLENDER_MODES: Mapping[str, Convention] = MappingProxyType(_modes(
    "blender", "Blender rotation_euler with rotation_mode", False, axes=("right", "forward", "up"),
    world="", angle_names=("x", "y", "z"),
    sources=("https://docs.blender.org/manual/en/2.93/advanced/appendices/rotations.html",
             "https://devtalk.blender.org/t/euler-angles-convention-in-blender-extrinsic-vs-intrinsic/28177"),
    notes="Modes read extrinsically: 'XYZ' turns about x, then y, then z, all fixed: R = Rz·Ry·Rx, which is "
    "three.js 'ZYX'. Quaternions are (w, x, y, z). +y forward is unconfirmed in Blender's own docs.",
))  # fmt: skip
THREEJS_ORDERS: Mapping[str, Convention] = MappingProxyType(_modes(
    "threejs", "three.js Euler with order", True, axes=("right", "up", "back"),
    world="cameras look down -z", angle_names=("x", "y", "z"), quat_order="xyzw",
    sources=("https://threejs.org/docs/#api/en/math/Euler", "https://github.com/mrdoob/three.js/issues/10485"),
    status="tool",
    notes="Orders read intrinsically: 'XYZ' turns about local x, then y, then z: R = Rx·Ry·Rz, which is "
    "Blender 'ZYX'.",
))  # fmt: skip
BLENDER = BLENDER_MODES["XYZ"]
THREEJS = THREEJS_ORDERS["XYZ"]
REGISTRY: Mapping[str, Convention] = MappingProxyType(_REGISTRY)


def names() -> tuple[str, ...]:
    """The registered convention names, sorted."""
    return tuple(sorted(REGISTRY))


def get(name: str | Convention) -> Convention:
    """The convention called ``name`` (case-insensitive); a :class:`Convention` is returned as is."""
    if isinstance(name, Convention):
        return name
    if not isinstance(name, str):
        raise TypeError(f"expected a convention name or Convention, got {type(name).__name__}")
    try:
        return REGISTRY[name.lower()]
    except KeyError:
        raise ValueError(f"unknown convention {name!r}; expected one of: {', '.join(names())}") from None


def describe(name: str | Convention) -> str:
    """:meth:`Convention.describe` of a convention given by name."""
    return get(name).describe()


def table() -> str:
    """Every convention side by side, as a Markdown table (the one in docs/conventions.md)."""
    head = "| name | tool | axes (x, y, z) | hand | Euler matrix | scipy | stored as | units | quaternion | checked |"
    rows = [head, "|" + "---|" * 10]
    for c in REGISTRY.values():
        axes = "—" if c.axes is None else ", ".join(c.axes)
        euler = "—" if c.sequence is None else c.product()
        seq = "—" if c.sequence is None else f"`{c.sequence}`"
        stored = "—" if c.sequence is None else ", ".join(c.angle_names)
        quat = "—" if c.quat_order is None else f"{c.quat_order}, {c.quat_product}, {c.quat_meaning}"
        rows.append(
            f"| `{c.name}` | {c.title} | {axes} | {c.handedness or 'right'} | {euler} | {seq} | {stored} | "
            f"{'deg' if c.degrees else 'rad'} | {quat} | {c.status} |"
        )
    return "\n".join(rows)


# -- conversions between tools ------------------------------------------------------------


def _frame_change(src: Convention, dst: Convention) -> NDArray[np.float64] | None:
    """``M`` taking ``src`` raw coordinates to ``dst`` raw ones, or ``None`` if they agree."""
    if src.axes is None or dst.axes is None or src.axes == dst.axes:
        return None
    return dst._basis_of(dst.axes).T @ src._basis_of(src.axes)


def convert_rotation(rotation: Rotation, *, from_: str | Convention, to: str | Convention) -> Rotation:
    """A rotation of ``from_``'s raw coordinates, as the same motion in ``to``'s coordinates.

    With ``M`` the signed permutation taking ``from_`` coordinates to ``to`` coordinates
    (both tools' axes mapped to the same physical directions), the result is
    ``M R M^T``. When ``M`` is a reflection (one tool left-handed), a quaternion's vector
    part becomes ``det(M) M v``: an axis is a pseudovector.
    """
    m = _frame_change(get(from_), get(to))
    if m is None:
        return rotation
    q = rotation.as_quat()
    out = np.empty_like(q)
    out[..., 0] = q[..., 0]
    out[..., 1:] = np.linalg.det(m).round() * (q[..., 1:] @ m.T)
    return Rotation.from_quat(out)


def convert_euler(
    angles: ArrayLike, *, from_: str | Convention, to: str | Convention, gimbal: str = "warn"
) -> NDArray[np.floating]:
    """Angles ``(..., 3)`` in ``from_``'s convention as angles in ``to``'s, for the same motion.

    Storage order, units, signs, sequence and handedness are all handled. For example
    Unity ``(x, y, z)`` in degrees gives ROS ``(roll, pitch, yaw) = (-z, x, -y)`` in radians.
    At gimbal lock the angles are one of the many equivalent sets, and ``gimbal`` ("warn",
    "raise", "ignore") says what to do about it, as in :meth:`Rotation.as_euler`.
    """
    src, dst = get(from_), get(to)
    return dst.from_rotation(convert_rotation(src.to_rotation(angles), from_=src, to=dst), gimbal=gimbal)


def convert_quat(quat: ArrayLike, *, from_: str | Convention, to: str | Convention) -> NDArray[np.floating]:
    """Quaternions ``(..., 4)`` in ``from_``'s layout, product and frame, as ``to``'s.

    Unity ``(x, y, z, w)`` gives ROS ``(x, y, z, w) = (-z, x, -y, w)``, up to sign.
    """
    src, dst = get(from_), get(to)
    return dst.rotation_to_quat(convert_rotation(src.quat_to_rotation(quat), from_=src, to=dst))


# -- poses ----------------------------------------------------------------------------------


def convert_pose(pose: RigidTransform, *, from_: str | Convention, to: str | Convention) -> RigidTransform:
    """Transforms in ``from_``'s raw axes and length unit, as the same motions in ``to``'s.

    With ``M`` the signed permutation taking ``from_`` coordinates to ``to`` coordinates
    (:func:`convert_rotation`) and ``k`` the ratio of the length units, the rotation becomes
    ``M R M^T`` and the translation ``k M t``: both the world frame and the body's own axes
    are re-expressed, so a body's "forward" stays its forward, and a point ``p`` of the
    body lands where it did, ``T'(k M p) = k M T(p)``. Conventions without physical axes
    keep the coordinates (only the units change).
    """
    src, dst = get(from_), get(to)
    p = _transform(pose)
    t, r = p.as_components()
    m = _frame_change(src, dst)
    if m is not None:
        t = t @ m.T
    scale = src.length_unit / dst.length_unit
    if scale != 1.0:
        t = t * scale
    return RigidTransform.from_components(t, convert_rotation(r, from_=src, to=dst))


def convert_pose_array(values: ArrayLike, *, from_: str | Convention, to: str | Convention) -> NDArray[np.floating]:
    """A tool's poses as numbers ``(..., 7)`` (position, quaternion; see
    :meth:`Convention.pose_from_array`) as another tool's: ROS ``(1, 2, 3)`` m with x
    forward, y left, z up is Unreal ``(100, -200, 300)`` cm with y right."""
    src, dst = get(from_), get(to)
    return dst.pose_to_array(convert_pose(src.pose_from_array(values), from_=src, to=dst))


# -- camera frames ------------------------------------------------------------------------

CAMERA_AXES: Mapping[str, tuple[str, str, str]] = MappingProxyType({
    "opencv": ("right", "down", "forward"),  # OpenCV, COLMAP, ROS *_optical frames (REP-103)
    "opengl": ("right", "up", "back"),  # OpenGL / gluLookAt, Blender, three.js cameras
    "ros": ("forward", "left", "up"),  # a ROS camera_link body frame (REP-103)
})  # fmt: skip
"""A camera body's +x, +y, +z, each relative to the camera: ``forward`` is where it looks,
``up`` the image's up, ``left`` its left. Aliases: ``colmap`` and ``ros_optical`` are
``opencv``; ``blender`` and ``threejs`` are ``opengl``."""
_CAMERA_ALIASES = {"colmap": "opencv", "ros_optical": "opencv", "blender": "opengl", "threejs": "opengl", "gl": "opengl"}
_DIRECTIONS_OF_POSE = ("camera_to_world", "world_to_camera")


def _camera(name: str) -> tuple[str, str, str]:
    key = _CAMERA_ALIASES.get(str(name).lower(), str(name).lower())
    if key not in CAMERA_AXES:
        options = ", ".join(sorted(set(CAMERA_AXES) | set(_CAMERA_ALIASES)))
        raise ValueError(f"unknown camera frame {name!r}; expected one of: {options}")
    return CAMERA_AXES[key]


def camera_axes_change(from_: str, to: str) -> Rotation:
    """The rotation ``C`` taking ``to``-camera coordinates to ``from_``-camera coordinates
    of the same camera, ``p_from = C p_to``: OpenCV from OpenGL is ``diag(1, -1, -1)``."""
    a, b = Convention._basis_of(_camera(from_)), Convention._basis_of(_camera(to))
    return Rotation.from_matrix(a.T @ b)


def convert_camera(
    pose: RigidTransform, *, from_: str, to: str, direction: str = "camera_to_world", to_direction: str | None = None
) -> RigidTransform:
    """The same camera with its body axes in another camera convention, and its pose in
    either direction.

    Parameters
    ----------
    pose : RigidTransform
        Camera poses in a world frame (which is left as it is; :func:`convert_pose`
        changes the world's axes and units).
    from_, to : str
        Camera frames of :data:`CAMERA_AXES` (``"opencv"``, ``"opengl"``, ``"ros"``, or an
        alias).
    direction : {"camera_to_world", "world_to_camera"}
        What ``pose`` maps: ``"camera_to_world"`` is ``T_world_camera``, the camera's pose
        (Blender's ``matrix_world``, TUM and KITTI files, ORB-SLAM's saved trajectories);
        ``"world_to_camera"`` is ``T_camera_world`` (OpenCV's ``solvePnP`` rvec/tvec,
        COLMAP's images.txt, an OpenGL view matrix).
    to_direction : {"camera_to_world", "world_to_camera"}, optional
        The direction of the result; ``direction`` by default.

    ``T_world_to = T_world_from C`` with ``C`` = :func:`camera_axes_change`: the camera
    does not move, its axes are renamed (OpenGL to OpenCV flips y and z).
    """
    for value, name in ((direction, "direction"), (to_direction, "to_direction")):
        if value is not None and value not in _DIRECTIONS_OF_POSE:
            raise ValueError(f"expected {name} to be one of {', '.join(map(repr, _DIRECTIONS_OF_POSE))}; got {value!r}")
    p = _transform(pose)
    t_world_camera = p if direction == "camera_to_world" else p.inv()
    c = camera_axes_change(from_, to)
    out = t_world_camera * RigidTransform.from_rotation(c) if _camera(from_) != _camera(to) else t_world_camera
    return out if (to_direction or direction) == "camera_to_world" else out.inv()


# -- quaternion conventions beyond the layout ---------------------------------------------


def _quats(q: ArrayLike) -> NDArray[np.floating]:
    a = np.asarray(q, dtype=float)
    if a.shape[-1:] != (4,):
        raise ValueError(f"expected quaternions of shape (..., 4), got {a.shape}")
    return a


def _conj(q: ArrayLike) -> NDArray[np.floating]:
    a = _quats(q).copy()
    a[..., 1:] *= -1.0
    return a


def jpl_multiply(p: ArrayLike, q: ArrayLike) -> NDArray[np.floating]:
    """The JPL ("flipped") product ``p ⊗ q`` with ``ij = -k``, of scalar-first arrays ``(..., 4)``.

    It is the Hamilton product with the operands swapped, ``q p`` (Sommer et al. 2018,
    "Why and How to Avoid the Flipped Quaternion Multiplication", Aerospace 5(3):72, Sec. 3).
    """
    return quat_multiply(_quats(q), _quats(p))


def hamilton_to_jpl(q: ArrayLike) -> NDArray[np.floating]:
    """The JPL-product quaternion with the same rotation matrix as a Hamilton one, scalar first.

    Under the JPL product a quaternion's matrix is the transpose of its Hamilton matrix, so
    the same matrix needs the conjugate (Sommer et al. 2018, Sec. 3). The component order
    is left alone: JPL's (x, y, z, w) layout is a separate field of a :class:`Convention`.
    """
    return _conj(q)


def jpl_to_hamilton(q: ArrayLike) -> NDArray[np.floating]:
    """The Hamilton quaternion with the same matrix as a JPL-product one, scalar first."""
    return _conj(q)


def active_to_passive(q: ArrayLike) -> NDArray[np.floating]:
    """The passive (alias) quaternion of an active (alibi) one: its conjugate.

    An active rotation moves vectors in a fixed frame (``v' = R v``); the passive one
    re-expresses a fixed vector in the rotated frame, ``v_body = R^T v_world``. For
    matrices the same change is the transpose.
    """
    return _conj(q)


def passive_to_active(q: ArrayLike) -> NDArray[np.floating]:
    """The active quaternion of a passive one: its conjugate."""
    return _conj(q)

