"""Key-frame interpolators on the array-API path: ``Squad`` and ``RotationSpline``
through keys held in torch, JAX and array_api_strict arrays give numpy's curves (to a
few eps), in that library; their gradients in the key quaternions and the query times
are finite and right, at queries exactly on keys and at identical consecutive keys (zero
arcs) too: ``torch.autograd.gradcheck`` in float64, and ``jax.grad`` against finite
differences of the numpy kernels (an implementation independent of the one
differentiated)."""

from __future__ import annotations

import numpy as np
import pytest

from orientation import Rotation, RotationSpline, Squad
from orientation import functional as F

from .backends import available, get, params
from .conftest import EPS64

BUDGET = 8.0
"""Rotation error allowed against the numpy path, in eps (as tests/test_xp.py)."""

FD_STEP = 2.0**-20
FD_TOL = 5e7 * EPS64
"""Central differences with step ``2^-20`` (about 1e-6) of functions whose third
derivatives are of order 10: truncation ``h^2 f''' / 6`` below 1e-11, rounding ``eps / h``
about 2e-10; 1e-8 (5e7 eps) holds both with a margin."""

TIMES = np.array([0.0, 0.5, 2.0, 2.5, 4.0, 7.0])
ON_KEYS = TIMES.copy()
BETWEEN = np.array([0.1, 0.93, 2.2, 3.1, 5.5, 6.9])


def _keys(kind: str) -> np.ndarray:
    """Sign-continuous key quaternions ``(6, 4)``: random ones with a ``w < 0`` among
    them, or the same with keys 2 and 3 identical (a zero arc)."""
    q = F.key_quats(Rotation.random(6, rng=5).as_quat())
    if kind == "repeated":
        q = q.copy()
        q[3] = q[2]
    return q


KINDS = ["random", "repeated"]


@pytest.fixture(params=params())
def be(request):
    return get(request.param)


def _angle_eps(q_a: np.ndarray, q_b: np.ndarray) -> float:
    """Largest rotation angle between quaternion arrays, in eps (sign-free)."""
    v = F.quat_multiply(F.quat_conjugate(q_a), q_b)
    return float(np.max(2 * np.arctan2(np.linalg.norm(v[..., 1:], axis=-1), np.abs(v[..., 0])))) / EPS64


def _native(be, out, ref):
    assert be.is_native(out), type(out)
    got = be.get(out)
    assert got.dtype == ref.dtype and got.shape == ref.shape
    return got


# -- values ---------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_squad_matches_numpy(be, kind):
    keys = Rotation.from_quat(_keys(kind))
    queries = np.concatenate([np.linspace(0.0, 7.0, 29), ON_KEYS]).reshape(5, 7)
    ref = Squad(TIMES, keys)(queries).as_quat()
    tensor_keys = Rotation.from_quat(be.put(keys.as_quat()))
    for times in (TIMES, be.put(TIMES)):
        got = _native(be, Squad(times, tensor_keys)(be.put(queries)).as_quat(), ref)
        assert _angle_eps(got, ref) <= BUDGET
    # numpy queries of tensor keys join the keys' library
    assert _angle_eps(_native(be, Squad(TIMES, tensor_keys)(queries).as_quat(), ref), ref) <= BUDGET
    controls = F.squad_controls(_keys(kind))
    assert _angle_eps(_native(be, F.squad_controls(be.put(_keys(kind))), controls), controls) <= BUDGET


def test_squad_eager_errors_like_numpy(be):
    keys = Rotation.random(6, rng=5)
    tensor_keys = Rotation.from_quat(be.put(keys.as_quat()))
    for bad_query in (np.array([1.0, 7.5]), np.array([-1.0])):
        with pytest.raises(ValueError) as numpy_error:
            Squad(TIMES, keys)(bad_query)
        for q in (bad_query, be.put(bad_query)):
            with pytest.raises(ValueError) as ours:
                Squad(TIMES, tensor_keys)(q)
            assert str(ours.value) == str(numpy_error.value)
    times = TIMES.copy()
    times[3] = times[2]
    with pytest.raises(ValueError) as numpy_error:
        Squad(times, keys)
    with pytest.raises(ValueError) as ours:
        Squad(be.put(times), tensor_keys)
    assert str(ours.value) == str(numpy_error.value)


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed: pip install -e '.[jax]'")
def test_squad_under_jax_jit():
    """One compiled function from key quaternions and queries to the curve: numpy's
    values; NaN, not an exception, for a query outside the key times and for key times
    out of order (traced values cannot raise)."""
    import jax
    import jax.numpy as jnp

    get("jax")  # 64-bit floats
    keys = _keys("random")
    ref = Squad(TIMES, Rotation.from_quat(keys))(BETWEEN).as_quat()

    @jax.jit
    def curve(q, times, t):
        return Squad(times, Rotation.from_quat(q))(t).as_quat()

    got = np.asarray(curve(jnp.asarray(keys), jnp.asarray(TIMES), jnp.asarray(BETWEEN)))
    assert _angle_eps(got, ref) <= BUDGET
    got = np.asarray(curve(jnp.asarray(keys), jnp.asarray(TIMES), jnp.asarray([1.0, 7.5])))
    assert np.isfinite(got[0]).all() and np.isnan(got[1]).all()
    backwards = TIMES[::-1].copy()
    assert np.isnan(np.asarray(curve(jnp.asarray(keys), jnp.asarray(backwards), jnp.asarray([1.0])))).all()


# -- gradients ------------------------------------------------------------------------------


def _squad(keys, t):
    return F.squad_keys(keys, F.squad_controls(keys), TIMES, t)


def _torch():
    if not available("torch"):
        pytest.skip("torch (and array_api_compat) not installed: pip install -e '.[torch]'")
    import torch

    return torch


def _gradcheck(torch, f, *arrays):
    args = tuple(torch.tensor(a, dtype=torch.float64, requires_grad=True) for a in arrays)
    assert torch.autograd.gradcheck(f, args, eps=1e-7, atol=1e-6, rtol=1e-6)


def _differences(f, x: np.ndarray, one_sided: bool = False) -> np.ndarray:
    """The Jacobian ``f(x).shape + x.shape`` by central (or forward) differences."""
    cols = []
    for i in range(x.size):
        e = np.zeros(x.size)
        e[i] = FD_STEP
        e = e.reshape(x.shape)
        if one_sided:  # second order: (-3 f(x) + 4 f(x + h) - f(x + 2h)) / 2h
            cols.append((-3 * f(x) + 4 * f(x + e) - f(x + 2 * e)) / (2 * FD_STEP))
        else:
            cols.append((f(x + e) - f(x - e)) / (2 * FD_STEP))
    return np.moveaxis(np.stack(cols), 0, -1).reshape(np.shape(f(x)) + x.shape)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("queries", [BETWEEN, ON_KEYS], ids=["between keys", "on keys"])
def test_squad_gradcheck_in_the_keys(kind, queries):
    torch = _torch()
    _gradcheck(torch, lambda q: _squad(q, torch.tensor(queries)), _keys(kind))


@pytest.mark.parametrize("kind", KINDS)
def test_squad_gradients_in_the_query_times(kind):
    """Between keys: gradcheck. On a key the curve's speed jumps (the control points are
    those of even spacing): the derivative is the one of the segment after the key (before
    it, for the last key), against one-sided differences of the numpy path."""
    torch = _torch()
    keys = _keys(kind)
    _gradcheck(torch, lambda t: _squad(torch.tensor(keys), t), BETWEEN)
    t = torch.tensor(ON_KEYS, requires_grad=True)
    jac = torch.autograd.functional.jacobian(lambda t: _squad(torch.tensor(keys), t), t).numpy()
    rates = np.stack([jac[i, :, i] for i in range(len(ON_KEYS))])
    for i, tk in enumerate(ON_KEYS):
        sign = -1.0 if i == len(ON_KEYS) - 1 else 1.0
        ref = _differences(lambda x: sign * _squad(keys, sign * x), np.array(sign * tk), one_sided=True)
        assert np.allclose(rates[i], ref, rtol=0, atol=FD_TOL), (i, rates[i], ref)


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed: pip install -e '.[jax]'")
@pytest.mark.parametrize("kind", KINDS)
def test_squad_jax_grad_against_numpy_differences(kind):
    """``jax.grad`` of a scalar of the curve against central differences of the
    numpy path, in the key quaternions (queries between and on keys) and in the queries
    between keys. The keys are normalised first: off the unit sphere the formulas differ
    (on a key the numpy path may take the segment before it, at its end, and the array-API
    path the one after it, at its start: the same rotation on the sphere only)."""
    import jax
    import jax.numpy as jnp

    get("jax")
    keys = _keys(kind)
    weights = np.random.default_rng(3).standard_normal((len(BETWEEN), 4))

    def loss(q, t):  # of unit keys: the gradient along the sphere, whatever the formulas do off it
        return (_squad(F.quat_normalize(q), t) * weights).sum()

    grad = jax.grad(loss, argnums=(0, 1))  # (jitted, its compilation alone takes 20 s)
    for queries in (BETWEEN, ON_KEYS):
        g_keys, g_t = (np.asarray(g) for g in grad(jnp.asarray(keys), jnp.asarray(queries)))
        assert np.isfinite(g_keys).all() and np.isfinite(g_t).all()
        ref = _differences(lambda q: loss(q, queries), keys)
        assert np.allclose(g_keys, ref, rtol=0, atol=FD_TOL)
    ref = _differences(lambda t: loss(keys, t), BETWEEN)
    assert np.allclose(np.asarray(grad(jnp.asarray(keys), jnp.asarray(BETWEEN))[1]), ref, rtol=0, atol=FD_TOL)


# -- the rotation spline --------------------------------------------------------------------

SPLINE_BUDGET = 24.0
"""The rotation spline's error against the numpy path, in eps: its rates are iterated to a
tolerance of 1e-14 relative (45 eps) on both paths, stopping at the same step, the
rounding of the two solves apart (block elimination there, a dense inverse here);
16 eps worst over 30 random key sets of 2 to 40 keys, up to 2 rad apart."""


def _rate_eps(got: np.ndarray, ref: np.ndarray, scale: float) -> float:
    return float(np.max(np.abs(got - ref))) / (scale * EPS64)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("e", [0, -80, 90], ids=["as given", "2^-80", "2^90"])
def test_rotation_spline_matches_numpy(be, kind, e):
    """Rotations, angular velocities and accelerations; key times in a unit the spline is
    computed in as given, and far from it (scaled by ``2^e``, the spline by ``2^-e``)."""
    keys = Rotation.from_quat(_keys(kind))
    times = np.ldexp(TIMES, e)
    queries = np.ldexp(np.concatenate([np.linspace(0.0, 7.0, 29), ON_KEYS]).reshape(5, 7), e)
    spline = RotationSpline(times, keys)
    refs = [spline(queries).as_quat(), spline(queries, 1), spline(queries, 2)]
    tensor_keys = Rotation.from_quat(be.put(keys.as_quat()))
    for t in (times, be.put(times)):
        ours = RotationSpline(t, tensor_keys)
        got = _native(be, ours(be.put(queries)).as_quat(), refs[0])
        assert _angle_eps(got, refs[0]) <= SPLINE_BUDGET
        for order in (1, 2):
            got = _native(be, ours(be.put(queries), order), refs[order])
            scale = float(np.max(np.abs(refs[1]))) ** order  # (rad per time unit)^order
            assert _rate_eps(got, refs[order], scale) <= SPLINE_BUDGET, order


def test_rotation_spline_eager_errors_like_numpy(be):
    """Queries outside the key times; keys whose rates' iteration diverges; intervals too
    unequal to represent: numpy's ValueErrors, word for word."""
    rng = np.random.default_rng(11)
    cases = [(TIMES, Rotation.random(6, rng=rng), np.array([7.5])),
             (np.array([0.0, 2.0**-10, 1.0, 2.0]), Rotation.random(4, rng=rng), None),
             (np.array([0.0, 2.0**-700, 1.0, 2.0]), Rotation.random(4, rng=rng), None)]  # fmt: skip
    for times, keys, query in cases:
        with pytest.raises(ValueError) as numpy_error:
            RotationSpline(times, keys)(query) if query is not None else RotationSpline(times, keys)
        tensor_keys = Rotation.from_quat(be.put(keys.as_quat()))
        with pytest.raises(ValueError) as ours:
            RotationSpline(be.put(times), tensor_keys)(be.put(query)) if query is not None else \
                RotationSpline(be.put(times), tensor_keys)  # fmt: skip
        assert str(ours.value) == str(numpy_error.value)


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed: pip install -e '.[jax]'")
def test_rotation_spline_under_jax_jit():
    """Compiled from key quaternions to rotations and rates: numpy's values; NaN for keys
    whose iteration does not converge (traced values cannot raise)."""
    import jax
    import jax.numpy as jnp

    get("jax")
    keys = _keys("random")
    spline = RotationSpline(TIMES, Rotation.from_quat(keys))

    @jax.jit
    def curve(q, times, t):
        s = RotationSpline(times, Rotation.from_quat(q))
        return s(t).as_quat(), s(t, 1), s(t, 2)

    got = [np.asarray(g) for g in curve(jnp.asarray(keys), jnp.asarray(TIMES), jnp.asarray(BETWEEN))]
    assert _angle_eps(got[0], spline(BETWEEN).as_quat()) <= SPLINE_BUDGET
    for order in (1, 2):
        scale = float(np.max(np.abs(spline(BETWEEN, 1)))) ** order
        assert _rate_eps(got[order], spline(BETWEEN, order), scale) <= SPLINE_BUDGET
    diverging = np.array([0.0, 2.0**-10, 1.0, 2.0])
    q4 = Rotation.random(4, rng=np.random.default_rng(11)).as_quat()
    out = curve(jnp.asarray(q4), jnp.asarray(diverging), jnp.asarray([0.5]))
    assert all(np.isnan(np.asarray(o)).all() for o in out)


def _spline(keys, t, order=0):
    return F.spline_keys(keys, F.spline_coefficients(keys, TIMES), TIMES, t, order)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("queries", [BETWEEN, ON_KEYS], ids=["between keys", "on keys"])
def test_rotation_spline_gradcheck(kind, queries):
    """In the keys and the query times (the curve is C2: on keys too), for the rotations
    and the angular velocities."""
    torch = _torch()
    for order in (0, 1):
        _gradcheck(torch, lambda q, t: _spline(q, t, order), _keys(kind), queries)


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed: pip install -e '.[jax]'")
@pytest.mark.parametrize("kind", KINDS)
def test_rotation_spline_jax_grad_against_numpy_differences(kind):
    """``jax.grad`` of a scalar of the curve against central differences of the numpy
    path (keys normalised first, as for Squad), in the keys and in the queries, between
    keys and on them."""
    import jax
    import jax.numpy as jnp

    get("jax")
    keys = _keys(kind)
    queries = np.concatenate([BETWEEN, ON_KEYS])
    weights = np.random.default_rng(4).standard_normal((len(queries), 4))

    def loss(q, t):
        return (_spline(F.quat_normalize(q), t) * weights).sum()

    g_keys, g_t = (np.asarray(g) for g in jax.grad(loss, argnums=(0, 1))(jnp.asarray(keys), jnp.asarray(queries)))
    assert np.allclose(g_keys, _differences(lambda q: loss(q, queries), keys), rtol=0, atol=FD_TOL)
    assert np.allclose(g_t, _differences(lambda t: loss(keys, t), queries), rtol=0, atol=FD_TOL)


# -- poses: PoseSlerp and pose_slerp ---------------------------------------------------------

PATHS = ["decoupled", "screw"]


def _poses() -> tuple[np.ndarray, np.ndarray]:
    return _keys("random"), np.random.default_rng(2).standard_normal((6, 3))


def _translation_eps(got: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(got - ref))) / (float(np.max(np.abs(ref))) * EPS64)


@pytest.mark.parametrize("path", PATHS)
def test_pose_slerp_matches_numpy(be, path):
    """Rotations (as rotations: on a key the two paths may take the segments on either
    side of it, ``q`` and ``-q``) and translations, extrapolated beyond the keys too."""
    from orientation import RigidTransform
    from orientation.pose import PoseSlerp, pose_slerp

    q, t = _poses()
    queries = np.concatenate([np.linspace(-1.0, 8.0, 23), ON_KEYS])
    poses = RigidTransform.from_components(t, Rotation.from_quat(q))
    ref = PoseSlerp(TIMES, poses, path=path, extrapolate=True)(queries)
    tensor_poses = RigidTransform.from_components(be.put(t), Rotation.from_quat(be.put(q)))
    for times in (TIMES, be.put(TIMES)):
        got = PoseSlerp(times, tensor_poses, path=path, extrapolate=True)(be.put(queries))
        assert _angle_eps(_native(be, got.rotation.as_quat(), ref.rotation.as_quat()), ref.rotation.as_quat()) <= BUDGET
        assert _translation_eps(_native(be, got.translation, ref.translation), ref.translation) <= 4 * BUDGET
    s = np.array([0.0, 0.2, 0.7, 1.0])
    ref = pose_slerp(poses[0], poses[3], s, path=path)
    got = pose_slerp(tensor_poses[0], tensor_poses[3], be.put(s), path=path)
    assert _angle_eps(_native(be, got.rotation.as_quat(), ref.rotation.as_quat()), ref.rotation.as_quat()) <= BUDGET
    assert _translation_eps(_native(be, got.translation, ref.translation), ref.translation) <= BUDGET
    with pytest.raises(ValueError) as numpy_error:
        PoseSlerp(TIMES, poses, path=path)(np.array([7.5]))
    with pytest.raises(ValueError) as ours:
        PoseSlerp(TIMES, tensor_poses, path=path)(be.put(np.array([7.5])))
    assert str(ours.value) == str(numpy_error.value)


def _pose_curve(q, t, x, path):
    oq, ot = F.pose_slerp_keys(q, t, TIMES, x, path)
    return oq, ot


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("queries", [BETWEEN, ON_KEYS], ids=["between keys", "on keys"])
def test_pose_slerp_gradcheck(path, queries):
    """In the key rotations and translations (queries between and on keys), and in the
    queries between keys."""
    torch = _torch()
    q, t = _poses()
    x = torch.tensor(queries)
    _gradcheck(torch, lambda q, t: _pose_curve(q, t, x, path), q, t)
    if queries is BETWEEN:
        _gradcheck(torch, lambda x: _pose_curve(torch.tensor(q), torch.tensor(t), x, path), queries)


@pytest.mark.skipif(not available("jax"), reason="jax (and array_api_compat) not installed: pip install -e '.[jax]'")
@pytest.mark.parametrize("path", PATHS)
def test_pose_slerp_jax_grad_against_numpy_differences(path):
    import jax
    import jax.numpy as jnp

    get("jax")
    q, t = _poses()
    rng = np.random.default_rng(6)
    wq, wt = rng.standard_normal((len(BETWEEN), 4)), rng.standard_normal((len(BETWEEN), 3))

    def loss(q, t, x):  # rotations as matrices: the sign of q on keys does not enter
        oq, ot = _pose_curve(F.quat_normalize(q), t, x, path)
        return (F.matrix_from_quat(oq)[..., 0, :] * wq[..., :3]).sum() + (ot * wt).sum()

    grads = jax.grad(loss, argnums=(0, 1, 2))
    for x in (BETWEEN, ON_KEYS):
        gq, gt, gx = (np.asarray(g) for g in grads(jnp.asarray(q), jnp.asarray(t), jnp.asarray(x)))
        assert np.allclose(gq, _differences(lambda v: loss(v, t, x), q), rtol=0, atol=FD_TOL)
        assert np.allclose(gt, _differences(lambda v: loss(q, v, x), t), rtol=0, atol=FD_TOL)
        if x is BETWEEN:
            assert np.allclose(gx, _differences(lambda v: loss(q, t, v), x), rtol=0, atol=FD_TOL)


def test_no_host_copy():
    """Building and evaluating every key-frame curve on a tensor type that refuses
    conversion to numpy and to lists: nothing leaves the device but single numbers."""
    torch = _torch()
    from orientation import RigidTransform
    from orientation.pose import PoseSlerp

    from .backends import no_host

    keys = Rotation.from_quat(no_host(_keys("random")))
    times, queries = no_host(TIMES), no_host(BETWEEN)
    for curve in (Squad(times, keys), RotationSpline(times, keys)):
        assert isinstance(curve(queries).as_quat(), torch.Tensor)
    assert isinstance(RotationSpline(times, keys)(queries, 2), torch.Tensor)
    poses = RigidTransform.from_components(no_host(_poses()[1]), keys)
    assert isinstance(PoseSlerp(times, poses, path="screw")(queries).translation, torch.Tensor)


# -- curves built from numpy, queried at arrays of another library ------------------------------


def _numpy_curves() -> dict[str, object]:
    from orientation import RigidTransform, Slerp
    from orientation.pose import PoseSlerp

    keys = Rotation.from_quat(_keys("random"))
    poses = RigidTransform.from_components(_poses()[1], keys)
    return {
        "Slerp": Slerp(TIMES, keys), "Squad": Squad(TIMES, keys), "RotationSpline": RotationSpline(TIMES, keys),
        "PoseSlerp decoupled": PoseSlerp(TIMES, poses), "PoseSlerp screw": PoseSlerp(TIMES, poses, path="screw"),
    }  # fmt: skip


def _values(x):
    """A curve's result as arrays: a rotation's quaternions, a pose's quaternion and translation."""
    from orientation import RigidTransform

    if isinstance(x, RigidTransform):
        return [x.rotation.as_quat(), x.translation]
    return [x.as_quat()] if isinstance(x, Rotation) else [x]


@pytest.mark.parametrize("name", list(_numpy_curves()))
def test_a_numpy_curve_at_queries_of_another_library_answers_in_that_library(be, name):
    """As PoseSpline does: float64 results in the queries' library, the numpy curve's values
    (the same formulas on the same key data), and, on torch, gradients in the queries."""
    curve = _numpy_curves()[name]
    for queries in (BETWEEN, ON_KEYS, BETWEEN.reshape(2, 3)):
        for dtype in (np.float64, np.float32):  # float32 times are taken as the float64 numbers they are
            want = _values(curve(queries.astype(dtype).astype(np.float64)))
            got = _values(curve(be.put(queries.astype(dtype))))
            for g, w in zip(got, want):
                assert be.is_native(g) and be.get(g).dtype == np.float64 and be.get(g).shape == w.shape
            assert _angle_eps(be.get(got[0]), want[0]) <= BUDGET
            if len(want) > 1:
                assert _translation_eps(be.get(got[1]), want[1]) <= BUDGET
    if name == "RotationSpline":
        for order in (1, 2):
            rates = curve(be.put(BETWEEN), order)
            assert be.is_native(rates) and np.allclose(be.get(rates), curve(BETWEEN, order), rtol=0, atol=64 * EPS64)
    if be.name == "torch":
        import torch

        t = torch.tensor(BETWEEN, requires_grad=True)
        _values(curve(t))[0].sum().backward()
        step = 1e-6
        fd = (np.sum(_values(curve(BETWEEN + step))[0], axis=-1) - np.sum(_values(curve(BETWEEN - step))[0], axis=-1))
        assert np.allclose(t.grad.numpy(), fd / (2 * step), rtol=0, atol=1e-6)
