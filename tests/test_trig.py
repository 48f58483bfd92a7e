"""``orientation._kernels.trig``: ``atan2`` and ``sincos`` against mpmath and libm, and
their compiled and interpreted runs against each other (one source, the same bits).

Errors are measured on the float inputs passed, against mpmath at 40 digits, in eps
absolute (the result lies in [-pi, pi], and the absolute error is what an angle carries
into a rotation). Run with ``-s`` to see the worst and mean errors.
"""

from __future__ import annotations

import math

import numpy as np
from mpmath import mp

from orientation._kernels import kernel, trig
from orientation._kernels.trig import atan2

from .conftest import EPS64

DPS = 40

ATAN2 = trig.atan2

ATAN2_BUDGET = 1.5
"""Worst absolute error of ``atan2``, in eps: under 0.75 ulp of the result (its roundings
are carried as a tail and the sum rounded once), and an ulp is 2 eps for results in
[2, pi]."""

ATAN2_PARITY = 2.0
"""Worst ``|atan2 - math.atan2|``, in eps: one ulp of the top binade."""

def atan2_arguments() -> list[tuple[float, float]]:
    rng = np.random.default_rng(20261214)
    ys = rng.normal(size=2000) * 10.0 ** rng.uniform(-20, 20, 2000)
    xs = rng.normal(size=2000) * 10.0 ** rng.uniform(-20, 20, 2000)
    pairs = list(zip(ys.tolist(), xs.tolist()))
    angles = rng.uniform(-math.pi, math.pi, 2000)
    pairs += list(zip(np.sin(angles).tolist(), np.cos(angles).tolist()))
    # the switches of the reduction: t = 0.66 and t = 1 (the octant boundary)
    for t in (0.66, 1.0):
        for d in (-2, -1, 0, 1, 2):
            u = t + d * EPS64
            pairs += [(u, 1.0), (1.0, u), (-u, 1.0), (u, -1.0), (-1.0, -u)]
    return pairs


def test_atan2_accuracy():
    with mp.workdps(DPS):
        err = np.array([float(abs(mp.mpf(ATAN2(y, x)) - mp.atan2(y, x))) for y, x in atan2_arguments()])
    err /= EPS64
    print(f"\natan2: worst {err.max():.3f} eps, mean {err.mean():.3f} eps, {err.size} arguments")
    assert err.max() <= ATAN2_BUDGET
    assert err.mean() <= 0.25


def test_atan2_parity_with_libm():
    worst = max(abs(ATAN2(y, x) - math.atan2(y, x)) for y, x in atan2_arguments())
    assert worst <= ATAN2_PARITY * EPS64


def test_atan2_special_values():
    for y, x in ((0.0, 0.0), (-0.0, 0.0), (0.0, 1.0), (-0.0, 1.0),
                 (0.0, -1.0), (-0.0, -1.0), (1.0, 0.0), (-1.0, 0.0), (1.0, -0.0), (5e-324, 1.0),
                 (1.0, 5e-324), (1e-300, -1.0), (1e300, 1e-300), (1.0, 1.0), (-1.0, -1.0),
                 (1e-310, 2e-310), (-3e-310, 2e-310), (5e-324, -5e-324), (1e-320, 1e-300), (2e-308, 3e-308)):  # fmt: skip
        ours, libm = ATAN2(y, x), math.atan2(y, x)
        assert abs(ours - libm) <= EPS64, (y, x)
        assert math.copysign(1.0, ours) == math.copysign(1.0, libm), (y, x)
    assert ATAN2(1.0, 0.0) == 0.5 * math.pi and ATAN2(0.0, -1.0) == math.pi
    assert ATAN2(1e-300, 1.0) == 1e-300
    # C99's signed zeros and infinities, as libm
    assert ATAN2(0.0, -0.0) == math.pi and ATAN2(-0.0, -0.0) == -math.pi
    assert ATAN2(-0.0, 0.0) == 0.0 and math.copysign(1.0, ATAN2(-0.0, 0.0)) == -1.0
    inf = math.inf
    for y, x in ((inf, inf), (-inf, inf), (inf, -inf), (-inf, -inf), (inf, 1.0), (-1.0, inf), (2.0, -inf), (-inf, -0.0)):
        assert ATAN2(y, x) == math.atan2(y, x), (y, x)
    assert math.isnan(ATAN2(math.nan, 1.0)) and math.isnan(ATAN2(1.0, math.nan))


def test_atan2_rounds_as_libm_mostly():
    """Carrying each rounding as a tail makes nearly every result the correctly rounded one."""
    pairs = atan2_arguments()
    same = sum(ATAN2(y, x) == math.atan2(y, x) for y, x in pairs)
    assert same >= 0.97 * len(pairs)


@kernel
def _trig_rows(x, y, out):
    for i in range(x.shape[0]):
        out[i] = atan2(y[i], x[i])


def test_compiled_twins_equal_source():
    """The compiled kernel gives the same bits as the Python source the tests measure."""
    pairs = atan2_arguments()
    y = np.array([p[0] for p in pairs])
    x = np.array([p[1] for p in pairs])
    out = np.empty(x.size)
    _trig_rows(x, y, out)
    np.testing.assert_array_equal(out, [ATAN2(b, a) for b, a in zip(y.tolist(), x.tolist())])


def sincos_arguments() -> list[float]:
    """Random, tiny, near multiples of pi/4 and pi/2, and up to the reduction's limit."""
    rng = np.random.default_rng(20261215)
    xs = rng.uniform(-10.0, 10.0, 1500).tolist()
    xs += rng.uniform(-trig.SINCOS_MAX, trig.SINCOS_MAX, 500).tolist()
    xs += (10.0 ** rng.uniform(-300.0, math.log10(trig.SINCOS_MAX), 500)).tolist()
    for k in list(range(1, 60)) + rng.integers(60, 2**21, 100).tolist():
        base = float(mp.mpf(k) * mp.pi / 4)
        xs += [base, math.nextafter(base, math.inf), math.nextafter(base, -math.inf)]
    return xs + [0.0, -0.0, 5e-324, 1e-300]


SINCOS = trig.sincos


def test_sincos_accuracy_and_parity_with_libm():
    """The compiled sincos: about 1 ulp of the exact values, within 2 ulp of libm's."""
    worst = 0.0
    with mp.workdps(DPS):
        for x in sincos_arguments():
            s, c, exact = SINCOS(x)
            assert exact
            for got, ref, libm in ((s, mp.sin(mp.mpf(x)), math.sin(x)), (c, mp.cos(mp.mpf(x)), math.cos(x))):
                unit = math.ulp(float(ref)) if float(ref) != 0.0 else math.ulp(0.0)
                worst = max(worst, float(abs(mp.mpf(got) - ref) / unit))
                assert abs(got - libm) <= 2 * unit
    print(f"\nsincos: worst {worst:.3f} ulp")
    assert worst <= 1.0


def test_sincos_flags_arguments_beyond_its_range():
    for x in (math.nextafter(trig.SINCOS_MAX, math.inf), 1e7, -1e300, math.inf, math.nan):
        assert not SINCOS(x)[2]
    assert not trig.sincos(1e7)[2]  # interpreted as compiled: the caller redoes it with libm
