"""Orientations in Polars: the ``orientation`` expression namespace.

``pip install 'orientation[polars]'``; importing this module registers the namespace
(Polars' ``register_expr_namespace``), after which every expression has it::

    import polars as pl
    import orientation.polars  # noqa: F401  (registers pl.Expr.orientation)

    df.with_columns(euler=pl.col("q").orientation.to_euler("ZYX"))          # q: Array(Float64, 4)
    df.select(pl.struct("qw", "qx", "qy", "qz").orientation.convert(to="ros"))
    df.select(orientation.polars.convert(["qw", "qx", "qy", "qz"], to="matrix", output="array"))

The input is an ``Array(Float, k)`` or ``List(Float)`` column (``k`` numbers of ``from_`` a
row) or a struct of ``k`` float fields (several columns: ``pl.struct(...)``). The output is a
struct whose fields are ``to``'s column names (``ZYX_1, ZYX_2, ZYX_3``; ``ros_roll, ...``;
``.struct.unnest()`` makes them columns) or, with ``output="array"``, an
``Array(Float64, k)``. Representation names are the command line's (``"quat"``,
``"quat:xyzw"``, ``"matrix"``, ``"euler:ZYX"``, any convention of
:mod:`orientation.conventions` such as ``"ros"``).

Each batch goes to the compiled kernels through Arrow memory (:mod:`orientation.arrow`),
block by block (:func:`orientation.arrow.convert`): an ``Array`` column is read without a
copy and a struct's fields gathered a block at a time, and the result is written once,
into an ``Array``'s buffer or into each struct field's own, and wrapped without a copy. The
expressions are elementwise, so lazy and streaming queries (``collect(engine="streaming")``)
run them batch by batch. A null in a row gives a null row (``nulls="propagate"``, as Polars
does everywhere) unless ``nulls="refuse"``, which raises a ValueError naming the row
(counted within the batch Polars hands over).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal

import numpy as np

try:
    import polars as pl
except ImportError as exc:  # an optional stack: say which extra brings it
    raise ImportError("orientation.polars needs polars and pyarrow: pip install 'orientation[polars]'") from exc

from . import arrow as _arrow

__all__ = ["OrientationNamespace", "convert"]

Output = Literal["struct", "array"]


def _dtype(target: Any, output: Output) -> pl.DataType:
    if output == "struct":
        return pl.Struct({name: pl.Float64 for name in target.columns})
    if output == "array":
        return pl.Array(pl.Float64, target.width)
    raise ValueError(f"expected output='struct' or 'array', got {output!r}")


def _batch(series: pl.Series, source: Any, target: Any, degrees: bool | None, nulls: str, output: Output) -> pl.Series:
    dtype = series.dtype
    if isinstance(dtype, pl.List):
        # a List of k numbers a row is the Array layout; the cast checks every row's length
        series = series.cast(pl.Array(dtype.inner, source.width))
    elif not isinstance(dtype, (pl.Array, pl.Struct)):
        raise TypeError(f"expected an Array, List or Struct column of {source.width} floats ({source.name}), got {dtype}")
    # chunk by chunk (a single chunk's to_arrow is a view, several would be concatenated)
    pieces, start = [], 0
    for chunk in series.get_chunks():
        parts, valid = _arrow._read(chunk.to_arrow(), nulls, start)  # type: ignore[arg-type]
        width = len(parts) if isinstance(parts, list) else parts.shape[1]
        if width != source.width:
            raise ValueError(f"expected {source.width} numbers a row for {source.name}, got {width}")
        pieces.append((parts, valid))
        start += len(chunk)
    valid = _valid(pieces)
    columns = output == "struct"
    try:
        out = _arrow._convert_parts(pieces, source, target, degrees, columns=columns, dtype=np.float64)
    except _arrow.BadRowError as exc:  # Polars rebuilds a UDF's error from its message alone
        raise ValueError(str(exc)) from None
    if columns:
        result = _arrow._wrap_columns(out, "struct", target.columns, valid)
    else:
        result = _arrow.array(out, "list", valid=valid)
    return pl.Series(series.name, result)


def _valid(pieces: list[tuple[Any, np.ndarray | None]]) -> np.ndarray | None:
    """The validity of the chunks' rows together, None when no row is null."""
    if all(v is None for _, v in pieces):
        return None
    return np.concatenate([np.ones(_arrow._length(p), bool) if v is None else v for p, v in pieces])


def _expr(expr: pl.Expr, from_: Any, to: Any, degrees: bool | None, nulls: str, output: Output) -> pl.Expr:
    source, target = _arrow.representation(from_), _arrow.representation(to)
    if nulls not in ("refuse", "propagate"):
        raise ValueError(f"expected nulls='refuse' or 'propagate', got {nulls!r}")
    return expr.map_batches(
        lambda s: _batch(s, source, target, degrees, nulls, output),
        return_dtype=_dtype(target, output),
        is_elementwise=True,
    )


@pl.api.register_expr_namespace("orientation")
class OrientationNamespace:
    """``expr.orientation``: conversions of the orientations an expression holds."""

    def __init__(self, expr: pl.Expr) -> None:
        self._expr = expr

    def convert(
        self, to: Any, from_: Any = "quat", *, degrees: bool | None = None, nulls: str = "propagate", output: Output = "struct"
    ) -> pl.Expr:
        """Orientations of ``from_`` (default unit quaternions ``w, x, y, z``) as ``to``.

        Parameters
        ----------
        to, from_ : str
            Representation names: ``"quat"``, ``"quat:xyzw"``, ``"matrix"``, ``"rotvec"``,
            ``"euler:ZYX"``, a convention (``"ros"``, ``"unity"``, ...).
        degrees : bool, optional
            For angles: True degrees, False radians, None each one's own unit.
        nulls : {"propagate", "refuse"}
        output : {"struct", "array"}
        """
        return _expr(self._expr, from_, to, degrees, nulls, output)

    def to_euler(
        self, seq: str = "ZYX", from_: Any = "quat", *, degrees: bool = False, nulls: str = "propagate", output: Output = "struct"
    ) -> pl.Expr:
        """Euler angles of sequence ``seq`` (UPPER intrinsic, lower extrinsic), fields ``SEQ_1..3``."""
        return _expr(self._expr, from_, f"euler:{seq}", degrees, nulls, output)

    def to_quat(self, from_: Any, *, degrees: bool | None = None, nulls: str = "propagate", output: Output = "struct") -> pl.Expr:
        """Unit quaternions ``(w, x, y, z)``, fields ``qw, qx, qy, qz``."""
        return _expr(self._expr, from_, "quat", degrees, nulls, output)

    def to_matrix(self, from_: Any = "quat", *, degrees: bool | None = None, nulls: str = "propagate", output: Output = "array") -> pl.Expr:
        """Rotation matrices row by row, ``Array(Float64, 9)`` by default."""
        return _expr(self._expr, from_, "matrix", degrees, nulls, output)


def convert(
    columns: Sequence[str | pl.Expr] | str | pl.Expr,
    from_: Any = "quat",
    to: Any = "euler:ZYX",
    *,
    degrees: bool | None = None,
    nulls: str = "propagate",
    output: Output = "struct",
) -> pl.Expr:
    """The expression converting several float columns (or one Array/List/Struct column).

    ``convert(["qw", "qx", "qy", "qz"], to="ros")`` is
    ``pl.struct("qw", "qx", "qy", "qz").orientation.convert("ros")``.
    """
    if isinstance(columns, (str, pl.Expr)):
        expr = pl.col(columns) if isinstance(columns, str) else columns
    else:
        expr = pl.struct(list(columns))
    return _expr(expr, from_, to, degrees, nulls, output)
