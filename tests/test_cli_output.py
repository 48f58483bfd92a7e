"""Where ``-o`` writes: special files, links, modes and owners, the input itself, paths that are no file.

A regular file (or a path that does not exist yet) is replaced atomically by a
temporary file beside it; a symlink's target is what gets replaced; FIFOs, character
devices and descriptors (``/dev/stdout``, ``/dev/fd/N``) are written to directly.
The tests run as root on some machines, where a wrong rename could replace the
machine's ``/dev/null``: every test of a system path first runs against a private
copy (a device node made with ``mknod``, a symlink to ``/proc/self/fd/1``) and
touches the system path only if the copy came through.
"""

from __future__ import annotations

import io
import os
import select
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest

from orientation import ops

from .test_cli import fails, fed, ok, run, unit_quats, write_quat_csv

pa = pytest.importorskip("pyarrow")
import pyarrow.csv as pcsv  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

COMMAND = [sys.executable, "-m", "orientation", "convert", "--from", "quat", "--to", "rotvec"]
N = 300


@pytest.fixture
def quats(tmp_path: object) -> tuple[str, np.ndarray]:
    """A CSV of N quaternions, and the rotation vectors the library gives for them."""
    src = os.path.join(tmp_path, "in.csv")
    q = unit_quats(N, 11)
    write_quat_csv(src, q)
    return src, ops.rotvec_from_quat(ops.quat_normalize(q))


def numbers(data: bytes, fmt: str) -> np.ndarray:
    """The rotation vectors in the bytes of a CSV, Parquet or .npy output."""
    if fmt == "npy":
        return np.load(io.BytesIO(data))
    table = pq.read_table(pa.BufferReader(data)) if fmt == "parquet" else pcsv.read_csv(pa.BufferReader(data))
    assert table.column_names == ["rx", "ry", "rz"]
    return np.column_stack([c.to_numpy() for c in table.columns])


def read_numbers(path: str, fmt: str = "csv") -> np.ndarray:
    with open(path, "rb") as f:
        return numbers(f.read(), fmt)


def existing(path: str, text: str, mode: int = 0o644) -> None:
    """A file with ``text`` and ``mode`` where the output is to go."""
    with open(path, "w") as f:
        f.write(text)
    os.chmod(path, mode)


def leftovers(*folders: object) -> list[str]:
    return [n for d in folders for n in os.listdir(d) if n.endswith(".part")]


def drain(fd: int, proc: subprocess.Popen, seconds: float = 60.0) -> bytes:
    """Everything readable from ``fd`` (non-blocking) until ``proc`` has ended and ``fd`` is at its end."""
    deadline, data = time.monotonic() + seconds, b""
    while time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], 0.05)
        chunk = b""
        if ready:
            try:
                chunk = os.read(fd, 1 << 16)
            except BlockingIOError:
                continue
            except OSError:  # a pty's master once every slave is closed
                chunk = b""
        data += chunk
        if not chunk and proc.poll() is not None:
            return data
        if not chunk:
            time.sleep(0.01)
    proc.kill()
    raise AssertionError("the command did not finish writing in time")


def private_device(path: str, minor: int) -> bool:
    """A character device ``1:minor`` (3: null, 7: full) at a private path; False where that is not allowed."""
    try:
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, minor))
    except PermissionError:
        return False
    return True


# -- special files are written to, never replaced -------------------------------------------------


@pytest.mark.parametrize("fmt", ["csv", "parquet", "npy"])
def test_a_fifo_is_written_to_and_stays_a_fifo(tmp_path: object, quats: tuple, fmt: str) -> None:
    src, want = quats
    fifo = os.path.join(tmp_path, "out")
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # a reader is there before the command opens it
    try:
        proc = subprocess.Popen(COMMAND + ["-i", src, "-o", fifo, "--output-format", fmt], stderr=subprocess.PIPE)
        data = drain(reader, proc)
    finally:
        os.close(reader)
    assert proc.wait() == 0, proc.stderr.read().decode()
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert np.array_equal(numbers(data, fmt), want)
    assert leftovers(tmp_path) == []


def test_a_character_device_is_written_to_and_stays_one(tmp_path: object, quats: tuple) -> None:
    """A pseudo-terminal this test owns: output goes to it, and its node is untouched."""
    import tty

    src, want = quats
    master, slave = os.openpty()
    tty.setraw(slave)  # no newline translation: the bytes as written
    path = os.ttyname(slave)
    before = os.stat(path)
    try:
        os.set_blocking(master, False)
        proc = subprocess.Popen(COMMAND + ["-i", src, "-o", path], stderr=subprocess.PIPE)
        data = drain(master, proc)
        after = os.lstat(path)
    finally:
        os.close(slave)
        os.close(master)
    assert proc.wait() == 0, proc.stderr.read().decode()
    assert numbers(data, "csv").tolist() == want.tolist()
    assert stat.S_ISCHR(after.st_mode) and os.path.samestat(before, after)


def test_dev_null_and_dev_full_stay_devices(tmp_path: object, quats: tuple) -> None:
    src, _ = quats
    null, full = os.path.join(tmp_path, "null"), os.path.join(tmp_path, "full")
    if not private_device(null, 3):
        if os.geteuid() == 0:
            pytest.skip("cannot make a private device node to try first, and /dev/null is not to be risked")
    else:
        assert run("convert", "--from", "quat", "-i", src, "-o", null).returncode == 0
        assert stat.S_ISCHR(os.lstat(null).st_mode), "a private null device was replaced"
        assert private_device(full, 7)
        err = fails("convert", "--from", "quat", "-i", src, "-o", full)
        assert "No space left on device" in err and full in err
        assert stat.S_ISCHR(os.lstat(full).st_mode)
        assert leftovers(tmp_path) == []
    # only now the machine's own
    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)
    ok("convert", "--from", "quat", "-i", src, "-o", "/dev/null")
    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)


@pytest.mark.parametrize("fmt", ["csv", "parquet", "npy"])
def test_a_descriptor_from_a_pipe(quats: tuple, fmt: str) -> None:
    """``-o /dev/fd/N`` as a shell's process substitution ``-o >(gzip > x.gz)`` passes it."""
    src, want = quats
    r, w = os.pipe()
    try:
        proc = subprocess.Popen(
            COMMAND + ["-i", src, "-o", f"/dev/fd/{w}", "--output-format", fmt], pass_fds=(w,), stderr=subprocess.PIPE
        )
        os.close(w)
        os.set_blocking(r, False)
        data = drain(r, proc)
    finally:
        os.close(r)
    assert proc.wait() == 0, proc.stderr.read().decode()
    assert np.array_equal(numbers(data, fmt), want)


def test_dev_stdout_appends_to_what_stdout_is(tmp_path: object, quats: tuple) -> None:
    """Standard output opened for appending to a file: the output is appended, the file not replaced."""
    src, want = quats
    log = os.path.join(tmp_path, "log.csv")
    link = os.path.join(tmp_path, "stdout")
    os.symlink("/proc/self/fd/1", link)  # a private /dev/stdout
    for target in (link, "/dev/stdout"):
        with open(log, "wb") as f:
            f.write(b"")
        with open(log, "ab") as out:
            p = subprocess.run(COMMAND + ["-i", src, "-o", target], stdout=out, stderr=subprocess.PIPE, timeout=120)
        assert p.returncode == 0, p.stderr.decode()
        assert os.path.islink(link), "a private link to standard output was replaced"
        assert np.array_equal(read_numbers(log), want)
    with open(log, "ab") as out:
        out.write(b"# kept\n")
        out.flush()
        p = subprocess.run(COMMAND + ["-i", src, "-o", "/dev/stdout"], stdout=out, stderr=subprocess.PIPE, timeout=120)
    assert p.returncode == 0, p.stderr.decode()
    with open(log, "rb") as f:
        text = f.read()
    first = text.index(b"# kept\n")
    assert np.array_equal(numbers(text[:first], "csv"), want)
    assert np.array_equal(numbers(text[first + len(b"# kept\n") :], "csv"), want)
    assert os.path.islink("/dev/stdout")


@pytest.mark.parametrize("fmt", ["csv", "npy"])
def test_a_reader_that_stops_early_ends_the_run_quietly(tmp_path: object, fmt: str) -> None:
    """``orientation ... | head``: no message about the pipe, and status 1 as click gives."""
    src = os.path.join(tmp_path, "in.npy")
    np.save(src, unit_quats(50_000, 14))
    proc = subprocess.Popen(COMMAND + ["-i", src, "-o", "-", "--output-format", fmt], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)  # fmt: skip
    proc.stdout.read(100)
    proc.stdout.close()
    try:
        err = proc.stderr.read()
        status = proc.wait(timeout=60)
    finally:
        proc.kill()
    assert (status, err) == (1, b"")


def test_a_symlink_keeps_pointing_and_its_target_is_replaced(tmp_path: object, quats: tuple) -> None:
    src, want = quats
    a, b = os.path.join(tmp_path, "a"), os.path.join(tmp_path, "b")
    os.mkdir(a)
    os.mkdir(b)
    real, link = os.path.join(b, "real.csv"), os.path.join(a, "link.csv")
    existing(real, "old\n")
    os.symlink(os.path.join("..", "b", "real.csv"), link)
    ok("convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", link)
    assert os.readlink(link) == os.path.join("..", "b", "real.csv")
    assert np.array_equal(read_numbers(real), want)
    assert leftovers(a, b) == []
    # a dangling link: its target is created
    os.unlink(real)
    ok("convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", link)
    assert os.path.islink(link) and os.path.isfile(real)
    assert np.array_equal(read_numbers(real), want)


# -- replacing a file: its mode and owner, and files that are not to be written -----------------------


def test_a_replaced_file_keeps_its_mode_and_owner(tmp_path: object, quats: tuple) -> None:
    src, want = quats
    dst = os.path.join(tmp_path, "o.csv")
    existing(dst, "old\n", 0o640)
    uid, gid = (1234, 5678) if os.geteuid() == 0 else (os.geteuid(), os.getegid())
    os.chown(dst, uid, gid)
    ok("convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst)
    st = os.stat(dst)
    assert stat.S_IMODE(st.st_mode) == 0o640 and (st.st_uid, st.st_gid) == (uid, gid)
    assert np.array_equal(read_numbers(dst), want)


def test_a_new_file_follows_the_umask(tmp_path: object, quats: tuple) -> None:
    src, _ = quats
    dst = os.path.join(tmp_path, "new.csv")
    old = os.umask(0o027)
    try:
        ok("convert", "--from", "quat", "-i", src, "-o", dst)
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(dst).st_mode) == 0o640


def test_a_read_only_file_is_not_replaced(tmp_path: object, quats: tuple) -> None:
    """As ``mv`` and ``cp -i`` would ask first, even of root: the write bits say no."""
    src, _ = quats
    dst = os.path.join(tmp_path, "keep.csv")
    existing(dst, "precious\n", 0o444)
    err = fails("convert", "--from", "quat", "-i", src, "-o", dst)
    assert dst in err and "read-only" in err and "0444" in err
    with open(dst) as f:
        assert f.read() == "precious\n"
    assert stat.S_IMODE(os.stat(dst).st_mode) == 0o444
    assert leftovers(tmp_path) == []


# -- the input as the output ----------------------------------------------------------------------


def test_the_input_is_not_replaced_without_in_place(tmp_path: object, quats: tuple) -> None:
    src, _ = quats
    with open(src, "rb") as f:
        before = f.read()
    hard, soft = os.path.join(tmp_path, "hard.csv"), os.path.join(tmp_path, "soft.csv")
    os.link(src, hard)
    os.symlink("in.csv", soft)
    for dst in (src, hard, soft):
        err = fails("convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst)
        assert "is the input" in err and "--in-place" in err and dst in err
    with open(src, "rb") as stdin:
        p = subprocess.run(COMMAND + ["-i", "-", "-o", hard], stdin=stdin, capture_output=True, timeout=120)
    assert p.returncode == 2 and b"is the input" in p.stderr
    with open(src, "rb") as f:
        assert f.read() == before
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("fmt", ["csv", "npy", "parquet"])
def test_in_place_replaces_the_input_once_it_is_read(tmp_path: object, fmt: str) -> None:
    """Large enough for several blocks of every reader, so the input is still being read after the first write."""
    n = 150_000
    q = unit_quats(n, 12)
    path = os.path.join(tmp_path, f"poses.{fmt}")
    if fmt == "csv":
        write_quat_csv(path, q)
    elif fmt == "npy":
        np.save(path, q)
    else:
        pq.write_table(pa.table({k: q[:, i] for i, k in enumerate(("qw", "qx", "qy", "qz"))}), path)
    os.chmod(path, 0o600)
    with open(path, "rb") as f:
        before = f.read()
    held = open(path, "rb")  # the old file stays readable where it was open: replaced, not overwritten
    try:
        ok("convert", "--from", "quat", "--to", "rotvec", "-i", path, "--in-place")
        assert held.read() == before
    finally:
        held.close()
    assert np.array_equal(read_numbers(path, fmt), ops.rotvec_from_quat(ops.quat_normalize(q)))
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o600
    assert leftovers(tmp_path) == []
    other = os.path.join(tmp_path, "other.csv")
    assert "--in-place" in fails("convert", "--from", "rotvec", "-i", path, "-o", other, "--in-place")
    assert "--in-place" in fails("convert", "--from", "rotvec", "-i", "-", "--in-place", stdin=b"rx,ry,rz\n0,0,0\n")


# -- paths that name no file, formats that are not known ----------------------------------------------


def test_a_folder_or_a_path_through_a_file_is_named_as_given(tmp_path: object, quats: tuple) -> None:
    src, _ = quats
    folder = os.path.join(tmp_path, "out")
    os.mkdir(folder)
    for dst in (folder + os.sep, folder, os.path.join(tmp_path, "missing") + os.sep, src + os.sep,
                os.path.join(src, "x.csv"), os.path.join(tmp_path, "missing", "x.csv")):  # fmt: skip
        err = fails("convert", "--from", "quat", "-i", src, "-o", dst)
        assert f"cannot write {dst}:" in err and ".part" not in err
    assert os.listdir(folder) == [] and leftovers(tmp_path) == []
    assert not os.path.exists(os.path.join(tmp_path, "missing"))


def test_an_unknown_extension_is_refused(tmp_path: object, quats: tuple) -> None:
    src, want = quats
    dst = os.path.join(tmp_path, "o.npz")
    err = fails("convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst)
    assert ".npz" in err and "csv" in err and "npy" in err and "parquet" in err and "--output-format" in err
    assert "extension" in fails("interpolate", "--from", "quat", "1 0 0 0", "0 0 0 1", "-o", dst)
    assert sorted(os.listdir(tmp_path)) == ["in.csv"]
    ok("convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst, "--output-format", "npy")
    assert np.array_equal(np.load(dst), want)


# -- interrupted ------------------------------------------------------------------------------------


def interrupted(folder: str, fmt: str, chunks: int) -> tuple[int, str]:
    """Exit status and stderr of a conversion sent SIGINT once it has written output.

    Its input is a pipe that still owes rows after ``chunks`` chunks, so the run cannot
    end before the signal comes, however busy the machine is.
    """
    from orientation.cli.io import CHUNK_ROWS

    q = unit_quats((chunks + 1) * CHUNK_ROWS, 13)
    buf = io.BytesIO()
    np.save(buf, q)
    data = buf.getvalue()
    sent = data[: len(data) - q.nbytes + chunks * CHUNK_ROWS * 32]
    dst = os.path.join(folder, f"out.{fmt}")
    with fed(COMMAND[3:] + ["-i", "-", "--input-format", "npy", "-o", dst], sent) as proc:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if any(os.path.getsize(p) > 0 for p in (os.path.join(folder, n) for n in leftovers(folder)) if os.path.exists(p)):
                break
            time.sleep(0.005)
        assert proc.poll() is None, proc.stderr.read().decode()
        proc.send_signal(signal.SIGINT)
        status = proc.wait(timeout=60)
        err = proc.stderr.read().decode()
    return status, err


@pytest.mark.parametrize("fmt, chunks", [("parquet", (1, 2, 3)), ("csv", (2,)), ("npy", (2,))])
def test_ctrl_c_while_writing_says_one_line_and_leaves_nothing(tmp_path: object, fmt: str, chunks: tuple) -> None:
    """At several moments for Parquet, whose writer, once collected, used to report the file it lost."""
    for n in chunks:
        assert interrupted(tmp_path, fmt, n) == (130, "orientation: interrupted\n")
        assert os.listdir(tmp_path) == []
