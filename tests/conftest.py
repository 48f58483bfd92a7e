"""Shared fixtures: every kernel-backed test can run compiled and as plain Python."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import settings

from orientation._kernels import compiled_only, jit_disabled

settings.register_profile("default", max_examples=60, deadline=None)
settings.load_profile("default")

EPS64 = float(np.finfo(np.float64).eps)
EPS32 = float(np.finfo(np.float32).eps)


def unit_norm_error(q: np.ndarray) -> float:
    """Largest ``| |q| - 1 |`` over quaternions ``(..., 4)``, in eps of their dtype (the
    norm taken in float64)."""
    q64 = np.asarray(q, np.float64)
    return float(np.max(np.abs(np.sqrt(np.einsum("...i,...i->...", q64, q64)) - 1.0))) / float(np.finfo(q.dtype).eps)


def orthonormality_error(m: np.ndarray) -> float:
    """Largest entry of ``|M^T M - I|`` over matrices ``(..., 3, 3)``, in eps of their
    dtype; asserts ``det M > 0``."""
    m64 = np.asarray(m, np.float64)
    assert np.all(np.linalg.det(m64) > 0)
    return float(np.max(np.abs(np.swapaxes(m64, -1, -2) @ m64 - np.eye(3)))) / float(np.finfo(m.dtype).eps)


@pytest.fixture(params=["jit", "python"])
def jit(request):
    """Run the test body with compiled kernels and again with the plain-Python kernels."""
    # compiled_only: small test batches would otherwise run as Python until the process's allowance is spent
    ctx = jit_disabled() if request.param == "python" else compiled_only()
    with ctx:
        yield request.param


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
