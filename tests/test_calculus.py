"""Calculus on SO(3): exp/log, hat/vee, adjoint, Jacobians, angular velocity and integration.

Numerics against mpmath at 40 digits on the float inputs actually passed; Jacobians also
against finite differences; group identities with hypothesis.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from mpmath import mp

from orientation import Rotation, calculus, ops
from tests import edge_cases, oracle
from tests.conftest import EPS64, orthonormality_error, unit_norm_error

DPS = 40


# -- oracle ------------------------------------------------------------------------------


def _mp_exp(v):
    """``(cos(t/2), sin(t/2) v / t)`` in mpmath."""
    with mp.workdps(DPS):
        x = [mp.mpf(float(c)) for c in v]
        t = mp.sqrt(mp.fsum(c * c for c in x))
        if t == 0:
            return [mp.mpf(1), mp.mpf(0), mp.mpf(0), mp.mpf(0)]
        s = mp.sin(t / 2) / t
        return [mp.cos(t / 2)] + [s * c for c in x]


def _mp_log(q):
    """Rotation vector with angle in [0, pi] of a float quaternion, normalised in mpmath."""
    with mp.workdps(DPS):
        c = [mp.mpf(float(v)) for v in q]
        n = mp.sqrt(mp.fsum(v * v for v in c))
        w, x, y, z = (v / n for v in c)
        if w < 0:
            w, x, y, z = -w, -x, -y, -z
        s = mp.sqrt(x * x + y * y + z * z)
        k = 2 * mp.atan2(s, w) / s if s > 0 else mp.mpf(2)
        return [k * x, k * y, k * z]


def _mp_hat(x):
    return mp.matrix([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]])


def _mp_left_jacobian(v):
    """``J_l(phi) = sum_k [phi]x^k / (k + 1)!``: the defining series, not the closed form."""
    with mp.workdps(DPS):
        x = [mp.mpf(float(c)) for c in v]
        h = _mp_hat(x)
        term = mp.eye(3)
        total = mp.eye(3)
        for k in range(1, 400):
            term = term * h / (k + 1)
            total += term
            if mp.mnorm(term, 1) < mp.mpf(10) ** (-DPS - 5):
                break
        return total


def _eps_error(m, exact):
    with mp.workdps(DPS):
        return max(float(abs(mp.mpf(float(m[i, j])) - exact[i, j])) for i in range(3) for j in range(3)) / EPS64


def _angles():
    g = np.random.default_rng(5)
    axes = list(edge_cases.AXES.values())
    # 0.5 is the Taylor threshold of the Jacobians (THETA_SERIES)
    mags = [0.0, 1e-300, 1e-12, 1e-8, 1e-4, 0.3, 0.4999, 0.5, 0.5001, 1.0, 2.0, 3.0]
    mags += [np.pi - 1e-9, np.pi, np.pi + 1e-9, 5.0]
    vs = [m * a for m in mags for a in axes]
    vs += list(g.standard_normal((40, 3)) * g.uniform(0, 3, (40, 1)))
    return np.array(vs)


ROTVECS = _angles()


# -- exp and log -----------------------------------------------------------------------


def test_exp_against_mpmath(jit):
    q = calculus.exp(ROTVECS)
    worst = 0.0
    for v, qq in zip(ROTVECS, q):
        exact = _mp_exp(v)
        worst = max(worst, max(abs(float(qq[i]) - float(exact[i])) for i in range(4)) / EPS64)
    assert worst <= 2.0, worst


def test_log_against_mpmath_on_edge_cases(jit):
    qs = edge_cases.quaternions()
    qs = qs / np.linalg.norm(qs, axis=1, keepdims=True)
    v = calculus.log(qs)
    worst_abs = worst_rel = 0.0
    for q, vv in zip(qs, v):
        exact = _mp_log(q)
        t = float(mp.sqrt(mp.fsum(c * c for c in exact)))
        err = float(mp.sqrt(mp.fsum((mp.mpf(float(a)) - b) ** 2 for a, b in zip(vv, exact))))
        if np.pi - t < 1e-6 and abs(q[0]) < 1e-12:
            continue  # the sign of an exact half turn's axis is a choice, checked below
        worst_abs = max(worst_abs, err / EPS64)
        if t > 0:
            worst_rel = max(worst_rel, err / t / EPS64)
    assert worst_abs <= 4.0, worst_abs
    assert worst_rel <= 4.0, worst_rel


def test_log_of_half_turns_is_pi():
    for q in edge_cases.BANK["half_turn_axis"]:
        v = calculus.log(q)
        assert abs(np.linalg.norm(v) - np.pi) <= 2 * EPS64 * np.pi


@given(st.lists(st.floats(-4, 4), min_size=3, max_size=3))
def test_exp_log_round_trip(v):
    q = calculus.exp(np.array(v))
    assert Rotation.exp(calculus.log(q)).approx_equal(Rotation.from_quat(q), 8 * EPS64)


def test_rotation_exp_log_match_rotvec():
    v = ROTVECS[ROTVECS.any(axis=1)]
    assert np.array_equal(Rotation.exp(v).as_quat(), Rotation.from_rotvec(v).as_quat())
    r = Rotation.random(10, rng=1)
    assert np.array_equal(r.log(), r.as_rotvec())


# -- hat, vee, adjoint -----------------------------------------------------------------


def test_hat_vee():
    v = np.random.default_rng(1).standard_normal((3, 1, 2, 3))
    h = calculus.hat(v)
    assert h.shape == (3, 1, 2, 3, 3)
    u = np.random.default_rng(2).standard_normal(3)
    assert np.allclose(h @ u, np.cross(v, u), rtol=0, atol=4 * EPS64 * 10)
    assert np.array_equal(calculus.vee(h), v)
    assert np.array_equal(h, -np.swapaxes(h, -1, -2))


def test_adjoint_moves_tangent_vectors():
    r = Rotation.random(20, rng=3)
    phi = np.random.default_rng(4).standard_normal((20, 3))
    ad = calculus.adjoint(r)
    lhs = r * Rotation.exp(phi) * r.inv()
    rhs = Rotation.exp(np.einsum("nij,nj->ni", ad, phi))
    assert lhs.approx_equal(rhs, 32 * EPS64).all()


# -- Jacobians -------------------------------------------------------------------------


@pytest.mark.parametrize("which", ["left", "right", "left_inv", "right_inv"])
def test_jacobians_against_mpmath(which, jit):
    v = ROTVECS[np.linalg.norm(ROTVECS, axis=1) < 5.0]
    fn = getattr(calculus, f"{which.split('_')[0]}_jacobian" + ("_inv" if which.endswith("inv") else ""))
    got = fn(v)
    worst = 0.0
    for x, m in zip(v, got):
        sign = 1.0 if which.startswith("left") else -1.0
        exact = _mp_left_jacobian(sign * x)
        if which.endswith("inv"):
            with mp.workdps(DPS):
                exact = mp.inverse(exact)
        worst = max(worst, _eps_error(m, exact))
    assert worst <= 4.0, (which, worst)


@pytest.mark.parametrize("phi", [[0.0, 0.0, 5e-324], [5e-324] * 3, [1e-310, -2e-310, 3e-310]])
def test_subnormal_rotation_vectors(phi, jit):
    """Angles whose half is 0 or subnormal: the identity to first order, no NaN, no error."""
    q = calculus.exp(np.array([phi, phi]))
    assert np.all(q[:, 0] == 1.0)
    assert np.abs(q[:, 1:] - 0.5 * np.array(phi)).max() <= 4 * 5e-324  # subnormal rounding
    for jac in (calculus.left_jacobian, calculus.right_jacobian, calculus.left_jacobian_inv):
        for j in (jac(np.array([phi, phi])), jac(np.array(phi))):
            assert np.abs(j - np.eye(3)).max() <= 1e-309  # I + [phi]x / 2 + ...


def test_single_jacobian_is_the_batch_row():
    batch = calculus.left_jacobian_inv(ROTVECS)
    for i in range(0, len(ROTVECS), 7):
        assert np.array_equal(calculus.left_jacobian_inv(ROTVECS[i]), batch[i])


def _log_rel(p, q):
    return calculus.log(ops.quat_compose(ops.quat_conjugate(p), q))


def test_right_jacobian_finite_differences():
    # central differences with h = 1e-4: truncation ~ h^2 |J''| / 6 ~ 1e-9, rounding ~ eps / h
    h = 1e-4
    tol = 1e7 * EPS64
    for phi in ROTVECS[(np.linalg.norm(ROTVECS, axis=1) < 3.0)][::5]:
        q = calculus.exp(phi)
        cols = []
        lcols = []
        for i in range(3):
            d = np.zeros(3)
            d[i] = h
            cols.append((_log_rel(q, calculus.exp(phi + d)) - _log_rel(q, calculus.exp(phi - d))) / (2 * h))
            lp = calculus.log(ops.quat_compose(calculus.exp(phi + d), ops.quat_conjugate(q)))
            lm = calculus.log(ops.quat_compose(calculus.exp(phi - d), ops.quat_conjugate(q)))
            lcols.append((lp - lm) / (2 * h))
        assert np.abs(np.array(cols).T - calculus.right_jacobian(phi)).max() <= tol
        assert np.abs(np.array(lcols).T - calculus.left_jacobian(phi)).max() <= tol


vectors = st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3).map(np.array)


@given(vectors)
def test_jacobian_identities(phi):
    jl, jr = calculus.left_jacobian(phi), calculus.right_jacobian(phi)
    r = ops.matrix_from_quat(calculus.exp(phi))
    tol = 64 * EPS64
    assert np.abs(jl - r @ jr).max() <= tol  # J_l = R J_r
    assert np.abs(jr - jl.T).max() <= tol
    assert np.abs(jl @ calculus.left_jacobian_inv(phi) - np.eye(3)).max() <= tol
    assert np.abs(jr @ calculus.right_jacobian_inv(phi) - np.eye(3)).max() <= tol
    assert np.abs(jl @ phi - phi).max() <= tol  # phi is J's fixed direction


def test_jacobian_shapes_and_errors():
    assert calculus.left_jacobian(np.zeros((3, 1, 2, 3))).shape == (3, 1, 2, 3, 3)
    assert np.array_equal(calculus.left_jacobian([0.0, 0.0, 0.0]), np.eye(3))
    with pytest.raises(ValueError, match="finite"):
        calculus.left_jacobian([np.nan, 0, 0])
    with pytest.raises(ValueError, match=r"\(\.\.\., 3\)"):
        calculus.right_jacobian([1.0, 2.0])


# -- angular velocity and integration ---------------------------------------------------


@pytest.mark.parametrize("frame", ["body", "world"])
def test_angular_velocity_inverts_integration(frame, jit):
    g = np.random.default_rng(7)
    r = Rotation.random(50, rng=8)
    w = g.standard_normal((50, 3))
    r1 = r.integrate(w, 0.25, frame)
    assert np.abs(r.angular_velocity(r1, 0.25, frame) - w).max() <= 64 * EPS64


def test_body_and_world_velocities_are_related():
    r0, r1 = Rotation.random(30, rng=9), Rotation.random(30, rng=10)
    wb = calculus.angular_velocity(r0, r1, 0.5, "body")
    ww = calculus.angular_velocity(r0, r1, 0.5, "world")
    assert np.abs(r0.apply(wb) - ww).max() <= 64 * EPS64


@pytest.mark.parametrize("frame", ["body", "world"])
def test_integration_is_exact_for_constant_velocity(frame, jit):
    q0 = Rotation.random(rng=11).as_quat()
    w = np.array([0.3, -2.0, 1.1])
    steps = calculus.integrate_series(q0, np.tile(w, (1000, 1)), 1e-3, frame)
    once = calculus.integrate(q0, w, 1.0, frame)
    assert Rotation.from_quat(steps[-1]).approx_equal(Rotation.from_quat(once), 1000 * EPS64)


def test_series_round_trip_batched(jit):
    g = np.random.default_rng(12)
    w = g.standard_normal((40, 3, 2, 3))
    dt = g.uniform(0.01, 0.1, (40, 3, 2))
    q0 = Rotation.random((3, 2), rng=13).as_quat()
    q = calculus.integrate_series(q0, w, dt)
    assert q.shape == (41, 3, 2, 4)
    assert np.abs(q[0] - q0).max() <= 2 * EPS64  # q0 as normalised on input
    assert np.abs(calculus.angular_velocity_series(q, dt) - w).max() <= 1e3 * EPS64


@pytest.mark.parametrize("frame", ["body", "world"])
def test_a_step_whose_rotation_vector_overflows_is_an_error(frame, jit):
    """Finite velocities and steps whose product is not (1e300 rad/s for 1e10 s): a
    ValueError naming the step and the item, not orientations left unwritten."""
    w = np.zeros((3, 2, 3))
    w[1, 1, 0] = 1e300
    with pytest.raises(ValueError, match=r"step 1 \(item \(1,\)\).*overflow"):
        calculus.integrate_series(np.array([1.0, 0.0, 0.0, 0.0]), w, 1e10, frame)
    assert np.isfinite(calculus.integrate_series(np.array([1.0, 0.0, 0.0, 0.0]), w, 1e-300, frame)).all()


@pytest.mark.parametrize("frame", ["body", "world"])
def test_ten_million_steps_stay_rotations(frame):
    """integrate_series over 10^7 steps (in chunks of 10^6, each starting where the last
    ended): every orientation on the way within a few eps of unit norm, and the matrices
    of every 101st orthonormal."""
    g = np.random.default_rng(14)
    q = Rotation.random(rng=15).as_quat()
    for _ in range(10):
        w = g.standard_normal((10**6, 3))
        steps = calculus.integrate_series(q, w, 1e-3, frame)
        assert unit_norm_error(steps) <= 4
        assert orthonormality_error(Rotation.from_quat(steps[1::101]).as_matrix()) <= 8
        q = steps[-1]
    assert orthonormality_error(Rotation.from_quat(q).as_matrix()) <= 8


@pytest.mark.parametrize("frame", ["body", "world"])
def test_repeated_single_integration_steps_stay_rotations(frame):
    """``r = r.integrate(omega, dt)`` a step at a time composes every step onto the last."""
    g = np.random.default_rng(16)
    r = Rotation.random(rng=17)
    quats = np.empty((10**5, 4))
    for k, w in enumerate(g.standard_normal((len(quats), 3))):
        r = r.integrate(w, 1e-3, frame)
        quats[k] = r.as_quat()
    assert unit_norm_error(quats) <= 6
    assert orthonormality_error(Rotation.from_quat(quats).as_matrix()) <= 8


def test_calculus_bad_input():
    r = Rotation.random(rng=1)
    with pytest.raises(ValueError, match="positive time steps"):
        r.integrate([1, 2, 3], 0.0)
    with pytest.raises(ValueError, match="frame"):
        r.integrate([1, 2, 3], 0.1, "inertial")
    with pytest.raises(ValueError, match="finite"):
        calculus.integrate(r, [np.inf, 0, 0], 0.1)
    with pytest.raises(ValueError, match="at least 2"):
        calculus.angular_velocity_series(Rotation.random(1, rng=2), 0.1)


# -- Euler angle kinematics ---------------------------------------------------------------

_SEQUENCES = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"]


@pytest.mark.parametrize("seq", _SEQUENCES + [s.lower() for s in _SEQUENCES])
@pytest.mark.parametrize("frame", ["body", "world"])
def test_euler_rates_match_finite_differences(seq, frame):
    from orientation import euler

    g = np.random.default_rng(abs(hash(seq + frame)) % 2**32)
    angles = g.uniform(-1.2, 1.2, (8, 3)) + np.array([0.0, 1.6 if seq[0] == seq[2] else 0.0, 0.0])
    rates = g.standard_normal((8, 3))
    h = 1e-6
    qp = euler.quat_from_euler(seq, angles + h * rates)
    qm = euler.quat_from_euler(seq, angles - h * rates)
    fd = calculus.angular_velocity(qm, qp, 2 * h, frame)
    omega = calculus.euler_rates_to_angular_velocity(angles, rates, seq, frame=frame)
    # central differences: truncation ~ h^2, rounding ~ eps / h
    assert np.abs(fd - omega).max() <= 1e7 * EPS64
    back = calculus.angular_velocity_to_euler_rates(angles, omega, seq, frame=frame)
    assert np.abs(back - rates).max() <= 1e3 * EPS64


def test_euler_rates_at_gimbal_lock_are_reported():
    from orientation import OrientationWarning

    angles = np.array([[0.3, np.pi / 2, -0.2], [0.3, 0.5, -0.2]])
    with pytest.warns(OrientationWarning, match="1 of 2 rotations are at gimbal lock"):
        rates = calculus.angular_velocity_to_euler_rates(angles, [1.0, 2.0, 3.0], "ZYX")
    assert np.isnan(rates[0]).all() and np.isfinite(rates[1]).all()
    with pytest.raises(ValueError, match="gimbal lock"):
        calculus.angular_velocity_to_euler_rates([0.0, 0.0, 0.0], [1.0, 0, 0], "ZXZ", gimbal="raise")
    near = calculus.angular_velocity_to_euler_rates([0.3, np.pi / 2 - 1e-9, -0.2], [1.0, 2.0, 3.0], "ZYX")
    assert np.isfinite(near).all() and np.abs(near).max() > 1e8


def test_euler_rates_degrees():
    a = np.array([10.0, 20.0, 30.0])
    r = np.array([1.0, -2.0, 0.5])
    w = calculus.euler_rates_to_angular_velocity(a, r, "ZYX", degrees=True)
    assert np.abs(w - calculus.euler_rates_to_angular_velocity(np.radians(a), np.radians(r), "ZYX")).max() <= 4 * EPS64
    assert np.abs(calculus.angular_velocity_to_euler_rates(a, w, "ZYX", degrees=True) - r).max() <= 64 * EPS64


def test_series_time_steps_per_step_broadcast():
    w = np.random.default_rng(14).standard_normal((5, 2, 3))
    dt = np.array([0.1, 0.2, 0.1, 0.3, 0.05])
    q = calculus.integrate_series(Rotation.identity(), w, dt)
    assert q.shape == (6, 2, 4)
    assert np.abs(calculus.angular_velocity_series(q, dt) - w).max() <= 1e3 * EPS64


# -- SE(3) -------------------------------------------------------------------------------------

from orientation import RigidTransform  # noqa: E402


def _mp_ad(xi):
    """``ad_xi = [[K, 0], [P, K]]`` in mpmath, for the ``(phi, rho)`` order."""
    k, p = _mp_hat(xi[:3]), _mp_hat(xi[3:])
    m = mp.zeros(6, 6)
    for i in range(3):
        for j in range(3):
            m[i, j] = m[i + 3, j + 3] = k[i, j]
            m[i + 3, j] = p[i, j]
    return m


def _mp_se3_left_jacobian(v, inverse=False):
    """``J_l(xi) = sum_k ad_xi^k / (k + 1)!`` (the defining series, not the closed form),
    or its inverse; memoised, since the compiled and Python runs ask for the same ones."""
    return _mp_se3_cached(tuple(float(c) for c in v), inverse)


@functools.cache
def _mp_se3_cached(v, inverse):
    with mp.workdps(DPS):
        ad = _mp_ad([mp.mpf(c) for c in v])
        term = mp.eye(6)
        total = mp.eye(6)
        for k in range(1, 600):
            term = term * ad / (k + 1)
            total += term
            if mp.mnorm(term, 1) < mp.mpf(10) ** (-DPS - 5) * mp.mnorm(total, 1):
                break
        return mp.inverse(total) if inverse else total


def _twists():
    g = np.random.default_rng(11)
    axes = list(edge_cases.AXES.values())
    # 0.5 and 2 are the Taylor thresholds of the coefficients (THETA_SERIES, the Q series)
    mags = [0.0, 1e-300, 1e-12, 1e-8, 1e-4, 0.3, 0.4999, 0.5001, 1.0, 1.9999, 2.0, 2.0001, 3.0]
    mags += [np.pi - 1e-9, np.pi, np.pi + 1e-9]
    out = []
    for m in mags:
        for a in axes[::2]:
            out.append(np.concatenate([m * a, g.standard_normal(3) * 10.0 ** g.uniform(-3, 3)]))
    # the principal logarithm's angles and a little beyond (the inverses are singular at 2 pi)
    phi = g.standard_normal((30, 3))
    phi *= g.uniform(0, 3.5, (30, 1)) / np.linalg.norm(phi, axis=1, keepdims=True)
    out += list(np.hstack([phi, g.standard_normal((30, 3)) * 10.0 ** g.uniform(-3, 3, (30, 1))]))
    return np.array(out)


TWISTS = _twists()


def _se3_eps_error(m, exact, rho):
    """Largest error in eps: the rotation blocks absolute, the lower left block relative
    to ``|rho|`` (it is linear in rho)."""
    with mp.workdps(DPS):
        err = 0.0
        size = max(float(np.linalg.norm(rho)), 1e-300)
        for i in range(6):
            for j in range(6):
                e = float(abs(mp.mpf(float(m[i, j])) - exact[i, j]))
                err = max(err, e / size if (i >= 3 and j < 3) else e)
        return err / EPS64


@pytest.mark.parametrize("which", ["left", "right", "left_inv", "right_inv"])
def test_se3_jacobians_against_mpmath(which, jit):
    fn = getattr(calculus, f"se3_{which.split('_')[0]}_jacobian" + ("_inv" if which.endswith("inv") else ""))
    got = fn(TWISTS)
    worst = 0.0
    for x, m in zip(TWISTS, got):
        sign = 1.0 if which.startswith("left") else -1.0
        exact = _mp_se3_left_jacobian(sign * x, which.endswith("inv"))
        worst = max(worst, _se3_eps_error(m, exact, x[3:]))
    assert worst <= 4.0, (which, worst)


def _se3_log_rel(a, b):
    """``Log(a^-1 b)`` of twists ``a``, ``b``."""
    return calculus.se3_log(calculus.se3_exp(a).inv() * calculus.se3_exp(b))


def test_se3_jacobians_finite_differences():
    # central differences with h = 1e-5 on twists of moderate size: truncation ~ h^2 |J''|,
    # rounding ~ eps |xi| / h
    h = 1e-5
    tol = 1e7 * EPS64
    small = TWISTS[(np.linalg.norm(TWISTS[:, :3], axis=1) < 3.0) & (np.linalg.norm(TWISTS[:, 3:], axis=1) < 10.0)]
    for xi in small[::4]:
        right, left = [], []
        e = calculus.se3_exp(xi)
        for i in range(6):
            d = np.zeros(6)
            d[i] = h
            right.append((_se3_log_rel(xi, xi + d) - _se3_log_rel(xi, xi - d)) / (2 * h))
            lp = calculus.se3_log(calculus.se3_exp(xi + d) * e.inv())
            lm = calculus.se3_log(calculus.se3_exp(xi - d) * e.inv())
            left.append((lp - lm) / (2 * h))
        assert np.abs(np.array(right).T - calculus.se3_right_jacobian(xi)).max() <= tol, xi
        assert np.abs(np.array(left).T - calculus.se3_left_jacobian(xi)).max() <= tol, xi


@given(st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6).map(np.array))
def test_se3_jacobian_identities(xi):
    jl, jr = calculus.se3_left_jacobian(xi), calculus.se3_right_jacobian(xi)
    tol = 256 * EPS64 * max(1.0, float(np.abs(xi).max()))
    ad = calculus.se3_adjoint(calculus.se3_exp(xi))
    assert np.abs(jl - ad @ jr).max() <= tol  # J_l = Ad_Exp(xi) J_r
    assert np.abs(jl @ calculus.se3_left_jacobian_inv(xi) - np.eye(6)).max() <= tol
    assert np.abs(jr @ calculus.se3_right_jacobian_inv(xi) - np.eye(6)).max() <= tol
    assert np.abs(jl @ xi - xi).max() <= tol  # xi is J's fixed direction


def test_se3_hat_vee_and_exp_is_the_matrix_exponential():
    from scipy.linalg import expm

    h = calculus.se3_hat(TWISTS)
    assert h.shape == TWISTS.shape[:-1] + (4, 4)
    assert np.array_equal(calculus.se3_vee(h), TWISTS)
    assert np.array_equal(h[..., 3, :], np.zeros(TWISTS.shape[:-1] + (4,)))
    m = calculus.se3_exp(TWISTS).as_matrix()
    for x, mm in zip(TWISTS[::3], m[::3]):
        assert np.abs(expm(calculus.se3_hat(x)) - mm).max() <= 64 * EPS64 * max(1.0, np.abs(x).max())


def test_se3_adjoint_moves_twists():
    p = RigidTransform.random(20, rng=3)
    xi = np.random.default_rng(4).standard_normal((20, 6))
    lhs = p * calculus.se3_exp(xi) * p.inv()
    rhs = calculus.se3_exp(np.einsum("nij,nj->ni", calculus.se3_adjoint(p), xi))
    assert lhs.approx_equal(rhs, 64 * EPS64, translation_atol=64 * EPS64).all()
    # a matrix is read as RigidTransform.from_matrix reads it (a rounding of the quaternion)
    assert np.abs(calculus.se3_adjoint(p.as_matrix()) - calculus.se3_adjoint(p)).max() <= 16 * EPS64


@pytest.mark.parametrize("frame", ["body", "spatial"])
def test_twist_and_its_integration(frame, jit):
    a = RigidTransform.random((4, 3), rng=5, translation_scale=3.0)
    b = RigidTransform.random((4, 3), rng=6, translation_scale=3.0)
    dt = np.linspace(0.1, 2.0, 3)
    xi = calculus.twist(a, b, dt, frame)
    assert xi.shape == (4, 3, 6)
    assert calculus.integrate_twist(a, xi, dt, frame).approx_equal(b, 32 * EPS64).all()
    # its rotation part is the angular velocity ("spatial" is the world frame there)
    w = calculus.angular_velocity(a.rotation, b.rotation, dt, "body" if frame == "body" else "world")
    assert np.abs(xi[..., :3] - w).max() <= 8 * EPS64 * np.abs(w).max()
    if frame == "spatial":
        body = calculus.twist(a, b, dt)
        ad = calculus.se3_adjoint(a)
        assert np.abs(np.einsum("...ij,...j->...i", ad, body) - xi).max() <= 64 * EPS64 * np.abs(xi).max()


def test_twist_of_a_pure_translation_and_of_the_identity():
    a = RigidTransform.from_components([1.0, 2.0, 3.0], Rotation.from_rotvec([0.0, 0.0, np.pi / 2]))
    b = RigidTransform.from_translation([0.5, 0.0, 0.0]) * a
    # rounding: a few eps of |t| / dt = 7.5
    body = calculus.twist(a, b, 0.5)
    assert np.abs(body - [0, 0, 0, 0.0, -1.0, 0]).max() <= 32 * EPS64  # R^T (dt / dt) in body axes
    spatial = calculus.twist(a, b, 0.5, "spatial")
    assert np.abs(spatial - [0, 0, 0, 1.0, 0, 0]).max() <= 32 * EPS64
    assert np.array_equal(calculus.twist(a, a, 1.0), np.zeros(6))


def test_se3_errors():
    with pytest.raises(ValueError, match="finite twists"):
        calculus.se3_left_jacobian([np.nan, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match=r"\(\.\.\., 6\)"):
        calculus.se3_right_jacobian([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="frame"):
        calculus.twist(RigidTransform.identity(), RigidTransform.identity(), 1.0, "world")
    with pytest.raises(ValueError, match="positive time steps"):
        calculus.twist(RigidTransform.identity(), RigidTransform.identity(), 0.0)
    assert np.array_equal(calculus.se3_left_jacobian(np.zeros(6)), np.eye(6))


@functools.cache
def _long_series(frame: str) -> tuple[np.ndarray, np.ndarray, float, list]:
    """3000 random steps, a start, the time step and the exact running products (mpmath,
    of the steps' exact exponentials), once per frame."""
    g = np.random.default_rng(16)
    n, dt = 3000, 1e-2
    w = g.standard_normal((n, 3))
    q0 = ops.quat_normalize(g.standard_normal(4))
    exact, running = oracle.quat(q0), []
    with mp.workdps(DPS):
        for k in range(n):
            e = oracle.rotvec_to_quat([float(c) for c in w[k] * dt])
            exact = oracle.multiply(exact, e) if frame == "body" else oracle.multiply(e, exact)
            running.append(exact)
    return q0, w, dt, running


@pytest.mark.parametrize("frame", ["body", "world"])
def test_a_long_series_stays_within_a_few_eps_of_the_exact_product(frame, jit):
    """3000 random steps against the exact running product: the worst orientation on the
    way within 6 eps of rotation angle (3.8 and 4.4 measured). The running products are
    a scan, at most 2 log2 n products deep; taken one after the other, the steps drifted
    to 15.3 and 16.1 eps here."""
    q0, w, dt, running = _long_series(frame)
    got = calculus.integrate_series(q0, w, dt, frame)
    with mp.workdps(DPS):
        worst = max(oracle.angle_in_eps(got[k + 1], exact) for k, exact in enumerate(running))
    assert worst <= 6.0, worst
