"""Rotation: construction, export, group axioms, batch behaviour and bad input."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation as SciRotation

from orientation import OrientationWarning, Quaternion, Rotation, orthonormality_residual, orthonormalize

from .conftest import EPS32, EPS64, orthonormality_error, unit_norm_error

SHAPES = [(), (1,), (3, 1, 2)]


def angle_between(a: Rotation, b: Rotation) -> np.ndarray:
    return np.asarray(a.angle_to(b))


def sample(shape, seed):
    """Uniform rotations mixed with near-identity and near-half-turn ones."""
    g = np.random.default_rng(seed)
    q = g.standard_normal(shape + (4,))
    flat = q.reshape(-1, 4)
    flat[::3, 1:] *= 1e-9  # near identity
    flat[1::3, 0] *= 1e-9  # near a half turn
    return Rotation.from_quat(q)


seeds = st.integers(0, 2**32 - 1)


# -- group axioms (hypothesis, over batch shapes and both kernel paths) ----------------


@pytest.mark.parametrize("shape", SHAPES)
@given(seed=seeds)
def test_associative(shape, seed):
    a, b, c = sample(shape, seed), sample(shape, seed + 1), sample(shape, seed + 2)
    assert np.all(angle_between((a * b) * c, a * (b * c)) <= 8 * EPS64)


@pytest.mark.parametrize("shape", SHAPES)
@given(seed=seeds)
def test_identity_and_inverse(shape, seed):
    a = sample(shape, seed)
    e = Rotation.identity(shape)
    assert np.all((a * e) == a) and np.all((e * a) == a)
    assert np.all(np.asarray((a * a.inv()).magnitude()) <= 4 * EPS64)
    assert np.all(np.asarray((a.inv() * a).magnitude()) <= 4 * EPS64)


@pytest.mark.parametrize("shape", SHAPES)
@given(seed=seeds)
def test_apply_matches_matrix(shape, seed):
    a = sample(shape, seed)
    v = np.random.default_rng(seed).standard_normal(shape + (3,))
    expected = np.einsum("...ij,...j->...i", a.as_matrix(), v)
    assert np.allclose(a.apply(v), expected, rtol=0, atol=16 * EPS64 * np.abs(v).max())
    assert np.allclose(a.apply(a.apply(v), inverse=True), v, rtol=0, atol=16 * EPS64 * np.abs(v).max())


@pytest.mark.parametrize("shape", SHAPES)
@given(seed=seeds)
def test_compose_matches_matrix_product(shape, seed):
    a, b = sample(shape, seed), sample(shape, seed + 7)
    assert np.allclose((a * b).as_matrix(), a.as_matrix() @ b.as_matrix(), rtol=0, atol=16 * EPS64)
    assert np.all((a @ b) == (a * b))


def test_group_axioms_under_both_kernel_paths(jit):
    a, b, c = sample((5, 2), 1), sample((5, 2), 2), sample((5, 2), 3)
    assert np.all(angle_between((a * b) * c, a * (b * c)) <= 8 * EPS64)
    assert np.all(np.asarray((a * a.inv()).magnitude()) <= 4 * EPS64)
    v = np.ones((5, 2, 3))
    assert np.allclose(a.apply(v), np.einsum("...ij,...j->...i", a.as_matrix(), v), atol=16 * EPS64)


# -- behaviour matches scipy --------------------------------------------------------


@pytest.mark.parametrize("shape", [(), (7,)])
def test_conversions_agree_with_scipy(shape, jit):
    r = sample(shape, 3)
    s = SciRotation.from_quat(r.as_quat(scalar_first=False))
    assert np.allclose(r.as_matrix(), s.as_matrix(), atol=8 * EPS64)
    assert np.allclose(r.as_rotvec(), s.as_rotvec(), atol=16 * EPS64)
    assert np.allclose(r.as_mrp(), s.as_mrp(), atol=16 * EPS64)
    assert np.allclose(r.magnitude(), s.magnitude(), atol=8 * EPS64)
    assert np.allclose(r.as_quat(canonical=True), s.as_quat(canonical=True, scalar_first=True), atol=4 * EPS64)
    assert np.allclose(r.as_rotvec(degrees=True), s.as_rotvec(degrees=True), atol=1e3 * EPS64)
    m = s.as_matrix()
    assert np.all(angle_between(Rotation.from_matrix(m), r) <= 8 * EPS64)
    v = np.arange(3.0) + 1
    assert np.allclose(r.apply(v), s.apply(v), atol=16 * EPS64)


def test_composition_order_is_matrix_order():
    rz = Rotation.from_axis_angle([0, 0, 1], np.pi / 2)
    rx = Rotation.from_axis_angle([1, 0, 0], np.pi / 2)
    # (rz * rx) applies rx first: x stays x under rx, then rz takes x to y
    assert np.allclose((rz * rx).apply([1.0, 0, 0]), [0, 1, 0], atol=4 * EPS64)
    assert np.allclose(rz.apply([1.0, 0, 0]), [0, 1, 0], atol=4 * EPS64)  # active, counter-clockwise


def test_layouts():
    r = Rotation.from_quat([0.5, 0.5, 0.5, 0.5])  # w first
    assert np.array_equal(r.as_quat(), [0.5, 0.5, 0.5, 0.5])
    s = Rotation.from_quat([1.0, 0, 0, 0], scalar_first=False)  # x, y, z, w: half turn about x
    assert np.array_equal(s.as_quat(), [0.0, 1, 0, 0])
    assert np.array_equal(s.as_quat(scalar_first=False), [1.0, 0, 0, 0])
    neg = Rotation.from_quat([-1.0, 0, 0, 0])
    assert neg == Rotation.identity()
    assert np.array_equal(neg.as_quat(canonical=True), [1.0, 0, 0, 0])
    assert np.array_equal(Rotation.from_quat([0.0, 0, -1, 0]).as_quat(canonical=True), [0.0, 0, 1, 0])


def test_identity_exports():
    e = Rotation.identity()
    assert np.array_equal(e.as_matrix(), np.eye(3))
    assert np.array_equal(e.as_rotvec(), np.zeros(3))
    assert np.array_equal(e.as_mrp(), np.zeros(3))
    axis, angle = e.as_axis_angle()
    assert np.array_equal(axis, [1.0, 0, 0]) and angle == 0.0
    assert e.magnitude() == 0.0


def test_axis_angle_and_degrees():
    r = Rotation.from_axis_angle([0, 0, 2.0], 90, degrees=True)
    assert np.allclose(r.as_matrix(), [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=4 * EPS64)
    axis, angle = r.as_axis_angle(degrees=True)
    assert np.allclose(axis, [0, 0, 1]) and abs(angle - 90) <= 64 * EPS64
    assert np.allclose(Rotation.from_rotvec([0, 0, 90], degrees=True).as_rotvec(), [0, 0, np.pi / 2], atol=4 * EPS64)
    # an angle beyond pi is reported as the equivalent one in [0, pi] about the opposite axis
    axis, angle = Rotation.from_axis_angle([0, 0, 1], 1.5 * np.pi).as_axis_angle()
    assert np.allclose(axis, [0, 0, -1]) and abs(angle - 0.5 * np.pi) <= 4 * EPS64


def test_random_is_uniform_enough():
    r = Rotation.random(20000, rng=5)
    # the rotation angle of a uniform rotation has density (1 - cos t) / pi on [0, pi]: mean pi/2 + 2/pi
    assert abs(float(np.mean(r.magnitude())) - (np.pi / 2 + 2 / np.pi)) < 0.02
    assert abs(float(np.mean(r.as_matrix()[:, 0, 0]))) < 0.02
    assert Rotation.random((2, 3), rng=1) .shape == (2, 3)
    assert Rotation.random(rng=np.random.default_rng(3)) == Rotation.random(rng=3)


def test_approx_equal_and_angle_to():
    a = Rotation.from_rotvec([0, 0, 1e-3])
    b = Rotation.from_quat(-a.as_quat())
    assert a.approx_equal(b) and a == b
    c = Rotation.from_rotvec([0, 0, 1e-3 + 1e-6])
    assert not a.approx_equal(c)
    assert a.approx_equal(c, atol=1e-5)
    assert a.approx_equal(c, atol=1e-3, degrees=True)
    assert abs(float(a.angle_to(c)) - 1e-6) <= 1e-6 * 1e-9
    batch = Rotation.random(4, rng=2)
    assert batch.approx_equal(batch[0]).tolist()[0] and batch.approx_equal(batch).all()


# -- staying on the unit sphere ---------------------------------------------------------


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_repeated_composition_stays_unit(jit, dtype):
    """scipy's stability test: ``rs = rs * r * rs`` squares the norm each round, doubling
    its error, so without renormalising it is 0.3 off after 50 rounds and overflows soon
    after."""
    r = Rotation.from_quat(Rotation.random(200, rng=0).as_quat().astype(dtype))
    rs = Rotation.from_quat(Rotation.random(200, rng=1).as_quat().astype(dtype))
    for _ in range(50):
        rs = rs * r * rs
        assert unit_norm_error(rs.as_quat()) <= 6
    assert rs.dtype == dtype
    assert orthonormality_error(rs.as_matrix()) <= 8


def test_long_chain_of_single_compositions_stays_unit():
    step = Rotation.from_rotvec([0.3, -0.2, 0.1])
    x = Rotation.random(rng=2)
    quats = np.empty((10**6, 4))
    for k in range(len(quats)):
        x = x * step
        quats[k] = x.as_quat()
    assert unit_norm_error(quats) <= 6
    assert orthonormality_error(Rotation.from_quat(quats[::97]).as_matrix()) <= 8
    assert orthonormality_error(x.as_matrix()) <= 8


def test_composing_with_the_identity_is_exact(jit):
    """The product is renormalised only when its norm is off by more than any stored
    rotation's, so ``q * 1`` and ``1 * q`` keep every bit."""
    from tests import edge_cases

    from orientation import slerp

    q = edge_cases.quaternions()
    a, b = Rotation.random(1000, rng=3), Rotation.random(1000, rng=4)
    stored = [Rotation.from_quat(q), Rotation.from_rotvec(q[:, 1:] * 3), Rotation.from_euler("ZYX", q[:, 1:] * 3),
              Rotation.from_matrix(Rotation.from_quat(q).as_matrix()), a, a * b * a,
              slerp(a, b, np.linspace(-1, 2, 1000)), Rotation.from_quat(q.astype(np.float32))]  # fmt: skip
    for r in stored:
        one = Rotation.from_quat(np.array([1, 0, 0, 0], r.dtype))
        assert np.array_equal((r * one).as_quat(), r.as_quat()) and np.array_equal((one * r).as_quat(), r.as_quat())
        assert np.array_equal((r[3] * one).as_quat(), r[3].as_quat())


@pytest.mark.parametrize("angle", [1e8, 1e12, 1e15, 1e17, 1e40, 1e300])
def test_huge_rotation_vectors_give_unit_quaternions(jit, angle):
    """Beyond about 1e8 rad the rounding of the angle is no longer small enough for a
    first-order correction; the result must still be a rotation, and up to 1e15 rad (where
    the compensated norm still knows the angle to an eps) the exact one."""
    from mpmath import mp

    v = np.array([angle, -angle / 3, angle / 7])
    for q in (Rotation.from_rotvec(v).as_quat(), Rotation.from_rotvec(np.stack([v, v]))[1].as_quat()):
        assert unit_norm_error(q) <= 2
        if angle <= 1e15:
            with mp.workdps(400):
                t = mp.sqrt(sum(mp.mpf(c) ** 2 for c in v))
                exact = [mp.cos(t / 2)] + [mp.sin(t / 2) * mp.mpf(c) / t for c in v]
            assert max(abs(float(e) - c) for e, c in zip(exact, q)) <= 2 * EPS64


# -- matrices: projection policy ----------------------------------------------------


def test_from_matrix_projects_to_nearest_rotation():
    r = Rotation.random(50, rng=9)
    noise = np.random.default_rng(0).standard_normal((50, 3, 3)) * 1e-3
    m = r.as_matrix() + noise
    got = Rotation.from_matrix(m)
    # the nearest rotation in the Frobenius norm is the orthogonal polar factor U V^T
    u, _, vt = np.linalg.svd(m)
    assert np.all(angle_between(got, Rotation.from_matrix(u @ vt)) <= 64 * EPS64)
    assert np.allclose(orthonormalize(m), u @ vt, atol=64 * EPS64)
    assert np.all(orthonormality_residual(m) > 1e-4) and np.all(orthonormality_residual(r.as_matrix()) < 16 * EPS64)
    # a scaled rotation has that rotation as its polar factor
    assert np.all(angle_between(Rotation.from_matrix(2.5 * r.as_matrix()), r) <= 16 * EPS64)


def test_from_matrix_policies():
    good = Rotation.random(3, rng=1).as_matrix()
    bad = good.copy()
    bad[1] *= 1.01
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Rotation.from_matrix(bad)  # project is silent
        Rotation.from_matrix(good, non_orthonormal="raise")
    with pytest.warns(OrientationWarning, match="1 of 3 matrices are not orthonormal"):
        Rotation.from_matrix(bad, non_orthonormal="warn")
    with pytest.raises(ValueError, match="1 of 3 matrices are not orthonormal"):
        Rotation.from_matrix(bad, non_orthonormal="raise")
    Rotation.from_matrix(bad, non_orthonormal="raise", tol=0.1)
    with pytest.raises(ValueError, match="non_orthonormal to be one of"):
        Rotation.from_matrix(good, non_orthonormal="fix")


@pytest.mark.parametrize(
    "matrix, message",
    [
        (np.diag([1.0, 1.0, -1.0]), "reflection"),
        (-np.eye(3), "reflection"),
        (np.diag([1.0, 1.0, 0.0]), "singular"),
        (np.zeros((3, 3)), "singular"),
        (np.full((3, 3), np.nan), "not finite"),
        (np.diag([1.0, np.inf, 1.0]), "not finite"),
    ],
)
def test_from_matrix_rejects(matrix, message, jit):
    with pytest.raises(ValueError, match=message):
        Rotation.from_matrix(matrix)
    batch = np.stack([np.eye(3), np.eye(3), matrix])
    with pytest.raises(ValueError, match=f"matrix at index 2 .*{message}"):
        Rotation.from_matrix(batch)


def test_from_matrix_near_half_turns_is_exact():
    for axis in ([1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 1, 0], [1.0, 1, 1]):
        for angle in (np.pi, np.pi - 1e-12, np.pi - 1e-7):
            r = Rotation.from_axis_angle(axis, angle)
            assert float(angle_between(Rotation.from_matrix(r.as_matrix()), r)) <= 4 * EPS64


# -- quaternion input -------------------------------------------------------------------


@pytest.mark.parametrize("scale", [1e200, 1e-200, 5e-324 * 2**20, 1e-3, 1e300])
def test_from_quat_scale_safe(scale, jit):
    q = np.array([0.5, -0.5, 0.5, 0.5])
    for r in (Rotation.from_quat(q * scale), Rotation.from_quat(np.stack([q * scale] * 3))):
        assert np.allclose(r.as_quat(), q, rtol=0, atol=2 * EPS64)
    xyzw = Rotation.from_quat(np.stack([q[[1, 2, 3, 0]] * scale] * 3), scalar_first=False)
    assert np.allclose(xyzw.as_quat(), q, rtol=0, atol=2 * EPS64)
    assert np.array_equal(xyzw.as_quat(scalar_first=False), xyzw.as_quat()[..., [1, 2, 3, 0]])


@pytest.mark.parametrize(
    "q, message",
    [
        ([0.0, 0, 0, 0], "is zero"),
        ([np.nan, 0, 0, 1], "is not finite"),
        ([np.inf, 0, 0, 1], "is not finite"),
        ([1e-320, 0, 0, np.nan], "is not finite"),
    ],
)
def test_from_quat_rejects(q, message, jit):
    with pytest.raises(ValueError, match=message):
        Rotation.from_quat(q)
    with pytest.raises(ValueError, match=message):
        Rotation.from_quat(np.stack([[0.0, 0, 0, 1], q]), scalar_first=False)
    batch = np.ones((2, 3, 4))
    batch[1, 2] = q
    with pytest.raises(ValueError, match=rf"quaternion at index \(1, 2\) {message}"):
        Rotation.from_quat(batch)


def test_from_quat_accepts_quaternion_objects():
    assert Rotation.from_quat(Quaternion(0, 0, 0, 2)) == Rotation.from_quat([0.0, 0, 0, 1])
    q = Rotation.from_quat([1.0, 0, 0, 1]).as_quaternion()
    assert isinstance(q, Quaternion) and np.allclose(q.components, [2**-0.5, 0, 0, 2**-0.5], rtol=0, atol=EPS64)


# -- bad input across constructors ---------------------------------------------------


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: Rotation.from_quat([1.0, 0, 0]), ValueError, r"expected quaternions of shape \(\.\.\., 4\), got \(3,\)"),
        (lambda: Rotation.from_quat(np.ones((2, 5))), ValueError, r"got \(2, 5\)"),
        (lambda: Rotation.from_quat("abcd"), TypeError, "expected real numbers"),
        (lambda: Rotation.from_quat([True, False, False, False]), TypeError, "dtype bool"),
        (lambda: Rotation.from_quat([[1, 0, 0, 0], [1, 0]]), ValueError, "not a regular array"),
        (lambda: Rotation.from_quat([1j, 0, 0, 0]), TypeError, "complex"),
        (lambda: Rotation.from_quat([None, 0, 0, 0]), TypeError, "expected real numbers"),
        (lambda: Rotation.from_rotvec([0.1, None, 0.3]), TypeError,
         r"^expected real numbers for rotation vectors, got None at index 1$"),
        (lambda: Rotation.from_rotvec([[0.1, 0.2, 0.3], [0.4, 0.5, None]]), TypeError, r"got None at index \(1, 2\)$"),
        (lambda: Rotation.from_rotvec(np.array([0.2, "x", 0.3], dtype=object)), TypeError, r"got 'x' at index 1$"),
        (lambda: Rotation.from_quat(np.array(None)), TypeError, r"for quaternions, got None$"),
        (lambda: Rotation.from_matrix(np.eye(4)), ValueError, r"expected matrices of shape \(\.\.\., 3, 3\)"),
        (lambda: Rotation.from_rotvec([1.0, 2.0]), ValueError, r"expected rotation vectors of shape \(\.\.\., 3\)"),
        (lambda: Rotation.from_rotvec([np.nan, 0, 0]), ValueError, "rotation vector is not finite"),
        (lambda: Rotation.from_mrp([np.inf, 0, 0]), ValueError, "MRP is not finite"),
        (lambda: Rotation.from_axis_angle([0, 0, 0], 1.0), ValueError, "axis is zero"),
        (lambda: Rotation.from_axis_angle([[0, 0, 1]] * 3, [1.0, 2.0]), ValueError, "do not broadcast"),
        (lambda: Rotation.from_axis_angle([0, 0, 1], np.nan), ValueError, "expected finite angles, got nan"),
        (lambda: Rotation.from_rotvec([1.7e308, 1.7e308, 0]), ValueError, "norm beyond the float64 range"),
        (lambda: Rotation.from_rotvec([[1.7e308, 1.7e308, 0]] * 2), ValueError, "index 0 has a norm beyond"),
        (lambda: Rotation.random((3, 4)).reshape(5), ValueError, r"cannot reshape 12 rotations of batch shape \(3, 4\)"),
        (lambda: Rotation.concatenate([Rotation.random((2, 2)), Rotation.random(3)]), ValueError, "cannot concatenate"),
        (lambda: Rotation.random().as_euler("ZYX", hint=[np.nan, 0, 0]), ValueError, "expected finite hint angles"),
        (lambda: Rotation.random(4).apply(np.ones((3, 3))), ValueError, r"batch shapes \(4,\) and \(3,\) do not broadcast"),
        (lambda: Rotation.random(4) * Rotation.random(3), ValueError, "do not broadcast"),
        (lambda: Rotation.random().apply([np.nan, 0, 0]), ValueError, "expected finite vectors"),
        (lambda: Rotation.identity("3"), TypeError, "expected a shape"),
        (lambda: Rotation([1, 0, 0, 0]), TypeError, "from_quat"),
        (lambda: Rotation.identity() * 2, TypeError, "unsupported operand"),
    ],
)
def test_bad_input(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_readonly_and_noncontiguous_inputs(jit):
    q = np.random.default_rng(1).standard_normal((6, 8))
    view = q[::2, ::2]  # (3, 4), strided
    view.flags.writeable = False
    r = Rotation.from_quat(view)
    assert np.allclose(r.as_quat(), view / np.linalg.norm(view, axis=-1, keepdims=True), atol=2 * EPS64)
    m = np.asfortranarray(r.as_matrix())
    m.flags.writeable = False
    assert np.all(angle_between(Rotation.from_matrix(m), r) <= 8 * EPS64)
    v = np.ones((3, 6))[:, ::2]
    assert r.apply(v).shape == (3, 3)


def test_float32_in_float32_out(jit):
    q = np.random.default_rng(2).standard_normal((4, 4)).astype(np.float32)
    r = Rotation.from_quat(q)
    assert r.dtype == np.float32 and r.as_matrix().dtype == np.float32 and r.as_rotvec().dtype == np.float32
    assert r.as_quat().dtype == np.float32 and r.magnitude().dtype == np.float32
    assert Rotation.from_quat(q[0]).as_matrix().dtype == np.float32
    ref = Rotation.from_quat(q.astype(np.float64))
    assert np.allclose(r.as_matrix(), ref.as_matrix(), atol=4 * EPS32)
    assert Rotation.from_matrix(r.as_matrix()).dtype == np.float32
    # float32 * float64 composes in float64
    assert (r * ref).dtype == np.float64


# -- batches ---------------------------------------------------------------------------


def test_shapes_and_broadcasting():
    a = Rotation.random((3, 1, 2), rng=1)
    b = Rotation.random((5, 1), rng=2)
    assert (a * b).shape == (3, 5, 2)
    assert a.apply(np.ones(3)).shape == (3, 1, 2, 3)
    assert Rotation.random(rng=1).apply(np.ones((4, 3))).shape == (4, 3)
    assert a.as_matrix().shape == (3, 1, 2, 3, 3) and a.magnitude().shape == (3, 1, 2)
    assert Rotation.identity().shape == () and a.ndim == 3 and a.size == 6
    assert Rotation.from_quat(np.ones((0, 4))).shape == (0,)


def test_indexing_and_iteration():
    a = Rotation.random((3, 4), rng=4)
    q = a.as_quat()
    assert np.array_equal(a[1].as_quat(), q[1])
    assert np.array_equal(a[1, 2].as_quat(), q[1, 2])
    assert np.array_equal(a[..., 2].as_quat(), q[..., 2, :])
    assert np.array_equal(a[:, 1:3].as_quat(), q[:, 1:3])
    assert np.array_equal(a[np.array([True, False, True])].as_quat(), q[[0, 2]])
    assert a[None].shape == (1, 3, 4)
    with pytest.raises(IndexError):
        a[0, 0, 0]
    with pytest.raises(TypeError, match="cannot be indexed"):
        a[0, 0][0]
    assert len(a) == 3 and [r.shape for r in a] == [(4,)] * 3
    with pytest.raises(TypeError, match="no len"):
        len(Rotation.identity())


def test_concatenate_reshape_pickle_repr():
    a, b = Rotation.random((2, 3), rng=1), Rotation.random((1, 3), rng=2)
    c = Rotation.concatenate([a, b])
    assert c.shape == (3, 3) and np.all(c[2] == b[0])
    assert Rotation.concatenate([a, a], axis=-1).shape == (2, 6)
    assert Rotation.concatenate([Rotation.identity(), Rotation.identity()]).shape == (2,)
    with pytest.raises(ValueError, match="at least one"):
        Rotation.concatenate([])
    assert c.reshape(9).shape == (9,) and c.reshape(1, 9).shape == (1, 9) and c.reshape((3, 3)).shape == (3, 3)
    for r in (a, Rotation.identity()):
        back = pickle.loads(pickle.dumps(r))
        assert np.array_equal(back.as_quat(), r.as_quat())
    text = repr(Rotation.identity())
    assert "quat_wxyz=[1.0, 0.0, 0.0, 0.0]" in text and "active" in text and "Hamilton" in text


def test_immutable():
    r = Rotation.random(3, rng=1)
    q = r.as_quat()
    q[:] = 0
    assert np.all(r.magnitude() >= 0) and np.allclose(np.linalg.norm(r.as_quat(), axis=-1), 1)
    with pytest.raises(AttributeError):
        r.foo = 1
    with pytest.raises(TypeError):
        hash(r)


@pytest.mark.parametrize("scale", [1e-310, 1e-200, 1e200, 1.7e308])
def test_axis_scale_safe(scale, jit):
    """The axis is a direction whatever its length: subnormal or near the float limit."""
    axis = np.array([1.0, 1.0, 0.0]) * scale
    expected = Rotation.from_axis_angle([1.0, 1.0, 0.0], 1.0)
    for r in (Rotation.from_axis_angle(axis, 1.0), Rotation.from_axis_angle(np.stack([axis] * 2), 1.0)):
        assert np.all(angle_between(r, expected) <= 2 * EPS64)


@pytest.mark.parametrize("scale", [1e-300, 1e-110, 1e150, 1e300])
def test_from_matrix_scale_invariant(scale, jit):
    """A scaled rotation matrix projects to that rotation, without overflow or underflow."""
    r = Rotation.random(3, rng=4)
    m = r.as_matrix() * scale
    assert np.all(angle_between(Rotation.from_matrix(m), r) <= 16 * EPS64)
    assert float(angle_between(Rotation.from_matrix(m[0]), r[0])) <= 16 * EPS64
