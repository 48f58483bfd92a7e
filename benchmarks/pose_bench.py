"""``python -m benchmarks.pose_bench``: ``orientation.RigidTransform`` against scipy's.

The rows are the registry's pairs of the ``"pose"`` group (tests/registry.py, the
``scipy`` facet of each rigid-transform entry): the same operation through both
classes, each in its own layout (our quaternions scalar-first, scipy's scalar-last;
both take the same matrices, twists, points and dual quaternions in scipy's layout),
at N = 1 and N = 1 000 000. Medians of interleaved repeats (``benchmarks.timing``); the
ratio is scipy's time over ours; the copy limit is numpy reading the input's bytes and
writing a new array of the output's.

Options: ``--sizes 1 1000``, ``--ops compose inv``, ``--repeats 7`` (turns), ``--budget 0.05``
(seconds a sample).
"""

from __future__ import annotations

import argparse

from orientation import _kernels

from .ops import POSE_OPS, Inputs
from .timing import compare, copier, format_time

SIZES = (1, 1_000_000)
REPEATS, BUDGET = 7, 0.05  # turns, and seconds a sample


def run(sizes: tuple[int, ...], ops: list[str], repeats: int, budget: float) -> list[tuple[str, int, float, float, float]]:
    """``(operation, N, ours, scipy, copy limit)`` in seconds, for each operation and size."""
    rows = []
    for n in sizes:
        inputs = Inputs(n)
        for name in ops:
            entry = POSE_OPS[name]
            ours, theirs = entry.build(inputs)
            calls = {"ours": ours, "scipy": theirs, "copy": copier(entry.reads * n, entry.writes * n)}
            for f in calls.values():
                f()  # compile or load the kernels, warm the caches
            t = compare(calls, repeats, budget, more=4 * repeats, seconds=20 * budget)
            rows.append((name, n, t["ours"], t["scipy"], t["copy"]))
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--ops", nargs="+", default=list(POSE_OPS), choices=list(POSE_OPS))
    parser.add_argument("--repeats", type=int, default=REPEATS)
    parser.add_argument("--budget", type=float, default=BUDGET)
    args = parser.parse_args(argv)
    with _kernels.compiled_only():  # a long-running process's steady state (as python -m benchmarks)
        rows = run(tuple(args.sizes), args.ops, args.repeats, args.budget)
    print("| operation | N | ours | scipy | ratio | ours / copy limit |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, n, ours, theirs, copy in rows:
        print(f"| {name} | {n:,} | {format_time(ours)} | {format_time(theirs)} | {theirs / ours:.2f}x | {ours / copy:.2f}x |")


if __name__ == "__main__":
    main()
