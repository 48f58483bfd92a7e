"""Quaternion algebra: Hamilton's identities, the operations against mpmath, bad input."""

from __future__ import annotations

import pickle

import mpmath
import numpy as np
import pytest

from orientation import Quaternion
from orientation.quaternion import i, j, k, one

from .conftest import EPS64

mpmath.mp.dps = 50


def mpq(q):
    """mpmath quaternion as a 4-list from float components."""
    return [mpmath.mpf(float(c)) for c in q]


def mp_mul(a, b):
    s, v, t, u = a[0], a[1:], b[0], b[1:]
    dot = v[0] * u[0] + v[1] * u[1] + v[2] * u[2]
    cross = [v[1] * u[2] - v[2] * u[1], v[2] * u[0] - v[0] * u[2], v[0] * u[1] - v[1] * u[0]]
    return [s * t - dot] + [s * u[n] + t * v[n] + cross[n] for n in range(3)]


def mp_exp(q):
    t = mpmath.sqrt(q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
    e = mpmath.exp(q[0])
    k_ = e * mpmath.sin(t) / t if t else e
    return [e * mpmath.cos(t)] + [k_ * c for c in q[1:]]


def mp_log(q):
    t = mpmath.sqrt(q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
    n = mpmath.sqrt(q[0] ** 2 + t**2)
    k_ = mpmath.atan2(t, q[0]) / t
    return [mpmath.log(n)] + [k_ * c for c in q[1:]]


def rel_err(got, ref):
    """Largest component error relative to the norm of the reference, in eps."""
    scale = mpmath.sqrt(sum(c**2 for c in ref))
    return max(float(abs(mpmath.mpf(float(g)) - r) / scale) for g, r in zip(got, ref)) / EPS64


SAMPLES = np.concatenate(
    [
        np.random.default_rng(3).standard_normal((40, 4)) * 3,
        [[1.0, 1e-9, -2e-9, 0.0], [-2.0, 1e-12, 0, 0], [0.0, 1.0, 1.0, 0.0], [1e-8, 3.0, -4.0, 1.0]],
    ]
)


def test_hamilton_identities():
    minus_one = Quaternion(-1.0)
    for e in (i, j, k):
        assert e * e == minus_one
    assert i * j * k == minus_one
    assert i * j == k and j * k == i and k * i == j
    assert j * i == -k and k * j == -i and i * k == -j
    assert one * i == i and i * one == i
    assert Quaternion.one == one and Quaternion.i == i and Quaternion.j == j and Quaternion.k == k


def test_construction_and_components():
    q = Quaternion(1.0, 2.0, 3.0, 4.0)
    assert (q.w, q.x, q.y, q.z) == (1.0, 2.0, 3.0, 4.0)
    assert q.scalar == 1.0 and np.array_equal(q.vector, [2, 3, 4]) and np.array_equal(q.components, [1, 2, 3, 4])
    b = Quaternion(np.arange(3.0), 1.0)
    assert b.shape == (3,) and np.array_equal(b.x, [1, 1, 1])
    s = Quaternion.from_scalar_vector([1.0, 2.0], [[0, 0, 1], [0, 1, 0]])
    assert s.shape == (2,) and np.array_equal(s.components, [[1, 0, 0, 1], [2, 0, 1, 0]])
    assert Quaternion.from_array(np.ones((2, 3, 4))).shape == (2, 3)
    comps = q.components
    comps[0] = 99
    assert q.w == 1.0  # immutable
    assert repr(q) == "Quaternion(1.0, 2.0, 3.0, 4.0)"
    assert np.all(pickle.loads(pickle.dumps(b)) == b)


def test_hamilton_product_against_mpmath(jit):
    a = Quaternion.from_array(SAMPLES)
    b = Quaternion.from_array(SAMPLES[::-1])
    got = (a * b).components
    for n in range(len(SAMPLES)):
        assert rel_err(got[n], mp_mul(mpq(SAMPLES[n]), mpq(SAMPLES[::-1][n]))) <= 4


def test_exp_log_against_mpmath(jit):
    q = Quaternion.from_array(SAMPLES)
    e, lg = q.exp().components, q.log().components
    for n, s in enumerate(SAMPLES):
        assert rel_err(e[n], mp_exp(mpq(s))) <= 8
        assert rel_err(lg[n], mp_log(mpq(s))) <= 8
    single = Quaternion(*SAMPLES[0])
    assert np.allclose(single.exp().components, e[0], rtol=0, atol=4 * EPS64 * np.abs(e[0]).max())


def test_real_arithmetic():
    q = Quaternion(1.0, 2.0, 3.0, 4.0)
    assert q + 1 == Quaternion(2.0, 2.0, 3.0, 4.0) and 1 + q == q + 1
    assert q - 1 == Quaternion(0.0, 2.0, 3.0, 4.0) and 1 - q == Quaternion(0.0, -2.0, -3.0, -4.0)
    assert 2 * q == q * 2 == Quaternion(2.0, 4.0, 6.0, 8.0)
    assert q / 2 == Quaternion(0.5, 1.0, 1.5, 2.0)
    batch = Quaternion.from_array(np.ones((3, 4)))
    assert (batch * np.array([1.0, 2.0, 3.0])).components[:, 0].tolist() == [1.0, 2.0, 3.0]
    assert (batch + np.arange(3)).components[:, 0].tolist() == [1.0, 2.0, 3.0]
    assert -q == Quaternion(-1.0, -2.0, -3.0, -4.0) and +q is q
    assert q != Quaternion(1.0)


def test_conjugate_norm_inverse_division():
    q = Quaternion(1.0, 2.0, 3.0, 4.0)
    assert q.conjugate() == Quaternion(1.0, -2.0, -3.0, -4.0)
    assert abs(q.norm() - np.sqrt(30)) <= EPS64 * 8 and abs(q) == q.norm()
    assert np.allclose((q * q.inverse()).components, [1, 0, 0, 0], atol=4 * EPS64)
    assert np.allclose(((q / q)).components, [1, 0, 0, 0], atol=4 * EPS64)
    p = Quaternion(0.5, -1.0, 2.0, 0.25)
    assert np.allclose(((p / q) * q).components, p.components, atol=8 * EPS64)
    assert np.allclose((2 / q).components, (q.inverse() * 2).components)
    assert abs(q.normalized().norm() - 1) <= 2 * EPS64
    assert np.isclose(q.dot(p), 0.5 - 2 + 6 + 1)
    big, tiny = Quaternion(1e200, 1e200, 0, 0), Quaternion(1e-200, 0, 1e-200, 0)
    assert np.isclose(big.norm(), np.sqrt(2) * 1e200) and np.isclose(tiny.norm(), np.sqrt(2) * 1e-200)
    assert np.allclose((big * big.inverse()).components, [1, 0, 0, 0], atol=4 * EPS64)
    assert np.allclose((tiny * tiny.inverse()).components, [1, 0, 0, 0], atol=4 * EPS64)


def test_powers_and_polar(jit):
    q = Quaternion(1.0, 2.0, 3.0, 4.0)
    assert np.allclose((q**2).components, (q * q).components, rtol=16 * EPS64)
    h = q**0.5
    assert np.allclose((h * h).components, q.components, rtol=16 * EPS64)
    assert np.allclose((q**-1).components, q.inverse().components, rtol=16 * EPS64)
    assert Quaternion(0.0) ** 2 == Quaternion(0.0)
    n, angle, axis = q.polar()
    assert np.isclose(n, np.sqrt(30)) and np.isclose(angle, np.arctan2(np.sqrt(29), 1))
    assert np.allclose(axis, np.array([2, 3, 4]) / np.sqrt(29))
    n, angle, axis = Quaternion(-2.0).polar()
    assert n == 2 and angle == np.pi and np.array_equal(axis, [1, 0, 0])
    batch = Quaternion.from_array(SAMPLES)
    n, angle, axis = batch.polar()
    rebuilt = n[:, None] * np.concatenate([np.cos(angle)[:, None], np.sin(angle)[:, None] * axis], axis=1)
    assert np.allclose(rebuilt, SAMPLES, rtol=0, atol=16 * EPS64 * np.abs(SAMPLES).max())
    assert np.allclose(Quaternion(-1.0).log().components, [0, np.pi, 0, 0])


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: Quaternion(0.0).inverse(), "cannot invert a quaternion that is zero"),
        (lambda: Quaternion(1.0) / Quaternion(0.0), "cannot invert"),
        (lambda: 1 / Quaternion(0.0), "cannot invert"),
        (lambda: Quaternion(1.0) / 0, "cannot divide a quaternion by zero"),
        (lambda: Quaternion(0.0).log(), "quaternion is zero"),
        (lambda: Quaternion(0.0).normalized(), "cannot normalise a quaternion that is zero"),
        (lambda: Quaternion(np.nan).normalized(), "not finite"),
        (lambda: Quaternion(0.0) ** -1, "quaternion is zero"),
        (lambda: Quaternion(1, 2, 3, 4) ** np.nan, "expected finite exponents, got nan"),
        (lambda: Quaternion(1, 2, 3, 4) ** -np.inf, "expected finite exponents, got -inf"),
        (lambda: Quaternion(0.0) ** np.inf, "expected finite exponents, got inf"),
        (lambda: Quaternion(1, 2, 3, 4) ** np.array([0.5, np.inf]), r"expected finite exponents, got inf at index \(1,\)"),
        (lambda: Quaternion.from_array(np.array([[1.0, 0, 0, 0], [0, 0, 0, 0]])).inverse(), r"zero at index \(1,\)"),
        (lambda: Quaternion(np.nan).log(), "not finite"),
        (lambda: Quaternion.from_array([1.0, 2.0]), r"expected quaternion components of shape \(\.\.\., 4\)"),
        (lambda: Quaternion([1.0, 2.0], [1.0, 2.0, 3.0]), "do not broadcast"),
    ],
)
def test_errors(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_product_of_general_quaternions_is_not_renormalised(jit):
    """Quaternion algebra is exact algebra: only rotations' composition renormalises."""
    p = Quaternion(1.0 + 2.0**-20, 0.0, 0.0, 0.0)
    assert p * Quaternion.one == p and (p * p).w == (1.0 + 2.0**-20) ** 2
    batch = Quaternion.from_array(np.tile([1.0 + 2.0**-20, 0.0, 0.0, 0.0], (3, 1)))
    assert np.all(batch * Quaternion.one == batch) and np.all((batch * batch).w == (1.0 + 2.0**-20) ** 2)


def test_type_errors():
    with pytest.raises(TypeError):
        Quaternion(1.0) * "a"
    with pytest.raises(TypeError, match="expected real numbers"):
        Quaternion("a")
    with pytest.raises(TypeError, match="cannot be indexed"):
        Quaternion(1.0)[0]


def test_exp_overflow_is_inf_in_both_paths(jit):
    assert Quaternion(1000.0).exp() == Quaternion(np.inf)
    batch = Quaternion.from_array([[1000.0, 0, 0, 0], [0.0, 0, 0, 0]]).exp().components
    assert batch[0].tolist() == [np.inf, 0.0, 0.0, 0.0] and batch[1].tolist() == [1.0, 0.0, 0.0, 0.0]
