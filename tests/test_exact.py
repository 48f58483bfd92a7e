"""Error-free transformations: the compiled fma instruction and its interpreted
evaluations (libm's through orientation._single, the exact rational one) agree bit for
bit, and squares are exact while their errors are normal numbers."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from orientation._kernels import exact, jit_disabled, kernel
from orientation._kernels.exact import fma, square

G = np.random.default_rng(20261214)


@kernel
def _fma_rows(a, b, c, out):
    for i in range(out.shape[0]):
        out[i] = fma(a[i], b[i], c[i])


@kernel
def _square_rows(a, p, e):
    for i in range(a.shape[0]):
        p[i], e[i] = square(a[i])


def _fma_inputs():
    a = G.standard_normal(3000) * 10.0 ** G.uniform(-150, 150, 3000)
    b = G.standard_normal(3000) * 10.0 ** G.uniform(-150, 150, 3000)
    c = -(a * b) * (1 + G.standard_normal(3000) * 1e-12)  # heavy cancellation
    c[::3] = G.standard_normal(1000)
    special = [(0.0, 0.0, -0.0), (-0.0, 1.0, -0.0), (1e308, 10.0, -1e308), (math.inf, 1.0, 1.0),
               (math.nan, 1.0, 0.0), (5e-324, 0.5, 0.0), (1.0 + 2**-52, 1.0 - 2**-53, -1.0),
               (1e308, 10.0, -math.inf), (1e308, -10.0, math.inf), (math.inf, 0.0, 1.0)]  # fmt: skip
    sa, sb, sc = map(np.array, zip(*special))
    return np.concatenate([a, sa]), np.concatenate([b, sb]), np.concatenate([c, sc])


def _same(x, y):
    return np.array_equal(x, y, equal_nan=True) and np.array_equal(np.signbit(x), np.signbit(y))


def test_fma_rounds_once():
    """Python's fma is the exact value rounded once: checked in rationals on finite inputs."""
    a, b, c = _fma_inputs()
    for x, y, z in zip(a.tolist(), b.tolist(), c.tolist()):
        got = exact.fma(x, y, z)
        if math.isfinite(x * y + z) and math.isfinite(got):
            assert got == float(Fraction(x) * Fraction(y) + Fraction(z))
    assert exact._fma_exact(1e308, 10.0, -1e307) == math.inf
    assert exact._fma_exact(1e308, 10.0, -math.inf) == -math.inf  # not inf - inf
    assert math.isnan(exact._fma_exact(math.inf, 0.0, 1.0))
    assert exact._fma_exact(1.0 + 2**-52, 1.0 - 2**-52, -1.0) == -(2.0**-104)  # a * b + c rounds it to 0


def test_compiled_fma_is_the_python_fma():
    a, b, c = _fma_inputs()
    compiled = np.empty_like(a)
    _fma_rows(a, b, c, compiled)
    python = np.empty_like(a)
    with jit_disabled():
        _fma_rows(a, b, c, python)
    assert _same(compiled, python)
    exact_rational = np.array([exact._fma_exact(x, y, z) for x, y, z in zip(a.tolist(), b.tolist(), c.tolist())])
    assert _same(compiled, exact_rational)


@pytest.mark.parametrize("scale", [1.0, 1e-140, 1e140])
def test_square_is_exact_and_paths_agree(scale):
    """``p + e = a * a`` exactly, compiled and interpreted alike."""
    a = G.standard_normal(2000) * scale
    p, e = np.empty_like(a), np.empty_like(a)
    _square_rows(a, p, e)
    pp, ee = np.empty_like(a), np.empty_like(a)
    with jit_disabled():
        _square_rows(a, pp, ee)
    assert _same(p, pp) and _same(e, ee)
    for x, hi, lo in zip(a.tolist()[:300], p.tolist(), e.tolist()):
        assert Fraction(hi) + Fraction(lo) == Fraction(x) ** 2


def test_libm_fma_through_ctypes_rounds_once():
    """The fallback for an install without the C extension (before Python 3.13): the C
    library's fma, taken only if it rounds the probe products once, then agrees with the
    exact evaluation everywhere."""
    f = exact._fma_libm()
    if f is None:
        pytest.skip("no correctly rounding fma in this C library: the exact evaluation serves")
    a, b, c = _fma_inputs()
    with np.errstate(all="ignore"):  # the inputs include products beyond the float range
        finite = np.isfinite(a * b + c)
    got = np.array([f(x, y, z) for x, y, z in zip(a[finite].tolist(), b[finite].tolist(), c[finite].tolist())])
    want = np.array([exact._fma_exact(x, y, z) for x, y, z in zip(a[finite].tolist(), b[finite].tolist(), c[finite].tolist())])
    assert _same(got, want)
