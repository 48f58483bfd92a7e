"""Poses on the command line: pose representations, trajectory files and their conversion.

Two kinds of names for ``--from`` / ``--to``:

* **pose representations**, numbers in the generic CSV / ``.npy`` / Parquet columns:
  ``pose:ROT`` (``tx ty tz`` then the columns of any rotation representation or
  convention ``ROT``: ``pose:quat``, ``pose:quat:xyzw``, ``pose:euler:ZYX``, ``pose:ros``,
  ``pose:unreal:quat``), ``matrix4x4`` (16 numbers, row by row, last row ``0 0 0 1``),
  ``matrix3x4`` (``[R | t]`` row by row, as KITTI), ``dual-quat`` (real part ``w x y z``
  then dual part, scalar first; ``dual-quat:xyzw`` scalar last, as scipy) and ``twist``
  (the se(3) exponential coordinates, the rotation vector then the translation part, as
  :meth:`RigidTransform.from_exp_coords` orders them);
* **trajectory files** (:mod:`orientation.trajectory`): ``tum``, ``kitti``, ``euroc``.

Poses act on column vectors, ``p' = R p + t``, and map body to world (``T_world_body``),
as the trajectory formats state. Between two named tool conventions (``pose:ros`` to
``pose:unreal:quat``) the translation and rotation are re-expressed in the other tool's
axes and length unit (:func:`orientation.conventions.convert_pose`), as rotations are
between two conventions; other pairs keep the numbers' axes. Time columns: a trajectory
written as generic columns gets ``timestamp`` (seconds), and a generic input written as
TUM or EuRoC needs one (seconds; EuRoC's nanoseconds are rounded from it).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import InputError

__all__ = ["PoseRep", "TRAJECTORIES", "lookup_pose", "is_pose", "catalogue", "convert_command", "parse_transform", "deliver"]

TRAJECTORIES = ("tum", "kitti", "euroc")
"""The trajectory file formats, by the names ``--from`` / ``--to`` take."""
TIME = "timestamp"
"""The time column (seconds) of a trajectory in generic columns."""


@dataclass(frozen=True)
class PoseRep:
    """One way of writing a pose as numbers: columns, and the two ways through RigidTransform.

    ``to_pose(values (m, k), degrees) -> RigidTransform (m,)`` raises ValueError for
    numbers that are no pose; ``from_pose(poses (m,), degrees) -> (m, k)``.
    """

    name: str
    columns: tuple[str, ...]
    to_pose: Callable[[np.ndarray, bool], Any]
    from_pose: Callable[[Any, bool], np.ndarray]
    summary: str
    aliases: tuple[str, ...] = ()
    shape: tuple[int, ...] = ()
    angles: bool = False
    default_degrees: bool = False
    convention: Any = None
    gimbal: Callable[[np.ndarray], np.ndarray] | None = None
    """Which rotations (quaternions ``(m, 4)``) are at gimbal lock for the Euler angles written."""

    @property
    def width(self) -> int:
        return len(self.columns)

    def degrees(self, flag: bool | None) -> bool:
        return self.default_degrees if flag is None or not self.angles else flag


def _rt() -> Any:
    from ..pose import RigidTransform

    return RigidTransform


def _rot(q: np.ndarray) -> Any:
    from ..rotation import Rotation

    return Rotation.from_quat(q)


def _matrix4(v: np.ndarray, d: bool) -> Any:
    return _rt().from_matrix(v.reshape(-1, 4, 4))


def _matrix3(v: np.ndarray, d: bool) -> Any:
    m = np.zeros((len(v), 4, 4))
    m[:, :3, :] = v.reshape(-1, 3, 4)
    m[:, 3, 3] = 1.0
    return _rt().from_matrix(m)


def _dual(scalar_first: bool) -> tuple[Callable[..., Any], Callable[..., np.ndarray]]:
    def to_pose(v: np.ndarray, d: bool) -> Any:
        return _rt().from_dual_quat(v, scalar_first=scalar_first)

    def from_pose(p: Any, d: bool) -> np.ndarray:
        return p.as_dual_quat(scalar_first=scalar_first)

    return to_pose, from_pose


_MATRIX4 = tuple(f"m{i}{j}" for i in range(4) for j in range(4))
_FIXED = {
    "matrix4x4": PoseRep(
        "matrix4x4", _MATRIX4, _matrix4, lambda p, d: p.as_matrix().reshape(-1, 16),
        "4x4 homogeneous matrix [[R, t], [0, 0, 0, 1]] row by row (m00 ... m33); the last row must be 0 0 0 1, "
        "the rotation block is projected to the nearest rotation", shape=(4, 4),
    ),
    "matrix3x4": PoseRep(
        "matrix3x4", _MATRIX4[:12], _matrix3, lambda p, d: p.as_matrix()[:, :3, :].reshape(-1, 12),
        "3x4 matrix [R | t] row by row (m00 ... m23), as KITTI writes it", shape=(3, 4),
    ),
    "dual-quat": PoseRep(
        "dual-quat", ("rw", "rx", "ry", "rz", "dw", "dx", "dy", "dz"), *_dual(True),
        "unit dual quaternion, real part (w, x, y, z) then dual part, scalar first", shape=(8,),
    ),
    "dual-quat:xyzw": PoseRep(
        "dual-quat:xyzw", ("rx", "ry", "rz", "rw", "dx", "dy", "dz", "dw"), *_dual(False),
        "unit dual quaternion, scalar last in each part (scipy's layout)", shape=(8,),
    ),
    "twist": PoseRep(
        "twist", ("wx", "wy", "wz", "vx", "vy", "vz"),
        lambda v, d: _rt().from_exp_coords(v), lambda p, d: p.as_exp_coords(),
        "se(3) exponential coordinates: rotation vector (rad), then the translation part (scipy's order)",
        shape=(6,),
    ),
}  # fmt: skip
_ALIASES = {"matrix4": "matrix4x4", "matrix34": "matrix3x4", "dual_quat": "dual-quat", "dualquat": "dual-quat",
            "exp-coords": "twist", "se3": "twist"}  # fmt: skip


def _pose_of(spec: str) -> PoseRep:
    """``pose:ROT``: the translation, then the columns of the rotation representation ROT."""
    from .representations import lookup

    rot = lookup(spec)
    deg = rot.degrees

    def to_pose(v: np.ndarray, d: bool) -> Any:
        return _rt().from_components(v[:, :3], _rot(rot.to_quat(np.ascontiguousarray(v[:, 3:]), d)))

    def from_pose(p: Any, d: bool) -> np.ndarray:
        return np.column_stack([p.translation, rot.from_quat(p.rotation.as_quat(), d).reshape(len(p), -1)])

    aliases = ("x", "y", "z") + rot.aliases if rot.aliases else ()
    return PoseRep(
        f"pose:{rot.name}", ("tx", "ty", "tz") + rot.columns, to_pose, from_pose,
        f"translation (tx, ty, tz), then {rot.name}: {rot.summary}", aliases=aliases, shape=(3 + rot.width,),
        angles=rot.angles, default_degrees=deg(None), convention=rot.convention, gimbal=rot.gimbal,
    )  # fmt: skip


def is_pose(spec: str) -> bool:
    """Whether ``spec`` names a pose representation or a trajectory format."""
    key = spec.strip().lower()
    return key in TRAJECTORIES or key in _FIXED or key in _ALIASES or key.startswith("pose:")


def lookup_pose(spec: str) -> PoseRep | str:
    """The pose representation called ``spec``, or the trajectory format's name."""
    key = spec.strip().lower()
    if key in TRAJECTORIES:
        return key
    key = _ALIASES.get(key, key)
    if key in _FIXED:
        return _FIXED[key]
    if key.startswith("pose:"):
        return _pose_of(spec.strip()[5:])
    raise InputError(
        f"unknown pose representation {spec!r}; expected one of {', '.join(TRAJECTORIES + tuple(_FIXED))} or pose:ROT"
    )


def catalogue() -> list[tuple[str, str]]:
    """``(name, summary)`` of the pose names, for ``--help``."""
    return [
        ("pose:ROT", "translation (tx, ty, tz), then the columns of rotation representation or convention ROT "
                     "(pose:quat, pose:euler:ZYX, pose:ros, pose:unreal:quat)"),
        *((r.name, r.summary) for r in _FIXED.values()),
        ("tum", "TUM trajectory file: timestamp tx ty tz qx qy qz qw a line, spaces, # comments"),
        ("kitti", "KITTI poses file: the 12 numbers of [R | t] a line, no timestamps"),
        ("euroc", "EuRoC ground-truth CSV: timestamp [ns], p x y z, q w x y z (and velocities, biases)"),
    ]  # fmt: skip


# -- the fixed transform of --apply-transform ------------------------------------------------

_BY_COUNT = {7: "pose:quat", 12: "matrix3x4", 16: "matrix4x4"}


def parse_transform(text: str, rep_name: str | None, degrees: bool | None) -> Any:
    """The transform ``text`` gives: numbers of ``rep_name``, or by their count ``tx ty tz qw qx
    qy qz`` (7), ``[R | t]`` row by row (12), the 4x4 matrix row by row (16)."""
    from .pipeline import parse_numbers

    count = len(text.replace(",", " ").split())
    name = rep_name or _BY_COUNT.get(count)
    if name is None:
        raise InputError(
            f"--apply-transform takes 7 numbers (tx ty tz qw qx qy qz), 12 ([R | t] row by row) or 16 "
            f"(the 4x4 matrix row by row), got {count}: {text!r}; or name its representation with --transform-from"
        )
    rep = lookup_pose(name)
    if isinstance(rep, str):
        raise InputError(f"--transform-from takes a pose representation, not the trajectory format {rep!r}")
    try:
        return rep.to_pose(parse_numbers([text], rep).reshape(1, -1), rep.degrees(degrees))[0]
    except InputError as exc:
        raise InputError(f"--apply-transform: {exc}") from None
    except ValueError as exc:
        raise InputError(f"--apply-transform: {rep.name}: {exc}") from None


def _apply(transform: Any, side: str) -> Callable[[Any], Any]:
    if transform is None:
        return lambda p: p
    if side == "left":
        return lambda p: transform * p
    return lambda p: p * transform


# -- reading ---------------------------------------------------------------------------------


@dataclass
class Piece:
    """A block of poses on its way: times (float seconds, int64 ns for EuRoC, or None), the
    poses (RigidTransform ``(m,)``), EuRoC's extra columns, and generic columns passed through."""

    times: Any
    poses: Any
    extra: Any = None
    rest: Any = None


def _first_bad(values: np.ndarray, fn: Callable[[np.ndarray], Any]) -> tuple[int, str]:
    """The first row on which ``fn`` raises ValueError, by bisection, and its message."""
    lo, hi = 0, len(values)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        try:
            fn(values[lo:mid])
        except ValueError:
            hi = mid
        else:
            lo = mid
    try:
        fn(values[lo : lo + 1])
    except ValueError as exc:
        return lo, str(exc)
    return lo, "not a pose"


class TrajectorySource:
    """A TUM, KITTI or EuRoC file (or standard input) in blocks, errors naming the file's line."""

    def __init__(self, fmt: str, path: str) -> None:
        from .. import trajectory

        self.fmt, self.path = fmt, path
        self.file = sys.stdin.buffer if path == "-" else None
        self.stat = None if path == "-" else _stat(path)
        self.times = None if fmt == "kitti" else ("ns" if fmt == "euroc" else "s")
        self.blocks = getattr(trajectory, f"iter_{fmt}")(self.file or path)
        self.rest_names: list[str] = []
        self.rest_types: list[Any] = []

    def __iter__(self) -> Iterator[Piece]:
        try:
            for b in self.blocks:
                yield Piece(b.times, b.poses, b.extra)
        except ValueError as exc:
            raise InputError(f"{self.path}: {exc}") from None

    def close(self) -> None:
        pass


def _stat(path: str) -> os.stat_result:
    try:
        return os.stat(path)
    except OSError as exc:
        raise InputError(f"cannot read {path}: {os.strerror(exc.errno) if exc.errno else exc}") from None


@dataclass(frozen=True)
class _Columns:
    """What the generic reader looks for: the representation's columns, the time first when needed."""

    name: str
    columns: tuple[str, ...]
    aliases: tuple[str, ...]
    shape: tuple[int, ...]

    @property
    def width(self) -> int:
        return len(self.columns)


class ColumnSource:
    """Generic CSV / ``.npy`` / Parquet columns of a pose representation, through the
    command's own readers; bad rows are named as the command names them."""

    def __init__(self, rep: PoseRep, path: str, o: dict[str, Any], timed: bool) -> None:
        from . import io

        self.rep, self.path, self.timed = rep, path, timed
        fmt = io.file_format(path, o["input_format"])
        cols = (TIME,) + rep.columns if timed else rep.columns
        aliases = (("t",) + rep.aliases) if timed and rep.aliases else (() if timed else rep.aliases)
        self.names = [c.strip() for c in o["columns"].split(",")] if o["columns"] else None
        want = _Columns(rep.name, cols, aliases, (len(cols),) if timed else rep.shape)
        self.reader = io.open_reader(path, fmt, want, self.names, o["csv_engine"])
        self.stat = self.reader.stat
        self.columns = self.names or list(getattr(self.reader, "names", cols))
        self.rest_names = list(self.reader.rest_names)
        self.rest_types = list(getattr(self.reader, "rest_types", [None] * len(self.rest_names)))
        self.times = "s" if timed else None
        self.deg = rep.degrees(o["degrees"])

    def _where(self, chunk: Any, i: int) -> str:
        return f"{self.path}: {chunk.places.row(i)}"

    def __iter__(self) -> Iterator[Piece]:
        for chunk in self.reader:
            if chunk.skipped:
                raise InputError(f"{self.path}: {chunk.places.skipped(0)}: {chunk.skipped[0]}")
            values = chunk.values
            bad = dict(chunk.bad)
            finite = np.isfinite(values).all(axis=1)
            if not finite.all():
                i = int(np.argmax(~finite))
                j = int(np.argmax(~np.isfinite(values[i])))
                bad.setdefault(i, f"column {self.columns[j]} is {values[i, j]}: expected a finite number")
            if bad:
                i = min(bad)
                raise InputError(f"{self._where(chunk, i)}: {bad[i]}")
            v = values[:, 1:] if self.timed else values

            def to_pose(x: np.ndarray) -> Any:
                return self.rep.to_pose(x, self.deg)

            try:
                poses = to_pose(v)
            except ValueError:
                i, reason = _first_bad(v, to_pose)
                raise InputError(f"{self._where(chunk, i)}: {self.rep.name}: {reason}") from None
            yield Piece(values[:, 0].copy() if self.timed else None, poses, None, chunk.rest)

    def close(self) -> None:
        self.reader.close()


# -- writing ---------------------------------------------------------------------------------


def _seconds(p: Piece, kind: str | None) -> np.ndarray:
    return p.times / 1e9 if kind == "ns" else p.times


def _nanoseconds(p: Piece, kind: str | None) -> np.ndarray:
    if kind == "ns":
        return p.times
    ns = np.rint(p.times * 1e9)
    if not (np.abs(ns) < 2.0**63).all():
        raise InputError(f"a time of {p.times[np.argmax(np.abs(ns) >= 2.0**63)]!r} s does not fit EuRoC's int64 nanoseconds")
    return ns.astype(np.int64)


class TrajectoryTarget:
    """TUM, KITTI or EuRoC through :mod:`orientation.trajectory`'s writers, into the command's Sink."""

    def __init__(self, fmt: str, sink: Any, times: str | None) -> None:
        import io as _io

        self.fmt, self.sink, self.kind = fmt, sink, times
        self.text = _io.TextIOWrapper(sink.file, encoding="utf-8", newline="\n", write_through=True)

    def run(self, pieces: Iterator[Piece]) -> None:
        from .. import trajectory

        kind = self.kind
        with self.sink.errors():
            if self.fmt == "tum":
                trajectory.write_tum(self.text, None, ((_seconds(p, kind), p.poses) for p in pieces))
            elif self.fmt == "kitti":
                trajectory.write_kitti(self.text, (p.poses for p in pieces))
            else:
                trajectory.write_euroc(self.text, None, ((_nanoseconds(p, kind), p.poses, p.extra) for p in pieces))
            self.text.flush()
            self.text.detach()


class ColumnTarget:
    """Generic columns through the command's writers: passed-through columns, the time, the numbers."""

    def __init__(self, reps: list[PoseRep], sink: Any, fmt: str, source: Any, o: dict[str, Any]) -> None:
        from . import writers

        self.reps, self.o = reps, o
        self.timed = source.times is not None and not isinstance(source, ColumnSource)
        self.kind = source.times
        names = ([TIME] if self.timed else []) + [c for r in reps for c in r.columns]
        if len(set(names)) != len(names):
            raise InputError(f"the output would name a column twice: {','.join(names)}")
        clash = sorted(set(source.rest_names) & set(names))
        if clash and fmt != "npy":
            raise InputError(f"output column {clash[0]!r} is also a column of the input; rename it or use --columns")
        rest = list(zip(source.rest_names, source.rest_types))
        if rest and fmt == "npy" and not o["quiet"]:
            sys.stderr.write(f"orientation: .npy holds numbers only; dropping the columns {','.join(source.rest_names)}\n")
        tail = reps[0].shape if len(reps) == 1 and not self.timed else (len(names),)
        self.writer = writers.open_writer(sink, fmt, rest, names, [], tail, o["csv_engine"])

    def run(self, pieces: Iterator[Piece]) -> None:
        import warnings

        from .._validate import OrientationWarning

        precision, rows = self.o["precision"], 0
        locked = {r.name: 0 for r in self.reps}
        for p in pieces:
            columns = [_seconds(p, self.kind)] if self.timed else []
            for r in self.reps:
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always", OrientationWarning)
                    a = r.from_pose(p.poses, r.degrees(self.o["degrees"])).reshape(len(p.poses), -1)
                if caught and r.gimbal is not None:
                    locked[r.name] += int(np.count_nonzero(r.gimbal(p.poses.rotation.as_quat())))
                if precision is not None:
                    a = np.round(a, precision)
                columns += list(np.ascontiguousarray(a.T))
            self.writer.write(p.rest, columns)
            rows += len(p.poses)
        self.writer.close()
        for name, n in locked.items():
            if n and not self.o["quiet"]:
                sys.stderr.write(
                    f"orientation: warning: {n} of {rows} poses are at gimbal lock for {name}: the third angle was "
                    "set to 0 and the first carries the whole rotation about the locked axis\n"
                )

    def abort(self) -> None:
        self.writer.abort()


# -- the command -----------------------------------------------------------------------------


def _frames(source: Any, target: Any) -> Callable[[Any], Any]:
    """Poses of one named tool convention re-expressed in another's axes and unit."""
    a = getattr(source, "convention", None)
    b = getattr(target, "convention", None)
    if a is None or b is None or a is b:
        return lambda p: p
    from .. import conventions

    return lambda p: conventions.convert_pose(p, from_=a, to=b)


def convert_command(values: tuple[str, ...], **o: Any) -> None:
    """``orientation convert`` when ``--from`` or ``--to`` names a pose or a trajectory format."""
    source = lookup_pose(o["source"])
    targets = [lookup_pose(s) for s in o["targets"].split(",") if s.strip()]
    if not targets:
        raise InputError(f"expected at least one representation, got {o['targets']!r}")
    files = [t for t in targets if isinstance(t, str)]
    if files and len(targets) > 1:
        raise InputError(f"a trajectory format ({files[0]}) is written alone; got --to {o['targets']}")
    for flag in ("skip_invalid", "gimbal_column", "keep_input"):
        if o.get(flag):
            raise InputError(f"--{flag.replace('_', '-')} is not available for poses")
    side = o.get("apply_side") or "left"
    transform = None
    if o.get("apply_transform"):
        transform = parse_transform(o["apply_transform"], o.get("transform_from"), o["degrees"])
    change = _apply(transform, side)
    if isinstance(source, str) or files:
        if o["input_path"] is None and values:
            if len(values) > 2:
                raise InputError(f"expected IN [OUT] file names with a trajectory format, got {' '.join(values)}")
            o = dict(o, input_path=values[0], output_path=o["output_path"] or (values[1] if len(values) > 1 else None))
        elif values:
            raise InputError(f"got file names ({' '.join(values)}) and --input; give one or the other")
        if o["input_path"] is None:
            raise InputError(f"give the input file: orientation convert --from {o['source']} --to {o['targets']} IN OUT")
    elif o["input_path"] is None:
        _one_pose(values, source, targets, change, o)
        return
    elif values:
        raise InputError(f"got numbers on the command line ({' '.join(values)}) and --input; give one or the other")
    _convert_file(source, targets, change, o)


def _one_pose(values: tuple[str, ...], source: PoseRep, targets: list[PoseRep], change: Callable[[Any], Any], o: dict[str, Any]) -> None:
    from .pipeline import parse_numbers

    if not values:
        raise InputError(f"give the {source.width} numbers of {source.name} on the command line, or --input FILE")
    v = parse_numbers(values, source).reshape(1, -1)
    try:
        pose = change(source.to_pose(v, source.degrees(o["degrees"])))
    except ValueError as exc:
        raise InputError(f"{source.name}: {exc}") from None
    if o["output_path"]:
        raise InputError("one pose from the command line is printed; to write a file, give --input FILE")
    import warnings

    from .._validate import OrientationWarning

    for t in targets:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", OrientationWarning)
            a = t.from_pose(_frames(source, t)(pose), t.degrees(o["degrees"]))[0]
        note = "  (gimbal lock)" if caught and t.gimbal is not None else ""
        if o["precision"] is not None:
            a = np.round(a, o["precision"])
        label = f"{t.name} ({', '.join(t.columns)})"
        if len(t.shape) == 2:
            print(f"{label}:")
            for row in a.reshape(t.shape):
                print("  " + " ".join(repr(float(x)) for x in row))
        else:
            print(f"{label}: {' '.join(repr(float(x)) for x in a)}{note}")


def _convert_file(source: PoseRep | str, targets: list[Any], change: Callable[[Any], Any], o: dict[str, Any]) -> None:
    in_path, out_path = o["input_path"], o["output_path"] or "-"
    if o["in_place"]:
        if in_path == "-":
            raise InputError("--in-place replaces the input file; standard input is none: give -i FILE")
        out_path = o["output_path"] or in_path
    target = targets[0]
    timed = isinstance(target, str) and target in ("tum", "euroc")
    if isinstance(source, str):
        reader: Any = TrajectorySource(source, in_path)
    else:
        reader = ColumnSource(source, in_path, o, timed)
    if timed and reader.times is None:
        raise InputError(f"{target.upper()} needs a time for every pose, and {in_path} has none ({o['source']})")
    frame = _frames(source, target)
    # EuRoC's velocities and biases go only to EuRoC, as evo keeps them
    pieces = (Piece(p.times, frame(change(p.poses)), p.extra if target == "euroc" else None, p.rest) for p in reader)
    try:
        deliver(out_path, targets, reader, pieces, o, reader.stat, o["in_place"])
    finally:
        reader.close()


def deliver(
    out_path: str, targets: list[Any], source: Any, pieces: Iterator[Piece], o: dict[str, Any],
    stat: os.stat_result | None, in_place: bool = False,
) -> None:
    """Write ``pieces`` to ``out_path`` as ``targets`` (a trajectory format alone, or pose
    representations), through the command's Sink: all of it, or nothing. ``source`` gives
    the kind of times (``times``) and the columns passed through (``rest_names``, ``rest_types``)."""
    from . import io, writers

    target = targets[0]
    if isinstance(target, str) and o.get("precision") is not None:
        raise InputError(f"--precision rounds generic columns; {target} files keep every number in full")
    fmt = None if isinstance(target, str) else io.file_format(out_path, o["output_format"], "--output-format")
    sink = out = None
    try:
        sink = writers.Sink(out_path, streamable=fmt != "npy", source=stat, in_place=in_place)
        if isinstance(target, str):
            if source.rest_names and not o["quiet"]:
                sys.stderr.write(f"orientation: {target} files hold poses only; dropping the columns {','.join(source.rest_names)}\n")
            out = TrajectoryTarget(target, sink, source.times)
        else:
            out = ColumnTarget(targets, sink, fmt, source, o)
        out.run(pieces)
        sink.commit()
    except BaseException:
        if isinstance(out, ColumnTarget):
            out.abort()
        if sink is not None:
            sink.abort()
        raise
