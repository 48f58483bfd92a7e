"""``python -m benchmarks.cli_bench``: the command line's speed on large CSV, ``.npy`` and Parquet files.

Writes a CSV of random unit quaternions (10 million rows by default) in a temporary
folder, then times, each as a fresh process:

* ``copy``: ``python -c`` reading that CSV with ``pyarrow.csv`` and writing it back;
* ``io ZYX`` / ``io matrix``: the same read, writing as many float columns as the
  conversion writes (3 or 9), without the maths: the conversion's own file traffic;
* ``orientation convert --from quat --to euler:ZYX`` and ``--to matrix``.

It prints rows per second, CPU time (all threads; steadier than the wall time on a
shared machine), peak memory (maximum resident set) of each process, and the
conversion's time over each baseline. The issue's target is a conversion within 20% of
the time needed merely to read and write the same file.

Then the columnar formats: for quaternions to ZYX angles, quaternions to matrices,
matrices to quaternions and ZYX angles to quaternions, each of Parquet -> Parquet,
``.npy`` -> ``.npy``, Parquet -> ``.npy`` and ``.npy`` -> Parquet, the command against
``python -c`` merely reading the input's columns and writing as many as the conversion
writes with pyarrow / numpy (:data:`_COLUMNAR`: the same chunks, the same Parquet
file layout: a row group per chunk, plain encoding), whole-process wall time, the
commands in interleaved turns, medians. Beside each ratio, both processes' CPU time and
the ``floor``: the least wall time the conversion could take on this machine's cores,
the reading-and-writing process's CPU time plus the conversion's own
(:func:`conversion_time`, one thread) spread over all of them, over that process's wall
time.

Then the command's start: ``orientation convert`` on a 10-row CSV against ``python -c
"import numpy, pyarrow"`` (fresh processes in turns, medians), and where its time goes,
package by package, from ``python -X importtime``.

Options: ``--rows N``, ``--repeats R`` (median of R runs, default 1), ``--dir PATH``
(keep the files there; by default a temporary folder in /dev/shm where it exists),
``--suite csv|columnar|start|all`` (default all), ``--start-runs N`` (default 15),
``--pairs parquet:parquet npy:npy`` (the columnar formats to time; default all four).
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


_COLUMNAR = """
import sys, numpy as np
src, dst, k_out = sys.argv[1], sys.argv[2], int(sys.argv[3])
rows = 1 << 17  # the command's chunk
if src.endswith(".npy"):
    f = open(src, "rb")
    fmt = np.lib.format
    read = fmt.read_array_header_1_0 if fmt.read_magic(f) == (1, 0) else fmt.read_array_header_2_0
    shape, _, dtype = read(f)
    k_in, n = int(np.prod(shape[1:])), shape[0]
    def chunks():  # (m, k_in) arrays
        for start in range(0, n, rows):
            m = min(rows, n - start)
            a = np.empty((m, k_in))
            f.readinto(memoryview(a).cast("B"))
            yield a
else:
    import pyarrow.parquet as pq
    pf = pq.ParquetFile(src, pre_buffer=False, buffer_size=1 << 20)
    def chunks():  # record batches
        yield from pf.iter_batches(batch_size=rows)
if dst.endswith(".npy"):
    out = open(dst, "wb")
    np.lib.format.write_array_header_1_0(out, {"descr": "<f8", "fortran_order": False, "shape": (0, k_out)})
    for a in chunks():
        if not isinstance(a, np.ndarray):
            a = np.column_stack([c.to_numpy() for c in a.columns])
        out.write(np.ascontiguousarray(a[:, [j % a.shape[1] for j in range(k_out)]]).data.cast("B"))
    out.close()
else:
    import pyarrow as pa, pyarrow.parquet as pq
    schema = pa.schema([(f"c{j}", pa.float64()) for j in range(k_out)])
    with pq.ParquetWriter(dst, schema, use_dictionary=False) as writer:
        for a in chunks():
            if isinstance(a, np.ndarray):
                cols = [np.ascontiguousarray(a[:, j % a.shape[1]]) for j in range(k_out)]
                arrays = [pa.Array.from_buffers(pa.float64(), len(c), [None, pa.py_buffer(c)]) for c in cols]
            else:
                arrays = [a.column(j % a.num_columns) for j in range(k_out)]
            writer.write_table(pa.Table.from_arrays(arrays, schema=schema))
"""
"""Reading a file's columns and writing ``k_out`` of them (column ``j % k`` of the input's ``k``)."""

CONVERSIONS = {
    # name: (--from, --to, columns read, columns written)
    "quat -> ZYX": ("quat", "euler:ZYX", 4, 3),
    "quat -> matrix": ("quat", "matrix", 4, 9),
    "matrix -> quat": ("matrix", "quat", 9, 4),
    "ZYX -> quat": ("euler:ZYX", "quat", 3, 4),
}
PAIRS = [("parquet", "parquet"), ("npy", "npy"), ("parquet", "npy"), ("npy", "parquet")]


def make_columnar(folder: str, rows: int, seed: int = 1) -> dict[tuple[str, str], str]:
    """Files of ``rows`` quaternions, matrices and ZYX angles, as ``.npy`` and Parquet: ``{(rep, fmt): path}``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from orientation import ops
    from orientation.cli.representations import lookup

    rng = np.random.default_rng(seed)
    paths, writers, files = {}, {}, {}
    reps = {"quat": lookup("quat"), "matrix": lookup("matrix"), "euler:ZYX": lookup("euler:ZYX")}
    for name, rep in reps.items():
        for fmt in ("npy", "parquet"):
            paths[name, fmt] = os.path.join(folder, f"{name.replace(':', '_')}.{fmt}")
        schema = pa.schema([(c, pa.float64()) for c in rep.columns])
        writers[name] = pq.ParquetWriter(paths[name, "parquet"], schema, use_dictionary=False)
        files[name] = np.lib.format.open_memmap(paths[name, "npy"], "w+", np.float64, (rows, rep.width))
    for start in range(0, rows, 1_000_000):
        m = min(1_000_000, rows - start)
        q = ops.quat_normalize(rng.standard_normal((m, 4)))
        blocks = {
            "quat": q,
            "matrix": ops.matrix_from_quat(q).reshape(m, 9),
            "euler:ZYX": rng.uniform(-3.0, 3.0, (m, 3)) * [1.0, 0.5, 1.0],
        }
        for name, block in blocks.items():
            files[name][start : start + m] = block
            writers[name].write_table(pa.Table.from_arrays(list(block.T), schema=writers[name].schema))
    for name in reps:
        writers[name].close()
        files[name].flush()
        del files[name]
    return paths


def _head(path: str, rows: int) -> np.ndarray:
    if path.endswith(".npy"):
        a = np.load(path, mmap_mode="r")
        return np.array(a[:rows]).reshape(min(rows, len(a)), -1)
    import pyarrow.parquet as pq

    batch = next(pq.ParquetFile(path).iter_batches(batch_size=rows))
    return np.column_stack([c.to_numpy() for c in batch.columns])


def check_columnar(src: str, dst: str, source: str, target: str, rows: int = 10_000) -> None:
    """The first ``rows`` results equal the library's, bit for bit."""
    from orientation.cli.representations import lookup

    a, b = lookup(source), lookup(target)
    values = _head(src, rows)
    want = b.from_quat(a.to_quat(values, False), False).reshape(len(values), -1)
    if not np.array_equal(_head(dst, rows), want):
        raise SystemExit(f"{source} -> {target} ({src} -> {dst}): the output differs from the library's")


def conversion_time(path: str, source: str, target: str, rows: int = 1 << 17, repeats: int = 3) -> float:
    """Seconds one thread takes to convert the rows of the ``.npy`` file at ``path`` as
    the command does, chunk by chunk (``rows``), without reading or writing: the best
    of ``repeats`` passes over chunks already in memory. The command also checks its
    input, so this is a lower bound on its own work."""
    from orientation.cli.representations import lookup

    a, b = lookup(source), lookup(target)
    data = np.load(path, mmap_mode="r")
    best = float("inf")
    for _ in range(repeats):
        total = 0.0
        for start in range(0, len(data), rows):
            chunk = np.array(data[start : start + rows]).reshape(-1, a.width)
            t0 = time.perf_counter()
            q = a.to_quat(chunk, False)
            b.counted(q, False) if b.counted is not None else b.from_quat(q, False)
            total += time.perf_counter() - t0
        best = min(best, total)
    return best


def columnar(folder: str, rows: int, repeats: int, pairs: list[tuple[str, str]] = PAIRS) -> bool:
    """The table of the columnar formats; whether every conversion is within :data:`TARGET`."""
    py = sys.executable
    t0 = time.perf_counter()
    paths = make_columnar(folder, rows)
    print(f"\n{rows:,} rows of quaternions, matrices and ZYX angles as .npy and Parquet, "
          f"written in {time.perf_counter() - t0:.1f} s")  # fmt: skip
    runs, cases = {}, []
    for name, (source, target, _, k_out) in CONVERSIONS.items():
        for fin, fout in pairs:
            src, dst = paths[source, fin], os.path.join(folder, f"out.{fout}")
            label = f"{name}, {fin} -> {fout}"
            runs[label] = [py, "-m", "orientation", "convert", "--from", source, "--to", target, "-i", src, "-o", dst, "-q"]
            runs[f"  io {label}"] = [py, "-c", _COLUMNAR, src, dst, str(k_out)]
            cases.append((label, source, target, src, dst))
    # compiled kernels loaded once (or compiled) before any timing
    for label, *_ in cases[:: len(pairs)]:
        subprocess.run(runs[label], check=True)
    got = measure(runs, repeats)
    cores = len(os.sched_getaffinity(0))
    kernel = {name: conversion_time(paths[source, "npy"], source, target) for name, (source, target, *_) in CONVERSIONS.items()}
    print(f"\n{'':38s} {'command':>8s} {'io only':>8s} {'ratio':>7s} {'floor':>7s} {'CPU':>7s} {'io CPU':>7s} {'peak RSS':>9s} {'io':>8s}")
    ok = True
    for label, *_ in cases:
        (t, cpu, mem), (t_io, cpu_io, mem_io) = got[label], got[f"  io {label}"]
        floor = max(t_io, (cpu_io + kernel[label.split(",")[0]]) / cores)
        ok &= t / t_io < TARGET
        print(f"{label:38s} {t:7.2f}s {t_io:7.2f}s {t / t_io:6.2f}x {floor / t_io:6.2f}x {cpu:6.2f}s {cpu_io:6.2f}s"
              f" {mem:5.0f} MiB {mem_io:4.0f} MiB")  # fmt: skip
    print(f"(target < {TARGET:.2f}x: {'met' if ok else 'NOT met'}; medians of {repeats}, in turns, on a shared machine)")
    print(f"floor: the least wall time the conversion can take on {cores} cores, over io only's: io only's CPU time"
          f" and the conversion's own (below) spread over all cores, or io only's wall time if longer")  # fmt: skip
    for name, t_k in kernel.items():
        print(f"  conversion alone, {name:16s} {t_k:6.2f}s ({t_k / rows * 1e9:5.1f} ns a row, one thread, the command's chunks)")
    for label, source, target, src, dst in cases:
        subprocess.run(runs[label], check=True)
        check_columnar(src, dst, source, target)
    for path in [*paths.values(), *(os.path.join(folder, f"out.{f}") for f in ("npy", "parquet"))]:
        if os.path.exists(path):
            os.unlink(path)
    return ok


def start(folder: str, runs: int) -> None:
    """The command's start on a 10-row CSV, against importing numpy and pyarrow; its imports by package."""
    src, dst = os.path.join(folder, "ten.csv"), os.path.join(folder, "ten-out.csv")
    with open(src, "w") as f:
        f.write("qw,qx,qy,qz\n" + "1,0,0,0\n" * 10)
    py = sys.executable
    command = [py, "-m", "orientation", "convert", "--from", "quat", "--to", "euler:ZYX", "-i", src, "-o", dst, "-q"]
    cmds = {
        "python -c pass": [py, "-c", "pass"],
        'python -c "import numpy, pyarrow"': [py, "-c", "import numpy, pyarrow"],
        "orientation convert, 10-row CSV": command,
    }
    for cmd in cmds.values():
        subprocess.run(cmd, check=True)
    walls: dict[str, list[float]] = {name: [] for name in cmds}
    for turn in range(runs):
        for name in list(cmds) if turn % 2 == 0 else reversed(list(cmds)):
            t0 = time.perf_counter()
            subprocess.run(cmds[name], check=True)
            walls[name].append(time.perf_counter() - t0)
    print(f"\nThe command's start (median wall time of {runs} fresh processes, in turns, shared machine)")
    med = {name: statistics.median(w) for name, w in walls.items()}
    for name, t in med.items():
        print(f"{name:38s} {t * 1e3:7.0f} ms")
    base = med['python -c "import numpy, pyarrow"']
    print(f"{'the command / numpy and pyarrow':38s} {med['orientation convert, 10-row CSV'] / base:7.2f}x")
    # where it goes: the import time of each module itself (not of what it imports), by top-level package
    err = subprocess.run([py, "-X", "importtime", *command[1:]], capture_output=True, text=True, check=True).stderr
    total: dict[str, float] = {}
    for line in err.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[0].split(":")[-1].strip().isdigit():
            name = parts[2].strip().split(".")[0]
            total[name] = total.get(name, 0.0) + int(parts[0].split(":")[-1]) / 1e3
    print(f"imports (python -X importtime, one run, by top-level package): {sum(total.values()):.0f} ms in all")
    print("  " + ", ".join(f"{n} {t:.0f} ms" for n, t in sorted(total.items(), key=lambda kv: -kv[1]) if t >= 2.0))
    for path in (src, dst):
        os.unlink(path)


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


_LAUNCH = """
import os, subprocess, sys, time
t0 = time.perf_counter()
proc = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL)
_, status, usage = os.wait4(proc.pid, 0)
print(time.perf_counter() - t0, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0, status)
"""
"""Runs a command and reports its wall time, CPU time and peak memory: a child's peak
(``ru_maxrss``) starts from its parent's, and this small launcher is the parent."""


def timed(cmd: list[str]) -> tuple[float, float, float]:
    """Wall time (s), CPU time (s, all threads) and peak resident memory (MiB) of one process."""
    wall, cpu, mem, status = subprocess.run(
        [sys.executable, "-c", _LAUNCH, *cmd], capture_output=True, text=True, check=True
    ).stdout.split()
    if status != "0":
        raise SystemExit(f"failed ({status}): {' '.join(cmd)}")
    return float(wall), float(cpu), float(mem)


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
    parser.add_argument("--suite", choices=["csv", "columnar", "start", "all"], default="all")
    parser.add_argument("--start-runs", type=int, default=15)
    parser.add_argument("--pairs", nargs="+", default=[f"{a}:{b}" for a, b in PAIRS], metavar="IN:OUT",
                        help="the columnar suite's formats, e.g. parquet:parquet npy:npy (default: all four)")
    args = parser.parse_args(argv)
    pairs = [tuple(p.split(":")) for p in args.pairs]
    if any(p not in PAIRS for p in pairs):
        parser.error(f"expected --pairs among {' '.join(f'{a}:{b}' for a, b in PAIRS)}, got {' '.join(args.pairs)}")
    # on a RAM disk where there is one: the disk's write-back of a gigabyte or two
    # otherwise varies the wall times by 20%, more than the conversion costs
    ram = "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) else None
    folder = args.dir or tempfile.mkdtemp(prefix="orientation-cli-bench-", dir=ram)
    os.makedirs(folder, exist_ok=True)
    ok = True
    if args.suite in ("csv", "all"):
        ok &= csv_suite(folder, args.rows, args.repeats)
    if args.suite in ("columnar", "all"):
        ok &= columnar(folder, args.rows, args.repeats, pairs)
    if args.suite in ("start", "all"):
        start(folder, args.start_runs)
    if not args.dir:
        os.rmdir(folder)
    return 0 if ok else 1


def csv_suite(folder: str, rows: int, repeats: int) -> bool:
    """The CSV table; whether both conversions are within :data:`TARGET`."""
    src = os.path.join(folder, "quats.csv")
    out = os.path.join(folder, "out.csv")
    t0 = time.perf_counter()
    make_csv(src, rows)
    print(f"{rows:,} rows, {os.path.getsize(src) / 2**20:,.0f} MiB of CSV written in {time.perf_counter() - t0:.1f} s")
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
    for name, (t, cpu, mem) in measure(runs, repeats).items():
        results[name] = (t, cpu)
        print(f"{name:38s} {t:7.2f}s {rows / t:12,.0f} {cpu:7.2f}s {mem:6.0f} MiB")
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
    for name in (src, out):
        os.unlink(name)
    return ok


if __name__ == "__main__":
    sys.exit(main())
