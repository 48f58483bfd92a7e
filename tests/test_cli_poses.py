"""Poses on the command line (orientation.cli.poses): trajectory files converted between TUM,
KITTI and EuRoC against evo's readers and orientation.trajectory, pose representations in
generic columns against RigidTransform, --apply-transform against its products, bad lines
named, nothing half-written. Run in-process through ``main`` (seconds, not a process each)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from orientation import RigidTransform, conventions, trajectory
from orientation.cli import main

from .conftest import EPS64
from .test_cli import run

pa = pytest.importorskip("pyarrow", reason="pyarrow is not installed (the test extra has it)")
import pyarrow.csv as pcsv  # noqa: E402

fi = pytest.importorskip("evo.tools.file_interface", reason="evo is not installed (the test extra has it)")

N = 120
TOL = 8 * EPS64


def cli(capsys, *args):
    """``(status, stdout, stderr)`` of one run of the command."""
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def ok(capsys, *args):
    status, out, err = cli(capsys, *args)
    assert status == 0, err
    return out


def fails(capsys, *args):
    status, out, err = cli(capsys, *args)
    assert status == 2, (status, err)
    assert err.count("\n") == 1 and err.startswith("orientation: error: "), err
    return err


def _same(a, b, tol=TOL):
    return bool(a.approx_equal(b, tol, translation_atol=tol, translation_rtol=tol).all())


@pytest.fixture
def traj(tmp_path, rng):
    """A TUM file of N random poses, its times and poses."""
    times = 1.4e9 + np.cumsum(rng.uniform(0.01, 0.05, N))
    poses = RigidTransform.random(N, rng=rng, translation_scale=5.0)
    path = tmp_path / "in.tum"
    trajectory.write_tum(path, times, poses)
    return path, times, poses


def _write(fmt, path, times, poses):
    if fmt == "tum":
        trajectory.write_tum(path, times, poses)
    elif fmt == "kitti":
        trajectory.write_kitti(path, poses)
    else:
        trajectory.write_euroc(path, np.rint(times * 1e9).astype(np.int64), poses)


def _read(fmt, path):
    if fmt == "tum":
        return trajectory.read_tum(path)
    if fmt == "kitti":
        return None, trajectory.read_kitti(path)
    stamps, poses, _ = trajectory.read_euroc(path)
    return stamps / 1e9, poses


def _evo(path, fmt):
    """The poses as evo reads them (4x4 matrices) and its times (None for KITTI)."""
    if fmt == "kitti":
        return None, np.array(fi.read_kitti_poses_file(str(path)).poses_se3)
    if fmt == "tum":
        t = fi.read_tum_trajectory_file(str(path))
    else:
        t = fi.read_euroc_csv_trajectory(str(path))
    return t.timestamps, np.array(t.poses_se3)


@pytest.mark.parametrize("src", ["tum", "kitti", "euroc"])
@pytest.mark.parametrize("dst", ["tum", "kitti", "euroc"])
def test_every_pair_of_trajectory_formats(src, dst, traj, tmp_path, capsys):
    _, times, poses = traj
    a, b = tmp_path / f"a.{src}", tmp_path / f"b.{dst}"
    _write(src, a, times, poses)
    if src == "kitti" and dst != "kitti":
        err = fails(capsys, "convert", "--from", src, "--to", dst, a, b)
        assert "needs a time for every pose" in err and not b.exists()
        return
    ok(capsys, "convert", "--from", src, "--to", dst, a, b)
    t, p = _read(dst, b)
    assert _same(p, poses)
    t_evo, m_evo = _evo(b, dst)
    assert np.allclose(m_evo, poses.as_matrix(), rtol=0, atol=TOL * 5)
    if dst != "kitti":
        # EuRoC keeps integer nanoseconds: seconds through them are rounded to the ns, and
        # back to the float of that many ns (within a float's spacing at 1.4e9 s, 2.4e-7)
        ulp = 0 if "euroc" not in (src, dst) else np.spacing(times)
        assert (np.abs(t - times) <= ulp).all()
        assert (np.abs(t_evo - t) <= (np.spacing(t) if dst == "euroc" else 0)).all()


def test_tum_to_kitti_with_options_and_stdout(traj, tmp_path, capsys):
    path, _, poses = traj
    out = tmp_path / "k.txt"
    ok(capsys, "convert", "--from", "tum", "--to", "kitti", "-i", path, "-o", out)
    proc = run("convert", "--from", "tum", "--to", "kitti", str(path))  # no OUT: standard output (a real one)
    assert proc.returncode == 0 and proc.stdout.decode() == out.read_text()
    piped = tmp_path / "piped.txt"
    proc = run("convert", "--from", "tum", "--to", "kitti", "-", str(piped), stdin=path.read_bytes())
    assert proc.returncode == 0 and piped.read_text() == out.read_text()
    assert "keep every number" in fails(capsys, "convert", "--from", "tum", "--to", "kitti", path, out, "--precision", "3")
    assert _same(trajectory.read_kitti(out), poses)


@pytest.mark.parametrize(
    "fmt, line, message",
    [
        ("tum", "2.5 4 5 6 0 0 1", r"line 3: expected 8 numbers \(timestamp tx ty tz qx qy qz qw\), got 7"),
        ("tum", "2.5 4 5 6 0 0 1 0 9", r"line 3: expected 8 numbers .*got 9"),
        ("kitti", " ".join(["1", "0", "0", "0", "0", "1", "0", "0", "0", "0", "1"]), "line 3: expected 12 numbers .*got 11"),
        ("kitti", " ".join(["1", "0", "0", "0", "0", "1", "0", "0", "0", "0", "1", "0", "7"]), "line 3: expected 12 numbers .*got 13"),
        ("tum", "2.5 4 5 nan 0 0 1 0", "line 3: expected finite numbers"),
        ("kitti", "2 0 0 0 0 1 0 0 0 0 1 0", "line 3: expected a rotation"),
    ],
)
def test_bad_lines_are_named_and_nothing_is_written(fmt, line, message, tmp_path, capsys):
    good = "1.5 1 2 3 0 0 0 1" if fmt == "tum" else "1 0 0 1 0 1 0 2 0 0 1 3"
    src = tmp_path / "bad.txt"
    src.write_text(("# header\n" if fmt == "tum" else "") + good + "\n" + ("" if fmt == "tum" else good + "\n") + line + "\n")
    new, old = tmp_path / "new.txt", tmp_path / "old.txt"
    old.write_text("old contents\n")
    for out in (new, old):
        err = fails(capsys, "convert", "--from", fmt, "--to", "euroc" if fmt == "tum" else "kitti", src, out)
        assert str(src) in err
        assert __import__("re").search(message, err), err
    assert not new.exists() and old.read_text() == "old contents\n"
    assert sorted(os.listdir(tmp_path)) == ["bad.txt", "old.txt"]  # no temporary file left


def test_the_input_is_not_overwritten(traj, capsys):
    path, _, _ = traj
    before, (times, read) = path.read_bytes(), trajectory.read_tum(path)
    err = fails(capsys, "convert", "--from", "tum", "--to", "tum", path, path)
    assert "it is the input" in err and path.read_bytes() == before
    ok(capsys, "convert", "--from", "tum", "--to", "tum", "-i", path, "--in-place", "--apply-transform", "1 2 3 1 0 0 0")
    t, p = trajectory.read_tum(path)  # a pure translation on the left adds to every position
    assert np.array_equal(t, times) and np.array_equal(p.translation, read.translation + [1.0, 2.0, 3.0])


# -- pose representations in generic columns -------------------------------------------------

REPS = {
    "pose:quat": lambda p: np.column_stack([p.translation, p.rotation.as_quat()]),
    "pose:quat:xyzw": lambda p: np.column_stack([p.translation, p.rotation.as_quat(scalar_first=False)]),
    "pose:euler:ZYX": lambda p: np.column_stack([p.translation, p.rotation.as_euler("ZYX")]),
    "pose:rotvec": lambda p: np.column_stack([p.translation, p.rotation.as_rotvec()]),
    "matrix4x4": lambda p: p.as_matrix().reshape(-1, 16),
    "matrix3x4": lambda p: p.as_matrix()[:, :3].reshape(-1, 12),
    "dual-quat": lambda p: p.as_dual_quat(),
    "dual-quat:xyzw": lambda p: p.as_dual_quat(scalar_first=False),
    "twist": lambda p: p.as_exp_coords(),
}


def _table(path):
    t = pcsv.read_csv(path)
    return t.column_names, np.column_stack([c.to_numpy() for c in t.columns])


@pytest.mark.parametrize("rep", list(REPS))
def test_pose_representations_against_rigid_transform(rep, traj, tmp_path, capsys):
    path, times, poses = traj
    csv, back = tmp_path / "p.csv", tmp_path / "back.tum"
    ok(capsys, "convert", "--from", "tum", "--to", rep, "-i", path, "-o", csv)
    names, values = _table(csv)
    assert names[0] == "timestamp" and np.array_equal(values[:, 0], times)
    read = trajectory.read_tum(path)[1]  # the quaternions as read (renormalised)
    assert np.allclose(values[:, 1:], REPS[rep](read), rtol=0, atol=TOL * 10)
    ok(capsys, "convert", "--from", rep, "--to", "tum", "-i", csv, "-o", back)
    t, p = trajectory.read_tum(back)
    assert np.array_equal(t, times) and _same(p, poses, 64 * EPS64)


def test_columns_pass_through_and_npy_and_parquet(traj, tmp_path, capsys):
    import pyarrow.parquet as pq

    path, _, poses = traj
    csv, npy, parquet = tmp_path / "p.csv", tmp_path / "m.npy", tmp_path / "d.parquet"
    ok(capsys, "convert", "--from", "tum", "--to", "pose:quat", "-i", path, "-o", csv)
    ok(capsys, "convert", "--from", "pose:quat", "--to", "matrix4x4", "-i", csv, "-o", npy)
    ok(capsys, "convert", "--from", "pose:quat", "--to", "dual-quat,twist", "-i", csv, "-o", parquet)
    m = np.load(npy)
    assert m.shape == (N, 4, 4) and np.allclose(m, poses.as_matrix(), rtol=0, atol=TOL * 10)
    table = pq.read_table(parquet)
    assert table.column_names[0] == "timestamp" and table.num_columns == 1 + 8 + 6


def test_gimbal_lock_is_one_warning_line(tmp_path, capsys):
    path, out = tmp_path / "lock.tum", tmp_path / "lock.csv"
    half = float(np.sqrt(0.5))  # 90 degrees about y: pitch at the lock of ZYX
    path.write_text(f"0 1 2 3 0 {half!r} 0 {half!r}\n1 1 2 3 0 0 0 1\n")
    status, _, err = cli(capsys, "convert", "--from", "tum", "--to", "pose:euler:ZYX", "-i", path, "-o", out)
    assert status == 0 and err == (
        "orientation: warning: 1 of 2 poses are at gimbal lock for pose:euler:ZYX: the third angle was set to 0 "
        "and the first carries the whole rotation about the locked axis\n"
    )
    _, values = _table(out)
    assert np.allclose(values[0, 4:], [0.0, np.pi / 2, 0.0], rtol=0, atol=4 * EPS64)
    status, text, err = cli(capsys, "convert", "--from", "pose:quat", "1", "2", "3", repr(half), "0", repr(half), "0",
                            "--to", "pose:euler:ZYX")  # fmt: skip
    assert status == 0 and not err and text.endswith("  (gimbal lock)\n")


def test_one_pose_on_the_command_line(capsys):
    out = ok(capsys, "convert", "--from", "pose:quat", "1", "2", "3", "0", "0", "0", "1", "--to", "matrix3x4,twist")
    assert "matrix3x4 (m00" in out and "  -1.0 0.0 0.0 1.0" in out
    assert out.splitlines()[-1].startswith("twist (wx, wy, wz, vx, vy, vz): 0.0 0.0 3.14159")
    err = fails(capsys, "convert", "--from", "matrix4x4", *map(str, [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1]), "--to", "twist")
    assert "matrix4x4" in err and "0, 0, 0, 1" in err.replace("[", "").replace("]", "").replace(".0", "")


def test_bad_rows_of_columns_are_named(tmp_path, capsys):
    rows = np.tile(np.eye(4).reshape(1, 16), (5, 1))
    rows[3, 12] = 0.5  # the last row of the fourth matrix is not 0 0 0 1
    path = tmp_path / "m.csv"
    path.write_text(",".join(f"m{i}{j}" for i in range(4) for j in range(4)) + "\n"
                    + "".join(",".join(map(repr, r)) + "\n" for r in rows.tolist()))  # fmt: skip
    err = fails(capsys, "convert", "--from", "matrix4x4", "--to", "pose:quat", "-i", path, "-o", tmp_path / "o.csv")
    assert "row 4 (line 5)" in err and "matrix4x4" in err
    err = fails(capsys, "convert", "--from", "matrix4x4", "--to", "tum", "-i", path, "-o", tmp_path / "o.txt")
    assert "needs a time" in err or "lacks" in err
    assert sorted(os.listdir(tmp_path)) == ["m.csv"]


def test_named_conventions_map_axes_and_units(tmp_path, capsys, rng):
    poses = RigidTransform.random(20, rng=rng, translation_scale=3.0)
    values = conventions.get("ros").pose_to_array(poses)
    src, out = tmp_path / "ros.csv", tmp_path / "unreal.csv"
    cols = "tx,ty,tz,ros_qx,ros_qy,ros_qz,ros_qw"
    src.write_text(cols + "\n" + "".join(",".join(map(repr, r)) + "\n" for r in values.tolist()))
    ok(capsys, "convert", "--from", "pose:ros:quat", "--to", "pose:unreal:quat", "-i", src, "-o", out)
    _, got = _table(out)
    expected = conventions.convert_pose_array(values, from_="ros", to="unreal")
    assert np.allclose(got, expected, rtol=0, atol=TOL * 100 * np.abs(expected).max())


# -- --apply-transform -----------------------------------------------------------------------


@pytest.mark.parametrize("side", ["left", "right"])
def test_apply_transform_is_the_product(side, traj, tmp_path, capsys, rng):
    path, times, _ = traj
    read = trajectory.read_tum(path)[1]
    a = RigidTransform.random(rng=rng, translation_scale=2.0)
    t, q = a.translation, a.rotation.as_quat()
    expected = a * read if side == "left" else read * a
    forms = {
        "7": " ".join(map(repr, [*t.tolist(), *q.tolist()])),
        "16": " ".join(map(repr, a.as_matrix().ravel().tolist())),
        "12": ",".join(map(repr, a.as_matrix()[:3].ravel().tolist())),
    }
    for name, text in forms.items():
        out = tmp_path / f"{name}.tum"
        ok(capsys, "convert", "--from", "tum", "--to", "tum", path, out, "--apply-transform", text, "--apply-side", side)
        t_out, p_out = trajectory.read_tum(out)
        assert np.array_equal(t_out, times) and _same(p_out, expected, 32 * EPS64), name
    out = tmp_path / "twist.tum"
    twist = " ".join(map(repr, a.as_exp_coords().tolist()))
    ok(capsys, "convert", "--from", "tum", "--to", "tum", path, out, "--apply-transform", twist,
       "--transform-from", "twist", "--apply-side", side)  # fmt: skip
    assert _same(trajectory.read_tum(out)[1], expected, 64 * EPS64)


def test_apply_transform_refuses_what_is_no_transform(traj, tmp_path, capsys):
    path, _, _ = traj
    out = tmp_path / "o.tum"
    assert "takes 7 numbers" in fails(capsys, "convert", "--from", "tum", "--to", "tum", path, out, "--apply-transform", "1 2 3")
    assert "0, 0, 0, 1" in fails(
        capsys, "convert", "--from", "tum", "--to", "tum", path, out, "--apply-transform", " ".join(["1"] * 16)
    ).replace(".0", "").replace("[", "").replace("]", "")
    err = fails(capsys, "convert", "--from", "quat", "--to", "matrix", "1", "0", "0", "0", "--apply-transform", "1 2 3 1 0 0 0")
    assert "applies to poses" in err
    assert not out.exists()


def test_the_benchmark_runs_and_checks_its_output(tmp_path):
    """benchmarks/trajectory_bench.py on a few poses: the command's output is the library's
    matrices bit for bit (its check raises otherwise); no timing is asserted."""
    from benchmarks import trajectory_bench

    assert trajectory_bench.main(["--poses", "20000", "--repeats", "1", "--dir", str(tmp_path)]) in (0, 1)


# -- interpolate -----------------------------------------------------------------------------


@pytest.mark.parametrize("path", ["decoupled", "screw"])
def test_interpolate_at_a_rate_is_pose_slerp(path, traj, tmp_path, capsys):
    from orientation import PoseSlerp

    src, times, _ = traj
    keys = trajectory.read_tum(src)[1]
    out = tmp_path / "r.tum"
    ok(capsys, "interpolate", "--from", "tum", "-i", src, "--rate", "100", "--path", path, "-o", out)
    t, p = trajectory.read_tum(out)
    grid = times[0] + np.arange(len(t)) / 100.0
    assert np.array_equal(t, grid) and t[-1] <= times[-1] < t[-1] + 0.01
    assert _same(p, PoseSlerp(times, keys, path=path)(grid), 16 * EPS64)


def test_interpolate_at_given_times_and_extrapolation_only_when_asked(traj, tmp_path, capsys):
    from orientation import PoseSlerp

    src, times, _ = traj
    keys = trajectory.read_tum(src)[1]
    inside = np.sort(np.random.default_rng(3).uniform(times[0], times[-1], 50))
    stamps, out = tmp_path / "times.txt", tmp_path / "at.csv"
    trajectory.write_times(stamps, inside)
    ok(capsys, "interpolate", "--from", "tum", "--to", "pose:quat", "-i", src, "--times", stamps, "-o", out)
    names, values = _table(out)
    assert names == ["timestamp", "tx", "ty", "tz", "qw", "qx", "qy", "qz"] and np.array_equal(values[:, 0], inside)
    expected = PoseSlerp(times, keys)(inside)
    assert np.allclose(values[:, 1:], REPS["pose:quat"](expected), rtol=0, atol=16 * EPS64 * 10)
    beyond = np.append(inside, times[-1] + 0.5)
    trajectory.write_times(stamps, beyond)
    err = fails(capsys, "interpolate", "--from", "tum", "-i", src, "--times", stamps, "-o", tmp_path / "no.tum")
    assert "number 51" in err and "is outside the times" in err and "--extrapolate" in err
    assert not (tmp_path / "no.tum").exists()
    ok(capsys, "interpolate", "--from", "tum", "-i", src, "--times", stamps, "--extrapolate", "-o", tmp_path / "x.tum")
    assert _same(trajectory.read_tum(tmp_path / "x.tum")[1], PoseSlerp(times, keys, extrapolate=True)(beyond), 64 * EPS64)


def test_interpolate_euroc_keeps_integer_nanoseconds(traj, tmp_path, capsys):
    from orientation import PoseSlerp

    _, times, poses = traj
    src, out = tmp_path / "k.csv", tmp_path / "r.csv"
    stamps = 1403636579758555392 + np.cumsum(np.random.default_rng(5).integers(4_000_000, 6_000_000, N))
    trajectory.write_euroc(src, stamps, poses)
    ok(capsys, "interpolate", "--from", "euroc", "-i", src, "--rate", "200", "-o", out)
    s, p, _ = trajectory.read_euroc(out)
    assert s.dtype == np.int64 and s[0] == stamps[0] and np.array_equal(np.diff(s), np.full(len(s) - 1, 5_000_000))
    rel = (stamps - stamps[0]) / 1e9
    assert _same(p, PoseSlerp(rel, trajectory.read_euroc(src)[1])((s - stamps[0]) / 1e9), 16 * EPS64)


def test_interpolate_refuses_what_it_cannot_do(traj, tmp_path, capsys):
    src, _, poses = traj
    kitti = tmp_path / "k.txt"
    trajectory.write_kitti(kitti, poses)
    assert "no times" in fails(capsys, "interpolate", "--from", "kitti", "-i", kitti, "--rate", "10")
    assert "--times FILE" in fails(capsys, "interpolate", "--from", "tum", "-i", src)
    assert "resamples poses" in fails(capsys, "interpolate", "--from", "quat", "1 0 0 0", "0 0 0 1", "--rate", "5")
    text = src.read_text().splitlines(keepends=True)
    text[5], text[6] = text[6], text[5]  # times no longer increasing
    bad = tmp_path / "bad.tum"
    bad.write_text("".join(text))
    assert "strictly increasing" in fails(capsys, "interpolate", "--from", "tum", "-i", bad, "--rate", "10")
