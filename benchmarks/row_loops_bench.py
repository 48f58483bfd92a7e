"""``python -m benchmarks.row_loops_bench``: the C row loops of ``orientation._single`` against the compiled kernels.

For each loop kernel that has a C row loop (``orientation._single.LOOPS``), on random
input of each size: the median time of the compiled kernel and of the C loop, called
in turns in one process, their ratio, and whether the two wrote the same bytes. A
C loop serves every batch only where it is about as fast (``LOOPS``' third field);
the others serve a process's first batches, in place of the interpreted kernel.

Options: ``--sizes 1000000 10000000``, ``--repeats R`` (default 7).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from orientation import _single
from orientation._kernels import euler as ke
from orientation._kernels import matrix as km
from orientation._kernels import quaternion as kq
from orientation._kernels import rotvec as kr

LOCK_TOL = 4.0 * float(np.finfo(np.float64).eps)


def cases(n: int, seed: int = 0) -> dict[str, tuple]:
    """``{label: (kernel, input rows, output shape, parameters)}`` on random rows."""
    rng = np.random.default_rng(seed)
    q = rng.standard_normal((n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    angles = rng.uniform(-3.0, 3.0, (n, 3)) * [1.0, 0.5, 1.0]
    v = rng.uniform(-3.0, 3.0, (n, 3))
    return {
        "quat -> ZYX": (ke.euler_from_quat_rows, q, (n, 3), (2, 1, 0, True, 1.0, LOCK_TOL)),
        "ZYX -> quat": (ke.quat_from_euler_rows, angles, (n, 4), (2, 1, 0, True, False)),
        "quat -> matrix": (km.matrix_from_quat_rows, q, (n, 9), ()),
        "rotvec -> quat": (kr.quat_from_rotvec_rows, v, (n, 4), ()),
        "quat -> rotvec": (kr.rotvec_from_quat_rows, q, (n, 3), ()),
        "normalize (fast)": (kq.normalize_fast_rows, q, (n, 4), ()),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000_000, 10_000_000])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)
    print(f"{'':18s} {'rows':>11s} {'numba':>10s} {'C loop':>10s} {'C/numba':>8s}  same bits  every batch")
    same_everywhere = True
    for n in args.sizes:
        for label, (k, a, out_shape, params) in cases(n).items():
            index, _, always = _single.LOOPS[k.__name__]
            compiled = k.compiled()
            ours, theirs = np.empty(out_shape), np.empty(out_shape)
            compiled(a, theirs, *params)
            left = _single.rows(index, a, ours, *params)
            same = len(left) == 0 and ours.tobytes() == theirs.tobytes()
            same_everywhere &= same
            t_numba, t_c = [], []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                compiled(a, theirs, *params)
                t_numba.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                _single.rows(index, a, ours, *params)
                t_c.append(time.perf_counter() - t0)
            tn, tc = statistics.median(t_numba), statistics.median(t_c)
            print(f"{label:18s} {n:11,d} {tn * 1e3:7.1f} ms {tc * 1e3:7.1f} ms {tc / tn:7.2f}x  "
                  f"{'yes' if same else 'NO':9s}  {'yes' if always else 'no'}", flush=True)  # fmt: skip
    print(f"(medians of {args.repeats}, the two in turns in one process, on a shared machine)")
    return 0 if same_everywhere else 1


if __name__ == "__main__":
    sys.exit(main())
