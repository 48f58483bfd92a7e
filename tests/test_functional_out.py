"""``out=`` of the functional layer's batch conversions: the same bits, written where asked.

Each result is checked bit for bit against the same call without ``out`` (itself checked
against mpmath in test_accuracy), for batches, single items, float32, strided and
memory-mapped outputs; and every wrong ``out`` is refused with what was expected.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from orientation import functional as F

from .test_cli import unit_quats

# name: (function of (input, out), input maker (batch shape, rng) -> array, result tail)
CASES = {
    "quat_normalize": (lambda x, **o: F.quat_normalize(x, **o), lambda b, r: r.standard_normal(b + (4,)) * 3, (4,)),
    "matrix_from_quat": (lambda x, **o: F.matrix_from_quat(x, **o), lambda b, r: _unit(b, r), (3, 3)),
    "quat_from_euler": (
        lambda x, **o: F.quat_from_euler("ZYX", x, degrees=True, **o), lambda b, r: r.uniform(-400, 400, b + (3,)), (4,),
    ),
    "euler_from_quat": (lambda x, **o: F.euler_from_quat(x, "zxz", **o), lambda b, r: _unit(b, r), (3,)),
    "quat_from_rotvec": (lambda x, **o: F.quat_from_rotvec(x, **o), lambda b, r: r.standard_normal(b + (3,)) * 2, (4,)),
    "rotvec_from_quat": (lambda x, **o: F.rotvec_from_quat(x, **o), lambda b, r: _unit(b, r), (3,)),
}


def _unit(batch: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
    return unit_quats(int(np.prod(batch)), int(rng.integers(1 << 30))).reshape(batch + (4,))


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("batch", [(), (1,), (7,), (3, 5), (20_000,), (0,)])
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_out_holds_the_same_bits_and_is_returned(name: str, batch: tuple[int, ...], dtype: type) -> None:
    f, make, tail = CASES[name]
    x = make(batch, np.random.default_rng(len(batch) * 7 + len(name))).astype(dtype)
    want = f(x)
    out = np.full(batch + tail, 7.0, dtype)
    assert f(x, out=out) is out
    assert out.dtype == want.dtype and np.array_equal(out, want)


@pytest.mark.parametrize("name", CASES)
def test_a_strided_or_memory_mapped_out_is_written_too(name: str, tmp_path: object) -> None:
    f, make, tail = CASES[name]
    x = make((301,), np.random.default_rng(5))
    want = f(x)
    big = np.zeros((602,) + tail)
    assert f(x, out=big[::2]) is not None and np.array_equal(big[::2], want) and not big[1::2].any()
    mapped = np.lib.format.open_memmap(f"{tmp_path}/out.npy", "w+", np.float64, (301,) + tail)
    assert f(x, out=mapped) is mapped
    mapped.flush()
    assert np.array_equal(np.load(f"{tmp_path}/out.npy"), want)


@pytest.mark.parametrize("name", CASES)
def test_a_wrong_out_is_refused_saying_what_was_expected(name: str) -> None:
    f, make, tail = CASES[name]
    x = make((4,), np.random.default_rng(6))
    shape = (4,) + tail
    with pytest.raises(ValueError, match=rf"shape \(4, .*\) and dtype float64, got shape \(5,"):
        f(x, out=np.empty((5,) + tail))
    with pytest.raises(ValueError, match="dtype float64, got .* dtype float32"):
        f(x, out=np.empty(shape, np.float32))
    with pytest.raises(ValueError, match="dtype float32, got .* dtype float64"):
        f(x.astype(np.float32), out=np.empty(shape))
    ro = np.empty(shape)
    ro.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        f(x, out=ro)
    with pytest.raises(TypeError, match="out must be a numpy array, got builtins.list"):
        f(x, out=np.empty(shape).tolist())


def test_out_may_not_overlap_the_input() -> None:
    q = np.random.default_rng(7).standard_normal((10, 4))
    before = q.copy()
    with pytest.raises(ValueError, match="overlaps an input"):
        F.quat_normalize(q, out=q)
    with pytest.raises(ValueError, match="overlaps an input"):
        F.quat_normalize(q[:5], out=q.reshape(5, 8)[:, :4])  # rows 0, 2, 4, ... of q: strided, overlapping
    assert np.array_equal(q, before)


def test_bad_rows_raise_the_same_error_with_out() -> None:
    v = np.random.default_rng(8).standard_normal((6, 3))
    v[4, 1] = np.nan
    with pytest.raises(ValueError) as plain:
        F.quat_from_rotvec(v)
    with pytest.raises(ValueError) as into:
        F.quat_from_rotvec(v, out=np.empty((6, 4)))
    assert str(into.value) == str(plain.value) and "index 4" in str(plain.value)
    q = np.random.default_rng(9).standard_normal((6, 4))
    q[2] = 0.0
    with pytest.raises(ValueError, match="index 2"):
        F.quat_normalize(q, out=np.empty((6, 4)))


def test_euler_with_out_still_reports_gimbal_lock() -> None:
    q = np.array([[np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0], [1.0, 0.0, 0.0, 0.0]])
    out = np.empty((2, 3))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        F.euler_from_quat(q, "ZYX", out=out)
    assert len(caught) == 1 and "1 of 2 rotations are at gimbal lock" in str(caught[0].message)
    with pytest.raises(ValueError, match="gimbal lock"):
        F.euler_from_quat(q, "ZYX", gimbal="raise", out=out)


def test_tensors_take_no_out() -> None:
    torch = pytest.importorskip("torch")
    q = torch.tensor([[1.0, 0.0, 0.0, 0.0]], dtype=torch.float64)
    with pytest.raises(TypeError, match="matrix_from_quat: out= takes numpy arrays"):
        F.matrix_from_quat(q, out=torch.empty((1, 3, 3), dtype=torch.float64))
    assert torch.equal(F.matrix_from_quat(q, out=None), torch.eye(3, dtype=torch.float64)[None])
