"""Chunked writers for CSV, ``.npy`` and Parquet, and the :class:`Sink` they write to.

A regular output file is replaced atomically, by a temporary file renamed on success;
special files (pipes, devices, descriptors) are written to directly.

A writer's ``write(rest, blocks)`` takes the columns passed through (``rest``) and the
new numbers as ``blocks``: 1-D arrays of one column each, or ``(m, k)`` arrays of ``k``
columns, in the output's order; each format takes them as it lays them out (``.npy``
as rows, Arrow by columns).

Floats are written with full round-trip precision: pyarrow writes the shortest form that
reads back bit for bit, the ``csv`` module Python's ``repr``. ``.npy`` output gets its
row count in the header once the last chunk is written.
"""

from __future__ import annotations

import contextlib
import csv
import errno
import functools
import io
import os
import queue
import shutil
import stat
import sys
import tempfile
import threading
from collections.abc import Iterator
from typing import IO, Any

import numpy as np

from .errors import InputError
from .io import have_arrow, need_arrow

__all__ = ["Sink", "open_writer", "Output", "Background"]


def _descriptor(path: str) -> int | None:
    """``N`` when ``path`` names one of this process's open descriptors: ``/dev/stdout``, ``/dev/fd/N``, ...

    The links are followed one by one, since the last one names the descriptor's file
    (the terminal, the pipe, the file standard output was redirected to).
    """
    fds = os.path.realpath("/proc/self/fd")
    p = os.path.abspath(path)
    for _ in range(40):  # the kernel's own limit on links in a row
        folder, name = os.path.split(p)
        if name.isdigit() and os.path.realpath(folder) == fds:
            return int(name)
        try:
            p = os.path.join(folder, os.readlink(p))
        except OSError:
            return None
    return None


def _writable(path: str, st: os.stat_result) -> bool:
    """Whether this user may write the file by its permissions, as ``mv`` and ``cp -i`` ask before replacing.

    Root may write anything; it is asked, as those tools ask it, whether any write bit is set.
    """
    if os.geteuid() == 0:
        return bool(st.st_mode & 0o222)
    return os.access(path, os.W_OK)


def _errno_text(exc: OSError) -> str:
    return os.strerror(exc.errno) if exc.errno else (exc.strerror or str(exc))


class Sink:
    """Where output goes, as careful command-line tools treat their targets.

    * a regular file, or a path that does not exist yet: a temporary file beside it
      (beside a symlink's target), renamed over it by :meth:`commit` once written and
      flushed to disk; the file replaced keeps its mode and, where permitted, its owner;
      a file without write permission is not replaced;
    * ``-``, a descriptor (``/dev/stdout``, ``/dev/fd/N`` from a process substitution),
      a FIFO or a device: written to directly as the output is produced. ``.npy``
      (``streamable`` false: its row count is written last) is collected in an
      anonymous temporary file and copied out on success.

    ``source`` is the input's ``os.stat_result``: writing over it is refused unless
    ``in_place``, which replaces it (atomically, after it has been read to its end).
    """

    def __init__(self, path: str, streamable: bool, source: os.stat_result | None = None, in_place: bool = False) -> None:
        self.path, self.tmp, self.native = path, None, None
        self.replaced: os.stat_result | None = None
        """The status of the file a rename will replace (``None``: a new file, or a direct write)."""
        self.out = self._direct(path)
        """The destination of a direct write (``None``: a rename at commit)."""
        here = os.fstat(self.out.fileno()) if self.out is not None else self.replaced
        if source is not None and here is not None and stat.S_ISREG(here.st_mode) and os.path.samestat(here, source):
            if self.out is not None:
                raise InputError(f"cannot write {path}: it is the input, which would be overwritten while it is read")
            if not in_place:
                raise InputError(f"cannot write {path}: it is the input; give --in-place to replace it, or another -o")
        elif in_place:
            raise InputError(f"--in-place replaces the input file, but {path} is not the input")
        if self.out is not None:
            self.file: IO[bytes] = self.out if streamable else tempfile.TemporaryFile()
            return
        folder, name = os.path.split(self.target)
        try:
            fd, self.tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".part", dir=folder)
        except OSError as exc:
            raise InputError(f"cannot write {path}: {_errno_text(exc)}") from None
        self.file = os.fdopen(fd, "w+b")

    def _direct(self, path: str) -> IO[bytes] | None:
        """The open destination of a direct write; or ``None``, with the file a rename will replace found."""
        if path == "-":
            return sys.stdout.buffer
        fd = _descriptor(path)
        try:
            if fd is not None:
                return os.fdopen(os.dup(fd), "wb")
            st: os.stat_result | None = os.stat(path)
        except FileNotFoundError:
            st = None
        except OSError as exc:
            raise InputError(f"cannot write {path}: {_errno_text(exc)}") from None
        if st is not None and stat.S_ISDIR(st.st_mode) or path.endswith(os.sep) or os.path.basename(path) in (".", ".."):
            raise InputError(f"cannot write {path}: it names a folder; give the name of a file")
        if st is not None and not stat.S_ISREG(st.st_mode):  # a FIFO, a device: as the shell's > opens it
            try:
                return os.fdopen(os.open(path, os.O_WRONLY), "wb")
            except OSError as exc:
                raise InputError(f"cannot write {path}: {_errno_text(exc)}") from None
        self.target = os.path.realpath(path)
        if st is not None and not _writable(self.target, st):
            raise InputError(
                f"cannot replace {path}: it is read-only (mode {stat.S_IMODE(st.st_mode):04o}); "
                "make it writable (chmod u+w) or remove it first"
            )
        self.replaced = st
        return None

    def stream(self) -> Any:
        """The output for pyarrow: a native file where there is a temporary one, so that writing never waits for the GIL."""
        if self.tmp is None:
            return self.file
        import pyarrow as pa

        self.native = pa.OSFile(self.tmp, "wb")
        return self.native

    def _close_native(self) -> None:
        if self.native is not None:
            self.native.close()
            self.native = None

    def commit(self) -> None:
        """Publish the output: copy it out, or give it the old file's mode and owner, sync it and rename it."""
        try:
            self._close_native()
            self.file.flush()
            if self.out is not None:
                if self.file is not self.out:
                    self.file.seek(0)
                    shutil.copyfileobj(self.file, self.out)
                    self.file.close()
                    self.out.flush()
                if self.out is not sys.stdout.buffer:
                    self.out.close()
                return
            fd = self.file.fileno()
            os.fchmod(fd, self._mode(fd))
            os.fsync(fd)
            self.file.close()
            os.replace(self.tmp, self.target)
            self.tmp = None
            _sync_folder(os.path.dirname(self.target))
        except OSError as exc:
            raise _write_error(self.path, exc) from None

    def _mode(self, fd: int) -> int:
        """The mode for the new file: the replaced one's (owner kept where permitted), else 0666 less the umask."""
        if self.replaced is None:
            umask = os.umask(0)
            os.umask(umask)
            return 0o666 & ~umask
        st = self.replaced
        try:
            os.fchown(fd, st.st_uid, st.st_gid)
        except PermissionError:
            try:
                os.fchown(fd, -1, st.st_gid)
            except PermissionError:
                pass
        mode = stat.S_IMODE(st.st_mode)
        mine = os.fstat(fd)
        # as cp -p does: set-user and set-group bits only with the owner they were given for
        return mode if (mine.st_uid, mine.st_gid) == (st.st_uid, st.st_gid) else mode & 0o777

    def abort(self) -> None:
        """Remove the temporary file: nothing that looks valid is left behind."""
        try:
            self._close_native()
        except OSError:
            pass
        if self.out is not None and self.file is not self.out:
            self.file.close()
        if self.out is not None and self.out is not sys.stdout.buffer:
            try:
                self.out.close()
            except OSError:
                pass
        if self.tmp is not None:
            self.file.close()
            try:
                os.unlink(self.tmp)
            except FileNotFoundError:
                pass

    @contextlib.contextmanager
    def errors(self) -> Iterator[None]:
        """A context in which an error of the operating system names the output as the user gave it."""
        try:
            yield
        except OSError as exc:
            raise _write_error(self.path, exc) from None


def _write_error(path: str, exc: OSError) -> BaseException:
    """What to raise for ``exc`` while writing ``path``: an error naming it.

    A reader gone (``| head``) raises as it is, which ends the run quietly with status 1,
    as click and the shell's tools do.
    """
    return exc if exc.errno == errno.EPIPE else InputError(f"cannot write {path}: {_errno_text(exc)}")


def _sync_folder(folder: str) -> None:
    """Make a rename durable, as sqlite syncs the folder of a file it has just created."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def columns_of(blocks: list[np.ndarray]) -> list[np.ndarray]:
    """The columns of ``blocks``: each 1-D array is one column, each ``(m, k)`` array ``k`` of them."""
    return [c for b in blocks for c in ([b] if b.ndim == 1 else b.T)]


def _floats(pa: Any, column: np.ndarray) -> Any:
    """A float64 Arrow array over a contiguous float64 column, without a copy (nor ``pa.array``'s checks)."""
    column = np.ascontiguousarray(column, dtype=np.float64)
    return pa.Array.from_buffers(pa.float64(), len(column), [None, pa.py_buffer(column)])


class ArrowCsvWriter:
    """CSV through ``pyarrow.csv``: shortest round-trip floats, quotes only where needed."""

    def __init__(self, sink: Sink, rest: list[tuple[str, Any]], names: list[str], flags: list[str]) -> None:
        import pyarrow as pa
        import pyarrow.csv as pcsv

        fields = [pa.field(n, t) for n, t in rest] + [pa.field(n, pa.float64()) for n in names]
        self.schema = pa.schema(fields + [pa.field(n, pa.uint8()) for n in flags])
        self.pa, self.nflags = pa, len(flags)
        header = io.StringIO()
        csv.writer(header, lineterminator="\n").writerow(self.schema.names)
        out = sink.stream()
        out.write(header.getvalue().encode())
        options = pcsv.WriteOptions(include_header=False, quoting_style="needed")
        self.writer = pcsv.CSVWriter(out, self.schema, write_options=options)

    def write(self, rest: Any, blocks: list[np.ndarray]) -> None:
        pa = self.pa
        columns = columns_of(blocks)
        arrays = (list(rest.columns) if rest is not None else []) + [_floats(pa, c) for c in columns[: len(columns) - self.nflags]]
        arrays += [pa.array(c) for c in columns[len(columns) - self.nflags :]]
        self.writer.write_batch(pa.RecordBatch.from_arrays(arrays, schema=self.schema))

    def close(self) -> None:
        self.writer.close()


class PythonCsvWriter:
    """CSV through the standard ``csv`` module; floats as ``repr`` (round-trip exact)."""

    def __init__(self, sink: Sink, rest: list[tuple[str, Any]], names: list[str], flags: list[str]) -> None:
        self.text = io.TextIOWrapper(sink.file, encoding="utf-8", newline="", write_through=False)
        self.rows = csv.writer(self.text, lineterminator="\n")
        self.rows.writerow([n for n, _ in rest] + names + flags)

    def write(self, rest: Any, blocks: list[np.ndarray]) -> None:
        texts = [list(map(repr, c.tolist())) for c in columns_of(blocks)]
        if rest is None:
            self.rows.writerows(zip(*texts))
        elif isinstance(rest, list):
            self.rows.writerows(r + list(t) for r, t in zip(rest, zip(*texts)))
        else:
            fields = rest.to_pylist()
            self.rows.writerows(list(f.values()) + list(t) for f, t in zip(fields, zip(*texts)))

    def close(self) -> None:
        self.text.flush()
        self.text.detach()


class NpyWriter:
    """A ``.npy`` array ``(n,) + shape`` written in chunks; the row count goes in at the end."""

    _HEADER = 128

    def __init__(self, sink: Sink, tail: tuple[int, ...]) -> None:
        self.file, self.tail, self.n = sink.file, tail, 0
        self.file.write(self._header(0))

    def _header(self, n: int) -> bytes:
        text = repr({"descr": "<f8", "fortran_order": False, "shape": (n, *self.tail)}).encode()
        pad = self._HEADER - 10 - len(text) - 1
        return b"\x93NUMPY\x01\x00" + (self._HEADER - 10).to_bytes(2, "little") + text + b" " * pad + b"\n"

    def write(self, rest: Any, blocks: list[np.ndarray]) -> None:
        if len(blocks) == 1 and blocks[0].ndim == 2 and blocks[0].dtype == "<f8" and blocks[0].flags.c_contiguous:
            block = blocks[0]  # one representation's rows, as they came: written as they are
        else:
            block = np.empty((len(blocks[0]), sum(1 if b.ndim == 1 else b.shape[1] for b in blocks)), dtype="<f8")
            j = 0
            for b in blocks:
                k = 1 if b.ndim == 1 else b.shape[1]
                block[:, j : j + k] = b.reshape(len(b), k)
                j += k
        self.file.write(memoryview(block).cast("B"))
        self.n += len(block)

    def close(self) -> None:
        self.file.seek(0)
        self.file.write(self._header(self.n))
        self.file.seek(0, os.SEEK_END)


class ParquetWriter:
    """Parquet through ``pyarrow.parquet``, one row group per chunk.

    The computed columns are written plain, without pyarrow's default dictionary
    encoding: their values hardly ever repeat, so a dictionary is built for every row
    group only to be dropped when it outgrows its page, which made writing 10^7 rows of
    three columns take 6.7x as long (15.7 s against 2.3 s). Columns passed through keep
    it.
    """

    def __init__(self, sink: Sink, rest: list[tuple[str, Any]], names: list[str], flags: list[str]) -> None:
        need_arrow("Parquet")
        import pyarrow as pa

        fields = [pa.field(n, t) for n, t in rest] + [pa.field(n, pa.float64()) for n in names]
        self.schema = pa.schema(fields + [pa.field(n, pa.bool_()) for n in flags])
        self.nflags, self.pa = len(flags), pa
        self.writer = _quiet_parquet_writer()(sink.stream(), self.schema, use_dictionary=[n for n, _ in rest])

    def write(self, rest: Any, blocks: list[np.ndarray]) -> None:
        pa = self.pa
        columns = columns_of(blocks)
        k = len(columns) - self.nflags
        if isinstance(rest, list):
            kept = [pa.array(list(c), pa.string()) for c in zip(*rest)] if rest else []
            arrays = kept or [pa.array([], pa.string()) for _ in range(len(self.schema) - len(columns))]
        else:
            arrays = list(rest.columns) if rest is not None else []
        arrays += [_floats(pa, c) for c in columns[:k]]
        arrays += [pa.array(c.astype(bool)) for c in columns[k:]]
        self.writer.write_table(pa.Table.from_arrays(arrays, schema=self.schema))

    def close(self) -> None:
        self.writer.close()


@functools.cache
def _quiet_parquet_writer() -> Any:
    """pyarrow's Parquet writer, without the error its finaliser reports when the file is already gone.

    A run interrupted (Ctrl-C) at any moment after the writer was made removes its
    temporary file; when the writer is collected later, its finaliser would close it
    again, fail and print an ``Exception ignored`` traceback after the one-line message.
    """
    import pyarrow.parquet as pq

    class QuietParquetWriter(pq.ParquetWriter):
        def __del__(self) -> None:
            try:
                super().__del__()
            except Exception:  # noqa: S110 - the output was abandoned; there is nothing to report
                pass

    return QuietParquetWriter


def open_writer(
    sink: Sink, fmt: str, rest: list[tuple[str, Any]], names: list[str], flags: list[str], tail: tuple[int, ...],
    engine: str,
) -> Output:
    """A writer of ``rest`` columns, then float columns ``names``, then 0/1 columns ``flags``.

    ``.npy`` keeps only the numbers: an array ``(n,) + tail``.
    """
    if fmt == "npy":
        return Output(NpyWriter(sink, tail), sink, background=False)
    if fmt == "parquet":
        return Output(ParquetWriter(sink, rest, names, flags), sink)
    if engine == "arrow" or (engine == "auto" and have_arrow()):
        return Output(ArrowCsvWriter(sink, rest, names, flags), sink)
    return Output(PythonCsvWriter(sink, rest, names, flags), sink, background=False)


class Background:
    """A stage whose ``write`` runs in a thread, so it overlaps the stages before it.

    pyarrow formats and writes, and the compiled kernels convert, without holding the
    GIL; at most ``depth`` items wait. An error in the thread is raised by the next
    :meth:`write` or by :meth:`finish`.
    """

    def __init__(self, target: Any, depth: int = 2) -> None:
        self.target, self.error, self.cancelled = target, None, False
        self.queue: queue.Queue[Any] = queue.Queue(depth)
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while (item := self.queue.get()) is not None:
            if self.error is None and not self.cancelled:
                try:
                    self.target.write(*item)
                except BaseException as exc:  # handed to the main thread
                    self.error = exc

    def write(self, *item: Any) -> None:
        if self.error is not None:
            raise self.error
        self.queue.put(item)

    def stop(self, cancel: bool = False) -> None:
        """End the thread once the queued items are done (``cancel``: dropped; the current one still ends)."""
        self.cancelled = self.cancelled or cancel
        if self.thread.is_alive():
            self.queue.put(None)
            self.thread.join()

    def finish(self) -> None:
        """Wait for every queued item; raise the thread's error if there was one."""
        self.stop()
        if self.error is not None:
            raise self.error

    def close(self) -> None:
        self.finish()
        self.target.close()


class Output:
    """A writer as the commands use it: pyarrow's in a background thread, its errors naming the output."""

    def __init__(self, target: Any, sink: Sink, background: bool = True) -> None:
        self.target, self.sink = target, sink
        self.stage = Background(target) if background else None

    def write(self, rest: Any, blocks: list[np.ndarray]) -> None:
        with self.sink.errors():
            (self.stage or self.target).write(rest, blocks)

    def close(self) -> None:
        with self.sink.errors():
            (self.stage or self.target).close()

    def abort(self) -> None:
        """Stop at once: what is queued is dropped, the item being written finishes."""
        if self.stage is not None:
            self.stage.stop(cancel=True)
