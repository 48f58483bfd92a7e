"""The ``orientation`` command, run as a subprocess on real files, pipes and bad input."""

from __future__ import annotations

import contextlib
import csv
import io
import os
import subprocess
import sys
import threading
from collections.abc import Iterator

import numpy as np
import pytest

from orientation import conventions, interpolation, ops
from orientation.euler import euler_from_quat, gimbal_lock, quat_from_euler

pa = pytest.importorskip("pyarrow")
import pyarrow.csv as pcsv  # noqa: E402

ENGINES = ["arrow", "python"]


def run(*args: str, stdin: bytes | None = None, cwd: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "orientation", *args], input=stdin, capture_output=True, cwd=cwd, timeout=120
    )


def ok(*args: str, **kw: object) -> str:
    p = run(*args, **kw)
    assert p.returncode == 0, p.stderr.decode()
    return p.stdout.decode()


def fails(*args: str, **kw: object) -> str:
    """The one-line message of a run that must fail with status 2."""
    p = run(*args, **kw)
    err = p.stderr.decode()
    assert p.returncode == 2, (p.returncode, err)
    assert "Traceback" not in err
    assert err.count("\n") == 1 and err.startswith("orientation: error: "), err
    return err


@contextlib.contextmanager
def fed(args: list[str], data: bytes, stdout: int | None = None) -> Iterator[subprocess.Popen]:
    """The command running with ``data`` written to its stdin, which stays open until the block ends."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "orientation", *args], stdin=subprocess.PIPE, stdout=stdout, stderr=subprocess.PIPE
    )

    def feed() -> None:
        try:
            proc.stdin.write(data)
            proc.stdin.flush()
        except BrokenPipeError:
            pass

    feeder = threading.Thread(target=feed, daemon=True)
    feeder.start()
    try:
        yield proc
    finally:
        proc.kill()
        feeder.join(timeout=10)
        try:
            proc.stdin.close()
        except BrokenPipeError:
            pass


def read_csv(path: str) -> tuple[list[str], np.ndarray]:
    """Header and the numbers of a numeric CSV."""
    t = pcsv.read_csv(path)
    return t.column_names, np.column_stack([c.to_numpy() for c in t.columns]) if t.num_columns else np.empty((0, 0))


def unit_quats(n: int, seed: int = 0) -> np.ndarray:
    q = np.random.default_rng(seed).standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def write_quat_csv(path: str, q: np.ndarray, extra: bool = False) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow((["id"] if extra else []) + ["qw", "qx", "qy", "qz"] + (["note"] if extra else []))
        for i, row in enumerate(q.tolist()):
            w.writerow(([f"{i:04d}"] if extra else []) + [repr(v) for v in row] + ([f"n, {i}"] if extra else []))


# -- values on the command line ----------------------------------------------------------------


def test_values_from_euler_to_quat_and_matrix() -> None:
    out = ok("convert", "--from", "euler:ZYX", "--degrees", "30", "20", "10", "--to", "quat,matrix").splitlines()
    q = quat_from_euler("ZYX", np.array([30.0, 20.0, 10.0]), degrees=True)
    assert out[0].startswith("quat (qw, qx, qy, qz):")
    assert [float(v) for v in out[0].split(":")[1].split()] == q.tolist()
    m = [[float(v) for v in line.split()] for line in out[2:5]]
    assert m == ops.matrix_from_quat(q).tolist()


def test_negative_numbers_and_xyzw() -> None:
    out = ok("convert", "--from", "quat:xyzw", "-0.5", "0", "0", "0.5", "--to", "rotvec", "--degrees")
    assert [float(v) for v in out.split(":")[1].split()] == pytest.approx([-90.0, 0.0, 0.0], abs=1e-12)


def test_named_conventions_unity_to_ros() -> None:
    out = ok("convert", "--from", "unity", "10", "20", "30", "--to", "ros")
    got = [float(v) for v in out.split(":")[1].split()]
    assert got == pytest.approx(conventions.convert_euler([10.0, 20.0, 30.0], from_="unity", to="ros").tolist(), abs=1e-15)


def test_precision_shortens() -> None:
    out = ok("convert", "--from", "axis-angle", "0", "0", "1", "1", "--to", "quat", "--precision", "3")
    assert out.split(":")[1].split() == ["0.878", "0.0", "0.0", "0.479"]


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--from", "quat", "1", "0", "0"], "quat takes 4 numbers"),
        (["--from", "quat", "1", "0", "abc", "0"], "'abc' is not a number"),
        (["--from", "nowhere", "1", "2", "3"], "unknown representation or convention 'nowhere'"),
        (["--from", "quat", "nan", "0", "0", "0"], "qw is nan"),
        (["--from", "quat", "0", "0", "0", "0"], "quaternion is zero"),
        (["--from", "quat", "1", "0", "0", "0", "--bogus"], "no such option: --bogus"),
        (["--from", "euler:ZYY", "1", "2", "3"], "invalid Euler sequence"),
        (["--from", "quat", "1", "0", "0", "0", "--to", "gltf:euler"], "no Euler angles"),
        (["--to", "quat", "1"], "Missing option"),
    ],
)
def test_errors_are_one_line_with_status_2(args: list[str], needle: str) -> None:
    assert needle in fails("convert", *args)


def test_help_lists_representations_conventions_and_examples() -> None:
    top = ok("--help")
    for word in ("convert", "show", "interpolate", "euler:SEQ", "quat:xyzw", "unity", "ros", "aerospace", "blender"):
        assert word in top
    for cmd in ("convert", "show", "interpolate"):
        text = ok(cmd, "--help")
        assert "Examples:" in text and "orientation " + cmd in text and "matrix" in text


# -- files ----------------------------------------------------------------------------------


@pytest.mark.parametrize("engine", ENGINES)
def test_csv_passes_other_columns_through(tmp_path: object, engine: str) -> None:
    src, dst = os.path.join(tmp_path, "in.csv"), os.path.join(tmp_path, "out.csv")
    q = unit_quats(50)
    write_quat_csv(src, q, extra=True)
    ok("convert", "--from", "quat", "--to", "euler:ZYX,matrix", "-i", src, "-o", dst, "--csv-engine", engine)
    with open(dst, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["id", "note", "ZYX_1", "ZYX_2", "ZYX_3"] + [f"m{i}{j}" for i in range(3) for j in range(3)]
    assert [r[0] for r in rows[1:]] == [f"{i:04d}" for i in range(50)]
    assert [r[1] for r in rows[1:]] == [f"n, {i}" for i in range(50)]
    got = np.array([[float(v) for v in r[2:]] for r in rows[1:]])
    qn = ops.quat_normalize(q)
    assert np.array_equal(got[:, :3], euler_from_quat(qn, "ZYX", gimbal="ignore"))
    assert np.array_equal(got[:, 3:], ops.matrix_from_quat(qn).reshape(-1, 9))


def test_columns_option_and_keep_input(tmp_path: object) -> None:
    src, dst = os.path.join(tmp_path, "in.csv"), os.path.join(tmp_path, "out.csv")
    with open(src, "w") as f:
        f.write("t,yaw,pitch,roll\n0.5,90,0,0\n")
    ok("convert", "--from", "euler:ZYX", "--degrees", "--columns", "yaw,pitch,roll", "--keep-input",
       "-i", src, "-o", dst)  # fmt: skip
    names, values = read_csv(dst)
    assert names == ["t", "ZYX_1", "ZYX_2", "ZYX_3", "qw", "qx", "qy", "qz"]
    assert values[0, 1:4].tolist() == [90.0, 0.0, 0.0]
    assert values[0, 4:].tolist() == pytest.approx([2**-0.5, 0, 0, 2**-0.5], abs=1e-16)


def test_npy_matrices_in_quaternions_out(tmp_path: object) -> None:
    src, dst = os.path.join(tmp_path, "m.npy"), os.path.join(tmp_path, "q.npy")
    m = ops.matrix_from_quat(unit_quats(1000, 1))
    np.save(src, m)
    ok("convert", "--from", "matrix", "--to", "quat", "-i", src, "-o", dst)
    got = np.load(dst)
    assert got.shape == (1000, 4)
    assert np.array_equal(got, ops.quat_from_matrix(m)[0])
    ok("convert", "--from", "quat", "--to", "matrix", "-i", dst, "-o", src)
    assert np.load(src).shape == (1000, 3, 3)


def test_pipe_stdin_to_stdout() -> None:
    q = unit_quats(20, 2)
    buf = io.StringIO()
    buf.write("qw,qx,qy,qz\n" + "".join(",".join(map(repr, r)) + "\n" for r in q.tolist()))
    out = ok("convert", "--from", "quat", "--to", "rotvec", "-i", "-", "-o", "-", stdin=buf.getvalue().encode())
    lines = out.splitlines()
    assert lines[0] == "rx,ry,rz"
    got = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert np.array_equal(got, ops.rotvec_from_quat(ops.quat_normalize(q)))


def test_npy_through_a_pipe() -> None:
    q = unit_quats(10, 3)
    b = io.BytesIO()
    np.save(b, q)
    p = run("convert", "--from", "quat", "--to", "mrp", "-i", "-", "--input-format", "npy", "-o", "-",
            "--output-format", "npy", stdin=b.getvalue())  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert np.array_equal(np.load(io.BytesIO(p.stdout)), ops.mrp_from_quat(ops.quat_normalize(q)))


def test_parquet_round_trip(tmp_path: object) -> None:
    pytest.importorskip("pyarrow.parquet")
    src, pq_path, back = (os.path.join(tmp_path, n) for n in ("in.csv", "x.parquet", "back.csv"))
    q = unit_quats(30, 4)
    write_quat_csv(src, q, extra=True)
    ok("convert", "--from", "quat", "--to", "unity", "-i", src, "-o", pq_path)
    ok("convert", "--from", "unity", "--to", "quat", "-i", pq_path, "-o", back)
    with open(back, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["id", "note", "qw", "qx", "qy", "qz"]
    got = np.array([[float(v) for v in r[2:]] for r in rows[1:]])
    assert np.allclose(np.abs(np.sum(got * q, axis=1)), 1.0, atol=8 * np.finfo(float).eps)


# -- malformed files ----------------------------------------------------------------------------

BAD = "qw,qx,qy,qz\n1,0,0,0\n0.5,0.5,0.5,0.5\n1,nan,0,0\n1,abc,0,0\n0,0,0,0\n1,2\n1,,0,0\n0,1,0,0\n"


@pytest.mark.parametrize("engine", ENGINES)
def test_bad_rows_stop_at_the_first_and_write_nothing(tmp_path: object, engine: str) -> None:
    src, dst = os.path.join(tmp_path, "bad.csv"), os.path.join(tmp_path, "out.csv")
    with open(src, "w") as f:
        f.write(BAD)
    with open(dst, "w") as f:
        f.write("previous contents\n")
    err = fails("convert", "--from", "quat", "-i", src, "-o", dst, "--csv-engine", engine)
    assert "row 3 (line 4)" in err and "nan" in err
    with open(dst) as f:
        assert f.read() == "previous contents\n"
    assert sorted(os.listdir(tmp_path)) == ["bad.csv", "out.csv"]


@pytest.mark.parametrize("engine", ENGINES)
def test_skip_invalid_counts_the_bad_rows(tmp_path: object, engine: str) -> None:
    src, dst = os.path.join(tmp_path, "bad.csv"), os.path.join(tmp_path, "out.csv")
    with open(src, "w") as f:
        f.write(BAD)
    p = run("convert", "--from", "quat", "-i", src, "-o", dst, "--skip-invalid", "--csv-engine", engine)
    assert p.returncode == 0, p.stderr
    assert "skipped 5 invalid rows of 8" in p.stderr.decode()
    _, values = read_csv(dst)
    assert values.tolist() == [[1, 0, 0, 0], [0.5, 0.5, 0.5, 0.5], [0, 1, 0, 0]]


@pytest.mark.parametrize(
    "body, needle",
    [
        ("qw,qx,qy,qz\n1,0,0,0\n1,zz,0,0\n", "row 2 (line 3): column qx: 'zz' is not a number"),
        ("qw,qx,qy,qz\n1,0,0,0\n1,0,0\n", "row 2 (line 3): 3 fields where the header has 4"),
        ("qw,qx,qy,qz\n1,0,0,0\n0,0,0,0\n", "row 2 (line 3): quat: quaternion is zero"),
        ("a,b\n1,2\n", "lacks the quat columns qw,qx,qy,qz"),
        ("", "empty file"),
    ],
)
def test_malformed_csv_messages(tmp_path: object, body: str, needle: str) -> None:
    src = os.path.join(tmp_path, "bad.csv")
    with open(src, "w") as f:
        f.write(body)
    assert needle in fails("convert", "--from", "quat", "-i", src, "-o", os.path.join(tmp_path, "o.csv"))


def test_bad_npy_and_missing_file(tmp_path: object) -> None:
    src = os.path.join(tmp_path, "x.npy")
    np.save(src, np.zeros((3, 5)))
    assert "expected a C-ordered real array of shape (n, 4)" in fails("convert", "--from", "quat", "-i", src)
    np.save(src, np.array([[1.0, 0, 0, 0], [np.nan, 0, 0, 0]]))
    assert "row 2: column qw is nan" in fails("convert", "--from", "quat", "-i", src, "-o", src + ".out.npy")
    assert "cannot read" in fails("convert", "--from", "quat", "-i", os.path.join(tmp_path, "missing.csv"))


def test_bad_matrix_rows_use_the_library_validation(tmp_path: object) -> None:
    src, dst = os.path.join(tmp_path, "m.npy"), os.path.join(tmp_path, "q.csv")
    m = np.tile(np.eye(3), (6, 1, 1))
    m[2] = -np.eye(3)
    m[4, 0] = 0.0
    np.save(src, m)
    assert "row 3: matrix: matrix is a reflection" in fails("convert", "--from", "matrix", "-i", src, "-o", dst)
    p = run("convert", "--from", "matrix", "-i", src, "-o", dst, "--skip-invalid")
    assert p.returncode == 0 and "skipped 2 invalid rows of 6" in p.stderr.decode()
    assert read_csv(dst)[1].shape == (4, 4)


# -- gimbal lock ----------------------------------------------------------------------------


def test_gimbal_lock_is_counted_and_flagged(tmp_path: object) -> None:
    src, dst = os.path.join(tmp_path, "e.csv"), os.path.join(tmp_path, "out.csv")
    with open(src, "w") as f:
        f.write("ZYX_1,ZYX_2,ZYX_3\n10,20,30\n10,90,30\n0,-90,0\n")
    p = run("convert", "--from", "euler:ZYX", "--degrees", "--to", "euler:ZYX", "-i", src, "-o", dst,
            "--gimbal-column", "locked")  # fmt: skip
    assert p.returncode == 0
    assert "2 of 3 rows are at gimbal lock for euler:ZYX" in p.stderr.decode()
    names, values = read_csv(dst)
    assert names[-1] == "locked" and values[:, -1].tolist() == [0, 1, 1]
    q = quat_from_euler("ZYX", values[:, :3], degrees=True)
    assert gimbal_lock(q, "ZYX")[0].tolist() == [False, True, True]
    assert "row 2 (line 3): at gimbal lock" in fails(
        "convert", "--from", "euler:ZYX", "--degrees", "--to", "euler:ZYX", "-i", src, "-o", dst, "--gimbal", "error"
    )
    assert run("convert", "--from", "euler:ZYX", "--degrees", "--to", "euler:ZYX", "-i", src, "-o", dst,
               "--gimbal", "ignore").stderr == b""  # fmt: skip


# -- show and interpolate -------------------------------------------------------------------


def test_show_and_the_default_demo() -> None:
    demo = ok()
    assert ok("show") == demo
    for part in ("quaternion (w, x, y, z)", "matrix", "Euler angles", "ZYX", "zyx", "unity", "ros", "Round trips"):
        assert part in demo
    assert "GIMBAL LOCK" not in demo
    locked = ok("show", "--from", "euler:ZYX", "--degrees", "0", "90", "0")
    assert any(line.strip().startswith("ZYX") and "GIMBAL LOCK" in line for line in locked.splitlines())
    assert "aerospace" in locked and "GIMBAL LOCK" in locked.split("Named conventions")[1]


@pytest.mark.parametrize("method", ["slerp", "nlerp"])
def test_interpolate_matches_the_library(method: str) -> None:
    out = ok("interpolate", "--from", "quat", "1 0 0 0", "0,0,0.6,0.8", "--steps", "7", "--method", method)
    lines = out.splitlines()
    assert lines[0] == "t,qw,qx,qy,qz"
    got = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    t = np.linspace(0, 1, 7)
    fn = interpolation.slerp if method == "slerp" else interpolation.nlerp
    assert np.array_equal(got[:, 0], t)
    assert np.array_equal(got[:, 1:], fn(np.array([1.0, 0, 0, 0]), np.array([0, 0, 0.6, 0.8]), t))


def test_interpolate_euler_lerp_and_file(tmp_path: object) -> None:
    dst = os.path.join(tmp_path, "path.npy")
    ok("interpolate", "--from", "euler:ZYX", "--degrees", "0,0,0", "90,10,0", "--steps", "4", "--method", "euler",
       "-o", dst)  # fmt: skip
    a = np.load(dst)
    assert a.shape == (4, 4)
    assert np.allclose(a[:, 1:], [[0, 0, 0], [30, 10 / 3, 0], [60, 20 / 3, 0], [90, 10, 0]], rtol=0, atol=1e-12)
    assert "2" in fails("interpolate", "--from", "quat", "1 0 0 0", "0 0 0 1", "--steps", "1")


# -- scale -----------------------------------------------------------------------------------


def test_a_million_rows_convert_exactly(tmp_path: object) -> None:
    n = 1_000_000
    src, dst = os.path.join(tmp_path, "big.csv"), os.path.join(tmp_path, "out.csv")
    q = unit_quats(n, 7) * np.random.default_rng(8).uniform(0.5, 2.0, (n, 1))
    pcsv.write_csv(pa.table({k: q[:, i] for i, k in enumerate(("qw", "qx", "qy", "qz"))}), src)
    ok("convert", "--from", "quat", "--to", "euler:ZYX,matrix", "-i", src, "-o", dst, "--gimbal", "ignore")
    names, got = read_csv(dst)
    assert got.shape == (n, 12)
    qn = ops.quat_normalize(q)
    assert np.array_equal(got[:, :3], euler_from_quat(qn, "ZYX", gimbal="ignore"))
    assert np.array_equal(got[:, 3:], ops.matrix_from_quat(qn).reshape(n, 9))
    # On a terminal, a run that takes more than a second shows a progress bar; -q hides it.
    args = ["convert", "--from", "quat", "--to", "matrix", "-i", src, "-o", dst]
    shown, seconds = on_a_terminal(args)
    assert "converting" in shown or seconds < 1.0
    assert on_a_terminal(args + ["-q"])[0].strip() == ""


def on_a_terminal(args: list[str]) -> tuple[str, float]:
    """What the command writes to stderr when stderr is a terminal, and how long it ran."""
    pty = pytest.importorskip("pty")
    import fcntl
    import select
    import struct
    import termios
    import time

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    t0 = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-m", "orientation", *args], stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    data = b""
    while True:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            data += chunk
        elif p.poll() is not None:
            break
    p.wait()
    os.close(master)
    assert p.returncode == 0
    return data.decode(errors="replace"), time.perf_counter() - t0


def test_a_bad_value_past_the_first_block(tmp_path: object) -> None:
    """pyarrow parses the numbers itself; a bad one far into the file is still found and numbered."""
    n, bad_row = 120_000, 100_000
    src, dst = os.path.join(tmp_path, "in.csv"), os.path.join(tmp_path, "out.csv")
    q = unit_quats(n, 9)
    lines = ["qw,qx,qy,qz"] + [",".join(map(repr, r)) for r in q.tolist()]
    lines[bad_row] = "1,oops,0,0"
    lines.insert(50_000, "1,2,3")
    with open(src, "w") as f:
        f.write("\n".join(lines) + "\n")
    assert "row 50000 (line 50001): 3 fields" in fails("convert", "--from", "quat", "-i", src, "-o", dst)
    p = run("convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst, "--skip-invalid")
    assert p.returncode == 0, p.stderr
    assert f"skipped 2 invalid rows of {n + 1}" in p.stderr.decode()
    _, got = read_csv(dst)
    keep = np.ones(n, dtype=bool)
    keep[bad_row - 1] = False
    assert np.array_equal(got, ops.rotvec_from_quat(ops.quat_normalize(q[keep])))
    del lines[50_000]
    with open(src, "w") as f:
        f.write("\n".join(lines) + "\n")
    assert f"row {bad_row} (line {bad_row + 1}): column qx: 'oops' is not a number" in fails(
        "convert", "--from", "quat", "-i", src, "-o", dst
    )


def test_header_only_csv_gives_a_header(tmp_path):
    src = tmp_path / "empty.csv"
    src.write_text("id,qw,qx,qy,qz\n")
    for engine in ("arrow", "python"):
        proc = subprocess.run(
            [sys.executable, "-m", "orientation", "convert", "--from", "quat", "--to", "euler:ZYX", "-i", str(src),
             "--csv-engine", engine, "-q"],
            capture_output=True, text=True,
        )
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.strip().split(",")[0] == "id" and len(proc.stdout.strip().splitlines()) == 1


def _leaving(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", "from orientation.__main__ import leave\n" + code], capture_output=True, text=True, timeout=60)


def test_leave_delivers_buffered_output_and_the_status() -> None:
    """The command's quick exit flushes what is buffered for the pipe and keeps the status."""
    done = _leaving("import sys\nsys.stdout.write('x' * 200000)\nsys.stderr.write('e' * 9000)\nleave(3)")
    assert (done.returncode, len(done.stdout), len(done.stderr)) == (3, 200000, 9000)


def test_leave_waits_for_a_thread_still_running() -> None:
    """Where a thread is still running, the process exits the usual way, after it."""
    code = "import threading, time\nthreading.Thread(target=lambda: (time.sleep(0.3), print('thread done'))).start()\nleave(0)"
    done = _leaving(code)
    assert (done.returncode, done.stdout) == (0, "thread done\n")


def test_leave_after_an_error_lets_the_teardown_flush_what_is_left() -> None:
    """After a failure the process exits the usual way: an abandoned text writer still has
    its buffer flushed by the teardown, as before the quick exit."""
    code = "import io, sys\nw = io.TextIOWrapper(sys.stdout.buffer, write_through=False)\nw.write('row\\n' * 1000)\nleave(2)"
    done = _leaving(code)
    assert (done.returncode, done.stdout.count("row")) == (2, 1000)


def test_leave_with_standard_output_closed() -> None:
    """A command run with its standard output closed (``>&-``) ends with its own status."""
    done = subprocess.run(
        [sys.executable, "-c", "import sys\nsys.stdout = None\nfrom orientation.__main__ import leave\nleave(0)"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert (done.returncode, done.stderr) == (0, "")
