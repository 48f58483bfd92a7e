"""Statistics: chordal, geodesic and median means; sampling around a mean.

The chordal mean against scipy and against an mpmath eigenvector; the iterative means by
their optimality conditions.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from mpmath import mp
from scipy.spatial.transform import Rotation as SciRotation

from orientation import MeanInfo, Rotation, calculus, statistics
from tests.conftest import EPS64


def _cluster(n, spread, seed, shape=()):
    center = Rotation.random(shape, rng=seed)
    return center, center.sample(spread, n, rng=seed + 1)


def test_chordal_mean_matches_scipy(jit):
    g = np.random.default_rng(1)
    _, r = _cluster(500, 0.4, 2)
    w = g.uniform(0, 2, 500)
    for weights in (None, w):
        ours = r.mean(weights)
        theirs = SciRotation.from_quat(r.as_quat(), scalar_first=True).mean(weights)
        assert ours.approx_equal(Rotation.from_quat(theirs.as_quat(scalar_first=True)), 64 * EPS64)


@pytest.mark.parametrize("n", [4099, 40000])
def test_large_sets_are_summed_accurately(n, jit):
    """Large sets (eight running sums per entry of M) against M summed exactly (fsum of
    the products) and a float64 eigenvector of it."""
    g = np.random.default_rng(n)
    _, r = _cluster(n, 0.8, 6)
    q = r.as_quat()
    for w in (None, g.uniform(0, 2, n)):
        wq = q if w is None else q * w[:, None]
        exact_m = np.array([[math.fsum(wq[:, i] * q[:, j]) for j in range(4)] for i in range(4)])
        vals, vecs = np.linalg.eigh(exact_m)
        ours, info = r.mean(w, return_info=True)
        err = float(ours.angle_to(Rotation.from_quat(vecs[:, -1])))
        assert err <= 16 * EPS64, err / EPS64
        assert abs(float(info.gap) - (vals[-1] - vals[-2]) / (n if w is None else math.fsum(w))) <= 1e-12


@pytest.mark.parametrize("scale", [1e-310, 1e-200, 1e200, 1e300, 1e308])
@pytest.mark.parametrize("n", [5, 4099])
def test_mean_with_weights_of_any_size(scale, n):
    """Weights whose sums would underflow or overflow give the mean of the same weights
    near 1 (before, the eigen-solve gave up and returned the identity)."""
    g = np.random.default_rng(4)
    _, r = _cluster(n, 0.4, 7)
    w = g.uniform(0.5, 1.5, n)
    m, info = r.mean(w, return_info=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m_scaled, info_scaled = r.mean(w * scale, return_info=True)
    assert m.approx_equal(m_scaled, 64 * EPS64 if scale > 1e-300 else 1e-9)
    assert abs(float(info.gap) - float(info_scaled.gap)) <= 1e-9


def test_chordal_mean_against_mpmath_eigenvector():
    _, r = _cluster(7, 1.0, 3)
    q = r.as_quat()
    with mp.workdps(40):
        m = mp.matrix(4, 4)
        for row in q:
            for i in range(4):
                for j in range(4):
                    m[i, j] += mp.mpf(float(row[i])) * mp.mpf(float(row[j]))
        vals, vecs = mp.eigsy(m)
        k = max(range(4), key=lambda i: vals[i])
        exact = [vecs[i, k] for i in range(4)]
        ours = r.mean().as_quat()
        dot = abs(mp.fsum(mp.mpf(float(a)) * b for a, b in zip(ours, exact)))
        err = float(2 * mp.acos(min(dot, mp.mpf(1)))) if dot < 1 else 0.0
    assert err <= 16 * EPS64


def test_mean_ignores_quaternion_signs():
    _, r = _cluster(50, 0.3, 4)
    q = r.as_quat() * np.where(np.arange(50) % 3 == 0, -1.0, 1.0)[:, None]
    assert Rotation.from_quat(q).mean().approx_equal(r.mean(), 16 * EPS64)
    assert r.mean().as_quat()[0] >= 0


def test_mean_over_axes_matches_loop(jit):
    r = Rotation.random((3, 4, 5), rng=5)
    m = r.mean(axis=1)
    assert m.shape == (3, 5)
    for i in range(3):
        for k in range(5):
            assert m[i, k].approx_equal(r[i, :, k].mean(), 16 * EPS64)
    theirs = SciRotation.from_quat(r.as_quat().reshape(-1, 4), scalar_first=True)
    assert r.mean(axis=(0, 1, 2)).approx_equal(Rotation.from_quat(theirs.mean().as_quat(scalar_first=True)), 64 * EPS64)


def test_degenerate_mean_is_reported():
    a = Rotation.random(rng=6)
    pair = Rotation.concatenate([a, a * Rotation.from_rotvec([np.pi, 0, 0])])
    with pytest.raises(ValueError, match="no unique mean"):
        pair.mean()


@pytest.mark.parametrize("method", ["geodesic", "median"])
def test_iterative_means_are_stationary(method):
    _, r = _cluster(200, 0.5, 7)
    m, info = r.mean(method=method, return_info=True, tol=1e-13)
    assert isinstance(info, MeanInfo) and info.converged and 0 < info.iterations < 64
    v = calculus.log(m.inv() * r)
    if method == "geodesic":
        grad = v.mean(axis=0)  # Karcher condition: sum log(m* q_i) = 0
    else:
        grad = (v / np.linalg.norm(v, axis=1, keepdims=True)).mean(axis=0)  # L1 condition
    assert np.linalg.norm(grad) <= 1e-10


def test_median_resists_outliers():
    center, r = _cluster(80, 0.05, 8)
    outliers = Rotation.random(20, rng=9)
    data = Rotation.concatenate([r, outliers])
    err_median = float(data.mean(method="median").angle_to(center))
    err_chordal = float(data.mean().angle_to(center))
    assert err_median < 0.5 * err_chordal
    assert err_median < 0.05


def test_iteration_bound_is_reported():
    _, r = _cluster(100, 1.0, 10, shape=(2,))  # samples (100, 2): two sets along axis 0
    _, info = r.mean(axis=0, method="geodesic", max_iterations=1, return_info=True)
    assert info.iterations.tolist() == [1, 1] and not info.converged.any()


@pytest.mark.parametrize("method", ["geodesic", "median"])
def test_iteration_stopping_short_warns(method):
    """Unconverged means are the last iterate, not the mean: a ConvergenceWarning (an
    OrientationWarning) says how many sets and how to silence or escalate it."""
    from orientation import ConvergenceWarning, OrientationWarning

    assert issubclass(ConvergenceWarning, OrientationWarning)
    _, r = _cluster(100, 1.0, 10, shape=(3,))
    with pytest.warns(ConvergenceWarning, match=r"3 of 3 sets did not converge within max_iterations=1 ") as caught:
        r.mean(axis=0, method=method, max_iterations=1)
    text = str(caught[0].message)
    assert all(word in text for word in ("max_iterations", "tol", "return_info=True", "'ignore'", "'error'"))
    assert caught[0].filename == __file__  # attributed to the caller's line
    with pytest.warns(ConvergenceWarning, match=r"1 of 2 sets did not converge"):
        statistics.mean(_one_unconverged(), axis=1, method=method, max_iterations=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, info = r.mean(axis=0, method=method, max_iterations=1, return_info=True)  # the caller checks
        assert not info.converged.any()
        r.mean(axis=0, method=method, tol=1e-6)  # converged: silent


def _one_unconverged():
    """Two sets of rotations: one all equal (converged at once), one spread out."""
    same = Rotation.concatenate([Rotation.from_rotvec([0.1, 0.2, 0.3])] * 50)
    _, spread = _cluster(50, 1.0, 20)
    return Rotation.concatenate([same, spread]).reshape(2, 50)


def test_weights_and_bad_input():
    _, r = _cluster(10, 0.5, 11)
    w = np.zeros(10)
    w[3] = 1.0
    assert r.mean(w).approx_equal(r[3], 16 * EPS64)
    with pytest.raises(ValueError, match="all-zero weights"):
        r.mean(np.zeros(10))
    with pytest.raises(ValueError, match="nonnegative"):
        r.mean(-np.ones(10))
    with pytest.raises(ValueError, match="broadcastable"):
        r.mean(np.ones(3))
    with pytest.raises(ValueError, match="out of bounds"):
        r.mean(axis=2)
    with pytest.raises(ValueError, match="method"):
        r.mean(method="mode")


def test_sampling_spread():
    center = Rotation.random(rng=12)
    s = center.sample(0.01, 20000, rng=13)
    assert s.shape == (20000,)
    v = calculus.log(center.inv() * s)
    assert abs(v.std(axis=0) - 0.01).max() < 5e-4
    assert float(s.mean().angle_to(center)) < 1e-3
    assert statistics.sample(center.as_quat(), [0.1, 0.2], 3, rng=1).shape == (3, 2, 4)
    with pytest.raises(ValueError, match="nonnegative spread"):
        center.sample(-1.0)
