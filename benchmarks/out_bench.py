"""``python -m benchmarks.out_bench``: what ``out=`` saves a caller converting chunk after chunk.

For each batch conversion of the functional layer that takes ``out=``, at 10^6 rows:
the call returning a new array, the call writing into one array reused every time,
and two yardsticks of the same size as the result: filling a new array (``np.empty``
then ``fill``: the cost of fresh pages, mapped and zeroed by the system on first
touch) and filling the reused one (memory bandwidth alone). The four are timed in
turns, ``--repeats`` times each, and the medians printed in milliseconds.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from orientation import functional as F

CASES = {
    "matrix_from_quat": (lambda x, **o: F.matrix_from_quat(x, **o), "quat", (3, 3)),
    "quat_normalize": (lambda x, **o: F.quat_normalize(x, **o), "quat", (4,)),
    "euler_from_quat ZYX": (lambda x, **o: F.euler_from_quat(x, "ZYX", **o), "quat", (3,)),
    "quat_from_euler ZYX": (lambda x, **o: F.quat_from_euler("ZYX", x, **o), "euler", (4,)),
    "rotvec_from_quat": (lambda x, **o: F.rotvec_from_quat(x, **o), "quat", (3,)),
    "quat_from_rotvec": (lambda x, **o: F.quat_from_rotvec(x, **o), "rotvec", (4,)),
}


def _inputs(n: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(0)
    q = F.quat_normalize(rng.standard_normal((n, 4)))
    return {"quat": q, "euler": rng.uniform(-3, 3, (n, 3)), "rotvec": F.rotvec_from_quat(q)}


def _time(fn: object) -> float:
    t0 = time.perf_counter()
    fn()  # type: ignore[operator]
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args(argv)
    n, inputs = args.rows, _inputs(args.rows)
    print(f"\nout= at {n:,} rows: median ms of {args.repeats} runs in turns")
    print(f"{'':22s} {'new array':>10s} {'out= reused':>12s} {'saved':>6s} {'fill new':>9s} {'fill reused':>12s}")
    for name, (f, kind, tail) in CASES.items():
        x = inputs[kind]
        out = np.empty((n, *tail))
        f(x, out=out)  # compiled, pages touched
        f(x)
        times: dict[str, list[float]] = {"new": [], "out": [], "fill new": [], "fill reused": []}
        for _ in range(args.repeats):
            times["new"].append(_time(lambda: f(x)))
            times["out"].append(_time(lambda: f(x, out=out)))
            times["fill new"].append(_time(lambda: np.empty((n, *tail)).fill(1.0)))
            times["fill reused"].append(_time(lambda: out.fill(1.0)))
        m = {k: statistics.median(v) * 1e3 for k, v in times.items()}
        print(f"{name:22s} {m['new']:10.2f} {m['out']:12.2f} {1 - m['out'] / m['new']:6.0%} "
              f"{m['fill new']:9.2f} {m['fill reused']:12.2f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
