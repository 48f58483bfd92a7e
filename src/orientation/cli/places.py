"""Where a row is in its file: the record's number and the line a text editor shows it on.

Messages name a row of a CSV file as ``row N (line L)``: ``N`` counts the records after
the header (blank lines are none; a record with the wrong number of fields is one),
``L`` is the line the record starts on, counted as editors count them (``\\n``,
``\\r\\n`` and a lone ``\\r`` each end a line, a quoted field's line breaks included).
Files without lines (``.npy``, Parquet) give ``row N`` only.

The ``csv`` engine numbers its rows as it reads them. The pyarrow engine parses blocks
of whole records and does not number them; a block keeps its bytes, its first line and
the number of its first record, and is read again with the ``csv`` module only when a
message needs one of its places.
"""

from __future__ import annotations

import csv
import io
from array import array
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Place", "Rows", "Lines", "BlockLines", "numbered", "record_end", "line_breaks", "undecodable"]


@dataclass(frozen=True)
class Place:
    """A row's record number (from 1) and first line; lines ``span`` where the record is not known."""

    row: int | None
    line: int | None = None
    span: tuple[int, int] | None = None

    def __str__(self) -> str:
        if self.row is None and self.span is not None:
            first, last = self.span
            return f"a row of lines {first}-{last}" if last > first else f"a row of line {first}"
        return f"row {self.row} (line {self.line})" if self.line else f"row {self.row}"

    def key(self) -> int:
        return self.row or 0


class Rows:
    """The places of a chunk of a file without lines: row numbers only."""

    def __init__(self, start: int) -> None:
        self.start = start

    def row(self, i: int) -> Place:
        return Place(self.start + i + 1)

    def skipped(self, j: int) -> Place:
        raise IndexError(j)  # only text has records with the wrong number of fields


class Lines:
    """The places of the rows of a chunk of text, and of the records it left out for their field count."""

    def __init__(self) -> None:
        self.rows, self.lines, self.left_out = array("q"), array("q"), []

    def add(self, row: int, line: int, kept: bool) -> None:
        if kept:
            self.rows.append(row)
            self.lines.append(line)
        else:
            self.left_out.append(Place(row, line))

    def row(self, i: int) -> Place:
        return Place(self.rows[i], self.lines[i])

    def skipped(self, j: int) -> Place:
        return self.left_out[j]


def numbered(rows: Any, line: int) -> Iterator[tuple[list[str], int]]:
    """The records of a ``csv.reader`` that are not blank, each with the line it starts on.

    ``line`` is the number of the reader's first line in the file; the reader's
    ``line_num`` counts the lines it has consumed, quoted line breaks included.
    """
    before = rows.line_num
    for record in rows:
        start, before = line + before, rows.line_num
        if record:
            yield record, start


class BlockLines:
    """The places in a block of whole records parsed by pyarrow, found again only when asked for.

    A block whose lines are as many as its records (no blank line, no quoted line
    break, nothing left out) needs no second reading. Where the ``csv`` module counts
    the block's records otherwise than pyarrow did, only the block's lines are given.
    """

    def __init__(
        self, text: bytes | bytearray, line: int, row: int, kept: int, left_out: int, width: int, breaks: int
    ) -> None:
        self.text, self.first_line, self.first_row, self.width = text, line, row, width
        self.kept, self.left_out = kept, left_out
        self.count = breaks + (1 if text[-1:] not in (b"\n", b"\r", b"") else 0)
        """Its lines, ``breaks`` the line breaks in ``text`` (:func:`line_breaks`), a last line unended too."""
        self._lines: Lines | None = None

    def _read(self) -> Lines | None:
        if self._lines is None:
            lines, row = Lines(), self.first_row
            reader = csv.reader(io.StringIO(self.text.decode("utf-8", "replace"), newline=""))
            for record, start in numbered(reader, self.first_line):
                lines.add(row, start, len(record) == self.width)
                row += 1
            self._lines = lines
        if (len(self._lines.rows), len(self._lines.left_out)) != (self.kept, self.left_out):
            return None
        return self._lines

    def _unknown(self) -> Place:
        return Place(None, span=(self.first_line, self.first_line + max(self.count - 1, 0)))

    def row(self, i: int) -> Place:
        if not self.left_out and self.count == self.kept:
            return Place(self.first_row + i, self.first_line + i)
        lines = self._read()
        return lines.row(i) if lines is not None else self._unknown()

    def skipped(self, j: int) -> Place:
        lines = self._read()
        return lines.skipped(j) if lines is not None else self._unknown()


def line_breaks(text: bytes | bytearray) -> int:
    """The line breaks in ``text``: ``\\n``, ``\\r\\n`` (once) and a lone ``\\r``."""
    a = np.frombuffer(text, dtype=np.uint8)
    n = int(np.count_nonzero(a == 10))
    if b"\r" in text:
        cr = a == 13
        n += int(np.count_nonzero(cr)) - int(np.count_nonzero(cr[:-1] & (a[1:] == 10)))
    return n


def undecodable(data: bytes | bytearray, line: int) -> str:
    """``line L (byte 0x..): `` at the first bytes of ``data`` that are not UTF-8, else ``""``.

    ``line`` is the number of the first line of ``data``.
    """
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        return f"line {line + line_breaks(data[: exc.start])} (byte {data[exc.start]:#04x}): "
    return ""


def record_end(data: bytes | bytearray) -> int:
    """Where the last whole record in ``data`` ends: after a line break outside quotes (0: none yet).

    The count of quotes before a line break tells whether it is inside a quoted field
    (a doubled quote counts twice). Where no line break qualifies in a long stretch (an
    unbalanced quote), the last one is taken, so that a malformed file cannot make a
    block grow without bound.
    """
    end = data.rfind(b"\n") + 1 or data.rfind(b"\r") + 1
    if b'"' not in data:
        return end
    last, quotes = end, data.count(b'"', 0, end)
    while end and quotes % 2:
        earlier = data.rfind(b"\n", 0, end - 1) + 1
        quotes -= data.count(b'"', earlier, end)
        end = earlier
    return end if end or len(data) < _LONGEST else last


_LONGEST = 1 << 26
"""Bytes after which a quoted field is taken to be unbalanced rather than long (64 MiB)."""
