"""The benchmarks as smoke tests: every operation with a scipy pair in the registry
(tests/registry.py) runs, and agrees with scipy.

No timing is asserted; the machine running the tests may be busy.
"""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks import cold_start
from benchmarks.__main__ import main
from benchmarks.ops import ALL_OPS, OPS, POSE_OPS, Inputs

from .conftest import EPS64

# Both libraries evaluate exact formulas in float64; a few dozen eps covers rounding
# in either (the largest seen is from_matrix, ~8 eps).
TOL = 64 * EPS64

_WXYZ = [3, 0, 1, 2]


def _same_quaternions(ours: np.ndarray, theirs: np.ndarray, tol: float = TOL) -> None:
    """Equal as rotations: ``q`` and ``-q`` are the same."""
    assert ours.shape == theirs.shape
    same = np.max(np.abs(ours - theirs), axis=-1)
    flipped = np.max(np.abs(ours + theirs), axis=-1)
    assert np.max(np.minimum(same, flipped)) <= tol


def _same_transforms(ours, theirs, tol: float) -> None:
    """Rigid transforms (or tuples of one and arrays) equal as 4x4 matrices, the arrays elementwise."""
    if isinstance(ours, tuple):
        assert isinstance(theirs, tuple) and len(ours) == len(theirs)
        _same_transforms(ours[0], theirs[0], tol)
        for a, b in zip(ours[1:], theirs[1:]):
            np.testing.assert_allclose(a, b, rtol=tol, atol=tol)
        return
    a, b = ours.as_matrix(), theirs.as_matrix()
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, rtol=tol, atol=tol * max(1.0, float(np.abs(b).max())))


@pytest.mark.parametrize("n", [1, 10])
@pytest.mark.parametrize("name", sorted(ALL_OPS))
def test_agrees_with_scipy(name, n, jit):
    entry = ALL_OPS[name]
    ours, theirs = entry.build(Inputs(n))
    a, b = ours(), theirs()
    if entry.result == "transform":
        _same_transforms(a, b, entry.tol)
    elif entry.result == "rotation":
        _same_quaternions(a.as_quat(), b.as_quat(scalar_first=True), entry.tol)
    elif entry.result == "dual_quat":
        _same_quaternions(a, b, entry.tol)
    elif entry.result == "quaternion":
        _same_quaternions(a, b[..., _WXYZ], entry.tol)
    else:
        assert np.shape(a) == np.shape(b)
        np.testing.assert_allclose(a, b, rtol=entry.tol, atol=entry.tol)


@pytest.mark.parametrize("n", [1, 10])
def test_inputs_have_the_batch_shape(n):
    inputs = Inputs(n)
    batch = () if n == 1 else (n,)
    assert inputs.quat.shape == batch + (4,)
    assert inputs.matrix.shape == batch + (3, 3)
    assert inputs.rotvec.shape == inputs.vectors.shape == batch + (3,)
    assert inputs.rotation.shape == batch


def test_every_entry_counts_its_traffic():
    for name, entry in ALL_OPS.items():
        assert entry.reads > 0 and entry.writes > 0, name


def test_harness_runs(capsys):
    assert main(["--sizes", "1", "10", "--repeats", "1", "--cold-runs", "0"]) == 0
    out = capsys.readouterr().out
    for name in OPS:
        assert name in out


def test_import_does_not_load_numba():
    after_import, after_single = cold_start.numba_imported()
    assert not after_import, "`import orientation` imported numba"
    assert not after_single, "converting a single rotation imported numba"


def test_pose_harness_runs(capsys):
    from benchmarks import pose_bench

    assert set(POSE_OPS) >= {"compose", "inv", "apply", "from_matrix", "as_exp_coords", "twist", "align_points"}
    pose_bench.main(["--sizes", "1", "10", "--repeats", "1", "--budget", "0"])
    out = capsys.readouterr().out
    for name in POSE_OPS:
        assert f"| {name} | 1 |" in out and f"| {name} | 10 |" in out


def test_cli_bench_columnar_pieces_run(tmp_path):
    """The columnar table's inputs, its pyarrow/numpy-only baseline and its check, on a small file."""
    pytest.importorskip("pyarrow", reason="the command's columnar benchmark reads and writes Parquet")
    import sys

    from benchmarks import cli_bench

    paths = cli_bench.make_columnar(str(tmp_path), 3000)
    for fin, fout in cli_bench.PAIRS:
        src, dst = paths["quat", fin], str(tmp_path / f"io.{fout}")
        wall, cpu, mem = cli_bench.timed([sys.executable, "-c", cli_bench._COLUMNAR, src, dst, "3"])
        assert wall > 0 and cpu > 0 and mem > 0
    out = str(tmp_path / "out.parquet")
    cli_bench.timed([sys.executable, "-m", "orientation", "convert", "--from", "matrix", "--to", "quat",
                     "-i", paths["matrix", "npy"], "-o", out, "-q"])  # fmt: skip
    cli_bench.check_columnar(paths["matrix", "npy"], out, "matrix", "quat")
    with pytest.raises(SystemExit):
        cli_bench.check_columnar(paths["quat", "npy"], out, "quat", "quat")  # other numbers: caught


def test_row_loops_bench_runs_and_finds_the_same_bits(capsys):
    from benchmarks import row_loops_bench

    assert row_loops_bench.main(["--sizes", "1000", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    for label in row_loops_bench.cases(1):
        assert label in out
    assert " NO " not in out


def test_tensor_benchmarks_run(capsys, monkeypatch):
    """The tensor tables (torch against its peers, jax.jit against jaxlie) print a row per
    operation at a tiny size, and the GPU script's CuPy table runs the same operations on
    arrays of another library (here array_api_strict's, standing in for CuPy's arrays
    with a device that has nothing to wait for: there is no GPU here)."""
    import types

    from benchmarks import tensor_bench, tensor_gpu_bench

    from .backends import available

    monkeypatch.setattr(tensor_bench, "REPEATS", 1)
    monkeypatch.setattr(tensor_bench, "BUDGET", 0.0)
    if available("torch"):
        tensor_bench.main(["--sizes", "8", "--dtypes", "float64", "--ops", "quat -> matrix"])
        out = capsys.readouterr().out
        for name in ("quat -> matrix",):
            assert out.count(name) == (2 + 2 * available("jax")), (name, out)
    if available("array_api_strict"):
        import array_api_strict as xs

        device = types.SimpleNamespace(synchronize=lambda: None)
        monkeypatch.setitem(__import__("sys").modules, "cupy",
                            types.SimpleNamespace(asarray=xs.asarray, ndarray=type(None),
                                                  cuda=types.SimpleNamespace(Device=lambda: device)))  # fmt: skip
        tensor_gpu_bench.run_cupy((8,), ("float32", "float64"))
        rows = [line for line in capsys.readouterr().out.splitlines() if line[:16].strip() in tensor_bench.OURS]
        assert all(line.endswith("s") for line in rows), rows  # a time
        assert len(rows) == 2 * len(tensor_bench.OURS), rows
