"""``python -m benchmarks.pose_bench``: ``orientation.RigidTransform`` against scipy's.

The same operation through both classes, each in its own layout (our quaternions
scalar-first, scipy's scalar-last; both take the same matrices, twists, points and
dual quaternions in scipy's layout), at N = 1 and N = 1 000 000. Medians of
interleaved repeats (``benchmarks.timing``); the ratio is scipy's time over ours; the
copy limit is numpy reading the input's bytes and writing a new array of the output's.

Options: ``--sizes 1 1000``, ``--ops compose inv``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.spatial.transform import RigidTransform as SciTransform
from scipy.spatial.transform import Rotation as SciRotation

from orientation import RigidTransform, calculus

from .timing import compare, copier, format_time

SIZES = (1, 1_000_000)
REPEATS, BUDGET = 7, 0.05  # turns, and seconds a sample
POSE, MATRIX, TWIST, DUAL, VEC = 56, 128, 48, 64, 24  # bytes per item, float64

# name -> (ours, scipy, bytes read, bytes written), each of (transform, other, inputs) -> callable
OPERATIONS: dict[str, tuple[Callable[..., Any], Callable[..., Any], int, int]] = {
    "from_matrix": (lambda p, q, x: lambda: RigidTransform.from_matrix(x["matrix"]),
                    lambda p, q, x: lambda: SciTransform.from_matrix(x["matrix"]), MATRIX, POSE),
    "as_matrix": (lambda p, q, x: p.as_matrix, lambda p, q, x: p.as_matrix, POSE, MATRIX),
    "from_components": (lambda p, q, x: lambda: RigidTransform.from_components(x["t"], x["r"]),
                        lambda p, q, x: lambda: SciTransform.from_components(x["t"], x["sr"]), POSE, POSE),
    "compose": (lambda p, q, x: lambda: p * q, lambda p, q, x: lambda: p * q, 2 * POSE, POSE),
    "inv": (lambda p, q, x: p.inv, lambda p, q, x: p.inv, POSE, POSE),
    "apply": (lambda p, q, x: lambda: p.apply(x["points"]), lambda p, q, x: lambda: p.apply(x["points"]),
              POSE + VEC, VEC),
    "from_exp_coords": (lambda p, q, x: lambda: RigidTransform.from_exp_coords(x["twist"]),
                        lambda p, q, x: lambda: SciTransform.from_exp_coords(x["twist"]), TWIST, POSE),
    "as_exp_coords": (lambda p, q, x: p.as_exp_coords, lambda p, q, x: p.as_exp_coords, POSE, TWIST),
    "from_dual_quat": (lambda p, q, x: lambda: RigidTransform.from_dual_quat(x["dual"], scalar_first=False),
                       lambda p, q, x: lambda: SciTransform.from_dual_quat(x["dual"]), DUAL, POSE),
    "as_dual_quat": (lambda p, q, x: lambda: p.as_dual_quat(scalar_first=False), lambda p, q, x: p.as_dual_quat,
                     POSE, DUAL),
    "mean": (lambda p, q, x: p.mean, lambda p, q, x: p.mean, POSE, POSE),
    # what a scipy user writes for these: the twist of one pose to the next, and Kabsch on
    # one set of N points (centroids, Rotation.align_vectors on the centred sets, t)
    "twist": (lambda p, q, x: lambda: calculus.twist(p, q, 0.01),
              lambda p, q, x: lambda: (p.inv() * q).as_exp_coords() / 0.01, 2 * POSE, TWIST),
    "align_points": (lambda p, q, x: lambda: RigidTransform.align_points(x["cloud_a"], x["cloud_b"]),
                     lambda p, q, x: lambda: _scipy_kabsch(x["cloud_a"], x["cloud_b"]), 2 * VEC, 0),
}  # fmt: skip


def _scipy_kabsch(a: np.ndarray, b: np.ndarray) -> tuple[Any, float]:
    """scipy's way to the rigid motion taking points b onto a, and its RMS residual."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    r, rssd = SciRotation.align_vectors(a - ca, b - cb)
    return SciTransform.from_components(ca - r.apply(cb), r), rssd / np.sqrt(len(a))


def _inputs(n: int) -> tuple[tuple[Any, Any], tuple[Any, Any], dict[str, Any]]:
    batch = () if n == 1 else (n,)
    ours = RigidTransform.random(batch, rng=1), RigidTransform.random(batch, rng=2)
    theirs = tuple(SciTransform.from_matrix(p.as_matrix()) for p in ours)
    rng = np.random.default_rng(3)
    r, t = ours[0].rotation, ours[0].translation
    x = {
        "matrix": ours[0].as_matrix(),
        "twist": ours[0].as_exp_coords(),
        "dual": ours[0].as_dual_quat(scalar_first=False),
        "points": rng.standard_normal(batch + (3,)),
        "t": t,
        "r": r,
        "sr": theirs[0].rotation,
    }
    # one problem of N point pairs (at least 8: one pair has no unique rotation)
    cloud = rng.standard_normal((max(n, 8), 3))
    x["cloud_b"] = cloud
    x["cloud_a"] = RigidTransform.random(rng=4).apply(cloud) + 1e-3 * rng.standard_normal(cloud.shape)
    return ours, theirs, x


def run(sizes: tuple[int, ...], ops: list[str], repeats: int, budget: float) -> list[tuple[str, int, float, float, float]]:
    """``(operation, N, ours, scipy, copy limit)`` in seconds, for each operation and size."""
    rows = []
    for n in sizes:
        ours, theirs, x = _inputs(n)
        for name in ops:
            mine, scipys, reads, writes = OPERATIONS[name]
            calls = {"ours": mine(*ours, x), "scipy": scipys(*theirs, x), "copy": copier(reads * n, writes * n)}
            for f in calls.values():
                f()  # compile or load the kernels, warm the caches
            t = compare(calls, repeats, budget, more=4 * repeats, seconds=1.0)
            rows.append((name, n, t["ours"], t["scipy"], t["copy"]))
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--ops", nargs="+", default=list(OPERATIONS), choices=list(OPERATIONS))
    args = parser.parse_args(argv)
    print("| operation | N | ours | scipy | ratio | ours / copy limit |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, n, ours, theirs, copy in run(tuple(args.sizes), args.ops, REPEATS, BUDGET):
        print(f"| {name} | {n:,} | {format_time(ours)} | {format_time(theirs)} | {theirs / ours:.2f}x | {ours / copy:.2f}x |")


if __name__ == "__main__":
    main()
