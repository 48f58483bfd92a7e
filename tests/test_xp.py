"""The array-API path: torch, JAX and array_api_strict arrays through the same facades
and functional functions as numpy, with the same results (to a few eps: the numpy path's
compensated arithmetic is not repeated), the same library, dtype and device back, no
host copy, and the same errors for bad eager input."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import numpy as np
import pytest

from orientation import Rotation
from orientation import functional as F

from . import edge_cases, oracle
from .backends import get, no_host, params
from .conftest import EPS64

BUDGET = 8.0
"""Rotation error allowed against the numpy path, in eps (its own budget is 4)."""

BACKENDS = params()


@pytest.fixture(params=BACKENDS)
def be(request):
    return get(request.param)


def _angle_eps(q_a: np.ndarray, q_b: np.ndarray) -> float:
    """Largest rotation angle between quaternion arrays, in eps: ``2 atan2(|vec(a* b)|,
    |a.b|)`` in float64 (sign-free, accurate at small angles)."""
    aw, ax, ay, az = np.moveaxis(q_a, -1, 0)
    bw, bx, by, bz = np.moveaxis(q_b, -1, 0)
    x = aw * bx - ax * bw - ay * bz + az * by
    y = aw * by + ax * bz - ay * bw - az * bx
    z = aw * bz - ax * by + ay * bx - az * bw
    d = np.abs(np.sum(q_a * q_b, axis=-1))
    return float(np.max(2 * np.arctan2(np.sqrt(x * x + y * y + z * z), d))) / EPS64


def _bank() -> np.ndarray:
    return edge_cases.quaternions()


def _check(be, out, ref):
    """``out`` as numpy, after checking that it is of the backend's library and has the
    numpy result's dtype and shape."""
    assert be.is_native(out), type(out)
    got = be.get(out)
    assert got.dtype == ref.dtype and got.shape == ref.shape
    return got


EXPORTS = ["as_quat", "as_matrix", "as_rotvec", "as_mrp", "magnitude"]


@pytest.mark.parametrize("method", EXPORTS)
def test_exports_match_numpy(be, method):
    q = _bank()
    ref = getattr(Rotation.from_quat(q), method)()
    got = _check(be, getattr(Rotation.from_quat(be.put(q)), method)(), ref)
    # each export to within BUDGET eps of the numpy path, measured as a rotation
    back = {"as_quat": lambda a: a, "as_matrix": lambda a: Rotation.from_matrix(a).as_quat(),
            "as_rotvec": lambda a: Rotation.from_rotvec(a).as_quat(), "as_mrp": lambda a: Rotation.from_mrp(a).as_quat()}
    if method == "magnitude":
        assert np.max(np.abs(got - ref)) <= BUDGET * EPS64 * np.pi
    else:
        assert _angle_eps(back[method](got), back[method](ref)) <= BUDGET


@pytest.mark.parametrize("build", ["from_quat", "from_matrix", "from_rotvec", "from_mrp", "from_axis_angle", "from_euler"])
def test_constructors_match_numpy(be, build):
    q = _bank()
    r = Rotation.from_quat(q)
    args = {
        "from_quat": (q,), "from_matrix": (r.as_matrix(),), "from_rotvec": (r.as_rotvec(),),
        "from_mrp": (r.as_mrp(),), "from_axis_angle": r.as_axis_angle(),
        "from_euler": ("ZYX", r.as_euler("ZYX", gimbal="ignore")),
    }[build]  # fmt: skip
    ref = getattr(Rotation, build)(*args).as_quat()
    put = [a if isinstance(a, str) else be.put(a) for a in args]
    got = _check(be, getattr(Rotation, build)(*put).as_quat(), ref)
    assert _angle_eps(got, ref) <= BUDGET


def test_from_matrix_projects_like_numpy(be):
    """Non-orthonormal matrices (noise, scaled) go to the same nearest rotations."""
    m = Rotation.from_quat(_bank()).as_matrix()
    g = np.random.default_rng(1)
    m = np.concatenate([m + 1e-3 * g.standard_normal(m.shape), 3.0 * m, m + 1e-9 * g.standard_normal(m.shape)])
    ref = Rotation.from_matrix(m).as_quat()
    got = _check(be, Rotation.from_matrix(be.put(m)).as_quat(), ref)
    assert _angle_eps(got, ref) <= BUDGET


def test_group_operations_match_numpy(be):
    q = _bank()
    p = q[np.random.default_rng(2).permutation(len(q))]
    a, b = Rotation.from_quat(q), Rotation.from_quat(p)
    ta, tb = Rotation.from_quat(be.put(q)), Rotation.from_quat(be.put(p))
    assert _angle_eps(_check(be, (ta * tb).as_quat(), (a * b).as_quat()), (a * b).as_quat()) <= BUDGET
    assert _angle_eps(_check(be, ta.inv().as_quat(), a.inv().as_quat()), a.inv().as_quat()) <= BUDGET
    v = np.random.default_rng(3).standard_normal((len(q), 3))
    ref = a.apply(v)
    got = _check(be, ta.apply(be.put(v)), ref)
    assert np.max(np.abs(got - ref)) <= BUDGET * EPS64 * np.max(np.abs(v))
    ref = a.apply(v, inverse=True)
    got = _check(be, ta.apply(be.put(v), inverse=True), ref)
    assert np.max(np.abs(got - ref)) <= BUDGET * EPS64 * np.max(np.abs(v))
    for t in (0.0, 0.25, 1.0):
        ref = a.power(t).as_quat()
        assert _angle_eps(_check(be, ta.power(t).as_quat(), ref), ref) <= BUDGET
    ref = F.quat_slerp(q, p, np.full(len(q), 0.3))
    got = _check(be, F.quat_slerp(be.put(q), be.put(p), be.put(np.full(len(q), 0.3))), ref)
    assert _angle_eps(got, ref) <= BUDGET
    ref = a.angle_to(b)
    assert np.max(np.abs(_check(be, ta.angle_to(tb), ref) - ref)) <= BUDGET * EPS64 * np.pi


def test_euler_all_sequences(be):
    q = edge_cases.quaternions()[-50:]
    for seq in ("XYZ", "ZYX", "zxz", "yxy", "XZX", "yzx"):
        ref = Rotation.from_quat(q).as_euler(seq)
        got = _check(be, Rotation.from_quat(be.put(q)).as_euler(seq), ref)
        assert np.max(np.abs(got - ref)) <= 4 * BUDGET * EPS64 * np.pi, seq


def test_float32_stays_float32(be):
    q = _bank().astype(np.float32)
    r = Rotation.from_quat(be.put(q))
    for out in (r.as_quat(), r.as_matrix(), r.as_rotvec(), r.magnitude(), (r * r).as_quat(), r.apply(be.put(q[:, 1:]))):
        assert be.is_native(out) and str(out.dtype).endswith("float32")
    assert _angle_eps(be.get(r.as_quat()).astype(np.float64), Rotation.from_quat(q).as_quat().astype(np.float64)) <= \
        BUDGET * 2**29  # float32 eps in float64 eps


def test_integers_become_float64(be):
    r = Rotation.from_quat(be.put(np.array([1, 0, 0, 0])))
    assert str(r.as_quat().dtype).endswith("float64")


def test_batch_behaviour(be):
    q = _bank()[:12].reshape(3, 4, 4)
    r = Rotation.from_quat(be.put(q))
    assert r.shape == (3, 4) and r.size == 12 and len(r) == 3
    assert be.is_native(r[1].as_quat()) and r[1].shape == (4,) and r[1, 2].shape == ()
    assert r.reshape(12).shape == (12,)
    assert Rotation.concatenate([r, r]).shape == (6, 4)
    assert bool(np.all(be.get(r == r)))
    assert "Rotation(shape=(3, 4)" in repr(r)


@pytest.mark.parametrize("name", ["torch"])
def test_devices_kept(name):
    """A tensor on another device comes back on it (the meta device: no values at all)."""
    pytest.importorskip("torch", reason="torch not installed")
    import torch

    q = torch.randn(5, 4, dtype=torch.float64).to("meta")
    out = F.matrix_from_quat(q)
    assert out.device.type == "meta" and out.shape == (5, 3, 3)
    assert F.rotvec_from_quat(q).device.type == "meta"


def test_no_host_copy():
    """Arrays that refuse conversion to numpy go through every operation: nothing is
    copied to the host (only single booleans are read, to decide whether to raise)."""
    pytest.importorskip("torch", reason="torch not installed")
    q = no_host(_bank())
    r = Rotation.from_quat(q)
    outs = [r.as_quat(), r.as_matrix(), r.as_rotvec(), r.as_mrp(), r.magnitude(), r.as_euler("ZYX", gimbal="ignore"),
            (r * r).as_quat(), r.apply(q[..., 1:]), r.power(0.5).as_quat(), r.angle_to(r),
            Rotation.from_matrix(r.as_matrix() * 2.0).as_quat(), Rotation.from_rotvec(r.as_rotvec()).as_quat(),
            Rotation.from_euler("ZYX", r.as_euler("ZYX", gimbal="ignore")).as_quat(), r.as_axis_angle()[0]]
    assert [type(o).__name__ for o in outs] == ["NoHost"] * len(outs)


def test_strict_without_data_dependent_shapes():
    """array_api_strict with boolean indexing and data-dependent shapes switched off, as
    lazy libraries are: nothing needs them."""
    xs = pytest.importorskip("array_api_strict", reason="array_api_strict not installed")
    q = _bank()
    with xs.ArrayAPIStrictFlags(boolean_indexing=False, data_dependent_shapes=False):
        r = Rotation.from_quat(xs.asarray(q))
        m = Rotation.from_matrix(r.as_matrix() * 3.0)
        out = np.asarray((m * r).as_quat())
    assert _angle_eps(out, (Rotation.from_quat(q) * Rotation.from_quat(q)).as_quat()) <= BUDGET


BAD = [
    ("from_quat", np.array([[1.0, 0, 0, 0], [0, 0, 0, 0]])),
    ("from_quat", np.array([[1.0, 0, 0, 0], [np.nan, 0, 0, 1]])),
    ("from_matrix", np.stack([np.eye(3), -np.eye(3)])),
    ("from_matrix", np.stack([np.eye(3), np.zeros((3, 3))])),
    ("from_rotvec", np.array([[0.0, 0, 1], [np.inf, 0, 0]])),
]


@pytest.mark.parametrize("build,arg", BAD, ids=[f"{b}-{i}" for i, (b, _) in enumerate(BAD)])
def test_eager_errors_like_numpy(be, build, arg):
    with pytest.raises(ValueError) as ref:
        getattr(Rotation, build)(arg)
    with pytest.raises(ValueError) as got:
        getattr(Rotation, build)(be.put(arg))
    assert str(got.value) == str(ref.value)


def test_shape_errors_like_numpy(be):
    with pytest.raises(ValueError, match=r"expected quaternions of shape \(\.\.\., 4\), got \(3,\)"):
        Rotation.from_quat(be.put(np.zeros(3)))


def _passes_in_a_fresh_process(code: str) -> None:
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_core_import_loads_no_tensor_library():
    code = (
        "import sys, numpy as np, orientation; from orientation import Rotation;"
        "r = Rotation.from_quat(np.array([1.0, 2, 3, 4])); (r * r).as_matrix(); r.as_rotvec();"
        "bad = [m for m in ('torch', 'jax', 'jaxlib', 'array_api_compat', 'array_api_strict') "
        "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)"
    )
    _passes_in_a_fresh_process(code)


def test_the_first_tensor_loads_the_array_api_formulas():
    """``import orientation`` does not load orientation.xp (numpy programs and the command
    never need it); the first tensor to reach the functional layer does, in a fresh process."""
    pytest.importorskip("torch", reason="torch not installed")
    code = (
        "import sys, torch\n"
        "from orientation import functional as F\n"
        "assert 'orientation.xp' not in sys.modules\n"
        "m = F.matrix_from_quat(torch.tensor([[1.0, 0, 0, 0]], dtype=torch.float64))\n"
        "assert isinstance(m, torch.Tensor) and 'orientation.xp' in sys.modules\n"
    )
    _passes_in_a_fresh_process(code)


def test_numpy_path_unchanged():
    """numpy input never reaches the array-API path: the functional layer's results are
    the kernels' bits (the bank through the oracle is tests/test_accuracy.py)."""
    q = F.quat_normalize(_bank())
    assert type(F.matrix_from_quat(q)) is np.ndarray
    assert F.matrix_from_quat(q[3]).tobytes() == F.matrix_from_quat(q)[3].tobytes()


def test_slerp_interpolator(be):
    """``Slerp`` through keys held in another library: the same curve as numpy's, in that
    library, with key times as numpy or as that library's arrays."""
    from orientation import Slerp, slerp

    r = Rotation.random(6, rng=5)
    times = np.array([0.0, 0.5, 2.0, 2.5, 4.0, 7.0])
    queries = np.linspace(0.0, 7.0, 23)
    ref = Slerp(times, r)(queries).as_quat()
    keys = Rotation.from_quat(be.put(r.as_quat()))
    for t in (times, be.put(times)):
        got = _check(be, Slerp(t, keys)(be.put(queries)).as_quat(), ref)
        assert _angle_eps(got, ref) <= BUDGET
    a, b = r[0], r[3]
    ref = slerp(a, b, np.array(0.3)).as_quat()
    ta, tb = Rotation.from_quat(be.put(a.as_quat())), Rotation.from_quat(be.put(b.as_quat()))
    assert _angle_eps(_check(be, slerp(ta, tb, be.put(np.array(0.3))).as_quat(), ref), ref) <= BUDGET
    with pytest.raises(ValueError, match="within the key times"):
        Slerp(times, keys)(be.put(np.array([8.0])))


def test_quaternion_facade(be):
    from orientation import Quaternion

    c = np.random.default_rng(9).standard_normal((5, 4))
    q, tq = Quaternion.from_array(c), Quaternion.from_array(be.put(c))
    for ours, ref in [(tq * tq.conjugate() + 1.0, q * q.conjugate() + 1.0), (tq.inverse() * tq, q.inverse() * q),
                      (tq.exp(), q.exp()), (tq.log(), q.log()), (tq * 2.0, q * 2.0)]:  # fmt: skip
        got = _check(be, ours.components, ref.components)
        assert np.allclose(got, ref.components, rtol=8 * EPS64, atol=8 * EPS64)
    norm = _check(be, tq.norm(), q.norm())
    assert np.max(np.abs(norm - q.norm())) <= 2 * EPS64 * np.max(q.norm()) and tq[1].shape == ()
    with pytest.raises(ValueError, match="cannot invert a quaternion that is zero"):
        Quaternion.from_array(be.put(np.zeros((2, 4)))).inverse()


def test_compose_guard_is_the_kernels_test(be):
    """Eager compose skips its renormalisation only where no squared norm is more than
    8 eps from 1: the least-and-greatest test agrees with ``|n2 - 1| > tol`` at the
    boundary, with NaN, and for an empty batch; a product just off the sphere is put back
    on it, one at the boundary is left as it is."""
    from orientation._backend import namespace
    from orientation.xp.quaternion import _off_sphere

    for dtype in (np.float64, np.float32):
        e = float(np.finfo(dtype).eps)
        tol = 8.0 * e
        cases = [[1.0], [1.0 + tol, 1.0 - tol], [1.0 + tol + 2 * e], [1.0 - tol - e], [1.0, np.nan], [0.0], [4.0], []]
        for n2 in cases:
            a = np.asarray(n2, dtype=dtype).reshape(-1, 1)
            want = bool(np.any(np.abs(a - dtype(1.0)) > dtype(tol))) or bool(np.isnan(a).any())
            x = be.put(a)
            assert _off_sphere(namespace(x), x, tol) == want, (dtype, n2)
    s = np.sqrt(1.0 + 16 * np.finfo(float).eps)
    p = np.array([[s, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    got = be.get(F.quat_compose(be.put(p), be.put(np.array([[1.0, 0, 0, 0]] * 2))))
    assert got[0, 0] == 1.0 and np.array_equal(got[1], p[1])
    assert be.get(F.quat_compose(be.put(np.zeros((0, 4))), be.put(np.zeros((0, 4))))).shape == (0, 4)


def test_compose_of_tensors_that_require_gradients_warns_of_nothing():
    """The guard's two numbers are read from the squared norms without their gradient:
    torch warns at a scalar read from a tensor that requires one."""
    torch = pytest.importorskip("torch", reason="torch not installed")
    import warnings

    q = torch.nn.functional.normalize(torch.randn(5, 4, dtype=torch.float64), dim=-1).requires_grad_(True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        F.quat_compose(q, q.flip(0)).sum().backward()
    assert torch.isfinite(q.grad).all()


def test_one_reduction_checks_rows_and_an_overflowing_sum_is_not_an_error(be):
    """Eager checks read one sum (:func:`orientation._backend.check_rows`): valid rows
    whose sum overflows pass, and a bad row is still named at its index, whichever row
    it is, for rotation vectors, vectors to rotate and 6D vectors."""
    huge = np.full((40, 3), 1e306)  # each row finite, their sum is not
    q = np.tile([1.0, 0.0, 0.0, 0.0], (40, 1))
    assert np.array_equal(be.get(F.quat_rotate(be.put(q), be.put(huge))), huge)
    six = np.tile([1e153, 0.0, 0.0, 0.0, 1e153, 0.0], (40, 1))  # |a|^2 = 1e306 per row
    m = be.get(F.matrix_from_6d(be.put(six), "columns"))
    assert np.array_equal(m, np.tile(np.eye(3), (40, 1, 1)))
    for row in (0, 17, 39):
        for bad in (np.nan, np.inf, -np.inf):
            v = np.zeros((40, 3))
            v[row, 1] = bad
            with pytest.raises(ValueError, match=rf"at index {row}\b"):
                F.quat_rotate(be.put(q), be.put(v))
            with pytest.raises(ValueError, match=rf"rotation vector at index {row} is not finite"):
                F.quat_from_rotvec(be.put(v))
        s = np.tile([1.0, 0.0, 0.0, 0.0, 1.0, 0.0], (40, 1))
        for bad in ([0.0, 0.0, 0.0, 0.0, 1.0, 0.0], [1.0, 2.0, 3.0, 2.0, 4.0, 6.0], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    [1e200, 0.0, 0.0, 0.0, 1.0, 0.0], [1e-200, 0.0, 0.0, 0.0, 1.0, 0.0], [1.0, 0.0, np.nan, 0.0, 1.0, 0.0]):
            s2 = s.copy()
            s2[row] = bad
            what = "is not finite" if np.isnan(bad).any() else "has zero or parallel vectors"
            with pytest.raises(ValueError, match=rf"6D vector at index {row} {what}"):
                F.matrix_from_6d(be.put(s2), "columns")


def test_sum_last_adds_short_axes_to_the_bits_of_the_reduction():
    """torch's short last axes are added slice by slice, to the bits of ``torch.sum``
    (entries of mixed magnitudes, so that another order of the additions would show),
    on both sides of the size at which the slices take over."""
    torch = pytest.importorskip("torch", reason="torch not installed")
    from orientation._backend import sum_last

    g = torch.Generator().manual_seed(5)
    for dtype in (torch.float32, torch.float64):
        for shape in ((1000, 3), (1000, 4), (70000, 4), (100000, 3), (70000, 3), (3, 50, 4), (3,), (2, 5)):
            a = torch.randn(shape, dtype=dtype, generator=g) * torch.exp(3.0 * torch.randn(shape, dtype=dtype, generator=g))
            for keep in (False, True):
                got, want = sum_last(torch, a, keepdims=keep), torch.sum(a, dim=-1, keepdim=keep)
                assert got.shape == want.shape and torch.equal(got, want), (dtype, shape, keep)


def test_rotation_vectors_skip_the_series_only_when_no_row_needs_them(be):
    """Eager ``quat_from_rotvec`` computes the small-angle series only for a batch that
    has a small vector: the other rows get the same bits either way, and the small one
    the series (against mpmath)."""
    rng = np.random.default_rng(3)
    v = rng.normal(size=(200, 3)) * 2.0
    tiny = np.array([[3e-5, -1e-5, 2e-5]])
    without = be.get(F.quat_from_rotvec(be.put(v)))
    both = be.get(F.quat_from_rotvec(be.put(np.concatenate([v, tiny]))))
    assert np.array_equal(both[:-1], without)
    want = oracle.to_float(oracle.rotvec_to_quat(tiny[0]))
    assert np.abs(both[-1] - want).max() <= 2 * EPS64


def test_a_matrix_whose_residual_overflows_is_projected_and_big_batches_name_nan_rows(be):
    """Eager: a finite matrix with huge entries has a NaN residual (inf - inf); it counts
    as infinite, so that matrix is projected and the residuals are numpy's, and the
    batch's other matrices are still projected. A NaN among 4096 rotation vectors or more
    is still named (JAX's max and min on the CPU ignore it there, the sum does not)."""
    a = 1e200
    m = np.array([[[a, a, 0.0], [-a, a, 0.0], [0.0, 0.0, 1.0]], [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]])
    q, res = F.quat_from_matrix(be.put(m))
    want_q, want_res = F.quat_from_matrix(m)
    assert np.abs(be.get(q) - want_q).max() <= 8 * EPS64
    assert np.array_equal(be.get(res), want_res) and np.isinf(want_res[0])
    with pytest.raises(ValueError, match="not orthonormal"):
        Rotation.from_matrix(be.put(m[:1]), non_orthonormal="raise")
    v = np.full((5000, 3), 0.3)
    v[4321, 1] = np.nan
    with pytest.raises(ValueError, match="rotation vector at index 4321 is not finite"):
        F.quat_from_rotvec(be.put(v))


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_scaled_rotations_whose_determinant_over_or_underflows_are_rotations(be, dtype):
    """A rotation times 1e200 (its determinant is inf - inf) or 1e-120 (it underflows to
    0) is the rotation, as on the numpy path, which takes the determinant's sign from
    the entries divided by the largest; scaled reflections and singular matrices are
    still named as such, eagerly and, under tracing, NaN."""
    r = F.matrix_from_quat(F.quat_from_rotvec(np.array([0.3, -1.2, 0.7])))
    big, small = (1e200, 1e-120) if dtype == "float64" else (1e30, 1e-30)
    m = np.stack([big * r, small * r, r]).astype(dtype)
    want = F.quat_from_matrix(m)[0]
    assert np.abs(want - F.quat_from_matrix(r)[0]).max() <= 4 * np.finfo(dtype).eps  # numpy: the rotation
    got = be.get(F.quat_from_matrix(be.put(m))[0])
    assert got.dtype == dtype and np.abs(got - want).max() <= 8 * np.finfo(dtype).eps
    flip = np.diag([1.0, 1.0, -1.0])
    plane = np.diag([1.0, 1.0, 0.0])
    for bad, what in ((big * r @ flip, "is a reflection"), (small * r @ flip, "is a reflection"),
                      (big * r @ plane, "is singular")):  # fmt: skip
        x = np.stack([r, bad]).astype(dtype)
        with pytest.raises(ValueError, match=f"matrix at index 1 {what}"):
            F.quat_from_matrix(x)
        with pytest.raises(ValueError, match=f"matrix at index 1 {what}"):
            F.quat_from_matrix(be.put(x))
    if be.name == "jax":
        import jax

        traced = jax.jit(lambda a: F.quat_from_matrix(a)[0])
    elif be.name == "torch":
        import torch

        traced = torch.func.vmap(lambda a: F.quat_from_matrix(a)[0])
    else:
        return
    assert np.abs(be.get(traced(be.put(m))) - want).max() <= 8 * np.finfo(dtype).eps
    out = be.get(traced(be.put(np.stack([r, big * r @ flip, small * r @ flip, big * r @ plane]).astype(dtype))))
    assert np.all(np.isfinite(out[0])) and np.all(np.isnan(out[1:]))


def test_traced_rejected_matrices_get_gradient_zero_and_vectors_that_require_one_warn_of_nothing():
    """Under tracing a rejected matrix's quaternion is NaN on the output, so a loss that
    leaves it out gives it gradient 0 (not NaN, which would reach every parameter); and
    the eager series test reads its number without the gradient (no torch warning)."""
    torch = pytest.importorskip("torch", reason="torch not installed")
    import warnings

    if importlib.util.find_spec("jax") is not None:
        import jax
        import jax.numpy as jnp

        get("jax")  # 64-bit floats
        m = jnp.stack([jnp.eye(3), -jnp.eye(3)])  # a rotation and a reflection

        def loss(s):
            return jnp.nansum(F.quat_from_matrix(m * s)[0])

        assert float(jax.grad(loss)(1.0)) == 0.0 and float(jax.jit(jax.grad(loss))(1.0)) == 0.0
    mt = torch.stack([torch.eye(3, dtype=torch.float64), -torch.eye(3, dtype=torch.float64)])
    g = torch.func.grad(lambda s: torch.nansum(F.quat_from_matrix(mt * s)[0]))(torch.tensor(1.0, dtype=torch.float64))
    assert float(g) == 0.0
    v = torch.randn(10, 3, dtype=torch.float64, requires_grad=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Rotation.from_rotvec(v).as_quat().sum().backward()
    assert torch.isfinite(v.grad).all()


def test_numpy_operands_join_the_other_library(be):
    """Rotations, poses and quaternions of another library combined with numpy ones
    (``Rotation.identity()``, numpy points or translations; composed, applied,
    concatenated) answer in that library, and
    float32 with float64 in float64 (numpy's rule), with the numpy path's values."""
    from orientation import Quaternion, RigidTransform

    q = np.array([[0.6, 0.8, 0.0, 0.0], [0.5, 0.5, 0.5, 0.5]])
    pts = np.random.default_rng(3).standard_normal((2, 3))
    r, rn = Rotation.from_quat(be.put(q)), Rotation.from_quat(q)
    r32 = Rotation.from_quat(be.put(q.astype(np.float32)))
    pose = RigidTransform.from_components(be.put(pts), r)
    pose_n = RigidTransform.from_components(pts, rn)
    cases = [
        (r.apply(pts), rn.apply(pts)),
        ((Rotation.identity() * r).as_quat(), rn.as_quat()),
        ((r * Rotation.identity()).as_quat(), rn.as_quat()),
        ((rn * r).as_quat(), (rn * rn).as_quat()),
        ((r32 * r).as_quat(), (Rotation.from_quat(q.astype(np.float32)) * rn).as_quat()),
        (r32.apply(be.put(pts)), Rotation.from_quat(q.astype(np.float32)).apply(pts)),
        ((RigidTransform.identity() * pose).as_matrix(), pose_n.as_matrix()),
        (RigidTransform.from_components(pts, r).as_matrix(), pose_n.as_matrix()),
        (pose.apply(pts), pose_n.apply(pts)),
        (Rotation.concatenate([r32, rn]).as_quat(),
         Rotation.concatenate([Rotation.from_quat(q.astype(np.float32)), rn]).as_quat()),
        ((Quaternion.from_array(be.put(q)) * Quaternion.from_array(q)).components,
         (Quaternion.from_array(q) * Quaternion.from_array(q)).components),
    ]
    # integers count as float64, as on the numpy path (not as the integer dtype of the tensor)
    q32 = q[0].astype(np.float32)
    cases.append((F.quat_dot(be.put(np.array([1, 0, 0, 0])), q32), F.quat_dot(np.array([1.0, 0.0, 0.0, 0.0]), q32)))
    cases.append((F.quat_rotate(q32, be.put(np.array([1, 2, 3]))), F.quat_rotate(q32, np.array([1.0, 2.0, 3.0]))))
    for i, (got, want) in enumerate(cases):
        assert be.is_native(got), (i, type(got))
        got = be.get(got)
        assert got.dtype == want.dtype == np.float64, (i, got.dtype, want.dtype)
        assert np.abs(got - want).max() <= 8 * EPS64, i


def test_arrays_of_the_wrong_width_are_refused(be):
    """The functional layer checks the last axis of tensor input, as numpy's does: JAX
    would clamp an index out of range and return a wrong result without an error."""
    q4, v3 = be.put(np.ones((2, 4))), be.put(np.ones((2, 3)))
    calls = [
        (lambda: F.matrix_from_quat(v3), r"shape \(\.\.\., 4\), got \(2, 3\)"),
        (lambda: F.rotvec_from_quat(v3), r"shape \(\.\.\., 4\)"),
        (lambda: F.quat_from_rotvec(q4), r"shape \(\.\.\., 3\), got \(2, 4\)"),
        (lambda: F.quat_compose(v3, v3), r"shape \(\.\.\., 4\)"),
        (lambda: F.quat_compose(q4, v3), r"shape \(\.\.\., 4\)"),
        (lambda: F.quat_rotate(q4, q4), r"shape \(\.\.\., 3\)"),
        (lambda: F.quat_slerp(v3, v3, 0.5), r"shape \(\.\.\., 4\)"),
        (lambda: F.quat_from_matrix(be.put(np.ones((2, 3, 4)))), r"matrices of shape \(\.\.\., 3, 3\)"),
    ]
    for call, message in calls:
        with pytest.raises(ValueError, match=message):
            call()
    for f, a in ((F.matrix_from_quat, np.ones((2, 3))), (F.quat_from_rotvec, np.ones((2, 4)))):  # as numpy
        with pytest.raises(ValueError):
            f(a)
