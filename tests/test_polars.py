"""orientation.polars: the expression namespace, eager, lazy and streaming, equal bit for bit to
the same conversion through numpy; struct and array outputs; conventions by name; nulls."""

from __future__ import annotations

import numpy as np
import pytest

pl = pytest.importorskip("polars", reason="orientation.polars needs polars (the 'polars' extra)")
pytest.importorskip("pyarrow", reason="orientation.polars needs pyarrow (the 'polars' extra)")

import orientation.polars as op  # noqa: E402
from orientation import Rotation, conventions  # noqa: E402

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
