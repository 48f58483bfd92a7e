"""The JSON API of ``orientation explore``: decoded requests in, answers out.

Every number the page shows comes from here, and every one is computed by the public API
of the library (:class:`~orientation.Rotation`, :mod:`orientation.conventions`,
:func:`~orientation.slerp`, :func:`~orientation.interpolate_euler`); the page only draws.

A representation is named as on the command line: ``quat`` (``w, x, y, z``),
``quat:xyzw``, ``matrix`` (row by row), ``axis-angle``, ``rotvec``, ``mrp``,
``euler:SEQ`` (any of the 24 sequences: UPPER CASE intrinsic, lower case extrinsic), a
convention's name for its Euler angles (``unity``, in its storage order and unit) and
``NAME:quat`` for its quaternion (``gltf:quat``, in its layout and product).

The 3D view draws in the scene frame (forward, left, up). Generic representations carry no
frame, so by default the scene's axes are the library's x, y, z; with ``view`` a
convention's name, the numbers are read in that tool's raw coordinates and drawn where the
tool's axes point (its :attr:`~orientation.conventions.Convention.basis`), so a
left-handed tool's world axes are drawn left-handed.

Requests whose structure is wrong (not an object, a missing key, the wrong count of
values, an unknown representation) raise :class:`BadRequest` (HTTP 400). Requests that
are well formed but whose numbers are no orientation raise :class:`Invalid` (HTTP 422)
with the library's own message, and the index of the offending number where one is to
blame, so the page can mark that field.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from itertools import product
from typing import Any

import numpy as np

from .. import EulerSequence, Rotation, __version__, conventions, interpolate_euler, orthonormality_residual, slerp

__all__ = ["BadRequest", "Invalid", "info", "convert", "interpolate", "warm", "SEQUENCES", "MAX_OUTPUTS", "MAX_SAMPLES"]

EPS = float(np.finfo(np.float64).eps)
MAX_OUTPUTS = 64
"""Most representations one /api/convert request may ask for (the page asks for 32)."""
MAX_SAMPLES = 513
"""Most points on an interpolation path."""
NEAR_LOCK_DEGREES = 5.0
"""Within this distance of gimbal lock the page's indicator shows amber."""

# The twelve axis orders with no axis twice in a row, Tait-Bryan (three axes) first.
_ORDERS = sorted(
    (a + b + c for a, b, c in product("XYZ", repeat=3) if a != b and b != c), key=lambda s: (s[0] == s[2], s)
)
SEQUENCES = tuple(_ORDERS) + tuple(s.lower() for s in _ORDERS)
"""The 24 three-axis sequences: the 12 intrinsic ones (UPPER CASE), then the 12 extrinsic ones."""


class BadRequest(ValueError):
    """A request the page never sends: HTTP 400."""


class Invalid(ValueError):
    """Numbers that are no orientation, with the library's message: HTTP 422."""

    def __init__(self, message: str, index: int | None = None) -> None:
        super().__init__(message)
        self.index = index


# -- representations ---------------------------------------------------------------------


@dataclass(frozen=True)
class Rep:
    """One way of writing an orientation as numbers, read and written through ``Rotation``.

    ``read(values, degrees)`` gives the rotation, ``write(rotation, degrees)`` the numbers
    (shape ``(..., k)``); ``degrees`` is the page's unit, which applies where ``angles``
    is true (a convention uses its own unit). ``sequence`` is the Euler sequence whose
    gimbal lock concerns these numbers.
    """

    name: str
    labels: tuple[str, ...]
    read: Callable[[np.ndarray, bool], Rotation]
    write: Callable[[Rotation, bool], np.ndarray]
    angles: bool = False
    sequence: str | None = None
    unit: str = ""

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "labels": list(self.labels), "angles": self.angles, "unit": self.unit}


def _axis_angle(r: Rotation, degrees: bool) -> np.ndarray:
    axis, angle = r.as_axis_angle(degrees=degrees)
    return np.concatenate([axis, np.asarray(angle)[..., None]], axis=-1)


_FIXED = {
    rep.name: rep
    for rep in (
        Rep("quat", ("w", "x", "y", "z"), lambda v, d: Rotation.from_quat(v), lambda r, d: r.as_quat()),
        Rep("quat:xyzw", ("x", "y", "z", "w"), lambda v, d: Rotation.from_quat(v, scalar_first=False),
            lambda r, d: r.as_quat(scalar_first=False)),
        Rep("matrix", tuple(f"m{i}{j}" for i in range(3) for j in range(3)),
            lambda v, d: Rotation.from_matrix(v.reshape(v.shape[:-1] + (3, 3))),
            lambda r, d: r.as_matrix().reshape(r.shape + (9,))),
        Rep("axis-angle", ("x", "y", "z", "angle"),
            lambda v, d: Rotation.from_axis_angle(v[..., :3], v[..., 3], degrees=d), _axis_angle, angles=True),
        Rep("rotvec", ("x", "y", "z"), lambda v, d: Rotation.from_rotvec(v, degrees=d),
            lambda r, d: r.as_rotvec(degrees=d), angles=True),
        Rep("mrp", ("x", "y", "z"), lambda v, d: Rotation.from_mrp(v), lambda r, d: r.as_mrp()),
    )
}  # fmt: skip


def _euler_rep(seq: str) -> Rep:
    s = EulerSequence.parse(seq)
    if len(s.axes) != 3:
        raise ValueError(f"expected a three-axis sequence such as 'ZYX', got {seq!r}")
    marks = ("", "′", "″") if s.intrinsic else ("", "", "")
    labels = tuple(a + m for a, m in zip(s.scipy, marks))
    return Rep(
        f"euler:{s.scipy}", labels, lambda v, d: Rotation.from_euler(s.scipy, v, degrees=d),
        lambda r, d: r.as_euler(s.scipy, degrees=d, gimbal="ignore"), angles=True, sequence=s.scipy,
    )  # fmt: skip


def _convention_rep(c: conventions.Convention, quat: bool) -> Rep:
    if quat:
        if c.quat_order is None:
            raise ValueError(f"convention {c.name!r} has no quaternion type")
        return Rep(f"{c.name}:quat", tuple(c.quat_order), lambda v, d: c.quat_to_rotation(v),
                   lambda r, d: c.rotation_to_quat(r))  # fmt: skip
    if c.sequence is None:
        raise ValueError(f"convention {c.name!r} has no Euler angles; its quaternion is {c.name}:quat")
    return Rep(
        c.name, c.angle_names, lambda v, d: Rotation.from_euler(c, v),
        lambda r, d: r.as_euler(c, gimbal="ignore"), sequence=c.sequence, unit="deg" if c.degrees else "rad",
    )  # fmt: skip


def rep(spec: Any) -> Rep:
    """The representation called ``spec``; BadRequest naming what is known otherwise."""
    if not isinstance(spec, str) or not 0 < len(spec) <= 64:
        raise BadRequest(f"expected a representation name such as 'quat' or 'euler:ZYX', got {_short(spec)}")
    if spec in _FIXED:
        return _FIXED[spec]
    if spec == "quat:wxyz":
        return _FIXED["quat"]
    head, sep, tail = spec.partition(":")
    try:
        if head == "euler" and sep:
            return _euler_rep(tail)
        if head.lower() in conventions.names() and (not sep or tail == "quat"):
            return _convention_rep(conventions.get(head), quat=bool(sep))
    except (ValueError, TypeError) as exc:
        raise BadRequest(f"{spec!r}: {exc}") from None
    raise BadRequest(
        f"unknown representation {spec!r}; expected one of {', '.join(_FIXED)}, euler:SEQ, "
        f"a convention ({', '.join(conventions.names())}) or a convention's NAME:quat"
    )


# -- decoding the request ------------------------------------------------------------------


def _short(x: Any) -> str:
    text = repr(x)
    return text if len(text) <= 60 else text[:57] + "..."


def _key(body: dict[str, Any], key: str, kind: type | tuple[type, ...], default: Any = ...) -> Any:
    if key not in body:
        if default is ...:
            raise BadRequest(f"missing key {key!r}")
        return default
    value = body[key]
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
        names = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__ for k in kind)
        raise BadRequest(f"{key}: expected {names}, got {_short(value)}")
    return value


def _numbers(values: Any, labels: tuple[str, ...], what: str) -> np.ndarray:
    """Floats from a list of JSON numbers or numeric strings (what the user typed)."""
    if not isinstance(values, list):
        raise BadRequest(f"{what}: expected a list of {len(labels)} numbers, got {_short(values)}")
    if len(values) != len(labels):
        raise BadRequest(f"{what}: expected {len(labels)} numbers ({', '.join(labels)}), got {len(values)}")
    out = np.empty(len(values))
    for k, v in enumerate(values):
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            raise BadRequest(f"{what}: expected numbers or strings, got {_short(v)} at index {k}")
        try:
            x = float(v.strip() if isinstance(v, str) else v)
        except (ValueError, OverflowError):
            raise Invalid(f"{labels[k]}: expected a number, got {_short(v)}", k) from None
        if not math.isfinite(x):
            raise Invalid(f"{labels[k]}: expected a finite number, got {_short(v)}", k)
        out[k] = x
    return out


def _read(spec: Any, what: str) -> tuple[Rep, np.ndarray, bool, Rotation]:
    """The representation, values and unit of ``{"rep", "values", "degrees"}``, and its rotation."""
    if not isinstance(spec, dict):
        raise BadRequest(f"{what}: expected an object with keys rep, values and degrees, got {_short(spec)}")
    r = rep(_key(spec, "rep", str))
    degrees = _key(spec, "degrees", bool, False)
    values = _numbers(_key(spec, "values", list), r.labels, f"{what}.values")
    try:
        return r, values, degrees, r.read(values, degrees)
    except (ValueError, TypeError) as exc:
        raise Invalid(str(exc)) from None


def _view(body: dict[str, Any]) -> conventions.Convention | None:
    name = _key(body, "view", str, "")
    if not name:
        return None
    try:
        c = conventions.get(name)
    except ValueError as exc:
        raise BadRequest(f"view: {exc}") from None
    if c.basis is None:
        raise BadRequest(f"view: convention {name!r} names no physical axes to draw")
    return c


def _floats(a: Any) -> Any:
    return np.asarray(a, dtype=float).tolist()


# -- the 3D view ---------------------------------------------------------------------------


def _basis(view: conventions.Convention | None) -> np.ndarray:
    """``B``: raw coordinates to the scene's (forward, left, up); the identity by default."""
    return np.eye(3) if view is None else view.basis


def _display(r: Rotation, view: conventions.Convention | None) -> np.ndarray:
    """The matrices ``B R Bᵀ`` ``(..., 3, 3)`` of the same motion in the scene's axes."""
    b = _basis(view)
    return b @ r.as_matrix() @ b.T


def _scene(r: Rotation, view: conventions.Convention | None) -> dict[str, Any]:
    b = _basis(view)
    if view is None:
        names = ("x", "y", "z")
        text = "right-handed x, y, z: the library's frame (no tool's axes)"
        hand = "right"
    else:
        names = tuple(f"{a} ({d})" for a, d in zip("xyz", view.axes))
        hand = view.handedness
        text = f"{view.name}: {hand}-handed, " + ", ".join(names) + (f"; {view.world}" if view.world else "")
    m = _display(r, view)
    return {
        "name": "" if view is None else view.name,
        "matrix": _floats(m),
        "nose": _floats(m[:, 0]),
        "axes": [{"label": n, "direction": _floats(b[:, k])} for k, n in enumerate(names)],
        "handedness": hand,
        "text": text,
    }


def _rings(seq: str, angles: np.ndarray, view: conventions.Convention | None) -> list[dict[str, Any]]:
    """The gimbal's rings, outermost first, each turned by its own angle.

    Intrinsic ``ABC``: the outer ring turns about A, carrying the ring about B, carrying the
    ring about C; extrinsic ``abc`` is intrinsic ``CBA`` with the angles reversed. Ring
    ``k`` is drawn as a circle about the scene's z axis placed by ``display(F_k) · C_k``,
    with ``F_k`` the product of the turns up to and including its own and ``C_k`` a turn
    of the scene's z onto the ring's axis.
    """
    s = EulerSequence.parse(seq)
    order = (0, 1, 2) if s.intrinsic else (2, 1, 0)
    b = _basis(view)
    frame = Rotation.identity()
    rings = []
    for k in order:
        axis = s.axes[k]
        frame = frame * Rotation.from_euler(axis, angles[k], degrees=True)
        onto = Rotation.between([0.0, 0.0, 1.0], b[:, "XYZ".index(axis)])
        rings.append({"slider": k, "axis": axis, "placement": _floats(_display(frame, view) @ onto.as_matrix())})
    return rings


def _gimbal(body: Any, r: Rotation, view: conventions.Convention | None) -> dict[str, Any]:
    """The sliders' angles (degrees), the rings they turn, and the gimbal-lock indicator.

    ``mode`` ``"given"``: the angles are the sliders' own (the user is driving them);
    ``"nearest"``: the angles of ``r`` nearest to the given ones (the orientation was
    entered elsewhere and the sliders follow without jumping); ``"fresh"``: ``r``'s angles
    in the library's ranges.
    """
    if not isinstance(body, dict):
        raise BadRequest(f"gimbal: expected an object with keys seq, angles and mode, got {_short(body)}")
    e = rep("euler:" + _key(body, "seq", str))
    mode = _key(body, "mode", str, "fresh")
    if mode not in ("given", "nearest", "fresh"):
        raise BadRequest(f"gimbal.mode: expected 'given', 'nearest' or 'fresh', got {_short(mode)}")
    seq = e.sequence
    assert seq is not None
    if mode == "fresh":
        angles = r.as_euler(seq, degrees=True, gimbal="ignore")
    else:
        given = _numbers(_key(body, "angles", list), e.labels, "gimbal.angles")
        angles = given if mode == "given" else r.as_euler(seq, degrees=True, hint=given)
        # the sliders span [-180, 180]; a turn of 360 degrees more or less is the same rotation
        angles = np.where(np.abs(angles) > 180.0, 180.0 - np.remainder(180.0 - angles, 360.0), angles)
    turned = Rotation.from_euler(seq, angles, degrees=True)
    locked, distance = turned.gimbal_lock(seq, degrees=True)
    near, _ = turned.gimbal_lock(seq, degrees=True, tol=NEAR_LOCK_DEGREES)
    return {
        "seq": seq,
        "labels": list(e.labels),
        "angles": _floats(angles),
        "locked": bool(locked),
        "near": bool(near),
        "distance": float(distance),
        "rings": _rings(seq, angles, view),
    }


# -- the endpoints -------------------------------------------------------------------------


def info() -> dict[str, Any]:
    """What the page builds its fields from: sequences, representations, conventions."""
    convs = []
    for name in conventions.names():
        c = conventions.get(name)
        convs.append({
            "name": c.name, "title": c.title,
            "euler": None if c.sequence is None else {**_convention_rep(c, False).describe(), "product": c.product()},
            "quat": None if c.quat_order is None else _convention_rep(c, True).describe(),
            "axes": None if c.axes is None else list(c.axes),
            "handedness": c.handedness or "right",
            "describe": c.describe(),
        })  # fmt: skip
    return {
        "version": __version__,
        "conventions_text": (
            "Quaternions (w, x, y, z) unless marked xyzw, Hamilton products, active rotations of column "
            "vectors (v' = R v), matrices row by row; Euler sequences UPPER CASE intrinsic, lower case extrinsic."
        ),
        "fixed": [r.describe() for r in _FIXED.values()],
        "sequences": [{**_euler_rep(s).describe(), "text": str(EulerSequence.parse(s))} for s in SEQUENCES],
        "conventions": convs,
        "views": [c["name"] for c in convs if c["axes"] is not None],
        "near_lock_degrees": NEAR_LOCK_DEGREES,
    }


def _output(r: Rotation, out: Rep, degrees: bool) -> dict[str, Any]:
    values = out.write(r, degrees)
    back = out.read(values, degrees)
    result: dict[str, Any] = {
        "values": _floats(values),
        "roundtrip": float(r.angle_to(back)) / EPS,
        "unit": out.unit or (("deg" if degrees else "rad") if out.angles else ""),
    }
    if out.sequence is not None:
        locked, distance = r.gimbal_lock(out.sequence, degrees=degrees)
        result["locked"] = bool(locked)
        result["distance"] = float(distance)
    return result


def _note(source: Rep, values: np.ndarray) -> str:
    """What was done to the input to make it an orientation, if anything."""
    if source.name in ("quat", "quat:xyzw") or source.name.endswith(":quat"):
        norm = math.hypot(*values)
        return "" if abs(norm - 1.0) <= 4 * EPS else f"normalised from length {norm:.17g}"
    if source.name == "matrix":
        res = float(orthonormality_residual(values.reshape(3, 3)))
        return "" if res <= 16 * EPS else f"not orthonormal (|MᵀM − I| = {res:.3g}): the nearest rotation is used"
    if source.name == "axis-angle":
        norm = math.hypot(*values[:3])
        return "" if abs(norm - 1.0) <= 4 * EPS else f"axis normalised from length {norm:.17g}"
    return ""


def convert(body: Any) -> dict[str, Any]:
    """``POST /api/convert``: one orientation in every representation the page shows.

    Request: ``{"input": {"rep", "values", "degrees"}, "outputs": [rep, ...], "degrees":
    bool, "gimbal": {"seq", "angles", "mode"} (optional), "view": "" or a convention}``.
    Answer: the unit quaternion, each output's values (keyed by the name asked for) with its
    round trip (eps) and, for Euler angles, its gimbal lock; the gimbal; the 3D view.
    """
    if not isinstance(body, dict):
        raise BadRequest(f"expected a JSON object, got {_short(body)}")
    outputs = _key(body, "outputs", list)
    if len(outputs) > MAX_OUTPUTS:
        raise BadRequest(f"outputs: expected at most {MAX_OUTPUTS} representations, got {len(outputs)}")
    wanted = {o: rep(o) for o in outputs}
    degrees = _key(body, "degrees", bool, False)
    view = _view(body)
    source, values, _, r = _read(body.get("input"), "input")
    answer: dict[str, Any] = {
        "quat": _floats(r.as_quat()),
        "angle": float(r.magnitude()) * (180.0 / math.pi if degrees else 1.0),
        "note": _note(source, values),
        "outputs": {name: _output(r, o, degrees) for name, o in wanted.items()},
        "view": _scene(r, view),
    }
    if "gimbal" in body:
        answer["gimbal"] = _gimbal(body["gimbal"], r, view)
    return answer


def interpolate(body: Any) -> dict[str, Any]:
    """``POST /api/interpolate``: slerp short and long and Euler interpolation from ``a`` to ``b``.

    Request: ``{"a": {"rep", "values", "degrees"}, "b": {...}, "seq": "ZYX", "t": 0.5,
    "samples": 65, "degrees": bool, "view": ""}``. Euler interpolation uses the given angles
    when an end is written as ``euler:SEQ`` of that sequence (as the command line does), else
    each end's angles from :meth:`Rotation.as_euler`. Answer, per method: the orientation
    at ``t`` (quaternion, angles in ``seq``, matrix in the scene), the path of the model's
    nose (the scene's forward axis) for ``samples`` values of t in [0, 1], and its length.
    """
    if not isinstance(body, dict):
        raise BadRequest(f"expected a JSON object, got {_short(body)}")
    e = rep("euler:" + _key(body, "seq", str))
    seq = e.sequence
    assert seq is not None
    t = float(_key(body, "t", (int, float)))
    if not 0.0 <= t <= 1.0:
        raise BadRequest(f"t: expected a number in [0, 1], got {t!r}")
    samples = _key(body, "samples", int, 65)
    if not 2 <= samples <= MAX_SAMPLES:
        raise BadRequest(f"samples: expected an integer in [2, {MAX_SAMPLES}], got {samples}")
    degrees = _key(body, "degrees", bool, False)
    view = _view(body)
    ends = []
    for key in ("a", "b"):
        try:
            ends.append(_read(body.get(key), key))
        except Invalid as exc:
            raise Invalid(f"{key}: {exc}", exc.index) from None

    def angles_of(end: tuple[Rep, np.ndarray, bool, Rotation]) -> np.ndarray:
        source, values, given_degrees, r = end
        if source.name == e.name:
            return values if given_degrees == degrees else np.radians(values) if given_degrees else np.degrees(values)
        return r.as_euler(seq, degrees=degrees, gimbal="ignore")

    (ra, rb), (ea, eb) = (ends[0][3], ends[1][3]), (angles_of(ends[0]), angles_of(ends[1]))
    ts = np.linspace(0.0, 1.0, samples)
    paths: dict[str, Callable[[Any], Rotation]] = {
        "slerp short": lambda x: slerp(ra, rb, x),
        "slerp long": lambda x: slerp(ra, rb, x, path="long"),
        f"euler {seq}": lambda x: Rotation.from_euler(seq, interpolate_euler(ea, eb, x, degrees=degrees), degrees=degrees),
    }  # fmt: skip
    short_at = slerp(ra, rb, t)
    methods = []
    for name, along in paths.items():
        path, at = along(ts), along(np.asarray(t))
        steps = path[1:].angle_to(path[:-1])
        methods.append({
            "name": name,
            "path": _floats(_display(path, view)[..., :, 0]),
            "quat": _floats(at.as_quat()),
            "euler": _floats(at.as_euler(seq, degrees=degrees, gimbal="ignore")),
            "matrix": _floats(_display(at, view)),
            "length": float(np.sum(steps)) * (180.0 / math.pi if degrees else 1.0),
            "from_short": float(at.angle_to(short_at)) * (180.0 / math.pi if degrees else 1.0),
        })  # fmt: skip
    return {
        "seq": seq,
        "t": t,
        "angle": float(ra.angle_to(rb)) * (180.0 / math.pi if degrees else 1.0),
        "unit": "deg" if degrees else "rad",
        "methods": methods,
        "a": _scene(ra, view),
        "b": _scene(rb, view),
    }


def warm() -> None:
    """Load the compiled batch kernels interpolation uses (about a second from numba's cache)."""
    end = {"rep": "quat", "values": [1.0, 0.0, 0.0, 0.0]}
    interpolate({"a": end, "b": end, "seq": "ZYX", "t": 0.0, "samples": 2})
