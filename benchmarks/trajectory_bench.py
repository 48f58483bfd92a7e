"""``python -m benchmarks.trajectory_bench``: a TUM trajectory converted to KITTI by the command,
against reading and writing the same files without it.

Writes a TUM file of random poses (10 million by default: ``--poses N``) in a temporary
folder (in /dev/shm where there is one), then times, each as a fresh process, in turns
(``--repeats R``, medians):

* ``read + write``: the fastest plain reading and writing found, ``pyarrow.csv`` streaming
  the TUM file in (space-separated, the header line skipped) and writing 12 of its
  columns per line, space-separated, with no maths in between: the file traffic of the
  conversion. (Measured once at 10^6 poses: pandas' C parser reads the file about as fast,
  0.54 s against 0.66 s, with its default float parser, which does not round every
  number correctly; its ``to_csv`` writes 10x slower, 17.8 s against 1.8 s; ``np.loadtxt``
  reads 5x slower, 3.2 s.)
* ``orientation convert --from tum --to kitti IN OUT``.

It prints poses per second, CPU time (all threads), peak memory, and the conversion's
time over the plain reading and writing; the issue's target is below 1.20x. The
command's first 10 000 poses are checked against the library's (orientation.trajectory
reading the TUM file, RigidTransform's matrices) bit for bit.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from .cli_bench import TARGET, measure

_IO = """
import sys, pyarrow.csv as pc
src, dst = sys.argv[1], sys.argv[2]
reader = pc.open_csv(src, read_options=pc.ReadOptions(skip_rows=1, autogenerate_column_names=True),
                     parse_options=pc.ParseOptions(delimiter=" "))
writer = None
options = pc.WriteOptions(include_header=False, delimiter=" ", quoting_style="none")
import pyarrow as pa
for batch in reader:
    cols = [batch.column(1 + i % 7) for i in range(12)]
    out = pa.RecordBatch.from_arrays(cols, names=[f"c{i}" for i in range(12)])
    if writer is None:
        writer = pc.CSVWriter(dst, out.schema, write_options=options)
    writer.write_batch(out)
writer.close()
"""


def make_tum(path: str, poses: int, seed: int = 0) -> None:
    """``poses`` random poses at 100 Hz from 1.4e9 s, written in blocks by orientation.trajectory."""
    from orientation import RigidTransform, trajectory

    rng = np.random.default_rng(seed)
    step = 1_000_000

    def blocks():
        for start in range(0, poses, step):
            m = min(step, poses - start)
            yield 1.4e9 + (start + np.arange(m)) * 0.01, RigidTransform.random(m, rng=rng, translation_scale=10.0)

    trajectory.write_tum(path, None, blocks())


def check(src: str, dst: str, poses: int = 10_000) -> None:
    """The command's first lines are the library's matrices, bit for bit."""
    from orientation import trajectory

    with open(src) as f:
        head = "".join(next(f) for _ in range(poses + 1))
    with open(dst) as f:
        got = np.array([[float(x) for x in next(f).split()] for _ in range(poses)])
    import io

    _, p = trajectory.read_tum(io.StringIO(head))
    if not np.array_equal(got, p.as_matrix()[:, :3, :].reshape(-1, 12)):
        raise SystemExit("tum -> kitti: the output differs from the library's matrices")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=10_000_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--dir", default=None)
    args = parser.parse_args(argv)
    ram = "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) else None
    if args.dir:
        os.makedirs(args.dir, exist_ok=True)
    with contextlib.nullcontext(args.dir) if args.dir else tempfile.TemporaryDirectory(dir=ram) as folder:
        return _run(folder, args.poses, args.repeats)


def _run(folder: str, poses: int, repeats: int) -> int:
    src, out = os.path.join(folder, "poses.tum"), os.path.join(folder, "poses.kitti")
    t0 = time.perf_counter()
    # in a process of its own: a child's peak memory counts what it shares with this one
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    make = f"import sys; sys.path.insert(0, {root!r}); from benchmarks.trajectory_bench import make_tum; make_tum(*sys.argv[1:2], {poses})"
    subprocess.run([sys.executable, "-c", make, src], check=True)
    print(f"{poses:,} poses, {os.path.getsize(src) / 2**20:,.0f} MiB of TUM written in {time.perf_counter() - t0:.1f} s")
    py = sys.executable
    convert = [py, "-m", "orientation", "convert", "--from", "tum", "--to", "kitti", src, out]
    subprocess.run(convert, check=True)  # compiles the kernels (or loads numba's cache) outside the timings
    runs = {"read + write (pyarrow.csv, 8 -> 12 columns)": [py, "-c", _IO, src, out], "convert tum -> kitti": convert}
    print(f"\n{'':44s} {'time':>8s} {'poses/s':>12s} {'CPU':>8s} {'peak RSS':>10s}")
    results = {}
    for name, (t, cpu, mem) in measure(runs, repeats).items():
        results[name] = (t, cpu)
        print(f"{name:44s} {t:7.2f}s {poses / t:12,.0f} {cpu:7.2f}s {mem:6.0f} MiB")
    subprocess.run(convert, check=True)
    check(src, out)
    (t, cpu), (t_io, cpu_io) = results["convert tum -> kitti"], results["read + write (pyarrow.csv, 8 -> 12 columns)"]
    met = t / t_io < TARGET
    print(f"\ntum -> kitti: {t / t_io:5.2f}x the plain reading and writing ({cpu / cpu_io:4.2f}x in CPU time; "
          f"target < {TARGET:.2f}x: {'met' if met else 'NOT met'}); machine shared, load {os.getloadavg()[0]:.1f}")  # fmt: skip
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
