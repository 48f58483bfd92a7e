"""The 6D representation (layout explicit: columns or rows) and the 9D special-Procrustes
map, on numpy and on torch/JAX: values against their definitions and against roma's
implementations, and gradients that stay finite (and right) at repeated singular values."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from orientation import Rotation
from orientation import functional as F

from .backends import available
from .backends import get as backend
from .conftest import EPS64

_R = Rotation.random(50, rng=3).as_matrix()
needs_torch = pytest.mark.skipif(not available("torch"), reason="torch (and array_api_compat) not installed: pip install -e '.[torch]'")
needs_jax = pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed: pip install -e '.[jax]'")


def test_layouts_are_the_two_vectors_they_name():
    r = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90 degrees about z: columns e_y, -e_x, e_z
    assert np.allclose(F.sixd_from_matrix(r, "columns"), [0, 1, 0, -1, 0, 0], atol=1e-16)
    assert np.allclose(F.sixd_from_matrix(r, "rows"), [0, -1, 0, 1, 0, 0], atol=1e-16)
    assert np.array_equal(F.sixd_from_matrix(_R, "columns"), F.sixd_from_matrix(np.swapaxes(_R, -1, -2), "rows"))
    assert np.array_equal(F.sixd_from_matrix(_R, "rows"), _R[:, :2, :].reshape(-1, 6))  # pytorch3d's flattening
    assert np.array_equal(F.sixd_from_matrix(_R, "columns"), np.swapaxes(_R[:, :, :2], -1, -2).reshape(-1, 6))


@pytest.mark.parametrize("layout", ["columns", "rows"])
def test_round_trip_and_gram_schmidt(layout):
    x = F.sixd_from_matrix(_R, layout)
    assert np.max(np.abs(F.matrix_from_6d(x, layout) - _R)) <= 4 * EPS64
    noisy = 3.0 * x + 0.1 * np.random.default_rng(1).standard_normal(x.shape)
    m = F.matrix_from_6d(noisy, layout)
    assert np.max(np.abs(np.swapaxes(m, -1, -2) @ m - np.eye(3))) <= 8 * EPS64
    assert np.all(np.linalg.det(m) > 0)
    first = noisy[:, :3] / np.linalg.norm(noisy[:, :3], axis=-1, keepdims=True)
    got = m[:, :, 0] if layout == "columns" else m[:, 0, :]
    assert np.allclose(got, first, atol=4 * EPS64)  # the first vector is only normalised
    r = Rotation.from_6d(noisy, layout)
    assert np.allclose(r.as_matrix(), m, atol=8 * EPS64) and np.allclose(r.as_6d(layout), F.sixd_from_matrix(m, layout))


def test_layout_is_required_and_checked():
    with pytest.raises(TypeError):
        F.matrix_from_6d(np.zeros(6))
    with pytest.raises(ValueError, match="expected layout 'columns'.*or 'rows'.*got 'cols'"):
        F.matrix_from_6d(np.ones(6), "cols")
    with pytest.raises(ValueError, match=r"6D vector at index 1 has zero or parallel vectors: got \[1.0, 0.0, 0.0, 2.0"):
        F.matrix_from_6d(np.array([[1.0, 0, 0, 0, 1, 0], [1, 0, 0, 2, 0, 0]]), "columns")
    with pytest.raises(ValueError, match=r"expected 6D vectors of shape \(\.\.\., 6\), got \(5,\)"):
        F.matrix_from_6d(np.ones(5), "rows")


@pytest.mark.parametrize("layout", ["columns", "rows"])
def test_traced_bad_6d_vectors_give_nan_there(layout):
    """Under jax.jit and torch.compile a zero or parallel pair cannot raise: NaN in its
    matrix, the other matrices as eager."""
    x = np.array([[1.0, 0.0, 0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 2.0, 0.0, 0.0], [0.0] * 6, [0.3, 1.0, -0.2, 2.0, 0.1, 0.5]])
    good = F.matrix_from_6d(x[[0, 3]], layout)
    outs = []
    if importlib.util.find_spec("jax") is not None:
        import jax

        from .backends import get

        get("jax")  # 64-bit floats
        outs.append(np.asarray(jax.jit(lambda v: F.matrix_from_6d(v, layout))(jax.numpy.asarray(x))))
    if importlib.util.find_spec("torch") is not None:
        import torch

        F.matrix_from_6d(torch.as_tensor(x[[0]]), layout)  # torch set up eagerly first
        compiled = torch.compile(lambda v: F.matrix_from_6d(v, layout), fullgraph=True, backend="eager")
        outs.append(compiled(torch.as_tensor(x)).numpy())
    if not outs:
        pytest.skip("neither jax nor torch is installed")
    for out in outs:
        assert np.isnan(out[[1, 2]]).all()
        np.testing.assert_allclose(out[[0, 3]], good, rtol=0, atol=4 * np.finfo(float).eps)


def test_procrustes_numpy():
    g = np.random.default_rng(2)
    m = g.standard_normal((200, 3, 3))
    r = F.special_procrustes(m)
    assert np.max(np.abs(np.swapaxes(r, -1, -2) @ r - np.eye(3))) <= 16 * EPS64
    assert np.all(np.linalg.det(r) > 0)
    pos = np.linalg.det(m) > 0  # there the nearest rotation is the polar factor (the library's own iteration)
    assert np.allclose(r[pos], Rotation.from_matrix(m[pos]).as_matrix(), atol=64 * EPS64)
    # nearer to m than any rotation a little way off it (the reflections included)
    for k in range(20):
        near = r[k] @ Rotation.from_rotvec(1e-3 * g.standard_normal((50, 3))).as_matrix()
        assert np.all(np.linalg.norm(m[k] - near, axis=(-2, -1)) > np.linalg.norm(m[k] - r[k]))
    assert np.allclose(F.special_procrustes(2.0 * np.eye(3)), np.eye(3))
    assert np.allclose(Rotation.from_procrustes(m[:5]).as_matrix(), r[:5], atol=8 * EPS64)


@needs_torch
def test_against_roma():
    roma = pytest.importorskip("roma", reason="roma is not installed (.ci/run installs it beside the CPU torch)")
    import torch

    x = torch.randn(64, 6, dtype=torch.float64)
    cols = x.reshape(64, 2, 3).transpose(-1, -2)  # roma takes the (3, 2) matrix of the two columns
    assert torch.allclose(F.matrix_from_6d(x, "columns"), roma.special_gramschmidt(cols), atol=1e-14)
    m = torch.randn(64, 3, 3, dtype=torch.float64)
    assert torch.allclose(F.special_procrustes(m), roma.special_procrustes(m), atol=1e-13)
    a = m.clone().requires_grad_(True)
    b = m.clone().requires_grad_(True)
    w = torch.randn(64, 3, 3, dtype=torch.float64)
    (F.special_procrustes(a) * w).sum().backward()
    (roma.special_procrustes(b) * w).sum().backward()
    assert torch.allclose(a.grad, b.grad, atol=1e-10)


PROCRUSTES_POINTS = {
    "identity": np.eye(3),
    "2 I (all singular values equal)": 2.0 * np.eye(3),
    "diag(1, 1, 3)": np.diag([1.0, 1.0, 3.0]),
    "a rotation": _R[0],
    "generic": np.random.default_rng(4).standard_normal((3, 3)),
    "det < 0, distinct": np.diag([3.0, 2.0, -1.0]) @ _R[1],
}


@needs_torch
@pytest.mark.parametrize("point", PROCRUSTES_POINTS)
def test_procrustes_gradients_torch(point):
    """Finite and equal to finite differences, at repeated singular values too, where a
    generic SVD's backward is not finite."""
    import torch

    m = torch.tensor(PROCRUSTES_POINTS[point], requires_grad=True)
    assert torch.autograd.gradcheck(F.special_procrustes, (m,), eps=1e-7, atol=1e-6)
    assert torch.autograd.forward_ad is not None
    x = torch.tensor(F.sixd_from_matrix(PROCRUSTES_POINTS["a rotation"], "rows"), requires_grad=True)
    assert torch.autograd.gradcheck(lambda x: F.matrix_from_6d(x, "rows"), (x,), eps=1e-7, atol=1e-6)


@needs_torch
def test_procrustes_under_torch_func():
    import torch
    from torch.func import jacfwd, jacrev, vmap

    m = torch.stack([torch.tensor(p) for p in PROCRUSTES_POINTS.values()])
    out = vmap(F.special_procrustes)(m)
    assert torch.allclose(out, F.special_procrustes(m))
    jr = vmap(jacrev(F.special_procrustes))(m)
    jf = vmap(jacfwd(F.special_procrustes))(m)
    assert torch.isfinite(jr).all() and torch.allclose(jr, jf, atol=1e-12)


@needs_jax
def test_procrustes_gradients_jax():
    import jax

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp

    fwd, rev = jax.jit(jax.jacfwd(F.special_procrustes)), jax.jit(jax.jacrev(F.special_procrustes))
    for name, p in PROCRUSTES_POINTS.items():
        jf, jr = np.asarray(fwd(jnp.asarray(p))), np.asarray(rev(jnp.asarray(p)))
        assert np.isfinite(jf).all() and np.allclose(jf, jr, atol=1e-12), name
        h = 1e-6
        fd = np.stack([(F.special_procrustes(p + h * e.reshape(3, 3)) - F.special_procrustes(p - h * e.reshape(3, 3)))
                       / (2 * h) for e in np.eye(9)], axis=-1).reshape(3, 3, 3, 3)  # fmt: skip
        assert np.allclose(jf, fd, atol=1e-6), name


@pytest.mark.parametrize("name", ["numpy", "torch", "jax"])
def test_nearly_parallel_pairs_give_rotations_or_raise(name):
    """A second vector within rounding of the first's direction raises; one just beyond
    it gives a rotation (orthonormal to a few eps, det 1), not the columns of a single
    Gram-Schmidt pass, which are as far from orthogonal as the rounding error is from
    the perpendicular part (a2 = 7 a1 gave a dot product of 0.04 between two columns)."""
    if name != "numpy" and not available(name):
        pytest.skip(f"{name} not installed")
    rng = np.random.default_rng(11)
    a1 = rng.standard_normal((300, 3)) * np.exp(rng.uniform(-5, 5, (300, 1)))
    p = np.cross(a1, rng.standard_normal((300, 3)))
    p /= np.linalg.norm(p, axis=-1, keepdims=True)
    lam = rng.choice([-7.0, -1.0, 0.5, 3.0, 49.0], (300, 1))
    for dtype in (np.float64, np.float32):
        e = float(np.finfo(dtype).eps)
        put, get = (lambda a: a, np.asarray) if name == "numpy" else (backend(name).put, backend(name).get)
        for rel in (0.0, 0.5 * e, 4 * e, 32 * e, 1e3 * e, 1e-3, 1.0):
            a2 = lam * a1 + rel * np.abs(lam) * np.linalg.norm(a1, axis=-1, keepdims=True) * p
            x = np.concatenate([a1, a2], axis=-1).astype(dtype)
            if rel <= 4 * e:
                for row in (x[[0]], x[[1]], x[[2]]):
                    with pytest.raises(ValueError, match="has zero or parallel vectors"):
                        F.matrix_from_6d(put(row), "columns")
                continue
            m = np.asarray(get(F.matrix_from_6d(put(x), "columns")), dtype=np.float64)
            assert np.max(np.abs(np.swapaxes(m, -1, -2) @ m - np.eye(3))) <= 8 * e, (dtype, rel)
            assert np.max(np.abs(np.linalg.det(m) - 1.0)) <= 8 * e
    for bad in ([0.3, 1, 7, 2.1, 7, 49.0], [1.0, 2, 3, 2, 4, 6]):  # a2 = 7 a1, a2 = 2 a1
        with pytest.raises(ValueError, match="has zero or parallel vectors"):
            F.matrix_from_6d(np.array(bad), "columns")


def test_6d_limits_of_size_and_of_the_parallel_test():
    """Huge parallel parts do not overflow the parallel test (1e20 in float32, 1e155 in
    float64: angles of 1e-5 rad are accepted); vectors whose squared norms are
    subnormal are rejected (their normalisation is inexact: 5e-4 from orthonormal);
    a perpendicular part of exactly 16 eps of the parallel part is rejected, eager and
    traced alike; half precision is computed in float64, as elsewhere."""
    ok = [(np.float32, [1, 0, 0, 1e20, 1e15, 0]), (np.float64, [1, 0, 0, 1e155, 1e150, 0])]
    for dtype, x in ok:
        m = F.matrix_from_6d(np.array(x, dtype), "columns")
        assert np.abs(m.astype(float) @ m.T.astype(float) - np.eye(3)).max() <= 8 * np.finfo(dtype).eps
        assert abs(m[1, 1] - 1.0) <= 4 * np.finfo(dtype).eps
    for dtype, x in [(np.float32, [1e-21, 0, 0, 0, 1, 0]), (np.float64, [1, 0, 0, 1e-160, 1e-161, 0])]:
        with pytest.raises(ValueError, match="has zero or parallel vectors"):
            F.matrix_from_6d(np.array(x, dtype), "columns")
    # perpendicular parts of 16, 24 and 32 eps of the parallel part 1
    edge = np.array([[1.0, 0, 0, 1, 2.0**-48, 0], [1.0, 0, 0, 1, 1.5 * 2.0**-48, 0], [1.0, 0, 0, 1, 2.0**-47, 0]])
    with pytest.raises(ValueError, match="at index 0 has zero or parallel"):
        F.matrix_from_6d(edge, "columns")
    assert np.isfinite(F.matrix_from_6d(edge[1:], "columns")).all()
    if available("jax"):
        import jax

        backend("jax")
        out = np.asarray(jax.jit(lambda v: F.matrix_from_6d(v, "columns"))(jax.numpy.asarray(edge)))
        assert np.isnan(out[0]).all() and np.isfinite(out[1:]).all()
    h = F.matrix_from_6d(np.array([0.3, 1, 7, 2.1, 7, 49.5], np.float16), "columns")
    assert h.dtype == np.float64 and np.abs(h @ h.T - np.eye(3)).max() <= 8 * EPS64
