"""Geometry: shortest arcs, look-at frames, Wahba's problem, swing-twist, distances.

Numerics against mpmath (40 digits) on the float inputs; align_vectors against scipy.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from mpmath import mp
from scipy.spatial.transform import Rotation as SciRotation

from orientation import OrientationWarning, Rotation, functional, geometry
from orientation.functional.geometry import _axis
from tests import oracle
from tests.conftest import EPS64

DPS = 40


def _mp_angle(q, exact):
    """Angle in eps between float quaternion ``q`` and mpmath unit quaternion ``exact``."""
    with mp.workdps(DPS):
        c = [mp.mpf(float(v)) for v in q]
        n = mp.sqrt(mp.fsum(v * v for v in c))
        c = [v / n for v in c]
        sign = 1 if mp.fsum(x * y for x, y in zip(c, exact)) >= 0 else -1
        chord = mp.sqrt(mp.fsum((a - sign * b) ** 2 for a, b in zip(c, exact)))
        return float(4 * mp.asin(chord / 2)) / EPS64  # |p - q| = 2 sin(angle / 4)


def _mp_shortest_arc(u, v):
    with mp.workdps(DPS):
        a = [mp.mpf(float(x)) for x in u]
        b = [mp.mpf(float(x)) for x in v]
        na, nb = mp.sqrt(mp.fsum(x * x for x in a)), mp.sqrt(mp.fsum(x * x for x in b))
        a, b = [x / na for x in a], [x / nb for x in b]
        c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
        q = [1 + mp.fsum(x * y for x, y in zip(a, b))] + c
        n = mp.sqrt(mp.fsum(x * x for x in q))
        return [x / n for x in q]


# -- between ---------------------------------------------------------------------------


def test_between_against_mpmath(jit):
    g = np.random.default_rng(1)
    u = g.standard_normal((200, 3))
    v = g.standard_normal((200, 3)) * g.uniform(1e-3, 1e3, (200, 1))
    v[:20] = u[:20] * 3 + 1e-12 * g.standard_normal((20, 3))  # nearly parallel
    q = geometry.between(u, v)
    for qq, a, b in zip(q, u, v):
        # near antiparallel the problem's condition number grows like 1 / (pi - angle)
        off = np.pi - np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))
        assert _mp_angle(qq, _mp_shortest_arc(a, b)) <= 4.0 + 1.0 / off


def test_between_nearly_antiparallel_within_conditioning():
    # the shortest arc between directions delta from antiparallel has condition ~ 1/delta
    g = np.random.default_rng(2)
    for delta in (1e-4, 1e-8):
        u = g.standard_normal(3)
        v = -u + delta * np.linalg.norm(u) * g.standard_normal(3)
        err = _mp_angle(geometry.between(u, v), _mp_shortest_arc(u, v))
        assert err <= 8.0 / delta, (delta, err)


@pytest.mark.parametrize("u", [[1, 0, 0], [0, 2, 0], [0, 0, -3], [1, 1, 1], [1e-200, 0, 0], [3, -1, 2]])
def test_between_exactly_antiparallel(u):
    u = np.array(u, dtype=float)
    r = Rotation.between(u, -u)
    assert np.all(np.isfinite(r.as_quat()))
    assert abs(r.magnitude() - np.pi) <= 4 * EPS64
    axis = r.as_rotvec() / np.pi
    assert abs(axis @ u) <= 4 * EPS64 * np.linalg.norm(u)
    un = u / np.abs(u).max()
    un /= np.linalg.norm(un)
    assert np.abs(r.apply(un) + un).max() <= 4 * EPS64


def test_between_identity_and_mapping():
    assert np.array_equal(geometry.between([1.0, 2, 3], [2.0, 4, 6]), [1.0, 0, 0, 0])
    g = np.random.default_rng(3)
    u, v = g.standard_normal((3, 1, 2, 3)), g.standard_normal((2, 3))
    r = Rotation.between(u, v)
    assert r.shape == (3, 1, 2)
    un = u / np.linalg.norm(u, axis=-1, keepdims=True)
    vn = v / np.linalg.norm(v, axis=-1, keepdims=True)
    assert np.abs(r.apply(un) - vn).max() <= 8 * EPS64


def test_between_bad_input():
    with pytest.raises(ValueError, match="is zero"):
        Rotation.between([0, 0, 0], [1, 0, 0])
    with pytest.raises(ValueError, match="index 1"):
        Rotation.between([[1, 0, 0], [0, 0, 0]], [1, 0, 0])
    with pytest.raises(ValueError, match="not finite"):
        Rotation.between([np.nan, 0, 0], [1, 0, 0])
    with pytest.raises(ValueError, match="do not broadcast"):
        Rotation.between(np.ones((2, 3)), np.ones((3, 3)))


# -- look_at / from_basis ----------------------------------------------------------------


def test_look_at_frames(jit):
    g = np.random.default_rng(4)
    f, up = g.standard_normal((50, 3)), g.standard_normal((50, 3))
    for fa, ua in (("x", "z"), ("-z", "y"), ("z", "-y")):
        r = Rotation.look_at(f, up, forward_axis=fa, up_axis=ua)
        ef = _axis(fa, "")
        eu = _axis(ua, "")
        fn = f / np.linalg.norm(f, axis=1, keepdims=True)
        assert np.abs(r.apply(ef) - fn).max() <= 8 * EPS64
        mapped_up = r.apply(eu)
        # the image of the up axis lies in the plane of forward and up, on up's side
        normal = np.cross(f, up)
        off_plane = np.einsum("ij,ij->i", mapped_up, normal)
        assert np.abs(off_plane).max() <= 16 * EPS64 * np.linalg.norm(normal, axis=1).max()
        assert (np.einsum("ij,ij->i", mapped_up, up) > 0).all()


def test_from_basis():
    r = Rotation.from_basis(x=[0, 1, 0], y=[-1, 0, 0])
    assert r.approx_equal(Rotation.from_rotvec([0, 0, np.pi / 2]), 4 * EPS64)
    r2 = Rotation.from_basis(y=[0, 0, 1], z=[0, 1, 1])
    assert np.abs(r2.apply([0, 1, 0]) - [0, 0, 1]).max() <= 4 * EPS64
    with pytest.raises(ValueError, match="exactly two"):
        Rotation.from_basis(x=[1, 0, 0])


def test_look_at_bad_input():
    with pytest.raises(ValueError, match="parallel"):
        Rotation.look_at([1, 1, 0], [2, 2, 0])
    with pytest.raises(ValueError, match="index 1"):
        Rotation.look_at([[1, 0, 0], [0, 0, 1]], [0, 0, 1])
    with pytest.raises(ValueError, match="is zero"):
        Rotation.look_at([0, 0, 0], [0, 0, 1])
    with pytest.raises(ValueError, match="forward_axis"):
        Rotation.look_at([1, 0, 0], [0, 0, 1], forward_axis="w")


# -- align_vectors -----------------------------------------------------------------------


def _scipy_quat(r):
    q = r.as_quat(scalar_first=True)
    return q if q[0] >= 0 else -q


def test_align_vectors_matches_scipy(jit):
    g = np.random.default_rng(5)
    for n in (2, 3, 10, 200):
        a = g.standard_normal((n, 3))
        truth = SciRotation.random(rng=n)
        b = truth.inv().apply(a) + 0.05 * g.standard_normal((n, 3))
        w = g.uniform(0.1, 2.0, n)
        ours, rms, sens = Rotation.align_vectors(a, b, w, return_sensitivity=True)
        theirs, rssd, their_sens = SciRotation.align_vectors(a, b, w, return_sensitivity=True)
        assert ours.approx_equal(Rotation.from_quat(_scipy_quat(theirs)), 1e3 * EPS64)
        assert abs(rms * np.sqrt(w.sum()) - rssd) <= 1e-9 * max(rssd, 1)
        assert np.abs(sens - their_sens).max() <= 1e3 * EPS64 * np.abs(their_sens).max()


def test_align_vectors_residual_is_summed_directly():
    g = np.random.default_rng(6)
    a = g.standard_normal((100, 3))
    r = Rotation.random(rng=7)
    b = r.inv().apply(a)
    est, rms = Rotation.align_vectors(a, b)
    assert est.approx_equal(r, 16 * EPS64)
    assert rms <= 16 * EPS64  # not sqrt(eps), as the cancelling formula gives


def test_align_vectors_one_pair_and_infinite_weight():
    g = np.random.default_rng(8)
    a, b = g.standard_normal((5, 3)), g.standard_normal((5, 3))
    one, rms = Rotation.align_vectors(a[0], b[0])
    assert one.approx_equal(Rotation.between(b[0], a[0]), 4 * EPS64)
    assert one.approx_equal(Rotation.from_quat(_scipy_quat(SciRotation.align_vectors(a[:1], b[:1])[0])), 8 * EPS64)
    w = np.ones(5)
    w[2] = np.inf
    est, _ = Rotation.align_vectors(a, b, w)
    theirs = SciRotation.align_vectors(a, b, w)[0]
    assert est.approx_equal(Rotation.from_quat(_scipy_quat(theirs)), 1e3 * EPS64)
    an = a[2] / np.linalg.norm(a[2])
    assert np.abs(est.apply(b[2] / np.linalg.norm(b[2])) - an).max() <= 8 * EPS64


def test_align_vectors_batches_broadcast(jit):
    g = np.random.default_rng(9)
    a = g.standard_normal((4, 3, 6, 3))
    b = g.standard_normal((6, 3))
    w = g.uniform(0.5, 1.0, (3, 6))
    est, rms = Rotation.align_vectors(a, b, w)
    assert est.shape == rms.shape == (4, 3)
    for i in range(4):
        for j in range(3):
            one, r1 = Rotation.align_vectors(a[i, j], b, w[j])
            assert est[i, j].approx_equal(one, 16 * EPS64)
            assert abs(rms[i, j] - r1) <= 16 * EPS64 * r1


def test_align_vectors_degenerate_is_reported():
    a = np.array([[1.0, 0, 0], [2.0, 0, 0]])
    with pytest.warns(OrientationWarning, match="1 of 1 alignment problems have no unique"):
        Rotation.align_vectors(a, a[::-1])
    with pytest.raises(ValueError, match="sensitivity matrix is infinite"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OrientationWarning)
            Rotation.align_vectors(a, a, return_sensitivity=True)


@pytest.mark.parametrize("scale", [1e-305, 1e-200, 1e-120, 1e120, 1e200, 1e300])
def test_align_vectors_of_any_scale(scale, jit):
    """Vectors (and weights) far from 1 give the same rotation, an RMS and a sensitivity
    in their own units; before rescaling, 1e-200 looked degenerate and 1e200 overflowed."""
    g = np.random.default_rng(8)
    b = g.standard_normal((2, 6, 3))
    a = Rotation.from_rotvec([[0.3, -0.2, 0.9], [2.0, 1.0, 0.0]]).apply(b.transpose(1, 0, 2)).transpose(1, 0, 2)
    a = a + 1e-3 * g.standard_normal(a.shape)
    w = g.uniform(0.5, 2.0, (2, 6))
    r, rms, sens = Rotation.align_vectors(a, b, w, return_sensitivity=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rs, rms_s, sens_s = Rotation.align_vectors(a * scale, b * scale, w, return_sensitivity=True)
    assert np.all(r.angle_to(rs) <= 8 * EPS64)
    assert np.allclose(rms_s, rms * scale, rtol=1e-9, atol=0)
    if 1e-150 < scale < 1e150:  # else the sensitivity is beyond the float range: inf or 0
        assert np.allclose(sens_s, sens / scale**2, rtol=1e-9, atol=0)
    r_w, rms_w = Rotation.align_vectors(a, b, w * min(scale, 1e300))
    assert np.all(r.angle_to(r_w) <= 8 * EPS64) and np.allclose(rms_w, rms, rtol=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # one small problem runs in Python: quiet too
        single = Rotation.align_vectors(a[0, :2] * scale, b[0, :2] * scale)[0]
    assert float(single.angle_to(Rotation.align_vectors(a[0, :2], b[0, :2])[0])) <= 8 * EPS64


def _pairs(n, seed, noise=0.0):
    g = np.random.default_rng(seed)
    b = g.standard_normal((n, 3))
    turn = Rotation.from_rotvec([0.3, -0.2, 0.9])
    return turn, turn.apply(b) + noise * g.standard_normal((n, 3)), b


def _rms(r, a, b, w=None):
    d = a - r.apply(b)
    w = np.ones(len(a)) if w is None else np.asarray(w, float)
    keep = np.isfinite(w)
    return math.sqrt(math.fsum(w[keep] * (d[keep] ** 2).sum(-1)) / math.fsum(w[keep]))


@pytest.mark.parametrize(("sa", "sb"), [(1e200, 1e-200), (1e160, 1e-160), (1e-200, 1.0), (1.0, 1e250)])
def test_align_vectors_of_different_sizes(sa, sb, jit):
    """a and b of very different sizes: the rotation of the unit directions (sizes
    only weight the pairs), the RMS in the caller's units; no warning."""
    turn, a, b = _pairs(5, 9, 1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r, rms = Rotation.align_vectors(a * sa, b * sb)
    unit_a, unit_b = a / np.linalg.norm(a, axis=1)[:, None], b / np.linalg.norm(b, axis=1)[:, None]
    w = np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
    assert float(r.angle_to(Rotation.align_vectors(unit_a, unit_b, w)[0])) <= 8 * EPS64
    if sa * sb == 1.0:
        assert float(r.angle_to(Rotation.align_vectors(a, b)[0])) <= 8 * EPS64
    big = max(sa, sb)
    assert math.isclose(float(rms) / big, _rms(r, a * (sa / big), b * (sb / big)), rel_tol=1e-9)


def test_align_vectors_of_widely_spread_pairs(jit):
    """One problem whose pairs span more than the float range, batched with another:
    each solved as on its own (the tiny pairs weigh nothing beside the huge ones)."""
    turn, a, b = _pairs(5, 10, 1e-3)
    a0, b0 = a.copy(), b.copy()
    a0[[0, 2]] *= 1e160
    b0[[0, 2]] *= 1e160
    a0[1] *= 1e-170
    b0[1] *= 1e-170
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = Rotation.align_vectors(np.stack([a0, a * 1e200]), np.stack([b0, b * 1e200]))[0]
    alone = Rotation.align_vectors(a0[[0, 2]], b0[[0, 2]])[0]  # the others weigh 1e-320 of these
    assert float(r[0].angle_to(alone)) <= 8 * EPS64
    # at ordinary scale: the same problem up to rounding, which two noisy pairs amplify
    assert float(r[0].angle_to(Rotation.align_vectors(a[[0, 2]], b[[0, 2]])[0])) <= 1e-13
    assert float(r[1].angle_to(Rotation.align_vectors(a, b)[0])) <= 8 * EPS64


def test_align_vectors_near_the_float_limit(jit):
    """Vectors whose norms exceed the largest float: the rotation of their directions."""
    r, rms = Rotation.align_vectors([[1.5e308, 1.5e308, 0.0]], [[1.0, 0.0, 0.0]])
    assert float(r.angle_to(Rotation.from_rotvec([0.0, 0.0, np.pi / 4]))) <= 4 * EPS64
    turn, a, b = _pairs(4, 12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r_big = Rotation.align_vectors(a / np.abs(a).max() * 1.7e308, b)[0]
    assert float(r_big.angle_to(turn)) <= 8 * EPS64


def test_align_vectors_rms_ignores_unweighted_pairs(jit):
    """A zero-weight (or primary) pair with a huge residual does not enter the RMS."""
    g = np.random.default_rng(3)
    a, b = g.normal(size=(4, 3)), g.normal(size=(4, 3))
    expected = Rotation.align_vectors(a[:3], b[:3])
    a[3] *= 1e200
    r, rms = Rotation.align_vectors(a, b, [1, 1, 1, 0])
    assert float(r.angle_to(expected[0])) <= 8 * EPS64
    assert math.isclose(float(rms), float(expected[1]), rel_tol=1e-12)
    turn, a, b = _pairs(4, 13, 1e-3)
    w = [np.inf, 1.0, 1.0, 1.0]
    r, rms = Rotation.align_vectors(a, b, w)
    s = 2.0**-200
    a2, b2 = a * s, b * s
    a2[0] = a[0] * 2.0**400
    r2, rms2 = Rotation.align_vectors(a2, b2, w)
    assert float(r2.angle_to(r)) <= 8 * EPS64
    assert math.isclose(float(rms2), float(rms) * s, rel_tol=1e-9)


def test_align_vectors_huge_primary_pair(jit):
    """The primary (infinite weight) pair does not enter the sums: its size changes nothing."""
    turn, a, b = _pairs(3, 11, 1e-3)
    w = [np.inf, 1.0, 1.0]
    r, rms = Rotation.align_vectors(a, b, w)
    a[0] *= 1e160
    b[0] *= 1e160
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r_big, rms_big = Rotation.align_vectors(a, b, w)
    assert float(r.angle_to(r_big)) <= 8 * EPS64
    assert math.isclose(float(rms), float(rms_big), rel_tol=1e-12)


def test_align_vectors_bad_input():
    a = np.eye(3)
    with pytest.raises(ValueError, match="zero vector in b at index"):
        Rotation.align_vectors(a, [[1, 0, 0], [0, 0, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="as many vectors"):
        Rotation.align_vectors(a, a[:2])
    with pytest.raises(ValueError, match="nonnegative"):
        Rotation.align_vectors(a, a, [1, -1, 1])
    with pytest.raises(ValueError, match="all-zero weights"):
        Rotation.align_vectors(a, a, [0, 0, 0])
    with pytest.raises(ValueError, match="one per vector pair"):
        Rotation.align_vectors(a, a, [1, 1])
    with pytest.raises(ValueError, match="at most one infinite"):
        Rotation.align_vectors(a, a, [np.inf, np.inf, 1])
    with pytest.raises(ValueError, match="finite vectors"):
        Rotation.align_vectors(a, [[1, 0, 0], [0, np.nan, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="infinite for a single pair"):
        Rotation.align_vectors(a, a, [np.inf, 1, 1], return_sensitivity=True)
    with pytest.raises(ValueError, match=r"\(\.\.\., 3\)"):
        Rotation.align_vectors(np.ones((3, 2)), np.ones((3, 2)))


# -- swing-twist -------------------------------------------------------------------------


def test_swing_twist(jit):
    g = np.random.default_rng(10)
    r = Rotation.random((3, 1, 2), rng=11)
    axis = g.standard_normal(3)
    n = axis / np.linalg.norm(axis)
    swing, twist = r.swing_twist(axis)
    assert (swing * twist).approx_equal(r, 8 * EPS64).all()
    tv = twist.as_quat()[..., 1:]
    assert np.abs(np.cross(tv, n)).max() <= 8 * EPS64  # twist about n
    assert np.abs(swing.as_quat()[..., 1:] @ n).max() <= 8 * EPS64  # swing perpendicular to n


def test_swing_twist_degenerate_half_turn():
    swing, twist = Rotation.from_rotvec([np.pi, 0, 0]).swing_twist([0, 0, 1])
    assert twist == Rotation.identity()
    with pytest.raises(ValueError, match="nonzero twist axes"):
        Rotation.identity().swing_twist([0, 0, 0])


# -- distances ---------------------------------------------------------------------------


def test_distances_against_mpmath(jit):
    p = Rotation.random(60, rng=12)
    steps = np.random.default_rng(13).standard_normal((60, 3)) * np.logspace(-10, 0.5, 60)[:, None]
    q = p * Rotation.from_rotvec(steps)
    got = {m: p.distance(q, m) for m in ("geodesic", "chordal_quaternion", "chordal_matrix")}
    for i in range(60):
        with mp.workdps(DPS):
            a = [mp.mpf(float(x)) for x in p.as_quat()[i]]
            b = [mp.mpf(float(x)) for x in q.as_quat()[i]]
            na, nb = mp.sqrt(mp.fsum(x * x for x in a)), mp.sqrt(mp.fsum(x * x for x in b))
            a, b = [x / na for x in a], [x / nb for x in b]
            minus = mp.sqrt(mp.fsum((x - y) ** 2 for x, y in zip(a, b)))
            plus = mp.sqrt(mp.fsum((x + y) ** 2 for x, y in zip(a, b)))
            chord = min(minus, plus)
            angle = 4 * mp.asin(chord / 2)
            matrix = 2 * mp.sqrt(2) * mp.sin(angle / 2)
        for name, exact in (("geodesic", angle), ("chordal_quaternion", chord), ("chordal_matrix", matrix)):
            # absolute: a float quaternion is unit only to within about eps
            assert abs(got[name][i] - float(exact)) <= 4 * EPS64, (name, i)
    assert np.array_equal(got["geodesic"], p.angle_to(q))


def test_geodesic_relative_accuracy_at_every_angle(jit):
    """The angle between two stored rotations to a few eps of itself, 1e-14 rad included:
    neither the radial part of the stored (unit to about eps) quaternions nor the
    cancellation in ``p* q`` may count as angle."""
    n = 120
    angles = np.concatenate([np.logspace(-14, 0, n - 20), np.pi - np.logspace(-12, 0, 20)])
    rng = np.random.default_rng(21)
    axes = rng.standard_normal((n, 3))
    p = Rotation.random(n, rng=22)
    q = p * Rotation.from_rotvec(axes / np.linalg.norm(axes, axis=1)[:, None] * angles[:, None])
    got = p.angle_to(q)
    worst = 0.0
    for i in range(n):
        exact = oracle.angle_between(p.as_quat(scalar_first=True)[i], q.as_quat(scalar_first=True)[i])
        worst = max(worst, abs(got[i] - float(exact)) / float(exact))
    assert worst <= 4 * EPS64, worst / EPS64
    assert np.array_equal(p.distance(q), got)
    stored = p.as_quat(scalar_first=True)
    assert np.all(p.angle_to(p) == 0.0) and np.all(functional.distance(stored, -stored) == 0.0)
    assert np.array_equal(got, q.angle_to(p))


@given(st.integers(0, 2**32 - 1))
def test_distances_are_metrics(seed):
    a, b, c = (Rotation.random(rng=seed + k) for k in range(3))
    for m in ("geodesic", "chordal_quaternion", "chordal_matrix"):
        d = lambda x, y: float(x.distance(y, m))  # noqa: E731
        assert d(a, a) == 0.0
        assert d(a, b) == d(b, a)
        assert d(a, c) <= d(a, b) + d(b, c) + 8 * EPS64
    with pytest.raises(ValueError, match="metric"):
        a.distance(b, "frobenius")


@pytest.mark.parametrize("scale", [1e-310, 1e-200, 1e200, 1.7e308])
def test_directions_of_any_scale(scale, jit):
    u = np.array([1.0, 1.0, 0.0])
    expected = Rotation.between(u, [1.0, 0.0, 0.0])
    assert float(expected.angle_to(Rotation.between(u * scale, [1.0, 0.0, 0.0]))) <= 4 * EPS64
    assert np.all(expected.angle_to(Rotation.between(np.stack([u * scale] * 2), [1.0, 0.0, 0.0])) <= 4 * EPS64)
    r = Rotation.from_euler("ZYX", [0.3, 0.2, 0.1])
    _, twist = r.swing_twist([1.0, 0.0, 0.0])
    _, scaled = r.swing_twist([scale, 0.0, 0.0])
    assert float(twist.angle_to(scaled)) <= 4 * EPS64
