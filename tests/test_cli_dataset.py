"""``orientation convert`` on a dataset: a directory or glob of Parquet and CSV files to a
Parquet dataset, locally or on a real distributed.LocalCluster (2 worker processes); parts
written atomically, a re-run keeping exactly the parts that verify, a killed worker leaving
the result identical to one machine's."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pa = pytest.importorskip("pyarrow", reason="datasets need pyarrow (the 'arrow' extra)")
import pyarrow.csv as pcsv  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

from orientation import Rotation  # noqa: E402
from orientation.cli import main  # noqa: E402

COLS = ["qw", "qx", "qy", "qz"]
EULER = ["ZYX_1", "ZYX_2", "ZYX_3"]


def _table(n: int, seed: int) -> pa.Table:
    q = Rotation.random(n, rng=seed).as_quat()
    return pa.table({"id": np.arange(n) + 1000 * seed, **{c: q[:, j] for j, c in enumerate(COLS)}, "tag": [f"r{seed}"] * n})


def _dataset(root: Path, sizes=(300, 1, 250, 0)) -> Path:
    src = root / "in"
    (src / "sub").mkdir(parents=True)
    for k, n in enumerate(sizes):
        pq.write_table(_table(n, k), src / f"part-{k}.parquet", row_group_size=100)
    t = _table(40, 9).rename_columns(["id", "QW", "qx", "qy", "QZ", "tag"])  # header names in any case
    pcsv.write_csv(t, src / "sub" / "more.csv")
    (src / "notes.txt").write_text("not a table")
    return src


def _run(*args: str, capsys=None) -> tuple[int, str]:
    status = main(["convert", "--from", "quat", "--to", "euler:ZYX", *args])
    err = capsys.readouterr().err if capsys is not None else ""
    return status, err


def _read(out: Path) -> dict[str, pa.Table]:
    return {str(p.relative_to(out)): pq.read_table(p) for p in sorted(out.rglob("*.parquet"))}


def test_local_dataset_matches_the_single_file_command(tmp_path, capsys):
    src = _dataset(tmp_path)
    status, err = _run("-i", str(src), "-o", str(tmp_path / "out"), capsys=capsys)
    assert status == 0, err
    assert "5 parts, 591 rows" in err
    got = _read(tmp_path / "out")
    assert sorted(got) == ["part-0.parquet", "part-1.parquet", "part-2.parquet", "part-3.parquet", "sub/more.parquet"]
    for name, table in got.items():
        single = tmp_path / "single.parquet"
        given = src / name.replace("sub/more.parquet", "sub/more.csv")
        assert main(["convert", "--from", "quat", "--to", "euler:ZYX", "-i", str(given), "-o", str(single)]) == 0
        expected = pq.read_table(single)
        assert table.column_names == ["id", "tag", *EULER]
        for c in table.column_names:
            assert table[c].to_pylist() == expected[c].to_pylist(), (name, c)
    assert not list((tmp_path / "out").rglob("*.tmp-*"))


def test_glob_and_errors(tmp_path, capsys):
    src = _dataset(tmp_path)
    status, err = _run("-i", str(src / "part-*.parquet"), "-o", str(tmp_path / "g"), capsys=capsys)
    assert status == 0 and sorted(_read(tmp_path / "g")) == [f"part-{k}.parquet" for k in range(4)]
    bad = _table(30, 5).to_pandas()
    bad.loc[17, "qy"] = np.nan
    pq.write_table(pa.Table.from_pandas(bad, preserve_index=False), src / "part-5.parquet")
    status, err = _run("-i", str(src), "-o", str(tmp_path / "b"), capsys=capsys)
    assert status == 2 and err == f"orientation: error: {src / 'part-5.parquet'}: row 18: quat: quaternion is not finite (contains NaN or infinity): got {bad.loc[17, COLS].tolist()}\n"
    assert not (tmp_path / "b" / "part-5.parquet").exists() and not list((tmp_path / "b").rglob("*.tmp-*"))
    status, err = _run("-i", str(tmp_path / "nothing-*.csv"), "-o", str(tmp_path / "n"), capsys=capsys)
    assert status == 2 and "no Parquet or CSV files there" in err
    status, err = _run("-i", str(src), "-o", "-", capsys=capsys)
    assert status == 2 and "give -o DIR" in err
    status, err = _run("-i", str(src), "-o", str(tmp_path / "s"), "--skip-invalid", capsys=capsys)
    assert status == 2 and "--skip-invalid is not available when converting a dataset" in err


def test_rerun_keeps_verified_parts_and_redoes_the_others(tmp_path, capsys):
    src = _dataset(tmp_path)
    out = tmp_path / "out"
    assert _run("-i", str(src), "-o", str(out), capsys=capsys)[0] == 0
    first = _read(out)
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("*.parquet")}
    status, err = _run("-i", str(src), "-o", str(out), capsys=capsys)
    assert status == 0 and "(5 parts already complete, verified and kept)" in err
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*.parquet")} == stamps
    # a part damaged in place (same rows, other values), one deleted, one left half-written
    damaged = out / "part-2.parquet"
    footer = {k: v for k, v in pq.ParquetFile(damaged).metadata.metadata.items() if k.startswith(b"orientation")}
    t = pq.read_table(damaged)
    t = t.set_column(t.column_names.index("ZYX_2"), "ZYX_2", pa.array(np.zeros(len(t))))
    with pq.ParquetWriter(damaged, t.schema) as w:
        w.write_table(t)
        w.add_key_value_metadata(footer)
    os.remove(out / "part-0.parquet")
    (out / "part-1.parquet.tmp-dead").write_bytes(b"PAR1 half")
    status, err = _run("-i", str(src), "-o", str(out), capsys=capsys)
    assert status == 0 and "(3 parts already complete, verified and kept)" in err
    kept = {p for p, s in stamps.items() if p.exists() and p.stat().st_mtime_ns == s}
    assert {p.name for p in kept} == {"part-1.parquet", "part-3.parquet", "more.parquet"}
    assert _read(out) == first and not list(out.rglob("*.tmp-*"))
    # another conversion of the same input is no "complete part" of this one
    status, err = main(["convert", "--from", "quat", "--to", "euler:ZYX", "--degrees", "-i", str(src), "-o", str(out)]), capsys.readouterr().err
    assert status == 0 and "already complete" not in err


distributed = pytest.importorskip("distributed", reason="--engine dask needs distributed (the 'dask' extra)")


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", worker_dashboard_address=None
    ) as c, distributed.Client(c) as client:  # fmt: skip
        yield c, client


def test_dask_engine_matches_local(tmp_path, capsys, cluster):
    src = _dataset(tmp_path)
    assert _run("-i", str(src), "-o", str(tmp_path / "local"), capsys=capsys)[0] == 0
    status, err = _run("-i", str(src), "-o", str(tmp_path / "dask"), "--engine", "dask", "--scheduler", cluster[0].scheduler_address, capsys=capsys)
    assert status == 0, err
    assert _read(tmp_path / "dask") == _read(tmp_path / "local")
    status, err = _run("-i", str(src), "-o", str(tmp_path / "x"), "--scheduler", cluster[0].scheduler_address, capsys=capsys)
    assert status == 2 and "use it with --engine dask" in err


def test_a_killed_worker_leaves_the_result_identical(tmp_path, capsys, cluster):
    address, client = cluster[0].scheduler_address, cluster[1]
    src = tmp_path / "in"
    src.mkdir()
    for k in range(8):
        pq.write_table(_table(200_000, k), src / f"p{k}.parquet")
    assert _run("-i", str(src), "-o", str(tmp_path / "local"), capsys=capsys)[0] == 0
    pids = client.run(os.getpid)
    result: dict[str, int] = {}
    job = threading.Thread(target=lambda: result.setdefault("status", main([
        "convert", "--from", "quat", "--to", "euler:ZYX", "-i", str(src), "-o", str(tmp_path / "dask"),
        "--engine", "dask", "--scheduler", address, "--quiet"])))  # fmt: skip
    job.start()
    killed = None
    deadline = time.monotonic() + 60
    while killed is None and job.is_alive() and time.monotonic() < deadline:
        for worker, keys in client.processing().items():
            if any("convert_part" in str(k) for k in keys) and worker in pids:
                os.kill(pids[worker], signal.SIGKILL)
                killed = worker
                break
        time.sleep(0.005)
    job.join(120)
    assert killed is not None, "the job ended before a worker could be killed in it"
    assert result.get("status") == 0
    assert _read(tmp_path / "dask") == _read(tmp_path / "local")
    assert not list((tmp_path / "dask").rglob("*.tmp-*"))
    client.wait_for_workers(2, timeout=60)  # the nanny restarts it for the tests after
