"""Calculus on tensors: hat and vee, the SO(3) and SE(3) Jacobians and the pose adjoint on
torch, JAX and array_api_strict arrays, against the numpy kernels; gradients against
float64 finite differences (torch gradcheck, jax.grad) at the identity, 1e-8 from it,
generic points, the series thresholds and half turns."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orientation import RigidTransform, Rotation, calculus
from orientation.functional.calculus import se3_adjoint

from .backends import get, no_host, params
from .conftest import EPS64

SO3 = ["left_jacobian", "right_jacobian", "left_jacobian_inv", "right_jacobian_inv"]
SE3 = ["se3_left_jacobian", "se3_right_jacobian", "se3_left_jacobian_inv", "se3_right_jacobian_inv"]


def _rotvecs() -> np.ndarray:
    """Angles 0, 1e-300, 1e-8, about the series thresholds (0.5 and 2), generic, pi and
    just below it, and up to 5 rad (J^-1 is infinite at 2 pi: its condition there, not
    the formula, would set the error)."""
    rng = np.random.default_rng(3)
    axes = rng.standard_normal((12, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = [0.0, 1e-300, 1e-8, 0.4999999, 0.5, 0.5000001, 1.0, 1.9999999, 2.0, 2.0000001, math.pi - 1e-6, math.pi, 5.0]
    v = np.concatenate([a * axes for a in angles])
    return np.concatenate([v, [[0.0, 0.0, math.pi], [-math.pi, 0.0, 0.0]]])


def _twists() -> np.ndarray:
    v = _rotvecs()
    return np.concatenate([v, np.random.default_rng(4).standard_normal(v.shape) * 3.0], axis=1)


def _close(got: np.ndarray, ref: np.ndarray, budget: float) -> None:
    """Within ``budget`` eps of each matrix's largest entry (entries near 0 are sums of
    terms of that size)."""
    scale = np.maximum(np.max(np.abs(ref), axis=(-2, -1), keepdims=True), 1.0)
    err = np.max(np.abs(got - ref) / scale) / EPS64
    assert err <= budget, err


@pytest.fixture(params=params())
def be(request):
    return get(request.param)


@pytest.mark.parametrize("name", SO3 + SE3)
def test_jacobians_match_numpy(be, name):
    x, budget = (_twists(), 8) if name.startswith("se3") else (_rotvecs(), 4)
    got = getattr(calculus, name)(be.put(x))
    assert be.is_native(got), type(got)
    _close(be.get(got), getattr(calculus, name)(x), budget)


def test_hat_vee_and_adjoint_match_numpy(be):
    v, xi = _rotvecs(), _twists()
    q = np.random.default_rng(5).standard_normal((len(v), 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    for f, args in [(calculus.hat, (v,)), (calculus.se3_hat, (xi,)), (calculus.vee, (calculus.hat(v) + 0.1,)),
                    (calculus.se3_vee, (calculus.se3_hat(xi) + 0.1,)), (se3_adjoint, (q, v)), (se3_adjoint, (q, v[3]))]:  # fmt: skip
        got = f(*(be.put(a) for a in args))
        assert be.is_native(got), (f.__name__, type(got))
        np.testing.assert_allclose(be.get(got), f(*args), rtol=4 * EPS64, atol=4 * EPS64)
    pose = RigidTransform.from_components(be.put(v), Rotation.from_quat(be.put(q)))
    got = calculus.se3_adjoint(pose)
    assert be.is_native(got)
    np.testing.assert_allclose(be.get(got), se3_adjoint(q, v), rtol=4 * EPS64, atol=4 * EPS64)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_dtype_is_kept_and_nothing_is_copied_to_the_host(dtype):
    torch = pytest.importorskip("torch", reason="torch not installed")
    v, xi = _rotvecs().astype(dtype), _twists().astype(dtype)
    outs = [getattr(calculus, n)(no_host(v)) for n in SO3] + [getattr(calculus, n)(no_host(xi)) for n in SE3]
    outs += [calculus.hat(no_host(v)), calculus.se3_hat(no_host(xi)), calculus.vee(no_host(np.eye(3, dtype=dtype)))]
    assert {type(o).__name__ for o in outs} == {"NoHost"}
    assert {o.dtype for o in outs} == {torch.as_tensor(np.zeros(1, dtype)).dtype}


@pytest.mark.parametrize("name", SO3 + SE3)
def test_eager_errors_name_the_bad_item(be, name):
    width = 6 if name.startswith("se3") else 3
    bad = np.zeros((3, width))
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"expected finite .* at index 1"):
        getattr(calculus, name)(be.put(bad))
    with pytest.raises(ValueError, match="shape"):
        getattr(calculus, name)(be.put(np.zeros((2, width + 1))))


_POINTS = [np.zeros(3), np.array([1e-8, -2e-8, 5e-9]), np.array([0.3, -0.2, 0.25]), np.array([0.0, 0.5, 0.0]),
           np.array([0.3, -1.2, 0.9]), np.array([0.0, 2.0, 0.0]), np.array([0.0, 0.0, math.pi - 1e-6]),
           np.array([0.0, 0.0, math.pi])]  # fmt: skip


@pytest.mark.parametrize("i", range(len(_POINTS)))
def test_gradients_pass_gradcheck(i):
    """Every Jacobian differentiates in float64 as finite differences say, at the identity
    (where the coefficients are series), at the thresholds and at half turns."""
    torch = pytest.importorskip("torch", reason="torch not installed")
    phi = torch.tensor(_POINTS[i], dtype=torch.float64, requires_grad=True)
    xi = torch.tensor(np.concatenate([_POINTS[i], [0.7, -1.0, 0.4]]), dtype=torch.float64, requires_grad=True)
    for name in SO3:
        assert torch.autograd.gradcheck(getattr(calculus, name), (phi,), eps=1e-6, atol=1e-7), name
    for name in SE3:
        assert torch.autograd.gradcheck(getattr(calculus, name), (xi,), eps=1e-6, atol=1e-7), name


def test_the_left_jacobian_is_the_derivative_of_the_exponential():
    """``J_l(phi)`` is what it claims: ``d/dd log(exp(phi + d) exp(phi)^-1)`` at ``d = 0``,
    differentiated by torch through the array-API exp and log, at the identity included."""
    torch = pytest.importorskip("torch", reason="torch not installed")
    from orientation.functional import quat_compose, quat_conjugate

    for p in _POINTS[:-2]:
        phi = torch.tensor(p, dtype=torch.float64)
        q = calculus.exp(phi)

        def world(d):
            return calculus.log(quat_compose(calculus.exp(phi + d), quat_conjugate(q)))

        jac = torch.autograd.functional.jacobian(world, torch.zeros(3, dtype=torch.float64))
        np.testing.assert_allclose(jac.numpy(), calculus.left_jacobian(phi).numpy(), atol=64 * EPS64)


def test_jax_jit_vmap_grad_and_traced_bad_input():
    jax = pytest.importorskip("jax", reason="jax not installed")
    pytest.importorskip("array_api_compat", reason="array_api_compat not installed")
    get("jax")  # 64-bit floats
    import jax.numpy as jnp

    xi = _twists()
    f = jax.jit(lambda x: (calculus.se3_left_jacobian(x), calculus.left_jacobian_inv(x[..., :3])))
    a, b = f(jnp.asarray(xi))
    _close(np.asarray(a), calculus.se3_left_jacobian(xi), 8)
    _close(np.asarray(b), calculus.left_jacobian_inv(xi[:, :3]), 4)
    rows = jax.vmap(calculus.right_jacobian)(jnp.asarray(xi[:, :3]))
    _close(np.asarray(rows), calculus.right_jacobian(xi[:, :3]), 4)
    # the gradient of a trace at the identity: d tr J_l / d phi = 0 there, finite
    g = jax.grad(lambda p: jnp.trace(calculus.left_jacobian(p)) + jnp.sum(calculus.se3_left_jacobian_inv(
        jnp.concatenate([p, p])) ** 2))(jnp.zeros(3))  # fmt: skip
    assert np.isfinite(np.asarray(g)).all()
    eps = 1e-6
    fd = [(float(jnp.trace(calculus.left_jacobian(jnp.asarray(e)))) - float(jnp.trace(calculus.left_jacobian(jnp.asarray(-e)))))
          / (2 * eps) for e in np.eye(3) * eps]  # fmt: skip
    gt = jax.grad(lambda p: jnp.trace(calculus.left_jacobian(p)))(jnp.zeros(3))
    np.testing.assert_allclose(np.asarray(gt), fd, atol=1e-8)
    bad = np.array([[0.1, 0.2, 0.3], [np.nan, 0.0, 0.0]])
    out = np.asarray(jax.jit(calculus.left_jacobian)(jnp.asarray(bad)))
    assert np.isfinite(out[0]).all() and np.isnan(out[1]).all()


def test_numpy_only_functions_refuse_tensors_by_name(be):
    """What the array-API path does not cover says so, instead of copying to numpy."""
    q = be.put(np.array([[1.0, 0.0, 0.0, 0.0]]))
    with pytest.raises(TypeError, match="integrate_series takes numpy arrays only"):
        calculus.integrate_series(q, be.put(np.ones((2, 1, 3))), 0.1)
    with pytest.raises(TypeError, match="angular_velocity_from_euler_rates takes numpy arrays only"):
        calculus.euler_rates_to_angular_velocity(be.put(np.ones(3)), be.put(np.ones(3)), "ZYX")
    with pytest.raises(TypeError, match="euler_rates_from_angular_velocity takes numpy arrays only"):
        calculus.angular_velocity_to_euler_rates(be.put(np.ones(3)), be.put(np.ones(3)), "ZYX")
    # angular velocity and integration are made of operations that take tensors
    w = calculus.angular_velocity(q, be.put(np.array([[0.0, 1.0, 0.0, 0.0]])), 0.5)
    assert be.is_native(w)
    np.testing.assert_allclose(be.get(w), [[2 * math.pi, 0.0, 0.0]], atol=8 * EPS64)
