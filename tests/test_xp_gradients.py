"""Gradients of the array-API path, at the points where the field's gradients go NaN:
exactly the identity, angles of 1e-8, near and at half turns, and Euler angles away
from the lock; in float64, against finite differences (``torch.autograd.gradcheck``,
``jax.test_util.check_grads`` forward and reverse) and against the analytic Jacobians
of :mod:`orientation.calculus`.

Where no gradient exists mathematically the tests pin what is returned (finite, and
the documented value): the angle at the identity (0), the rotation vector at an exact
half turn (the ``w >= 0`` side's)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orientation import calculus
from orientation import functional as F

from .backends import available

torch = pytest.importorskip("torch", reason="torch not installed: pip install -e '.[torch]'") if available("torch") else None
pytestmark = pytest.mark.skipif(not available("torch"), reason="torch (and array_api_compat) not installed")

_G = np.random.default_rng(20261222)
_AXIS = np.array([0.36, -0.48, 0.8])
_R = _G.standard_normal(3)

ROTVEC_POINTS = {
    "identity": np.zeros(3),
    "1e-8": 1e-8 * _AXIS,
    "1e-4": 1e-4 * _AXIS,
    "0.1": 0.1 * _AXIS,  # the series' switch
    "random": _R,
    "near pi": (math.pi - 1e-6) * _AXIS,
    "pi": math.pi * _AXIS,
}


def _quat(v: np.ndarray) -> np.ndarray:
    return F.quat_from_rotvec(v)


QUAT_POINTS = {name: _quat(v) for name, v in ROTVEC_POINTS.items()}
QUAT_POINTS["w < 0"] = -_quat(_R)
QUAT_POINTS["pi, w = 0"] = np.array([0.0, *_AXIS])  # an exact half turn


def _t(a):
    return torch.tensor(np.asarray(a, dtype=np.float64), requires_grad=True)


def _gradcheck(f, *args):
    assert torch.autograd.gradcheck(f, tuple(_t(a) for a in args), eps=1e-7, atol=1e-6, rtol=1e-6)


def _finite_grad(f, *args):
    ts = tuple(_t(a) for a in args)
    out = f(*ts)
    grads = torch.autograd.grad(out.sum(), ts)
    assert all(torch.isfinite(g).all() for g in grads), grads
    return [g.numpy() for g in grads]


# -- torch: every operation at every point ----------------------------------------------------


@pytest.mark.parametrize("point", ROTVEC_POINTS)
def test_exp(point):
    _gradcheck(F.quat_from_rotvec, ROTVEC_POINTS[point])
    _gradcheck(lambda v: F.matrix_from_quat(F.quat_from_rotvec(v)), ROTVEC_POINTS[point])


@pytest.mark.parametrize("point", [p for p in QUAT_POINTS if p not in ("pi", "pi, w = 0")])
def test_log_and_conversions(point):
    """(At a half turn the logarithm jumps: below. The angle is checked away from its
    cone at the identity, beyond the finite differences' step.)"""
    q = QUAT_POINTS[point]
    for f in (F.rotvec_from_quat, F.mrp_from_quat, F.matrix_from_quat):
        _gradcheck(f, q)
    if point not in ("identity", "1e-8"):
        _gradcheck(lambda q: F.axis_angle_from_quat(q)[1], q)
    if point not in ("identity", "1e-8", "1e-4"):  # the axis' curvature ~ 1/angle^2 defeats the differences
        _gradcheck(lambda q: F.axis_angle_from_quat(q)[0], q)


def test_log_at_an_exact_half_turn():
    """``w = 0``: the rotation vector jumps from ``pi n`` to ``-pi n``; the gradient is
    the ``w >= 0`` side's, finite, and equal to its limit from that side."""
    q = QUAT_POINTS["pi, w = 0"]
    at = _finite_grad(F.rotvec_from_quat, q)[0]
    near = _finite_grad(F.rotvec_from_quat, q + np.array([1e-9, 0, 0, 0]))[0]
    assert np.allclose(at, near, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("point", ["identity", "1e-8"])
def test_angle_where_no_gradient_exists(point):
    """The angle ``|phi|`` is a cone at the identity: the gradient returned there is 0
    (the least-norm subgradient), finite, never NaN; at 1e-8 it is the true one."""
    q = QUAT_POINTS[point]
    (g,) = _finite_grad(F.quat_angle, q)
    (ga,) = _finite_grad(lambda q: F.axis_angle_from_quat(q)[1], q)
    (gax,) = _finite_grad(lambda q: F.axis_angle_from_quat(q)[0], q)
    if point == "identity":
        assert not g.any() and not ga.any() and not gax.any()
    else:  # the slope of the cone, 2 in the direction of v
        v = q[1:] / np.linalg.norm(q[1:])
        assert np.allclose(g[1:], 2.0 * v, rtol=1e-7) and np.allclose(ga[1:], 2.0 * v, rtol=1e-7)


@pytest.mark.parametrize("point", [p for p in QUAT_POINTS if p != "identity"])
def test_matrix_to_quat_along_the_group(point):
    """``q -> quat_from_matrix(matrix_from_quat(q))`` (the matrix stays a rotation for any
    nonzero q), read sign-free as ``q q^T``; and the tangent Jacobian at each point is
    ``dq/dphi = q (0, e_i) / 2``, analytically."""
    q = QUAT_POINTS[point]

    def f(q):
        p = F.quat_from_matrix(F.matrix_from_quat(q))[0]
        return p[..., :, None] * p[..., None, :]

    _gradcheck(f, q)
    q0 = torch.tensor(q / np.linalg.norm(q))
    r0 = F.matrix_from_quat(q0)

    def g(phi):
        return F.quat_from_matrix(r0 @ F.matrix_from_quat(F.quat_from_rotvec(phi)))[0]

    jac = torch.autograd.functional.jacobian(g, torch.zeros(3, dtype=torch.float64)).numpy()
    p0 = g(torch.zeros(3, dtype=torch.float64)).numpy()
    expected = np.stack([0.5 * F.quat_multiply(p0, np.array([0.0, *e])) for e in np.eye(3)], axis=-1)
    assert np.allclose(jac, expected, atol=1e-12)


@pytest.mark.parametrize("point", list(QUAT_POINTS))
def test_compose_apply_distance(point):
    q = QUAT_POINTS[point]
    p = _quat(_G.standard_normal(3))
    v = _G.standard_normal(3)
    _gradcheck(lambda a, b: F.matrix_from_quat(F.quat_compose(a, b)), p, q)
    _gradcheck(F.quat_rotate, q, v)
    if point not in ("identity",):
        _gradcheck(lambda a, b: F.quat_angle(F.quat_multiply(F.quat_conjugate(a), b)), p, q)
    # the distance of a rotation to itself: the tip of a cone; finite (the rounding of
    # conj(q) q decides which slope of the cone is returned)
    (g,) = _finite_grad(lambda a: F.quat_angle(F.quat_multiply(F.quat_conjugate(a), a.detach())), q)
    assert np.linalg.norm(g) <= 2.0 + 1e-12


SLERP_ENDS = {
    "equal": (QUAT_POINTS["random"], QUAT_POINTS["random"]),
    "1e-8 apart": (QUAT_POINTS["random"], F.quat_compose(QUAT_POINTS["random"], QUAT_POINTS["1e-8"])),
    "random": (QUAT_POINTS["random"], QUAT_POINTS["0.1"]),
    "near a half turn": (QUAT_POINTS["identity"], QUAT_POINTS["near pi"]),
    "opposite signs": (QUAT_POINTS["random"], -QUAT_POINTS["1e-4"]),
}


@pytest.mark.parametrize("ends", SLERP_ENDS)
@pytest.mark.parametrize("t", [0.0, 0.3, 1.0])
def test_slerp(ends, t):
    a, b = SLERP_ENDS[ends]
    _gradcheck(lambda a, b, t: F.matrix_from_quat(F.quat_slerp(a, b, t)), a, b, np.array(t))
    _gradcheck(lambda q, t: F.matrix_from_quat(F.quat_power(q, t)), b, np.array(t))


EULER_POINTS = {"random": np.array([0.3, -0.7, 2.1]), "small": np.array([1e-8, -1e-8, 0.0]),
                "zero": np.zeros(3), "1e-3 from the lock": np.array([0.4, math.pi / 2 - 1e-3, -0.2]),
                "near half turns": np.array([math.pi - 1e-4, 0.2, 1e-4 - math.pi])}  # fmt: skip
# (the angles wrap at +-pi: a finite difference across the wrap measures the jump)


@pytest.mark.parametrize("point", EULER_POINTS)
@pytest.mark.parametrize("seq", ["ZYX", "xyz", "ZXZ"])
def test_euler(point, seq):
    a = EULER_POINTS[point].copy()
    if seq == "ZXZ":
        a[1] += 1.0  # the proper sequence's lock is at 0 and pi
    _gradcheck(lambda x: F.quat_from_euler(seq, x), a)
    q = F.quat_from_euler(seq, a)
    _gradcheck(lambda q: F.euler_from_quat(q, seq, gimbal="ignore"), q)


def test_exp_log_general_quaternions():
    for q in (np.array([0.5, 0.0, 0.0, 0.0]), np.array([1.2, 1e-9, 0.0, -2e-9]), np.array([-0.7, 0.2, 0.3, -0.1])):
        _gradcheck(F.quat_exp, q)
        _gradcheck(F.quat_log, q)


@pytest.mark.parametrize("point", ROTVEC_POINTS)
def test_analytic_jacobians(point):
    """``d/de Exp(phi + e) = Exp(phi) (0, J_r(phi) e / 2)`` and ``d/de Log(Exp(phi) Exp(e))
    = J_r(phi)^-1`` at e = 0 (orientation.calculus's right Jacobians)."""
    phi = ROTVEC_POINTS[point]
    if point == "pi":
        phi = phi * (1 - 1e-9)  # the logarithm is principal: a half turn has two
    tp = torch.tensor(phi)
    jac = torch.autograd.functional.jacobian(F.quat_from_rotvec, tp).numpy()
    q = F.quat_from_rotvec(phi)
    jr = calculus.right_jacobian(phi)
    expected = np.stack([0.5 * F.quat_multiply(q, np.array([0.0, *jr[:, i]])) for i in range(3)], axis=-1)
    assert np.allclose(jac, expected, atol=1e-12)

    q0 = torch.tensor(q)

    def log_after(e):
        return F.rotvec_from_quat(F.quat_multiply(q0, F.quat_from_rotvec(e)))

    jac = torch.autograd.functional.jacobian(log_after, torch.zeros(3, dtype=torch.float64)).numpy()
    assert np.allclose(jac, calculus.right_jacobian_inv(phi), atol=1e-9 if point != "pi" else 1e-3)


# -- JAX: the same points, forward and reverse mode -------------------------------------------


def _central_differences(f, x: np.ndarray, h: float = 1e-7) -> np.ndarray:
    """The Jacobian of ``f`` at ``x`` by central differences of the numpy path (the
    compiled kernels: an implementation independent of the one differentiated)."""
    cols = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = h
        cols.append((np.asarray(f(x + e)) - np.asarray(f(x - e))) / (2 * h))
    return np.stack(cols, axis=-1)


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed: pip install -e '.[jax]'")
def test_jax_gradients_at_the_edge_points():
    """``jax.jacfwd`` and ``jax.jacrev`` (jitted once per function) against each other
    and against central differences of the numpy kernels, at the same points."""
    import jax

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp

    cases = [(F.quat_from_rotvec, ROTVEC_POINTS, ())]
    cases += [(f, QUAT_POINTS, ("pi", "pi, w = 0")) for f in (F.rotvec_from_quat, F.matrix_from_quat, F.mrp_from_quat)]
    cases += [(F.quat_angle, QUAT_POINTS, ("identity", "1e-8", "pi", "pi, w = 0"))]
    for f, points, no_differences in cases:
        fwd, rev = jax.jit(jax.jacfwd(f)), jax.jit(jax.jacrev(f))
        for name, x in points.items():
            jf, jr = np.asarray(fwd(jnp.asarray(x))), np.asarray(rev(jnp.asarray(x)))
            assert np.isfinite(jf).all() and np.allclose(jf, jr, atol=1e-12), (f.__name__, name)
            if name not in no_differences:  # (jumps and cones: the tests above pin those values)
                assert np.allclose(jf, _central_differences(f, x), atol=1e-6), (f.__name__, name)
    a, b = SLERP_ENDS["equal"]
    slerp = jax.jit(jax.jacfwd(lambda a, b, t: F.matrix_from_quat(F.quat_slerp(a, b, t)), argnums=(0, 1, 2)))
    for t in (0.0, 0.3, 1.0):
        ja, jb, jt = (np.asarray(j) for j in slerp(jnp.asarray(a), jnp.asarray(b), jnp.asarray(t)))
        assert np.allclose(ja, _central_differences(lambda x: F.matrix_from_quat(F.quat_slerp(x, b, np.asarray(t))), a), atol=1e-6)
        assert np.allclose(jb, _central_differences(lambda x: F.matrix_from_quat(F.quat_slerp(a, x, np.asarray(t))), b), atol=1e-6)
        assert np.isfinite(jt).all()
    phi = ROTVEC_POINTS["1e-8"]
    jac = jax.jacfwd(F.quat_from_rotvec)(jnp.asarray(phi))
    q = F.quat_from_rotvec(phi)
    jr = calculus.right_jacobian(phi)
    expected = np.stack([0.5 * F.quat_multiply(q, np.array([0.0, *jr[:, i]])) for i in range(3)], axis=-1)
    assert np.allclose(np.asarray(jac), expected, atol=1e-12)
