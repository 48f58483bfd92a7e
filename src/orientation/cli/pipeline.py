"""The conversion itself: numbers of one representation to those of others, chunk by chunk.

Every conversion goes through unit quaternions (the hub). A row whose numbers are no
rotation (unparseable, NaN or infinity, a zero quaternion, a reflection matrix, ...) is
found with the library's own validation and reported with its row number; with
``skip_invalid`` it is dropped and counted instead. Converting between two named
conventions also maps one tool's axes onto the other's.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import InputError
from .representations import Representation

__all__ = ["Plan", "Report", "parse_numbers", "run", "convert_values"]


@dataclass
class Plan:
    """What to convert into what, and how to treat bad rows and gimbal lock."""

    source: Representation
    targets: list[Representation]
    degrees: bool | None = None
    precision: int | None = None
    gimbal: str = "warn"
    gimbal_column: str | None = None
    skip_invalid: bool = False

    def columns(self) -> list[str]:
        return [c for t in self.targets for c in t.columns]

    def flags(self) -> list[str]:
        return [self.gimbal_column] if self.gimbal_column else []


@dataclass
class Report:
    """What a run did: rows written, rows skipped (and the first reason), gimbal-lock counts."""

    rows: int = 0
    skipped: int = 0
    first_skipped: str = ""
    locked: dict[str, int] = field(default_factory=dict)

    def messages(self, plan: Plan) -> list[str]:
        out = []
        if self.skipped:
            out.append(f"skipped {self.skipped} invalid rows of {self.rows + self.skipped} (first: {self.first_skipped})")
        for name, n in self.locked.items():
            if n and plan.gimbal == "warn":
                hint = "" if plan.gimbal_column else "; --gimbal-column NAME marks them"
                out.append(
                    f"warning: {n} of {self.rows} rows are at gimbal lock for {name}: the third angle was set to 0 "
                    f"and the first carries the whole rotation about the locked axis{hint}; --gimbal ignore silences this"
                )
        return out


def parse_numbers(texts: Iterable[str], rep: Representation) -> np.ndarray:
    """The numbers of one orientation from the command line, checked against ``rep``."""
    items = [t for s in texts for t in s.replace(",", " ").split()]
    for t in items:
        if t.startswith("--"):
            raise InputError(f"no such option: {t}")
    values = []
    for t in items:
        try:
            values.append(float(t))
        except ValueError:
            raise InputError(f"{t!r} is not a number") from None
    if len(values) != rep.width:
        raise InputError(
            f"{rep.name} takes {rep.width} numbers ({' '.join(rep.columns)}), got {len(values)}"
            + (f": {' '.join(items)}" if items else "")
        )
    a = np.array(values)
    for name, v in zip(rep.columns, a):
        if not np.isfinite(v):
            raise InputError(f"{name} is {v}: expected a finite number")
    return a


def _axes(q: np.ndarray, source: Representation, target: Representation) -> np.ndarray:
    """``q`` in ``target``'s tool's axes (:func:`orientation._frames.between`)."""
    if source.convention is None:  # no tool's axes to carry over, and conventions need not load
        return q
    from .. import _frames

    return _frames.between(q, source, target)


def _outputs(plan: Plan, q: np.ndarray) -> tuple[list[np.ndarray], dict[str, np.ndarray]]:
    """Output arrays ``(..., k)`` per target, and the gimbal-lock mask of each Euler target.

    The Euler conversion warns when some rotation is at gimbal lock; only then is the
    mask computed (a second pass), so rotations far from lock cost nothing more.
    """
    from .._validate import OrientationWarning

    outs, locks = [], {}
    for t in plan.targets:
        qt = _axes(q, plan.source, t)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", OrientationWarning)
            a = t.from_quat(qt, t.degrees(plan.degrees))
        outs.append(np.round(a, plan.precision) if plan.precision is not None else a)
        if t.gimbal is not None:
            locks[t.name] = np.asarray(t.gimbal(qt)) if caught else np.zeros(qt.shape[:-1], dtype=bool)
    return outs, locks


def convert_values(plan: Plan, values: np.ndarray) -> tuple[list[np.ndarray], dict[str, bool]]:
    """One orientation's numbers in each target (computed without compiling anything)."""
    try:
        q = plan.source.to_quat(values, plan.source.degrees(plan.degrees))
    except ValueError as exc:
        raise InputError(f"{plan.source.name}: {exc}") from None
    outs, locks = _outputs(plan, q)
    locked = {name: bool(m) for name, m in locks.items()}
    if plan.gimbal == "error" and any(locked.values()):
        raise InputError(f"at gimbal lock for {', '.join(n for n, v in locked.items() if v)} (--gimbal error)")
    return outs, locked


def _failing(values: np.ndarray, fn: Callable[[np.ndarray], Any], first_only: bool, offset: int = 0) -> list[tuple[int, str]]:
    """Rows of ``values`` on which ``fn`` raises ValueError, found by bisection, with the reason."""
    try:
        fn(values)
        return []
    except ValueError as exc:
        if len(values) == 1:
            try:
                fn(values[0])
                reason = str(exc)
            except ValueError as one:
                reason = str(one)
            return [(offset, reason)]
    half = len(values) // 2
    left = _failing(values[:half], fn, first_only, offset)
    if first_only and left:
        return left
    return left + _failing(values[half:], fn, first_only, offset + half)


def _nonfinite(values: np.ndarray, names: list[str], bad: dict[int, str]) -> None:
    if np.isfinite(values).all():
        return
    rows = np.flatnonzero(~np.isfinite(values).all(axis=1))
    for i in rows.tolist():
        if i not in bad:
            j = int(np.flatnonzero(~np.isfinite(values[i]))[0])
            bad[i] = f"column {names[j]} is {values[i, j]}: expected a finite number"


def _keep(rest: Any, good: np.ndarray) -> Any:
    if rest is None:
        return None
    if isinstance(rest, list):
        return [r for r, g in zip(rest, good.tolist()) if g]
    import pyarrow as pa

    return rest.filter(pa.array(good))


def _first_problem(chunk: Any, bad: dict[int, str]) -> str:
    """``place: reason`` of a chunk's first bad row or record left out, in file order."""
    found = [(chunk.places.row(i), bad[i]) for i in ([min(bad)] if bad else [])]
    found += [(chunk.places.skipped(0), chunk.skipped[0])] if chunk.skipped else []
    place, reason = min(found, key=lambda f: f[0].key())
    return f"{place}: {reason}"


def _checked(chunk: Any, reader: Any, plan: Plan, names: list[str], to_quat: Callable[..., np.ndarray]) -> tuple[np.ndarray, np.ndarray, dict[int, str]]:
    """Unit quaternions of a chunk's good rows, the mask of those rows, and why the others are bad.

    InputError at the first bad row (or record with the wrong number of fields) unless
    ``plan.skip_invalid``.
    """
    values, bad = chunk.values, dict(chunk.bad)
    _nonfinite(values, names, bad)
    good = np.ones(len(values), dtype=bool)
    good[list(bad)] = False
    q = None
    try:
        q = to_quat(values[good] if bad else values)
    except ValueError:
        index = np.flatnonzero(good)
        for i, reason in _failing(values[good], to_quat, not plan.skip_invalid):
            bad[int(index[i])] = f"{plan.source.name}: {reason}"
        good[list(bad)] = False
    if not plan.skip_invalid and (bad or chunk.skipped):
        raise InputError(f"{reader.path}: {_first_problem(chunk, bad)}")
    if q is None:
        rows = values[good]
        q = to_quat(rows) if len(rows) else np.empty((0, 4))
    return q, good, bad


class _Convert:
    """The conversion of checked chunks into the writer; runs in its own thread."""

    def __init__(self, plan: Plan, writer: Any, reader: Any, report: Report) -> None:
        self.plan, self.writer, self.reader, self.report = plan, writer, reader, report

    def write(self, places: Any, q: np.ndarray, good: np.ndarray, rest: Any) -> None:
        plan, report = self.plan, self.report
        outs, locks = _outputs(plan, q)
        blocks = [a.reshape(len(a), -1) for a in outs]
        any_lock = np.zeros(len(q), dtype=bool)
        for name, mask in locks.items():
            report.locked[name] += int(np.count_nonzero(mask))
            any_lock |= mask
        if plan.gimbal == "error" and any_lock.any():
            place = places.row(int(np.flatnonzero(good)[np.flatnonzero(any_lock)[0]]))
            raise InputError(f"{self.reader.path}: {place}: at gimbal lock (--gimbal error)")
        if plan.gimbal_column:
            blocks.append(any_lock.astype(np.uint8))
        self.writer.write(rest, blocks)


def run(reader: Any, writer: Any, plan: Plan, names: list[str], progress: Callable[[int], None]) -> Report:
    """Convert every chunk of ``reader`` into ``writer``; InputError on the first bad row unless skipping.

    Reading and checking run here, converting in a second thread, and ``writer`` may
    run in a third (:class:`Background`), so the three overlap.
    """
    from .writers import Background

    deg = plan.source.degrees(plan.degrees)
    report = Report(locked={t.name: 0 for t in plan.targets if t.gimbal is not None})

    def to_quat(v: np.ndarray) -> np.ndarray:
        return plan.source.to_quat(v, deg)

    stage = Background(_Convert(plan, writer, reader, report))
    try:
        for chunk in reader:
            q, good, bad = _checked(chunk, reader, plan, names, to_quat)
            if bad or chunk.skipped:
                report.skipped += len(bad) + len(chunk.skipped)
                report.first_skipped = report.first_skipped or _first_problem(chunk, bad)
            if len(q):
                stage.write(chunk.places, q, good, _keep(chunk.rest, good) if bad else chunk.rest)
            report.rows += len(q)
            progress(reader.done())
        stage.finish()
    except BaseException:
        stage.stop(cancel=True)
        raise
    return report
