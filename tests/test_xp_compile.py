"""``torch.compile(f, fullgraph=True)`` of the tensor functions beyond the conversions
(those are in tests/test_xp_transforms.py): calculus on SO(3) and SE(3), the key-frame
interpolators and the pose interpolators, the means and alignments, Davenport angles and
distances. ``fullgraph=True`` raises at the first graph break, so each test asserts that
the function traces into one graph; the ``"eager"`` backend runs that graph's torch
calls as they are, so the compiled result has the eager call's bits (``torch.equal``).

Inputs are float64 from fixed seeds with the edge cases of every rotation function: the
identity and half turns (about an axis and about the diagonal). Invalid input raises
when eager and gives NaN when compiled (the rule of :mod:`orientation.xp`)."""

from __future__ import annotations

import contextlib
import math

import numpy as np
import pytest

import orientation
from orientation import (
    OrientationWarning, PoseSlerp, PoseSpline, RigidTransform, Rotation, RotationSpline, Slerp, Squad,
)
from orientation import functional as F

from .backends import available

pytestmark = pytest.mark.skipif(
    not available("torch"), reason="torch (and array_api_compat) not installed: pip install -e '.[torch]'"
)

_DIAGONAL = np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0)


def _rotvecs() -> np.ndarray:
    """Rotation vectors ``(7, 3)``: five random ones, zero (the identity) and a half turn
    about the diagonal."""
    v = np.random.default_rng(11).standard_normal((5, 3))
    return np.concatenate([v, np.zeros((1, 3)), math.pi * _DIAGONAL[None, :]])


def _quats() -> np.ndarray:
    """Unit quaternions ``(8, 4)``, scalar first: five random ones (a ``w < 0`` among
    them), the identity, half turns about x and about the diagonal."""
    q = np.random.default_rng(12).standard_normal((5, 4))
    q[1] *= np.sign(q[1, 0]) * -1.0
    q = np.concatenate([q / np.linalg.norm(q, axis=-1, keepdims=True), [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]],
                        np.concatenate([[0.0], _DIAGONAL])[None, :]])  # fmt: skip
    return q


def _twists() -> np.ndarray:
    """Twists ``(7, 6)``, rotation vector first: those of :func:`_rotvecs` with random
    translation parts."""
    return np.concatenate([_rotvecs(), np.random.default_rng(13).standard_normal((7, 3))], axis=-1)


@pytest.fixture(autouse=True)
def fresh_dynamo():
    """torch ready to compile, with a fresh Dynamo cache for each test (the functions compiled here share
    code objects across parameters: no recompile limit is reached)."""
    import torch

    orientation.xp.prepare_torch()  # done by the first eager tensor, or by importing torch first
    torch._dynamo.reset()
    yield
    torch._dynamo.reset()


def _t(a):
    import torch

    return torch.as_tensor(np.asarray(a, dtype=np.float64))


def _leaves(out):
    import torch

    leaves = torch.utils._pytree.tree_leaves(out)
    assert leaves and all(isinstance(x, torch.Tensor) for x in leaves), [type(x) for x in leaves]
    return leaves


def _same(f, *args, finite: bool = True):
    """``f(*args)`` compiled in one graph equals ``f(*args)`` bit for bit (every tensor it
    returns, in a nest of tuples); the results are finite unless ``finite=False``."""
    import torch

    got = torch.compile(f, fullgraph=True, backend="eager")(*args)
    ref = f(*args)
    for a, b in zip(_leaves(got), _leaves(ref), strict=True):
        assert a.dtype == b.dtype and a.shape == b.shape
        if not finite and b.is_floating_point():  # NaN where eager has NaN, the same bits elsewhere
            assert torch.equal(a.isnan(), b.isnan()), (a, b)
            a, b = a[~b.isnan()], b[~b.isnan()]
        assert torch.equal(a, b), (a, b)
        if finite and b.is_floating_point():
            assert bool(torch.isfinite(b).all()), b
    return got


# -- calculus ----------------------------------------------------------------------------------

SO3_JACOBIANS = ["left_jacobian", "right_jacobian", "left_jacobian_inv", "right_jacobian_inv"]
SE3_JACOBIANS = ["se3_left_jacobian", "se3_right_jacobian", "se3_left_jacobian_inv", "se3_right_jacobian_inv"]


def test_hat_vee():
    v = _t(_rotvecs())
    out = _same(lambda v: (F.hat(v), F.vee(F.hat(v)), F.vee(F.hat(v) @ F.hat(v.flip(0)))), v)
    assert F.vee(out[0]).equal(v)


@pytest.mark.parametrize("name", SO3_JACOBIANS)
def test_so3_jacobian(name):
    f = getattr(F, name)
    out = _same(f, _t(_rotvecs()))
    assert np.array_equal(out[5].numpy(), np.eye(3))  # the identity's
    assert np.allclose(out.numpy(), f(_rotvecs()), rtol=0.0, atol=64 * np.finfo(np.float64).eps)


@pytest.mark.parametrize("name", SE3_JACOBIANS)
def test_se3_jacobian(name):
    f = getattr(F, name)
    out = _same(f, _t(_twists()))
    assert np.allclose(out.numpy(), f(_twists()), rtol=0.0, atol=64 * np.finfo(np.float64).eps)


def test_se3_hat_vee_adjoint():
    xi, q, t = _t(_twists()), _t(_quats()[:7]), _t(_twists()[:, 3:])
    _same(lambda xi, q, t: (F.se3_hat(xi), F.se3_vee(F.se3_hat(xi)), F.se3_adjoint(q, t), F.se3_adjoint(q[:1], t)),
          xi, q, t)  # fmt: skip


@pytest.mark.parametrize("frame", ["body", "world"])
def test_integrate_series_and_euler_rates(frame):
    """6 steps (one of no rotation; a plain-number and a tensor time step), and both
    Euler-rate maps (one rotation at gimbal lock: NaN there, as eager, without a count)."""
    q, w = _t(_quats()[:2]), _t(np.concatenate([_rotvecs()[:5, None], _rotvecs()[5:6, None]]).repeat(2, axis=1))
    dt = _t(np.linspace(0.1, 0.6, 6)[:, None])
    _same(lambda q, w, dt: (F.integrate_series(q, w, 0.25, frame), F.integrate_series(q, w, dt, frame)), q, w, dt)
    # a plain-number time step that changes: traced (as a symbolic float) from the second value on
    for h in (0.25, 0.3, 0.35):
        _same(lambda q, w, h: F.integrate_series(q, w, h, frame), q, w, h)
    a = _t(np.concatenate([_rotvecs()[:5], [[0.3, math.pi / 2, 0.1]]]))
    r = _t(_rotvecs()[1:7])
    out = _same(lambda a, r: (F.angular_velocity_from_euler_rates(a, r, "ZYX", frame=frame),
                              F.euler_rates_from_angular_velocity(a, r, "ZYX", frame=frame, gimbal="ignore")),
                a, r, finite=False)  # fmt: skip
    assert bool(out[0].isfinite().all()) and bool(out[1][5].isnan().all()) and bool(out[1][:5].isfinite().all())


# -- interpolators -----------------------------------------------------------------------------

_KEY_TIMES = np.array([0.0, 0.5, 2.0, 2.5, 4.0, 7.0, 7.5, 9.0])
_QUERIES = np.array([[0.0, 0.1, 0.5, 0.93, 2.2, 2.5], [3.1, 5.5, 6.9, 7.0, 8.2, 9.0]])  # on keys and between


def _keys() -> np.ndarray:
    """The quaternions of :func:`_quats` as eight key rotations (the identity and two half
    turns among them)."""
    return _quats()


TIMES = ["tensor", "numpy"]
"""Key times as a tensor argument, or numpy ones in the compiled function (which it
traces as a tensor), beside tensor keys."""


def _times(kind: str):
    return _t(_KEY_TIMES) if kind == "tensor" else None


def _key_times(given):
    return _KEY_TIMES if given is None else given


@pytest.mark.parametrize("times", TIMES)
@pytest.mark.parametrize("cls", [Slerp, Squad])
def test_slerp_squad(cls, times):
    f = lambda q, times, x: cls(_key_times(times), Rotation.from_quat(q))(x).as_quat()  # noqa: E731
    _same(f, _t(_keys()), _times(times), _t(_QUERIES))


@pytest.mark.parametrize("times", TIMES)
def test_rotation_spline(times):
    """Construction (100 iterations unrolled when traced: about 6 s to compile) and the
    rotations, angular velocities and accelerations at tensor times."""

    def f(q, times, x):
        s = RotationSpline(_key_times(times), Rotation.from_quat(q))
        return s(x).as_quat(), s(x, 1), s(x, 2)

    _same(f, _t(_keys()), _times(times), _t(_QUERIES))


def _poses(q, t):
    return RigidTransform.from_components(t, Rotation.from_quat(q))


@pytest.mark.parametrize("times", TIMES)
@pytest.mark.parametrize("path", ["decoupled", "screw"])
def test_pose_slerp(path, times):
    f = lambda q, t, times, x: PoseSlerp(_key_times(times), _poses(q, t), path=path)(x).as_matrix()  # noqa: E731
    _same(f, _t(_keys()), _t(_twists()[:, 3:].tolist() + [[0.5, -2.0, 1.0]]), _times(times), _t(_QUERIES))


def test_pose_spline():
    """Construction (the rotation spline's iterations: about 6 s to compile) and the poses
    and the twists and their rates in each frame at tensor times."""

    def f(q, t, times, x):
        s = PoseSpline(times, _poses(q, t))
        return s(x).as_matrix(), s(x, 1), s(x, 2), s(x, 1, frame="spatial"), s(x, 2, frame="world")

    _same(f, _t(_keys()), _t(_twists()[:, 3:].tolist() + [[0.5, -2.0, 1.0]]), _t(_KEY_TIMES), _t(_QUERIES))


# -- statistics --------------------------------------------------------------------------------


def _sets() -> np.ndarray:
    """Quaternions ``(2, 8, 4)``: the eight of :func:`_quats` and eight near one rotation."""
    spread = Rotation.from_rotvec(0.3 * np.random.default_rng(14).standard_normal((8, 3)))
    near = spread * Rotation.from_quat(_quats()[0])
    return np.stack([_quats(), near.as_quat()])


def _weights() -> np.ndarray:
    return np.random.default_rng(15).uniform(0.1, 2.0, (2, 8))


def test_chordal_mean():
    def f(q, w):
        r = Rotation.from_quat(q)
        m, info = r.mean(w, axis=-1, return_info=True)
        return m.as_quat(), info.gap, r.mean().as_quat(), r[1].mean(w[1]).as_quat(), r.mean(axis=0).as_quat()

    _same(f, _t(_sets()), _t(_weights()))


@pytest.mark.parametrize("method", ["geodesic", "median"])
def test_iterative_mean(method):
    """The refinement as one ``torch.while_loop`` body (the default 64 steps unrolled took
    about 20 s to compile with this backend, 690 s with inductor's), converged sets held
    and stopping where the eager call stops: its iterates, counts and convergence
    flags, and its gradient."""

    def f(q, w):
        m, info = Rotation.from_quat(q).mean(w, axis=-1, method=method, return_info=True)
        return m.as_quat(), info.gap, info.iterations, info.converged

    out = _same(f, _t(_sets()), _t(_weights()))
    if method == "geodesic":  # Gauss-Newton converges within a few steps
        assert bool(out[3].all()) and int(out[2].max()) < 16
    else:  # Weiszfeld's steps shrink linearly
        assert int(out[2].max()) > 32
    import torch

    def loss(q, w):
        return torch.sum(f(q, w)[0] * torch.arange(4.0, dtype=q.dtype))

    q = _t(_sets()).requires_grad_(True)
    want = torch.autograd.grad(loss(q, _t(_weights())), q)[0]
    got = torch.autograd.grad(torch.compile(loss, fullgraph=True, backend="eager")(q, _t(_weights())), q)[0]
    assert torch.equal(got, want)


def test_align_vectors():
    b = np.random.default_rng(16).standard_normal((4, 6, 3))
    q = _quats()[[0, 5, 6, 7]]  # a random rotation, the identity, two half turns
    a = Rotation.from_quat(q[:, None, :]).apply(b) + 1e-3 * np.random.default_rng(17).standard_normal((4, 6, 3))
    w = np.random.default_rng(18).uniform(0.5, 1.5, (4, 6))

    def f(a, b, w):
        r, rms, sensitivity = Rotation.align_vectors(a, b, w, return_sensitivity=True)
        return r.as_quat(), rms, sensitivity, Rotation.align_vectors(a[0], b[0])[0].as_quat()

    _same(f, _t(a), _t(b), _t(w))


@pytest.mark.parametrize("scale", [False, True])
def test_align_points(scale):
    b = np.random.default_rng(19).standard_normal((4, 6, 3))
    truth = RigidTransform.from_components(np.random.default_rng(20).standard_normal((4, 1, 3)),
                                           Rotation.from_quat(_quats()[[0, 5, 6, 7], None, :]))  # fmt: skip
    a = truth.apply(1.5 * b) + 1e-3 * np.random.default_rng(21).standard_normal((4, 6, 3))

    def f(a, b):
        pose, *rest = RigidTransform.align_points(a, b, scale=scale)
        return (pose.as_matrix(), *rest)

    _same(f, _t(a), _t(b))


def test_pose_mean():
    t = np.random.default_rng(22).standard_normal((2, 8, 3))

    def f(q, t, w):
        p = _poses(q, t)
        return p.mean().as_matrix(), p.mean(w, axis=-1).as_matrix()

    _same(f, _t(_sets()), _t(t), _t(_weights()))


# -- Davenport angles, distances ---------------------------------------------------------------

_AXES = {
    "zyx": np.eye(3)[[2, 1, 0]],
    "xyx": np.eye(3)[[0, 1, 0]],
    "oblique": np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 1.0]]) / np.array([[1.0], [1.0], [math.sqrt(2)]]),
}


@pytest.mark.parametrize("kind", ["intrinsic", "extrinsic"])
@pytest.mark.parametrize("axes", list(_AXES))
def test_davenport(axes, kind):
    """Angles to quaternions and back, the axes a tensor and a numpy array (fixed when traced)."""
    n = _AXES[axes]
    angles = np.concatenate([np.random.default_rng(23).uniform(-1.5, 1.5, (5, 3)), np.zeros((1, 3))])

    def f(angles, q, axes):
        r = Rotation.from_quat(q)
        return (Rotation.from_davenport(axes, kind, angles).as_quat(), r.as_davenport(axes, kind, gimbal="ignore"),
                Rotation.from_davenport(n, kind, angles).as_quat(), r.as_davenport(n, kind))  # fmt: skip

    # the identity and the half turn about x are at the lock of x-y-x axes: the eager call
    # warns, the compiled one cannot read the count
    locked = pytest.warns(OrientationWarning, match="2 of 8 rotations") if axes == "xyx" else contextlib.nullcontext()
    with locked:
        _same(f, _t(angles), _t(_quats()), _t(n))


@pytest.mark.parametrize("metric", ["geodesic", "chordal_quaternion", "chordal_matrix"])
def test_distance(metric):
    p, q = _t(_quats()), _t(_quats()[::-1].copy())

    def f(p, q):
        return F.distance(p, q, metric), Rotation.from_quat(p).distance(Rotation.from_quat(q), metric)

    out = _same(f, p, q)
    assert np.allclose(out[0].numpy(), F.distance(p.numpy(), q.numpy(), metric), rtol=8 * np.finfo(np.float64).eps,
                       atol=8 * np.finfo(np.float64).eps)  # fmt: skip


def test_pose_distances():
    q, t = _t(_quats()), _t(np.random.default_rng(24).standard_normal((8, 3)))

    def f(q, t):
        a, b = _poses(q, t), _poses(q.flip(0), t.flip(0))
        return a.angle_to(b), a.translation_distance(b), a.distance(b, 0.7), a.approx_equal(b)

    _same(f, q, t)


# -- invalid input: eager raises, compiled gives NaN ------------------------------------------


def _bad_cases():
    """``(f, args, the eager error, where the compiled result is NaN)`` (finite elsewhere)."""
    bad_v = _rotvecs()
    bad_v[2] = np.nan
    bad_xi = _twists()
    bad_xi[3, 4] = np.inf
    times = _KEY_TIMES.copy()
    times[3] = times[2]  # not strictly increasing
    w = _weights()
    w[0, 2] = -1.0
    oblique = np.array([[1.0, 0.0, 0.0], [0.5, 1.0, 0.0], [0.0, 0.0, 1.0]])  # numpy, traced as a tensor when compiled

    def slerp(q, times, x):
        return Slerp(times, Rotation.from_quat(q))(x).as_quat()

    return {
        "left_jacobian": (F.left_jacobian, (bad_v,), "expected finite rotation vectors", 2),
        "se3_left_jacobian_inv": (F.se3_left_jacobian_inv, (bad_xi,), "expected finite twists", 3),
        "slerp": (slerp, (_keys(), times, _QUERIES), "expected strictly increasing key times", ...),
        "slerp_numpy_times": (lambda q, x: slerp(q, times, x), (_keys(), _QUERIES),
                              "expected strictly increasing key times", ...),
        "slerp_outside": (slerp, (_keys(), _KEY_TIMES, _QUERIES + 1.0), "expected times within the key times",
                          (1, slice(4, 6))),  # 9.2 and 10.0
        "mean": (lambda q, w: Rotation.from_quat(q).mean(w, axis=-1).as_quat(), (_sets(), w),
                 "expected finite nonnegative weights", 0),
        "davenport_axes": (lambda angles: Rotation.from_davenport(oblique, "extrinsic", angles).as_quat(),
                           (_rotvecs(),), "expected Davenport axes with the second orthogonal", ...),
    }  # fmt: skip


@pytest.mark.parametrize("name", list(_bad_cases()))
def test_invalid_input(name):
    import torch

    f, args, message, nan_at = _bad_cases()[name]
    args = tuple(_t(a) for a in args)
    with pytest.raises(ValueError, match=message):
        f(*args)
    out = torch.compile(f, fullgraph=True, backend="eager")(*args)
    expected = torch.zeros(out.shape, dtype=torch.bool)
    expected[nan_at] = True
    assert bool(torch.isnan(out[expected]).all()) and bool(torch.isfinite(out[~expected]).all())


def test_from_matrix_gradient_with_the_default_compiler():
    """``Rotation.from_matrix`` differentiated under inductor (the default compiler),
    where the projection sits in a ``torch.cond`` branch: the two branches' derivatives
    in the matrices have the same strides (the entries are read as views in the branch),
    and the gradient is the eager one, for a batch of rotations (the branch not taken)
    and for one with a matrix to project (taken)."""
    import torch

    m = torch.as_tensor(Rotation.from_quat(_quats()).as_matrix())
    bent = m.clone()
    bent[2, 0, 1] += 1e-3

    def loss(m):
        return torch.sum(Rotation.from_matrix(m).as_quat() * torch.arange(1.0, 5.0, dtype=m.dtype))

    compiled = torch.compile(loss, fullgraph=True)
    for x in (m, bent):
        want = torch.autograd.grad(loss(x.requires_grad_(True)), x)[0]
        got = torch.autograd.grad(compiled(x), x)[0]
        assert got.shape == want.shape and bool(torch.isfinite(got).all())
        assert float((got - want).abs().max()) <= 1e-9 * float(want.abs().max()), (got - want).abs().max()
