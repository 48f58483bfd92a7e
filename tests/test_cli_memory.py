"""The command's peak memory is bounded by its chunks, not by the file's length.

Each input format is converted into each output format, at two lengths many chunks
long, each in a fresh process whose peak resident memory (``ru_maxrss`` of that child
alone) is compared: the longer file may not cost more than a small fixed margin. A
reader or writer that kept what it had read (as pyarrow's Parquet reader did with its
defaults, apache/arrow#39808) grows by tens of megabytes between the two lengths.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from orientation.cli.io import CHUNK_ROWS

pa = pytest.importorskip("pyarrow", reason="the Parquet and fast CSV paths need pyarrow")
import pyarrow.csv as pcsv  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

SHORT, LONG = 16 * CHUNK_ROWS, 48 * CHUNK_ROWS
"""Rows of the two inputs: 16 and 48 chunks (2.1 and 6.3 million rows). The allocators'
pools settle within the first few million rows: Parquet -> Parquet peaked at 181, 211
and 213 MiB for 1, 3.1 and 12.6 million rows (medians of 3 on a quiet machine; glibc's
malloc keeps freed pages in the command, ``keep_freed_pages``), so an input of a
million rows or less is not yet past them, and one noisy run could cross the margin."""
MARGIN_MIB = 32.0
"""What the longer file may add to the peak: run-to-run noise (about 15 MiB either way
on a shared machine), half the 64 MiB more numbers it holds."""
FORMATS = ["csv", "npy", "parquet"]


def _write(path: str, fmt: str, q: np.ndarray) -> None:
    if fmt == "npy":
        np.save(path, q)
        return
    table = pa.table({n: q[:, i] for i, n in enumerate(["qw", "qx", "qy", "qz"])})
    if fmt == "csv":
        pcsv.write_csv(table, path)
    else:
        pq.write_table(table, path)  # row groups of a million rows: many chunks each


# A child's peak (ru_maxrss) starts from its parent's when it is forked: a small
# launcher runs the command, so that the peak reported is the command's own.
_LAUNCH = """
import os, subprocess, sys
proc = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
err = proc.stderr.read()
_, status, usage = os.wait4(proc.pid, 0)
sys.stderr.buffer.write(err)
print(usage.ru_maxrss if status == 0 else -1)
"""
COMMAND = [sys.executable, "-m", "orientation", "convert", "--from", "quat", "--to", "euler:ZYX", "-q"]


def _peak_mib(args: list[str], stdin: object = None) -> float:
    """Peak resident memory of one run of the command, in MiB."""
    done = subprocess.run([sys.executable, "-c", _LAUNCH, *COMMAND, *args], stdin=stdin, capture_output=True, text=True)
    kib = int(done.stdout)
    assert kib > 0, done.stderr
    return kib / 1024.0


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, int], str]:
    folder = tmp_path_factory.mktemp("memory")
    q = np.random.default_rng(18).standard_normal((LONG, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    paths = {}
    for fmt in FORMATS:
        for n in (SHORT, LONG):
            paths[fmt, n] = str(folder / f"q{n}.{fmt}")
            _write(paths[fmt, n], fmt, q[:n])
    # the kernels compiled (or loaded) once before anything is measured
    _peak_mib(["-i", paths["npy", SHORT], "-o", str(folder / "warm.npy")])
    return paths


def _peaks(run: object, rounds: int = 3) -> tuple[float, float]:
    """The lowest peaks of the short and the long run (``run(n)`` measures one), over up to
    ``rounds`` pairs, ending early once the two are within the margin. On a loaded machine
    one run can peak higher than the others (threads scheduled otherwise, allocator pools
    left fuller); memory that grows with the file grows in every run, so the lowest peaks
    still differ by it."""
    short, long = run(SHORT), run(LONG)  # type: ignore[operator]
    for _ in range(rounds - 1):
        if long - short < MARGIN_MIB:
            break
        short, long = min(short, run(SHORT)), min(long, run(LONG))  # type: ignore[operator]
    return short, long


@pytest.mark.parametrize("out_fmt", FORMATS)
@pytest.mark.parametrize("in_fmt", FORMATS)
def test_peak_memory_does_not_grow_with_the_file(inputs, in_fmt: str, out_fmt: str, tmp_path) -> None:
    dst = str(tmp_path / f"out.{out_fmt}")
    short, long = _peaks(lambda n: _peak_mib(["-i", inputs[in_fmt, n], "-o", dst]))
    assert long - short < MARGIN_MIB, f"{in_fmt} -> {out_fmt}: {short:.0f} MiB for {SHORT} rows, {long:.0f} MiB for {LONG}"


def test_parquet_from_standard_input_is_bounded_too(inputs, tmp_path) -> None:
    """Parquet cannot be read without seeking: standard input is spooled to a file, not to memory."""
    dst = str(tmp_path / "out.npy")

    def run(n: int) -> float:
        with open(inputs["parquet", n], "rb") as f:
            peak = _peak_mib(["-i", "-", "--input-format", "parquet", "-o", dst], stdin=f)
        assert np.load(dst).shape == (n, 3)
        return peak

    peaks = _peaks(run)
    assert peaks[1] - peaks[0] < MARGIN_MIB, peaks
