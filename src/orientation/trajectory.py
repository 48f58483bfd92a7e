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
it goes; numbers are written in full (the shortest form that reads back as the same float:
Python's ``repr``, or pyarrow's spelling of it where pyarrow is installed), so a file read
back gives the same floats. With pyarrow, the readers hand blocks of whole lines to its
CSV parser and fall back to reading line by line for a block with anything else in it
(comments, other spacing, a bad field), which is then reported by its line as before.
"""

from __future__ import annotations

import contextlib
import io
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


def _records(
    source: Any, sep: str | None, block_rows: int, first: int = 1
) -> Iterator[tuple[list[list[str]], list[int]]]:
    """Blocks of ``(fields of each data line, its line number)``, comments and blank lines
    left out; ``first`` is the number of the source's first line."""
    with _opened(source) as f:
        fields: list[list[str]] = []
        numbers: list[int] = []
        for number, line in enumerate(f, first):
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


def _checked_rows(
    fields: list[list[str]], lines: list[int], counts: tuple[int, ...], what: str, stamps: bool
) -> tuple[NDArray[np.float64], NDArray[np.int64] | None, NDArray[np.int64]]:
    """One block of text fields as ``(values, first column as int64 or None, lines)``."""
    v = _numbers(fields, lines, counts, what)
    ints = None
    if stamps:
        ints = np.empty(len(fields), dtype=np.int64)
        for i, (row, line) in enumerate(zip(fields, lines)):
            try:
                ints[i] = int(row[0])
            except (ValueError, OverflowError):
                raise ValueError(f"line {line}: expected an integer timestamp in nanoseconds, got {row[0]!r}") from None
    return v, ints, np.array(lines, dtype=np.int64)


def _arrow_csv() -> Any:
    """``pyarrow.csv`` when it is installed (the fast parser and formatter), else ``None``."""
    import importlib.util

    if importlib.util.find_spec("pyarrow") is None:
        return None
    import pyarrow.csv

    return pyarrow.csv


BLOCK_BYTES = 1 << 24
"""Bytes per block of the fast (pyarrow) parser; its rows are then regrouped by ``block_rows``."""


def _byte_blocks(f: IO[bytes]) -> Iterator[tuple[bytes, int, int]]:
    """Whole lines of a binary file in blocks of about :data:`BLOCK_BYTES`, each with the
    number of its first line and its count of line breaks; a UTF-8 byte order mark is dropped."""
    line, tail, start = 1, b"", True
    while True:
        data = f.read(BLOCK_BYTES)
        if start and data.startswith(b"\xef\xbb\xbf"):
            data = data[3:]
        start = False
        if not data:
            if tail:
                yield tail, line, tail.count(b"\n")
            return
        data = tail + data
        end = data.rfind(b"\n") + 1
        if not end:
            tail = data
            continue
        block, tail = data[:end], data[end:]
        breaks = block.count(b"\n")
        yield block, line, breaks
        line += breaks


def _fast(pcsv: Any, block: bytes, breaks: int, sep: str, counts: tuple[int, ...], stamps: bool) -> Any:
    """``(values, ints, m)`` of a block that pyarrow parses cleanly: every line a data line of
    one of ``counts`` finite numbers separated by one ``sep``; ``None`` for anything else
    (comments, blank lines, other spacing, bad fields), which the line-by-line parser then
    reads and, where it is wrong, reports by its line."""
    import pyarrow as pa

    # No scan for comments, blank lines or other spacing: each makes a line of another
    # width, an empty or unparsable field, or another count of rows than of line breaks.
    if block[:1] in (b"\n", b" ", b"\t"):
        return None
    types = None
    if len(counts) == 1:  # the width is known: no type inference (a line of another width fails)
        types = {f"f{j}": pa.float64() for j in range(counts[0])}
        if stamps:
            types["f0"] = pa.int64()
    try:
        table = pcsv.read_csv(
            pa.py_buffer(block),
            read_options=pcsv.ReadOptions(autogenerate_column_names=True, block_size=1 << 20),
            parse_options=pcsv.ParseOptions(delimiter=sep, quote_char=False, ignore_empty_lines=False),
            convert_options=pcsv.ConvertOptions(column_types=types, quoted_strings_can_be_null=False),
        )  # fmt: skip
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
        return None
    m = table.num_rows
    if table.num_columns not in counts or m != breaks + (not block.endswith(b"\n")):
        return None
    values = np.empty((table.num_columns, m)).T  # each column contiguous, filled at memory speed
    ints = None
    for j, column in enumerate(table.columns):
        kind = column.type
        if column.null_count or kind not in (pa.float64(), pa.int64()) or (j == 0 and stamps and kind != pa.int64()):
            return None
        if j == 0 and stamps:
            ints = np.empty(m, dtype=np.int64)
        at = 0
        for chunk in column.chunks:  # the buffers as they are (to_numpy would import pandas, 0.5 s)
            n = len(chunk)
            part = np.frombuffer(chunk.buffers()[1], dtype=np.float64 if kind == pa.float64() else np.int64,
                                 count=n, offset=chunk.offset * 8)  # fmt: skip
            values[at : at + n, j] = part
            if ints is not None and j == 0:
                ints[at : at + n] = part
            at += n
    if not np.isfinite(values).all():
        return None
    return values, ints, m


def _comment_lines(block: bytes) -> int:
    """The length of the comment and blank lines that begin ``block``."""
    end = 0
    while block[end : end + 1] in (b"#", b"\n"):
        nl = block.find(b"\n", end)
        if nl < 0:
            return len(block)
        end = nl + 1
    return end


def _binary(source: Any) -> Any:
    """A context giving a binary file of ``source`` for the fast parser, or ``None`` (a text file)."""
    if hasattr(source, "read"):
        if isinstance(source, (io.RawIOBase, io.BufferedIOBase)):
            return contextlib.nullcontext(source)
        return None
    return open(os.fspath(source), "rb")


def _parsed(
    source: Any, sep: str | None, counts: tuple[int, ...], what: str, block_rows: int, stamps: bool = False
) -> Iterator[tuple[NDArray[np.float64], NDArray[np.int64] | None, NDArray[np.int64]]]:
    """Blocks of ``block_rows`` data lines (the last one shorter) as ``(values (m, k), the
    first column as int64 when ``stamps``, else None, the line of each row)``; every block
    of the file has the same number of fields, one of ``counts``.

    With pyarrow, blocks of bytes are parsed by it; a block it cannot parse cleanly, and
    every block without pyarrow, is read line by line (:func:`_records`), which names the
    line of anything wrong.
    """
    pcsv = _arrow_csv()
    binary = _binary(source) if pcsv is not None else None

    def pieces() -> Iterator[tuple[NDArray[np.float64], NDArray[np.int64] | None, NDArray[np.int64]]]:
        widths = counts
        if binary is None:
            for fields, lines in _records(source, sep, block_rows):
                out = _checked_rows(fields, lines, widths, what, stamps)
                widths = (out[0].shape[1],)
                yield out
            return
        with binary as f:
            for block, first, breaks in _byte_blocks(f):
                head = _comment_lines(block)
                if head:  # a header such as TUM's "# timestamp ..." or EuRoC's
                    text = io.StringIO(block[:head].decode("utf-8"), newline="")
                    yield from (_checked_rows(*r, widths, what, stamps) for r in _records(text, sep, block_rows, first))
                    skipped = block.count(b"\n", 0, head)
                    first, breaks, block = first + skipped, breaks - skipped, block[head:]
                    if not block:
                        continue
                got = _fast(pcsv, block, breaks, sep or " ", widths, stamps)
                if got is not None:
                    values, ints, m = got
                    out = values, ints, np.arange(first, first + m, dtype=np.int64)
                    widths = (values.shape[1],)
                    yield out
                    continue
                text = io.StringIO(block.decode("utf-8"), newline="")
                for fields, lines in _records(text, sep, block_rows, first):
                    out = _checked_rows(fields, lines, widths, what, stamps)
                    widths = (out[0].shape[1],)
                    yield out

    yield from _regrouped(pieces(), block_rows)


def _regrouped(items: Iterator[tuple[Any, ...]], rows: int) -> Iterator[tuple[Any, ...]]:
    """Tuples of arrays (``None`` entries kept) regrouped into ``rows`` rows each, the last one shorter."""
    held: list[tuple[Any, ...]] = []
    count = 0

    def joined(parts: list[tuple[Any, ...]]) -> tuple[Any, ...]:
        if len(parts) == 1:
            return parts[0]
        return tuple(None if p[0] is None else np.concatenate(p) for p in zip(*parts))

    for item in items:
        held.append(item)
        count += len(item[-1])
        while count >= rows:
            whole = joined(held)
            yield tuple(None if a is None else a[:rows] for a in whole)
            rest = tuple(None if a is None else a[rows:] for a in whole)
            count -= rows
            held = [rest] if count else []
    if count:
        yield joined(held)


def _rotations(quat: NDArray[np.float64], lines: list[int], scalar_first: bool) -> Rotation:
    zero = ~(quat != 0.0).any(axis=1)
    if zero.any():
        raise ValueError(f"line {lines[int(np.argmax(zero))]}: expected a nonzero quaternion, got zeros")
    return Rotation.from_quat(quat, scalar_first=scalar_first)


def iter_tum(source: Any, *, block_rows: int = BLOCK_ROWS) -> Iterator[Block]:
    """Blocks of a TUM file: times in seconds and poses (module docstring)."""
    for v, _, lines in _parsed(source, None, (8,), _TUM_FIELDS, block_rows):
        poses = RigidTransform.from_components(v[:, 1:4], _rotations(v[:, 4:8], lines, False))
        yield Block(v[:, 0], poses, None, lines)


def iter_kitti(source: Any, *, block_rows: int = BLOCK_ROWS, tol: float = KITTI_TOL) -> Iterator[Block]:
    """Blocks of a KITTI poses file (module docstring). Rotation blocks within ``tol`` of
    orthonormal (``|R^T R - I|_F``) are replaced by the nearest rotation; others raise,
    naming the line."""
    for v, _, lines in _parsed(source, None, (12,), "the 3x4 matrix [R | t] row by row", block_rows):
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
        yield Block(None, poses, None, lines)


def iter_euroc(source: Any, *, block_rows: int = BLOCK_ROWS) -> Iterator[Block]:
    """Blocks of a EuRoC ground-truth CSV: int64 nanosecond stamps, poses and (with 17
    columns) the 9 further columns (module docstring)."""
    what = "timestamp [ns], p x y z, q w x y z, and optionally v x y z, b_w x y z, b_a x y z"
    for v, stamps, lines in _parsed(source, ",", (17, 8), what, block_rows, stamps=True):
        poses = RigidTransform.from_components(v[:, 1:4], _rotations(v[:, 4:8], lines, True))
        yield Block(stamps, poses, v[:, 8:] if v.shape[1] == 17 else None, lines)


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


def _put(f: IO[str], v: NDArray[np.float64], sep: str, stamps: NDArray[np.int64] | None = None) -> None:
    """Write rows of numbers as lines to ``f``, each number in its shortest round-trip form
    (pyarrow's spelling where it is installed, ``1`` for ``1.0``; else Python's ``repr``);
    ``stamps``, integers, go first. pyarrow's text goes to the bytes under ``f`` where
    there are some, with no decoding."""
    pcsv = _arrow_csv()
    if pcsv is None or not len(v):
        rows = v.tolist() if stamps is None else [[int(a), *b] for a, b in zip(stamps.tolist(), v.tolist())]
        f.write("".join(sep.join(map(repr, row)) + "\n" for row in rows))
        return
    import pyarrow as pa

    def array(a: NDArray[Any]) -> Any:  # over numpy's memory; pa.array(a) would import pandas (0.5 s)
        a = np.ascontiguousarray(a)
        return pa.Array.from_buffers(pa.from_numpy_dtype(a.dtype), len(a), [None, pa.py_buffer(a)])

    columns = ([] if stamps is None else [array(stamps)]) + [array(c) for c in v.T]
    table = pa.Table.from_arrays(columns, names=[f"c{j}" for j in range(len(columns))])
    out = pa.BufferOutputStream()
    pcsv.write_csv(table, out, write_options=pcsv.WriteOptions(include_header=False, delimiter=sep, quoting_style="none"))
    data = memoryview(out.getvalue())
    raw = getattr(f, "buffer", None)
    if raw is not None and getattr(f, "encoding", "").lower().replace("-", "") in ("utf8", "ascii"):
        f.flush()
        raw.write(data)
    else:
        f.write(bytes(data).decode("ascii"))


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
            _put(f, np.column_stack([tt, p.translation, q]), " ")


def write_kitti(dest: Any, poses: Any) -> None:
    """Write a KITTI poses file: the 12 numbers of ``[R | t]`` of each pose, row by row.
    ``poses`` is a RigidTransform ``(n,)`` or, for streaming, an iterable of them; times,
    which KITTI keeps apart, go to a ``times.txt`` of their own (one a line)."""
    items = [poses] if isinstance(poses, RigidTransform) else poses
    with _target(dest) as f:
        for p in items:
            _blocks(None, p)  # the shape check
            _put(f, p.as_matrix()[:, :3, :].reshape(-1, 12), " ")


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
            _put(f, np.column_stack(cols), ",", ss)


def write_times(dest: Any, times: ArrayLike) -> None:
    """Write a KITTI ``times.txt``: one time in seconds a line (:func:`read_times`' inverse)."""
    t = np.asarray(times, dtype=np.float64)
    if t.ndim != 1 or not np.isfinite(t).all():
        raise ValueError(f"expected finite times of shape (n,), got shape {t.shape}")
    with _target(dest) as f:
        _put(f, t[:, None], " ")
