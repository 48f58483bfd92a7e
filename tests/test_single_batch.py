"""A single item gives the same bits as its row of a batch, for every public operation.

``f(x[i])`` and ``f(x)[i]`` must be identical (type, dtype, shape and bytes, so ``-0.0``
differs from ``0.0``), in float64 and float32, over the edge bank (half turns, 1e-12
from the identity, gimbal lock of every sequence and 1e-12 from it, ``w < 0``) and
random inputs: a user who checks this in their own code must never see a difference.
The operations come from the one registry, tests/registry.py (key-frame interpolators
included: ``slerp_keys``, ``squad_keys``, ``rotation_spline_keys``).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from orientation import Quaternion, Rotation
from orientation._kernels import compiled_only
from tests import edge_cases
from tests.registry import OPERATIONS


@pytest.fixture(autouse=True)
def _batches_compiled():
    """The batches here run compiled, however small (a first small batch would be interpreted)."""
    with compiled_only():
        yield


def _plain(x):
    """Facades as their arrays, tuples elementwise; arrays and numpy scalars as they are."""
    if isinstance(x, Rotation):
        return x.as_quat()
    if isinstance(x, Quaternion):
        return np.stack([x.w, x.x, x.y, x.z], axis=-1) if hasattr(x, "w") else x._c
    if isinstance(x, tuple):
        return tuple(_plain(v) for v in x)
    return x


def _bits(x):
    if isinstance(x, tuple):
        return tuple(_bits(v) for v in x)
    a = np.asarray(x)
    return type(x), a.dtype, a.shape, a.tobytes()


def _row(x, i):
    if isinstance(x, tuple):
        return tuple(_row(v, i) for v in x)
    return x[i]


def _mismatches(op, q):
    args = op.inputs(q)
    whole = _plain(op.call(*args))
    bad = []
    for i in range(len(q)):
        one = _plain(op.call(*(a[i] for a in args)))
        if _bits(one) != _bits(_row(whole, i)):
            bad.append(i)
    return bad


_BANK = edge_cases.quaternions()
_LABELS = edge_cases.labels()


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("op", OPERATIONS, ids=lambda op: op.name)
def test_single_equals_its_row_of_a_batch(op, dtype):
    q = _BANK.astype(dtype)
    bad = _mismatches(op, q)
    assert not bad, (
        f"{op.name} ({np.dtype(dtype).name}): {len(bad)} of {len(q)} rows differ, e.g. "
        + ", ".join(_LABELS[i] for i in bad[:5])
    )


_QUATS = hnp.arrays(
    np.float64,
    (8, 4),
    elements=st.floats(-1.0, 1.0, allow_nan=False, allow_subnormal=True),
).filter(lambda q: bool(np.all(np.linalg.norm(q, axis=1) > 1e-3)))


@pytest.mark.parametrize("op", OPERATIONS, ids=lambda op: op.name)
@given(q=_QUATS)
def test_single_equals_its_row_on_random_rotations(op, q):
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    assert not _mismatches(op, q)
