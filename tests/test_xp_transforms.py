"""Program transformations on the array-API path: JAX ``jit``, ``vmap``, ``grad`` with
``Rotation`` and ``Quaternion`` as pytrees; invalid input under tracing (NaN, and the
opt-in ``checkify`` check) against eager input (the clear errors); ``torch.compile``
with ``fullgraph=True`` (no graph break) and ``torch.func.vmap`` / ``grad``."""

from __future__ import annotations

import numpy as np
import pytest

import orientation
from orientation import Quaternion, Rotation
from orientation import functional as F

from .backends import available

_Q = np.random.default_rng(7).standard_normal((6, 4))
_V = np.random.default_rng(8).standard_normal((6, 3))

needs_jax = pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed: pip install -e '.[jax]'")
needs_torch = pytest.mark.skipif(not available("torch"), reason="torch (and array_api_compat) not installed: pip install -e '.[torch]'")


@pytest.fixture
def jax():
    import jax

    jax.config.update("jax_enable_x64", True)
    return jax


@needs_jax
def test_jit_returns_and_takes_rotations(jax):
    import jax.numpy as jnp

    q = jnp.asarray(_Q)
    r = jax.jit(Rotation.from_quat)(q)
    assert isinstance(r, Rotation) and r.shape == (6,)
    ref = Rotation.from_quat(_Q)
    out = jax.jit(lambda r, v: ((r * r.inv() * r).as_matrix(), r.apply(v), r.as_rotvec(), r.as_euler("ZYX"),
                                r.power(0.5).as_quat()))(r, jnp.asarray(_V))  # fmt: skip
    expected = (ref.as_matrix(), ref.apply(_V), ref.as_rotvec(), ref.as_euler("ZYX"), ref.power(0.5).as_quat())
    for a, b in zip(out, expected):
        assert np.allclose(np.asarray(a), b, atol=1e-14)
    leaves, tree = jax.tree_util.tree_flatten(r)
    assert len(leaves) == 1 and isinstance(jax.tree_util.tree_unflatten(tree, leaves), Rotation)
    c = jax.jit(lambda q: q * q.conjugate())(Quaternion.from_array(q))
    assert isinstance(c, Quaternion)


def _central(f, x, h=1e-6):
    """Central differences of the numpy function ``f`` (to a scalar per item of the
    batch ``x (..., k)``) in each of the ``k`` components: ``(..., k)``."""
    out = np.zeros_like(x)
    for i in range(x.shape[-1]):
        e = np.zeros(x.shape[-1])
        e[i] = h
        out[..., i] = (f(x + e) - f(x - e)) / (2 * h)
    return out


@needs_jax
def test_vmap_and_grad(jax):
    """vmap of a method, grad of a function of quaternions, jit of grad with respect to
    a Rotation (a pytree: the gradient is a Rotation of the leaf's gradient), vmap of
    grad: against central differences of the numpy path."""
    import jax.numpy as jnp

    qn = _Q / np.linalg.norm(_Q, axis=-1, keepdims=True)
    r = Rotation.from_quat(jnp.asarray(_Q))
    m = jax.vmap(lambda r: r.as_matrix())(r)
    assert np.allclose(np.asarray(m), Rotation.from_quat(_Q).as_matrix(), atol=1e-15)
    g = jax.grad(lambda q: Rotation.from_quat(q).angle_to(Rotation.identity()).sum())(jnp.asarray(_Q))
    want = _central(lambda q: Rotation.from_quat(q).angle_to(Rotation.identity()), _Q)
    assert np.abs(np.asarray(g) - want).max() <= 1e-8
    g = jax.jit(jax.grad(lambda r: r.as_rotvec().sum()))(r)
    assert isinstance(g, Rotation)
    want = _central(lambda q: F.rotvec_from_quat(q).sum(axis=-1), qn)
    assert np.abs(np.asarray(g._q) - want).max() <= 1e-8
    per_item = jax.vmap(jax.grad(lambda q: Rotation.from_quat(q).magnitude()))(jnp.asarray(_Q))
    want = _central(lambda q: Rotation.from_quat(q).magnitude(), _Q)
    assert per_item.shape == (6, 4) and np.abs(np.asarray(per_item) - want).max() <= 1e-8


@needs_jax
def test_jit_with_rotations_made_of_constants(jax):
    """Inside ``jax.jit`` every operation is traced, that on a concrete array captured by
    the function too: rotations made of such constants, combined with the traced
    arguments, give the eager results (not a failed conversion of a traced boolean),
    and an invalid constant gives NaN there."""
    import jax.numpy as jnp

    q = jnp.asarray([0.0, 1.0, 0.0, 0.0])
    qs = jnp.asarray([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.6, 0.0, 0.8, 0.0]])
    from orientation import Slerp

    cases = {
        "apply": (lambda v: Rotation.from_quat(q).apply(v), jnp.ones(3)),
        "power": (lambda t: Rotation.from_quat(q).power(t).as_quat(), jnp.asarray(0.5)),
        "mean": (lambda w: Rotation.from_quat(qs).mean(w).as_quat(), jnp.ones(3)),
        "slerp": (lambda t: Slerp(jnp.arange(3.0), Rotation.from_quat(qs))(t).as_quat(), jnp.asarray([0.5, 1.5])),
        "compose": (lambda a: (Rotation.from_euler("xyz", a) * Rotation.from_quat(q)).as_quat(), jnp.asarray([0.1, 0.2, 0.3])),
        "matrix": (lambda s: Rotation.from_matrix(s * Rotation.from_quat(qs).as_matrix()).as_quat(), jnp.asarray(1.0)),
    }  # fmt: skip
    for name, (f, x) in cases.items():
        got, want = np.asarray(jax.jit(f)(x)), np.asarray(f(x))
        assert np.abs(got - want).max() <= 1e-15, name
    zero = jnp.zeros(4)
    out = np.asarray(jax.jit(lambda v: Rotation.from_quat(zero).apply(v))(jnp.ones(3)))
    assert np.isnan(out).all()
    # under jax.grad or jax.vmap alone, operations on constants stay concrete: checked
    with pytest.raises(ValueError, match="quaternion at index 0 is zero"):
        jax.grad(lambda v: jnp.sum(Rotation.from_quat(jnp.zeros((2, 4))).apply(v)))(jnp.ones(3))
    with pytest.raises(ValueError, match="is a reflection"):
        jax.vmap(lambda v: Rotation.from_matrix(-jnp.eye(3)).apply(v))(jnp.ones((2, 3)))


@needs_jax
def test_invalid_input_under_tracing(jax):
    """Traced: NaN where the input is invalid, the other items untouched; inside
    ``orientation.xp.checks()`` a checkify check reports it. Eager: the clear error."""
    import jax.numpy as jnp
    from jax.experimental import checkify

    bad = jnp.asarray(_Q).at[2].set(0.0)
    f = jax.jit(lambda q: Rotation.from_quat(q).as_quat())
    out = np.asarray(f(bad))
    assert np.isnan(out[2]).all() and np.isfinite(np.delete(out, 2, axis=0)).all()
    err, _ = checkify.checkify(f)(bad)  # not asked for: no check
    assert err.get() is None
    with orientation.xp.checks():
        err, _ = checkify.checkify(jax.jit(lambda q: Rotation.from_quat(q).as_quat()))(bad)
        ok, _ = checkify.checkify(jax.jit(lambda q: Rotation.from_quat(q).as_quat()))(jnp.asarray(_Q))
    assert "invalid input" in err.get() and ok.get() is None
    with pytest.raises(ValueError, match=r"quaternion at index 2 is zero"):
        Rotation.from_quat(bad)
    m = jnp.stack([jnp.eye(3), -jnp.eye(3)])
    assert np.isnan(np.asarray(jax.jit(lambda m: Rotation.from_matrix(m).as_quat())(m))[1]).all()
    with pytest.raises(ValueError, match="reflection"):
        Rotation.from_matrix(m)


@needs_jax
def test_jit_projects_only_a_batch_that_needs_it(jax):
    """Under jax.jit the SVD projection sits in a lax.cond branch: a batch of rotations
    takes the other branch (the numpy result to 2 eps); a batch with one matrix to project
    gives numpy's projection (polar) to rounding and the other rows bit for bit as
    before, with finite gradients, and so does vmap (where the cond becomes a select)."""
    import jax.numpy as jnp

    m = Rotation.from_quat(_Q).as_matrix()
    f = jax.jit(lambda m: F.quat_from_matrix(m))
    def primitives(jaxpr, inside=()):  # (primitive, the primitives it sits in) of every equation
        for eqn in jaxpr.eqns:
            yield eqn.primitive.name, inside
            for p in eqn.params.values():
                for sub in p if isinstance(p, (tuple, list)) else [p]:
                    sub = getattr(sub, "jaxpr", sub)
                    if hasattr(sub, "eqns"):
                        yield from primitives(sub, inside + (eqn.primitive.name,))

    found = list(primitives(jax.make_jaxpr(lambda m: F.quat_from_matrix(m))(jnp.asarray(m)).jaxpr))
    assert [inside for name, inside in found if name == "svd"] and all("cond" in inside for name, inside in found if name == "svd")
    q, res = f(jnp.asarray(m))
    assert np.abs(np.asarray(q) - F.quat_from_matrix(m)[0]).max() <= 2 * np.finfo(float).eps
    assert np.abs(np.asarray(res) - F.quat_from_matrix(m)[1]).max() <= 2 * np.finfo(float).eps
    m2 = m.copy()
    m2[3] *= 1.01
    q2 = np.asarray(f(jnp.asarray(m2))[0])
    want = F.quat_from_matrix(m2)[0]
    assert np.abs(q2 - want).max() <= 64 * np.finfo(float).eps
    assert np.array_equal(q2[[0, 1, 2, 4, 5]], np.asarray(q)[[0, 1, 2, 4, 5]])  # the other branch leaves them alone
    v = np.asarray(jax.vmap(lambda m: F.quat_from_matrix(m)[0])(jnp.asarray(m2)))
    assert np.abs(v - want).max() <= 64 * np.finfo(float).eps
    g = jax.grad(lambda m: f(m)[0].sum())(jnp.asarray(m2))
    assert bool(jnp.isfinite(g).all())


@needs_torch
def test_torch_compile_fullgraph():
    """The conversions, composition and apply trace into one graph (no break)."""
    import torch

    def f(q, v):
        r = Rotation.from_quat(q)
        return (r.as_matrix(), r.as_rotvec(), (r * r).apply(v), Rotation.from_matrix(r.as_matrix()).as_quat(),
                Rotation.from_rotvec(v).as_quat(), r.as_euler("ZYX", gimbal="ignore"), r.magnitude(),
                r.power(0.3).as_quat(), F.matrix_from_6d(F.sixd_from_matrix(r.as_matrix(), "columns"), "columns"))  # fmt: skip

    q, v = torch.as_tensor(_Q), torch.as_tensor(_V)
    orientation.xp.prepare_torch()  # done by the first eager tensor, or by importing torch first
    out = torch.compile(f, fullgraph=True, backend="eager")(q, v)
    for a, b in zip(out, f(q, v)):
        assert torch.equal(a, b)


@needs_torch
def test_torch_compile_projects_only_a_batch_that_needs_it():
    """Under torch.compile the SVD projection sits in a torch.cond branch (its
    autograd.Function without the forward-mode rule, which Dynamo cannot trace): a batch
    of rotations takes the other branch (eager's result to 2 eps), a batch with one matrix
    to project gives eager's projection (polar) to rounding and the other rows bit for
    bit as before; forward and backward trace into one graph, with eager's gradient."""
    import torch

    graphs = []

    def backend(gm, example_inputs):
        graphs.append(gm)
        return gm.forward

    orientation.xp.prepare_torch()
    m = torch.as_tensor(Rotation.from_quat(_Q).as_matrix())
    f = torch.compile(lambda m: F.quat_from_matrix(m), fullgraph=True, backend=backend)
    q, res = f(m)
    conds = [n for g in graphs for n in g.graph.nodes if n.target is torch.ops.higher_order.cond]
    assert len(conds) == 1
    eps = np.finfo(float).eps
    assert (q - F.quat_from_matrix(m)[0]).abs().max() <= 2 * eps
    assert (res - F.quat_from_matrix(m)[1]).abs().max() <= 2 * eps
    m2 = m.clone()
    m2[3] *= 1.01
    q2 = f(m2)[0]
    want = F.quat_from_matrix(m2)[0]
    assert (q2 - want).abs().max() <= 64 * eps
    assert torch.equal(q2[[0, 1, 2, 4, 5]], q[[0, 1, 2, 4, 5]])  # the other branch leaves them alone
    for batch in (m, m2):
        x, y = batch.clone().requires_grad_(True), batch.clone().requires_grad_(True)
        w = torch.as_tensor(np.random.default_rng(9).standard_normal((6, 4)))
        torch.compile(lambda m: (F.quat_from_matrix(m)[0] * w).sum(), fullgraph=True, backend="eager")(x).backward()
        (F.quat_from_matrix(y)[0] * w).sum().backward()
        assert torch.isfinite(x.grad).all() and (x.grad - y.grad).abs().max() <= 16 * eps  # 0 and 0.75 seen


@needs_torch
def test_torch_func_vmap_and_grad():
    import torch
    from torch.func import grad, jacrev, vmap

    q = torch.as_tensor(_Q)
    m = vmap(lambda q: Rotation.from_quat(q).as_matrix())(q)
    assert torch.allclose(m, Rotation.from_quat(q).as_matrix(), atol=1e-15)
    g = vmap(grad(lambda q: Rotation.from_quat(q).as_rotvec().sum()))(q)
    ref = torch.stack([torch.autograd.functional.jacobian(lambda x: Rotation.from_quat(x).as_rotvec().sum(), x)
                       for x in q])  # fmt: skip
    assert torch.allclose(g, ref, atol=1e-14)
    j = vmap(jacrev(lambda v: Rotation.from_rotvec(v).as_quat()))(torch.zeros(3, 3, dtype=torch.float64))
    assert torch.allclose(j[:, 1:], 0.5 * torch.eye(3, dtype=torch.float64).expand(3, 3, 3))
    # invalid items under vmap: NaN (no data-dependent branch), the others untouched
    bad = q.clone()
    bad[1] = 0.0
    out = vmap(lambda q: Rotation.from_quat(q).as_quat())(bad)
    assert torch.isnan(out[1]).all() and torch.isfinite(out[[0, 2, 3, 4, 5]]).all()
