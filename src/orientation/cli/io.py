"""Chunked readers for CSV, ``.npy`` and Parquet files, and pipes (``-``).

A reader yields :class:`Chunk` objects: the numbers of one representation's columns as
a float64 array ``(m, k)``, the other columns untouched (``rest``), and the rows whose
numbers did not parse. The writers (:mod:`.writers`) take the untouched columns back
with the new numbers. Memory is bounded by the chunk size whatever the file's length.

CSV goes through ``pyarrow.csv`` when pyarrow is installed (multithreaded parsing) and
through the standard ``csv`` module otherwise; both read the columns passed through as
text, so they keep their exact spelling.
"""

from __future__ import annotations

import csv
import io
import os
import queue
import stat
import sys
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import IO, Any

import numpy as np

from .._arrow_numpy import float_view, floats, valid
from .errors import InputError
from .places import BlockLines, Lines, Place, Rows, line_breaks, numbered, record_end, undecodable

__all__ = ["Chunk", "have_arrow", "need_arrow", "file_format", "is_dataset", "open_reader"]

CHUNK_ROWS = 1 << 17
"""Rows per chunk for the Python CSV engine, ``.npy`` and Parquet."""
BLOCK_BYTES = 1 << 21
"""Bytes per block for the pyarrow CSV engine (about 26 000 rows of quaternions)."""
PARSERS = 2
"""Blocks the pyarrow CSV engine parses at once (each with pyarrow's own threads too)."""
PARQUET_BUFFER = 1 << 20
"""Bytes of a Parquet column chunk read at a time (a page or a few)."""


@dataclass
class Chunk:
    """One block of rows: ``values (m, k)``, the other columns, unparsed numbers, and where the rows are.

    ``start`` counts the rows read before (those with the header's number of fields);
    ``skipped`` says why each record of the block with another number of fields was
    left out, in file order; ``places`` gives the :class:`~.places.Place` of a row
    (``places.row(i)``) and of a record left out (``places.skipped(j)``).
    """

    values: np.ndarray
    rest: Any
    start: int
    bad: dict[int, str] = field(default_factory=dict)
    skipped: list[str] = field(default_factory=list)
    places: Any = None

    def __post_init__(self) -> None:
        if self.places is None:
            self.places = Rows(self.start)


def have_arrow() -> bool:
    import importlib.util

    return importlib.util.find_spec("pyarrow") is not None


FORMATS = {".csv": "csv", ".npy": "npy", ".parquet": "parquet", ".pq": "parquet"}
"""The extensions that name a format."""


def file_format(path: str, given: str | None, option: str | None = None) -> str:
    """``given``, or the format named by the file's extension: CSV for ``-`` and names without one.

    With ``option`` (an output's), an extension that names no format is refused rather
    than written as CSV under a misleading name; an input's is read as CSV.
    """
    if given:
        return given
    ext = os.path.splitext(path)[1].lower()
    if ext in FORMATS:
        return FORMATS[ext]
    if ext and option and path != "-":
        raise InputError(
            f"cannot tell the format of {path} from its extension {ext}: expected {', '.join(FORMATS)}, "
            f"or name it with {option} csv|npy|parquet"
        )
    return "csv"


def need_arrow(what: str) -> None:
    if not have_arrow():
        raise InputError(f"{what} needs pyarrow: pip install 'orientation[parquet]'")


def _key(name: str) -> str:
    return name.strip().casefold()


def _find(header: list[str], name: str, exact: bool) -> int | None:
    """The index of the column called ``name`` whatever its case and surrounding spaces.

    Two such columns are an error, unless ``exact`` (a name given with --columns) and
    one of them is spelled exactly so.
    """
    if exact and header.count(name) == 1:
        return header.index(name)
    found = [i for i, h in enumerate(header) if _key(h) == _key(name)]
    if len(found) > 1:
        raise InputError(
            f"the header has {len(found)} columns that could be {name}: "
            f"{', '.join(repr(header[i]) for i in found)}; name the ones to read with --columns"
        )
    return found[0] if found else None


def _pick(header: list[str], rep: Any, names: list[str] | None) -> list[int]:
    """Indices of the representation's columns in ``header`` (``names``, or its columns, or their aliases)."""
    for cand in ([names] if names else [list(rep.columns), list(rep.aliases)]):
        found = [_find(header, c, cand is names) for c in cand] if cand else [None]
        if None in found:
            continue
        if len(cand) != rep.width:
            raise InputError(f"{rep.name} needs {rep.width} columns, --columns named {len(cand)}")
        if len(set(found)) != len(found):
            raise InputError(f"--columns {','.join(cand)} names a column of the header twice: {','.join(header)}")
        return found
    wanted = ",".join(names or rep.columns)
    raise InputError(
        f"the header ({','.join(header)}) lacks the {rep.name} columns {wanted}; name them with --columns"
    )


def _floats(texts: list[Any], column: str, bad: dict[int, str]) -> np.ndarray:
    """Numbers from text, one by one; NaN and an entry in ``bad`` where one does not parse."""
    out = np.empty(len(texts))
    for i, t in enumerate(texts):
        try:
            out[i] = float(t)
        except (TypeError, ValueError):
            out[i] = np.nan
            shown = "an empty field" if t in ("", None) else repr(t)
            bad.setdefault(i, f"column {column}: {shown} is not a number")
    return out


def _fstat(file: Any) -> os.stat_result | None:
    try:
        return os.fstat(file.fileno())
    except (OSError, ValueError, io.UnsupportedOperation):  # a stand-in for stdin, without a descriptor
        return None


def _stdin(raw: bool) -> IO[Any]:
    """Standard input through a file object of its own (unbuffered if ``raw``), not
    ``sys.stdin.buffer``: the command's reading thread may be waiting on a pipe when an
    error ends the run, and the interpreter, shutting down, takes the lock of
    ``sys.stdin.buffer`` (a fatal error were that thread holding it)."""
    try:
        fd = sys.stdin.fileno()
    except (AttributeError, OSError, ValueError, io.UnsupportedOperation):  # a stand-in without a descriptor
        return sys.stdin.buffer
    raw_file = io.FileIO(fd, "rb", closefd=False)
    return raw_file if raw else io.BufferedReader(raw_file)


class _Reader:
    """Common parts: the byte source, its size, and how far reading has got."""

    unit = "B"
    raw_stdin = False
    """Read standard input unbuffered (pyarrow's CSV reader buffers it itself)."""

    def __init__(self, path: str) -> None:
        self.path = path
        if path == "-":
            self.file: IO[Any] = _stdin(self.raw_stdin)
            self.total: int | None = None
        else:
            try:
                self.file = open(path, "rb")
            except OSError as exc:
                raise InputError(f"cannot read {path}: {exc.strerror}") from None
            self.total = os.fstat(self.file.fileno()).st_size
        self.stat = _fstat(self.file)
        """The input's file status, so that the output is not written over it unawares."""
        self.rest_names: list[str] = []

    def done(self) -> int:
        try:
            return self.file.tell()
        except (OSError, ValueError):  # a pipe, or already closed
            return 0

    def close(self) -> None:
        if self.path != "-":  # standard input is left open (its reading thread may still wait on it)
            self.file.close()


class _CsvReader(_Reader):
    def __init__(self, path: str, rep: Any, names: list[str] | None) -> None:
        super().__init__(path)
        self.header = self._header()
        self.width = len(self.header)
        self.cols = _pick(self.header, rep, names)
        self.names = [self.header[i] for i in self.cols]
        self.rest_idx = [i for i in range(self.width) if i not in self.cols]
        self.rest_names = [self.header[i] for i in self.rest_idx]
        self.records = 0
        """Records read so far (rows, and records left out for their number of fields)."""

    def _header(self) -> list[str]:
        line = self.file.readline()
        if not line.strip():
            raise InputError(f"{self.path}: empty file, expected a header line naming the columns")
        try:
            header = next(csv.reader([line.decode("utf-8-sig")]))
        except UnicodeDecodeError:
            raise InputError(f"{self.path}: {undecodable(line, 1)}the header is not UTF-8 text") from None
        if len(set(header)) != len(header):
            raise InputError(f"{self.path}: the header names a column twice: {','.join(header)}")
        return header

    def _wrong_width(self, fields: int) -> str:
        return f"{fields} fields where the header has {self.width}"


class ArrowCsvReader(_CsvReader):
    """CSV through ``pyarrow.csv``, in blocks of whole records parsed ahead in threads.

    Each block (about :data:`BLOCK_BYTES`, ending after a line break outside quotes)
    is parsed by pyarrow with the representation's columns as float64 and the others as
    text; a value that does not parse makes pyarrow stop, and that block alone is parsed
    again as text, where the bad values are found one by one. A block keeps its bytes
    for the messages that need a line number. Files and pipes are read alike.
    """

    raw_stdin = True

    def __init__(self, path: str, rep: Any, names: list[str] | None) -> None:
        super().__init__(path, rep, names)
        import pyarrow as pa

        self.rest_types = [pa.string()] * len(self.rest_idx)
        self._done = self.file.tell() if self.total is not None else 0
        self.rows, self.line = 0, 2
        """Rows numbered so far, and the line the next block starts on."""

    def done(self) -> int:
        return self._done

    def _parse(self, block: bytearray, fast: bool) -> tuple[Any, list[str]]:
        import pyarrow as pa
        import pyarrow.csv as pcsv

        wrong: list[str] = []

        def wrong_width(row: Any) -> str:
            wrong.append(self._wrong_width(row.actual_columns))
            return "skip"

        types = {h: pa.string() for h in self.header}
        if fast:
            types.update({n: pa.float64() for n in self.names})
        table = pcsv.read_csv(
            pa.py_buffer(block),
            read_options=pcsv.ReadOptions(column_names=self.header, block_size=len(block) + 1, use_threads=False),
            parse_options=pcsv.ParseOptions(invalid_row_handler=wrong_width, newlines_in_values=b'"' in block),
            convert_options=pcsv.ConvertOptions(column_types=types, null_values=[""]),
        )
        return table, wrong

    def _chunk(self, block: bytearray) -> tuple[Chunk, int]:
        """The chunk of one block, not yet numbered, and the block's line breaks.

        Parsed again as text if a value stopped pyarrow; ArrowInvalid if even that fails.
        Blocks are made in several threads at once, and numbered in order by :meth:`_number`.
        """
        import pyarrow as pa

        fast = True
        try:
            table, wrong = self._parse(block, fast)
        except pa.ArrowInvalid:
            fast = False
            table, wrong = self._parse(block, fast)
        batch = pa.RecordBatch.from_arrays([c.combine_chunks() for c in table.columns], schema=table.schema)
        values = np.empty((batch.num_rows, len(self.cols)))
        bad: dict[int, str] = {}
        for j, (i, name) in enumerate(zip(self.cols, self.names)):
            col = batch.column(i)
            if fast:
                values[:, j] = floats(col)
                if col.null_count:
                    for r in np.flatnonzero(~valid(col)).tolist():
                        bad.setdefault(r, f"column {name}: an empty field is not a number")
                continue
            try:
                as_float = col.cast(pa.float64())
            except pa.ArrowInvalid:
                as_float = None
            if as_float is not None and not as_float.null_count:
                values[:, j] = float_view(as_float)
            else:  # words, or fields left empty: each bad field named
                values[:, j] = _floats(col.to_pylist(), name, bad)
        breaks = line_breaks(block)
        places = BlockLines(block, 0, 0, batch.num_rows, len(wrong), self.width, breaks)
        return Chunk(values, batch.select(self.rest_idx), 0, bad, wrong, places), breaks

    def _number(self, job: Any, block: bytearray) -> Chunk:
        """The chunk of the next block in the file, with its first row, record and line."""
        import pyarrow as pa

        try:
            chunk, breaks = job.result()
        except pa.ArrowInvalid as exc:
            if where := undecodable(block, self.line):
                raise InputError(f"{self.path}: {where}not UTF-8 text") from None
            where = Place(None, span=(self.line, self.line + max(line_breaks(block) - 1, 0)))
            raise InputError(f"{self.path}: {where}: {' '.join(str(exc).split())}") from None
        chunk.start, chunk.places.first_line, chunk.places.first_row = self.rows, self.line, self.records + 1
        self.rows += len(chunk.values)
        self.records += len(chunk.values) + len(chunk.skipped)
        self.line += breaks
        return chunk

    def __iter__(self) -> Iterator[Chunk]:
        from concurrent.futures import ThreadPoolExecutor

        # pyarrow parses without the GIL: blocks are cut in one thread and parsed in PARSERS at once
        prefix = "orientation-csv"
        pool = ThreadPoolExecutor(PARSERS, thread_name_prefix=prefix)
        blocks = _blocks(self.file, record_end, self._done)
        jobs = _ahead(((pool.submit(self._chunk, b), b, offset) for b, offset in blocks), depth=PARSERS)
        try:
            for job, block, done in jobs:
                chunk = self._number(job, block)
                self._done = done
                yield chunk
        finally:
            jobs.close()  # no more blocks submitted
            # a parser is not joined from itself (this generator finalized in one of them)
            pool.shutdown(wait=not threading.current_thread().name.startswith(prefix), cancel_futures=True)


class PythonCsvReader(_CsvReader):
    """CSV through the standard ``csv`` module, for machines without pyarrow."""

    def __init__(self, path: str, rep: Any, names: list[str] | None) -> None:
        super().__init__(path, rep, names)
        self.text = io.TextIOWrapper(self.file, encoding="utf-8", newline="")
        self.records_of = numbered(csv.reader(self.text), 2)

    def __iter__(self) -> Iterator[Chunk]:
        try:
            yield from self._chunks()
        except UnicodeDecodeError:
            raise InputError(f"{self.path}: {self._undecodable()}not UTF-8 text") from None

    def _undecodable(self) -> str:
        """Where the file stops being UTF-8 (read again; a pipe cannot be, and is not placed)."""
        if self.path == "-":
            return ""
        line = 2
        with open(self.path, "rb") as f:
            f.readline()
            for block, _ in _blocks(f, lambda data: data.rfind(b"\n") + 1, 0):
                if where := undecodable(block, line):
                    return where
                line += line_breaks(block)
        return ""

    def _chunks(self) -> Iterator[Chunk]:
        start = 0
        while True:
            rows: list[list[str]] = []
            skipped: list[str] = []
            places = Lines()
            for row, line in self.records_of:
                self.records += 1
                kept = len(row) == self.width
                places.add(self.records, line, kept)
                if kept:
                    rows.append(row)
                    if len(rows) == CHUNK_ROWS:
                        break
                else:
                    skipped.append(self._wrong_width(len(row)))
            if not rows and not skipped:
                return
            bad: dict[int, str] = {}
            values = np.empty((len(rows), len(self.cols)))
            for j, (i, name) in enumerate(zip(self.cols, self.names)):
                texts = [r[i] for r in rows]
                try:
                    values[:, j] = np.array(texts, dtype=np.float64)
                except ValueError:
                    values[:, j] = _floats(texts, name, bad)
            rest = [[r[i] for i in self.rest_idx] for r in rows]
            yield Chunk(values, rest, start, bad, skipped, places)
            start += len(rows)

    def close(self) -> None:
        self.text.detach()
        super().close()


def _blocks(file: IO[bytes], cut: Callable[[bytearray], int], offset: int) -> Iterator[tuple[bytearray, int]]:
    """Blocks of about :data:`BLOCK_BYTES` from ``file`` past its header, each ending where ``cut`` says.

    Each comes with the bytes read up to its end (``offset``: those read before); blocks
    of blank lines alone are left out. A block is read into its own buffer, once.
    """
    rest = b""
    while True:
        block = bytearray(len(rest) + BLOCK_BYTES)
        block[: len(rest)] = rest
        view, got = memoryview(block)[len(rest) :], 0
        while got < BLOCK_BYTES and (n := file.readinto(view[got:])):  # a pipe gives what has arrived
            got += n
        view.release()
        del block[len(rest) + got :]
        offset += got
        end = cut(block) if got else len(block)  # at the end, whatever is left
        rest = bytes(block[end:])
        del block[end:]
        if block and not block.isspace():
            yield block, offset - len(rest)
        if not got:
            return


def _ahead(items: Iterator[Any], depth: int = 2) -> Iterator[Any]:
    """``items``, made in a thread up to ``depth`` ahead of their use (pyarrow parses without the GIL)."""
    made: queue.Queue[tuple[bool, Any]] = queue.Queue(depth)
    stop = threading.Event()

    def put(item: tuple[bool, Any]) -> bool:
        while not stop.is_set():
            try:
                made.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def make() -> None:
        try:
            for item in items:
                if not put((True, item)):
                    return
            put((False, None))
        except BaseException as exc:  # handed to the reading thread
            put((False, exc))

    threading.Thread(target=make, daemon=True).start()
    try:
        while True:
            more, item = made.get()
            if not more:
                if item is not None:
                    raise item
                return
            yield item
    finally:
        stop.set()


class NpyReader(_Reader):
    """A ``.npy`` array ``(n, k)`` or ``(n,) + shape`` (``(n, 3, 3)`` for matrices), read in chunks."""

    def __init__(self, path: str, rep: Any) -> None:
        super().__init__(path)
        fmt = np.lib.format
        try:
            version = fmt.read_magic(self.file)
            read = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
            shape, fortran, dtype = read(self.file)
        except ValueError as exc:
            raise InputError(f"{path}: not a .npy file ({exc})") from None
        tail = shape[1:]
        if fortran or dtype.kind not in "fiu" or not shape or int(np.prod(tail)) != rep.width or not tail:
            raise InputError(
                f"{path}: expected a C-ordered real array of shape (n, {rep.width}) for {rep.name}, "
                f"got {'Fortran-ordered ' if fortran else ''}{dtype} {shape}"
            )
        self.n, self.k, self.dtype = shape[0], rep.width, dtype

    def __iter__(self) -> Iterator[Chunk]:
        cols, item = self.k, self.dtype.itemsize
        start = 0
        native = self.dtype == np.float64  # read straight into the chunk's array
        while start < self.n:
            m = min(CHUNK_ROWS, self.n - start)
            data = np.empty((m, cols), dtype=self.dtype)
            view, got = memoryview(data).cast("B"), 0
            while got < len(view) and (n := self.file.readinto(view[got:])):  # a pipe gives what has arrived
                got += n
            view.release()
            if got != m * cols * item:
                raise InputError(f"{self.path}: the file ends after {start + got // (cols * item)} of its {self.n} rows")
            yield Chunk(data if native else data.astype(np.float64), None, start)
            start += m


class ParquetReader(_Reader):
    """A Parquet file, by record batches; the other columns keep their types.

    Read in bounded memory whatever the file's length or its row groups' size: pyarrow
    by default fetches a whole row group's column chunks at once (``pre_buffer``) and
    keeps what it fetched until the file is closed, so its memory grows with the file
    (apache/arrow#39808); with ``pre_buffer`` off and a read buffer of
    :data:`PARQUET_BUFFER` bytes it decodes page by page. Standard input, which Parquet
    cannot be read from without seeking, and other files that are not regular (a FIFO)
    are spooled to a temporary file first.
    """

    unit = "rows"

    def __init__(self, path: str, rep: Any, names: list[str] | None) -> None:
        need_arrow("Parquet")
        import pyarrow as pa
        import pyarrow.parquet as pq

        super().__init__(path)
        if self.stat is None or not stat.S_ISREG(self.stat.st_mode):
            import shutil
            import tempfile

            spool = tempfile.TemporaryFile()
            shutil.copyfileobj(self.file, spool, BLOCK_BYTES)
            spool.seek(0)
            self.file = spool
        try:
            self.pf = pq.ParquetFile(self.file, pre_buffer=False, buffer_size=PARQUET_BUFFER)
        except pa.ArrowException as exc:
            raise InputError(f"{path}: not a Parquet file ({exc})") from None
        schema = self.pf.schema_arrow
        header = list(schema.names)
        self.cols = _pick(header, rep, names)
        self.names = [header[i] for i in self.cols]
        self.rest_idx = [i for i in range(len(header)) if i not in self.cols]
        self.rest_names = [header[i] for i in self.rest_idx]
        self.rest_types = [schema.field(i).type for i in self.rest_idx]
        self.total, self._done = self.pf.metadata.num_rows, 0

    def done(self) -> int:
        return self._done

    def close(self) -> None:
        self.pf.close()
        super().close()

    def __iter__(self) -> Iterator[Chunk]:
        import pyarrow as pa

        start = 0
        for batch in self.pf.iter_batches(batch_size=CHUNK_ROWS):
            m = batch.num_rows
            # rows, as the compiled loops read them (column-major chunks were 9% more
            # CPU time for matrices to quaternions: the loops that read rows in place
            # spare the copy only for Euler angles, which it barely changed)
            values = np.empty((m, len(self.cols)))
            bad: dict[int, str] = {}
            for j, (i, name) in enumerate(zip(self.cols, self.names)):
                col = batch.column(i)
                try:
                    as_float = col if col.type == pa.float64() else col.cast(pa.float64())
                    values[:, j] = floats(as_float)
                except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
                    values[:, j] = _floats(col.to_pylist(), name, bad)
                if col.null_count:
                    for r in np.flatnonzero(~valid(col)).tolist():
                        bad.setdefault(r, f"column {name}: a missing value")
            yield Chunk(values, batch.select(self.rest_idx), start, bad)
            start += m
            self._done = start


def is_dataset(path: str | None) -> bool:
    """Whether ``--input`` names a dataset (a directory or a glob) rather than one file."""
    if not path or path == "-" or os.path.isfile(path):  # a file named "poses[1].csv" is one file
        return False
    import glob

    return os.path.isdir(path) or glob.has_magic(path)


def open_reader(path: str, fmt: str, rep: Any, names: list[str] | None, engine: str) -> _Reader:
    """A reader of ``rep``'s columns (``names`` if given) from ``path`` (``-``: stdin)."""
    if fmt == "npy":
        return NpyReader(path, rep)
    if fmt == "parquet":
        return ParquetReader(path, rep, names)
    if engine == "arrow" or (engine == "auto" and have_arrow()):
        need_arrow("--csv-engine arrow")
        return ArrowCsvReader(path, rep, names)
    return PythonCsvReader(path, rep, names)
