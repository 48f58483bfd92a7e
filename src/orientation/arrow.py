"""Orientations in Apache Arrow memory: zero-copy views between pyarrow arrays and the kernels.

``pip install 'orientation[arrow]'``. Arrow holds orientations in four layouts, and
:func:`values` reads each as the ``(n, k)`` rows the functional layer takes:

============================  =============================================  =========
layout                        example                                        input
============================  =============================================  =========
``FixedSizeList<double, k>``  ``pa.list_(pa.float64(), 4)``                  zero-copy
fixed-shape tensor extension  ``pa.fixed_shape_tensor(pa.float64(), (4,))``  zero-copy
struct of ``k`` float fields  ``struct<qw, qx, qy, qz>``                     one copy
``k`` float columns           ``[table["qw"], ..., table["qz"]]``            one copy
============================  =============================================  =========

A list or tensor array is one buffer of ``n * k`` doubles, which is the kernels' row
layout already, so reading it is a view (float32 as well, which the functional layer
widens); a struct's fields and separate columns are ``k`` buffers, gathered into rows by
one copy. Results go back the same ways: :func:`array` wraps the functional layer's
``(n, k)`` output as a list or tensor array without copying, or as a struct (one
transposed copy, since each field needs its own buffer).

:func:`convert` makes neither copy: it converts blocks of :data:`BLOCK` rows that stay in
the cache, gathering a struct's fields into a small scratch block and writing each
result block into the output's rows or straight into each output field's own buffer.
Neither the unit quaternions in between nor a transposed copy is ever full size: a
full-size array is read once (the input) and written once (the output), and the result
has the bits of the functional layer called on all the rows at once.

:func:`convert` converts between any two representations of the command line's
registry (``"quat"``, ``"quat:xyzw"``, ``"matrix"``, ``"rotvec"``, ``"euler:ZYX"``, a
convention such as ``"ros"`` or ``"unity"``, see ``orientation --help``) through unit
quaternions, chunk by chunk for a ``ChunkedArray``. Nulls are never guessed at:
``nulls="refuse"`` (default) raises a ValueError naming the first row with a null
(counted across chunks), ``nulls="propagate"`` makes every row with a null in any
component null in the output. Bad numbers (NaN, a zero quaternion, a reflection) are a
ValueError naming the row, as everywhere in the library.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Sequence
from typing import Any, Literal

import numpy as np

try:
    import pyarrow as pa
except ImportError as exc:  # an optional stack: say which extra brings it
    raise ImportError("orientation.arrow needs pyarrow: pip install 'orientation[arrow]'") from exc

from . import _frames
from ._arrow_numpy import float_view, valid
from ._validate import OrientationWarning, warn
from .cli.errors import InputError
from .cli.representations import Representation, lookup

__all__ = ["values", "array", "convert", "convert_rows", "convert_table", "representation", "BadRowError"]

Nulls = Literal["refuse", "propagate"]
Layout = Literal["list", "tensor", "struct", "columns"]


class BadRowError(ValueError):
    """A row that is no rotation: ``row`` its index, ``reason`` why (the message says both)."""

    def __init__(self, row: int, reason: str) -> None:
        super().__init__(row, reason)  # as args, so that pickling and copies rebuild it
        self.row, self.reason = row, reason

    def __str__(self) -> str:
        return f"row {self.row}: {self.reason}"


def representation(name: Any) -> Any:
    """The representation called ``name`` (as ``--from`` / ``--to`` of the command line);
    a Representation passes through. ValueError naming the known ones otherwise."""
    if isinstance(name, Representation):
        return name
    try:
        return lookup(str(name))
    except InputError as exc:
        raise ValueError(str(exc)) from None


def _valid(a: pa.Array) -> np.ndarray | None:
    """Row validity of ``a`` as bools, or None when it has no null."""
    return None if a.null_count == 0 else valid(a)


def _and(a: np.ndarray | None, b: np.ndarray | None) -> np.ndarray | None:
    if a is None:
        return b
    return a if b is None else a & b


def _layout(data: Any) -> Layout:
    if isinstance(data, (list, tuple)):
        return "columns"
    t = data.type
    if isinstance(t, pa.FixedShapeTensorType):
        return "tensor"
    if pa.types.is_fixed_size_list(t):
        return "list"
    if pa.types.is_struct(t):
        return "struct"
    raise TypeError(
        f"expected a FixedSizeList<float, k>, a fixed-shape tensor, a struct of float fields or a list of "
        f"float columns, got {t}"
    )


def _read(data: Any, nulls: Nulls, offset: int) -> tuple[np.ndarray | list[np.ndarray], np.ndarray | None]:
    """The numbers of one array as Arrow holds them, without copying: the rows ``(n, k)``
    of a list or tensor array, or the ``k`` columns ``(n,)`` of a struct or of separate
    columns; and the rows' validity (see :func:`values`)."""
    if nulls not in ("refuse", "propagate"):
        raise ValueError(f"expected nulls='refuse' or 'propagate', got {nulls!r}")
    layout = _layout(data)
    if isinstance(data, pa.ChunkedArray):
        raise TypeError("expected one array; a ChunkedArray goes chunk by chunk through convert()")
    if layout == "tensor":
        data = data.storage
    parts: np.ndarray | list[np.ndarray]
    if layout in ("list", "tensor"):
        k = data.type.list_size
        child = data.values.slice(data.offset * k, len(data) * k)
        parts = float_view(child).reshape(len(data), k)
        valid = _valid(data)
        if child.null_count:
            valid = _and(valid, _valid(child).reshape(len(data), k).all(axis=1))
        names = [f"component {j}" for j in range(k)] if layout == "list" else [f"element {j}" for j in range(k)]
    else:
        if layout == "struct":
            fields = [data.field(j) for j in range(data.type.num_fields)]
            names = [data.type.field(j).name for j in range(data.type.num_fields)]
            valid = _valid(data)
        else:
            fields = [c.combine_chunks() if isinstance(c, pa.ChunkedArray) else c for c in data]
            names = [f"column {j}" for j in range(len(fields))]
            valid = None
            if len({len(f) for f in fields}) > 1:
                raise ValueError(f"expected columns of one length, got lengths {[len(f) for f in fields]}")
        parts = [float_view(f) for f in fields]
        for f in fields:
            valid = _and(valid, _valid(f))
    if valid is not None and nulls == "refuse":
        i = int(np.flatnonzero(~valid)[0])
        raise ValueError(
            f"row {offset + i} has a null ({_null_where(data, layout, i, names)}); "
            "pass nulls='propagate' to give such rows a null result"
        )
    return parts, valid


def _length(parts: np.ndarray | list[np.ndarray]) -> int:
    return len(parts[0]) if isinstance(parts, list) and parts else len(parts)


def _gather(columns: list[np.ndarray], start: int, stop: int, out: np.ndarray | None = None) -> np.ndarray:
    """Rows ``start:stop`` of ``k`` columns as ``(stop - start, k)`` rows (into ``out`` if given)."""
    if out is None:
        dtype = np.float32 if all(c.dtype == np.float32 for c in columns) else np.float64
        out = np.empty((stop - start, len(columns)), dtype)
    for j, c in enumerate(columns):
        out[:, j] = c[start:stop]
    return out


def values(data: Any, *, nulls: Nulls = "refuse", offset: int = 0) -> tuple[np.ndarray, np.ndarray | None]:
    """Rows ``(n, k)`` of one Arrow array (or a list of ``k`` float columns) and their validity.

    Parameters
    ----------
    data : pyarrow.Array or sequence of pyarrow.Array
        A ``FixedSizeList<float64|float32, k>`` or fixed-shape tensor array (a view is
        returned, no copy), a struct array of ``k`` float fields, or ``k`` float arrays of
        one length (one copy into rows).
    nulls : {"refuse", "propagate"}
        ``"refuse"``: ValueError at the first row with a null (``offset`` added to its
        index, for chunks). ``"propagate"``: the mask of rows without one is returned.
    offset : int
        Index of the first row, in messages.

    Returns
    -------
    rows : ndarray, shape (n, k)
        Values of null rows are whatever Arrow holds there.
    valid : ndarray of bool, shape (n,), or None
        None when every row is valid.
    """
    parts, valid = _read(data, nulls, offset)
    # a tensor of shape (3, 3) stays flat, (n, 9): the representations take matrices row by row
    return (_gather(parts, 0, _length(parts)) if isinstance(parts, list) else parts), valid


def _null_where(data: Any, layout: Layout, i: int, names: list[str]) -> str:
    if layout in ("list", "tensor", "struct") and not data[i].is_valid:
        return "the whole row"
    if layout in ("list", "tensor"):
        k = data.type.list_size
        child = data.values.slice((data.offset + i) * k, k)
    else:
        child = pa.array([(data.field(j) if layout == "struct" else data[j])[i].as_py() for j in range(len(names))])
    j = int(np.flatnonzero(~valid(child))[0])
    return names[j]


def array(
    rows: np.ndarray,
    layout: Layout = "list",
    *,
    names: Sequence[str] | None = None,
    valid: np.ndarray | None = None,
    shape: tuple[int, ...] | None = None,
) -> Any:
    """Rows ``(n, k)`` as an Arrow array; without copying for ``"list"`` and ``"tensor"``.

    Parameters
    ----------
    rows : ndarray, shape (n, k)
        float64 or float32. A C-contiguous array is wrapped as it is.
    layout : {"list", "tensor", "struct", "columns"}
        ``FixedSizeList<double, k>``, a fixed-shape tensor of ``shape`` (default
        ``(k,)``), a struct with fields ``names``, or a list of ``k`` arrays.
    valid : ndarray of bool, shape (n,), optional
        Rows marked False are null (on the row for list, tensor and struct; in every
        column for columns).
    """
    rows = np.asarray(rows)
    if rows.ndim != 2 or rows.dtype.type not in (np.float64, np.float32):
        raise ValueError(f"expected float rows of shape (n, k), got {rows.dtype} of shape {rows.shape}")
    k = rows.shape[1]
    if layout in ("list", "tensor"):
        mask = None if valid is None or valid.all() else pa.array(~valid)
        flat = pa.array(np.ascontiguousarray(rows).reshape(-1))
        out = pa.FixedSizeListArray.from_arrays(flat, k, mask=mask)
        if layout == "list":
            return out
        tensor = pa.fixed_shape_tensor(flat.type, list(shape or (k,)))
        return pa.ExtensionArray.from_storage(tensor, out)
    if layout in ("struct", "columns"):
        return _wrap_columns(np.ascontiguousarray(rows.T), layout, names, valid)
    raise ValueError(f"expected layout 'list', 'tensor', 'struct' or 'columns', got {layout!r}")


def _wrap_columns(columns: np.ndarray, layout: Layout, names: Sequence[str] | None, valid: np.ndarray | None) -> Any:
    """Columns ``(k, n)`` (C order, so each is one buffer) as a struct or ``k`` arrays, without copying."""
    k = len(columns)
    if layout == "columns":
        return [pa.array(c, mask=None if valid is None or valid.all() else ~valid) for c in columns]
    names = list(names) if names is not None else [f"f{j}" for j in range(k)]
    if len(names) != k:
        raise ValueError(f"expected {k} field names, got {len(names)}: {names}")
    mask = None if valid is None or valid.all() else pa.array(~valid)
    return pa.StructArray.from_arrays([pa.array(c) for c in columns], names=names, mask=mask)


# Rows a block of the blocked conversion: its input, quaternions and output (at most
# 4 + 4 + 9 doubles a row) stay in the cache between the steps, so that a full-size
# array is read (the input) and written (the output) once each. See _convert_parts.
BLOCK = 1 << 14


def _convert_parts(
    pieces: Sequence[tuple[np.ndarray | list[np.ndarray], np.ndarray | None]],
    source: Any,
    target: Any,
    degrees: bool | None,
    *,
    columns: bool,
    offset: int = 0,
    dtype: Any = None,
) -> np.ndarray:
    """:func:`convert_rows` of consecutive chunks, ``pieces`` of :func:`_read`, block by block.

    Each block of :data:`BLOCK` rows is gathered (from a struct's columns) into a scratch
    block, its null rows replaced by the identity, converted, and its result written into
    the output: rows ``(n, k)``, or with ``columns`` the columns ``(k, n)`` that a struct's
    fields are, so that no full-size transposed copy is made on either side. Every kernel
    works row by row, so the result has the bits of one call on all the rows; the gimbal-lock
    warnings of the blocks are one warning counting them all.
    """
    n = sum(_length(p) for p, _ in pieces)
    identity = None
    out = None
    start = 0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", OrientationWarning)
        for parts, valid in pieces:
            m = _length(parts)
            scratch = None
            for s in range(0, m or 1, BLOCK):
                e = min(s + BLOCK, m)
                if isinstance(parts, list):
                    scratch = _gather(parts, s, e, None if scratch is None else scratch[: e - s])
                    block = scratch
                else:
                    block = parts[s:e]
                if valid is not None and not valid[s:e].all():
                    if identity is None:
                        identity = source.from_quat(np.array([1.0, 0.0, 0.0, 0.0]), source.degrees(degrees))
                    block = block if block is scratch else block.copy()
                    block[~valid[s:e]] = identity
                got = convert_rows(block, source, target, degrees=degrees, offset=offset + start + s).reshape(e - s, -1)
                if out is None:
                    width = got.shape[1]
                    out = np.empty((width, n) if columns else (n, width), dtype or got.dtype)
                if columns:
                    for j in range(out.shape[0]):
                        out[j, start + s : start + e] = got[:, j]
                else:
                    out[start + s : start + e] = got
            start += m
    _rewarn(caught, n)
    if out is None:
        out = np.empty((target.width, 0) if columns else (0, target.width), dtype or np.float64)
    return out


_LOCKED = re.compile(r"^Gimbal lock detected: (\d+) of \d+ rotations")


def _rewarn(caught: list[warnings.WarningMessage], n: int) -> None:
    """The warnings of the blocks again, once each; the gimbal-lock one counting all ``n`` rows."""
    locked = sum(int(m.group(1)) for w in caught if (m := _LOCKED.match(str(w.message))))
    seen: dict[str, type[Warning]] = {}
    for w in caught:
        text = _LOCKED.sub(f"Gimbal lock detected: {locked} of {n} rotations", str(w.message))
        seen.setdefault(text, w.category)
    for text, category in seen.items():
        warn(text, category)  # type: ignore[arg-type]


def _first_bad(rows: np.ndarray, fn: Any) -> tuple[int, str]:
    """Index of the first row on which ``fn`` raises ValueError, found by bisection, and why."""
    lo, hi = 0, len(rows)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        try:
            fn(rows[lo:mid])
            lo = mid
        except ValueError:
            hi = mid
    try:
        fn(rows[lo])
    except ValueError as exc:
        return lo, str(exc)
    return lo, f"is no rotation: got {rows[lo].tolist()}"


def convert_rows(
    rows: np.ndarray, source: Any, target: Any, *, degrees: bool | None = None, offset: int = 0
) -> np.ndarray:
    """Rows ``(n, k)`` of ``source`` as rows of ``target``, through unit quaternions.

    ``degrees`` is the command line's ``--degrees`` (True) / ``--radians`` (False) for
    representations holding angles (None: each one's own unit). A row that is no
    rotation is a :class:`BadRowError` naming it (``offset`` added, for chunks).
    """
    source, target = representation(source), representation(target)
    if rows.ndim != 2 or rows.shape[1] != source.width:
        raise ValueError(
            f"expected rows of {source.width} numbers for {source.name} ({', '.join(source.columns)}), "
            f"got shape {rows.shape}"
        )
    deg = source.degrees(degrees)

    def to_quat(v: np.ndarray) -> np.ndarray:
        return source.to_quat(v, deg)

    try:
        q = to_quat(rows)  # NaN, infinity, a zero quaternion, a reflection: a ValueError
    except ValueError:
        i, why = _first_bad(rows, to_quat)
        raise BadRowError(offset + i, f"{source.name}: {why}") from None
    return target.from_quat(_frames.between(q, source, target), target.degrees(degrees))


def _convert_one(data: Any, source: Any, target: Any, degrees: bool | None, nulls: Nulls, layout: Layout | None, offset: int) -> Any:
    parts, valid = _read(data, nulls, offset)
    layout = layout or _layout(data)
    columns = layout in ("struct", "columns")
    out = _convert_parts([(parts, valid)], source, target, degrees, columns=columns, offset=offset)
    if columns:
        return _wrap_columns(out, layout, target.columns, valid)
    shape = target.shape if layout == "tensor" and target.shape else None
    return array(out, layout, names=target.columns, valid=valid, shape=shape)


def convert(
    data: Any,
    from_: Any = "quat",
    to: Any = "euler:ZYX",
    *,
    degrees: bool | None = None,
    nulls: Nulls = "refuse",
    layout: Layout | None = None,
) -> Any:
    """Orientations of one representation as another, in Arrow memory.

    Parameters
    ----------
    data : pyarrow.Array, pyarrow.ChunkedArray or sequence of pyarrow.Array
        In any layout of :func:`values`, ``k`` numbers of ``from_`` a row.
    from_, to : str
        Representation names (``"quat"``, ``"euler:ZYX"``, ``"ros"``, ...).
    degrees : bool, optional
        For angles: True degrees, False radians, None each representation's own unit.
    nulls : {"refuse", "propagate"}
        See :func:`values`.
    layout : {"list", "tensor", "struct", "columns"}, optional
        Of the result; default that of ``data``. A struct's fields are named by
        ``to``'s columns (``ZYX_1``, ...; ``ros_roll``, ...).

    Returns
    -------
    pyarrow.Array, pyarrow.ChunkedArray (one chunk per chunk) or list of arrays
    """
    source, target = representation(from_), representation(to)
    if isinstance(data, pa.ChunkedArray):
        chunks, start = [], 0
        for chunk in data.chunks:
            chunks.append(_convert_one(chunk, source, target, degrees, nulls, layout, start))
            start += len(chunk)
        if (layout or _layout(data)) == "columns":
            return [pa.chunked_array([c[j] for c in chunks]) for j in range(target.width)]
        if not chunks:
            probe = _convert_one(data.combine_chunks(), source, target, degrees, nulls, layout, 0)
            return pa.chunked_array([], type=probe.type)
        return pa.chunked_array(chunks)
    if isinstance(data, (list, tuple)) and any(isinstance(c, pa.ChunkedArray) for c in data):
        table = pa.table({str(j): c for j, c in enumerate(data)})
        out = convert_table(table, [str(j) for j in range(len(data))], source, target, degrees=degrees, nulls=nulls, keep=False)
        return [out.column(j) for j in range(out.num_columns)]
    return _convert_one(data, source, target, degrees, nulls, layout, 0)


def convert_table(
    table: pa.Table,
    columns: Sequence[str] | str | None,
    from_: Any = "quat",
    to: Any = "euler:ZYX",
    *,
    degrees: bool | None = None,
    nulls: Nulls = "refuse",
    out_columns: Sequence[str] | None = None,
    keep: bool = True,
) -> pa.Table:
    """A table with ``to``'s columns computed from ``columns`` (``from_``), batch by batch.

    ``columns`` names ``k`` float columns (default ``from_``'s own names, such as
    ``qw, qx, qy, qz``) or one list, tensor or struct column. The new columns are named
    ``out_columns`` (default ``to``'s names) and follow the table's columns (``keep``)
    or stand alone.
    """
    source, target = representation(from_), representation(to)
    names = [columns] if isinstance(columns, str) else list(columns or source.columns)
    outs = list(out_columns or target.columns)
    if len(outs) != target.width:
        raise ValueError(f"expected {target.width} output column names for {target.name}, got {outs}")
    missing = [c for c in names if c not in table.column_names]
    if missing:
        raise ValueError(f"expected columns {names} in the table, missing {missing}; it has {table.column_names}")
    if keep and set(outs) & set(table.column_names):
        raise ValueError(f"output columns {sorted(set(outs) & set(table.column_names))} are already in the table")
    batches, start = [], 0
    for batch in table.select(names).to_batches():
        data = batch.column(0) if len(names) == 1 else [batch.column(j) for j in range(len(names))]
        got = _convert_one(data, source, target, degrees, nulls, "columns", start)
        batches.append(pa.record_batch(got, names=outs))
        start += batch.num_rows
    if batches:
        result = pa.Table.from_batches(batches)
    else:
        empty = {c: pa.array([], pa.float64()) for c in outs}
        result = pa.table(empty)
    if not keep:
        return result
    for name in outs:
        table = table.append_column(name, result.column(name))
    return table
