"""``python -m benchmarks.dropin_bench``: ``orientation.scipy`` against ``scipy.spatial.transform``.

The same call, with the same arguments (scipy's scalar-last layout), through both
``Rotation`` classes, for the foundation operations, and through both ``RigidTransform``
classes (operations named ``rt.*``), at N = 1 (single items) and N = 1 000 000. Times are
medians of interleaved repeats (``benchmarks.timing``); the ratio is scipy's time over
the drop-in's. Targets: 3 for rotations at both sizes; for rigid transforms 3 at 10^6 and
4 for single calls, except where scipy's call is a copy of what it stores (its
``as_matrix``): there within 2x of that copy (a ratio of 0.5).

Options: ``--sizes 1 1000``, ``--ops from_quat rt.compose``, ``--repeats 7``, ``--budget 0.05``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.spatial import transform as scipy_transform

from orientation import scipy as dropin

from .timing import compare, format_time

TARGET = 3.0
RIGID_SINGLE_TARGET = 4.0
SIZES = (1, 1_000_000)


def _inputs(n: int) -> dict[str, Any]:
    """Inputs shaped for scipy's API: one item for ``n == 1``, else batches of ``n``."""
    rng = np.random.default_rng(1)
    batch = () if n == 1 else (n,)
    quat = rng.standard_normal(batch + (4,))
    quat /= np.linalg.norm(quat, axis=-1, keepdims=True)
    rotvec = rng.standard_normal(batch + (3,))
    vectors = rng.standard_normal(batch + (3,))
    matrix = scipy_transform.Rotation.from_quat(quat).as_matrix()
    translation = rng.standard_normal(batch + (3,))
    pose = scipy_transform.RigidTransform.from_components(translation, scipy_transform.Rotation.from_quat(quat))
    return {
        "quat": quat, "rotvec": rotvec, "vectors": vectors, "matrix": matrix, "translation": translation,
        "pose_matrix": pose.as_matrix(), "exp_coords": pose.as_exp_coords(), "dual_quat": pose.as_dual_quat(),
    }  # fmt: skip


# name -> function of (Rotation class, prebuilt rotation, other rotation, inputs) returning a callable
OPERATIONS: dict[str, Callable[[Any, Any, Any, dict[str, Any]], Callable[[], Any]]] = {
    "from_quat": lambda R, r, s, x: lambda: R.from_quat(x["quat"]),
    "as_quat": lambda R, r, s, x: r.as_quat,
    "from_matrix": lambda R, r, s, x: lambda: R.from_matrix(x["matrix"]),
    "as_matrix": lambda R, r, s, x: r.as_matrix,
    "from_rotvec": lambda R, r, s, x: lambda: R.from_rotvec(x["rotvec"]),
    "as_rotvec": lambda R, r, s, x: r.as_rotvec,
    "compose": lambda R, r, s, x: lambda: r * s,
    "inv": lambda R, r, s, x: r.inv,
    "apply": lambda R, r, s, x: lambda: r.apply(x["vectors"]),
    "magnitude": lambda R, r, s, x: r.magnitude,
}

# name -> function of (module, prebuilt transform, other transform, inputs) returning a callable
RIGID_OPERATIONS: dict[str, Callable[[Any, Any, Any, dict[str, Any]], Callable[[], Any]]] = {
    "rt.from_matrix": lambda M, p, o, x: lambda: M.RigidTransform.from_matrix(x["pose_matrix"]),
    "rt.as_matrix": lambda M, p, o, x: p.as_matrix,
    "rt.from_components": lambda M, p, o, x: lambda: M.RigidTransform.from_components(x["translation"], o.rotation),
    "rt.compose": lambda M, p, o, x: lambda: p * o,
    "rt.inv": lambda M, p, o, x: p.inv,
    "rt.apply": lambda M, p, o, x: lambda: p.apply(x["vectors"]),
    "rt.from_exp_coords": lambda M, p, o, x: lambda: M.RigidTransform.from_exp_coords(x["exp_coords"]),
    "rt.as_exp_coords": lambda M, p, o, x: p.as_exp_coords,
    "rt.from_dual_quat": lambda M, p, o, x: lambda: M.RigidTransform.from_dual_quat(x["dual_quat"]),
    "rt.as_dual_quat": lambda M, p, o, x: p.as_dual_quat,
    "rt.pow": lambda M, p, o, x: lambda: p ** 0.5,
    "rt.mean": lambda M, p, o, x: p.mean,
}
ALL = list(OPERATIONS) + list(RIGID_OPERATIONS)


COPIES = {"rt.as_matrix"}  # scipy stores matrices: its as_matrix is a copy


def _target(op: str, n: int) -> float:
    if op in COPIES:
        return 0.5
    return RIGID_SINGLE_TARGET if op.startswith("rt.") and n == 1 else TARGET


def run(sizes: tuple[int, ...], ops: list[str], repeats: int, budget: float) -> list[tuple[str, int, float, float]]:
    """``(operation, N, drop-in seconds, scipy seconds)`` for each operation and size."""
    rows = []
    for n in sizes:
        x = _inputs(n)
        calls = {}
        for name, M in (("dropin", dropin), ("scipy", scipy_transform)):
            R = M.Rotation
            r = R.from_quat(x["quat"])
            s = R.from_rotvec(x["rotvec"])
            p = M.RigidTransform.from_matrix(x["pose_matrix"])
            o = M.RigidTransform.from_components(x["vectors"], s)
            calls[name] = {
                op: RIGID_OPERATIONS[op](M, p, o, x) if op in RIGID_OPERATIONS else OPERATIONS[op](R, r, s, x) for op in ops
            }
        for op in ops:
            fns = {"dropin": calls["dropin"][op], "scipy": calls["scipy"][op]}
            for fn in fns.values():
                fn()  # compile or load the kernels before timing
            t = compare(fns, repeats, budget if n < 1000 else max(budget, 0.2))
            rows.append((op, n, t["dropin"], t["scipy"]))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--ops", nargs="+", default=ALL, choices=ALL)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--budget", type=float, default=0.05, help="seconds per sample")
    args = parser.parse_args(argv)
    rows = run(tuple(args.sizes), args.ops, args.repeats, args.budget)
    print(f"{'operation':<18} {'N':>9} {'orientation.scipy':>18} {'scipy':>10} {'ratio':>7}  target")
    for op, n, ours, theirs in rows:
        ratio, target = theirs / ours, _target(op, n)
        mark = "met" if ratio >= target else "MISSED"
        print(f"{op:<18} {n:>9} {format_time(ours):>18} {format_time(theirs):>10} {ratio:>7.2f}  {target:g}x {mark}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
