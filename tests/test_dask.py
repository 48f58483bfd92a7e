"""orientation.dask on a real distributed.LocalCluster (2 worker processes, 1 thread each):
results equal bit for bit to one machine's, meta right, last axis never split, interpolation
exact across partition boundaries, kernels compiled once per worker (also without a
writable cache directory)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("dask.dataframe", reason="orientation.dask needs dask[dataframe] (the 'dask' extra)")
distributed = pytest.importorskip("distributed", reason="orientation.dask's tests need distributed (the 'dask' extra)")

import dask.array as da  # noqa: E402
import dask.dataframe as dd  # noqa: E402
import pandas as pd  # noqa: E402

from orientation import Rotation, RotationSpline, Slerp  # noqa: E402
from orientation import dask as odask  # noqa: E402
from orientation.functional import quat_canonical  # noqa: E402

Q = Rotation.random(1000, rng=3).as_quat()
EULER = Rotation.from_quat(Q).as_euler("ZYX")
COLS = ["qw", "qx", "qy", "qz"]


def _cluster(**kwargs):
    return distributed.LocalCluster(
        n_workers=kwargs.pop("n_workers", 2), threads_per_worker=1, processes=True, dashboard_address=":0",
        worker_dashboard_address=None, **kwargs,
    )  # fmt: skip


@pytest.fixture(scope="module")
def client():
    with _cluster() as cluster, distributed.Client(cluster) as c:
        yield c


def test_array_last_axis_rechunked_whole_or_refused(client):
    x = da.from_array(Q, chunks=(250, 2))
    out = odask.convert_array(x, "quat", "euler:ZYX")
    assert out.chunks == ((250,) * 4, (3,))
    np.testing.assert_array_equal(out.compute(), EULER)
    with pytest.raises(ValueError, match=r"expected the last axis .* in one chunk, got chunks \(2, 2\)"):
        odask.convert_array(x, rechunk=False)
    with pytest.raises(ValueError, match=r"expected an array of shape \(\.\.\., 4\) for quat, got \(1000, 3\)"):
        odask.convert_array(da.from_array(EULER))
    m = odask.convert_array(da.from_array(Q.reshape(10, 100, 4), chunks=(3, 50, 4)), "quat", "matrix")
    np.testing.assert_array_equal(m.compute(), Rotation.from_quat(Q).as_matrix().reshape(10, 100, 9))


def test_dataframe_meta_and_values(client):
    pdf = pd.DataFrame({"id": np.arange(len(Q)), **{c: Q[:, j] for j, c in enumerate(COLS)}})
    df = dd.from_pandas(pdf, npartitions=4)
    out = odask.convert_dataframe(df, to="ros")
    got = out.compute()
    assert list(out.columns) == list(got.columns) == ["id", *COLS, "ros_roll", "ros_pitch", "ros_yaw"]
    assert dict(out.dtypes) == dict(got.dtypes)
    from orientation import arrow

    np.testing.assert_array_equal(got[["ros_roll", "ros_pitch", "ros_yaw"]].to_numpy(), arrow.convert_rows(Q, "quat", "ros"))
    alone = odask.convert_dataframe(df, COLS, "quat", "rotvec", out_columns=["a", "b", "c"], keep=False)
    assert list(alone.compute().columns) == ["a", "b", "c"]
    pdf.loc[600, "qx"] = np.nan
    with pytest.raises(ValueError, match=r"partition 2, row 100: quat: quaternion is not finite \(contains NaN or infinity\): got \["):
        odask.convert_dataframe(dd.from_pandas(pdf, npartitions=4)).compute()


def _tracks() -> pd.DataFrame:
    rng = np.random.default_rng(5)
    frames = []
    for g, n in enumerate((40, 3, 90, 1, 25)):
        t = np.cumsum(rng.uniform(0.05, 0.4, n)) + rng.uniform(0, 2)
        q = Rotation.random(n, rng=rng).as_quat()
        frames.append(pd.DataFrame({"track": g, "t": t, **{c: q[:, j] for j, c in enumerate(COLS)}}))
    return pd.concat(frames, ignore_index=True)


def _by_hand(pdf: pd.DataFrame, step: float, cls) -> np.ndarray:
    """Each track's curve on one machine, at the multiples of step within its keys."""
    out = []
    for _, rows in pdf.groupby("track"):
        t = rows["t"].to_numpy()
        grid = np.arange(np.ceil(t[0] / step), np.floor(t[-1] / step) + 1) * step
        grid = grid[(grid >= t[0]) & (grid <= t[-1])]
        if len(t) == 1:
            continue
        out.append(quat_canonical(cls(t, Rotation.from_quat(rows[COLS].to_numpy()))(grid).as_quat().reshape(-1, 4)))
    return np.concatenate(out)


@pytest.mark.parametrize("npartitions", [1, 7])
def test_slerp_exact_across_partition_boundaries(client, npartitions):
    pdf = _tracks()
    df = dd.from_pandas(pdf, npartitions=npartitions, sort=False)
    got = odask.resample(df, 0.1).compute()
    one = odask.resample(pdf, 0.1)
    pd.testing.assert_frame_equal(got.reset_index(drop=True), one.reset_index(drop=True), check_exact=True)
    np.testing.assert_array_equal(got[got.track != 3][COLS].to_numpy(), _by_hand(pdf, 0.1, Slerp))


def test_spline_across_partition_boundaries(client):
    pdf = _tracks()
    got = odask.resample(dd.from_pandas(pdf, npartitions=7, sort=False), 0.1, method="spline").compute()
    one = _by_hand(pdf, 0.1, RotationSpline)
    np.testing.assert_allclose(got[got.track != 3][COLS].to_numpy(), one, rtol=0, atol=16 * np.finfo(float).eps)


def test_unsorted_tracks_refused(client):
    pdf = _tracks()
    pdf.loc[10, "t"] = pdf.loc[9, "t"]
    with pytest.raises(ValueError, match=r"sorted by 'track', then strictly increasing 't'.*track 0"):
        odask.resample(dd.from_pandas(pdf, npartitions=3, sort=False), 0.1).compute()


# MRP: a conversion with no loop compiled ahead of time (_kernels.AOT_SIGNATURES), so the
# workers' numba compiles or loads its kernel
def test_workers_compile_each_kernel_once(client):
    x = da.from_array(Q, chunks=(50, 4))
    odask.convert_array(x, "quat", "mrp").compute()
    before = client.run(odask.kernel_counts)
    with distributed.get_task_stream(client) as stream:
        for _ in range(3):
            odask.convert_array(x, "quat", "mrp").compute()
    tasks = {}
    for t in stream.data:
        tasks[t["worker"]] = tasks.get(t["worker"], 0) + 1
    after = client.run(odask.kernel_counts)
    assert len(after) == 2 and all(n >= 10 for n in tasks.values()), tasks  # both workers ran many tasks
    assert after == before  # ... and compiled or loaded nothing more
    for c in after.values():
        assert c["kernels"]["rotvec.mrp_from_quat_rows"] == 1
        assert c["compiled"] + c["from_cache"] == sum(c["kernels"].values())


PRELOAD = '''
def dask_setup(worker):
    """Every cache location unwritable: numba's and this package's roots under /proc."""
    import orientation._kernels as k

    k._cache_dir.cache_clear()
    k._disk_cache.cache_clear()
    k._cache_roots = lambda: iter(["/proc/orientation-cache"])
'''


def test_workers_without_a_writable_cache_compile_once_in_memory(tmp_path):
    script = tmp_path / "no_cache.py"
    script.write_text(PRELOAD)
    with _cluster(n_workers=1, preload=[str(script)], env={"NUMBA_CACHE_DIR": "/proc/x"}) as cluster, distributed.Client(cluster) as c:
        x = da.from_array(Q, chunks=(100, 4))
        np.testing.assert_array_equal(odask.convert_array(x, "quat", "mrp").compute(), Rotation.from_quat(Q).as_mrp())
        odask.convert_array(x, "quat", "mrp").compute()
        (counts,) = c.run(odask.kernel_counts).values()
    assert counts["cache"] is None and counts["from_cache"] == 0
    assert counts["compiled"] == sum(counts["kernels"].values()) >= 1
    assert counts["kernels"]["rotvec.mrp_from_quat_rows"] == 1
