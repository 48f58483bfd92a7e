"""orientation.arrow: the Arrow layouts read as the kernels' rows (views where claimed, checked
by buffer address), results equal bit for bit to the same conversion through numpy (block by
block, with no full-size copy but the output), nulls refused with their row or propagated,
chunked arrays chunk by chunk."""

from __future__ import annotations

import subprocess
import sys
import tracemalloc

import numpy as np
import pytest

pa = pytest.importorskip("pyarrow", reason="orientation.arrow needs pyarrow (the 'arrow' extra)")

from orientation import Rotation  # noqa: E402
from orientation import arrow as oa  # noqa: E402
from orientation.functional import euler_from_quat, matrix_from_quat, quat_normalize  # noqa: E402

RNG = np.random.default_rng(16)
Q = Rotation.random(50, rng=16).as_quat()  # (w, x, y, z)
EULER = Rotation.from_quat(Q).as_euler("ZYX")  # the numpy path: the oracle of the views


def _list(rows: np.ndarray) -> pa.FixedSizeListArray:
    return pa.FixedSizeListArray.from_arrays(pa.array(rows.reshape(-1)), rows.shape[1])


def _address(a: pa.Array) -> int:
    """Address of the first value of a float array (its offset counted)."""
    return a.buffers()[1].address + a.offset * a.type.bit_width // 8


def test_core_import_loads_no_optional_stack():
    code = "import sys, orientation; print(sorted(m for m in ('pyarrow', 'polars', 'dask', 'distributed', 'pandas') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_fixed_size_list_is_read_without_copy_and_converts_as_numpy():
    arr = _list(Q)
    rows, valid = oa.values(arr)
    assert valid is None and rows.ctypes.data == _address(arr.values)
    out = oa.convert(arr, "quat", "euler:ZYX")
    assert out.type == pa.list_(pa.float64(), 3)
    np.testing.assert_array_equal(np.asarray(out.values).reshape(-1, 3), EULER)


def test_a_slice_is_a_view_at_its_offset():
    arr = _list(Q).slice(7, 20)
    rows, _ = oa.values(arr)
    assert rows.ctypes.data == _address(_list(Q).values) + 7 * 4 * 8
    np.testing.assert_array_equal(rows, Q[7:27])
    np.testing.assert_array_equal(oa.convert(arr, "quat", "euler:ZYX").flatten().to_numpy().reshape(-1, 3), EULER[7:27])


def test_float32_list_is_a_view_too():
    q32 = Q.astype(np.float32)
    arr = _list(q32)
    rows, _ = oa.values(arr)
    assert rows.dtype == np.float32 and rows.ctypes.data == _address(arr.values)


def test_tensor_extension_in_and_out_without_copy():
    arr = pa.FixedShapeTensorArray.from_numpy_ndarray(Q)
    rows, _ = oa.values(arr)
    assert rows.ctypes.data == _address(arr.storage.values)
    out = oa.convert(arr, "quat", "matrix")
    assert isinstance(out.type, pa.FixedShapeTensorType) and list(out.type.shape) == [3, 3]
    np.testing.assert_array_equal(out.to_numpy_ndarray(), Rotation.from_quat(Q).as_matrix())
    back = oa.convert(out, "matrix", "quat")
    np.testing.assert_array_equal(back.to_numpy_ndarray(), Rotation.from_matrix(out.to_numpy_ndarray()).as_quat())


def test_results_are_wrapped_without_copy():
    rows = np.ascontiguousarray(EULER)
    out = oa.array(rows, "list")
    assert _address(out.values) == rows.ctypes.data
    tensor = oa.array(rows, "tensor")
    assert _address(tensor.storage.values) == rows.ctypes.data


def test_struct_and_columns_layouts():
    names = ["qw", "qx", "qy", "qz"]
    cols = [pa.array(Q[:, j]) for j in range(4)]
    struct = pa.StructArray.from_arrays(cols, names=names)
    out = oa.convert(struct, "quat", "euler:ZYX")
    assert out.type.names == ["ZYX_1", "ZYX_2", "ZYX_3"]
    np.testing.assert_array_equal(np.column_stack([out.field(j) for j in range(3)]), EULER)
    got = oa.convert(cols, "quat", "euler:ZYX")
    assert isinstance(got, list) and len(got) == 3
    np.testing.assert_array_equal(np.column_stack(got), EULER)


def test_convention_by_name_and_degrees():
    arr = _list(Q)
    ros = oa.convert(arr, "quat", "ros")
    expected = Rotation.from_quat(Q).as_euler("ZYX")[:, ::-1]  # ROS: roll, pitch, yaw about fixed x, y, z
    np.testing.assert_allclose(ros.flatten().to_numpy().reshape(-1, 3), expected, rtol=0, atol=8 * np.finfo(float).eps)
    deg = oa.convert(arr, "quat", "euler:ZYX", degrees=True)
    np.testing.assert_array_equal(deg.flatten().to_numpy().reshape(-1, 3), Rotation.from_quat(Q).as_euler("ZYX", degrees=True))


def test_chunked_array_chunk_by_chunk():
    chunked = pa.chunked_array([_list(Q[:20]), _list(Q[20:21]), _list(Q[21:])])
    out = oa.convert(chunked, "quat", "euler:ZYX")
    assert [len(c) for c in out.chunks] == [20, 1, 29]
    np.testing.assert_array_equal(np.concatenate([c.flatten().to_numpy() for c in out.chunks]).reshape(-1, 3), EULER)


def test_nulls_refused_with_their_row_across_chunks():
    rows = Q[20:].reshape(-1).tolist()
    rows[5 * 4 + 2] = None  # a null component in row 5 of the second chunk
    chunked = pa.chunked_array([_list(Q[:20]), pa.FixedSizeListArray.from_arrays(pa.array(rows), 4)])
    with pytest.raises(ValueError, match=r"row 25 has a null \(component 2\).*nulls='propagate'"):
        oa.convert(chunked, "quat", "euler:ZYX")
    struct = pa.StructArray.from_arrays([pa.array(Q[:, 0]), pa.array([None if i == 3 else v for i, v in enumerate(Q[:, 1])])], names=["a", "b"])
    with pytest.raises(ValueError, match=r"row 3 has a null \(b\)"):
        oa.values(struct)


def test_nulls_propagated_row_wise():
    mask = np.zeros(len(Q), bool)
    mask[[0, 9, 49]] = True
    arr = pa.FixedSizeListArray.from_arrays(pa.array(Q.reshape(-1)), 4, mask=pa.array(mask))
    cols = [pa.array(Q[:, j], mask=mask if j == 1 else None) for j in range(4)]
    for data in (arr, cols, pa.StructArray.from_arrays(cols, names=list("wxyz"))):
        out = oa.convert(data, "quat", "euler:ZYX", nulls="propagate", layout="list")
        assert out.is_null().to_numpy(zero_copy_only=False).tolist() == mask.tolist()
        np.testing.assert_array_equal(np.asarray(out.values).reshape(-1, 3)[~mask], EULER[~mask])
    struct = oa.convert(arr, "quat", "euler:ZYX", nulls="propagate", layout="struct")
    columns = oa.convert(arr, "quat", "euler:ZYX", nulls="propagate", layout="columns")
    assert struct.is_null().to_numpy(zero_copy_only=False).tolist() == mask.tolist()
    assert all(c.is_null().to_numpy(zero_copy_only=False).tolist() == mask.tolist() for c in columns)
    np.testing.assert_array_equal(np.column_stack([struct.field(j) for j in range(3)])[~mask], EULER[~mask])


def test_bad_rows_named_across_chunks():
    bad = Q.copy()
    bad[33] = 0.0
    chunked = pa.chunked_array([_list(bad[:30]), _list(bad[30:])])
    with pytest.raises(ValueError, match=r"row 33: quat: .*got \[0.0, 0.0, 0.0, 0.0\]"):
        oa.convert(chunked, "quat", "euler:ZYX")
    bad[33] = [np.nan, 0, 0, 1]
    with pytest.raises(ValueError, match=r"row 33: quat: quaternion is not finite \(contains NaN or infinity\): got \[nan, 0.0, 0.0, 1.0\]"):
        oa.convert(_list(bad), "quat", "euler:ZYX")


def test_wrong_layouts_say_what_arrived():
    with pytest.raises(TypeError, match=r"expected a FixedSizeList.*got string"):
        oa.values(pa.array(["a"]))
    with pytest.raises(ValueError, match=r"expected rows of 4 numbers for quat .*got shape \(50, 3\)"):
        oa.convert(_list(EULER), "quat", "matrix")
    with pytest.raises(TypeError, match="expected float64 or float32 values, got int64"):
        oa.values(pa.FixedSizeListArray.from_arrays(pa.array([1, 2, 3, 4]), 4))


def test_convert_table_by_batches():
    table = pa.Table.from_batches([
        pa.record_batch([pa.array(Q[a:b, j]) for j in range(4)] + [pa.array(np.arange(a, b))], names=["qw", "qx", "qy", "qz", "id"])
        for a, b in ((0, 10), (10, 50))
    ])  # fmt: skip
    out = oa.convert_table(table, None, "quat", "euler:ZYX")
    assert out.column_names == ["qw", "qx", "qy", "qz", "id", "ZYX_1", "ZYX_2", "ZYX_3"]
    np.testing.assert_array_equal(np.column_stack([out[c].to_numpy() for c in ("ZYX_1", "ZYX_2", "ZYX_3")]), EULER)
    with pytest.raises(ValueError, match=r"missing \['rw'\]"):
        oa.convert_table(table, ["rw", "qx", "qy", "qz"])


def _numbers(out) -> np.ndarray:
    """Any result of convert() as rows (n, k), NaN in null rows."""
    if isinstance(out, list):  # columns
        return np.column_stack([c.fill_null(np.nan).to_numpy() for c in out])
    if isinstance(out, pa.ChunkedArray):
        return np.concatenate([_numbers(c) for c in out.chunks])
    if pa.types.is_struct(out.type):
        return _numbers(out.flatten())
    rows = np.asarray(out.values).reshape(len(out), -1).copy()
    rows[~out.is_valid().to_numpy(zero_copy_only=False)] = np.nan
    return rows


def test_blocks_give_the_bits_of_one_numpy_call(monkeypatch):
    monkeypatch.setattr(oa, "BLOCK", 7)  # 50 rows: blocks of 7, the last of 1 (of 2 in a chunk of 30)
    mask = np.isin(np.arange(len(Q)), [0, 6, 7, 20, 49])
    cols = [pa.array(Q[:, j], mask=mask if j == 2 else None) for j in range(4)]
    struct = pa.StructArray.from_arrays(cols, names=["qw", "qx", "qy", "qz"])
    listed = pa.FixedSizeListArray.from_arrays(pa.array(Q.reshape(-1)), 4, mask=pa.array(mask))
    expected = euler_from_quat(quat_normalize(Q), "ZYX")
    for data in (struct, listed, cols, pa.chunked_array([struct.slice(0, 20), struct.slice(20)])):
        for layout in ("struct", "columns", "list"):
            got = _numbers(oa.convert(data, "quat", "euler:ZYX", nulls="propagate", layout=layout))
            assert np.isnan(got).all(axis=1).tolist() == mask.tolist()
            np.testing.assert_array_equal(got[~mask], expected[~mask])
    matrix = oa.convert(_list(Q), "quat", "matrix", layout="struct")
    np.testing.assert_array_equal(_numbers(matrix), matrix_from_quat(quat_normalize(Q)).reshape(-1, 9))


def test_struct_to_struct_copies_nothing_full_size_but_the_output():
    n = 400_000
    q = np.random.default_rng(4).standard_normal((n, 4))
    struct = pa.StructArray.from_arrays([pa.array(q[:, j]) for j in range(4)], names=list("wxyz"))
    oa.convert(struct, "quat", "euler:ZYX")  # the kernels compiled
    tracemalloc.start()
    try:
        out = oa.convert(struct, "quat", "euler:ZYX")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < n * 3 * 8 + 24 * 8 * oa.BLOCK  # an (n, 4) gathered copy would not fit
    np.testing.assert_array_equal(_numbers(out), euler_from_quat(quat_normalize(q), "ZYX"))
