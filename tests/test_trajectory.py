"""Trajectory files (orientation.trajectory): TUM, KITTI and EuRoC, against evo's readers and
writers (the tool these formats are converted with), exact round trips, streaming blocks,
atomic writes and errors naming the line."""

from __future__ import annotations

import io
import os

import numpy as np
import pytest

from orientation import RigidTransform, trajectory

from .conftest import EPS64

fi = pytest.importorskip("evo.tools.file_interface", reason="evo is not installed (the test extra has it)")
from evo.core.trajectory import PosePath3D, PoseTrajectory3D  # noqa: E402


def _poses(n, rng, scale=5.0):
    return RigidTransform.random(n, rng=rng, translation_scale=scale)


def _same(a, b, tol=4 * EPS64):
    return bool(a.approx_equal(b, tol, translation_atol=tol, translation_rtol=tol).all())


# -- TUM -----------------------------------------------------------------------------------


def test_tum_round_trip_is_exact_and_evo_reads_it(tmp_path, rng):
    times = 1.4e9 + np.cumsum(rng.uniform(0.01, 0.05, 50))
    poses = _poses(50, rng)
    path = tmp_path / "traj.txt"
    trajectory.write_tum(path, times, poses)
    t, p = trajectory.read_tum(path)
    assert np.array_equal(t, times)
    assert np.array_equal(p.translation, poses.translation)
    # numbers in full, read back as written; the quaternion is renormalised on reading
    assert np.abs(p.rotation.as_quat() - poses.rotation.as_quat()).max() <= 2 * EPS64
    theirs = fi.read_tum_trajectory_file(str(path))
    assert np.array_equal(theirs.timestamps, times)
    assert np.array_equal(theirs.positions_xyz, poses.translation)
    assert np.abs(theirs.orientations_quat_wxyz - poses.rotation.as_quat()).max() <= 2 * EPS64


def test_tum_written_by_evo_is_read(tmp_path, rng):
    poses = _poses(20, rng)
    times = np.linspace(0.0, 2.0, 20)
    theirs = PoseTrajectory3D(
        positions_xyz=poses.translation, orientations_quat_wxyz=poses.rotation.as_quat(), timestamps=times
    )
    path = tmp_path / "evo.tum"
    fi.write_tum_trajectory_file(str(path), theirs)
    t, p = trajectory.read_tum(path)
    assert np.array_equal(t, times)
    assert _same(p, poses)


def test_tum_comments_blank_lines_tabs_and_line_numbers():
    text = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n\n1.5\t1 2 3 0 0 0 1\n# a comment\n2.5 4 5 6 0 0 1 0\n"
    t, p = trajectory.read_tum(io.StringIO(text))
    assert np.array_equal(t, [1.5, 2.5]) and np.array_equal(p.translation, [[1, 2, 3], [4, 5, 6]])
    blocks = list(trajectory.iter_tum(io.StringIO(text), block_rows=1))
    assert [b.lines.tolist() for b in blocks] == [[4], [6]]


@pytest.mark.parametrize(
    "line, message",
    [
        ("2.5 4 5 6 0 0 1", r"line 3: expected 8 numbers \(timestamp tx ty tz qx qy qz qw\), got 7"),
        ("2.5 4 5 6 0 0 1 0 9", r"line 3: expected 8 numbers .*got 9"),
        ("2.5 4 5 x 0 0 1 0", r"line 3: expected numbers .*got 'x'"),
        ("2.5 4 5 nan 0 0 1 0", r"line 3: expected finite numbers"),
        ("2.5 4 5 6 0 0 0 0", r"line 3: expected a nonzero quaternion"),
    ],
)
def test_tum_bad_lines_are_named(line, message, tmp_path):
    text = "# header\n1.5 1 2 3 0 0 0 1\n" + line + "\n"
    for source in _both(text, tmp_path):
        with pytest.raises(ValueError, match=message):
            trajectory.read_tum(source)


def _both(text, tmp_path):
    """The text as a text stream (read line by line) and as a file (pyarrow's parser, where installed)."""
    path = tmp_path / "both.txt"
    path.write_bytes(text.encode())
    return [io.StringIO(text), path]


@pytest.mark.parametrize("fmt", ["tum", "kitti", "euroc"])
def test_file_blocks_match_the_line_by_line_reading(fmt, tmp_path, rng, monkeypatch):
    """Blocks of bytes cut anywhere, comments and odd spacing among them, give what the
    line-by-line reader gives: the same numbers, blocks and line numbers."""
    monkeypatch.setattr(trajectory, "BLOCK_BYTES", 997)
    n = 300
    poses, path = _poses(n, rng), tmp_path / f"t.{fmt}"
    if fmt == "tum":
        trajectory.write_tum(path, 1.4e9 + np.arange(n) * 0.01, poses)
    elif fmt == "kitti":
        trajectory.write_kitti(path, poses)
    else:
        trajectory.write_euroc(path, 1403636579758555392 + np.arange(n) * 5_000_000, poses, rng.standard_normal((n, 9)))
    lines = path.read_text().splitlines(keepends=True)
    sep = "," if fmt == "euroc" else " "
    lines[120:120] = ["# a comment\n", "\n"]
    lines[200] = lines[200].replace(sep, sep + "  " if sep == " " else ", ", 2)
    path.write_text("".join(lines))
    read = getattr(trajectory, f"iter_{fmt}")
    fast, slow = list(read(path, block_rows=64)), list(read(io.StringIO("".join(lines)), block_rows=64))
    assert [len(b.lines) for b in fast] == [64] * 4 + [44]
    for a, b in zip(fast, slow, strict=True):
        assert np.array_equal(a.lines, b.lines)
        assert np.array_equal(a.poses.as_matrix(), b.poses.as_matrix())
        assert (a.times is None and b.times is None) or (np.array_equal(a.times, b.times) and a.times.dtype == b.times.dtype)
        assert (a.extra is None and b.extra is None) or np.array_equal(a.extra, b.extra)


# -- KITTI ---------------------------------------------------------------------------------


def test_kitti_round_trip_and_evo(tmp_path, rng):
    poses = _poses(30, rng, scale=100.0)
    path = tmp_path / "00.txt"
    trajectory.write_kitti(path, poses)
    back = trajectory.read_kitti(path)
    assert _same(back, poses, 8 * EPS64)
    theirs = fi.read_kitti_poses_file(str(path))
    assert np.abs(np.array(theirs.poses_se3) - poses.as_matrix()).max() <= 4 * EPS64 * 100
    # and the other way: evo's file, as it prints it
    other = tmp_path / "evo.txt"
    fi.write_kitti_poses_file(str(other), PosePath3D(poses_se3=list(poses.as_matrix())))
    assert _same(trajectory.read_kitti(other), poses, 8 * EPS64)


def test_kitti_printed_digits_are_accepted_and_non_rotations_refused(rng):
    poses = _poses(5, rng)
    rows = poses.as_matrix()[:, :3, :].reshape(-1, 12)
    text = "".join(" ".join(f"{v:e}" for v in r) + "\n" for r in rows)  # KITTI's own 6-decimal %e
    assert _same(trajectory.read_kitti(io.StringIO(text)), poses, 1e-5)
    scaled = rows.copy()
    scaled[3, :3] *= 1.01  # line 4: not a rotation
    text = "".join(" ".join(map(repr, r.tolist())) + "\n" for r in scaled)
    with pytest.raises(ValueError, match="line 4: expected a rotation"):
        trajectory.read_kitti(io.StringIO(text))
    for n in (11, 13):
        bad = "".join(" ".join(map(repr, r.tolist())) + "\n" for r in rows[:2]) + " ".join(["0.5"] * n) + "\n"
        with pytest.raises(ValueError, match=rf"line 3: expected 12 numbers .*got {n}"):
            trajectory.read_kitti(io.StringIO(bad))


def test_kitti_times(tmp_path):
    times = np.cumsum(np.full(5, 0.103))
    trajectory.write_times(tmp_path / "times.txt", times)
    assert np.array_equal(trajectory.read_times(tmp_path / "times.txt"), times)
    assert np.array_equal(trajectory.read_times(io.StringIO("0.0\n1.03e-01\n\n0.2\n")), [0.0, 0.103, 0.2])
    with pytest.raises(ValueError, match="line 2: expected 1 numbers"):
        trajectory.read_times(io.StringIO("0.0\n0.1 0.2\n"))


# -- EuRoC ---------------------------------------------------------------------------------


def test_euroc_stamps_stay_integer_nanoseconds_and_evo_reads_it(tmp_path, rng):
    stamps = 1403636579758555392 + np.cumsum(rng.integers(4_000_000, 6_000_000, 25)).astype(np.int64)
    stamps[3] += 1  # one nanosecond that float64 seconds could not keep
    poses = _poses(25, rng)
    extra = rng.standard_normal((25, 9))
    path = tmp_path / "data.csv"
    trajectory.write_euroc(path, stamps, poses, extra)
    s, p, e = trajectory.read_euroc(path)
    assert s.dtype == np.int64 and np.array_equal(s, stamps)
    assert np.array_equal(p.translation, poses.translation) and np.array_equal(e, extra)
    assert open(path).readline().startswith("#timestamp, p_RS_R_x [m]")
    theirs = fi.read_euroc_csv_trajectory(str(path))
    assert np.abs(theirs.timestamps - stamps / 1e9).max() <= 1e-6  # evo's float seconds
    assert np.abs(theirs.orientations_quat_wxyz - poses.rotation.as_quat()).max() <= 2 * EPS64
    # eight columns
    trajectory.write_euroc(path, stamps, poses)
    s8, p8, e8 = trajectory.read_euroc(path)
    assert e8 is None and np.array_equal(s8, stamps) and _same(p8, poses)


def test_euroc_bad_lines_are_named(tmp_path):
    head = "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n"
    good = "1403636579758555392,1,2,3,1,0,0,0\n"
    for source in _both(head + good + "1403636579763555584,1,2,3,1,0,0\n", tmp_path):
        with pytest.raises(ValueError, match=r"line 3: expected 8 \(as on line 2\) numbers .*got 7"):
            trajectory.read_euroc(source)
    for source in _both(head + "1.5,1,2,3,1,0,0,0\n", tmp_path):
        with pytest.raises(ValueError, match="line 2: expected an integer timestamp"):
            trajectory.read_euroc(source)
    for source in _both(head + "1,1,2,3,1,0,0,0,1,2\n", tmp_path):
        with pytest.raises(ValueError, match=r"line 2: expected 17 or 8 numbers .*got 10"):
            trajectory.read_euroc(source)
    with pytest.raises(TypeError, match="integer nanosecond"):
        trajectory.write_euroc(io.StringIO(), np.array([0.5]), RigidTransform.identity(1))


# -- streaming and atomic writes -----------------------------------------------------------


def test_blocks_stream_in_and_out(tmp_path, rng):
    times = np.arange(100) * 0.01
    poses = _poses(100, rng)
    one, many = tmp_path / "one.txt", tmp_path / "many.txt"
    trajectory.write_tum(one, times, poses)
    blocks = ((times[i : i + 7], poses[i : i + 7]) for i in range(0, 100, 7))
    trajectory.write_tum(many, None, blocks)
    assert one.read_bytes() == many.read_bytes()
    read = list(trajectory.iter_tum(many, block_rows=16))
    assert [len(b.poses) for b in read] == [16] * 6 + [4]
    assert read[1].lines[0] == 18  # the header is line 1


def test_a_failed_write_leaves_the_old_file(tmp_path, rng):
    path = tmp_path / "keep.txt"
    path.write_text("old contents\n")

    def blocks():
        yield np.zeros(2), _poses(2, rng)
        raise RuntimeError("the producer failed")

    with pytest.raises(RuntimeError, match="producer failed"):
        trajectory.write_tum(path, None, blocks())
    assert path.read_text() == "old contents\n"
    assert os.listdir(tmp_path) == ["keep.txt"]  # no temporary file left
    with pytest.raises(ValueError, match="expected 3 times, one per pose"):
        trajectory.write_tum(path, np.zeros(2), _poses(3, rng))
    assert path.read_text() == "old contents\n"


def test_empty_files_are_errors():
    for read in (trajectory.read_tum, trajectory.read_kitti, trajectory.read_euroc):
        with pytest.raises(ValueError, match="empty trajectory file"):
            read(io.StringIO("# only a comment\n"))
