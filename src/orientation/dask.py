"""Orientations in Dask: the compiled kernels over dask arrays and dataframes, chunk by chunk.

``pip install 'orientation[dask]'``. Nothing here schedules anything: each function builds
Dask's own graph (``map_blocks``, ``map_partitions``, ``delayed``) whose tasks run the same
kernels as one machine does, so a result is the single-machine result, bit for bit.

* :func:`convert_array`: a dask array ``(..., k)`` of one representation as ``(..., k')``
  of another. The last axis is never split: a chunked one is rechunked whole first
  (``rechunk=False`` refuses it instead).
* :func:`convert_dataframe`: ``k`` columns in, ``k'`` columns out, with the ``meta`` Dask
  needs (the input's columns and dtypes, then ``float64`` ones).
* :func:`resample`: key orientations of tracks (sorted by track, then time, in any number
  of partitions, a track crossing partition boundaries) interpolated on a regular time
  grid by :class:`~orientation.Slerp` or :class:`~orientation.RotationSpline`. Each
  partition borrows ``overlap`` key rows from its neighbours (from the nearest non-empty
  ones), so a piecewise slerp is exact across boundaries; a spline is global, and with
  its default overlap of 64 keys a key's influence has decayed below rounding (by about
  ``0.27`` a key) before the boundary, so the result agrees to a few eps.

Workers compile a kernel once per process, not per task (from their first task: a
worker does not interpret its first small batches as a short script does): the kernels are memoised in the
module, and loaded from the package's disk cache where one is writable (see
:mod:`orientation._kernels`); where none is, a worker compiles in memory, once.
:func:`kernel_counts` (run it with ``client.run``) tells how many kernels a process
compiled and how many it loaded from the cache.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

try:
    import dask
    import dask.array as da
    import dask.dataframe as dd
    import pandas as pd
except ImportError as exc:  # an optional stack: say which extra brings it
    raise ImportError("orientation.dask needs dask[dataframe] and distributed: pip install 'orientation[dask]'") from exc

from . import _kernels
from . import arrow as _arrow
from .functional import quat_canonical
from .interpolation import RotationSpline, Slerp
from .rotation import Rotation

__all__ = ["convert_array", "convert_dataframe", "resample", "kernel_counts"]


def _block(block: np.ndarray, source: str, target: str, degrees: bool | None) -> np.ndarray:
    _kernels.always_compile()  # a worker runs many tasks: compile once, from its first
    rows = block.reshape(-1, block.shape[-1])
    out = _arrow.convert_rows(np.ascontiguousarray(rows), source, target, degrees=degrees)
    return out.reshape(block.shape[:-1] + (-1,))


def convert_array(
    x: da.Array, from_: str = "quat", to: str = "euler:ZYX", *, degrees: bool | None = None, rechunk: bool = True
) -> da.Array:
    """Orientations ``(..., k)`` of ``from_`` as ``(..., k')`` of ``to`` (a matrix as 9 numbers).

    Representation names are the command line's (``"quat"``, ``"euler:ZYX"``, ``"ros"``,
    ...). A last axis split over several chunks is rechunked into one (``rechunk=True``)
    or refused with a ValueError. A bad row is a ValueError naming its index in its chunk.
    """
    source, target = _arrow.representation(from_), _arrow.representation(to)
    if x.ndim < 1 or x.shape[-1] != source.width:
        raise ValueError(f"expected an array of shape (..., {source.width}) for {source.name}, got {x.shape}")
    if len(x.chunks[-1]) > 1:
        if not rechunk:
            raise ValueError(
                f"expected the last axis ({source.width} numbers of {source.name}) in one chunk, got chunks "
                f"{x.chunks[-1]}; rechunk({{-1: -1}}) first, or pass rechunk=True"
            )
        x = x.rechunk({x.ndim - 1: -1})
    return x.map_blocks(
        _block, source.name, target.name, degrees,
        dtype=np.float64, chunks=x.chunks[:-1] + ((target.width,),), meta=np.empty((0,) * x.ndim, np.float64),
    )  # fmt: skip


def _partition(
    pdf: pd.DataFrame, columns: list[str], source: str, target: str, outs: list[str], degrees: bool | None,
    keep: bool, partition_info: dict | None = None,
) -> pd.DataFrame:  # fmt: skip
    _kernels.always_compile()
    rows = np.ascontiguousarray(pdf[columns].to_numpy(dtype=np.float64, na_value=np.nan))
    try:
        out = _arrow.convert_rows(rows, source, target, degrees=degrees)
    except ValueError as exc:
        where = f"partition {partition_info['number']}, " if partition_info else ""
        raise ValueError(f"{where}{exc}") from None
    new = pd.DataFrame(out.reshape(len(rows), -1), index=pdf.index, columns=outs)
    return pd.concat([pdf, new], axis=1) if keep else new


def convert_dataframe(
    df: dd.DataFrame,
    columns: Sequence[str] | None = None,
    from_: str = "quat",
    to: str = "euler:ZYX",
    *,
    out_columns: Sequence[str] | None = None,
    degrees: bool | None = None,
    keep: bool = True,
) -> dd.DataFrame:
    """``to``'s columns computed from ``columns`` (default ``from_``'s names), per partition.

    The new ``float64`` columns are named ``out_columns`` (default ``to``'s names) and
    follow the input's (``keep``) or stand alone. A bad row is a ValueError naming its
    partition and its row within it (a null, read as NaN, is one).
    """
    source, target = _arrow.representation(from_), _arrow.representation(to)
    cols = list(columns or source.columns)
    outs = list(out_columns or target.columns)
    if len(cols) != source.width or len(outs) != target.width:
        raise ValueError(
            f"expected {source.width} input columns for {source.name} and {target.width} output columns for "
            f"{target.name}, got {cols} and {outs}"
        )
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise ValueError(f"expected columns {cols}, missing {missing}; the dataframe has {list(df.columns)}")
    if keep and set(outs) & set(df.columns):
        raise ValueError(f"output columns {sorted(set(outs) & set(df.columns))} are already in the dataframe")
    new = pd.DataFrame({c: pd.Series([], dtype=np.float64) for c in outs}, index=df._meta.index)
    meta = pd.concat([df._meta, new], axis=1) if keep else new
    return df.map_partitions(_partition, cols, source.name, target.name, outs, degrees, keep, meta=meta)


# -- interpolation across partitions --------------------------------------------------------


def _head(part: pd.DataFrame, following: pd.DataFrame | None, n: int) -> pd.DataFrame:
    """The first ``n`` rows of ``part`` followed by those of the partitions after it."""
    return part.head(n) if following is None or len(part) >= n else pd.concat([part, following]).head(n)


def _tail(preceding: pd.DataFrame | None, part: pd.DataFrame, n: int) -> pd.DataFrame:
    return part.tail(n) if preceding is None or len(part) >= n else pd.concat([preceding, part]).tail(n)


def _grid(lo: float, hi: float, step: float, closed: bool) -> np.ndarray:
    """The multiples ``k * step`` in ``[lo, hi]`` (``closed``) or ``[lo, hi)``: the same
    times whichever partition computes them."""
    first, last = math.ceil(lo / step), math.floor(hi / step)
    k = np.arange(first, last + 1, dtype=np.float64)
    t = k * step
    t = t[(t >= lo) & ((t <= hi) if closed else (t < hi))]
    return t


def _resample_part(
    before: pd.DataFrame | None, own: pd.DataFrame, after: pd.DataFrame | None,
    track: str, time: str, columns: list[str], step: float, method: str, number: int,
) -> pd.DataFrame:  # fmt: skip
    _kernels.always_compile()
    out: dict[str, list[np.ndarray]] = {track: [], time: [], **{c: [] for c in columns}}
    for g, rows in own.groupby(track, sort=False):
        keys = [rows]
        if before is not None and len(before):
            keys.insert(0, before[before[track] == g])
        nxt = after[after[track] == g] if after is not None and len(after) else own.iloc[:0]
        keys.append(nxt)
        k = pd.concat(keys)
        t = k[time].to_numpy(dtype=np.float64)
        if len(t) > 1 and not (np.diff(t) > 0).all():
            i = int(np.argmax(np.diff(t) <= 0))
            raise ValueError(
                f"expected rows sorted by {track!r}, then strictly increasing {time!r}; in partition {number}, "
                f"track {g!r} has {time} {t[i + 1]} after {t[i]}"
            )
        lo = float(rows[time].iloc[0])
        if len(nxt):
            grid = _grid(lo, float(nxt[time].iloc[0]), step, closed=False)
        else:
            grid = _grid(lo, float(rows[time].iloc[-1]), step, closed=True)
        if len(grid) == 0:
            continue
        if len(t) == 1:  # a track of one key: its one orientation at its one time
            q = _arrow.representation("quat").to_quat(k[columns].to_numpy(np.float64), False)
        else:
            keys_q = Rotation.from_quat(k[columns].to_numpy(np.float64))
            curve = Slerp(t, keys_q) if method == "slerp" else RotationSpline(t, keys_q)
            q = curve(grid).as_quat()
        q = quat_canonical(q.reshape(-1, 4))  # the keys' signs depend on where a track was cut
        out[track].append(np.full(len(grid), g, dtype=object if rows[track].dtype == object else rows[track].dtype))
        out[time].append(grid)
        for j, c in enumerate(columns):
            out[c].append(q[:, j])
    frame = {name: (np.concatenate(parts) if parts else np.empty(0)) for name, parts in out.items()}
    result = pd.DataFrame(frame)
    return result.astype({track: own[track].dtype, time: np.float64, **{c: np.float64 for c in columns}})


def resample(
    df: dd.DataFrame | pd.DataFrame,
    step: float,
    *,
    track: str = "track",
    time: str = "t",
    columns: Sequence[str] = ("qw", "qx", "qy", "qz"),
    method: str = "slerp",
    overlap: int | None = None,
) -> Any:
    """Key orientations of each track interpolated at the times ``k * step`` between its keys.

    Parameters
    ----------
    df : dask or pandas DataFrame
        Rows sorted by ``track``, then by strictly increasing ``time`` within a track;
        ``columns`` hold unit quaternions ``(w, x, y, z)``. A track may span partitions.
    step : float
        The grid: every multiple of ``step`` from a track's first key time to its last.
    method : {"slerp", "spline"}
        :class:`~orientation.Slerp` or :class:`~orientation.RotationSpline` through a
        track's keys.
    overlap : int, optional
        Key rows borrowed from each side of a partition (default 1 for slerp, 64 for a
        spline).

    Returns
    -------
    DataFrame (dask for dask input) with columns ``track, time, *columns``, the
    quaternions with ``w >= 0``, in the input's order.
    """
    if method not in ("slerp", "spline"):
        raise ValueError(f"expected method 'slerp' or 'spline', got {method!r}")
    if not (step > 0 and math.isfinite(step)):
        raise ValueError(f"expected a positive finite step, got {step!r}")
    cols = list(columns)
    m = overlap if overlap is not None else (1 if method == "slerp" else 64)
    if isinstance(df, pd.DataFrame):
        return _resample_part(None, df, None, track, time, cols, step, method, 0)
    meta = pd.DataFrame({track: pd.Series([], dtype=df._meta[track].dtype), time: pd.Series([], dtype=np.float64),
                         **{c: pd.Series([], dtype=np.float64) for c in cols}})  # fmt: skip
    parts = df.to_delayed()
    n = len(parts)
    head, tail = dask.delayed(_head, pure=True), dask.delayed(_tail, pure=True)
    heads: list[Any] = [None] * n  # heads[i]: the first m rows of partitions i, i+1, ...
    for i in range(n - 1, -1, -1):
        heads[i] = head(parts[i], heads[i + 1] if i + 1 < n else None, m)
    tails: list[Any] = [None] * n  # tails[i]: the last m rows of partitions ..., i-1, i
    for i in range(n):
        tails[i] = tail(tails[i - 1] if i else None, parts[i], m)
    part = dask.delayed(_resample_part, pure=True)
    out = [
        part(tails[i - 1] if i else None, parts[i], heads[i + 1] if i + 1 < n else None, track, time, cols, step, method, i)
        for i in range(n)
    ]
    return dd.from_delayed(out, meta=meta, verify_meta=False)


# -- what a worker compiled --------------------------------------------------------------------


def kernel_counts() -> dict[str, Any]:
    """This process's compiled kernels: ``{"compiled": n, "from_cache": n, "cache": dir or None,
    "kernels": {name: signatures}}``. ``compiled`` counts the kernels numba compiled here
    and ``from_cache`` those it loaded from the disk cache; each kernel's count stays 1 however
    many tasks use it. Run on every worker with ``client.run(kernel_counts)``."""
    compiled = cached = 0
    kernels, seen = {}, set()
    for name, module in list(sys.modules.items()):
        if not name.startswith("orientation._kernels") or module is None:
            continue
        for attr, value in list(vars(module).items()):
            if isinstance(value, _kernels.kernel) and value._compiled is not None and id(value) not in seen:
                seen.add(id(value))
                dispatcher = value._compiled
                signatures = len(dispatcher.overloads)
                hits = sum(dispatcher.stats.cache_hits.values())
                kernels[f"{name.rsplit('.', 1)[-1]}.{attr}"] = signatures
                cached += hits
                compiled += signatures - hits
    return {"compiled": compiled, "from_cache": cached, "cache": _kernels._cache_dir(), "kernels": kernels}
