"""Trajectory files: TUM, KITTI and EuRoC poses, read and written in blocks.

Formats (the poses are camera or body to world, ``T_world_body``, in every one):

* **TUM** RGB-D: one pose a line, ``timestamp tx ty tz qx qy qz qw``, separated by spaces
  (or tabs), the quaternion scalar last; timestamps in seconds; lines starting with ``#``
  are comments (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats).
* **KITTI** odometry: one pose a line, the 12 numbers of the 3x4 matrix ``[R | t]`` row by
  row, no timestamps (those are a separate ``times.txt``, one number a line: read it with
  :func:`read_times`, write it with :func:`write_times`); the pose of camera ``i`` in camera 0's frame (the devkit's readme).
* **EuRoC** MAV ground truth (``state_groundtruth_estimate0/data.csv``): comma-separated,
  a header line starting with ``#``, then ``timestamp [ns], p x y z [m], q w x y z``
  (scalar first) and, in the full file, velocity, gyroscope and accelerometer biases
  (17 columns; 8 are accepted too). Timestamps are integer nanoseconds and stay int64:
  through float64 seconds they would lose up to a few hundred ns at 1.4e18 ns.

Readers take a path or an open text file, read it in blocks of ``block_rows`` lines
(``iter_*`` yield one :class:`Block` per block, so memory is bounded whatever the file's
length; ``read_*`` join them), and raise ValueError naming the line (1-based, as an editor
numbers it) for a wrong number of fields, a field that is not a number, NaN or infinity,
a zero quaternion or a KITTI rotation that is not one. Writers take a path and replace the
file atomically (a temporary file in the same folder, renamed when complete: an error
midway leaves the old file, or none, never half a file), or an open text file, written as
it goes; numbers are written in full (Python's shortest round-trip form), so a file read
back gives the same floats.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterable, Iterator
from typing import IO, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .pose import RigidTransform
from .rotation import Rotation

__all__ = [
    "Block", "iter_tum", "read_tum", "write_tum", "iter_kitti", "read_kitti", "write_kitti",
    "iter_euroc", "read_euroc", "write_euroc", "read_times", "write_times",
]  # fmt: skip

BLOCK_ROWS = 1 << 16
"""Lines per block of the readers."""
KITTI_TOL = 1e-4
"""How far from orthonormal a KITTI rotation may be: the files print 6 or 7 significant
digits (``%e``), whose rounding leaves ``|R^T R - I|_F`` up to a few 1e-6, while a matrix
that is not a rotation (a scale, a shear, a mistaken layout) is off by far more."""

_TUM_FIELDS = "timestamp tx ty tz qx qy qz qw"
_EUROC_HEADER = (
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
    "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], "
    "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]"
)


class Block(NamedTuple):
    """One block of a trajectory: ``times`` ``(m,)`` (float64 seconds for TUM, int64
    nanoseconds for EuRoC, ``None`` for KITTI), ``poses`` (a RigidTransform ``(m,)``),
    ``extra`` ``(m, 9)`` (EuRoC's velocities and biases, where the file has them, else
    ``None``) and ``lines`` ``(m,)``, the file line of each pose."""

    times: NDArray[Any] | None
    poses: RigidTransform
    extra: NDArray[np.float64] | None
    lines: NDArray[np.int64]


# -- reading ------------------------------------------------------------------------------


@contextlib.contextmanager
def _opened(source: Any) -> Iterator[IO[str]]:
    if hasattr(source, "read"):
        yield source
    else:
        with open(os.fspath(source), encoding="utf-8-sig", newline="") as f:
            yield f


def _records(source: Any, sep: str | None, block_rows: int) -> Iterator[tuple[list[list[str]], list[int]]]:
    """Blocks of ``(fields of each data line, its line number)``, comments and blank lines left out."""
    with _opened(source) as f:
        fields: list[list[str]] = []
        numbers: list[int] = []
        for number, line in enumerate(f, 1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            fields.append(text.split(sep) if sep is None else [v.strip() for v in text.split(sep)])
            numbers.append(number)
            if len(fields) == block_rows:
                yield fields, numbers
                fields, numbers = [], []
        if fields:
            yield fields, numbers


def _numbers(fields: list[list[str]], lines: list[int], counts: tuple[int, ...], what: str) -> NDArray[np.float64]:
    """The fields as a float64 array, every line checked: one of ``counts`` fields (all
    the block's the same), each a finite number."""
    width = len(fields[0]) if len(fields[0]) in counts else None
    for row, line in zip(fields, lines):
        if len(row) != width:
            one_of = " or ".join(map(str, counts))
            expected = one_of if width is None or len(counts) == 1 else f"{width} (as on line {lines[0]})"
            raise ValueError(f"line {line}: expected {expected} numbers ({what}), got {len(row)}: {' '.join(row)!r}")
    try:
        values = np.array(fields, dtype=np.float64)
    except ValueError:
        for row, line in zip(fields, lines):
            for v in row:
                try:
                    float(v)
                except ValueError:
                    raise ValueError(f"line {line}: expected numbers ({what}), got {v!r}") from None
        raise
    bad = ~np.isfinite(values).all(axis=1)
    if bad.any():
        raise ValueError(f"line {lines[int(np.argmax(bad))]}: expected finite numbers ({what}), got NaN or infinity")
    return values


def _rotations(quat: NDArray[np.float64], lines: list[int], scalar_first: bool) -> Rotation:
    zero = ~(quat != 0.0).any(axis=1)
    if zero.any():
        raise ValueError(f"line {lines[int(np.argmax(zero))]}: expected a nonzero quaternion, got zeros")
    return Rotation.from_quat(quat, scalar_first=scalar_first)


def iter_tum(source: Any, *, block_rows: int = BLOCK_ROWS) -> Iterator[Block]:
    """Blocks of a TUM file: times in seconds and poses (module docstring)."""
    for fields, lines in _records(source, None, block_rows):
        v = _numbers(fields, lines, (8,), _TUM_FIELDS)
        poses = RigidTransform.from_components(v[:, 1:4], _rotations(v[:, 4:8], lines, False))
        yield Block(v[:, 0], poses, None, np.array(lines, dtype=np.int64))


def iter_kitti(source: Any, *, block_rows: int = BLOCK_ROWS, tol: float = KITTI_TOL) -> Iterator[Block]:
    """Blocks of a KITTI poses file (module docstring). Rotation blocks within ``tol`` of
    orthonormal (``|R^T R - I|_F``) are replaced by the nearest rotation; others raise,
    naming the line."""
    for fields, lines in _records(source, None, block_rows):
        v = _numbers(fields, lines, (12,), "the 3x4 matrix [R | t] row by row")
        m = np.zeros((len(v), 4, 4))
        m[:, :3, :] = v.reshape(-1, 3, 4)
        m[:, 3, 3] = 1.0
        try:
            poses = RigidTransform.from_matrix(m, non_orthonormal="raise", tol=tol)
        except ValueError:
            for i in range(len(m)):  # the first bad one, named by its line
                try:
                    RigidTransform.from_matrix(m[i], non_orthonormal="raise", tol=tol)
                except ValueError as exc:
                    raise ValueError(f"line {lines[i]}: expected a rotation in the first 3x3 block: {exc}") from None
            raise
        yield Block(None, poses, None, np.array(lines, dtype=np.int64))


def iter_euroc(source: Any, *, block_rows: int = BLOCK_ROWS) -> Iterator[Block]:
    """Blocks of a EuRoC ground-truth CSV: int64 nanosecond stamps, poses and (with 17
    columns) the 9 further columns (module docstring)."""
    what = "timestamp [ns], p x y z, q w x y z, and optionally v x y z, b_w x y z, b_a x y z"
    width = None
    for fields, lines in _records(source, ",", block_rows):
        counts = (17, 8) if width is None else (width,)
        v = _numbers(fields, lines, counts, what)
        width = v.shape[1]
        stamps = np.empty(len(fields), dtype=np.int64)
        for i, (row, line) in enumerate(zip(fields, lines)):
            try:
                stamps[i] = int(row[0])
            except (ValueError, OverflowError):
                raise ValueError(f"line {line}: expected an integer timestamp in nanoseconds, got {row[0]!r}") from None
        poses = RigidTransform.from_components(v[:, 1:4], _rotations(v[:, 4:8], lines, True))
        yield Block(stamps, poses, v[:, 8:] if width == 17 else None, np.array(lines, dtype=np.int64))


def _joined(blocks: Iterable[Block]) -> Block:
    items = list(blocks)
    if not items:
        raise ValueError("expected at least one pose, got an empty trajectory file")
    times = None if items[0].times is None else np.concatenate([b.times for b in items])
    extra = None if items[0].extra is None else np.concatenate([b.extra for b in items])
    poses = items[0].poses if len(items) == 1 else RigidTransform.concatenate([b.poses for b in items])
    return Block(times, poses, extra, np.concatenate([b.lines for b in items]))


def read_tum(source: Any) -> tuple[NDArray[np.float64], RigidTransform]:
    """``(times, poses)`` of a TUM file: float64 seconds ``(n,)`` and a RigidTransform ``(n,)``."""
    b = _joined(iter_tum(source))
    return b.times, b.poses


def read_kitti(source: Any, *, tol: float = KITTI_TOL) -> RigidTransform:
    """The poses ``(n,)`` of a KITTI poses file (no timestamps: see :func:`read_times`)."""
    return _joined(iter_kitti(source, tol=tol)).poses


def read_euroc(source: Any) -> tuple[NDArray[np.int64], RigidTransform, NDArray[np.float64] | None]:
    """``(stamps, poses, extra)`` of a EuRoC ground-truth CSV: int64 nanoseconds ``(n,)``,
    a RigidTransform ``(n,)`` and the velocities and biases ``(n, 9)`` (``None`` for 8 columns)."""
    b = _joined(iter_euroc(source))
    return b.times, b.poses, b.extra


def read_times(source: Any) -> NDArray[np.float64]:
    """A KITTI ``times.txt``: one time in seconds a line, as float64 ``(n,)``."""
    items = [_numbers(f, n, (1,), "a time in seconds")[:, 0] for f, n in _records(source, None, BLOCK_ROWS)]
    if not items:
        raise ValueError("expected at least one time, got an empty file")
    return np.concatenate(items)


# -- writing ------------------------------------------------------------------------------


@contextlib.contextmanager
def _target(dest: Any) -> Iterator[IO[str]]:
    """An open text file to write: ``dest`` itself, or a temporary file beside the path
    ``dest`` that replaces it when the block completes (and is removed if it fails)."""
    if hasattr(dest, "write"):
        yield dest
        return
    path = os.path.abspath(os.fspath(dest))
    fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.", suffix=".tmp", dir=os.path.dirname(path))
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _text(v: NDArray[np.float64], sep: str) -> str:
    """Rows of numbers as lines, each number in Python's shortest round-trip form."""
    return "".join(sep.join(map(repr, row)) + "\n" for row in v.tolist())


def _blocks(times: Any, poses: Any) -> Iterable[tuple[Any, RigidTransform]]:
    """``(times, poses)`` as one block, or an iterable of such pairs as given."""
    if isinstance(poses, RigidTransform):
        if poses.ndim != 1:
            raise ValueError(f"expected poses of shape (n,), got shape {poses.shape}")
        return [(times, poses)]
    return poses


def _checked_times(times: Any, n: int, dtype: Any) -> NDArray[Any]:
    t = np.asarray(times)
    if t.shape != (n,):
        raise ValueError(f"expected {n} times, one per pose, got shape {t.shape}")
    if dtype is np.int64:
        if not np.issubdtype(t.dtype, np.integer):
            raise TypeError(f"expected integer nanosecond stamps (int64), got {t.dtype}")
        return t.astype(np.int64)
    t = t.astype(np.float64)
    if not np.isfinite(t).all():
        raise ValueError("expected finite times, got NaN or infinity")
    return t


def write_tum(dest: Any, times: ArrayLike | None, poses: Any, *, header: bool = True) -> None:
    """Write a TUM file: ``times`` (seconds, ``(n,)``) and ``poses`` (a RigidTransform
    ``(n,)``); or, for streaming, ``times=None`` and ``poses`` an iterable of
    ``(times, poses)`` blocks. ``header`` writes the ``# timestamp tx ...`` comment line."""
    with _target(dest) as f:
        if header:
            f.write(f"# {_TUM_FIELDS}\n")
        for t, p in _blocks(times, poses):
            tt = _checked_times(t, len(p), np.float64)
            q = p.rotation.as_quat(scalar_first=False)
            f.write(_text(np.column_stack([tt, p.translation, q]), " "))


def write_kitti(dest: Any, poses: Any) -> None:
    """Write a KITTI poses file: the 12 numbers of ``[R | t]`` of each pose, row by row.
    ``poses`` is a RigidTransform ``(n,)`` or, for streaming, an iterable of them; times,
    which KITTI keeps apart, go to a ``times.txt`` of their own (one a line)."""
    items = [poses] if isinstance(poses, RigidTransform) else poses
    with _target(dest) as f:
        for p in items:
            _blocks(None, p)  # the shape check
            f.write(_text(p.as_matrix()[:, :3, :].reshape(-1, 12), " "))


def write_euroc(dest: Any, stamps: ArrayLike | None, poses: Any, extra: ArrayLike | None = None) -> None:
    """Write a EuRoC ground-truth CSV: int64 nanosecond ``stamps`` ``(n,)``, ``poses``
    ``(n,)`` and, for the full 17 columns, ``extra`` ``(n, 9)`` (velocities and biases);
    without it the file has the first 8. For streaming, ``stamps=None`` and ``poses`` an
    iterable of ``(stamps, poses)`` or ``(stamps, poses, extra)`` blocks."""
    blocks = [(stamps, poses, extra)] if isinstance(poses, RigidTransform) else poses
    with _target(dest) as f:
        full = None
        for item in blocks:
            s, p, e = (tuple(item) + (None,))[:3]
            _blocks(None, p)
            ss = _checked_times(s, len(p), np.int64)
            if full is None:
                full = e is not None
                f.write((_EUROC_HEADER if full else ", ".join(_EUROC_HEADER.split(", ")[:8])) + "\n")
            if (e is not None) != full:
                raise ValueError("expected every block with the 9 extra columns or none without them")
            cols = [p.translation, p.rotation.as_quat()]
            if full:
                ee = np.asarray(e, dtype=np.float64)
                if ee.shape != (len(p), 9):
                    raise ValueError(f"expected extra columns of shape ({len(p)}, 9), got {ee.shape}")
                cols.append(ee)
            numbers = _text(np.column_stack(cols), ",").splitlines()
            f.write("".join(f"{int(a)},{b}\n" for a, b in zip(ss.tolist(), numbers)))


def write_times(dest: Any, times: ArrayLike) -> None:
    """Write a KITTI ``times.txt``: one time in seconds a line (:func:`read_times`' inverse)."""
    t = np.asarray(times, dtype=np.float64)
    if t.ndim != 1 or not np.isfinite(t).all():
        raise ValueError(f"expected finite times of shape (n,), got shape {t.shape}")
    with _target(dest) as f:
        f.write(_text(t[:, None], " "))
