"""``python -m benchmarks.cli_bench``: the command line's speed on a large CSV of quaternions.

Writes a CSV of random unit quaternions (10 million rows by default) in a temporary
folder, then times, each as a fresh process:

* ``copy``: ``python -c`` reading that CSV with ``pyarrow.csv`` and writing it back;
* ``io ZYX`` / ``io matrix``: the same read, writing as many float columns as the
  conversion writes (3 or 9), without the maths: the conversion's own file traffic;
* ``orientation convert --from quat --to euler:ZYX`` and ``--to matrix``.

It prints rows per second, CPU time (all threads; steadier than the wall time on a
shared machine), peak memory (maximum resident set) of each process, and the
conversion's time over each baseline. The issue's target is a conversion within 20% of
the time needed merely to read and write the same file. Options: ``--rows N``,
``--repeats R`` (median of R runs, default 1), ``--dir PATH`` (keep the files there;
by default a temporary folder in /dev/shm where it exists).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

TARGET = 1.20

_IO = """
import sys, pyarrow as pa, pyarrow.csv as pc
src, dst, width = sys.argv[1], sys.argv[2], int(sys.argv[3])
names = ["qw", "qx", "qy", "qz"]
reader = pc.open_csv(src, convert_options=pc.ConvertOptions(column_types={n: pa.float64() for n in names}))
writer = None
for batch in reader:
    cols = [batch.column(i % 4) for i in range(width)]
    out = pa.RecordBatch.from_arrays(cols, names=[f"c{i}" for i in range(width)])
    if writer is None:
        writer = pc.CSVWriter(dst, out.schema)
    writer.write_batch(out)
writer.close()
"""


def make_csv(path: str, rows: int, seed: int = 0) -> None:
    """``rows`` random unit quaternions ``qw,qx,qy,qz``, written in blocks."""
    import pyarrow as pa
    import pyarrow.csv as pc

    rng = np.random.default_rng(seed)
    schema = pa.schema([(n, pa.float64()) for n in ("qw", "qx", "qy", "qz")])
    with pc.CSVWriter(path, schema) as writer:
        for start in range(0, rows, 1_000_000):
            q = rng.standard_normal((min(1_000_000, rows - start), 4))
            q /= np.linalg.norm(q, axis=1, keepdims=True)
            writer.write_table(pa.Table.from_arrays(list(q.T), schema=schema))


def timed(cmd: list[str]) -> tuple[float, float, float]:
    """Wall time (s), CPU time (s, all threads) and peak resident memory (MiB) of one process."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    elapsed = time.perf_counter() - t0
    if status != 0:
        raise SystemExit(f"failed ({status}): {' '.join(cmd)}")
    return elapsed, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0


def measure(cmds: dict[str, list[str]], repeats: int) -> dict[str, tuple[float, float, float]]:
    """Median wall and CPU time and the largest peak memory of each command.

    The commands run in turns (all once, then all again, ...), so that a burst of load
    from other processes on a shared machine falls on all of them alike. Each starts
    after ``sync``: otherwise the disk is still writing the previous command's output
    (over a gigabyte for matrices) and the wall time of the next one pays for it.
    """
    runs: dict[str, list[tuple[float, float, float]]] = {name: [] for name in cmds}
    for _ in range(repeats):
        for name, cmd in cmds.items():
            os.sync()
            runs[name].append(timed(cmd))
    return {
        name: (statistics.median(r[0] for r in rs), statistics.median(r[1] for r in rs), max(r[2] for r in rs))
        for name, rs in runs.items()
    }


def check(src: str, dst: str, target: str, rows: int = 10_000) -> None:
    """The first ``rows`` results equal the library's, bit for bit."""
    import pyarrow.csv as pc

    from orientation import ops
    from orientation.euler import euler_from_quat

    def head(path: str) -> np.ndarray:
        batches, n = [], 0
        for batch in pc.open_csv(path):
            batches.append(np.column_stack([c.to_numpy() for c in batch.columns]))
            n += batch.num_rows
            if n >= rows:
                break
        return np.concatenate(batches)[:rows]

    q, got = head(src), head(dst)
    q = ops.quat_normalize(q)
    want = euler_from_quat(q, "ZYX", gimbal="ignore") if target == "euler:ZYX" else ops.matrix_from_quat(q).reshape(-1, 9)
    if not np.array_equal(got, want):
        raise SystemExit(f"{target}: the output differs from the library's")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=10_000_000)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--dir", default=None)
    args = parser.parse_args(argv)
    # on a RAM disk where there is one: the disk's write-back of a gigabyte or two
    # otherwise varies the wall times by 20%, more than the conversion costs
    ram = "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) else None
    folder = args.dir or tempfile.mkdtemp(prefix="orientation-cli-bench-", dir=ram)
    os.makedirs(folder, exist_ok=True)
    src = os.path.join(folder, "quats.csv")
    out = os.path.join(folder, "out.csv")
    t0 = time.perf_counter()
    make_csv(src, args.rows)
    print(f"{args.rows:,} rows, {os.path.getsize(src) / 2**20:,.0f} MiB of CSV written in {time.perf_counter() - t0:.1f} s")
    py = sys.executable
    # A first conversion compiles the kernels (or loads them from numba's cache) outside the timings.
    subprocess.run([py, "-m", "orientation", "convert", "--from", "quat", "--to", "euler:ZYX,matrix",
                    "-i", src, "-o", out, "-q"], check=True)  # fmt: skip
    results = {}
    runs = {
        "copy (read + write 4 columns)": [py, "-c", _IO, src, out, "4"],
        "io ZYX (read 4, write 3 columns)": [py, "-c", _IO, src, out, "3"],
        "convert --to euler:ZYX": [py, "-m", "orientation", "convert", "--from", "quat", "--to", "euler:ZYX",
                                   "-i", src, "-o", out, "-q"],
        "io matrix (read 4, write 9 columns)": [py, "-c", _IO, src, out, "9"],
        "convert --to matrix": [py, "-m", "orientation", "convert", "--from", "quat", "--to", "matrix",
                                "-i", src, "-o", out, "-q"],
    }  # fmt: skip
    print(f"\n{'':38s} {'time':>8s} {'rows/s':>12s} {'CPU':>8s} {'peak RSS':>10s}")
    for name, (t, cpu, mem) in measure(runs, args.repeats).items():
        results[name] = (t, cpu)
        print(f"{name:38s} {t:7.2f}s {args.rows / t:12,.0f} {cpu:7.2f}s {mem:6.0f} MiB")
    # Checked after the timings: the checks grow this process, and a child's peak memory
    # counts what it shares with its parent until it starts the command.
    for target in ("euler:ZYX", "matrix"):
        subprocess.run(runs[f"convert --to {target}"], check=True)
        check(src, out, target)
    copy = results["copy (read + write 4 columns)"][0]
    print()
    ok = True
    for target, io_name in (("euler:ZYX", "io ZYX (read 4, write 3 columns)"), ("matrix", "io matrix (read 4, write 9 columns)")):
        (t, cpu), (t_io, cpu_io) = results[f"convert --to {target}"], results[io_name]
        ok &= t / t_io < TARGET
        print(f"{target:10s}: {t / copy:5.2f}x the copy, {t / t_io:5.2f}x its own reading and writing "
              f"({cpu / cpu_io:4.2f}x in CPU time; target < {TARGET:.2f}x: {'met' if t / t_io < TARGET else 'NOT met'})")  # fmt: skip
    if not args.dir:
        for name in (src, out):
            os.unlink(name)
        os.rmdir(folder)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
