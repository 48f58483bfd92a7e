"""The conversion itself: numbers of one representation to those of others, chunk by chunk.

Every conversion goes through unit quaternions (the hub). A row whose numbers are no
rotation (unparseable, NaN or infinity, a zero quaternion, a reflection matrix, ...) is
found with the library's own validation and reported with its row number; with
``skip_invalid`` it is dropped and counted instead. Converting between two named
conventions also maps one tool's axes onto the other's.
"""

from __future__ import annotations

import os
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

    An Euler conversion counts the rotations at gimbal lock; only where there are some
    is the mask computed (a second pass), so rotations far from lock cost nothing more.
    No warning filter is involved, so chunks convert in several threads at once.
    """
    outs, locks = [], {}
    for t in plan.targets:
        qt = _axes(q, plan.source, t)
        if t.counted is not None:
            a, n_locked = t.counted(qt, t.degrees(plan.degrees))
            locks[t.name] = np.asarray(t.gimbal(qt)) if n_locked else np.zeros(qt.shape[:-1], dtype=bool)
        else:
            a = t.from_quat(qt, t.degrees(plan.degrees))
        outs.append(np.round(a, plan.precision) if plan.precision is not None else a)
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


def _workers() -> int:
    """Threads converting chunks: one per processor this process may use, at most 4
    (beyond that the reading and writing thread bounds the rate)."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        n = os.cpu_count() or 1
    return max(1, min(4, n))


def _record(plan: Plan, reader: Any, report: Report, writer: Any, done: tuple[Any, ...]) -> None:
    """A converted chunk into ``report`` and ``writer``, in file order (this thread)."""
    chunk, q, good, bad, outs, locks = done
    if bad or chunk.skipped:
        report.skipped += len(bad) + len(chunk.skipped)
        report.first_skipped = report.first_skipped or _first_problem(chunk, bad)
    if not len(q):
        return
    blocks = [a.reshape(len(a), -1) for a in outs]
    any_lock = np.zeros(len(q), dtype=bool)
    for name, mask in locks.items():
        report.locked[name] += int(np.count_nonzero(mask))
        any_lock |= mask
    if plan.gimbal == "error" and any_lock.any():
        place = chunk.places.row(int(np.flatnonzero(good)[np.flatnonzero(any_lock)[0]]))
        raise InputError(f"{reader.path}: {place}: at gimbal lock (--gimbal error)")
    if plan.gimbal_column:
        blocks.append(any_lock.astype(np.uint8))
    writer.write(_keep(chunk.rest, good) if bad else chunk.rest, blocks)
    report.rows += len(q)


def _failed(exc: BaseException) -> Any:
    """A future that raises ``exc``."""
    from concurrent.futures import Future

    failed: Future[Any] = Future()
    failed.set_exception(exc)
    return failed


def run(
    reader: Any, writer: Any, plan: Plan, names: list[str], progress: Callable[[int], None] | None = None,
    workers: int | None = None,
) -> Report:
    """Convert every chunk of ``reader`` into ``writer``; InputError on the first bad row unless skipping.

    A reading thread hands each chunk, as it arrives, to ``workers`` converting threads
    (default :func:`_workers`; the kernels and pyarrow release the GIL), which check and
    convert a chunk each. This thread takes the results in file order, counts them and
    writes them, so the output, the report and the first error named are those of one
    chunk after another, and a chunk is written as soon as it and those before it are
    converted, whether or not more input has come (a pipe). An error ends the run at
    once, even while the reading thread waits for input that is not coming. The reading
    thread reads a chunk only while fewer than ``workers + 1`` are read and not yet
    written, so memory is bounded by the chunks whatever the timing; ``writer`` may
    format and write in a thread of its own (:class:`~orientation.cli.writers.Background`).
    ``progress`` is called with how far reading has got (``reader.done()``) after each
    chunk written.
    """
    import queue
    import threading
    from concurrent.futures import ThreadPoolExecutor

    deg = plan.source.degrees(plan.degrees)
    report = Report(locked={t.name: 0 for t in plan.targets if t.gimbal is not None})

    def to_quat(v: np.ndarray) -> np.ndarray:
        return plan.source.to_quat(v, deg)

    def convert(chunk: Any) -> tuple[Any, ...]:
        q, good, bad = _checked(chunk, reader, plan, names, to_quat)
        outs, locks = _outputs(plan, q) if len(q) else ([], {})
        return chunk, q, good, bad, outs, locks

    n = workers or _workers()
    pool = ThreadPoolExecutor(n, thread_name_prefix="orientation-convert")
    results: queue.Queue[Any] = queue.Queue()  # futures in file order, then None
    slots = threading.Semaphore(n + 1)  # chunks that may be read and not yet written
    stop = threading.Event()

    def read() -> None:
        chunks = iter(reader)
        try:
            while True:
                while not slots.acquire(timeout=0.1):
                    if stop.is_set():
                        return
                chunk = None if stop.is_set() else next(chunks, None)
                if chunk is None or stop.is_set():  # the end, or the run ended while reading
                    break
                results.put(pool.submit(convert, chunk))
        except BaseException as exc:  # the reader's own errors (a malformed file), in their place
            results.put(_failed(exc))
            return
        finally:
            # here, not wherever the garbage collector would finalize it: a reader's
            # iterator may stop threads of its own, which must not be joined from themselves
            getattr(chunks, "close", lambda: None)()
        results.put(None)

    # a daemon: where the input is a pipe that stays open, an error ends the run without it
    reading = threading.Thread(target=read, name="orientation-read", daemon=True)
    reading.start()
    try:
        while (future := results.get()) is not None:
            _record(plan, reader, report, writer, future.result())
            slots.release()
            if progress is not None:
                progress(reader.done())
        reading.join()
    finally:
        stop.set()
        pool.shutdown(wait=True, cancel_futures=True)  # a chunk being converted ends; none is left running
    return report
