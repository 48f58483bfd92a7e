"""orientation.polars: the expression namespace, eager, lazy and streaming, equal bit for bit to
the same conversion through numpy (block by block, chunk by chunk); struct and array outputs;
conventions by name; nulls; no full-size copy beyond the output."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

pl = pytest.importorskip("polars", reason="orientation.polars needs polars (the 'polars' extra)")
pytest.importorskip("pyarrow", reason="orientation.polars needs pyarrow (the 'polars' extra)")

import orientation.polars as op  # noqa: E402
from orientation import Rotation, conventions  # noqa: E402
from orientation import arrow as oa  # noqa: E402
from orientation._validate import OrientationWarning  # noqa: E402
from orientation.functional import euler_from_quat, matrix_from_quat, quat_normalize  # noqa: E402

Q = Rotation.random(300, rng=7).as_quat()
EULER = Rotation.from_quat(Q).as_euler("ZYX")
COLS = ["qw", "qx", "qy", "qz"]


def _frame() -> pl.DataFrame:
    return pl.DataFrame({"id": np.arange(len(Q)), **{c: Q[:, j] for j, c in enumerate(COLS)}}).with_columns(
        q=pl.concat_arr(COLS)
    )


def _struct(df: pl.DataFrame, name: str) -> np.ndarray:
    return df[name].struct.unnest().to_numpy()


def test_namespace_on_an_array_column_gives_a_struct():
    df = _frame().with_columns(e=pl.col("q").orientation.to_euler("ZYX"))
    assert df.schema["e"] == pl.Struct({"ZYX_1": pl.Float64, "ZYX_2": pl.Float64, "ZYX_3": pl.Float64})
    np.testing.assert_array_equal(_struct(df, "e"), EULER)


def test_several_columns_and_array_output():
    df = _frame().select(
        m=pl.struct(COLS).orientation.to_matrix(),
        e=op.convert(COLS, "quat", "euler:ZYX", output="array"),
    )
    assert df.schema["m"] == pl.Array(pl.Float64, 9)
    np.testing.assert_array_equal(df["m"].to_numpy(), Rotation.from_quat(Q).as_matrix().reshape(-1, 9))
    np.testing.assert_array_equal(df["e"].to_numpy(), EULER)


def test_list_column_and_convention_by_name():
    df = _frame().with_columns(ql=pl.col("q").cast(pl.List(pl.Float64)))
    got = df.select(r=pl.col("ql").orientation.convert(to="ros"))
    assert got.schema["r"].to_schema() == {f"ros_{a}": pl.Float64 for a in conventions.get("ros").angle_names}
    expected = conventions.ROS.from_rotation(Rotation.from_quat(Q))
    # the facade normalises once more than the quat representation does: a few eps apart
    np.testing.assert_allclose(_struct(got, "r"), expected, rtol=0, atol=4 * np.finfo(float).eps * np.pi)
    bad = pl.DataFrame({"ql": [[1.0, 0.0, 0.0]]})
    with pytest.raises(Exception, match="4"):
        bad.select(pl.col("ql").orientation.to_euler())


def test_lazy_and_streaming_agree_with_eager():
    lazy = _frame().lazy().filter(pl.col("id") % 3 != 0).with_columns(e=pl.col("q").orientation.to_euler("ZYX", degrees=True))
    keep = np.arange(len(Q)) % 3 != 0
    expected = Rotation.from_quat(Q[keep]).as_euler("ZYX", degrees=True)
    for engine in ("in-memory", "streaming"):
        np.testing.assert_array_equal(_struct(lazy.collect(engine=engine), "e"), expected)


def test_nulls_propagate_by_default_or_are_refused():
    df = _frame().with_columns(qx=pl.when(pl.col("id") == 5).then(None).otherwise(pl.col("qx")))
    out = df.select(e=pl.struct(COLS).orientation.to_euler())
    assert out["e"].is_null().to_list() == [i == 5 for i in range(len(Q))]
    np.testing.assert_array_equal(_struct(out, "e")[np.arange(len(Q)) != 5], EULER[np.arange(len(Q)) != 5])
    with pytest.raises(Exception, match=r"row 5 has a null \(qx\)"):
        df.select(pl.struct(COLS).orientation.to_euler(nulls="refuse"))


def test_bad_names_and_rows_say_what_arrived():
    with pytest.raises(ValueError, match="unknown representation or convention 'nope'"):
        pl.col("q").orientation.convert(to="nope")
    zero = pl.DataFrame({"q": [[1.0, 0, 0, 0], [0.0, 0, 0, 0]]}, schema={"q": pl.Array(pl.Float64, 4)})
    with pytest.raises(Exception, match=r"row 1: quat"):
        zero.select(pl.col("q").orientation.to_euler())
    with pytest.raises(Exception, match="expected an Array, List or Struct column"):
        pl.DataFrame({"q": [1.0]}).select(pl.col("q").orientation.to_euler())


# -- block by block: the bits of one numpy call, and no full-size copy beyond the output ----------


@pytest.fixture
def small_blocks(monkeypatch):
    """Blocks of 7 rows: every frame here spans many, with a short last one in each chunk."""
    monkeypatch.setattr(oa, "BLOCK", 7)


def _chunked(df: pl.DataFrame) -> pl.DataFrame:
    out = pl.concat([df[:100], df[100:101], df[101:]], rechunk=False)
    assert out.n_chunks() == 3
    return out


NULL_ROWS = [5, 99, 100, 150, 299]


def test_blocks_and_chunks_give_the_bits_of_one_numpy_call(small_blocks):
    qn = quat_normalize(Q)  # the numpy path: the functional layer on the (n, 4) array
    expected = {"e": euler_from_quat(qn, "ZYX"), "m": matrix_from_quat(qn).reshape(-1, 9), "q": qn}
    df = _chunked(_frame().with_columns(ql=pl.col("q").cast(pl.List(pl.Float64))))
    for column in (pl.col("q"), pl.struct(COLS), pl.col("ql")):
        ns = column.orientation
        got = df.select(e=ns.to_euler("ZYX"), ea=ns.to_euler("ZYX", output="array"), m=ns.to_matrix(), q=ns.to_quat("quat"))
        np.testing.assert_array_equal(_struct(got, "e"), expected["e"])
        np.testing.assert_array_equal(got["ea"].to_numpy(), expected["e"])
        np.testing.assert_array_equal(got["m"].to_numpy(), expected["m"])
        np.testing.assert_array_equal(_struct(got, "q"), expected["q"])
    # a Series of several chunks handed over at once (the streaming engine does) is one output
    for series in (df["q"], df.select(s=pl.struct(COLS))["s"]):
        assert series.n_chunks() == 3
        out = op._batch(series, oa.representation("quat"), oa.representation("euler:ZYX"), None, "propagate", "struct")
        np.testing.assert_array_equal(out.struct.unnest().to_numpy(), expected["e"])


def test_null_rows_across_blocks_and_chunks(small_blocks):
    is_null = pl.col("id").is_in(NULL_ROWS)
    df = _chunked(_frame().with_columns(qx=pl.when(is_null).then(None).otherwise(pl.col("qx"))))
    df = df.with_columns(q=pl.when(is_null).then(None).otherwise(pl.col("q")))
    keep = ~np.isin(np.arange(len(Q)), NULL_ROWS)
    expected = euler_from_quat(quat_normalize(Q), "ZYX")
    for column in (pl.col("q"), pl.struct(COLS)):
        got = df.select(e=column.orientation.to_euler(), a=column.orientation.to_euler(output="array"))
        for name in ("e", "a"):
            assert got[name].is_null().to_list() == (~keep).tolist()
        np.testing.assert_array_equal(_struct(got, "e")[keep], expected[keep])
        np.testing.assert_array_equal(np.stack(got["a"].drop_nulls().to_list()), expected[keep])
    one = _chunked(_frame().with_columns(qx=pl.when(pl.col("id") == 150).then(None).otherwise(pl.col("qx"))))
    series = one.select(s=pl.struct(COLS))["s"]  # row 150 is row 49 of the third chunk
    with pytest.raises(ValueError, match=r"row 150 has a null \(qx\)"):
        op._batch(series, oa.representation("quat"), oa.representation("euler:ZYX"), None, "refuse", "struct")


def test_bad_row_named_in_a_later_block(small_blocks):
    q = Q.copy()
    q[123] = 0.0
    df = pl.DataFrame({"q": q}, schema={"q": pl.Array(pl.Float64, 4)})
    with pytest.raises(Exception, match=r"row 123: quat"):
        df.select(pl.col("q").orientation.to_euler())


def test_gimbal_lock_is_one_warning_counting_every_block(small_blocks):
    q = Q.copy()
    q[[3, 50, 299]] = [np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0]  # pitch 90 degrees: ZYX is locked
    with pytest.warns(OrientationWarning) as numpy_call:
        euler_from_quat(quat_normalize(q), "ZYX")
    df = pl.DataFrame({"q": q}, schema={"q": pl.Array(pl.Float64, 4)})
    with pytest.warns(OrientationWarning) as caught:
        df.select(pl.col("q").orientation.to_euler("ZYX"))
    assert [str(w.message) for w in caught] == [str(w.message) for w in numpy_call]
    assert str(caught[0].message).startswith("Gimbal lock detected: 3 of 300 rotations")


@pytest.mark.parametrize("column", ["q", "struct"])
@pytest.mark.parametrize("output", ["struct", "array"])
def test_no_full_size_array_but_the_output(column, output):
    # numpy's allocations, traced: the output and a few blocks. An (n, 4) copy of the input,
    # (n, 4) unit quaternions or an (n, 3) result transposed afterwards would each exceed it.
    n = 400_000
    q = np.random.default_rng(3).standard_normal((n, 4))
    df = pl.DataFrame({"q": q}, schema={"q": pl.Array(pl.Float64, 4)})
    df = df.with_columns(pl.col("q").arr.get(j).alias(c) for j, c in enumerate(COLS))
    expr = pl.col("q") if column == "q" else pl.struct(COLS)
    df.select(expr.orientation.to_euler(output=output))  # the kernels compiled, the imports done
    tracemalloc.start()
    try:
        got = df.select(e=expr.orientation.to_euler(output=output))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < n * 3 * 8 + 24 * 8 * oa.BLOCK
    e = _struct(got, "e") if output == "struct" else got["e"].to_numpy()
    np.testing.assert_array_equal(e, euler_from_quat(quat_normalize(q), "ZYX"))


def test_the_result_is_the_buffer_written_and_the_input_the_frame_s(monkeypatch):
    written, read = [], []
    convert_parts, read_parts = oa._convert_parts, oa._read

    def spy_convert(*args, **kwargs):
        written.append(convert_parts(*args, **kwargs))
        return written[-1]

    def spy_read(*args, **kwargs):
        got = read_parts(*args, **kwargs)
        read.append(got[0])
        return got

    monkeypatch.setattr(oa, "_convert_parts", spy_convert)
    monkeypatch.setattr(oa, "_read", spy_read)
    df = _frame()
    e = df.select(e=pl.struct(COLS).orientation.to_euler())["e"]
    a = df.select(a=pl.col("q").orientation.to_euler(output="array"))["a"]
    (columns, rows), (fields, q) = written, read
    assert [e.struct.field(f"ZYX_{j + 1}").to_numpy().ctypes.data for j in range(3)] == [c.ctypes.data for c in columns]
    assert a.to_numpy().ctypes.data == rows.ctypes.data
    assert [f.ctypes.data for f in fields] == [df[c].to_numpy().ctypes.data for c in COLS]
    assert q.ctypes.data == df["q"].to_numpy().ctypes.data
