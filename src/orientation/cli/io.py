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
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import IO, Any

import numpy as np

from .errors import InputError

__all__ = ["Chunk", "have_arrow", "need_arrow", "file_format", "open_reader"]

CHUNK_ROWS = 1 << 17
"""Rows per chunk for the Python CSV engine, ``.npy`` and Parquet."""
BLOCK_BYTES = 1 << 21
"""Bytes per block for the pyarrow CSV engine (about 26 000 rows of quaternions)."""


@dataclass
class Chunk:
    """One block of rows: ``values (m, k)``, the other columns, and unparsed numbers."""

    values: np.ndarray
    rest: Any
    start: int
    bad: dict[int, str] = field(default_factory=dict)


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


class _Reader:
    """Common parts: the byte source, its size, and how far reading has got."""

    unit = "B"

    def __init__(self, path: str, binary: bool = True) -> None:
        self.path = path
        if path == "-":
            self.file: IO[Any] = sys.stdin.buffer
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
        self.texts: list[str] = []
        self.invalid: list[tuple[int | None, str]] = []
        """Rows with the wrong number of fields: (line number if known, message); all skipped."""

    def done(self) -> int:
        try:
            return self.file.tell()
        except (OSError, ValueError):  # a pipe, or already closed (pyarrow raises OSError too)
            return 0

    def where(self, row: int) -> str:
        return f"row {row + 1}"

    def close(self) -> None:
        if self.file is not sys.stdin.buffer:
            self.file.close()


class _CsvReader(_Reader):
    def _header(self) -> list[str]:
        line = self.file.readline()
        if not line.strip():
            raise InputError(f"{self.path}: empty file, expected a header line naming the columns")
        header = next(csv.reader([line.decode("utf-8-sig")]))
        if len(set(header)) != len(header):
            raise InputError(f"{self.path}: the header names a column twice: {','.join(header)}")
        return header

    def where(self, row: int) -> str:
        return f"row {row + 1} (line {row + 2})"

    def line_of(self, entry: tuple[int | None, str], text: str = "") -> int | None:
        """The line number of an invalid row, searching the file for its text if need be."""
        if entry[0] is not None or self.path == "-" or not text:
            return entry[0]
        target = text.encode()
        with open(self.path, "rb") as f:
            for number, line in enumerate(f, 1):
                if line.rstrip(b"\r\n") == target:
                    return number
        return None


class ArrowCsvReader(_CsvReader):
    """CSV through ``pyarrow.csv``'s streaming reader.

    The representation's columns are parsed as float64 by pyarrow's own threads and the
    others are read as text. A value that does not parse stops pyarrow's reader; a file
    is then read again with every column as text, from the start (so the rows skipped
    for a wrong field count are counted once) but converting only from the failed block
    on, where the bad values are found one by one. A pipe is read as text throughout.
    """

    def __init__(self, path: str, rep: Any, names: list[str] | None) -> None:
        super().__init__(path)
        self.header = self._header()
        self.cols = _pick(self.header, rep, names)
        self.names = [self.header[i] for i in self.cols]
        self.rest_idx = [i for i in range(len(self.header)) if i not in self.cols]
        self.rest_names = [self.header[i] for i in self.rest_idx]
        import pyarrow as pa

        self.rest_types = [pa.string()] * len(self.rest_idx)
        self.fast = path != "-"
        if self.fast:
            self._native()
        try:
            self.reader = self._open(self.fast)
        except pa.ArrowInvalid:
            self._restart()

    def _native(self) -> None:
        """Read the file natively past its header, so pyarrow's threads never wait for the GIL."""
        import pyarrow as pa

        offset = self.file.tell()
        self.file.close()
        self.file = pa.OSFile(self.path, "rb")
        self.file.seek(offset)

    def _open(self, fast: bool) -> Any:
        import pyarrow as pa
        import pyarrow.csv as pcsv

        def invalid_row(row: Any) -> str:
            message = f"{row.actual_columns} fields where the header has {row.expected_columns}: {row.text!r}"
            self.invalid.append((row.number, message))
            self.texts.append(row.text)
            return "skip"

        types = {h: pa.string() for h in self.header}
        if fast:
            types.update({n: pa.float64() for n in self.names})
        try:
            return pcsv.open_csv(
                self.file,
                read_options=pcsv.ReadOptions(column_names=self.header, block_size=BLOCK_BYTES),
                parse_options=pcsv.ParseOptions(invalid_row_handler=invalid_row),
                convert_options=pcsv.ConvertOptions(column_types=types, null_values=[""]),
            )
        except pa.ArrowInvalid as exc:
            if "Empty CSV file" in str(exc):
                return iter(())  # a header and no rows: nothing to read, a header to write
            if fast:
                raise
            raise InputError(f"{self.path}: {' '.join(str(exc).split())}") from None

    def _restart(self) -> None:
        self.file.close()
        self.file = open(self.path, "rb")
        self.file.readline()
        self._native()
        self.invalid.clear()
        self.texts.clear()
        self.fast = False
        self.reader = self._open(False)

    def _chunk(self, batch: Any, start: int) -> Chunk:
        import pyarrow as pa
        import pyarrow.compute as pc

        values = np.empty((batch.num_rows, len(self.cols)))
        bad: dict[int, str] = {}
        for j, (i, name) in enumerate(zip(self.cols, self.names)):
            col = batch.column(i)
            if self.fast:
                values[:, j] = col.to_numpy(zero_copy_only=False)
                if col.null_count:
                    for r in np.flatnonzero(col.is_null().to_numpy(zero_copy_only=False)).tolist():
                        bad.setdefault(r, f"column {name}: an empty field is not a number")
                continue
            try:
                values[:, j] = pc.cast(col, pa.float64()).to_numpy()
            except pa.ArrowInvalid:
                values[:, j] = _floats(col.to_pylist(), name, bad)
        return Chunk(values, batch.select(self.rest_idx), start, bad)

    def __iter__(self) -> Iterator[Chunk]:
        import pyarrow as pa

        start = 0
        try:
            for batch in self.reader:
                yield self._chunk(batch, start)
                start += batch.num_rows
            return
        except pa.ArrowInvalid as exc:
            if not self.fast:
                raise InputError(f"{self.path}: {' '.join(str(exc).split())}") from None
        self._restart()
        skip = start
        for batch in self.reader:
            if skip >= batch.num_rows:
                skip -= batch.num_rows
                continue
            batch, skip = batch.slice(skip), 0
            yield self._chunk(batch, start)
            start += batch.num_rows


class PythonCsvReader(_CsvReader):
    """CSV through the standard ``csv`` module, for machines without pyarrow."""

    def __init__(self, path: str, rep: Any, names: list[str] | None) -> None:
        super().__init__(path)
        header = self._header()
        self.width = len(header)
        self.cols = _pick(header, rep, names)
        self.names = [header[i] for i in self.cols]
        self.rest_idx = [i for i in range(len(header)) if i not in self.cols]
        self.rest_names = [header[i] for i in self.rest_idx]
        self.text = io.TextIOWrapper(self.file, encoding="utf-8", newline="")
        self.rows = csv.reader(self.text)

    def __iter__(self) -> Iterator[Chunk]:
        start = 0
        while True:
            rows = []
            for row in self.rows:
                if len(row) == self.width:
                    rows.append(row)
                elif row:
                    self.invalid.append((self.rows.line_num + 1, f"{len(row)} fields where the header has {self.width}"))
                if len(rows) == CHUNK_ROWS:
                    break
            if not rows:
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
            yield Chunk(values, rest, start, bad)
            start += len(rows)

    def close(self) -> None:
        self.text.detach()
        super().close()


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
        while start < self.n:
            m = min(CHUNK_ROWS, self.n - start)
            data = self.file.read(m * cols * item)
            if len(data) != m * cols * item:
                got = start + len(data) // (cols * item)
                raise InputError(f"{self.path}: the file ends after {got} of its {self.n} rows")
            values = np.frombuffer(data, dtype=self.dtype).reshape(m, cols).astype(np.float64)
            yield Chunk(values, None, start)
            start += m


class ParquetReader(_Reader):
    """A Parquet file, by record batches; the other columns keep their types."""

    unit = "rows"

    def __init__(self, path: str, rep: Any, names: list[str] | None) -> None:
        need_arrow("Parquet")
        import pyarrow as pa
        import pyarrow.parquet as pq

        super().__init__(path)
        source = pa.BufferReader(self.file.read()) if path == "-" else self.file
        try:
            self.pf = pq.ParquetFile(source)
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

    def __iter__(self) -> Iterator[Chunk]:
        import pyarrow as pa
        import pyarrow.compute as pc

        start = 0
        for batch in self.pf.iter_batches(batch_size=CHUNK_ROWS):
            m = batch.num_rows
            values = np.empty((m, len(self.cols)))
            bad: dict[int, str] = {}
            for j, (i, name) in enumerate(zip(self.cols, self.names)):
                col = batch.column(i)
                try:
                    values[:, j] = pc.cast(col, pa.float64()).to_numpy(zero_copy_only=False)
                except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
                    values[:, j] = _floats(col.to_pylist(), name, bad)
                for r in np.flatnonzero(col.is_null().to_numpy(zero_copy_only=False)):
                    bad.setdefault(int(r), f"column {name}: a missing value")
            yield Chunk(values, batch.select(self.rest_idx), start, bad)
            start += m
            self._done = start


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
