"""The command's chunks converted in several threads: the same file, report and first error as one after another.

The conversion runs in-process (``orientation.cli.main``) with chunks of 50 rows, so
a file of a few thousand rows is many chunks in flight at once, on 1, 2 and 4
converting threads. Everything is checked against the library's own functions.
"""

from __future__ import annotations

import dataclasses
import threading
import time
import warnings

import numpy as np
import pytest

from orientation import cli, ops
from orientation.cli import io, pipeline
from orientation.cli.representations import lookup
from orientation.euler import euler_from_quat, gimbal_lock
from orientation.functional.euler import euler_from_quat_counted

from .test_cli import unit_quats

pq = pytest.importorskip("pyarrow.parquet")

CHUNK = 50
N = 40 * CHUNK + 17
WORKERS = [1, 2, 4]


@pytest.fixture
def small_chunks(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(io, "CHUNK_ROWS", CHUNK)


def _threads(monkeypatch: pytest.MonkeyPatch, n: int) -> None:
    monkeypatch.setattr(pipeline, "_workers", lambda: n)


def locked_quats(n: int, seed: int, rep: str = "euler:ZYX") -> tuple[np.ndarray, np.ndarray]:
    """Unit quaternions with a rotation at gimbal lock for ``rep`` every 37 rows (in most
    chunks, never all of one), and the mask of those rows."""
    q = unit_quats(n, seed)
    rows = np.arange(5, n, 37)
    r = lookup(rep)
    angles = np.random.default_rng(seed).uniform(-170, 170, (len(rows), 3)).round()
    for middle in range(3):  # the lock: 90 degrees (exact) for the angle the tool puts there
        a = angles.copy()
        a[:, middle] = 90.0
        locked = r.to_quat(a, True)
        if r.gimbal(locked).all():
            break
    q[rows] = locked
    mask = r.gimbal(q)
    assert np.array_equal(np.flatnonzero(mask), rows)
    return q, mask


def _read(path: str) -> np.ndarray:
    if path.endswith(".npy"):
        return np.load(path)
    t = pq.read_table(path)
    return np.column_stack([c.to_numpy() for c in t.columns])


@pytest.mark.parametrize("fmt", ["npy", "parquet"])
@pytest.mark.parametrize("workers", WORKERS)
def test_threads_write_the_library_result_in_file_order(
    tmp_path: object, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture, small_chunks: None,
    workers: int, fmt: str,
) -> None:  # fmt: skip
    _threads(monkeypatch, workers)
    q, mask = locked_quats(N, 3)
    src, dst = f"{tmp_path}/in.npy", f"{tmp_path}/out.{fmt}"
    np.save(src, q)
    args = ["convert", "--from", "quat", "--to", "euler:ZYX,matrix", "-i", src, "-o", dst]
    assert cli.main(args + (["--gimbal-column", "locked"] if fmt == "parquet" else [])) == 0
    got = _read(dst)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        angles = euler_from_quat(ops.quat_normalize(q), "ZYX")
    want = np.column_stack([angles, ops.matrix_from_quat(ops.quat_normalize(q)).reshape(N, 9)])
    assert np.array_equal(got[:, :12], want)  # bit for bit, every row in its place
    if fmt == "parquet":
        assert np.array_equal(got[:, 12], mask)
    err = capsys.readouterr().err
    assert f"warning: {mask.sum()} of {N} rows are at gimbal lock for euler:ZYX" in err


@pytest.mark.parametrize("workers", WORKERS)
def test_threads_skip_and_count_every_bad_row_and_name_the_first(
    tmp_path: object, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture, small_chunks: None,
    workers: int,
) -> None:  # fmt: skip
    _threads(monkeypatch, workers)
    q = unit_quats(N, 4)
    bad = [7 * CHUNK + 3, 2 * CHUNK + 9, 30 * CHUNK, 30 * CHUNK + 1]
    q[bad[0]] = 0.0
    q[bad[1], 2] = np.nan
    q[bad[2:]] = np.inf
    src, dst = f"{tmp_path}/in.npy", f"{tmp_path}/out.npy"
    np.save(src, q)
    args = ["convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst, "--skip-invalid"]
    assert cli.main(args) == 0
    keep = np.setdiff1d(np.arange(N), bad)
    assert np.array_equal(np.load(dst), ops.rotvec_from_quat(ops.quat_normalize(q[keep])))
    err = capsys.readouterr().err
    assert f"skipped 4 invalid rows of {N} (first: row {bad[1] + 1}: column qy is nan" in err


@pytest.mark.parametrize("workers", WORKERS[1:])
def test_the_first_bad_row_in_the_file_is_named_even_when_a_later_chunk_fails_first(
    tmp_path: object, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture, small_chunks: None,
    workers: int,
) -> None:  # fmt: skip
    """Chunk 1 (bad at its row 10) takes a second to check; chunk 2 (bad) fails at once."""
    _threads(monkeypatch, workers)
    q = unit_quats(6 * CHUNK, 5)
    q[CHUNK + 10] = 0.0
    q[2 * CHUNK + 1] = 0.0
    marker = q[CHUNK, 0]
    quat = lookup("quat")
    failed_later = threading.Event()

    def slow(v: np.ndarray, degrees: bool) -> np.ndarray:
        if v.ndim == 2 and len(v) and v[0, 0] == marker:  # chunk 1: wait until chunk 2 has failed (or a second)
            failed_later.wait(1.0)
        try:
            return quat.to_quat(v, degrees)
        except ValueError:
            if v.ndim == 2 and len(v) and v[0, 0] == q[2 * CHUNK, 0]:
                failed_later.set()
            raise

    monkeypatch.setattr(pipeline, "_checked", _checked_with(dataclasses.replace(quat, to_quat=slow)))
    src, dst = f"{tmp_path}/in.npy", f"{tmp_path}/out.npy"
    np.save(src, q)
    assert cli.main(["convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst]) == 2
    assert failed_later.is_set()  # the later chunk did fail first
    err = capsys.readouterr().err
    assert f"row {CHUNK + 11}: quat: quaternion is zero" in err and f"row {2 * CHUNK + 2}" not in err
    assert not any(p.name.startswith("out") for p in tmp_path.iterdir())  # nothing written


def _checked_with(source: object) -> object:
    """``pipeline._checked`` with the plan's source representation replaced by ``source``."""
    checked = pipeline._checked

    def call(chunk, reader, plan, names, to_quat):  # type: ignore[no-untyped-def]
        deg = plan.source.degrees(plan.degrees)
        return checked(chunk, reader, plan, names, lambda v: source.to_quat(v, deg))

    return call


def test_outputs_count_gimbal_lock_exactly_from_many_threads_at_once() -> None:
    """No warning filter in the way: each thread's count and mask are its own rows'."""
    plan = pipeline.Plan(lookup("quat"), [lookup("euler:ZYX"), lookup("unity")])
    chunks = [locked_quats(500 + 31 * i, 10 + i, "unity" if i % 2 else "euler:ZYX") for i in range(8)]
    got: dict[int, tuple] = {}
    start = threading.Barrier(len(chunks))

    def convert(i: int) -> None:
        start.wait()
        for _ in range(20):
            got[i] = pipeline._outputs(plan, ops.quat_normalize(chunks[i][0]))

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # and none is raised
        threads = [threading.Thread(target=convert, args=(i,)) for i in range(len(chunks))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    for i, (q, mask) in enumerate(chunks):
        outs, locks = got[i]
        assert np.array_equal(locks["unity" if i % 2 else "euler:ZYX"], mask)
        for name in ("euler:ZYX", "unity"):
            assert np.array_equal(locks[name], lookup(name).gimbal(ops.quat_normalize(q)))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            assert np.array_equal(outs[1], lookup("unity").from_quat(ops.quat_normalize(q), True))


def test_euler_from_quat_counted_is_euler_from_quat_with_its_count_and_no_warning() -> None:
    q, mask = locked_quats(1000, 20)
    for seq, degrees in [("ZYX", False), ("xyz", True), ("ZXZ", False)]:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            want = euler_from_quat(q, seq, degrees=degrees)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            angles, n = euler_from_quat_counted(q, seq, degrees=degrees)
            one, n_one = euler_from_quat_counted(q[5], seq, degrees=degrees)
        assert np.array_equal(angles, want)
        assert n == int(gimbal_lock(q, seq)[0].sum()) and (n > 0) == bool(caught)
        assert np.array_equal(one, want[5]) and n_one == int(gimbal_lock(q[5], seq)[0])
    assert euler_from_quat_counted(q, "ZYX")[1] == mask.sum() > 0
    with pytest.raises(ValueError, match="three"):
        euler_from_quat_counted(q, "ZY")


def test_a_slow_chunk_does_not_hold_the_others(
    tmp_path: object, monkeypatch: pytest.MonkeyPatch, small_chunks: None
) -> None:
    """With 2 threads, a chunk that takes 0.3 s is converted beside the next ones, and no more
    than 2 more are read meanwhile (not a timing of speed: which chunks were checked while
    the slow one was still running)."""
    _threads(monkeypatch, 2)
    q = unit_quats(8 * CHUNK, 6)
    marker = q[0, 0]
    quat = lookup("quat")
    during: list[int] = []
    slow_running = threading.Event()

    def to_quat(v: np.ndarray, degrees: bool) -> np.ndarray:
        if v.ndim == 2 and len(v) and v[0, 0] == marker:
            slow_running.set()
            time.sleep(0.3)
            slow_running.clear()
        elif slow_running.is_set() and v.ndim == 2:
            during.append(len(v))
        return quat.to_quat(v, degrees)

    monkeypatch.setattr(pipeline, "_checked", _checked_with(dataclasses.replace(quat, to_quat=to_quat)))
    src, dst = f"{tmp_path}/in.npy", f"{tmp_path}/out.npy"
    np.save(src, q)
    assert cli.main(["convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst]) == 0
    assert during  # the other thread went on meanwhile
    assert len(during) <= 2  # at most workers + 1 chunks read and not written: the slow one, 2 more
    assert np.array_equal(np.load(dst), ops.rotvec_from_quat(ops.quat_normalize(q)))


def test_a_failed_run_closes_the_readers_iterator_in_the_reading_thread(
    tmp_path: object, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture, small_chunks: None
) -> None:
    """Chunk 0 fails at once while the reading thread is still reading chunk 1: the reader's
    iterator is closed by the reading thread as it ends, not left to the garbage collector
    (which may run in any thread, one of the reader's own among them; gc is off here)."""
    import gc

    _threads(monkeypatch, 2)
    q = unit_quats(4 * CHUNK, 8)
    q[3] = 0.0
    closed_in: list[str] = []
    ended = threading.Event()
    chunks_of = io.NpyReader.__iter__

    def slow_chunks(self: io.NpyReader):  # type: ignore[no-untyped-def]
        try:
            for i, chunk in enumerate(chunks_of(self)):
                if i == 1:
                    time.sleep(0.3)  # chunk 0 fails meanwhile and the run ends
                yield chunk
        finally:
            closed_in.append(threading.current_thread().name)
            ended.set()

    monkeypatch.setattr(io.NpyReader, "__iter__", slow_chunks)
    src, dst = f"{tmp_path}/in.npy", f"{tmp_path}/out.npy"
    np.save(src, q)
    gc.disable()
    try:
        assert cli.main(["convert", "--from", "quat", "--to", "rotvec", "-i", src, "-o", dst]) == 2
        assert ended.wait(5.0), "the reader's iterator was left open"
    finally:
        gc.enable()
    assert closed_in == ["orientation-read"]
    assert "row 4: quat: quaternion is zero" in capsys.readouterr().err
