"""The conventions registry: each entry against its documented definition, the tools
themselves where they install here, worked conversions and quaternion conventions."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SciPyRotation

from orientation import Rotation, conventions, ops
from orientation.conventions import convert_euler, convert_quat

from .conftest import EPS64

TOOLS = Path(__file__).parent / "tools"
TOL = 256 * EPS64
DEG = math.pi / 180


def Rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


# Each convention's matrix written out from its documentation, stored angles in, the
# tool's own matrix out (degrees already converted to radians).
DEFINITIONS = {
    "aerospace": lambda yaw, pitch, roll: Rz(yaw) @ Ry(pitch) @ Rx(roll),
    "ros": lambda roll, pitch, yaw: Rz(yaw) @ Ry(pitch) @ Rx(roll),
    "urdf": lambda roll, pitch, yaw: Rz(yaw) @ Ry(pitch) @ Rx(roll),
    "sdf": lambda roll, pitch, yaw: Rz(yaw) @ Ry(pitch) @ Rx(roll),
    "pybullet": lambda roll, pitch, yaw: Rz(yaw) @ Ry(pitch) @ Rx(roll),
    "matlab_eul2rotm": lambda z, y, x: Rz(z) @ Ry(y) @ Rx(x),
    "matlab_angle2dcm": lambda yaw, pitch, roll: Rx(roll).T @ Ry(pitch).T @ Rz(yaw).T,
    "eigen": lambda e0, e1, e2: Rz(e0) @ Ry(e1) @ Rx(e2),
    "mujoco": lambda x, y, z: Rx(x) @ Ry(y) @ Rz(z),
    "unity": lambda x, y, z: Ry(y) @ Rx(x) @ Rz(z),
    "unreal": lambda pitch, yaw, roll: Rz(yaw) @ Ry(-pitch) @ Rx(-roll),
    "godot": lambda x, y, z: Ry(y) @ Rx(x) @ Rz(z),
    "panda3d": lambda h, p, r: Rz(h) @ Rx(p) @ Ry(r),
    "directxmath": lambda pitch, yaw, roll: Ry(yaw) @ Rx(pitch) @ Rz(roll),
    "lecture": lambda yaw, pitch, roll: Ry(yaw) @ Rx(pitch) @ Rz(roll),
    "goldstein": lambda phi, theta, psi: (Rz(phi) @ Rx(theta) @ Rz(psi)).T,
    "bunge": lambda phi1, Phi, phi2: (Rz(phi1) @ Rx(Phi) @ Rz(phi2)).T,
}
_ELEMENTARY = {"X": Rx, "Y": Ry, "Z": Rz}
for _mode in ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"):
    _suffix = "" if _mode == "XYZ" else "_" + _mode.lower()
    # Blender: extrinsic, the first letter's rotation is applied first (rightmost).
    DEFINITIONS["blender" + _suffix] = lambda x, y, z, m=_mode: (
        _ELEMENTARY[m[2]]((x, y, z)["XYZ".index(m[2])])
        @ _ELEMENTARY[m[1]]((x, y, z)["XYZ".index(m[1])])
        @ _ELEMENTARY[m[0]]((x, y, z)["XYZ".index(m[0])])
    )
    # three.js: intrinsic, the product reads left to right in the order's letters.
    DEFINITIONS["threejs" + _suffix] = lambda x, y, z, m=_mode: (
        _ELEMENTARY[m[0]]((x, y, z)["XYZ".index(m[0])])
        @ _ELEMENTARY[m[1]]((x, y, z)["XYZ".index(m[1])])
        @ _ELEMENTARY[m[2]]((x, y, z)["XYZ".index(m[2])])
    )

EULER_NAMES = [n for n in conventions.names() if conventions.get(n).sequence is not None]


def _angles(rng, n, degrees):
    a = rng.uniform(-math.pi, math.pi, (n, 3))
    a[:, 1] /= 2.0
    return np.rad2deg(a) if degrees else a


def _same_rotation(a, b, tol=TOL):
    """Whether rotations (given as Rotation objects) agree to ``tol`` radians."""
    return bool(np.all(a.angle_to(b) <= tol))


# -- the registry ------------------------------------------------------------------------


def test_every_euler_convention_has_a_definition():
    assert sorted(DEFINITIONS) == sorted(EULER_NAMES)


@pytest.mark.parametrize("name", EULER_NAMES)
def test_convention_matches_its_documented_definition(name, rng):
    c = conventions.get(name)
    angles = _angles(rng, 20, c.degrees)
    rad = np.deg2rad(angles) if c.degrees else angles
    expected = np.array([DEFINITIONS[name](*a) for a in rad])
    np.testing.assert_allclose(c.matrix(angles), expected, atol=TOL)
    if c.meaning == "active":
        np.testing.assert_allclose(c.to_rotation(angles).as_matrix(), expected, atol=TOL)


@pytest.mark.parametrize("name", EULER_NAMES)
def test_convention_matches_scipy(name, rng):
    c = conventions.get(name)
    angles = _angles(rng, 20, c.degrees)
    rad = np.deg2rad(angles) if c.degrees else angles
    applied = np.stack([c.signs[i] * rad[:, i] for i in c.order], axis=-1)
    witness = SciPyRotation.from_euler(c.sequence, applied).as_matrix()
    np.testing.assert_allclose(c.to_rotation(angles).as_matrix(), witness, atol=TOL)


@pytest.mark.parametrize("name", EULER_NAMES)
def test_angles_round_trip(name, rng):
    c = conventions.get(name)
    angles = _angles(rng, 50, c.degrees)
    back = c.from_rotation(c.to_rotation(angles))
    assert _same_rotation(c.to_rotation(back), c.to_rotation(angles))


def test_unknown_name_lists_the_valid_ones():
    with pytest.raises(ValueError, match="unknown convention 'unity3d'; expected one of: aerospace, blender"):
        conventions.get("unity3d")
    with pytest.raises(TypeError):
        conventions.get(3)
    assert conventions.get("UNITY") is conventions.UNITY
    assert conventions.get(conventions.ROS) is conventions.ROS


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: conventions.convert_euler(None, from_="unity", to="ros"), TypeError,
         r"^expected real numbers for Euler angles, got None$"),
        (lambda: conventions.convert_euler([10, None, 30], from_="unity", to="ros"), TypeError, r"got None at index 1$"),
        (lambda: conventions.convert_euler([10, 20], from_="unity", to="ros"), ValueError,
         r"expected Euler angles of shape \(\.\.\., 3\), got \(2,\)"),
        (lambda: conventions.convert_quat(None, from_="unity", to="ros"), TypeError,
         r"^expected real numbers for quaternions, got None$"),
        (lambda: conventions.convert_quat([1, 0, 0], from_="unity", to="ros"), ValueError,
         r"expected quaternions of shape \(\.\.\., 4\), got \(3,\)"),
    ],
)
def test_bad_angles_and_quaternions_say_what_arrived(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_conventions_are_frozen_and_validated():
    with pytest.raises(dataclasses.FrozenInstanceError):
        conventions.UNITY.degrees = False
    with pytest.raises(ValueError, match="axes"):
        dataclasses.replace(conventions.ROS, name="bad", axes=("forward", "back", "up"))
    with pytest.raises(ValueError, match="Euler sequence"):
        dataclasses.replace(conventions.ROS, name="bad", sequence="xYz")
    with pytest.raises(ValueError, match="no Euler angles"):
        conventions.GLTF.to_rotation([0, 0, 0])
    with pytest.raises(ValueError, match="no quaternion"):
        conventions.BUNGE.quat_to_rotation([1, 0, 0, 0])


def test_describe_states_the_product_axes_and_units():
    text = conventions.describe("unity")
    assert "R = Ry(yaw)·Rx(pitch)·Rz(roll)" in text
    assert "extrinsic" in text and "degrees" in text and "left-handed, x right, y up, z forward" in text
    assert "R = Rz(yaw)·Ry(pitch)·Rx(roll)" in conventions.ROS.describe()
    assert "intrinsic" in conventions.AEROSPACE.describe()
    assert conventions.UNREAL.product() == "R = Rz(yaw)·Ry(−pitch)·Rx(−roll)"
    assert conventions.BUNGE.product() == "M = (Rz(phi1)·Rx(Phi)·Rz(phi2))ᵀ"
    assert "Rz(yaw)" in repr(conventions.ROS)
    for name in conventions.names():
        assert conventions.get(name).sources or name in ("lecture",), name


def test_handedness():
    left = {n for n in conventions.names() if conventions.get(n).handedness == "left"}
    assert left == {"unity", "unreal", "directxmath"}


def test_docs_table_is_current():
    docs = (Path(__file__).parents[1] / "docs" / "conventions.md").read_text()
    assert conventions.table() in docs, "regenerate the table in docs/conventions.md from conventions.table()"


def test_rotation_from_euler_accepts_a_convention(rng):
    angles = _angles(rng, 5, True)
    r = Rotation.from_euler(conventions.UNITY, angles)
    assert _same_rotation(r, conventions.UNITY.to_rotation(angles))
    np.testing.assert_allclose(
        r.as_matrix(), [Ry(y * DEG) @ Rx(x * DEG) @ Rz(z * DEG) for x, y, z in angles], atol=TOL
    )


# -- the traps and the worked conversions --------------------------------------------------


def test_blender_xyz_is_threejs_zyx(rng):
    a = _angles(rng, 20, False)
    assert _same_rotation(conventions.BLENDER.to_rotation(a), conventions.get("threejs_zyx").to_rotation(a))
    assert not _same_rotation(conventions.BLENDER.to_rotation(a), conventions.THREEJS.to_rotation(a), 1e-3)
    np.testing.assert_allclose(convert_euler(a, from_="blender", to="blender"), a, atol=TOL)


def test_unity_to_ros_is_minus_z_x_minus_y(rng):
    unity = _angles(rng, 200, True)
    ros = convert_euler(unity, from_="unity", to="ros")
    x, y, z = np.deg2rad(unity).T
    expected = conventions.ROS.to_rotation(np.stack([-z, x, -y], axis=-1))
    assert _same_rotation(conventions.ROS.to_rotation(ros), expected)
    back = convert_euler(ros, from_="ros", to="unity")
    assert _same_rotation(conventions.UNITY.to_rotation(back), conventions.UNITY.to_rotation(unity))


def test_unity_to_ros_moves_points_like_ros_tcp_connector(rng):
    # ROS-TCP-Connector FLU.ConvertFromRUF: position (z, -x, y).
    unity = _angles(rng, 20, True)
    p = rng.standard_normal(3)
    moved_unity = conventions.UNITY.to_rotation(unity).apply(p)
    ros = conventions.ROS.to_rotation(convert_euler(unity, from_="unity", to="ros"))
    flu = lambda v: np.stack([v[..., 2], -v[..., 0], v[..., 1]], axis=-1)  # noqa: E731
    np.testing.assert_allclose(ros.apply(flu(p)), flu(moved_unity), atol=TOL)


def test_unreal_to_ros_is_roll_minus_pitch_minus_yaw(rng):
    ue = _angles(rng, 200, True)
    pitch, yaw, roll = np.deg2rad(ue).T
    ros = convert_euler(ue, from_="unreal", to="ros")
    expected = conventions.ROS.to_rotation(np.stack([roll, -pitch, -yaw], axis=-1))
    assert _same_rotation(conventions.ROS.to_rotation(ros), expected)


def test_unity_to_ros_quaternions(rng):
    q = rng.standard_normal((50, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q.T
    out = convert_quat(q, from_="unity", to="ros")
    # FLU.ConvertFromRUF: (q.z, -q.x, q.y, -q.w), the same rotation as (-z, x, -y, w).
    expected = np.stack([z, -x, y, -w], axis=-1)
    assert np.allclose(np.abs(np.sum(out * expected, axis=-1)), 1.0, atol=TOL)


def test_gltf_to_unity_quaternions_negate_y_and_z(rng):
    q = rng.standard_normal((50, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    out = convert_quat(q, from_="gltf", to="unity")
    expected = q * [1, -1, -1, 1]
    assert np.allclose(np.abs(np.sum(out * expected, axis=-1)), 1.0, atol=TOL)


@pytest.mark.parametrize("src", ["unity", "unreal", "godot", "panda3d", "aerospace", "blender", "mujoco"])
@pytest.mark.parametrize("dst", ["ros", "unity", "threejs", "directxmath", "unreal"])
def test_euler_and_quaternion_conversions_agree(src, dst, rng):
    a = _angles(rng, 20, conventions.get(src).degrees)
    via_euler = conventions.get(dst).to_rotation(convert_euler(a, from_=src, to=dst))
    q = conventions.get(src).rotation_to_quat(conventions.get(src).to_rotation(a))
    via_quat = conventions.get(dst).quat_to_rotation(convert_quat(q, from_=src, to=dst))
    assert _same_rotation(via_euler, via_quat)


def test_yaw_about_up_stays_a_turn_about_up():
    # 30 degrees of yaw in every vehicle-like convention is the same physical turn.
    ros = conventions.ROS.to_rotation([0, 0, 30 * DEG])
    unity = convert_euler([0, -30, 0], from_="unity", to="ros")  # left-handed: clockwise from above
    unreal = convert_euler([0, -30, 0], from_="unreal", to="ros")
    aerospace = convert_euler([-30 * DEG, 0, 0], from_="aerospace", to="ros")  # z down
    for got in (unity, unreal, aerospace):
        assert _same_rotation(conventions.ROS.to_rotation(got), ros)


# -- Hamilton vs JPL, active vs passive -----------------------------------------------------


def _jpl_matrix(q_xyzw):
    """Trawny & Roumeliotis (2005), eq. 78: C(q) = (2 q4^2 - 1) I - 2 q4 [q x] + 2 q q^T."""
    v, q4 = np.asarray(q_xyzw[:3]), q_xyzw[3]
    cross = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return (2 * q4**2 - 1) * np.eye(3) - 2 * q4 * cross + 2 * np.outer(v, v)


def test_jpl_product_has_ij_minus_k():
    i, j, k = np.eye(4)[1], np.eye(4)[2], np.eye(4)[3]
    np.testing.assert_allclose(conventions.jpl_multiply(i, j), -k)
    np.testing.assert_allclose(conventions.jpl_multiply(j, k), -i)
    np.testing.assert_allclose(ops.quat_multiply(i, j), k)


def test_jpl_matrices_compose_with_the_jpl_product(rng):
    p, q = (Rotation.random((), rng).as_quat() for _ in range(2))
    pq = conventions.jpl_multiply(p, q)
    xyzw = lambda a: np.roll(a, -1)  # noqa: E731
    np.testing.assert_allclose(_jpl_matrix(xyzw(pq)), _jpl_matrix(xyzw(p)) @ _jpl_matrix(xyzw(q)), atol=TOL)


def test_hamilton_to_jpl_keeps_the_matrix(rng):
    q = Rotation.random(10, rng).as_quat()
    jpl = conventions.hamilton_to_jpl(q)
    for a, b in zip(q, jpl):
        # The same numbers give transposed matrices under the two products, so the same
        # matrix needs the conjugate.
        np.testing.assert_allclose(_jpl_matrix(np.roll(b, -1)), Rotation.from_quat(a).as_matrix(), atol=TOL)
        np.testing.assert_allclose(_jpl_matrix(np.roll(a, -1)), Rotation.from_quat(a).as_matrix().T, atol=TOL)
    np.testing.assert_allclose(conventions.jpl_to_hamilton(jpl), q)


def test_jpl_literature_quaternion_has_the_active_hamilton_numbers(rng):
    r = Rotation.random(10, rng)
    q_jpl = conventions.JPL.rotation_to_quat(r)
    np.testing.assert_allclose(q_jpl, r.as_quat(scalar_first=False), atol=TOL)
    for qj, m in zip(q_jpl, r.as_matrix()):
        # C(q) maps global to local: the transpose of the body-to-world attitude.
        np.testing.assert_allclose(_jpl_matrix(qj), m.T, atol=TOL)
    assert _same_rotation(conventions.JPL.quat_to_rotation(q_jpl), r)


def test_active_and_passive(rng):
    r = Rotation.random(10, rng)
    v = rng.standard_normal(3)
    passive = Rotation.from_quat(conventions.active_to_passive(r.as_quat()))
    # Alibi moves v; alias re-expresses the moved vector in the rotated frame, giving v back.
    np.testing.assert_allclose(passive.apply(r.apply(v)), np.broadcast_to(v, (10, 3)), atol=TOL)
    np.testing.assert_allclose(passive.as_matrix(), np.swapaxes(r.as_matrix(), -1, -2), atol=TOL)
    np.testing.assert_allclose(conventions.passive_to_active(conventions.active_to_passive(r.as_quat())), r.as_quat())
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 4\)"):
        conventions.active_to_passive([1, 0, 0])


def test_angle2dcm_is_the_transpose_of_eul2rotm(rng):
    a = _angles(rng, 10, False)
    np.testing.assert_allclose(
        conventions.MATLAB_ANGLE2DCM.matrix(a), np.swapaxes(conventions.MATLAB_EUL2ROTM.matrix(a), -1, -2), atol=TOL
    )


# -- the tools themselves --------------------------------------------------------------------


def test_pybullet():
    pybullet = pytest.importorskip("pybullet", reason="pybullet is not installed (pip install '.[test]')")
    rng = np.random.default_rng(1)
    for a in _angles(rng, 50, False):
        q = np.array(pybullet.getQuaternionFromEuler(a.tolist()))
        assert _same_rotation(conventions.PYBULLET.quat_to_rotation(q), conventions.PYBULLET.to_rotation(a))
        m = np.array(pybullet.getMatrixFromQuaternion(q.tolist())).reshape(3, 3)
        np.testing.assert_allclose(conventions.PYBULLET.matrix(a), m, atol=1e3 * TOL)
        back = np.array(pybullet.getEulerFromQuaternion(q.tolist()))
        np.testing.assert_allclose(conventions.PYBULLET.from_rotation(conventions.PYBULLET.to_rotation(a)), back, atol=1e3 * TOL)


def test_mujoco():
    mujoco = pytest.importorskip("mujoco", reason="mujoco is not installed (pip install '.[test]')")
    rng = np.random.default_rng(2)
    for a in _angles(rng, 50, True):
        q = np.zeros(4)
        mujoco.mju_euler2Quat(q, np.deg2rad(a), "xyz")  # the MJCF default eulerseq
        assert _same_rotation(conventions.MUJOCO.quat_to_rotation(q), conventions.MUJOCO.to_rotation(a))
        m = np.zeros(9)
        mujoco.mju_quat2Mat(m, q)
        np.testing.assert_allclose(conventions.MUJOCO.matrix(a), m.reshape(3, 3), atol=TOL)


def test_mujoco_reads_an_mjcf_euler():
    mujoco = pytest.importorskip("mujoco", reason="mujoco is not installed (pip install '.[test]')")
    xml = '<mujoco><worldbody><body euler="10 20 30"><geom size="1"/></body></worldbody></mujoco>'
    q = mujoco.MjModel.from_xml_string(xml).body_quat[1]
    assert _same_rotation(conventions.MUJOCO.quat_to_rotation(q), conventions.MUJOCO.to_rotation([10, 20, 30]))


def test_panda3d():
    core = pytest.importorskip("panda3d.core", reason="panda3d is not installed (pip install '.[test]')")
    rng = np.random.default_rng(3)
    for a in _angles(rng, 50, True):
        q = core.LQuaterniond()
        q.setHpr(core.LVecBase3d(*a))
        wxyz = np.array([q.getR(), q.getI(), q.getJ(), q.getK()])
        assert _same_rotation(conventions.PANDA3D.quat_to_rotation(wxyz), conventions.PANDA3D.to_rotation(a))
        # Panda3D multiplies row vectors: its matrix is the transpose of the column-vector one.
        m = core.LMatrix3d()
        q.extractToMatrix(m)
        panda = np.array([[m.getCell(i, j) for j in range(3)] for i in range(3)])
        np.testing.assert_allclose(panda.T, conventions.PANDA3D.matrix(a), atol=1e3 * TOL)


def _run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False, **kw)


def _node_with_threejs():
    """The node executable, or a skip naming what is missing."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed (apt-get install nodejs)")
    if not (TOOLS / "node_modules" / "three").is_dir():
        pytest.skip("three.js is not installed (npm install --prefix tests/tools)")
    return node


def test_threejs():
    node = _node_with_threejs()
    rng = np.random.default_rng(4)
    orders = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]
    items = [[o, *a] for o in orders for a in _angles(rng, 10, False).tolist()]
    proc = _run([node, str(TOOLS / "threejs_euler.mjs")], input=json.dumps(items))
    assert proc.returncode == 0, proc.stderr
    for (order, *a), res in zip(items, json.loads(proc.stdout)["results"]):
        c = conventions.THREEJS_ORDERS[order]
        assert _same_rotation(c.quat_to_rotation(res["quat_xyzw"]), c.to_rotation(a), 1e3 * TOL)
        assert _same_rotation(c.to_rotation(res["euler"]), c.to_rotation(a), 1e3 * TOL)


@pytest.fixture(scope="module")
def eigen_program(tmp_path_factory):
    cxx = shutil.which("c++") or shutil.which("g++")
    include = next((p for p in ("/usr/include/eigen3", "/usr/local/include/eigen3") if os.path.isdir(p)), None)
    if cxx is None or include is None:
        pytest.skip("Eigen or a C++ compiler is not installed (apt-get install g++ libeigen3-dev)")
    exe = tmp_path_factory.mktemp("eigen") / "eigen_euler"
    proc = _run([cxx, "-O1", f"-I{include}", str(TOOLS / "eigen_euler.cpp"), "-o", str(exe)])
    assert proc.returncode == 0, proc.stderr
    return exe


def test_eigen(eigen_program):
    rng = np.random.default_rng(5)
    angles = _angles(rng, 50, False)
    lines = "".join(" ".join(f"{v:.17g}" for v in a) + " 2 1 0\n" for a in angles)
    proc = _run([str(eigen_program)], input=lines)
    assert proc.returncode == 0, proc.stderr
    for a, row in zip(angles, proc.stdout.split("\n")):
        values = np.array(row.split(), dtype=float)
        q_wxyz, e = values[:4], values[4:]
        assert _same_rotation(conventions.EIGEN.quat_to_rotation(np.roll(q_wxyz, -1)), conventions.EIGEN.to_rotation(a))
        # Eigen's angles may differ (its first angle is kept in [0, pi]) but are the same rotation.
        assert _same_rotation(conventions.EIGEN.to_rotation(e), conventions.EIGEN.to_rotation(a))


def test_godot(tmp_path):
    godot = next((shutil.which(n) for n in ("godot3-server", "godot3", "godot") if shutil.which(n)), None)
    if godot is None:
        pytest.skip("Godot 3 is not installed (apt-get install godot3-server)")
    rng = np.random.default_rng(6)
    angles = _angles(rng, 30, False)
    src, dst = tmp_path / "in.txt", tmp_path / "out.txt"
    src.write_text("".join(" ".join(f"{v:.17g}" for v in a) + "\n" for a in angles))
    env = {**os.environ, "HOME": str(tmp_path)}
    proc = _run([godot, "--no-window", "-s", str(TOOLS / "godot_euler.gd"), "--", str(src), str(dst)], env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = np.loadtxt(dst, ndmin=2)
    # Godot 3 computes in float32.
    tol = 64 * float(np.finfo(np.float32).eps)
    for a, row in zip(angles, rows):
        assert _same_rotation(conventions.GODOT.quat_to_rotation(row[:4]), conventions.GODOT.to_rotation(a), tol)
        assert _same_rotation(conventions.GODOT.to_rotation(row[4:]), conventions.GODOT.to_rotation(a), tol)


def test_explicit_units_must_match_the_convention():
    r = Rotation.from_euler(conventions.UNITY, [10.0, 20.0, 30.0], degrees=True)
    assert np.allclose(r.as_euler(conventions.UNITY), [10.0, 20.0, 30.0])
    with pytest.raises(ValueError, match="ros angles are in radians"):
        Rotation.from_euler(conventions.ROS, [0.1, 0.2, 0.3], degrees=True)
    with pytest.raises(ValueError, match="unity angles are in degrees"):
        r.as_euler(conventions.UNITY, degrees=False)
    with pytest.raises(ValueError, match="hint= and lock_tol= take an Euler sequence"):
        r.as_euler(conventions.UNITY, hint=[0.0, 0.0, 0.0])


# -- poses and cameras -----------------------------------------------------------------------

from orientation import RigidTransform  # noqa: E402
from orientation.conventions import convert_camera, convert_pose, convert_pose_array  # noqa: E402


def test_pose_from_ros_to_unreal_is_worked_out():
    """ROS x forward, y left, z up, metres; Unreal x forward, y right, z up, centimetres."""
    yaw = 30 * DEG
    ros = [1.0, 2.0, 3.0, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]  # position, x y z w
    ue = convert_pose_array(ros, from_="ros", to="unreal")
    assert np.abs(ue[:3] - [100.0, -200.0, 300.0]).max() <= 4 * EPS64 * 300
    # the rotation is convert_quat's: Unreal's yaw is clockwise from above, so +30 deg CCW is -30
    assert np.abs(ue[3:] - convert_quat(ros[3:], from_="ros", to="unreal")).max() == 0
    assert np.abs(conventions.UNREAL.from_rotation(conventions.UNREAL.quat_to_rotation(ue[3:])) - [0, -30, 0]).max() <= 1e-12
    back = convert_pose_array(ue, from_="unreal", to="ros")
    assert np.abs(back - ros).max() <= 8 * EPS64 * 3


@pytest.mark.parametrize("pair", [("ros", "unity"), ("unity", "unreal"), ("gltf", "blender"), ("mujoco", "threejs")])
def test_converted_poses_move_points_to_the_same_places(pair, rng):
    """T'(k M p) = k M T(p): the same motion, in the other tool's axes and units; and
    conversion respects composition."""
    src, dst = (conventions.get(n) for n in pair)
    a = RigidTransform.random(20, rng=rng, translation_scale=3.0)
    b = RigidTransform.random(20, rng=rng, translation_scale=3.0)
    p = rng.standard_normal((20, 3))
    m = conventions._frame_change(src, dst)
    m = np.eye(3) if m is None else m
    k = src.length_unit / dst.length_unit
    ac = convert_pose(a, from_=src, to=dst)
    assert np.abs(ac.apply(k * p @ m.T) - k * a.apply(p) @ m.T).max() <= 64 * EPS64 * max(k, 1.0) * 10
    ab = convert_pose(a * b, from_=src, to=dst)
    assert ab.approx_equal(ac * convert_pose(b, from_=src, to=dst), 64 * EPS64, translation_atol=1e-12 * max(k, 1.0)).all()
    assert convert_pose(ac, from_=dst, to=src).approx_equal(a, 16 * EPS64, translation_atol=1e-13).all()


def test_pose_arrays_follow_each_tools_layout():
    q = Rotation.from_rotvec([0.1, -0.2, 0.3])
    pose = RigidTransform.from_components([1.0, 2.0, 3.0], q)
    xyzw, wxyz = q.as_quat(scalar_first=False), q.as_quat()
    assert np.array_equal(conventions.ROS.pose_to_array(pose), np.r_[1.0, 2.0, 3.0, xyzw])  # geometry_msgs/Pose
    assert np.array_equal(conventions.MUJOCO.pose_to_array(pose), np.r_[1.0, 2.0, 3.0, wxyz])  # pos, quat w x y z
    assert np.array_equal(conventions.GLTF.pose_to_array(pose), np.r_[1.0, 2.0, 3.0, xyzw])  # translation, rotation
    assert np.array_equal(conventions.BLENDER.pose_to_array(pose), np.r_[1.0, 2.0, 3.0, wxyz])
    back = conventions.ROS.pose_from_array(conventions.ROS.pose_to_array(pose))
    assert back.approx_equal(pose, 4 * EPS64)
    with pytest.raises(ValueError, match=r"\(\.\.\., 7\)"):
        conventions.ROS.pose_from_array([1.0, 2.0, 3.0, 0.0, 0.0, 1.0])
    with pytest.raises(TypeError, match="RigidTransform"):
        convert_pose(q, from_="ros", to="unity")


def test_camera_axes_between_opencv_and_opengl(rng):
    assert np.array_equal(conventions.camera_axes_change("opencv", "opengl").as_matrix(), np.diag([1.0, -1.0, -1.0]))
    t_world_gl = RigidTransform.random(10, rng=rng, translation_scale=4.0)
    t_world_cv = convert_camera(t_world_gl, from_="opengl", to="opencv")
    # the camera has not moved: a world point has the same camera coordinates, y and z flipped
    p = rng.standard_normal((10, 3))
    in_gl, in_cv = t_world_gl.apply(p, inverse=True), t_world_cv.apply(p, inverse=True)
    assert np.abs(in_cv - in_gl * [1.0, -1.0, -1.0]).max() <= 64 * EPS64 * 10
    # world_to_camera in, world_to_camera out: the same, inverted on both sides
    t_cv_world = convert_camera(t_world_gl.inv(), from_="blender", to="colmap", direction="world_to_camera")
    assert t_cv_world.approx_equal(t_world_cv.inv(), 16 * EPS64, translation_atol=1e-13).all()
    mixed = convert_camera(t_world_gl, from_="opengl", to="opencv", to_direction="world_to_camera")
    assert mixed.approx_equal(t_cv_world, 16 * EPS64, translation_atol=1e-13).all()
    # ROS: a camera_link (x forward) looking where the optical frame's z points
    link = convert_camera(t_world_cv, from_="ros_optical", to="ros")
    assert np.abs(link.apply([1.0, 0.0, 0.0], translate=False) - t_world_cv.apply([0.0, 0.0, 1.0], translate=False)).max() <= 1e-14
    same = convert_camera(t_world_cv, from_="opencv", to="colmap")
    assert np.array_equal(same.as_matrix(), t_world_cv.as_matrix())


def test_blender_camera_above_the_origin_sees_it_in_front():
    """A Blender camera with no rotation looks down world -Z; 5 m up, the origin is 5 m in
    front of it: OpenCV z = +5 (world to camera)."""
    cam = RigidTransform.from_translation([0.0, 0.0, 5.0])
    ext = convert_camera(cam, from_="blender", to="opencv", to_direction="world_to_camera")
    assert np.array_equal(ext.apply([0.0, 0.0, 0.0]), [0.0, 0.0, 5.0])
    assert np.array_equal(ext.apply([1.0, 2.0, 0.0]), [1.0, -2.0, 5.0])  # image x right, y down


def test_camera_bad_input():
    cam = RigidTransform.identity()
    with pytest.raises(ValueError, match="unknown camera frame 'vulkan'"):
        convert_camera(cam, from_="vulkan", to="opencv")
    with pytest.raises(ValueError, match="expected direction to be one of"):
        convert_camera(cam, from_="opengl", to="opencv", direction="camera_to_camera")
    with pytest.raises(ValueError, match="expected to_direction"):
        convert_camera(cam, from_="opengl", to="opencv", to_direction="up")


def test_threejs_camera():
    """three.js's own PerspectiveCamera: its position and quaternion are camera to world, it
    looks down its -z, and its view matrix is our world-to-camera transform."""
    node = _node_with_threejs()
    rng = np.random.default_rng(9)
    items = np.hstack([rng.standard_normal((20, 6)) * 3, np.tile([0.0, 1.0, 0.0], (20, 1)), rng.standard_normal((20, 3))])
    proc = _run([node, str(TOOLS / "threejs_camera.mjs")], input=json.dumps(items.tolist()))
    assert proc.returncode == 0, proc.stderr
    for v, res in zip(items, json.loads(proc.stdout)["results"]):
        cam = conventions.THREEJS.pose_from_array(res["position"] + res["quat_xyzw"])  # camera to world
        assert np.abs(cam.apply(v[9:], inverse=True) - res["point"]).max() <= 1e-12
        cv = convert_camera(cam, from_="threejs", to="opencv", to_direction="world_to_camera")
        target = cv.apply(v[3:6])
        assert np.abs(target[:2]).max() <= 1e-12 and target[2] > 0  # straight ahead, in front
        assert abs(target[2] - np.linalg.norm(v[3:6] - v[:3])) <= 1e-12
