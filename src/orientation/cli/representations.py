"""The representations the command line reads and writes: a small, extensible registry.

Every representation is a :class:`Representation`: its column names and two functions
through the hub, ``to_quat`` (values ``(..., k)`` to unit quaternions ``(..., 4)``,
scalar-first) and ``from_quat`` (the way back). Adding one is a :func:`register` call
(a fixed name such as ``quat``), a :func:`register_family` call (a prefix with an
argument, such as ``euler:ZYX``) or a :func:`register_resolver` call (names found
elsewhere, such as the conventions of :mod:`orientation.conventions`).

Conventions of the library hold here too: quaternions ``(w, x, y, z)`` unless the name
says ``xyzw``, Hamilton products, active rotations of column vectors, matrices row by
row, angles in radians unless ``degrees`` is set (a named convention uses its own unit).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import ops
from .errors import InputError

__all__ = [
    "Representation", "register", "register_family", "register_resolver", "lookup", "parse_list", "catalogue",
]  # fmt: skip

_DEG = np.pi / 180.0


@dataclass(frozen=True)
class Representation:
    """One way of writing an orientation as numbers.

    Parameters
    ----------
    name : str
        The name the command line takes (``"quat"``, ``"euler:ZYX"``, ``"unity"``).
    columns : tuple of str
        Column names in files, in order; ``k = len(columns)`` numbers per orientation.
    to_quat : callable ``(values (..., k), degrees) -> (..., 4)``
        Unit quaternions ``(w, x, y, z)``; ValueError for values that are no rotation.
    from_quat : callable ``(quat (..., 4), degrees) -> (..., k)``
        Euler angles warn (OrientationWarning) when some rotation is at gimbal lock. It
        may return ``quat`` itself (``quat``'s does): callers never write into it.
    summary : str
        One line for ``--help``.
    angles : bool
        Whether the numbers hold angles, so that ``--degrees`` / ``--radians`` apply.
    default_degrees : bool
        The unit when neither flag is given (a named convention's own unit).
    aliases : tuple of str
        Other column names accepted on input, in the same order as ``columns``.
    shape : tuple of int
        The natural shape of one item (``(3, 3)`` for a matrix), used by ``.npy`` files.
    convention : object, optional
        The :class:`orientation.conventions.Convention` the numbers belong to; converting
        between two conventions maps one tool's axes onto the other's.
    gimbal : callable ``(quat (..., 4)) -> bool (...)``, optional
        Which rotations are at gimbal lock for the Euler angles this writes.
    counted : callable ``(quat (..., 4), degrees) -> ((..., k), int)``, optional
        With ``gimbal``: ``from_quat`` without its warning, and how many rotations are
        at gimbal lock (safe to call from several threads at once, as a warning filter
        is not).
    """

    name: str
    columns: tuple[str, ...]
    to_quat: Callable[[np.ndarray, bool], np.ndarray]
    from_quat: Callable[[np.ndarray, bool], np.ndarray]
    summary: str
    angles: bool = False
    default_degrees: bool = False
    aliases: tuple[str, ...] = ()
    shape: tuple[int, ...] = ()
    convention: Any = None
    gimbal: Callable[[np.ndarray], np.ndarray] | None = None
    counted: Callable[[np.ndarray, bool], tuple[np.ndarray, int]] | None = None

    def __post_init__(self) -> None:
        if (self.gimbal is None) != (self.counted is None):  # the pipeline counts locks by counted alone
            raise TypeError(f"representation {self.name!r}: gimbal and counted come together")

    @property
    def width(self) -> int:
        return len(self.columns)

    def degrees(self, flag: bool | None) -> bool:
        """The unit in force: ``flag`` (``--degrees`` / ``--radians``) or the default."""
        return self.default_degrees if flag is None or not self.angles else flag


_FIXED: dict[str, Representation] = {}
_FAMILIES: dict[str, tuple[Callable[[str], Representation], str]] = {}
_RESOLVERS: list[tuple[Callable[[str], Representation | None], Callable[[], list[str]]]] = []


def register(rep: Representation, *aliases: str) -> Representation:
    """Make ``rep`` known by its name and by ``aliases``."""
    for key in (rep.name, *aliases):
        _FIXED[key.lower()] = rep
    return rep


def register_family(prefix: str, factory: Callable[[str], Representation], usage: str) -> None:
    """Make ``prefix:ARG`` known; ``factory(ARG)`` builds it (ValueError for a bad ARG)."""
    _FAMILIES[prefix.lower()] = (factory, usage)


def register_resolver(resolve: Callable[[str], Representation | None], listing: Callable[[], list[str]]) -> None:
    """Names looked up by ``resolve`` (``None`` if unknown) and listed by ``listing`` in ``--help``."""
    _RESOLVERS.append((resolve, listing))


def lookup(spec: str) -> Representation:
    """The representation called ``spec``; InputError naming the known ones otherwise."""
    key = spec.strip()
    if key.lower() in _FIXED:
        return _FIXED[key.lower()]
    prefix, sep, arg = key.partition(":")
    if sep and prefix.lower() in _FAMILIES:
        try:
            return _FAMILIES[prefix.lower()][0](arg)
        except ValueError as exc:
            raise InputError(f"{spec!r}: {exc}") from None
    for resolve, _ in _RESOLVERS:
        found = resolve(key)
        if found is not None:
            return found
    known = sorted({r.name for r in _FIXED.values()}) + [usage for _, usage in _FAMILIES.values()]
    raise InputError(
        f"unknown representation or convention {spec!r}; expected one of {', '.join(known)}, "
        "or a convention name (see `orientation --help`)"
    )


def parse_list(specs: str) -> list[Representation]:
    """Representations from a comma-separated list such as ``"quat,matrix,euler:ZYX"``."""
    names = [s for s in specs.split(",") if s.strip()]
    if not names:
        raise InputError(f"expected at least one representation, got {specs!r}")
    return [lookup(s) for s in names]


def catalogue() -> list[tuple[str, str]]:
    """``(name, summary)`` of every representation, family and convention, for ``--help``."""
    seen: dict[str, str] = {}
    for rep in _FIXED.values():
        seen.setdefault(rep.name, rep.summary)
    rows = list(seen.items())
    for prefix, (factory, usage) in _FAMILIES.items():
        rows.append((usage, factory.__doc__.strip().splitlines()[0] if factory.__doc__ else prefix))
    for _, listing in _RESOLVERS:
        rows.extend(("", line) for line in listing())
    return rows


# -- the fixed representations ---------------------------------------------------------


def _scale(values: np.ndarray, degrees: bool) -> np.ndarray:
    return values * _DEG if degrees else values


def _matrix_to_quat(v: np.ndarray, degrees: bool) -> np.ndarray:
    return ops.quat_from_matrix(v.reshape(v.shape[:-1] + (3, 3)))[0]


def _matrix_from_quat(q: np.ndarray, degrees: bool) -> np.ndarray:
    m = ops.matrix_from_quat(q)
    return m.reshape(m.shape[:-2] + (9,))


def _axis_angle_to_quat(v: np.ndarray, degrees: bool) -> np.ndarray:
    return ops.quat_from_axis_angle(np.ascontiguousarray(v[..., :3]), _scale(v[..., 3], degrees))


def _axis_angle_from_quat(q: np.ndarray, degrees: bool) -> np.ndarray:
    axis, angle = ops.axis_angle_from_quat(q)
    out = np.empty(axis.shape[:-1] + (4,))
    out[..., :3] = axis
    out[..., 3] = angle / _DEG if degrees else angle
    return out


register(Representation(
    "quat", ("qw", "qx", "qy", "qz"),
    lambda v, d: ops.quat_normalize(v), lambda q, d: q,
    "unit quaternion (w, x, y, z), scalar first, Hamilton (normalised on input)", shape=(4,),
), "quat:wxyz", "quaternion", "wxyz")  # fmt: skip
register(Representation(
    "quat:xyzw", ("qx", "qy", "qz", "qw"),
    lambda v, d: ops.quat_normalize(v[..., [3, 0, 1, 2]]), lambda q, d: q[..., [1, 2, 3, 0]],
    "unit quaternion (x, y, z, w), scalar last (scipy, ROS, glTF, Unity)", shape=(4,),
), "xyzw")  # fmt: skip
register(Representation(
    "matrix", tuple(f"m{i}{j}" for i in range(3) for j in range(3)), _matrix_to_quat, _matrix_from_quat,
    "3x3 rotation matrix, row by row (m00 m01 m02 m10 ... m22), acting on column vectors; "
    "projected to the nearest rotation on input", shape=(3, 3),
), "dcm")  # fmt: skip
register(Representation(
    "axis-angle", ("ax", "ay", "az", "angle"), _axis_angle_to_quat, _axis_angle_from_quat,
    "unit axis (normalised on input) and angle in [0, pi]", angles=True, shape=(4,),
), "axis_angle", "axisangle")  # fmt: skip
register(Representation(
    "rotvec", ("rx", "ry", "rz"),
    lambda v, d: ops.quat_from_rotvec(_scale(v, d)), lambda q, d: ops.rotvec_from_quat(q) / (_DEG if d else 1.0),
    "rotation vector: axis times angle, norm in [0, pi]", angles=True, shape=(3,),
), "rotation-vector", "rotation_vector")  # fmt: skip
register(Representation(
    "mrp", ("px", "py", "pz"), lambda v, d: ops.quat_from_mrp(v), lambda q, d: ops.mrp_from_quat(q),
    "modified Rodrigues parameters axis tan(angle/4), norm at most 1", shape=(3,),
))  # fmt: skip


# -- Euler angles and named conventions, from the library's modules ------------------------


def euler(seq: str) -> Representation:
    """Euler angles in one of the 12 sequences: UPPER intrinsic, lower extrinsic (scipy)."""
    from .. import euler as _euler

    s = _euler.EulerSequence.parse(seq)
    if len(s.axes) != 3:
        raise ValueError(f"expected a three-axis sequence such as ZYX or xyz, got {seq!r}")
    name = s.scipy

    def to_quat(v: np.ndarray, degrees: bool) -> np.ndarray:
        return _euler.quat_from_euler(name, v, degrees=degrees)

    def from_quat(q: np.ndarray, degrees: bool) -> np.ndarray:
        return _euler.euler_from_quat(q, name, degrees=degrees, gimbal="warn")

    def counted(q: np.ndarray, degrees: bool) -> tuple[np.ndarray, int]:
        from ..functional.euler import euler_from_quat_counted

        return euler_from_quat_counted(q, name, degrees=degrees)

    return Representation(
        f"euler:{name}", tuple(f"{name}_{k}" for k in (1, 2, 3)), to_quat, from_quat,
        f"Euler angles, {s}", angles=True, aliases=("e1", "e2", "e3"), shape=(3,),
        gimbal=lambda q: _euler.gimbal_lock(q, name)[0], counted=counted,
    )  # fmt: skip


def _convention(key: str) -> Representation | None:
    from .. import conventions as _conv

    name, _, part = key.lower().partition(":")
    if name not in _conv.REGISTRY or part not in ("", "quat", "euler"):
        return None
    c = _conv.get(name)
    if part == "quat" or (part == "" and c.sequence is None):
        if c.quat_order is None:
            raise InputError(f"convention {name!r} has neither quaternions nor Euler angles")
        cols = tuple(f"{name}_q{a}" for a in c.quat_order)
        return Representation(
            f"{name}:quat", cols,
            lambda v, d: c.quat_to_rotation(v).as_quat(),
            lambda q, d: c.rotation_to_quat(_rotation(q)),
            f"{c.title}: quaternion", aliases=tuple(f"q{a}" for a in c.quat_order), shape=(4,), convention=c,
        )  # fmt: skip
    if c.sequence is None:
        raise InputError(f"convention {name!r} has no Euler angles; use {name}:quat")
    unit = np.pi / 180.0

    def to_quat(v: np.ndarray, degrees: bool) -> np.ndarray:
        if degrees != c.degrees:
            v = v * unit if degrees else v / unit
        return c.to_rotation(v).as_quat()

    def from_quat(q: np.ndarray, degrees: bool, gimbal: str = "warn") -> np.ndarray:
        out = c.from_rotation(_rotation(q), gimbal=gimbal)
        if degrees != c.degrees:
            out = out / unit if degrees else out * unit
        return out

    def locked(q: np.ndarray) -> np.ndarray:
        from .. import euler as _euler

        return _euler.gimbal_lock(q, c.sequence)[0]

    def counted(q: np.ndarray, degrees: bool) -> tuple[np.ndarray, int]:
        return from_quat(q, degrees, "ignore"), int(np.count_nonzero(locked(q)))  # the tool's angles: one pass more

    return Representation(
        name, tuple(f"{name}_{a}" for a in c.angle_names), to_quat, from_quat,
        f"{c.title}: Euler angles", angles=True, default_degrees=c.degrees, aliases=c.angle_names,
        shape=(3,), convention=c, gimbal=locked, counted=counted,
    )  # fmt: skip


def _rotation(q: np.ndarray) -> Any:
    from ..rotation import Rotation

    return Rotation.from_quat(q)


def _convention_listing() -> list[str]:
    from .. import conventions as _conv

    return [
        "NAME (its Euler angles, in its storage order and unit) or NAME:quat (its quaternion), for NAME in: "
        + ", ".join(_conv.names())
    ]


register_family("euler", euler, "euler:SEQ")
register_resolver(_convention, _convention_listing)
