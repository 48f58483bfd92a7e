"""orientation explore: the JSON API against the library, the server's handling of bad requests,
the command, and the page in a real browser (headless Debian Chromium driven by Playwright).

The HTTP tests always run. The browser tests need Debian's chromium at /usr/bin/chromium and
the playwright package, and skip naming them when either is missing.
"""

from __future__ import annotations

import fnmatch
import http.client
import io
import json
import math
import os
import re
import signal
import socket
import stat
import subprocess
import sys
import tempfile
import threading
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as ScipyRotation

from orientation import Rotation, conventions, interpolate_euler, slerp
from orientation.explore import ExploreServer, api
from orientation.explore.server import MAX_BODY, STATIC

EPS = float(np.finfo(np.float64).eps)
TIMEOUT = 10  # seconds for any one request
STATIC_DIR = Path(api.__file__).parent / "static"


@pytest.fixture(scope="module")
def server():
    srv = ExploreServer(0)
    thread = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()
    thread.join(TIMEOUT)


def request(server, method, path, body=None, headers=None):
    """``(status, headers, decoded JSON or raw bytes)`` of one request through urllib."""
    data = body if isinstance(body, (bytes, type(None))) else json.dumps(body).encode()
    hdrs = {"Content-Type": "application/json"} if data is not None else {}
    url = server.url.rstrip("/") + path
    req = urllib.request.Request(url, data=data, method=method, headers={**hdrs, **(headers or {})})
    try:
        with urllib.request.urlopen(req, timeout=TIMEOUT) as r:
            status, head, raw = r.status, r.headers, r.read()
    except urllib.error.HTTPError as e:
        status, head, raw = e.code, e.headers, e.read()
    is_json = head.get("Content-Type", "").startswith("application/json")
    return status, head, json.loads(raw) if is_json and raw else raw


def raw_request(server, lines: bytes) -> tuple[int, dict, bytes]:
    """Send bytes as they are (no client-side normalisation) and read one response."""
    with socket.create_connection(("127.0.0.1", server.port), timeout=TIMEOUT) as s:
        s.sendall(lines)
        reply = http.client.HTTPResponse(s)
        reply.begin()
        return reply.status, dict(reply.getheaders()), reply.read()


def post(server, path, body, **kw):
    return request(server, "POST", path, body, **kw)


def _end(rep, values, degrees=False):
    return {"rep": rep, "values": values, "degrees": degrees}


# -- the static files -----------------------------------------------------------------------


def test_the_page_and_its_files_are_served(server):
    status, head, page = request(server, "GET", "/")
    assert status == 200 and head["Content-Type"].startswith("text/html")
    assert b'<canvas id="view3d"' in page and b'src="explore.js"' in page
    assert "default-src 'self'" in head["Content-Security-Policy"] and head["X-Content-Type-Options"] == "nosniff"
    for url, name in STATIC.items():
        status, head, body = request(server, "GET", url)
        assert status == 200, url
        assert body == (STATIC_DIR / name).read_bytes(), url
        if url.endswith(".js"):
            assert head["Content-Type"].startswith("text/javascript")
    status, head, body = request(server, "HEAD", "/three/three.module.js")
    size = (STATIC_DIR / "three/three.module.js").stat().st_size
    assert status == 200 and body == b"" and int(head["Content-Length"]) == size


def test_three_js_is_shipped_with_its_licence_and_in_the_wheel():
    module = (STATIC_DIR / "three/three.module.js").read_text()
    assert "from './three.core.js'" in module and "REVISION" in (STATIC_DIR / "three/three.core.js").read_text()
    assert "MIT License" in (STATIC_DIR / "three/LICENSE").read_text()
    tomllib = pytest.importorskip("tomllib", reason="reading pyproject.toml needs Python 3.11's tomllib")
    with open(Path(__file__).parents[1] / "pyproject.toml", "rb") as f:
        patterns = tomllib.load(f)["tool"]["setuptools"]["package-data"]["orientation.explore"]
    for name in STATIC.values():  # every served file goes into the wheel
        assert any(fnmatch.fnmatch(f"static/{name}", p) and p.count("/") == name.count("/") + 1 for p in patterns)
    # every file the page loads is one the server lists, so nothing is fetched from the network
    for page in ("index.html", "explore.js", "scene.js"):
        text = (STATIC_DIR / page).read_text()
        assert "http://" not in text.replace("http://www.w3.org", "") and "https://" not in text
        for ref in re.findall(r"""(?:src|href)="([^"]+)"|from '([^']+)'""", text):
            target = next(r for r in ref if r)
            if target.startswith("data:"):
                continue
            assert "/" + os.path.normpath(os.path.join(os.path.dirname(page), target)).lstrip("./") in STATIC, target


# -- the JSON API against the library --------------------------------------------------------


def test_info_lists_the_24_sequences_and_every_convention(server):
    status, _, info = request(server, "GET", "/api/info")
    assert status == 200
    names = [s["name"] for s in info["sequences"]]
    assert len(set(names)) == 24 and sum(n[6:].isupper() for n in names) == 12
    for s in names:
        Rotation.from_euler(s[6:], [0.1, 0.2, 0.3])  # each one is a sequence the library takes
    assert [c["name"] for c in info["conventions"]] == list(conventions.names())
    assert info["views"] == [n for n in conventions.names() if conventions.get(n).axes is not None]
    unity = next(c for c in info["conventions"] if c["name"] == "unity")
    assert unity["handedness"] == "left" and unity["euler"]["labels"] == list(conventions.UNITY.angle_names)


def _library_outputs(r: Rotation, degrees: bool) -> dict[str, np.ndarray]:
    axis, angle = r.as_axis_angle(degrees=degrees)
    out = {
        "quat": r.as_quat(), "quat:xyzw": r.as_quat(scalar_first=False), "matrix": r.as_matrix().ravel(),
        "axis-angle": np.append(axis, angle), "rotvec": r.as_rotvec(degrees=degrees), "mrp": r.as_mrp(),
        "unity": r.as_euler(conventions.UNITY, gimbal="ignore"), "ros": r.as_euler(conventions.ROS, gimbal="ignore"),
        "gltf:quat": conventions.GLTF.rotation_to_quat(r), "jpl:quat": conventions.JPL.rotation_to_quat(r),
    }  # fmt: skip
    for seq in api.SEQUENCES:
        out[f"euler:{seq}"] = r.as_euler(seq, degrees=degrees, gimbal="ignore")
    return out


_M = Rotation.from_rotvec([0.3, -1.1, 2.0]).as_matrix()
CONVERSIONS = [
    ("euler:ZYX", [30, 20, 10], True, lambda: Rotation.from_euler("ZYX", [30, 20, 10], degrees=True)),
    ("euler:xzx", [0.5, 2.9, -1.0], False, lambda: Rotation.from_euler("xzx", [0.5, 2.9, -1.0])),
    ("quat", [1, 2, 3, 4], False, lambda: Rotation.from_quat([1, 2, 3, 4])),
    ("quat:xyzw", [0.0, 0.0, 1.0, 0.0], False, lambda: Rotation.from_quat([0, 0, 1, 0], scalar_first=False)),
    ("matrix", _M.ravel().tolist(), False, lambda: Rotation.from_matrix(_M)),
    ("axis-angle", [1, 1, 0, 180], True, lambda: Rotation.from_axis_angle([1, 1, 0], 180, degrees=True)),
    ("rotvec", [1e-12, 0, -2e-12], False, lambda: Rotation.from_rotvec([1e-12, 0, -2e-12])),
    ("mrp", [0.2, -0.4, 0.9], False, lambda: Rotation.from_mrp([0.2, -0.4, 0.9])),
    ("unity", [10, 20, 30], False, lambda: Rotation.from_euler(conventions.UNITY, [10, 20, 30])),
    ("ros", [0.1, 1.5707963267948966, -0.3], False, lambda: Rotation.from_euler(conventions.ROS, [0.1, math.pi / 2, -0.3])),
    ("gltf:quat", [0.5, 0.5, 0.5, 0.5], False, lambda: conventions.GLTF.quat_to_rotation([0.5, 0.5, 0.5, 0.5])),
]


@pytest.mark.parametrize("source, values, degrees, expected", CONVERSIONS, ids=[c[0] for c in CONVERSIONS])
def test_convert_answers_the_library_s_own_numbers(server, source, values, degrees, expected):
    r = expected()
    reps = list(_library_outputs(r, degrees))
    status, _, ans = post(server, "/api/convert", {
        "input": _end(source, [str(v) for v in values], degrees), "outputs": reps, "degrees": degrees,
    })  # fmt: skip
    assert status == 200, ans
    assert ans["quat"] == r.as_quat().tolist()
    for name, want in _library_outputs(r, degrees).items():
        got = ans["outputs"][name]
        assert got["values"] == want.tolist(), name  # the same bits: JSON carries floats exactly
        assert 0.0 <= got["roundtrip"] <= 8.0, name
        if name.startswith("euler:"):
            locked, distance = r.gimbal_lock(name[6:], degrees=degrees)
            assert got["locked"] == bool(locked) and got["distance"] == float(distance)
    assert math.isclose(ans["angle"], float(r.magnitude()) * (180 / math.pi if degrees else 1), rel_tol=4 * EPS)


def test_convert_agrees_with_scipy():
    ans = api.convert({"input": _end("euler:ZYX", [30, 20, 10], True), "outputs": ["quat:xyzw", "euler:xyz"],
                       "degrees": True})  # fmt: skip
    ref = ScipyRotation.from_euler("ZYX", [30, 20, 10], degrees=True)
    q, want = np.array(ans["outputs"]["quat:xyzw"]["values"]), ref.as_quat()
    assert np.max(np.abs(q - np.sign(q @ want) * want)) <= 4 * EPS
    assert np.allclose(ans["outputs"]["euler:xyz"]["values"], ref.as_euler("xyz", degrees=True), rtol=0, atol=64 * EPS * 180)


def test_notes_say_what_was_done_to_the_input():
    quat = api.convert({"input": _end("quat", [2, 0, 0, 0]), "outputs": []})
    assert quat["note"] == "normalised from length 2"
    m = api.convert({"input": _end("matrix", [1, 1e-6, 0, 0, 1, 0, 0, 0, 1]), "outputs": []})
    assert m["note"].startswith("not orthonormal")
    assert api.convert({"input": _end("matrix", np.eye(3).ravel().tolist()), "outputs": []})["note"] == ""


def _rot(axis: str, degrees: float) -> np.ndarray:
    """The elementary rotation matrix, written out (the test's own oracle)."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    i = "xyz".index(axis.lower())
    m = np.eye(3)
    j, k = (i + 1) % 3, (i + 2) % 3
    m[j, j], m[j, k], m[k, j], m[k, k] = c, -s, s, c
    return m


@pytest.mark.parametrize("seq", ["ZYX", "xyz", "ZXZ", "yxy"])
def test_gimbal_rings_turn_in_the_sequence_s_order(seq):
    angles = [25.0, 40.0, -70.0]
    ans = api.convert({"input": _end(f"euler:{seq}", angles, True), "outputs": [],
                       "gimbal": {"seq": seq, "angles": angles, "mode": "given"}})  # fmt: skip
    g = ans["gimbal"]
    assert g["angles"] == angles and g["seq"] == seq
    # outermost first: intrinsic A, B, C turn in that order; extrinsic a, b, c in reverse
    order = [0, 1, 2] if seq.isupper() else [2, 1, 0]
    assert [ring["slider"] for ring in g["rings"]] == order
    frame = np.eye(3)
    for ring, k in zip(g["rings"], order):
        frame = frame @ _rot(seq[k], angles[k])
        placement = np.array(ring["placement"])
        # each ring is a circle about the scene's z, placed so that z is its turned axis
        assert np.allclose(placement[:, 2], frame[:, "xyz".index(seq[k].lower())], atol=8 * EPS)
        assert np.allclose(placement.T @ placement, np.eye(3), atol=8 * EPS) and np.linalg.det(placement) > 0
    assert np.allclose(frame, Rotation.from_euler(seq, angles, degrees=True).as_matrix(), atol=8 * EPS)
    assert np.allclose(np.array(ans["view"]["matrix"]), frame, atol=8 * EPS)


@pytest.mark.parametrize("seq, middle, state", [
    ("ZYX", 90, "locked"), ("ZYX", -90, "locked"), ("ZYX", 87, "near"), ("ZYX", 60, "free"),
    ("zxz", 0, "locked"), ("zxz", 180, "locked"), ("zxz", 3, "near"), ("XYX", 45, "free"),
])  # fmt: skip
def test_the_gimbal_lock_indicator_is_the_library_s(seq, middle, state):
    angles = [40.0, float(middle), 10.0]
    g = api.convert({"input": _end(f"euler:{seq}", angles, True), "outputs": [],
                     "gimbal": {"seq": seq, "angles": angles, "mode": "given"}})["gimbal"]  # fmt: skip
    r = Rotation.from_euler(seq, angles, degrees=True)
    locked, distance = r.gimbal_lock(seq, degrees=True)
    assert g["locked"] == bool(locked) and g["distance"] == float(distance)
    assert {"locked": g["locked"], "near": g["near"] and not g["locked"]} == {"locked": state == "locked",
                                                                               "near": state == "near"}  # fmt: skip
    if g["locked"]:  # two rings about one axis: the outer and the inner ring's axes are parallel
        outer, inner = (np.array(ring["placement"])[:, 2] for ring in (g["rings"][0], g["rings"][2]))
        assert abs(abs(outer @ inner) - 1) <= 8 * EPS


def _sliders(q: np.ndarray, seq: str, angles, mode: str) -> dict:
    return api.convert({"input": _end("quat", q.tolist()), "outputs": [],
                        "gimbal": {"seq": seq, "angles": angles, "mode": mode}})["gimbal"]  # fmt: skip


@pytest.mark.parametrize("set_to, hint, want", [
    ([40, 90, 10], [40, 90, 10], [40, 90, 10]),  # at the lock, the split the sliders had, not (30, 90, 0)
    ([10, 80, 20], [-170, 100, -160], [-170, 100, -160]),  # the equivalent triple past the middle's 90
    ([170, 20, -175], [175, 21, 179], [170, 20, -175]),  # the nearest is 185; the sliders end at 180
])  # fmt: skip
def test_sliders_follow_the_nearest_angles_without_jumping(set_to, hint, want):
    q = Rotation.from_euler("ZYX", set_to, degrees=True).as_quat()
    r = Rotation.from_quat(q)  # as the API reads it
    g = _sliders(q, "ZYX", hint, "nearest")
    assert np.allclose(g["angles"], want, rtol=0, atol=1e-12)
    assert Rotation.from_euler("ZYX", g["angles"], degrees=True).angle_to(r) <= 8 * EPS
    assert _sliders(q, "ZYX", hint, "fresh")["angles"] == r.as_euler("ZYX", degrees=True, gimbal="ignore").tolist()
    assert _sliders(q, "ZYX", hint, "given")["angles"] == [float(h) for h in hint]


def test_a_tool_s_view_draws_its_axes_where_they_point():
    r = Rotation.from_euler(conventions.UNITY, [10, 20, 30])
    ans = api.convert({"input": _end("unity", [10, 20, 30]), "outputs": [], "view": "unity"})["view"]
    b = np.array([a["direction"] for a in ans["axes"]]).T
    assert np.array_equal(b, conventions.UNITY.basis) and np.linalg.det(b) < 0 and ans["handedness"] == "left"
    assert "left-handed" in ans["text"] and ans["axes"][2]["label"] == "z (forward)"
    # the same motion in the scene's (forward, left, up): as Unity's angles converted to ROS's frame
    same = Rotation.from_euler(conventions.ROS, conventions.convert_euler([10, 20, 30], from_="unity", to="ros"))
    assert np.allclose(np.array(ans["matrix"]), same.as_matrix(), atol=8 * EPS)
    assert np.allclose(ans["nose"], same.as_matrix()[:, 0], atol=8 * EPS)
    plain = api.convert({"input": _end("unity", [10, 20, 30]), "outputs": []})["view"]
    assert np.array_equal(np.array(plain["matrix"]), r.as_matrix()) and plain["handedness"] == "right"


def test_interpolate_answers_slerp_both_ways_and_euler_interpolation(server):
    a, b = [10.0, 20.0, 30.0], [170.0, -40.0, 100.0]
    status, _, ans = post(server, "/api/interpolate", {
        "a": _end("euler:ZYX", a, True), "b": _end("rotvec", [0.3, -0.2, 2.5]), "seq": "ZYX", "t": 0.3,
        "samples": 33, "degrees": True,
    })  # fmt: skip
    assert status == 200, ans
    ra, rb = Rotation.from_euler("ZYX", a, degrees=True), Rotation.from_rotvec([0.3, -0.2, 2.5])
    eb = rb.as_euler("ZYX", degrees=True)
    want = {
        "slerp short": slerp(ra, rb, 0.3), "slerp long": slerp(ra, rb, 0.3, path="long"),
        "euler ZYX": Rotation.from_euler("ZYX", interpolate_euler(np.array(a), eb, 0.3, degrees=True), degrees=True),
    }
    assert [m["name"] for m in ans["methods"]] == list(want)
    angle = math.degrees(float(ra.angle_to(rb)))
    assert math.isclose(ans["angle"], angle, rel_tol=4 * EPS)
    for m in ans["methods"]:
        at = want[m["name"]]
        assert m["quat"] == at.as_quat().tolist()
        assert np.allclose(np.array(m["matrix"]), at.as_matrix(), atol=8 * EPS)
        path = np.array(m["path"])
        assert path.shape == (33, 3) and np.allclose(np.linalg.norm(path, axis=1), 1, atol=8 * EPS)
        assert np.allclose(path[0], ra.as_matrix()[:, 0], atol=16 * EPS)
        assert np.allclose(path[-1], rb.as_matrix()[:, 0], atol=16 * EPS)
    lengths = {m["name"]: m["length"] for m in ans["methods"]}
    assert math.isclose(lengths["slerp short"], angle, rel_tol=1e-9)
    assert math.isclose(lengths["slerp long"], 360 - angle, rel_tol=1e-9)
    assert lengths["euler ZYX"] > angle  # not the geodesic


def test_euler_interpolation_uses_the_angles_given_in_its_sequence():
    # 170 to -170 the short way round goes through 180, as interpolate_euler does
    ans = api.interpolate({"a": _end("euler:ZYX", [170, 0, 0], True), "b": _end("euler:ZYX", [-170, 0, 0], True),
                           "seq": "ZYX", "t": 0.5, "degrees": True, "samples": 3})  # fmt: skip
    euler = ans["methods"][2]
    assert np.allclose(euler["euler"], [180, 0, 0], atol=1e-12) and math.isclose(euler["length"], 20, rel_tol=1e-12)


# -- bad requests ----------------------------------------------------------------------------

_GOOD = {"input": _end("quat", [1, 0, 0, 0]), "outputs": ["quat"]}


def _with(**changes):
    return {**_GOOD, **changes}


def _library_message(fn) -> str:
    try:
        fn()
    except ValueError as exc:
        return str(exc)
    raise AssertionError("expected the library to refuse")


BAD_JSON = [
    ("malformed", "/api/convert", b"{not json", 400, "malformed JSON"),
    ("truncated", "/api/convert", b'{"input": {"rep": "quat"', 400, "malformed JSON"),
    ("nan literal", "/api/convert", b'{"input": NaN}', 400, "malformed JSON"),
    ("not utf-8", "/api/convert", b'{"input": "\xff"}', 400, "UTF-8"),
    ("deeply nested", "/api/convert", b"[" * 30000 + b"]" * 30000, 400, "nested too deeply"),
    ("a list", "/api/convert", b"[1, 2]", 400, "expected a JSON object"),
    ("a number", "/api/interpolate", b"3", 400, "expected a JSON object"),
]


@pytest.mark.parametrize("path, body, status, needle", [c[1:] for c in BAD_JSON], ids=[c[0] for c in BAD_JSON])
def test_malformed_json_is_a_400_with_a_message(server, path, body, status, needle):
    got, head, ans = post(server, path, body)
    assert got == status and needle in ans["error"] and head["Connection"] == "close"


BAD_SHAPES = [
    ("missing input", {"outputs": []}, 400, "input"),
    ("missing outputs", {"input": _end("quat", [1, 0, 0, 0])}, 400, "missing key 'outputs'"),
    ("input not an object", _with(input=[1, 0, 0, 0]), 400, "expected an object with keys rep"),
    ("too few numbers", _with(input=_end("quat", [1, 0, 0])), 400, "expected 4 numbers (w, x, y, z), got 3"),
    ("too many numbers", _with(input=_end("matrix", [0] * 10)), 400, "expected 9 numbers"),
    ("values not a list", _with(input=_end("mrp", "0 0 0")), 400, "values: expected list"),
    ("nested values", _with(input=_end("quat", [[1, 0], [0, 0]])), 400, "expected 4 numbers"),
    ("a boolean value", _with(input=_end("rotvec", [True, 0, 0])), 400, "expected numbers or strings"),
    ("a null value", _with(input=_end("rotvec", [None, 0, 0])), 400, "expected numbers or strings"),
    ("unknown representation", _with(input=_end("quaternion", [1, 0, 0, 0])), 400, "unknown representation"),
    ("bad sequence", _with(input=_end("euler:ZZY", [0, 0, 0])), 400, "invalid Euler sequence 'ZZY'"),
    ("two-axis sequence", _with(input=_end("euler:ZY", [0, 0, 0])), 400, "three-axis"),
    ("no quaternion type", _with(input=_end("bunge:quat", [1, 0, 0, 0])), 400, "has no quaternion type"),
    ("no euler angles", _with(input=_end("gltf", [0, 0, 0])), 400, "has no Euler angles"),
    ("unknown output", _with(input=_end("quat", [1, 0, 0, 0]), outputs=["nope"]), 400, "unknown representation 'nope'"),
    ("outputs not a list", _with(outputs="quat"), 400, "outputs: expected list"),
    ("too many outputs", _with(outputs=["quat"] * 65), 400, "at most 64"),
    ("degrees not a bool", _with(degrees="yes"), 400, "degrees: expected bool"),
    ("view without axes", _with(view="eigen"), 400, "names no physical axes"),
    ("unknown view", _with(view="nowhere"), 400, "unknown convention"),
    ("gimbal mode", _with(gimbal={"seq": "ZYX", "mode": "drive"}), 400, "gimbal.mode"),
    ("gimbal angles", _with(gimbal={"seq": "ZYX", "angles": [1, 2], "mode": "given"}), 400, "expected 3 numbers"),
    ("huge name", _with(input=_end("q" * 5000, [1])), 400, "expected a representation name"),
]


@pytest.mark.parametrize("body, status, needle", [c[1:] for c in BAD_SHAPES], ids=[c[0] for c in BAD_SHAPES])
def test_wrong_shapes_and_names_are_a_400_with_a_message(server, body, status, needle):
    got, _, ans = post(server, "/api/convert", body)
    assert got == status and needle in ans["error"], ans


def _interp(**changes):
    base = {"a": _end("quat", [1, 0, 0, 0]), "b": _end("quat", [0, 1, 0, 0]), "seq": "ZYX", "t": 0.5}
    return {**base, **changes}


BAD_INTERPOLATIONS = [
    ("t outside", _interp(t=1.5), 400, "t: expected a number in [0, 1]"),
    ("t a string", _interp(t="0.5"), 400, "t: expected int or float"),
    ("too many samples", _interp(samples=10**6), 400, "samples: expected an integer in [2, 513]"),
    ("one sample", _interp(samples=1), 400, "samples"),
    ("missing b", {"a": _end("quat", [1, 0, 0, 0]), "seq": "ZYX", "t": 0}, 400, "b: expected an object"),
    ("bad seq", _interp(seq="ABC"), 400, "invalid Euler sequence"),
    ("zero quaternion", _interp(b=_end("quat", [0, 0, 0, 0])), 422, "b: "),
]


@pytest.mark.parametrize("body, status, needle", [c[1:] for c in BAD_INTERPOLATIONS],
                         ids=[c[0] for c in BAD_INTERPOLATIONS])  # fmt: skip
def test_bad_interpolation_requests(server, body, status, needle):
    got, _, ans = post(server, "/api/interpolate", body)
    assert got == status and needle in ans["error"], ans


INVALID = [
    ("zero quaternion", _end("quat", [0, 0, 0, 0]), lambda: Rotation.from_quat([0, 0, 0, 0]), None),
    ("reflection", _end("matrix", [1, 0, 0, 0, 1, 0, 0, 0, -1]),
     lambda: Rotation.from_matrix(np.diag([1.0, 1.0, -1.0])), None),
    ("singular", _end("matrix", [0] * 9), lambda: Rotation.from_matrix(np.zeros((3, 3))), None),
    ("zero axis", _end("axis-angle", [0, 0, 0, 1]), lambda: Rotation.from_axis_angle([0, 0, 0], 1.0), None),
]


@pytest.mark.parametrize("spec, library, index", [c[1:] for c in INVALID], ids=[c[0] for c in INVALID])
def test_no_rotation_is_a_422_with_the_library_s_message(server, spec, library, index):
    got, _, ans = post(server, "/api/convert", _with(input=spec))
    assert got == 422 and ans == {"error": _library_message(library), "index": index}


@pytest.mark.parametrize("typed, index, message", [
    (["1", "abc", "0", "0"], 1, "x: expected a number, got 'abc'"),
    (["1", "0", "", "0"], 2, "y: expected a number, got ''"),
    (["nan", "0", "0", "0"], 0, "w: expected a finite number, got 'nan'"),
    (["1", "0", "0", "1e999"], 3, "z: expected a finite number, got '1e999'"),
])  # fmt: skip
def test_a_number_that_does_not_parse_names_its_field(server, typed, index, message):
    got, _, ans = post(server, "/api/convert", _with(input=_end("quat", typed)))
    assert got == 422 and ans == {"error": message, "index": index}


def test_bodies_over_the_cap_are_refused_unread(server):
    status, head, body = raw_request(server, (
        "POST /api/convert HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nContent-Type: application/json\r\n"
        "Content-Length: 1000000000\r\n\r\n{" % server.port).encode())  # fmt: skip
    assert status == 413 and str(MAX_BODY) in json.loads(body)["error"]
    big = json.dumps(_with(outputs=["quat"] * 20000)).encode()
    assert len(big) > MAX_BODY
    status, _, ans = post(server, "/api/convert", big)
    assert status == 413 and "at most" in ans["error"]


@pytest.mark.parametrize("headers, status, needle", [
    ({"Content-Type": "text/plain"}, 415, "expected Content-Type application/json"),
    ({"Origin": "http://evil.example"}, 403, "are not served"),
    ({"Host": "evil.example"}, 400, "unexpected Host header"),
])  # fmt: skip
def test_foreign_requests_are_refused(server, headers, status, needle):
    got, _, ans = post(server, "/api/convert", json.dumps(_GOOD).encode(), headers=headers)
    assert got == status and needle in ans["error"]


def test_own_origin_and_localhost_are_served(server):
    for headers in ({"Origin": server.url.rstrip("/")}, {"Host": f"localhost:{server.port}"}):
        assert post(server, "/api/convert", _GOOD, headers=headers)[0] == 200


@pytest.mark.parametrize("lines, status, needle", [
    (b"POST /api/convert HTTP/1.1\r\nHost: H\r\nContent-Type: application/json\r\n\r\n", 411, "Content-Length"),
    (b"POST /api/convert HTTP/1.1\r\nHost: H\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"
     b"2\r\n{}\r\n0\r\n\r\n", 411, "Transfer-Encoding"),
    (b"POST /api/convert HTTP/1.1\r\nHost: H\r\nContent-Type: application/json\r\nContent-Length: -5\r\n\r\n",
     400, "byte count"),
    (b"GARBAGE\r\n\r\n", 400, "Bad request"),
    (b"GET / HTTP/1.1\r\n\r\n", 400, "Host"),
])  # fmt: skip
def test_requests_without_a_proper_length_or_form(server, lines, status, needle):
    lines = lines.replace(b"Host: H", b"Host: 127.0.0.1:%d" % server.port)
    got, _, body = raw_request(server, lines)
    assert got == status and needle.lower() in json.loads(body)["error"].lower()


TRAVERSALS = [
    "/../../../../../etc/passwd", "/three/../../server.py", "/../api.py", "/%2e%2e/%2e%2e/etc/passwd",
    "/three/..%2f..%2fapi.py", "//etc/passwd", "/static/index.html", "/api.py", "/__init__.py",
    "/three/README", "/index.html%00.js", "/three\\..\\api.py", "/explore.js/", "/./explore.js",
]


@pytest.mark.parametrize("path", TRAVERSALS)
def test_only_its_own_files_are_served(server, path):
    status, head, body = raw_request(server, b"GET %s HTTP/1.1\r\nHost: 127.0.0.1:%d\r\n\r\n" % (path.encode(), server.port))
    assert status == 404 and head["Content-Type"] == "application/json"
    assert json.loads(body)["error"].startswith("no such file") and b"import" not in body and b"root:" not in body


@pytest.mark.parametrize("method, path, status, allow", [
    ("GET", "/api/nothing", 404, None), ("POST", "/api/nothing", 404, None), ("GET", "/favicon.ico", 404, None),
    ("POST", "/", 405, "GET, HEAD"), ("GET", "/api/convert", 405, "POST"), ("PUT", "/api/convert", 405, "POST"),
    ("DELETE", "/", 405, "GET, HEAD"), ("PATCH", "/api/info", 405, "GET, HEAD"), ("OPTIONS", "/", 405, "GET, HEAD"),
    ("BREW", "/explore.js", 405, "GET, HEAD"), ("HEAD", "/api/interpolate", 405, "POST"),
])  # fmt: skip
def test_unknown_routes_and_wrong_methods(server, method, path, status, allow):
    got, head, body = request(server, method, path, b"{}" if method in ("POST", "PUT", "PATCH") else None)
    assert got == status and head.get("Allow") == allow
    if method != "HEAD":
        assert body["error"]


def test_the_server_keeps_serving_after_bad_requests(server):
    for _ in range(3):
        post(server, "/api/convert", b"{bad")
        raw_request(server, b"GARBAGE\r\n\r\n")
    assert post(server, "/api/convert", _GOOD)[0] == 200


# -- the command -----------------------------------------------------------------------------


def _start(*args: str, env: dict | None = None) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen(
        [sys.executable, "-m", "orientation", "explore", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, env={**os.environ, **(env or {})},
    )  # fmt: skip
    line = proc.stdout.readline()
    match = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    if match is None:
        proc.kill()
        raise AssertionError(f"no address printed: {line!r} {proc.stderr.read()!r}")
    return proc, match.group(0)


def _stop(proc: subprocess.Popen) -> tuple[int, str, str]:
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=TIMEOUT)
    return proc.returncode, out, err


def _outward_address() -> str | None:
    """This machine's address on its default route, if it has one (nothing is sent)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("10.255.255.255", 1))
        except OSError:
            return None
        address = s.getsockname()[0]
    return None if address.startswith("127.") else address


def test_the_server_binds_loopback_only(server):
    assert server.server_address[0] == "127.0.0.1"
    outward = _outward_address()
    if outward is not None:
        with socket.socket() as s:
            s.settimeout(TIMEOUT)
            assert s.connect_ex((outward, server.port)) != 0


def test_explore_prints_its_address_serves_and_stops_cleanly_on_ctrl_c():
    proc, url = _start("--no-browser")
    try:
        with urllib.request.urlopen(url, timeout=TIMEOUT) as r:
            assert r.status == 200 and b"orientation explore" in r.read()
    finally:
        status, out, err = _stop(proc)
    assert status == 0 and "stopped" in out and err == ""


def test_explore_port_option_and_a_port_in_use(server):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc, url = _start("--no-browser", "--port", str(port))
    assert url == f"http://127.0.0.1:{port}/"
    assert _stop(proc)[0] == 0
    busy = subprocess.run([sys.executable, "-m", "orientation", "explore", "--no-browser", "--port", str(server.port)],
                          capture_output=True, text=True, timeout=TIMEOUT)  # fmt: skip
    assert busy.returncode == 2 and busy.stderr.startswith("orientation: error: ") and "in use" in busy.stderr
    bad = subprocess.run([sys.executable, "-m", "orientation", "explore", "--port", "70000"],
                         capture_output=True, text=True, timeout=TIMEOUT)  # fmt: skip
    assert bad.returncode == 2 and "70000" in bad.stderr


def test_explore_opens_the_browser_unless_told_not_to(tmp_path):
    opened = tmp_path / "opened"
    browser = tmp_path / "browser"
    browser.write_text(f"#!{sys.executable}\nimport sys\nopen({str(opened)!r}, 'w').write(sys.argv[1])\n")
    browser.chmod(browser.stat().st_mode | stat.S_IEXEC)
    proc, url = _start(env={"BROWSER": str(browser)})
    try:
        for _ in range(100):
            if opened.exists() and opened.read_text():
                break
            threading.Event().wait(0.05)
    finally:
        assert _stop(proc)[0] == 0
    assert opened.read_text() == url


def test_explore_help_names_its_options(capsys):
    from orientation.cli import main

    assert main(["explore", "--help"]) == 0
    text = capsys.readouterr().out
    assert "--port" in text and "--no-browser" in text and "127.0.0.1" in text


# -- the page in a real browser --------------------------------------------------------------

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]  # fmt: skip


@pytest.fixture(scope="module")
def browser(server):
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"the browser tests need Debian's chromium at {CHROMIUM}: apt-get install chromium")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("the browser tests need Playwright for Python: pip install playwright (in the [test] extra)")
    api.warm()  # the first interpolation loads the compiled kernels
    with tempfile.TemporaryDirectory() as profile, sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, args=CHROMIUM_FLAGS, headless=True,
            viewport={"width": 1400, "height": 1500}, bypass_csp=True,  # for Playwright's own page scripts
        )  # fmt: skip
        context.set_default_timeout(30000)
        yield context
        context.close()


class Page:
    """One fresh page of the explorer, with helpers to type, wait and read back."""

    def __init__(self, context, url):
        self.page = context.new_page()
        self.errors: list[str] = []
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("console", self._console)
        self.page.goto(url)
        self.page.wait_for_function("document.body.dataset.ready === '1'")
        self.page.select_option("#digits", "full")
        self.settle()

    def _console(self, message):
        # the browser logs every 4xx answer of the API; those are the tests' own bad input
        refused = "Failed to load resource" in message.text and "/api/" in message.location.get("url", "")
        if message.type == "error" and not refused:
            self.errors.append(message.text)

    def settle(self):
        """Wait until no request is in flight and two frames have been drawn: first two
        frames, so that an input event the browser queued behind a key press has started
        its request, then no request pending, then two frames for the drawing."""
        frames = "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"
        self.page.evaluate(frames)
        self.page.wait_for_function("document.body.dataset.pending === '0'")
        self.page.evaluate(frames)

    def field(self, name):
        return self.page.locator(f"#f-{name} input")

    def type(self, name, values):
        inputs = self.field(name)
        assert inputs.count() == len(values)
        for k, v in enumerate(values):
            inputs.nth(k).fill(str(v))
        self.settle()

    def paste(self, name, values):
        """Set every number of a field at once, as a paste would, with one input event."""
        self.field(name).evaluate_all(
            "(els, values) => { els.forEach((e, k) => { e.value = values[k]; });"
            " els[els.length - 1].dispatchEvent(new Event('input')); }", [str(v) for v in values])
        self.settle()

    def read(self, name):
        return [float(v) for v in self.field(name).evaluate_all("els => els.map(e => e.value)")]

    def texts(self, name):
        return self.field(name).evaluate_all("els => els.map(e => e.value)")

    def png(self, selector):
        from PIL import Image

        return np.asarray(Image.open(io.BytesIO(self.page.locator(selector).screenshot())).convert("RGB")).astype(int)


@pytest.fixture
def page(browser, server):
    p = Page(browser, server.url)
    yield p
    assert p.errors == []
    p.page.close()


FIELDS = {  # field -> the representation it shows
    "quat": "quat", "quat_xyzw": "quat:xyzw", "matrix": "matrix", "axis_angle": "axis-angle", "rotvec": "rotvec",
    "mrp": "mrp", "euler": "euler:ZYX", "tool": "unity", "tool_quat": "gltf:quat",
}  # fmt: skip


def _expected_fields(r: Rotation, degrees: bool) -> dict[str, list[float]]:
    lib = _library_outputs(r, degrees)
    return {f: lib[rep].tolist() for f, rep in FIELDS.items()}


TYPED = [
    ("quat", [1, 2, 3, 4], lambda: Rotation.from_quat([1, 2, 3, 4])),
    ("quat_xyzw", [0.1, -0.7, 0.2, -0.6], lambda: Rotation.from_quat([0.1, -0.7, 0.2, -0.6], scalar_first=False)),
    ("matrix", _M.ravel().tolist(), lambda: Rotation.from_matrix(_M)),
    ("axis_angle", [1, 2, 3, 120], lambda: Rotation.from_axis_angle([1, 2, 3], 120, degrees=True)),
    ("rotvec", [10, -20, 30], lambda: Rotation.from_rotvec([10, -20, 30], degrees=True)),
    ("mrp", [0.3, 0.1, -0.5], lambda: Rotation.from_mrp([0.3, 0.1, -0.5])),
    ("euler", [-100, 45, 170], lambda: Rotation.from_euler("ZYX", [-100, 45, 170], degrees=True)),
    ("tool", [10, 20, 30], lambda: Rotation.from_euler(conventions.UNITY, [10, 20, 30])),
    ("tool_quat", [0.5, -0.5, 0.5, 0.5], lambda: conventions.GLTF.quat_to_rotation([0.5, -0.5, 0.5, 0.5])),
]


def test_typing_into_any_field_updates_every_other_field(page):
    for source, values, expected in TYPED:
        page.type(source, values)
        want = _expected_fields(expected(), True)
        for name, numbers in want.items():
            if name == source:
                assert page.read(name) == [float(v) for v in values]  # what was typed stays
            else:
                assert page.read(name) == numbers, (source, name)
        roundtrips = page.page.locator(".roundtrip").all_text_contents()
        assert len(roundtrips) == len(FIELDS) and all(re.fullmatch(r"round trip \d+\.\d\d eps", t) for t in roundtrips)


def test_radians_other_sequences_and_tools(page):
    page.page.select_option("#unit", "rad")
    page.page.select_option("#f-euler select", "xzy")  # extrinsic
    page.page.select_option("#f-tool select", "ros")
    page.settle()
    page.type("euler", [0.5, -1.2, 3.0])
    r = Rotation.from_euler("xzy", [0.5, -1.2, 3.0])
    assert page.read("quat") == r.as_quat().tolist()
    assert page.read("tool") == r.as_euler(conventions.ROS, gimbal="ignore").tolist()
    assert page.read("axis_angle")[3] == r.as_axis_angle()[1].tolist()
    page.type("tool", [0.1, 0.2, 0.3])
    r = Rotation.from_euler(conventions.ROS, [0.1, 0.2, 0.3])
    assert page.read("euler") == r.as_euler("xzy").tolist() and page.read("rotvec") == r.as_rotvec().tolist()
    table = page.page.locator("#sequence-table tbody tr[data-seq='ZXZ'] td").nth(1).text_content()
    assert [float(x) for x in table.split(",")] == r.as_euler("ZXZ").tolist()
    # a select changed again before the answer to the first change came: that answer is for another tool
    page.page.locator("#f-tool select").evaluate(
        "s => { for (const v of ['godot', 'mujoco']) { s.value = v; s.dispatchEvent(new Event('change')); } }")
    page.settle()
    assert page.read("tool") == r.as_euler(conventions.MUJOCO, gimbal="ignore").tolist()


def test_invalid_input_is_marked_with_the_library_s_message_and_nothing_else_changes(page):
    page.paste("euler", [30, -50, 120])
    before = {name: page.texts(name) for name in FIELDS}
    page.paste("matrix", [1, 0, 0, 0, 1, 0, 0, 0, -1])
    box = page.page.locator("#f-matrix")
    assert "invalid" in box.get_attribute("class")
    assert box.locator(".error").text_content() == _library_message(lambda: Rotation.from_matrix(np.diag([1.0, 1, -1])))
    after = {name: page.texts(name) for name in FIELDS if name != "matrix"}
    assert after == {name: v for name, v in before.items() if name != "matrix"}
    page.field("quat").nth(1).fill("abc")
    page.settle()
    assert page.page.locator("#f-quat .error").text_content() == "x: expected a number, got 'abc'"
    assert "bad" in page.field("quat").nth(1).get_attribute("class")
    assert page.texts("euler") == before["euler"]
    page.field("quat").nth(1).fill("0.5")
    page.settle()
    r = Rotation.from_quat([float(v) for v in page.texts("quat")])
    assert page.page.locator("#f-quat .error").text_content() == "" and page.page.locator(".invalid").count() == 0
    assert page.read("matrix") == r.as_matrix().ravel().tolist()


def _lamp(page):
    return page.page.locator("#lock").get_attribute("data-state")


def _until(condition, timeout=5.0):
    """Poll ``condition`` for up to ``timeout`` seconds (the caller asserts it afterwards)."""
    import time

    end = time.monotonic() + timeout
    while not condition() and time.monotonic() < end:
        time.sleep(0.02)


def test_driving_the_sliders_into_gimbal_lock_lights_the_indicator(page):
    for seq, start, lock in (("ZYX", 80, 90), ("zxz", 8, 0)):  # Tait-Bryan, and proper Euler (extrinsic)
        _drive_into_lock(page, seq, start, lock)


def _drive_into_lock(page, seq, start, lock):
    page.page.select_option("#slider-seq", seq)
    page.page.select_option("#f-euler select", seq)
    for k, value in enumerate([40, start, 10]):
        page.page.fill(f"#slider-{k}", str(value))
    page.settle()
    middle = page.page.locator("#slider-1")
    middle.focus()
    key = "ArrowRight" if lock > start else "ArrowLeft"
    seen = []
    for step in range(abs(lock - start) + 1):
        angles = [40.0, float(start + step * (1 if lock > start else -1)), 10.0]
        assert float(middle.input_value()) == angles[1]
        r = Rotation.from_euler(seq, angles, degrees=True)
        locked, near = r.gimbal_lock(seq, degrees=True)[0], r.gimbal_lock(seq, degrees=True, tol=5)[0]
        state = "locked" if locked else "near" if near else "free"
        # the page answers each slider step asynchronously: wait (bounded) for this step's answer
        want = r.as_quat().tolist()
        _until(lambda: _lamp(page) == state and page.read("quat") == want)
        assert _lamp(page) == state, angles
        assert page.read("quat") == want
        seen.append(state)
        if step < abs(lock - start):
            page.page.keyboard.press(key)
            page.settle()
    assert seen[0] == "free" and seen[-1] == "locked" and "near" in seen and seen.count("locked") == 1
    assert "GIMBAL LOCK" in page.page.locator("#lock-text").text_content()
    # at the lock the library sets the third angle to 0, and the Euler field says so
    r = Rotation.from_euler(seq, [40, lock, 10], degrees=True)
    assert page.read("euler") == r.as_euler(seq, degrees=True, gimbal="ignore").tolist()
    assert page.read("euler")[2] == 0.0 and "gimbal lock" in page.page.locator("#f-euler .lock").text_content()
    page.page.keyboard.press("ArrowLeft" if key == "ArrowRight" else "ArrowRight")
    page.settle()
    assert _lamp(page) == "near"


def _project(camera: dict, points: np.ndarray, width: int, height: int) -> np.ndarray:
    """Pixel positions of scene points for a perspective camera (OpenGL's lookAt and perspective)."""
    eye, target, up = (np.array(camera[k], dtype=float) for k in ("position", "target", "up"))
    f = (target - eye) / np.linalg.norm(target - eye)
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    rel = points - eye
    x, y, depth = rel @ s, rel @ u, rel @ f
    t = math.tan(math.radians(camera["fov"]) / 2)
    ndc = np.stack([x / depth / (t * camera["aspect"]), y / depth / t], axis=-1)
    return np.stack([(ndc[..., 0] + 1) / 2 * width, (1 - ndc[..., 1]) / 2 * height], axis=-1)


NOSE = np.array([255, 196, 0])  # the nose cone's colour, unlit


def _nose_pixels(img: np.ndarray) -> np.ndarray:
    ys, xs = np.nonzero(np.all(np.abs(img - NOSE) <= 30, axis=-1))
    return np.stack([xs, ys], axis=-1)


def test_the_3d_view_is_drawn_with_the_model_in_frame_where_the_library_puts_it(page):
    page.page.uncheck("#show-rings")
    canvas = page.page.locator("#view3d")
    unity = [30.0, 100.0, 20.0]  # Unity's (pitch, yaw, roll), drawn in Unity's left-handed axes
    for rotvec in ([0.0, 0.0, 0.0], [0.0, 0.0, math.pi], [0.3, -0.4, -1.2], unity):
        if rotvec is unity:
            page.page.select_option("#view", "unity")
            page.type("tool", unity)
            text = page.page.locator("#view-text").text_content()
            assert "unity: left-handed, x (right), y (up), z (forward)" in text
            assert "left-handed" in page.page.locator("#f-tool .about").text_content()
            # the scene's axes are (forward, left, up), as ROS's
            shown = conventions.convert_rotation(Rotation.from_euler(conventions.UNITY, unity), from_="unity", to="ros")
        else:
            page.type("rotvec", [math.degrees(v) for v in rotvec])
            shown = Rotation.from_rotvec(rotvec)
        img = page.png("#view3d")[4:-4, 4:-4]  # inside the box's rounded corners
        h, w, _ = img.shape
        background = np.bincount((img[..., 0] * 65536 + img[..., 1] * 256 + img[..., 2]).ravel()).argmax()
        drawn = np.any(img != [background >> 16, (background >> 8) & 255, background & 255], axis=-1)
        assert 0.03 < drawn.mean() < 0.6  # not blank, not a smear
        ys, xs = np.nonzero(drawn)
        assert xs.min() > 0.02 * w and xs.max() < 0.98 * w and ys.min() > 0.02 * h and ys.max() < 0.98 * h
        nose = _nose_pixels(img)
        assert len(nose) > 100, "the nose cone is not visible"
        camera = json.loads(canvas.get_attribute("data-camera"))
        # the cone's middle, on the nose direction of the library's matrix
        tip = shown.as_matrix()[:, 0] * 0.82
        want = _project(camera, tip, w, h)
        assert np.linalg.norm(nose.mean(axis=0) - want) < 0.03 * w, (rotvec, nose.mean(axis=0), want)
    def reddish(img):
        return np.sum((img[..., 0] > 150) & (img[..., 0] - img[..., 1] > 60) & (img[..., 0] - img[..., 2] > 60))

    without = reddish(img)
    page.page.check("#show-rings")
    page.settle()
    assert reddish(page.png("#view3d")) > without + 300  # the first ring (red) is drawn


def test_interpolation_shows_slerp_both_ways_and_euler_side_by_side(page):
    p = page.page
    p.select_option("#a-rep", "euler:ZYX")
    p.fill("#a-values", "10, 20, 30")
    p.select_option("#b-rep", "axis-angle")
    p.fill("#b-values", "1 -1 2 150")
    p.select_option("#interp-seq", "XYZ")
    p.fill("#t", "0.3")
    page.settle()
    ra = Rotation.from_euler("ZYX", [10, 20, 30], degrees=True)
    rb = Rotation.from_axis_angle([1, -1, 2], 150, degrees=True)
    ea, eb = ra.as_euler("XYZ", degrees=True), rb.as_euler("XYZ", degrees=True)
    want = [slerp(ra, rb, 0.3), slerp(ra, rb, 0.3, path="long"),
            Rotation.from_euler("XYZ", interpolate_euler(ea, eb, 0.3, degrees=True), degrees=True)]
    for k, r in enumerate(want):
        row = p.locator(f"#interp-row-{k}")
        assert [float(x) for x in row.locator(".quat").text_content().split(",")] == r.as_quat().tolist()
        assert [float(x) for x in row.locator(".euler").text_content().split(",")] == r.as_euler(
            "XYZ", degrees=True, gimbal="ignore").tolist()  # fmt: skip
    assert p.locator("#interp-row-2").get_attribute("data-method") == "euler XYZ"
    img = page.png("#interp3d")
    third = img.shape[1] // 3
    for k, colour in enumerate(([0xFF, 0x7F, 0x0E], [0x94, 0x67, 0xBD], [0x17, 0xBE, 0xCF])):
        part = img[:, k * third:(k + 1) * third]
        assert np.all(np.abs(part - colour) <= 40, axis=-1).sum() > 150, k  # each method's path is drawn
        assert len(_nose_pixels(part)) > 30  # with the model
    p.fill("#b-values", "1 -1")
    page.settle()
    assert "expected 4 numbers" in p.locator("#interp-error").text_content()
    assert "bad" in p.locator("#b-values").get_attribute("class")
    page.type("quat", [0.0, 0.0, 0.0, 1.0])
    p.click("#b-current")
    page.settle()
    assert p.locator("#b-rep").input_value() == "quat" and p.locator("#interp-error").text_content() == ""
    assert "bad" not in p.locator("#b-values").get_attribute("class")
    half = slerp(ra, Rotation.from_quat([0.0, 0.0, 0.0, 1.0]), 0.3)
    assert [float(x) for x in p.locator("#interp-row-0 .quat").text_content().split(",")] == half.as_quat().tolist()
