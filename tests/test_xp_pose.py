"""Rigid transforms on the array-API path: ``RigidTransform`` and ``functional.pose`` on
torch, JAX and array_api_strict arrays give the numpy path's results (to a few eps), in
the input's library and dtype, with no host copy; the same errors for bad eager input;
gradients of the exponential coordinates that are finite and right at the identity
(against finite differences and against calculus' analytic Jacobian); JAX ``jit`` and
``vmap`` with ``RigidTransform`` as a pytree."""

from __future__ import annotations

import numpy as np
import pytest

from orientation import RigidTransform, Rotation, calculus, normalize_dual_quat

from . import edge_cases
from .backends import get, no_host, params
from .conftest import EPS64

BUDGET = 16.0
"""Error allowed against the numpy path, in eps of the values' scale (rotations: the
angle; translations and matrices: relative to the largest entry of the result)."""


@pytest.fixture(params=params())
def be(request):
    return get(request.param)


def _poses() -> tuple[np.ndarray, np.ndarray]:
    """The edge bank's quaternions (identity, half turns, tiny angles, random) with
    translations of sizes 1e-3 to 1e3 in varied directions."""
    q = edge_cases.quaternions()
    g = np.random.default_rng(11)
    t = g.standard_normal((len(q), 3)) * np.geomspace(1e-3, 1e3, len(q))[:, None]
    t[:3] = 0.0
    return q, t


def _close(got: np.ndarray, ref: np.ndarray, budget: float = BUDGET, inputs: np.ndarray | None = None) -> None:
    """Within ``budget`` eps of the larger of 1, the row's largest entry and (for results
    that cancel, as ``R t + t`` near a half turn) the row's largest input."""
    assert got.shape == ref.shape and got.dtype == ref.dtype
    axes = tuple(range(1, ref.ndim))
    scale = np.maximum(1.0, np.max(np.abs(ref), axis=axes, keepdims=True) if axes else np.abs(ref))
    if inputs is not None:
        scale = np.maximum(scale, np.max(np.abs(inputs), axis=-1, keepdims=True))
    err = np.max(np.abs(got - ref) / scale) / EPS64
    assert err <= budget, f"{err:.1f} eps"


def _same_rotations(qa: np.ndarray, qb: np.ndarray) -> None:
    d = np.abs(np.sum(qa * qb, axis=-1))
    assert np.all(1.0 - d <= BUDGET * EPS64), float(np.max(1.0 - d))


def _pair(be):
    q, t = _poses()
    ours = RigidTransform.from_components(t, Rotation.from_quat(q))
    theirs = RigidTransform.from_components(be.put(t), Rotation.from_quat(be.put(q)))
    return ours, theirs


def _arrays(be, p: RigidTransform) -> tuple[np.ndarray, np.ndarray]:
    q, t = p.rotation.as_quat(), p.translation
    assert be.is_native(q) and be.is_native(t), (type(q), type(t))
    return be.get(q), be.get(t)


OPS = {
    "as_matrix": lambda p, pts: p.as_matrix(),
    "inv": lambda p, pts: p.inv(),
    "compose": lambda p, pts: p * p,
    "compose_single": lambda p, pts: p * p[1],
    "compose_rotation": lambda p, pts: p.rotation * p,
    "apply": lambda p, pts: p.apply(pts),
    "apply_inverse": lambda p, pts: p.apply(pts, inverse=True),
    "apply_vectors": lambda p, pts: p.apply(pts, translate=False),
    "as_exp_coords": lambda p, pts: p.as_exp_coords(),
    "exp_round_trip": lambda p, pts: RigidTransform.from_exp_coords(p.as_exp_coords()),
    "as_dual_quat": lambda p, pts: p.as_dual_quat(),
    "as_dual_quat_xyzw": lambda p, pts: p.as_dual_quat(scalar_first=False),
    "from_dual_quat": lambda p, pts: RigidTransform.from_dual_quat(p.as_dual_quat()),
    "from_dual_quat_drifted": lambda p, pts: RigidTransform.from_dual_quat(
        p.as_dual_quat(scalar_first=False) * 1.01 + 1e-3, scalar_first=False, non_unit="normalize"),
    "normalize_dual_quat": lambda p, pts: normalize_dual_quat(p.as_dual_quat() * 1.01 + 1e-3),
    "from_matrix": lambda p, pts: RigidTransform.from_matrix(p.as_matrix()),
    "from_matrix_projected": lambda p, pts: RigidTransform.from_matrix(p.as_matrix() * _ROT_SCALE(p)),
    "power": lambda p, pts: p ** 0.3,
    "angle_to": lambda p, pts: p.angle_to(p.inv()),
    "translation_distance": lambda p, pts: p.translation_distance(p.inv()),
    "distance": lambda p, pts: p.distance(p.inv(), 0.5),
    "from_translation": lambda p, pts: RigidTransform.from_translation(p.translation),
    "from_rotation": lambda p, pts: RigidTransform.from_rotation(p.rotation),
}  # fmt: skip


def _ROT_SCALE(p):
    """Scales the rotation block by 1.001 (a non-orthonormal block, projected), leaving
    the last row and the translation column as they are."""
    m = np.ones((4, 4))
    m[:3, :3] = 1.001
    return m


@pytest.mark.parametrize("op", sorted(OPS))
def test_operations_match_numpy(be, op):
    ours, theirs = _pair(be)
    pts = np.random.default_rng(5).standard_normal((len(ours), 3)) * 10.0
    if op == "from_matrix_projected":
        m = _ROT_SCALE(ours)
        ref, got = RigidTransform.from_matrix(ours.as_matrix() * m), RigidTransform.from_matrix(theirs.as_matrix() * be.put(m))
    else:
        ref, got = OPS[op](ours, pts), OPS[op](theirs, be.put(pts))
    if isinstance(ref, RigidTransform):
        gq, gt = _arrays(be, got)
        _same_rotations(gq, ref.rotation.as_quat())
        _close(gt, ref.translation, inputs=np.concatenate([ours.translation, pts], axis=-1))
    else:
        assert be.is_native(got), type(got)
        _close(be.get(got), ref)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_dtype_is_kept(dtype):
    torch = pytest.importorskip("torch", reason="torch not installed")
    q, t = _poses()
    p = RigidTransform.from_components(torch.as_tensor(t.astype(dtype)), Rotation.from_quat(torch.as_tensor(q.astype(dtype))))
    outs = [p.as_matrix(), p.inv().translation, (p * p).rotation.as_quat(), p.as_exp_coords(), p.as_dual_quat(),
            p.apply(torch.as_tensor(t.astype(dtype)))]  # fmt: skip
    assert {str(o.dtype) for o in outs} == {str(torch.as_tensor(np.zeros(1, dtype)).dtype)}


def test_no_host_copy():
    """Tensors that refuse conversion to numpy go through every pose operation."""
    pytest.importorskip("torch", reason="torch not installed")
    q, t = _poses()
    qh, th = no_host(q), no_host(t)
    p = RigidTransform.from_components(th, Rotation.from_quat(qh))
    outs = [p.as_matrix(), p.inv().translation, (p * p).translation, p.apply(th), p.as_exp_coords(),
            RigidTransform.from_exp_coords(p.as_exp_coords()).translation, p.as_dual_quat(),
            RigidTransform.from_dual_quat(p.as_dual_quat()).translation, RigidTransform.from_matrix(p.as_matrix()).translation,
            (p ** 0.5).translation, p.distance(p, 1.0), RigidTransform.from_translation(th).translation]  # fmt: skip
    assert [type(o).__name__ for o in outs] == ["NoHost"] * len(outs)


BAD = [
    ("from_components", lambda a: RigidTransform.from_components(a, Rotation.identity(2)),
     np.array([[0.0, 1.0, 2.0], [np.nan, 0.0, 0.0]])),
    ("from_matrix", RigidTransform.from_matrix, np.stack([np.eye(4), np.eye(4) * 2.0])),
    ("from_matrix", RigidTransform.from_matrix, np.stack([np.eye(4), np.diag([1.0, 1.0, -1.0, 1.0])])),
    ("from_exp_coords", RigidTransform.from_exp_coords, np.array([[0.0] * 6, [0.1, 0.0, 0.0, np.inf, 0.0, 0.0]])),
    ("from_dual_quat", RigidTransform.from_dual_quat, np.array([[1.0] + [0.0] * 7, [0.0] * 8])),
    ("apply", lambda a: RigidTransform.identity(2).apply(a), np.array([[0.0, 1.0, 2.0], [0.0, np.inf, 0.0]])),
]  # fmt: skip


@pytest.mark.parametrize("name,build,arg", BAD, ids=[f"{b[0]}-{i}" for i, b in enumerate(BAD)])
def test_eager_errors_name_the_bad_item(be, name, build, arg):
    with pytest.raises(ValueError, match="index 1"):
        build(be.put(arg)) if name not in ("from_components", "apply") else _foreign_call(be, name, arg)


def _foreign_call(be, name, arg):
    a = be.put(arg)
    if name == "from_components":
        return RigidTransform.from_components(a, Rotation.from_quat(be.put(np.array([[1.0, 0, 0, 0]] * 2))))
    return RigidTransform.from_components(be.put(np.zeros((2, 3))), Rotation.from_quat(be.put(np.array([[1.0, 0, 0, 0]] * 2)))).apply(a)


# -- gradients -------------------------------------------------------------------------------

_TWISTS = [np.zeros(6), np.array([1e-8, -2e-8, 5e-9, 0.3, -1.0, 2.0]), np.array([0.3, -0.2, 0.9, 1.0, 2.0, -0.5]),
           np.array([0.0, 0.0, np.pi - 1e-6, 1.0, 0.0, 0.5]), np.array([1e-3, 0.0, 0.0, 0.0, 1.0, 0.0])]  # fmt: skip


@pytest.mark.parametrize("i", range(len(_TWISTS)))
def test_exp_and_log_gradients_pass_gradcheck(i):
    """torch.autograd.gradcheck (float64 finite differences) of Exp and of Log o Exp, at the
    identity, 1e-8 from it, a generic twist and near a half turn."""
    torch = pytest.importorskip("torch", reason="torch not installed")
    xi = torch.tensor(_TWISTS[i], dtype=torch.float64, requires_grad=True)

    def exp(x):
        p = RigidTransform.from_exp_coords(x)
        return torch.cat([p.rotation.as_quat(), p.translation])

    def log_exp(x):
        return RigidTransform.from_exp_coords(x).as_exp_coords()

    assert torch.autograd.gradcheck(exp, (xi,), eps=1e-6, atol=1e-7)
    assert torch.autograd.gradcheck(log_exp, (xi,), eps=1e-6, atol=1e-7)


@pytest.mark.parametrize("i", range(len(_TWISTS)))
def test_exp_translation_jacobian_is_the_left_jacobian(i):
    """d t / d rho of ``Exp(phi, rho)`` is ``J_l(phi)`` (calculus' analytic Jacobian, on the
    numpy kernels), and Log's d rho / d t is its inverse, at the identity included."""
    torch = pytest.importorskip("torch", reason="torch not installed")
    xi = torch.tensor(_TWISTS[i], dtype=torch.float64)
    jac = torch.autograd.functional.jacobian(lambda x: RigidTransform.from_exp_coords(x).translation, xi)
    phi = _TWISTS[i][:3]
    jl = calculus.left_jacobian(phi)
    assert np.max(np.abs(jac[:, 3:].numpy() - jl)) <= 8 * EPS64
    q = Rotation.from_rotvec(phi).as_quat()
    t = torch.tensor(np.array([1.0, -2.0, 0.5]), dtype=torch.float64)
    jinv = torch.autograd.functional.jacobian(
        lambda x: RigidTransform.from_components(x, Rotation.from_quat(torch.as_tensor(q))).as_exp_coords()[3:], t)
    assert np.max(np.abs(jinv.numpy() - calculus.left_jacobian_inv(phi))) <= 8 * EPS64
    assert np.isfinite(jac.numpy()).all()


# -- JAX --------------------------------------------------------------------------------------


def test_jax_jit_vmap_and_pytree():
    jax = pytest.importorskip("jax", reason="jax not installed")
    pytest.importorskip("array_api_compat", reason="array_api_compat not installed")
    get("jax")  # 64-bit floats
    import jax.numpy as jnp

    q, t = _poses()
    ours = RigidTransform.from_components(t, Rotation.from_quat(q))
    p = RigidTransform.from_components(jnp.asarray(t), Rotation.from_quat(jnp.asarray(q)))
    pts = jnp.asarray(np.random.default_rng(2).standard_normal((len(q), 3)))
    # a RigidTransform in and out of jit (a pytree), composed, inverted and applied
    f = jax.jit(lambda p, x: ((p * p.inv() * p), p.apply(x), p.as_exp_coords()))
    prod, moved, log = f(p, pts)
    assert isinstance(prod, RigidTransform)
    _close(np.asarray(prod.translation), ours.translation)
    _close(np.asarray(moved), ours.apply(np.asarray(pts)))
    _close(np.asarray(log), ours.as_exp_coords())
    # vmap over twists, and a gradient at the identity
    xs = jnp.asarray(np.stack(_TWISTS))
    ts = jax.vmap(lambda x: RigidTransform.from_exp_coords(x).translation)(xs)
    _close(np.asarray(ts), RigidTransform.from_exp_coords(np.stack(_TWISTS)).translation)
    g = jax.grad(lambda x: RigidTransform.from_exp_coords(x).translation.sum())(jnp.zeros(6))
    assert np.allclose(np.asarray(g), [0.0, 0.0, 0.0, 1.0, 1.0, 1.0], atol=1e-15)


def test_jax_traced_bad_input_is_nan():
    jax = pytest.importorskip("jax", reason="jax not installed")
    get("jax")
    import jax.numpy as jnp

    m = jnp.asarray(np.stack([np.eye(4), np.eye(4) * 2.0]))
    out = np.asarray(jax.jit(lambda m: RigidTransform.from_matrix(m).translation)(m))
    assert np.isfinite(out[0]).all() and np.isnan(out[1]).all()
