"""Calculus on tensors: hat and vee, the SO(3) and SE(3) Jacobians and the pose adjoint on
torch, JAX and array_api_strict arrays, against the numpy kernels; gradients against
float64 finite differences (torch gradcheck, jax.grad) at the identity, 1e-8 from it,
generic points, the series thresholds and half turns."""

from __future__ import annotations

import functools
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


def test_angular_velocity_and_integration_take_tensors(be):
    """Made of operations that take tensors."""
    q = be.put(np.array([[1.0, 0.0, 0.0, 0.0]]))
    w = calculus.angular_velocity(q, be.put(np.array([[0.0, 1.0, 0.0, 0.0]])), 0.5)
    assert be.is_native(w)
    np.testing.assert_allclose(be.get(w), [[2 * math.pi, 0.0, 0.0]], atol=8 * EPS64)


# -- integrate_series and the Euler-rate conversions --------------------------------------

SEQS = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"]


def _series_inputs() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    g = np.random.default_rng(21)
    q0 = np.array([[1.0, 0.0, 0.0, 0.0], [0.5, 0.5, 0.5, 0.5], [0.0, 0.0, 0.0, 1.0]])  # identity, generic, a half turn
    w = g.standard_normal((40, 3, 3)) * 3.0
    w[5] = 0.0  # steps of no rotation
    w[6, 1] = [1e-9, 0.0, -1e-9]
    return q0, w, g.uniform(0.01, 0.2, (40, 3))


@pytest.mark.parametrize("frame", ["body", "world"])
def test_integrate_series_matches_numpy(be, frame):
    """40 steps from the identity, a generic rotation and a half turn, zero and tiny steps
    among them; per-step, scalar and numpy time steps: within 16 eps of the kernel's."""
    q0, w, dt = _series_inputs()
    for step in (be.put(dt), 0.05, dt):
        ref = calculus.integrate_series(q0, w, step if isinstance(step, float) else dt, frame)
        got = calculus.integrate_series(be.put(q0), be.put(w), step, frame)
        assert be.is_native(got) and tuple(got.shape) == (41, 3, 4)
        err = np.abs(be.get(got) - ref).max() / EPS64
        assert err <= 16, err
    # numpy start and velocities beside tensor time steps: the time steps' library
    got = calculus.integrate_series(q0, w, be.put(dt), frame)
    assert be.is_native(got) and np.abs(be.get(got) - calculus.integrate_series(q0, w, dt, frame)).max() <= 16 * EPS64
    # one start broadcast against a batch of series
    got = calculus.integrate_series(be.put(q0[1]), be.put(w), 0.05, frame)
    assert np.abs(be.get(got) - calculus.integrate_series(q0[1], w, 0.05, frame)).max() <= 16 * EPS64


@pytest.mark.parametrize("frame", ["body", "world"])
@pytest.mark.parametrize("seq", SEQS + [s.lower() for s in SEQS[::5]])
def test_euler_rates_match_numpy(be, seq, frame):
    """Both directions, every sequence (some extrinsic), against the numpy path."""
    g = np.random.default_rng(22)
    a = g.uniform(-1.2, 1.2, (20, 3))
    a[:, 1] += 1.6 if seq[0] == seq[2] else 0.0  # proper sequences: away from their lock at 0
    r = g.standard_normal((20, 3))
    w = calculus.euler_rates_to_angular_velocity(a, r, seq, frame=frame)
    got = calculus.euler_rates_to_angular_velocity(be.put(a), be.put(r), seq, frame=frame)
    assert be.is_native(got)
    assert np.abs(be.get(got) - w).max() <= 8 * EPS64 * np.abs(w).max()
    back = calculus.angular_velocity_to_euler_rates(be.put(a), be.put(w), seq, frame=frame)
    assert be.is_native(back)
    ref = calculus.angular_velocity_to_euler_rates(a, w, seq, frame=frame)
    assert np.abs(be.get(back) - ref).max() <= 64 * EPS64 * np.abs(ref).max()


def test_euler_rates_in_degrees_and_numpy_beside_tensors(be):
    a, r = np.array([[10.0, 20.0, 30.0]]), np.array([[1.0, -2.0, 0.5]])
    w = calculus.euler_rates_to_angular_velocity(a, r, "ZYX", degrees=True)
    got = calculus.euler_rates_to_angular_velocity(be.put(a), r, "ZYX", degrees=True)
    assert be.is_native(got)
    assert np.abs(be.get(got) - w).max() <= 4 * EPS64
    back = calculus.angular_velocity_to_euler_rates(be.put(a), be.put(w), "ZYX", degrees=True)
    assert np.abs(be.get(back) - r).max() <= 64 * EPS64


def test_euler_rates_at_gimbal_lock_on_tensors(be):
    """NaN rates at the lock, counted and reported as on numpy (warn, raise, ignore)."""
    import warnings

    a = be.put(np.array([[0.3, math.pi / 2, 0.1], [0.1, 0.2, 0.3], [0.0, -math.pi / 2, 2.0]]))
    w = be.put(np.ones((3, 3)))
    with pytest.warns(UserWarning, match="2 of 3 rotations are at gimbal lock for ZYX"):
        rates = be.get(calculus.angular_velocity_to_euler_rates(a, w, "ZYX"))
    assert np.isnan(rates[[0, 2]]).all() and np.isfinite(rates[1]).all()
    np.testing.assert_allclose(rates[1], calculus.angular_velocity_to_euler_rates(be.get(a)[1], np.ones(3), "ZYX"),
                               rtol=64 * EPS64)  # fmt: skip
    with pytest.raises(ValueError, match="2 of 3 rotations are at gimbal lock"):
        calculus.angular_velocity_to_euler_rates(a, w, "ZYX", gimbal="raise")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(be.get(calculus.angular_velocity_to_euler_rates(a, w, "ZYX", gimbal="ignore"))[0]).all()


def test_series_and_rates_errors_on_tensors(be):
    q = be.put(np.array([1.0, 0.0, 0.0, 0.0]))
    w = np.zeros((3, 2, 3))
    w[1, 1, 2] = np.inf
    with pytest.raises(ValueError, match="finite angular velocities"):
        calculus.integrate_series(q, be.put(w), 0.1)
    with pytest.raises(ValueError, match="finite positive time steps"):
        calculus.integrate_series(q, be.put(np.zeros((3, 2, 3))), be.put(np.array([0.1, 0.0, 0.1])))
    with pytest.raises(ValueError, match="finite positive time steps"):
        calculus.integrate_series(q, be.put(np.zeros((3, 2, 3))), -1.0)
    with pytest.raises(ValueError, match=r"shape \(n, \.\.\., 3\)"):
        calculus.integrate_series(q, be.put(np.zeros(3)), 0.1)
    big = np.zeros((2, 3))
    big[1, 0] = 1e300
    with pytest.raises(ValueError, match=r"step 1: omega dt overflows .* omega = \[1e\+300, 0.0, 0.0\], dt = 1"):
        calculus.integrate_series(q, be.put(big), 1e10)
    two = np.zeros((2, 2, 3))
    two[1, 1, 0] = 1e300
    with pytest.raises(ValueError, match=r"step 1 \(item \(1,\)\): omega dt overflows"):
        calculus.integrate_series(q, be.put(two), be.put(np.array([1.0, 1e10])))
    with pytest.raises(ValueError, match="finite Euler angles"):
        calculus.euler_rates_to_angular_velocity(be.put(np.array([0.0, np.nan, 0.0])), be.put(np.ones(3)), "ZYX")
    with pytest.raises(ValueError, match="three-axis sequence"):
        calculus.euler_rates_to_angular_velocity(be.put(np.zeros(3)), be.put(np.ones(3)), "ZY")


@functools.cache
def _exact_series(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Velocities ``(n, 3)``, a start, and the exact product (mpmath, 40 digits) of the start
    and every step's exponential of the float64 vector ``omega dt`` (dt = 0.01)."""
    import mpmath

    mpmath.mp.dps = 40
    w = np.random.default_rng(23).standard_normal((n, 3))
    q0 = np.array([0.5, 0.5, 0.5, 0.5])
    cur = [mpmath.mpf(c) for c in q0]
    for v in (w * 0.01).tolist():
        v = [mpmath.mpf(c) for c in v]
        t = mpmath.sqrt(sum(c * c for c in v))
        e = [mpmath.cos(t / 2)] + [c * mpmath.sin(t / 2) / t for c in v]
        a = cur
        cur = [a[0] * e[0] - a[1] * e[1] - a[2] * e[2] - a[3] * e[3], a[0] * e[1] + a[1] * e[0] + a[2] * e[3] - a[3] * e[2],
               a[0] * e[2] - a[1] * e[3] + a[2] * e[0] + a[3] * e[1], a[0] * e[3] + a[1] * e[2] - a[2] * e[1] + a[3] * e[0]]  # fmt: skip
    return w, q0, np.array([float(c) for c in cur])


def test_series_of_many_steps_against_the_exact_product(be):
    """2000 body-frame steps: the tensor path's tree of products ends within 2 eps of the
    exact product of the steps (its rounding grows with log n)."""
    w, q0, exact = _exact_series(2000)
    got = be.get(calculus.integrate_series(be.put(q0), be.put(w), 0.01))[-1]
    err = np.abs(got - exact).max() / EPS64
    assert err <= 2, err


def test_series_dtype_is_that_of_the_start_and_velocities(be):
    """float32 only when the start and the velocities are both float32 (numpy's rule); the
    time steps' dtype does not count, and mixed dtypes work (one JAX scan carry)."""
    q0, w, dt = _series_inputs()
    f32 = {"torch": "torch.float32", "jax": "float32", "array_api_strict": "float32"}[be.name]
    cases = [
        ((q0, w, be.put(np.full((40, 3), 2, dtype=np.int64)) if be.name != "jax" else be.put(dt)), "float64"),
        ((be.put(q0.astype(np.float32)), be.put(w.astype(np.float32)), be.put(dt)), f32),
        ((be.put(q0.astype(np.float32)), be.put(w), 0.05), "float64"),
        ((be.put(q0), be.put(w.astype(np.float32)), be.put(dt.astype(np.float32))), "float64"),
    ]
    for (q, v, d), want in cases:
        got = calculus.integrate_series(q, v, d)
        assert be.is_native(got) and str(got.dtype).endswith(want.split(".")[-1]), (got.dtype, want)
        ref = calculus.integrate_series(np.asarray(be.get(q) if not isinstance(q, np.ndarray) else q, np.float64),
                                        np.asarray(be.get(v) if not isinstance(v, np.ndarray) else v, np.float64),
                                        d if isinstance(d, float) else np.asarray(be.get(d), np.float64))  # fmt: skip
        tol = (16 if want == "float64" else 64) * float(np.finfo(np.float32 if want != "float64" else np.float64).eps)
        assert np.abs(be.get(got) - ref).max() <= tol


def test_series_overflow_names_the_step_where_the_time_steps_carry_the_batch(be):
    """Velocities ``(2, 1, 3)``, time steps ``(2, 3)``: the step and the item of the
    broadcast batch, as numpy names them; a huge but finite rotation vector is no overflow."""
    q = be.put(np.array([1.0, 0.0, 0.0, 0.0]))
    w = np.zeros((2, 1, 3))
    w[1, 0, 0] = 1e150
    d = np.array([[1.0, 1.0, 1.0], [1.0, 1.0, 1e200]])
    with pytest.raises(ValueError, match=r"step 1 \(item \(2,\)\): omega dt overflows"):
        calculus.integrate_series(np.array([1.0, 0.0, 0.0, 0.0]), w, d)
    with pytest.raises(ValueError, match=r"step 1 \(item \(2,\)\): omega dt overflows"):
        calculus.integrate_series(q, be.put(w), be.put(d))


def test_series_and_rates_keep_the_dtype_and_make_no_host_copy():
    torch = pytest.importorskip("torch", reason="torch not installed")
    q0, w, dt = _series_inputs()
    for dtype in (np.float32, np.float64):
        outs = [
            calculus.integrate_series(no_host(q0.astype(dtype)), no_host(w.astype(dtype)), 0.05),
            calculus.integrate_series(no_host(q0.astype(dtype)), no_host(w.astype(dtype)), no_host(dt.astype(dtype))),
            calculus.euler_rates_to_angular_velocity(no_host(w[0].astype(dtype)), no_host(w[1].astype(dtype)), "ZYX"),
            calculus.angular_velocity_to_euler_rates(no_host(w[0].astype(dtype)), no_host(w[1].astype(dtype)), "XYX",
                                                     frame="world", gimbal="ignore"),
        ]  # fmt: skip
        assert {type(o).__name__ for o in outs} == {"NoHost"}
        assert {o.dtype for o in outs} == {torch.as_tensor(np.zeros(1, dtype)).dtype}


@pytest.mark.parametrize("frame", ["body", "world"])
def test_series_and_rates_gradcheck(frame):
    """torch gradcheck (float64 finite differences) through 6 steps (one of no rotation, one
    of 1e-9 rad) in the start and the velocities, and through both Euler-rate maps."""
    torch = pytest.importorskip("torch", reason="torch not installed")
    q0, w, dt = _series_inputs()
    qt = torch.tensor(q0[:2], requires_grad=True)
    wt = torch.tensor(w[3:9, :2], requires_grad=True)
    dtt = torch.tensor(dt[3:9, :2], requires_grad=True)
    assert torch.autograd.gradcheck(lambda q, v, d: calculus.integrate_series(q, v, d, frame), (qt, wt, dtt))
    a = torch.tensor([[0.3, 0.4, -1.0], [0.0, 0.0, 0.0], [2.0, -1.2, 0.5]], dtype=torch.float64, requires_grad=True)
    r = torch.tensor(w[0], requires_grad=True)
    assert torch.autograd.gradcheck(lambda x, y: calculus.euler_rates_to_angular_velocity(x, y, "ZYX", frame=frame), (a, r))
    assert torch.autograd.gradcheck(lambda x, y: calculus.angular_velocity_to_euler_rates(x, y, "XZY", frame=frame),
                                    (a, r))  # fmt: skip


def test_series_and_rates_under_jax_jit_vmap_and_grad():
    """One ``lax.scan``: jit and vmap agree with numpy; the gradient of the last orientation
    in the velocities agrees with central differences; traced bad input is NaN from its
    step on, and traced gimbal lock is NaN without a warning."""
    pytest.importorskip("jax", reason="jax not installed")
    pytest.importorskip("array_api_compat", reason="array_api_compat not installed")
    import warnings

    get("jax")
    import jax
    import jax.numpy as jnp

    q0, w, dt = _series_inputs()
    f = jax.jit(lambda q, v, d: calculus.integrate_series(q, v, d))
    np.testing.assert_allclose(np.asarray(f(q0, w, dt)), calculus.integrate_series(q0, w, dt), atol=16 * EPS64)
    per = jax.vmap(lambda q, v, d: calculus.integrate_series(q, v, d), in_axes=(0, 1, 1), out_axes=1)(q0, w, dt)
    np.testing.assert_allclose(np.asarray(per), calculus.integrate_series(q0, w, dt), atol=16 * EPS64)

    def last(v: jnp.ndarray) -> jnp.ndarray:
        return jnp.sum(calculus.integrate_series(q0[1], v, 0.05)[-1] * jnp.array([0.1, -0.7, 0.3, 0.5]))

    v = jnp.asarray(w[:8, 1])
    grad = np.asarray(jax.grad(last)(v))
    last = jax.jit(last)  # the differences: one compiled function for 48 calls
    h, fd = 1e-6, np.zeros((8, 3))
    for i in range(8):
        for j in range(3):
            e = np.zeros((8, 3))
            e[i, j] = h
            fd[i, j] = (float(last(v + e)) - float(last(v - e))) / (2 * h)
    np.testing.assert_allclose(grad, fd, atol=1e-8)
    bad = w[:, :1].copy()
    bad[10, 0, 0] = np.nan
    out = np.asarray(f(q0[:1], bad, 0.05))
    assert np.isfinite(out[:11]).all() and np.isnan(out[11:]).all()
    lock = jnp.asarray([[0.3, math.pi / 2, 0.1], [0.1, 0.2, 0.3]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rates = np.asarray(jax.jit(lambda a: calculus.angular_velocity_to_euler_rates(a, jnp.ones((2, 3)), "ZYX"))(lock))
    assert np.isnan(rates[0]).all() and np.isfinite(rates[1]).all()