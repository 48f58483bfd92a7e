"""``PoseSpline`` on the array-API path: built from a ``RigidTransform`` held in torch, JAX
or array_api_strict arrays, it gives the numpy path's poses, twists and their rates (to a
few eps), in that library and dtype, with no host copy; the numpy path's errors for bad
eager input and NaN for bad traced input; gradients in the key rotations, the key
translations and the query times that are right between keys and on them
(``torch.autograd.gradcheck`` in float64)."""

from __future__ import annotations

import numpy as np
import pytest

from orientation import PoseSpline, RigidTransform, Rotation
from orientation import functional as F

from .backends import available, get, no_host, params
from .conftest import EPS32, EPS64

TIMES = np.array([0.0, 0.5, 2.0, 2.5, 4.0, 7.0])
ON_KEYS = TIMES.copy()
BETWEEN = np.array([0.1, 0.93, 2.2, 3.1, 5.5, 6.9])
FRAMES = ["body", "spatial", "world"]

ROTATION_BUDGET = 16.0
"""The rotation's error against the numpy path, in eps of angle: the rotation spline's
(tests/test_xp_interpolation.py), its rates iterated to a relative tolerance of 1e-14
on both paths, stopping at the same step; 6.2 eps worst over 30 random key sets of 2 to
40 keys (torch, JAX and array_api_strict alike)."""

TRANSLATION_BUDGET = 16.0
"""The translation's error, in eps of the largest key translation: no iteration, the
kernel's Thomas sweep against a dense LU solve of the same symmetric, diagonally dominant
system (no row swaps: the same elimination summed in another order), the rates' rounding
carried by the cubic across its segment; 11 eps worst over the same key sets (JAX; 8.5
torch and array_api_strict)."""

RATE_BUDGET = 24.0
"""Twists and their rates, in eps of the larger of 1 and the reference's largest entry
(the acceleration of two keys is zero but for rounding): 19.7 eps worst over the same
key sets (JAX; 15.9 torch)."""

EXTRAPOLATED = 4.0
"""The factor on each budget for queries up to one end interval beyond the keys. The
rotation rates at the inner keys agree only to the iteration's tolerance, 1e-14 relative
(45 eps): within the keys the curve is pinned to the keys at both ends of each segment,
beyond them the rates' difference grows with the distance. Worst at one end interval
beyond, over the 30 key sets: 18 eps (rotation), 25 (translation), 77 (rates, JAX; 31
torch and array_api_strict); 46 eps in angle for this file's keys (array_api_strict)."""

FLOAT32 = 8.0
"""The factor on each budget, in float32's eps, for float32 keys, times and queries
(rounded from the float64 ones the reference is computed from; the rotation rates
iterated to 8 eps32): 32 (rotation), 43 (translation), 108 (rates) eps32 worst over the
30 key sets (torch)."""


def _keys(kind: str = "random") -> tuple[np.ndarray, np.ndarray]:
    """Six sign-continuous key quaternions (a ``w < 0`` among them) and translations of
    size about 3; with ``"repeated"``, keys 2 and 3 the same pose (a zero arc and a zero
    displacement)."""
    q = F.key_quats(Rotation.random(6, rng=5).as_quat())
    t = 3.0 * np.random.default_rng(2).standard_normal((6, 3))
    if kind == "repeated":
        q, t = q.copy(), t.copy()
        q[3], t[3] = q[2], t[2]
    return q, t


@pytest.fixture(params=params())
def be(request):
    return get(request.param)


def _poses(be, q: np.ndarray, t: np.ndarray) -> RigidTransform:
    return RigidTransform.from_components(be.put(t), Rotation.from_quat(be.put(q)))


def _torch():
    if not available("torch"):
        pytest.skip("torch (and array_api_compat) not installed: pip install -e '.[torch]'")
    import torch

    return torch


def _numpy_spline(q: np.ndarray, t: np.ndarray) -> PoseSpline:
    return PoseSpline(TIMES, RigidTransform.from_components(t, Rotation.from_quat(q)))


def _native(be, out, ref: np.ndarray) -> np.ndarray:
    assert be.is_native(out), type(out)
    got = be.get(out)
    assert got.dtype == ref.dtype and got.shape == ref.shape
    return got


def _angle_eps(q_a: np.ndarray, q_b: np.ndarray, eps: float = EPS64) -> float:
    """Largest rotation angle between quaternion arrays, in eps (sign-free)."""
    v = F.quat_multiply(F.quat_conjugate(q_a.astype(np.float64)), q_b.astype(np.float64))
    return float(np.max(2 * np.arctan2(np.linalg.norm(v[..., 1:], axis=-1), np.abs(v[..., 0])))) / eps


def _scale(rates: np.ndarray) -> float:
    return max(1.0, float(np.abs(rates).max()))


def _eps(got: np.ndarray, ref: np.ndarray, scale: float, eps: float = EPS64) -> float:
    return float(np.max(np.abs(got.astype(np.float64) - ref))) / (scale * eps)


# -- values ---------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["random", "repeated"])
@pytest.mark.parametrize("e", [0, 90], ids=["as given", "2^90"])
def test_matches_numpy(be, kind, e):
    """Poses, twists and their rates in every frame, within the key times and
    extrapolated beyond them; key times as given and scaled by ``2^90`` (the spline
    computed in another unit); key times and queries of the tensor library or numpy."""
    q, t = _keys(kind)
    times = np.ldexp(TIMES, e)
    inside = np.ldexp(np.concatenate([np.linspace(0.0, 7.0, 29), ON_KEYS]).reshape(5, 7), e)
    outside = np.ldexp(np.array([-0.5, -0.1, 7.2, 10.0]), e)
    spline = PoseSpline(times, RigidTransform.from_components(t, Rotation.from_quat(q)), extrapolate=True)
    poses = _poses(be, q, t)
    for key_times in (times, be.put(times)):
        ours = PoseSpline(key_times, poses, extrapolate=True)
        for queries, factor in ((inside, 1.0), (outside, EXTRAPOLATED)):
            ref = spline(queries)
            for x in (queries, be.put(queries)):
                got = ours(x)
                rotations = _native(be, got.rotation.as_quat(), ref.rotation.as_quat())
                assert _angle_eps(rotations, ref.rotation.as_quat()) <= factor * ROTATION_BUDGET
                translations = _native(be, got.translation, ref.translation)
                assert _eps(translations, ref.translation, np.abs(t).max()) <= factor * TRANSLATION_BUDGET
            for order in (1, 2):
                for frame in FRAMES:
                    r = spline(queries, order, frame=frame)
                    got = _native(be, ours(be.put(queries), order, frame=frame), r)
                    assert _eps(got, r, _scale(r)) <= factor * RATE_BUDGET, (order, frame)


def test_float32_stays_float32():
    """float32 keys give float32 poses and rates, within ``FLOAT32`` times the budgets in
    float32's eps."""
    torch = _torch()
    q, t = _keys()
    spline = _numpy_spline(q, t)
    poses = RigidTransform.from_components(torch.tensor(t, dtype=torch.float32),
                                           Rotation.from_quat(torch.tensor(q, dtype=torch.float32)))  # fmt: skip
    ours = PoseSpline(torch.tensor(TIMES, dtype=torch.float32), poses)
    x = np.concatenate([BETWEEN, ON_KEYS])
    got = ours(torch.tensor(x, dtype=torch.float32))
    assert got.translation.dtype == torch.float32 and got.rotation.as_quat().dtype == torch.float32
    assert _angle_eps(got.rotation.as_quat().numpy(), spline(x).rotation.as_quat(), EPS32) <= FLOAT32 * ROTATION_BUDGET
    assert _eps(got.translation.numpy(), spline(x).translation, np.abs(t).max(), EPS32) <= FLOAT32 * TRANSLATION_BUDGET
    for order in (1, 2):
        r = spline(x, order)
        rates = ours(torch.tensor(x, dtype=torch.float32), order)
        assert rates.dtype == torch.float32 and _eps(rates.numpy(), r, _scale(r), EPS32) <= FLOAT32 * RATE_BUDGET


def test_numpy_keys_at_tensor_queries():
    """A spline of numpy keys evaluated at tensor queries: float64 results in the
    queries' library (differentiable in them), the numpy path's values."""
    torch = _torch()
    q, t = _keys()
    spline = _numpy_spline(q, t)
    got = spline(torch.tensor(BETWEEN))
    assert isinstance(got.translation, torch.Tensor) and got.translation.dtype == torch.float64
    assert _eps(got.translation.numpy(), spline(BETWEEN).translation, np.abs(t).max()) <= TRANSLATION_BUDGET
    r = spline(BETWEEN, 2, frame="spatial")
    assert _eps(spline(torch.tensor(BETWEEN), 2, frame="spatial").numpy(), r, _scale(r)) <= RATE_BUDGET


def test_no_host_copy():
    """Built and evaluated on a tensor type that refuses conversion to numpy and to lists:
    nothing leaves the device but single numbers."""
    torch = _torch()
    q, t = _keys()
    poses = RigidTransform.from_components(no_host(t), Rotation.from_quat(no_host(q)))
    spline = PoseSpline(no_host(TIMES), poses)
    assert isinstance(spline(no_host(BETWEEN)).translation, torch.Tensor)
    for frame in FRAMES:
        assert isinstance(spline(no_host(BETWEEN), 2, frame=frame), torch.Tensor)


# -- bad input ------------------------------------------------------------------------------


def test_eager_errors_like_numpy(be):
    """Queries outside the key times; key times out of order, too few or too many; keys
    whose rotation rates' iteration diverges; intervals too unequal to represent;
    translations whose rates overflow; a bad order or frame: numpy's errors, word for
    word."""
    q, t = _keys()
    rng = np.random.default_rng(11)
    q4, t4 = Rotation.random(4, rng=rng).as_quat(), rng.standard_normal((4, 3))
    huge = np.array([[1.7e308, 0.0, 0.0], [-1.7e308, 0.0, 0.0], [0.0, 0.0, 0.0]])
    swapped = TIMES.copy()
    swapped[3] = swapped[2]
    cases = [
        (TIMES, q, t, (np.array([1.0, 7.5]),), {}),
        (TIMES, q, t, (np.array([-1.0]),), {}),
        (TIMES, q, t, (np.array([1.0]), 3), {}),
        (TIMES, q, t, (np.array([1.0]), 1), {"frame": "local"}),
        (swapped, q, t, None, {}),
        (TIMES[:5], q, t, None, {}),
        (TIMES[:1], q[:1], t[:1], None, {}),
        (np.array([0.0, 2.0**-10, 1.0, 2.0]), q4, t4, None, {}),
        (np.array([0.0, 2.0**-700, 1.0, 2.0]), q4, t4, None, {}),
        (np.array([0.0, 1.0, 2.0]), q[:3], huge, None, {}),
    ]
    for times, kq, kt, call, kwargs in cases:
        with pytest.raises(ValueError) as numpy_error:
            spline = PoseSpline(times, RigidTransform.from_components(kt, Rotation.from_quat(kq)))
            if call is not None:
                spline(*call, **kwargs)
        with pytest.raises(ValueError) as ours:
            spline = PoseSpline(be.put(times), _poses(be, kq, kt))
            if call is not None:
                spline(be.put(call[0]), *call[1:], **kwargs)
        assert str(ours.value) == str(numpy_error.value)


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed: pip install -e '.[jax]'")
def test_under_jax_jit():
    """One compiled function from key rotations, translations, key times and queries to
    poses and rates: numpy's values; NaN, not an exception, for a query outside the key
    times, key times out of order and keys whose rates' iteration diverges."""
    import jax
    import jax.numpy as jnp

    get("jax")  # 64-bit floats
    q, t = _keys()
    spline = _numpy_spline(q, t)

    @jax.jit
    def curve(q, t, times, x):
        s = PoseSpline(times, RigidTransform.from_components(t, Rotation.from_quat(q)))
        p = s(x)
        return p.rotation.as_quat(), p.translation, s(x, 1, frame="spatial"), s(x, 2)

    x = np.concatenate([BETWEEN, ON_KEYS])
    got = [np.asarray(g) for g in curve(jnp.asarray(q), jnp.asarray(t), jnp.asarray(TIMES), jnp.asarray(x))]
    assert _angle_eps(got[0], spline(x).rotation.as_quat()) <= ROTATION_BUDGET
    assert _eps(got[1], spline(x).translation, np.abs(t).max()) <= TRANSLATION_BUDGET
    for g, r in ((got[2], spline(x, 1, frame="spatial")), (got[3], spline(x, 2))):
        assert _eps(g, r, _scale(r)) <= RATE_BUDGET
    out = curve(jnp.asarray(q), jnp.asarray(t), jnp.asarray(TIMES), jnp.asarray([1.0, 7.5]))
    assert all(np.isfinite(np.asarray(o)[0]).all() and np.isnan(np.asarray(o)[1]).all() for o in out)
    backwards = TIMES[::-1].copy()
    out = curve(jnp.asarray(q), jnp.asarray(t), jnp.asarray(backwards), jnp.asarray([1.0]))
    assert all(np.isnan(np.asarray(o)).all() for o in out)
    rng = np.random.default_rng(11)
    q4, t4 = Rotation.random(4, rng=rng).as_quat(), rng.standard_normal((4, 3))
    out = curve(jnp.asarray(q4), jnp.asarray(t4), jnp.asarray([0.0, 2.0**-10, 1.0, 2.0]), jnp.asarray([0.5]))
    assert all(np.isnan(np.asarray(o)).all() for o in out[:1] + out[2:])  # the translation alone is fine


# -- gradients ------------------------------------------------------------------------------


def _curve(q, t, x, order, frame="body"):
    return F.pose_spline_keys(F.pose_spline_coefficients(q, t, TIMES), x, order, frame)


def _gradcheck(torch, f, *arrays):
    args = tuple(torch.tensor(a, dtype=torch.float64, requires_grad=True) for a in arrays)
    assert torch.autograd.gradcheck(f, args, eps=1e-7, atol=1e-6, rtol=1e-6)


@pytest.mark.parametrize("kind", ["random", "repeated"])
@pytest.mark.parametrize("queries", [BETWEEN, ON_KEYS], ids=["between keys", "on keys"])
def test_gradcheck(kind, queries):
    """In the key rotations, the key translations and the query times, for the poses,
    the body twists and the spatial twists' rates. The curve is C2, so on keys too;
    but not C3: on a key the rates' derivative in time (the jerk) jumps, and the rates
    are checked in the keys only there."""
    torch = _torch()
    q, t = _keys(kind)
    _gradcheck(torch, lambda q, t, x: _curve(q, t, x, 0), q, t, queries)
    _gradcheck(torch, lambda q, t, x: _curve(q, t, x, 1), q, t, queries)
    if queries is BETWEEN:
        _gradcheck(torch, lambda q, t, x: _curve(q, t, x, 2, "spatial"), q, t, queries)
    else:
        x = torch.tensor(queries)
        _gradcheck(torch, lambda q, t: _curve(q, t, x, 2, "spatial"), q, t)
