"""The mean of rotations and Wahba's problem on the array-API path: ``Rotation.mean``,
``Rotation.align_vectors``, ``RigidTransform.align_points`` and ``RigidTransform.mean``
(and their functional functions) on
torch, JAX and array_api_strict arrays give the numpy path's results (its Jacobi
eigen-solve, an oracle independent of ``eigh``) and scipy's, within a few eps over the
top eigenvalue gap; the same errors and warnings for eager input, NaN for invalid traced
input; gradients that are right (``torch.autograd.gradcheck``, JAX's against float64
central differences of the numpy path) and finite where the lower eigenvalues coincide,
at a single pair and with a primary pair; JAX ``jit`` and ``vmap``."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SciRotation

from orientation import OrientationWarning, RigidTransform, Rotation
from orientation import functional as F

from .backends import available, get, no_host, params
from .conftest import EPS32, EPS64
from .test_xp import _angle_eps as angle_eps

BUDGET = 16.0
"""Error allowed against the numpy path, in eps over the problem's relative top eigenvalue
gap (the eigenvector of either solver is determined to about ``eps / gap``)."""

FD = 64.0 * EPS64 ** (2.0 / 3.0)
"""Gradients against float64 central differences with step ``eps^(1/3)``: their error is
of order ``eps^(2/3)``, times the curvature."""


@pytest.fixture(params=params())
def be(request):
    return get(request.param)


def _angle_eps(qa: np.ndarray, qb: np.ndarray, eps: float = EPS64) -> float:
    """Largest angle between the rotations of quaternion arrays, in ``eps``, sign-free."""
    return angle_eps(np.asarray(qa, np.float64), np.asarray(qb, np.float64)) * EPS64 / eps


def _cluster(shape: tuple[int, ...], spread: float, seed: int) -> np.ndarray:
    center = Rotation.random(rng=seed)
    return center.sample(spread, shape, rng=seed + 1).as_quat()


def _native(be, x) -> np.ndarray:
    assert be.is_native(x), type(x)
    return be.get(x)


# -- the mean -----------------------------------------------------------------------------------

_G = np.random.default_rng(20261223)
MEANS = {
    "cluster": (_cluster((9,), 0.3, 1), None, {}),
    "weighted": (_cluster((9,), 0.3, 2), _G.uniform(0.1, 2.0, 9), {}),
    "wide": (_cluster((40,), 1.2, 3), None, {}),
    "w < 0 items": (_cluster((6,), 0.2, 4) * np.array([[1.0], [-1], [1], [-1], [-1], [1]]), None, {}),
    "one item": (_cluster((1,), 0.2, 5), None, {}),
    "axis 1 of (3, 5)": (_cluster((3, 5), 0.5, 6), _G.uniform(0.0, 1.0, (3, 5)), {"axis": 1}),
    "axes (0, 2) of (2, 3, 4)": (_cluster((2, 3, 4), 0.5, 7), _G.uniform(0.5, 1.0, (2, 1, 4)), {"axis": (0, 2)}),
    "sets of one": (_cluster((4, 1), 0.5, 8), None, {"axis": 1}),
    "weights 1e-200": (_cluster((5,), 0.4, 9), 1e-200 * _G.uniform(0.5, 1.5, 5), {}),
    "weights 1e200": (_cluster((5,), 0.4, 10), 1e200 * _G.uniform(0.5, 1.5, 5), {}),
    "a zero weight": (_cluster((5,), 0.4, 11), np.array([1.0, 0.0, 2.0, 0.5, 1.0]), {}),
    "geodesic": (_cluster((12,), 0.6, 12), _G.uniform(0.5, 1.5, 12), {"method": "geodesic"}),
    "median": (_cluster((12,), 0.6, 13), None, {"method": "median"}),
    "median, batched": (_cluster((3, 8), 0.6, 14), None, {"method": "median", "axis": -1}),
}


@pytest.mark.parametrize("case", MEANS)
def test_mean_matches_numpy(be, case):
    q, w, kw = MEANS[case]
    ref, info = F.mean(q, w, return_info=True, **kw)
    got, got_info = F.mean(be.put(q), None if w is None else be.put(w), return_info=True, **kw)
    out = _native(be, got)
    assert out.shape == ref.shape and out.dtype == ref.dtype
    assert np.all(out[..., 0] >= 0.0)
    gap = np.min(info.gap)
    assert _angle_eps(out, ref) <= BUDGET / gap, (_angle_eps(out, ref), gap)
    assert np.max(np.abs(_native(be, got_info.gap) - info.gap)) <= BUDGET * EPS64
    assert np.array_equal(be.get(got_info.iterations), info.iterations)
    assert np.array_equal(be.get(got_info.converged), info.converged)


def test_mean_matches_scipy(be):
    q, w, _ = MEANS["weighted"]
    theirs = SciRotation.from_quat(q, scalar_first=True).mean(w).as_quat(scalar_first=True)
    ours = Rotation.from_quat(be.put(q)).mean(be.put(w))
    assert isinstance(ours, Rotation)
    assert _angle_eps(_native(be, ours.as_quat()), theirs) <= BUDGET / float(F.mean(q, w, return_info=True)[1].gap)


def test_mean_float32_stays_float32(be):
    q, w, _ = MEANS["weighted"]
    got = _native(be, F.mean(be.put(q.astype(np.float32)), be.put(w.astype(np.float32))))
    assert got.dtype == np.float32
    assert _angle_eps(got, F.mean(q, w), EPS32) <= BUDGET


_HALF = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])  # the identity and a half turn about x: no unique mean
BAD_MEANS = [
    (_HALF, None, {}),
    (np.stack([_cluster((2,), 0.3, 1), _HALF, [[0, 0, 1.0, 0], [0, 0, 0, 1.0]]]), None, {"axis": 1}),
    (_cluster((3,), 0.3, 1), np.array([1.0, -1, 1]), {}),
    (_cluster((3,), 0.3, 1), np.array([1.0, np.nan, 1]), {}),
    (_cluster((3,), 0.3, 1), np.zeros(3), {}),
    (_cluster((3,), 0.3, 1), np.ones(2), {}),
    (_cluster((2, 3), 0.3, 1), np.array([[1.0, 1, 1], [0, 0, 0]]), {"axis": 1}),
    (np.zeros((0, 4)), None, {}),
    (_cluster((3,), 0.3, 1), None, {"axis": 1}),
]


@pytest.mark.parametrize("i", range(len(BAD_MEANS)))
def test_mean_errors_like_numpy(be, i):
    q, w, kw = BAD_MEANS[i]
    with pytest.raises(ValueError) as ref:
        F.mean(q, w, **kw)
    with pytest.raises(ValueError) as got:
        F.mean(be.put(q), None if w is None else be.put(w), **kw)
    assert str(got.value) == str(ref.value)


def test_mean_convergence_warning_like_numpy(be):
    q, _, _ = MEANS["median"]
    with pytest.warns(OrientationWarning) as ref:
        F.mean(q, method="median", max_iterations=2, tol=1e-300)
    with pytest.warns(OrientationWarning) as got:
        F.mean(be.put(q), method="median", max_iterations=2, tol=1e-300)
    assert [str(r.message) for r in got] == [str(r.message) for r in ref]


# -- Wahba's problem --------------------------------------------------------------------------


def _pairs(shape: tuple[int, ...], noise: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    g = np.random.default_rng(seed)
    b = g.standard_normal(shape + (3,))
    r = Rotation.random(rng=seed)
    return r.apply(b) + noise * g.standard_normal(shape + (3,)), b


_A, _B = _pairs((6,), 0.1, 21)
_W = _G.uniform(0.2, 2.0, 6)
_WP = _W.copy()
_WP[2] = np.inf
_AB, _BB = _pairs((4, 6), 0.05, 22)
_ANTI = np.array([[0.3, -1.2, 0.4]])
ALIGNS = {
    "noisy": (_A, _B, None),
    "weighted": (_A, _B, _W),
    "exact": (_pairs((5,), 0.0, 23) + (None,)),
    "batched, broadcast": (_AB, _BB[0], _G.uniform(0.5, 1.0, (4, 6))),
    "primary pair": (_A, _B, _WP),
    "primary pair, batched": (_AB, _BB, np.where(np.arange(6) == 4, np.inf, 1.0)),
    "one pair": (_A[:1], _B[:1], None),
    "one pair, antiparallel": (-2.0 * _ANTI, _ANTI, None),
    "one pair, parallel": (3.0 * _ANTI, _ANTI, None),
    "one pair each, batched": (_AB[:, :1], _BB[:, :1], None),
    "vectors 1e-200": (1e-200 * _A, 1e-200 * _B, _W),
    "vectors 1e200": (1e200 * _A, 1e200 * _B, None),
    "a 1e150, b 1e-150": (1e150 * _A, 1e-150 * _B, None),
    "weights 1e250": (_A, _B, 1e250 * _W),
}


def _gap(a, b, w) -> float:
    """The relative top eigenvalue gap of Davenport's matrix of one float64 problem: the
    numpy path's conditioning, computed here by numpy's eigh."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    w = np.ones(a.shape[-2]) if w is None else np.where(np.isinf(w), 0.0, w)
    batch = np.broadcast_shapes(a.shape[:-2], b.shape[:-2], w.shape[:-1])
    a, b = np.broadcast_to(a, batch + a.shape[-2:]), np.broadcast_to(b, batch + b.shape[-2:])
    w = np.broadcast_to(w, a.shape[:-1])
    coincident = not (np.all(np.any(a != 0, -1)) and np.all(np.any(b != 0, -1)))
    if a.shape[-2] == 1 or not np.all(np.isfinite(w)) or coincident:
        return 1.0  # one pair, a primary pair, or coincident points (the identity, exactly): no eigen-solve
    a = a / np.max(np.abs(a), axis=(-2, -1), keepdims=True)
    b = b / np.max(np.abs(b), axis=(-2, -1), keepdims=True)
    w = w / np.max(w, axis=-1, keepdims=True)
    bm = np.einsum("...n,...ni,...nj->...ij", w, a, b)
    tr = np.trace(bm, axis1=-2, axis2=-1)
    z = np.stack([bm[..., 2, 1] - bm[..., 1, 2], bm[..., 0, 2] - bm[..., 2, 0], bm[..., 1, 0] - bm[..., 0, 1]], -1)
    k = np.zeros(bm.shape[:-2] + (4, 4))
    k[..., 0, 0], k[..., 0, 1:], k[..., 1:, 0] = tr, z, z
    k[..., 1:, 1:] = bm + np.swapaxes(bm, -1, -2) - tr[..., None, None] * np.eye(3)
    vals = np.linalg.eigvalsh(k)
    scale = np.sqrt(np.sum(w * np.sum(a * a, -1), -1) * np.sum(w * np.sum(b * b, -1), -1))
    return float(np.min((vals[..., 3] - vals[..., 2]) / scale))


@pytest.mark.parametrize("case", ALIGNS)
def test_align_vectors_matches_numpy(be, case):
    a, b, w = ALIGNS[case]
    sens = w is None or np.all(np.isfinite(w))
    sens = sens and a.shape[-2] > 1
    ref = F.align_vectors(a, b, w, return_sensitivity=sens)
    got = F.align_vectors(be.put(a), be.put(b), None if w is None else be.put(w), return_sensitivity=sens)
    q, rms = _native(be, got[0]), _native(be, got[1])
    assert q.shape == ref[0].shape and q.dtype == ref[0].dtype and np.all(q[..., 0] >= 0.0)
    assert rms.shape == np.shape(ref[1])
    gap = _gap(a, b, w)
    assert _angle_eps(q, ref[0]) <= BUDGET / gap, (_angle_eps(q, ref[0]), gap)
    # the residuals of a rotation off by d: |a| d, on top of the rms' own rounding
    size = np.max(np.abs(a), axis=(-2, -1))
    assert np.all(np.abs(rms - ref[1]) <= BUDGET * EPS64 * (np.abs(ref[1]) + size / gap)), (rms, ref[1])
    if sens:  # (beyond the float range, both infinite)
        s = _native(be, got[2])
        finite = np.isfinite(ref[2])
        assert np.array_equal(s[~finite], ref[2][~finite])
        if finite.any():
            assert np.max(np.abs(s - ref[2])[finite]) <= BUDGET / gap * EPS64 * np.max(np.abs(ref[2][finite]))


@pytest.mark.parametrize("case", ["weighted", "primary pair", "one pair, antiparallel"])
def test_align_vectors_matches_scipy(be, case):
    a, b, w = ALIGNS[case]
    sens = case == "weighted"
    theirs = SciRotation.align_vectors(a, b, w, return_sensitivity=sens)
    ours = Rotation.align_vectors(be.put(a), be.put(b), None if w is None else be.put(w), return_sensitivity=sens)
    assert isinstance(ours[0], Rotation)
    q = _native(be, ours[0].as_quat())
    assert _angle_eps(q, theirs[0].as_quat(scalar_first=True)) <= BUDGET / _gap(a, b, w)
    if case != "one pair, antiparallel":  # scipy's axis for that half turn is its own choice; the angle is pi
        # scipy's rssd is sqrt(sum w |a|^2 + sum w |b|^2 - 2 lambda): rounded to eps of those sums
        wf = np.ones(len(a)) if w is None else np.where(np.isinf(w), 0.0, w)
        sums = np.sum(wf * (np.sum(a * a, -1) + np.sum(b * b, -1)))
        assert abs(float(be.get(ours[1])) * np.sqrt(wf.sum()) - theirs[1]) <= BUDGET * EPS64 * sums / theirs[1]
    if sens:
        err = np.max(np.abs(_native(be, ours[2]) - theirs[2]))
        assert err <= BUDGET * EPS64 * np.max(np.abs(theirs[2])) / _gap(a, b, w)


def test_align_vectors_float32_stays_float32(be):
    a, b, w = ALIGNS["weighted"]
    q, rms = F.align_vectors(be.put(a.astype(np.float32)), be.put(b.astype(np.float32)), be.put(w.astype(np.float32)))
    assert _native(be, q).dtype == np.float32 and _native(be, rms).dtype == np.float32
    assert _angle_eps(be.get(q), F.align_vectors(a, b, w)[0], EPS32) <= BUDGET / _gap(a, b, w)


_E = np.eye(3)
_PAR = np.array([[1.0, 0, 0], [2.0, 0, 0]])
_RAP = np.ascontiguousarray(_PAR[::-1])


def _zero_in(x: np.ndarray, index: tuple[int, ...]) -> np.ndarray:
    x = x.copy()
    x[index] = 0.0
    return x


def _nan_in(x: np.ndarray, index: tuple[int, ...]) -> np.ndarray:
    x = x.copy()
    x[index] = np.nan
    return x


BAD_ALIGNS = [
    (_zero_in(_AB, (2, 3)), _BB, None, False),
    (_AB, _zero_in(_BB, (1, 0)), None, False),
    (_nan_in(_AB, (0, 1, 2)), _BB, None, False),
    (_A, _B, -_W, False),
    (_A, _B, np.where(np.arange(6) < 2, np.inf, 1.0), False),
    (_A, _B, np.zeros(6), False),
    (_A[:1], _B[:1], np.zeros(1), False),
    (_A, _B, np.ones(5), False),
    (_A, _B[:5], None, False),
    (_AB, _BB[:3], None, False),
    (_A[:0], _B[:0], None, False),
    (_A, _B, _WP, True),
    (_A[:1], _B[:1], None, True),
    (_PAR, _PAR, None, True),
]


@pytest.mark.parametrize("i", range(len(BAD_ALIGNS)))
def test_align_vectors_errors_like_numpy(be, i):
    a, b, w, sens = BAD_ALIGNS[i]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OrientationWarning)
        with pytest.raises(ValueError) as ref:
            F.align_vectors(a, b, w, return_sensitivity=sens)
        with pytest.raises(ValueError) as got:
            F.align_vectors(be.put(a), be.put(b), None if w is None else be.put(w), return_sensitivity=sens)
    assert str(got.value) == str(ref.value)


@pytest.mark.parametrize("w", [None, np.array([np.inf, 0.0])], ids=["parallel", "only the primary weighs"])
def test_align_vectors_degenerate_warns_like_numpy(be, w):
    """All vectors parallel: any turn about them is optimal; one optimal rotation is
    returned (not necessarily numpy's), with the same warning."""
    with pytest.warns(OrientationWarning) as ref:
        rms_ref = F.align_vectors(_PAR, _RAP, w)[1]
    with pytest.warns(OrientationWarning) as got:
        q, rms = F.align_vectors(be.put(_PAR), be.put(_RAP), None if w is None else be.put(w))
    assert [str(r.message) for r in got] == [str(r.message) for r in ref]
    r = F.matrix_from_quat(be.get(q))
    assert np.max(np.abs(r @ np.array([1.0, 0, 0]) - [1.0, 0, 0])) <= 4 * EPS64
    assert abs(float(be.get(rms)) - rms_ref) <= 4 * EPS64


def test_no_host_copy():
    """Tensors that refuse conversion to numpy go through the mean and the alignment
    (eager checks read single booleans)."""
    pytest.importorskip("torch", reason="torch not installed")
    q, w, _ = MEANS["weighted"]
    a, b, wa = ALIGNS["primary pair"]
    outs = [F.mean(no_host(q), no_host(w)), F.mean(no_host(q), method="median"),
            *F.align_vectors(no_host(a), no_host(b), no_host(wa)),
            *F.align_vectors(no_host(a), no_host(b), return_sensitivity=True)]  # fmt: skip
    assert [type(o).__name__ for o in outs] == ["NoHost"] * len(outs)


# -- gradients ------------------------------------------------------------------------------

torch_only = pytest.mark.skipif(not available("torch"), reason="torch (and array_api_compat) not installed")
torch = pytest.importorskip("torch") if available("torch") else None


def _gradcheck(f, *args):
    ts = tuple(torch.tensor(np.asarray(a, dtype=np.float64), requires_grad=True) for a in args)
    assert torch.autograd.gradcheck(f, ts, eps=1e-7, atol=1e-6, rtol=1e-6)


_SAME = np.tile(_cluster((1,), 0.1, 30), (4, 1))  # identical rotations: the lower three eigenvalues are 0


@torch_only
@pytest.mark.parametrize(
    "case", ["cluster", "weighted", "wide", "one item", "axis 1 of (3, 5)", "identical", "geodesic"]
)
def test_mean_gradients(case):
    """``gradcheck`` of the mean against the weights and the quaternions; for identical
    rotations ``eigh``'s own derivative is NaN (it divides by the gaps between the lower
    eigenvalues), the top eigenvector's is finite and right."""
    q, w, kw = (_SAME, None, {}) if case == "identical" else MEANS[case]
    if w is None:
        _gradcheck(lambda q: F.mean(q, **kw), q)
    else:
        _gradcheck(lambda q, w: F.mean(q, w, **kw), q, w)


@torch_only
@pytest.mark.parametrize("case", ["weighted", "exact", "batched, broadcast", "primary pair", "one pair", "triad"])
def test_align_vectors_gradients(case):
    """Rotation, RMS and sensitivity; the triad (``a = b`` the coordinate axes, where
    ``K = diag(3, -1, -1, -1)`` has a triple lower eigenvalue and the residual is 0) has
    finite, right gradients too."""
    a, b, w = (_E, _E, None) if case == "triad" else ALIGNS[case]
    wf = (lambda: None) if w is None else (lambda: w)
    outs = [0, 1] if a.shape[-2] == 1 or (w is not None and np.isinf(w).any()) else [0, 1, 2]
    if case in ("exact", "triad"):  # a zero residual: the rms is a cone there (its gradient 0 if exactly 0)
        outs.remove(1)
        ta, tb = (torch.tensor(x, requires_grad=True) for x in (a, b))
        grads = torch.autograd.grad(F.align_vectors(ta, tb)[1], (ta, tb))
        assert all(np.all(g.numpy() == 0.0) if case == "triad" else torch.isfinite(g).all() for g in grads)
    for k in outs:
        _gradcheck(lambda a, b, k=k: F.align_vectors(a, b, wf(), return_sensitivity=k == 2)[k], a, b)
    if w is not None and np.all(np.isfinite(w)):
        _gradcheck(lambda w: F.align_vectors(a, b, w)[0], w)


def _central(f, x: np.ndarray) -> np.ndarray:
    """The gradient of the float64 numpy function ``f`` by central differences, step
    ``eps^(1/3)`` relative."""
    h = EPS64 ** (1.0 / 3.0)
    g = np.zeros_like(x)
    for i in np.ndindex(x.shape):
        e = np.zeros_like(x)
        e[i] = h * max(1.0, abs(x[i]))
        g[i] = (f(x + e) - f(x - e)) / (2 * e[i])
    return g


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed")
def test_jax_gradients_against_numpy_differences():
    """``jax.grad`` of scalar functions of the mean and of the alignment against central
    differences of the numpy path (the kernels: an independent eigen-solve)."""
    import jax
    import jax.numpy as jnp

    get("jax")
    q, w, _ = MEANS["weighted"]
    c = np.array([0.3, -1.0, 2.0, 0.5])
    g = jax.grad(lambda w: jnp.sum(F.mean(jnp.asarray(q), w) * c))(jnp.asarray(w))
    assert np.max(np.abs(np.asarray(g) - _central(lambda w: np.sum(F.mean(q, w) * c), w))) <= FD
    a, b, wa = ALIGNS["weighted"]
    g = jax.grad(lambda a: jnp.sum(F.align_vectors(a, jnp.asarray(b), jnp.asarray(wa))[0] * c))(jnp.asarray(a))
    ref = _central(lambda a: np.sum(F.align_vectors(a, b, wa)[0] * c), a)
    assert np.max(np.abs(np.asarray(g) - ref)) <= FD
    g = jax.grad(lambda b: F.align_vectors(jnp.asarray(a), b, jnp.asarray(wa))[1])(jnp.asarray(b))
    assert np.max(np.abs(np.asarray(g) - _central(lambda b: float(F.align_vectors(a, b, wa)[1]), b))) <= FD


# -- JAX transformations and traced bad input --------------------------------------------------


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed")
def test_jax_jit_and_vmap():
    import jax
    import jax.numpy as jnp

    get("jax")
    q, w, kw = MEANS["axis 1 of (3, 5)"]
    ref, info = F.mean(q, w, return_info=True, **kw)
    got = jax.jit(lambda r, w: r.mean(w, axis=1))(Rotation.from_quat(jnp.asarray(q)), jnp.asarray(w))
    assert isinstance(got, Rotation)
    assert _angle_eps(np.asarray(got.as_quat()), ref) <= BUDGET / np.min(info.gap)
    a, b, wb = ALIGNS["batched, broadcast"]
    ref = F.align_vectors(a, b, wb)
    q, rms = jax.vmap(lambda a, w: F.align_vectors(a, jnp.asarray(b), w))(jnp.asarray(a), jnp.asarray(wb))
    assert _angle_eps(np.asarray(q), ref[0]) <= BUDGET / _gap(a, b, wb)
    assert np.max(np.abs(np.asarray(rms) - ref[1])) <= BUDGET * EPS64 * np.max(np.abs(a)) / _gap(a, b, wb)


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed")
def test_jax_traced_degenerate_and_bad_input():
    """No unique mean (the identity and a half turn about x): NaN for that set under
    ``jit``, the others unchanged, and a gradient of 0 there, finite. Invalid weights and
    zero vectors: NaN for their problem. A degenerate alignment (parallel vectors) is not
    invalid: one optimal rotation, finite gradient."""
    import jax
    import jax.numpy as jnp

    get("jax")
    sets = np.stack([_cluster((2,), 0.3, 1), _HALF])
    out = np.asarray(jax.jit(lambda q: F.mean(q, axis=1))(jnp.asarray(sets)))
    assert np.isnan(out[1]).all() and _angle_eps(out[0], F.mean(sets[0])) <= BUDGET
    g = np.asarray(jax.grad(lambda q: jnp.nansum(F.mean(q, axis=1)))(jnp.asarray(sets)))
    assert np.isfinite(g).all() and np.all(g[1] == 0.0)
    q, _, _ = MEANS["cluster"]
    bad_w = np.ones(len(q))
    bad_w[3] = -1.0
    assert np.isnan(np.asarray(jax.jit(F.mean)(jnp.asarray(q), jnp.asarray(bad_w)))).all()
    a, b = _zero_in(_AB, (2, 3)), _BB
    q, rms = jax.jit(F.align_vectors)(jnp.asarray(a), jnp.asarray(b))
    q, rms = np.asarray(q), np.asarray(rms)
    assert np.isnan(q[2]).all() and np.isnan(rms[2]) and np.isfinite(np.delete(q, 2, axis=0)).all()
    g = jax.grad(lambda a: jnp.sum(F.align_vectors(a, jnp.asarray(_PAR))[0]))(jnp.asarray(_PAR))
    assert np.isfinite(np.asarray(g)).all()


# -- point-set registration ------------------------------------------------------------------


def _points(shape: tuple[int, ...], s: float, noise: float, seed: int, offset: float = 0.0):
    g = np.random.default_rng(seed)
    b = g.standard_normal(shape + (3,)) * 3.0 + offset
    a = s * Rotation.random(rng=seed).apply(b) + g.standard_normal(3) + noise * g.standard_normal(shape + (3,))
    return a, b


_PA, _PB = _points((7,), 1.0, 0.01, 40)
_LINE = np.outer(np.arange(4.0), [1.0, 2.0, -0.5])
POINTS = {
    "rigid": (_PA, _PB, None, False),
    "weighted": (_PA, _PB, _G.uniform(0.0, 2.0, 7), False),
    "scaled": (*_points((7,), 2.5, 0.01, 41), None, True),
    "far from the origin": (*_points((6,), 1.0, 1e-3, 42, offset=1e6), None, False),
    "batched, broadcast": (*_points((3, 5), 1.0, 0.1, 43), _G.uniform(0.5, 1.0, (2, 1, 5)), True),
    "mirror image": (_PA * np.array([1.0, 1.0, -1.0]), _PA, None, False),
    "coincident": (_PA, np.ones((7, 3)), None, True),
    "collinear": (_LINE @ Rotation.random(rng=3).as_matrix().T, _LINE, None, False),
}


@pytest.mark.parametrize("case", POINTS)
def test_align_points_matches_numpy(be, case):
    a, b, w, scale = POINTS[case]
    with warnings.catch_warnings(record=True) as ref_warnings:
        warnings.simplefilter("always")
        ref = F.pose_align_points(a, b, w, scale=scale)
    with warnings.catch_warnings(record=True) as got_warnings:
        warnings.simplefilter("always")
        got = F.pose_align_points(be.put(a), be.put(b), None if w is None else be.put(w), scale=scale)
    assert [str(x.message) for x in got_warnings] == [str(x.message) for x in ref_warnings]
    q, t, s, rms = (_native(be, x) for x in got)
    assert [x.shape for x in (q, t, s, rms)] == [np.shape(x) for x in ref]
    if case == "collinear":  # the turn about the line is free: check the fit instead
        assert abs(float(rms) - float(ref[3])) <= BUDGET * EPS64 * np.max(np.abs(a))
        return
    gap = _gap(a - np.mean(a, axis=-2, keepdims=True), b - np.mean(b, axis=-2, keepdims=True), w)
    assert _angle_eps(q, ref[0]) <= BUDGET / gap
    size = max(np.max(np.abs(a)), np.max(np.abs(b)) * np.max(ref[2]))
    assert np.max(np.abs(t - ref[1])) <= BUDGET * EPS64 * size / gap
    assert np.max(np.abs(s - ref[2])) <= BUDGET * EPS64 * np.max(ref[2]) / gap
    assert np.max(np.abs(rms - ref[3])) <= BUDGET * EPS64 * size / gap


def test_align_points_facade_and_scipy(be):
    a, b, _, _ = POINTS["weighted"]
    w = POINTS["weighted"][2]
    theirs = SciRotation.from_quat(F.pose_align_points(a, b, w)[0], scalar_first=True)
    pose, rms = RigidTransform.align_points(be.put(a), be.put(b), be.put(w))
    assert be.is_native(pose.translation) and be.is_native(rms)
    assert _angle_eps(_native(be, pose.rotation.as_quat()), theirs.as_quat(scalar_first=True)) <= BUDGET
    moved = _native(be, pose.apply(be.put(b)))
    assert abs(np.sqrt(np.sum(w * np.sum((a - moved) ** 2, -1)) / w.sum()) - float(be.get(rms))) <= BUDGET * EPS64 * 10


BAD_POINTS = [
    (_nan_in(_PA, (3, 1)), _PB, None, {}),
    (_PA, _nan_in(_PB, (0, 0)), None, {}),
    (_PA, _PB, -np.ones(7), {}),
    (_PA, _PB, np.zeros(7), {}),
    (_PA, _PB, np.ones(6), {}),
    (_PA, _PB[:6], None, {}),
    (_PA[0], _PB[0], None, {}),
    (_PA[:0], _PB[:0], None, {}),
    (POINTS["collinear"][0], _LINE, None, {"degenerate": "raise"}),
    (_PA, _PB, None, {"degenerate": "maybe"}),
]


@pytest.mark.parametrize("i", range(len(BAD_POINTS)))
def test_align_points_errors_like_numpy(be, i):
    a, b, w, kw = BAD_POINTS[i]
    with pytest.raises(ValueError) as ref:
        F.pose_align_points(a, b, w, **kw)
    with pytest.raises(ValueError) as got:
        F.pose_align_points(be.put(a), be.put(b), None if w is None else be.put(w), **kw)
    assert str(got.value) == str(ref.value)


@torch_only
@pytest.mark.parametrize("case", ["weighted", "scaled", "batched, broadcast"])
def test_align_points_gradients(case):
    a, b, w, scale = POINTS[case]
    w = np.ones(a.shape[-2]) if w is None else w
    for k in range(4):
        _gradcheck(lambda a, b, w, k=k: F.pose_align_points(a, b, w, scale=scale)[k], a, b, w)


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed")
def test_align_points_jax_jit():
    import jax
    import jax.numpy as jnp

    get("jax")
    a, b, w, scale = POINTS["batched, broadcast"]
    ref = F.pose_align_points(a, b, w, scale=True)
    fit = jax.jit(lambda a, b, w: F.pose_align_points(a, b, w, scale=True))
    got = fit(jnp.asarray(a), jnp.asarray(b), jnp.asarray(w))
    gap = _gap(a - np.mean(a, axis=-2, keepdims=True), b - np.mean(b, axis=-2, keepdims=True), w)
    assert _angle_eps(np.asarray(got[0]), ref[0]) <= BUDGET / gap
    size = max(np.max(np.abs(a)), np.max(np.abs(b)) * np.max(ref[2]))
    assert np.max(np.abs(np.asarray(got[1]) - ref[1])) <= BUDGET * EPS64 * size / gap


# -- the mean of rigid transforms ------------------------------------------------------------

_TQ = _cluster((3, 5), 0.3, 50)
_TT = _G.standard_normal((3, 5, 3)) * np.geomspace(1e-3, 1e3, 5)[:, None]
_TW = _G.uniform(0.0, 2.0, (3, 5))


@pytest.mark.parametrize("axis", [None, 0, 1])
@pytest.mark.parametrize("weighted", [False, True])
def test_pose_mean_matches_numpy(be, axis, weighted):
    w = _TW if weighted else None
    ref = RigidTransform.from_components(_TT, Rotation.from_quat(_TQ)).mean(w, axis=axis)
    pose = RigidTransform.from_components(be.put(_TT), Rotation.from_quat(be.put(_TQ)))
    got = pose.mean(None if w is None else be.put(w), axis=axis)
    gap = np.min(F.mean(_TQ, w, axis=axis, return_info=True)[1].gap)
    assert _angle_eps(_native(be, got.rotation.as_quat()), ref.rotation.as_quat()) <= BUDGET / gap
    t = _native(be, got.translation)
    assert np.max(np.abs(t - ref.translation)) <= BUDGET * EPS64 * np.max(np.abs(_TT))


@pytest.mark.parametrize("w", [-_TW, np.zeros((3, 5)), np.ones(4)], ids=["negative", "zero", "shape"])
def test_pose_mean_errors_like_numpy(be, w):
    with pytest.raises(ValueError) as ref:
        RigidTransform.from_components(_TT, Rotation.from_quat(_TQ)).mean(w)
    with pytest.raises(ValueError) as got:
        RigidTransform.from_components(be.put(_TT), Rotation.from_quat(be.put(_TQ))).mean(be.put(w))
    assert str(got.value) == str(ref.value)


@torch_only
def test_pose_mean_gradients():
    for k in (0, 1):
        _gradcheck(lambda q, t, w, k=k: F.pose_mean(q, t, w, axis=1)[k], _TQ, _TT, _TW + 0.1)
