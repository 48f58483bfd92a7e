"""``python -m benchmarks.dataset_bench``: a Parquet dataset converted quat -> ZYX Euler by
``orientation convert`` with ``--engine dask`` (a local cluster of worker processes) and
``--engine local``, against reading and writing the same dataset with pyarrow alone; then
Polars' ``to_euler`` against the numpy call and a hand-written Polars expression (wall
and CPU time of each call).

Writes ``--files`` Parquet files of ``--rows`` random unit quaternions in all (10^8 rows in
100 files by default) in a temporary folder, then times each contender as a fresh process
(the Dask workers live in a cluster this script starts, kept warm as a long-lived cluster
is; their resident memory is sampled during each run), in interleaved turns, and prints
the median wall time, rows per second, per-core throughput and peak resident memory: of the process, and of each
Dask worker. Options: ``--rows`` (0 to skip the dataset, for the Polars part alone),
``--files``, ``--workers`` (default 2), ``--repeats`` (default 1), ``--polars-rows``
(default 10^7, 0 to skip), ``--dir PATH``.

The machine may be shared with other work: the ratios side by side in one run are what
to read, not the absolute times.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

_READ_WRITE = """
import sys, os, glob, pyarrow as pa, pyarrow.parquet as pq
src, dst = sys.argv[1], sys.argv[2]
os.makedirs(dst, exist_ok=True)
for path in sorted(glob.glob(os.path.join(src, "*.parquet"))):
    f = pq.ParquetFile(path)
    writer = None
    for batch in f.iter_batches(batch_size=1 << 20):
        out = pa.record_batch([batch.column(i) for i in (1, 2, 3)], names=["ZYX_1", "ZYX_2", "ZYX_3"])
        if writer is None:
            writer = pq.ParquetWriter(os.path.join(dst, os.path.basename(path)), out.schema)
        writer.write_batch(out)
    writer.close()
"""

_TIMED = """
import resource, subprocess, sys, time
start = time.perf_counter()
done = subprocess.run(sys.argv[1:])
wall = time.perf_counter() - start
usage = resource.getrusage(resource.RUSAGE_CHILDREN)
print(wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024, done.returncode)
"""


def make_dataset(folder: str, rows: int, files: int, seed: int = 0) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    rng = np.random.default_rng(seed)
    per = -(-rows // files)
    os.makedirs(folder, exist_ok=True)
    for k in range(files):
        n = min(per, rows - k * per)
        q = rng.standard_normal((n, 4))
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        pq.write_table(pa.table({c: q[:, j] for j, c in enumerate(("qw", "qx", "qy", "qz"))}), os.path.join(folder, f"part-{k:04d}.parquet"))


def _timed(cmd: list[str]) -> tuple[float, float, int]:
    """Wall seconds, CPU seconds and peak RSS of ``cmd`` run as a fresh process."""
    out = subprocess.run([sys.executable, "-c", _TIMED, *cmd], capture_output=True, text=True, check=True).stdout
    wall, cpu, rss, code = out.split()
    if int(code) != 0:
        raise RuntimeError(f"{cmd} failed with status {code}")
    return float(wall), float(cpu), int(rss)


def _worker_cpu() -> float:
    import psutil

    t = psutil.Process().cpu_times()
    return t.user + t.system


def _worker_rss() -> int:
    import psutil

    return psutil.Process().memory_info().rss


class _Peak:
    """The largest resident memory of any worker, sampled every 50 ms while a run lasts."""

    def __init__(self, client) -> None:
        import threading

        self.client, self.peak, self._stop = client, 0, threading.Event()
        self._thread = threading.Thread(target=self._poll, daemon=True)

    def _poll(self) -> None:
        while not self._stop.is_set():
            try:
                self.peak = max(self.peak, *self.client.run(_worker_rss).values())
            except Exception:  # a worker coming or going
                pass
            self._stop.wait(0.05)

    def __enter__(self) -> "_Peak":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()


def dataset(args: argparse.Namespace, folder: str) -> None:
    import distributed

    src = os.path.join(folder, "in")
    t0 = time.perf_counter()
    make_dataset(src, args.rows, args.files)
    size = sum(os.path.getsize(os.path.join(src, f)) for f in os.listdir(src))
    print(f"dataset: {args.rows:,} rows in {args.files} Parquet files, {size / 2**20:.0f} MiB (written in {time.perf_counter() - t0:.1f} s)")
    orientation = [sys.executable, "-m", "orientation", "convert", "--from", "quat", "--to", "euler:ZYX", "-i", src, "--quiet"]
    with distributed.LocalCluster(
        n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, distributed.Client(cluster) as client:  # fmt: skip
        runs = {
            "pyarrow read+write": lambda out: [sys.executable, "-c", _READ_WRITE, src, out],
            "convert --engine local": lambda out: orientation + ["-o", out],
            f"convert --engine dask ({args.workers} workers)": lambda out: orientation + ["-o", out, "--engine", "dask", "--scheduler", cluster.scheduler_address],
        }
        samples: dict[str, list[tuple[float, float, int, int]]] = {name: [] for name in runs}
        names = list(runs)
        # a first dask run loads the kernels into the workers, as a long-lived cluster has them
        warm = os.path.join(folder, "warm")
        subprocess.run(runs[names[2]](warm), check=True)
        shutil.rmtree(warm)
        for turn in range(args.repeats):
            for name in names if turn % 2 == 0 else reversed(names):
                out = os.path.join(folder, "out")
                shutil.rmtree(out, ignore_errors=True)
                before = sum(client.run(_worker_cpu).values())
                with _Peak(client) as peak:
                    wall, cpu, rss = _timed(runs[name](out))
                if "dask" in name:  # the workers' CPU time too, not only the command's
                    cpu += sum(client.run(_worker_cpu).values()) - before
                samples[name].append((wall, cpu, rss, peak.peak if "dask" in name else 0))
                shutil.rmtree(out, ignore_errors=True)
        from orientation.dask import kernel_counts

        counts = client.run(kernel_counts)
        tasks = (len(samples[names[2]]) + 1) * args.files  # the runs and the warm-up
        print(
            f"kernels of each worker after {tasks} part tasks in all: "
            + "; ".join(f"compiled {c['compiled']}, loaded from the cache {c['from_cache']}" for c in counts.values())
        )
    print(f"{'':34s} {'wall s':>8s} {'rows/s':>10s} {'CPU s':>8s} {'rows/CPU s':>11s} {'peak RSS':>9s} {'per worker':>11s}")
    base = statistics.median(s[0] for s in samples[names[0]])
    local = statistics.median(s[0] for s in samples[names[1]])
    for name in names:
        wall = statistics.median(s[0] for s in samples[name])
        rss = max(s[2] for s in samples[name]) / 2**20
        worker = max(s[3] for s in samples[name]) / 2**20
        cpu = statistics.median(s[1] for s in samples[name])
        print(
            f"{name:34s} {wall:8.2f} {args.rows / wall:10.3g} {cpu:8.2f} {args.rows / cpu:11.3g} {rss:8.0f}M"
            + (f" {worker:10.0f}M" if worker else "")
        )
    dask_wall = statistics.median(s[0] for s in samples[names[2]])
    cpu_local = statistics.median(s[1] for s in samples[names[1]])
    cpu_dask = statistics.median(s[1] for s in samples[names[2]])
    print(
        f"dask / read+write (wall): {dask_wall / base:.2f}x (goal 1.3x);  dask per-core throughput / local: "
        f"{local / (dask_wall * args.workers):.0%} by wall time x cores, {cpu_local / cpu_dask:.0%} by CPU time "
        f"(goal 80%);  part size {args.rows // args.files:,} rows, dataset {args.rows:,} rows"
    )


def polars_bench(rows: int, repeats: int) -> None:
    import polars as pl

    import orientation.polars  # noqa: F401  (registers the namespace)
    from orientation.functional import euler_from_quat, quat_normalize

    rng = np.random.default_rng(1)
    q = rng.standard_normal((rows, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    df = pl.DataFrame({"q": q}, schema={"q": pl.Array(pl.Float64, 4)}).with_columns(
        pl.col("q").arr.get(j).alias(c) for j, c in enumerate(("qw", "qx", "qy", "qz"))
    )
    w, x, y, z = (pl.col(c) for c in ("qw", "qx", "qy", "qz"))
    by_hand = [
        pl.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)).alias("ZYX_1"),
        (2 * (w * y - x * z)).clip(-1, 1).arcsin().alias("ZYX_2"),
        pl.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)).alias("ZYX_3"),
    ]
    fns = {
        "numpy euler_from_quat": lambda: euler_from_quat(q, "ZYX"),
        "numpy normalise, then euler": lambda: euler_from_quat(quat_normalize(q), "ZYX"),
        "polars .orientation.to_euler": lambda: df.select(pl.col("q").orientation.to_euler("ZYX")),
        "  ... output='array'": lambda: df.select(pl.col("q").orientation.to_euler("ZYX", output="array")),
        "  ... from 4 columns (a struct)": lambda: df.select(pl.struct(w, x, y, z).orientation.to_euler("ZYX")),
        "polars by hand (atan2, asin)": lambda: df.select(by_hand),
        "whole batch, then fields": lambda: _whole_batch(df["q"]),
    }
    for fn in fns.values():
        fn()
    samples = _interleaved(fns, max(repeats, 5))
    wall = {name: statistics.median(t for t, _ in s) for name, s in samples.items()}
    cpu = {name: statistics.median(t for _, t in s) for name, s in samples.items()}
    # to_euler from "quat" normalises its input, as every reader of quaternions here does:
    # "normalise, then euler" is the same numbers through numpy, the reference
    ref = "numpy normalise, then euler"
    print(
        f"\nPolars, {rows:,} rows quat -> ZYX, medians of {max(repeats, 5)} interleaved samples; x: / {ref}; "
        "CPU time is the process's, all threads (less sensitive to the machine's other work)"
    )
    print(f"  {'':32s} {'wall ms':>9s} {'x':>6s} {'CPU ms':>9s} {'x':>6s} {'rows/s':>10s}")
    for name in fns:
        print(
            f"  {name:32s} {wall[name] * 1e3:9.1f} {wall[name] / wall[ref]:5.2f}x {cpu[name] * 1e3:9.1f} "
            f"{cpu[name] / cpu[ref]:5.2f}x {rows / wall[name]:10.3g}"
        )


def _whole_batch(series):
    """The struct of Euler angles as to_euler made it before it went block by block: all rows
    at once (an (n, 4) array of unit quaternions in between), then one transposed copy into
    the fields."""
    import polars as pl
    import pyarrow as pa

    from orientation.functional import euler_from_quat, quat_normalize

    e = euler_from_quat(quat_normalize(series.to_numpy()), "ZYX")
    fields = [pa.array(c) for c in np.ascontiguousarray(e.T)]
    return pl.Series(series.name, pa.StructArray.from_arrays(fields, names=["ZYX_1", "ZYX_2", "ZYX_3"]))


def _interleaved(fns: dict, repeats: int) -> dict[str, list[tuple[float, float]]]:
    """Wall and CPU seconds of one call of each function, in turns (then the reverse order)."""
    import gc

    samples: dict[str, list[tuple[float, float]]] = {name: [] for name in fns}
    names = list(fns)
    gc.collect()
    gc.disable()
    try:
        for turn in range(repeats):
            for name in names if turn % 2 == 0 else reversed(names):
                wall, cpu = time.perf_counter(), time.process_time()
                fns[name]()
                samples[name].append((time.perf_counter() - wall, time.process_time() - cpu))
    finally:
        gc.enable()
    return samples


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=100_000_000)
    parser.add_argument("--files", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--polars-rows", type=int, default=10_000_000)
    parser.add_argument("--dir")
    args = parser.parse_args(argv)
    print(f"machine: {os.cpu_count()} cores, shared with other work")
    if args.rows:
        root = args.dir or tempfile.mkdtemp(prefix="orientation-dataset-", dir="/dev/shm" if os.path.isdir("/dev/shm") else None)
        try:
            dataset(args, root)
        finally:
            if not args.dir:
                shutil.rmtree(root, ignore_errors=True)
    if args.polars_rows:
        polars_bench(args.polars_rows, args.repeats)


if __name__ == "__main__":
    main()
