"""``python -m benchmarks``: time every registered operation against scipy.

Prints, for each batch size, the median time per call of ours and scipy's and the
ratio scipy/ours; at the largest size (at least 100 000) also the time of a numpy copy
with the same memory traffic and our time over it; then the cold start of a whole
process; then which targets of the foundation issue are met.

Options: ``--quick`` (sizes 1, 1 000 and 100 000, fewer repeats and fresh processes),
``--sizes 1 1000``, ``--ops from_quat compose``, ``--repeats 5``, ``--cold-runs 0``
(skip the cold start).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass

import numpy as np

from orientation import _kernels

from . import cold_start
from .ops import OPS, Inputs
from .timing import compare, copier, first_call, format_time

FULL_SIZES = (1, 1_000, 1_000_000)
QUICK_SIZES = (1, 1_000, 100_000)
COPY_MIN_SIZE = 100_000

# Targets common to all operations (per-operation speed-ups live in the registry, tests/registry.py).
LARGE_SIZE = 1_000_000
COPY_LIMIT = 2.0


@dataclass
class Row:
    name: str
    ours: float
    scipy: float
    first_ours: float
    first_scipy: float
    copy: float | None = None

    @property
    def speedup(self) -> float:
        return self.scipy / self.ours

    @property
    def over_copy(self) -> float | None:
        return None if self.copy is None else self.ours / self.copy


def _repeats(n: int, quick: bool) -> int:
    if n >= 100_000:
        return 3 if quick else 7
    return 7 if quick else 21


def _budget(n: int) -> float:
    """Seconds one timing sample should last: many calls for small N, one for huge N."""
    if n == 1:
        return 2e-3
    if n <= 10_000:
        return 5e-3
    return 2e-2 if n < LARGE_SIZE else 0.0


def bench_size(n: int, names: list[str], repeats: int, with_copy: bool) -> list[Row]:
    inputs = Inputs(n)
    rows = []
    for name in names:
        entry = OPS[name]
        ours, theirs = entry.build(inputs)
        row = Row(name, 0.0, 0.0, first_call(ours), first_call(theirs))
        fns = {"ours": ours, "scipy": theirs}
        if with_copy:
            fns["copy"] = copier(n * entry.reads, n * entry.writes)
        more = 4 * repeats if n >= 100_000 else 0
        times = compare(fns, repeats, _budget(n), more=more, seconds=1.5)
        row.ours, row.scipy, row.copy = times["ours"], times["scipy"], times.get("copy")
        rows.append(row)
    return rows


def print_table(n: int, rows: list[Row], repeats: int) -> None:
    count = f"{n:,}".replace(",", " ")
    what = "a single rotation, batch shape ()" if n == 1 else f"a batch of {count}"
    samples = f"{repeats} to {5 * repeats}" if n >= 100_000 else f"{repeats}"
    print(f"\nN = {count} ({what}), float64: median time per call over {samples} interleaved samples")
    with_copy = rows and rows[0].copy is not None
    head = f"{'operation':<26}{'orientation':>12}{'scipy':>12}{'scipy/ours':>12}{'1st call ours':>15}{'1st scipy':>11}"
    if with_copy:
        head += f"{'copy limit':>12}{'ours/copy':>11}"
    print(head)
    for r in rows:
        line = (
            f"{r.name:<26}{format_time(r.ours):>12}{format_time(r.scipy):>12}{r.speedup:>11.2f}x"
            f"{format_time(r.first_ours):>15}{format_time(r.first_scipy):>11}"
        )
        if with_copy:
            mark = " *" if OPS[r.name].memory_bound else ""
            line += f"{format_time(r.copy):>12}{r.over_copy:>10.2f}x{mark}"
        print(line)
    if with_copy:
        print("copy limit: numpy reading the input's bytes and writing a new array of the output's; * memory-bound")


def print_cold_start(walls: dict[str, float], runs: int, numba: tuple[bool, bool]) -> None:
    print(f"\nCold start: median wall time of a fresh process over {runs} runs (in turns)")
    for name, t in walls.items():
        print(f"{name:<28}{format_time(t):>10}")
    print(
        f"numba in sys.modules after `import orientation`: {numba[0]}; "
        f"after converting single rotations: {numba[1]}"
    )


def check_targets(results: dict[int, list[Row]], walls: dict[str, float] | None, numba: tuple[bool, bool] | None) -> None:
    print("\nTargets")
    checks: list[tuple[str, bool]] = []
    if 1 in results:
        for r in results[1]:
            goal = OPS[r.name].single_target
            if goal is None:
                continue
            checks.append((f"N=1 {r.name}: {r.speedup:.2f}x scipy (>= {goal:g}x)", r.speedup >= goal))
    if LARGE_SIZE in results:
        for r in results[LARGE_SIZE]:
            goal = OPS[r.name].large_target
            checks.append((f"N=1e6 {r.name}: {r.speedup:.2f}x scipy (>= {goal:g}x)", r.speedup >= goal))
        for r in results[LARGE_SIZE]:
            if OPS[r.name].memory_bound and r.over_copy is not None:
                checks.append(
                    (f"N=1e6 {r.name}: {r.over_copy:.2f}x the copy limit (<= {COPY_LIMIT:g}x)", r.over_copy <= COPY_LIMIT)
                )
    if walls is not None:
        ours, theirs = walls["orientation, one rotation"], walls["scipy, one rotation"]
        checks.append(
            (f"cold start, one rotation: {format_time(ours)} vs scipy {format_time(theirs)} (no slower)", ours <= theirs)
        )
    if numba is not None:
        checks.append(("`import orientation` does not import numba", not numba[0]))
        checks.append(("converting single rotations does not import numba", not numba[1]))
    for text, ok in checks:
        print(f"  {'met   ' if ok else 'MISSED'}  {text}")
    missed = sum(not ok for _, ok in checks)
    print(f"{len(checks) - missed} of {len(checks)} targets met")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="sizes 1, 1000, 100000 and fewer repeats")
    parser.add_argument("--sizes", type=int, nargs="+", help="batch sizes (1 is a single rotation)")
    parser.add_argument("--ops", nargs="+", choices=sorted(OPS), help="operations to time (default: all)")
    parser.add_argument("--repeats", type=int, help="timing samples per operation and size")
    parser.add_argument("--cold-runs", type=int, help="fresh processes per cold-start script (0 skips it)")
    args = parser.parse_args(argv)

    sizes = args.sizes or (QUICK_SIZES if args.quick else FULL_SIZES)
    names = args.ops or list(OPS)
    cold_runs = args.cold_runs if args.cold_runs is not None else (5 if args.quick else 15)
    import scipy

    start = time.perf_counter()
    import numba  # imported here, so no operation's first call is charged for it

    numba_import = time.perf_counter() - start
    print(
        f"orientation vs scipy {scipy.__version__} (numpy {np.__version__}, numba {numba.__version__}, "
        f"Python {sys.version.split()[0]})\nfirst calls of batches include compiling or loading numba's cache "
        f"but not importing numba ({format_time(numba_import)}, once per process)"
    )
    results: dict[int, list[Row]] = {}
    largest = max(sizes)
    # the tables are a long-running process's steady state, whose batches run compiled from
    # the first (a fresh process interprets its first small ones: the cold start times that)
    with _kernels.compiled_only():
        for n in sizes:
            repeats = args.repeats or _repeats(n, args.quick)
            results[n] = bench_size(n, names, repeats, with_copy=n == largest and n >= COPY_MIN_SIZE)
            print_table(n, results[n], repeats)
    walls = numba_state = None
    if cold_runs > 0:
        numba_state = cold_start.numba_imported()
        walls = cold_start.measure(cold_runs)
        print_cold_start(walls, cold_runs, numba_state)
    check_targets(results, walls, numba_state)
    print(f"\n(benchmarks took {time.perf_counter() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
