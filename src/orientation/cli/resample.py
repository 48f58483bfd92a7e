"""``orientation interpolate`` for poses: a trajectory resampled at given times or a rate.

The key poses are read whole (a PoseSlerp needs them all), the resampled poses are
written in blocks through the same writers as ``convert``. Times are seconds (a EuRoC
file's nanoseconds are taken relative to its first stamp, so nothing is lost to float64
at 1.4e18 ns, and written back as integers). Query times outside the key times are an
error unless ``--extrapolate``, which extends the end segments along the same path;
nothing is ever clamped.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import InputError
from .poses import ColumnSource, Piece, TrajectorySource, deliver, lookup_pose

__all__ = ["interpolate_command"]

BLOCK = 1 << 16
"""Resampled poses per block written."""


def _keys(reader: Any) -> tuple[np.ndarray, Any, int | None]:
    """Key times in seconds (EuRoC: from its first stamp), poses, and EuRoC's first stamp in ns."""
    from ..pose import RigidTransform

    pieces = list(reader)
    if not pieces:
        raise InputError(f"{reader.path}: expected at least two poses, got none")
    times = np.concatenate([p.times for p in pieces])
    poses = RigidTransform.concatenate([p.poses for p in pieces]) if len(pieces) > 1 else pieces[0].poses
    if reader.times == "ns":
        origin = int(times[0])
        return (times - origin) / 1e9, poses, origin
    return times.astype(np.float64), poses, None


def _queries(o: dict[str, Any], keys: np.ndarray, origin: int | None) -> np.ndarray:
    """The times to resample at, in the keys' own seconds."""
    from .. import trajectory

    if (o["times_path"] is None) == (o["rate"] is None):
        raise InputError("give the times to resample at: --times FILE (one time in seconds a line) or --rate HZ")
    if o["rate"] is not None:
        if not (np.isfinite(o["rate"]) and o["rate"] > 0):
            raise InputError(f"--rate: expected a positive number of poses per second, got {o['rate']}")
        n = int(np.floor((keys[-1] - keys[0]) * o["rate"])) + 2
        t = keys[0] + np.arange(n) / o["rate"]
        return t[t <= keys[-1]]  # the grid's own points past the end (by rounding or not) are not asked for
    try:
        t = trajectory.read_times(o["times_path"])
    except ValueError as exc:
        raise InputError(f"{o['times_path']}: {exc}") from None
    return t if origin is None else t - origin / 1e9


def interpolate_command(**o: Any) -> None:
    """``orientation interpolate --from FORMAT -i KEYS (--times FILE | --rate HZ) [-o OUT]``."""
    from ..pose import PoseSlerp

    source = lookup_pose(o["source"])
    target = lookup_pose(o["targets"]) if o["targets"] else source
    if o["start"] is not None or o["end"] is not None:
        raise InputError("poses are resampled from a file: give -i FILE, not START and END")
    if o["input_path"] is None:
        raise InputError(f"give the trajectory to resample: -i FILE (--from {o['source']})")
    if source == "kitti":
        raise InputError("KITTI poses have no times to interpolate between; convert them with their times to TUM first")
    reader: Any = TrajectorySource(source, o["input_path"]) if isinstance(source, str) else ColumnSource(
        source, o["input_path"], dict(o, input_format=None, columns=None, csv_engine="auto"), timed=True
    )
    try:
        keys, poses, origin = _keys(reader)
    finally:
        reader.close()
    try:
        slerp = PoseSlerp(keys, poses, path=o["path"], extrapolate=o["extrapolate"])
    except ValueError as exc:
        raise InputError(f"{o['input_path']}: {exc}") from None
    queries = _queries(o, keys, origin)
    if not o["extrapolate"] and len(queries):
        outside = (queries < keys[0]) | (queries > keys[-1])
        if outside.any():
            i = int(np.argmax(outside))
            shift = (origin or 0) / 1e9
            raise InputError(
                f"{o['times_path']}: time {float(queries[i] + shift)!r} (number {i + 1}) is outside the times of "
                f"{o['input_path']}, [{float(keys[0] + shift)!r}, {float(keys[-1] + shift)!r}]; "
                "--extrapolate extends its end segments"
            )

    def times_of(t: np.ndarray) -> np.ndarray:
        return t if origin is None else origin + np.rint(t * 1e9).astype(np.int64)

    kind = "ns" if origin is not None else "s"
    blocks = (Piece(times_of(queries[i : i + BLOCK]), slerp(queries[i : i + BLOCK])) for i in range(0, len(queries), BLOCK))
    deliver(o["output_path"] or "-", [target], _Timed(kind), blocks, dict(o, quiet=True, csv_engine="auto"), reader.stat)


class _Timed:
    """The source as ColumnTarget sees it: timed, no columns passed through."""

    def __init__(self, kind: str) -> None:
        self.times, self.rest_names, self.rest_types = kind, [], []
