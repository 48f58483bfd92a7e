"""``orientation.scipy.RigidTransform`` against ``scipy.spatial.transform.RigidTransform``.

The cases scipy's own tests exercise (constructors, exporters, composition, powers,
application, means, indexing, empty transforms, pickling, validation), written from
scipy's documented behaviour: each call runs through both classes in the same test and
the results are compared to a budget in eps, exceptions by class and by scipy's phrase.
The deliberate differences listed in docs/scipy.md are pinned at the end.
"""

from __future__ import annotations

import inspect
import pickle

import numpy as np
import pytest
from scipy.spatial import transform as sst

import orientation
from orientation import scipy as ost

EPS = float(np.finfo(np.float64).eps)
TOL = 64 * EPS
MODULES = (sst, ost)


def _rng_matrices(shape=(5,), seed=3, scale=1.0):
    rng = np.random.default_rng(seed)
    rot = sst.Rotation.random(int(np.prod(shape)), rng=seed + 1)
    t = scale * rng.standard_normal((rot.shape[0], 3))
    return sst.RigidTransform.from_components(t, rot).as_matrix().reshape(shape + (4, 4))


M5 = _rng_matrices()
POSES = [np.eye(4), M5[0], M5, _rng_matrices((2, 3), seed=5), _rng_matrices((1,), seed=7), np.zeros((0, 4, 4))]


def close(a, b, tol=TOL):
    """Arrays (or tuples / transforms / rotations of them) equal to ``tol`` relative to their size."""
    if isinstance(a, tuple):
        assert isinstance(b, tuple) and len(a) == len(b)
        for x, y in zip(a, b):
            close(x, y, tol)
        return
    if isinstance(a, sst.RigidTransform):
        assert isinstance(b, ost.RigidTransform) and a.shape == b.shape and a.single == b.single
        a, b = a.as_matrix(), b.as_matrix()
    elif isinstance(a, sst.Rotation):
        assert isinstance(b, ost.Rotation) and a.shape == b.shape and a.single == b.single
        a, b = a.as_quat(), b.as_quat()  # the same sign as scipy's, not only the same rotation
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind not in "fc":
        np.testing.assert_array_equal(b, a)
        return
    assert a.shape == b.shape and a.dtype == b.dtype, (a.shape, b.shape, a.dtype, b.dtype)
    np.testing.assert_allclose(b, a, rtol=0, atol=tol * max(1.0, float(np.max(np.abs(a), initial=0))))


def agree(fn, tol=TOL):
    close(fn(sst), fn(ost), tol)


def raises_alike(fn, phrase, exc=ValueError):
    """Both raise ``exc`` (scipy's class) and both messages contain scipy's ``phrase``."""
    for m in MODULES:
        with pytest.raises(exc) as info:
            fn(m)
        assert phrase in str(info.value), (m.__name__, str(info.value))


# -- the API --------------------------------------------------------------------------------


def test_public_api_and_signatures_match_scipy():
    a, b = sst.RigidTransform, ost.RigidTransform
    public = lambda cls: {n for n in dir(cls) if not n.startswith("_")}  # noqa: E731
    assert public(a) == public(b)
    strip = lambda sig: [(p.name, p.kind, p.default) for p in sig.parameters.values()]  # noqa: E731
    dunders = ["__init__", "__getitem__", "__setitem__", "__mul__", "__pow__", "__len__", "__iter__", "__repr__", "__reduce__"]
    for name in sorted(public(a)) + dunders:
        sa, sb = inspect.getattr_static(a, name), inspect.getattr_static(b, name)
        assert type(sa) is type(sb), name
        if not isinstance(sa, property):
            assert strip(inspect.signature(getattr(a, name))) == strip(inspect.signature(getattr(b, name))), name
    assert "RigidTransform" in ost.__all__


def test_built_on_orientation_rigid_transform():
    tf = ost.RigidTransform.from_matrix(M5)
    assert isinstance(tf._p, orientation.RigidTransform)
    np.testing.assert_array_equal(tf._p.as_matrix(), tf.as_matrix())


# -- construction and export ------------------------------------------------------------------


@pytest.mark.parametrize("m", POSES, ids=lambda m: str(m.shape))
def test_matrix_round_trips_and_exports(m):
    agree(lambda s: s.RigidTransform.from_matrix(m))
    agree(lambda s: s.RigidTransform(m))
    agree(lambda s: s.RigidTransform.from_matrix(m).as_exp_coords(), tol=8 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(m).as_dual_quat())
    agree(lambda s: s.RigidTransform.from_matrix(m).as_dual_quat(scalar_first=True))
    agree(lambda s: s.RigidTransform.from_matrix(m).as_components())
    agree(lambda s: (s.RigidTransform.from_matrix(m).rotation, s.RigidTransform.from_matrix(m).translation))
    agree(lambda s: s.RigidTransform.from_matrix(m).inv())
    agree(lambda s: (s.RigidTransform.from_matrix(m).shape, s.RigidTransform.from_matrix(m).single))


@pytest.mark.parametrize("scale", [1e-9, 1e-3, 1.0, 1e3, 1e9])
def test_random_transforms_at_every_scale(scale):
    """Rotation parts to a few eps, translations to a few eps of their size."""
    m = _rng_matrices((40,), seed=int(-np.log10(scale) + 20), scale=scale)
    for fn in (lambda s: s.RigidTransform.from_matrix(m), lambda s: s.RigidTransform.from_matrix(m).inv(),
               lambda s: s.RigidTransform.from_matrix(m) * s.RigidTransform.from_matrix(m[::-1])):  # fmt: skip
        a, b = fn(sst), fn(ost)
        close(a.rotation, b.rotation, 8 * TOL)
        np.testing.assert_allclose(b.translation, a.translation, rtol=0, atol=8 * TOL * scale)
    a, b = sst.RigidTransform.from_matrix(m), ost.RigidTransform.from_matrix(m)
    np.testing.assert_allclose(b.as_exp_coords(), a.as_exp_coords(), rtol=0, atol=64 * TOL * max(scale, 1.0))
    np.testing.assert_allclose(b.as_dual_quat(), a.as_dual_quat(), rtol=0, atol=8 * TOL * max(scale, 1.0))
    v = np.random.default_rng(0).standard_normal((40, 3)) * scale
    np.testing.assert_allclose(b.apply(v), a.apply(v), rtol=0, atol=16 * TOL * scale)


def test_from_matrix_array_like_int_and_non_orthonormal():
    agree(lambda s: s.RigidTransform.from_matrix(np.eye(4, dtype=int).tolist()))
    skew = np.eye(4)
    skew[:3, :3] = [[1, 0.1, 0], [0, 1, 0.2], [0.05, 0, 1]]
    skew[:3, 3] = [1, 2, 3]
    agree(lambda s: s.RigidTransform.from_matrix(skew), tol=4 * TOL)  # both: the nearest rotation
    frozen = M5.copy()
    frozen.flags.writeable = False
    agree(lambda s: s.RigidTransform.from_matrix(frozen))


def test_from_rotation_translation_components():
    rv = np.random.default_rng(0).standard_normal((4, 3))
    t = np.random.default_rng(1).standard_normal((4, 3))
    agree(lambda s: s.RigidTransform.from_rotation(s.Rotation.from_rotvec(rv)))
    agree(lambda s: s.RigidTransform.from_rotation(s.Rotation.from_rotvec(rv[0])))
    agree(lambda s: s.RigidTransform.from_translation(t))
    agree(lambda s: s.RigidTransform.from_translation([1, 2, 3]))
    agree(lambda s: s.RigidTransform.from_components(t, s.Rotation.from_rotvec(rv)))
    agree(lambda s: s.RigidTransform.from_components(t[0].tolist(), s.Rotation.from_rotvec(rv)))  # broadcast
    agree(lambda s: s.RigidTransform.from_components(t, s.Rotation.from_rotvec(rv[0])))
    agree(lambda s: s.RigidTransform.from_components(np.zeros((2, 1, 3)), s.Rotation.identity(shape=(3,))))


def test_rotation_and_translation_alone_and_internal_consistency():
    rot = sst.Rotation.random(6, rng=2)
    for m in MODULES:
        r = m.Rotation.from_quat(rot.as_quat())
        tf = m.RigidTransform.from_rotation(r)
        v = np.arange(18.0).reshape(6, 3)
        np.testing.assert_allclose(tf.apply(v), r.apply(v), atol=16 * TOL)
        np.testing.assert_array_equal(tf.translation, np.zeros((6, 3)))
        tr = m.RigidTransform.from_translation([1.0, 2.0, 3.0])
        np.testing.assert_allclose(tr.apply([1.0, 1.0, 1.0]), [2.0, 3.0, 4.0], atol=TOL)
        x = m.RigidTransform.from_matrix(M5)
        for back in (m.RigidTransform.from_exp_coords(x.as_exp_coords()), m.RigidTransform.from_dual_quat(x.as_dual_quat()),
                     m.RigidTransform.from_components(*x.as_components())):  # fmt: skip
            np.testing.assert_allclose(back.as_matrix(), M5, atol=16 * TOL)


@pytest.mark.parametrize("phi", [[0, 0, 0], [1e-9, 0, 0], [0.5, 0.3, 0.1], [np.pi, 0, 0], [0, -np.pi / 2, 0]])
def test_exp_coords(phi):
    e = np.concatenate([phi, [1.0, -2.0, 3.0]])
    agree(lambda s: s.RigidTransform.from_exp_coords(e), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_exp_coords(np.stack([e, -e])).as_exp_coords(), tol=16 * TOL)
    agree(lambda s: s.RigidTransform.from_exp_coords(np.tile(e, (2, 2, 1))).shape)


def test_dual_quat_layouts_and_normalisation():
    d = sst.RigidTransform.from_matrix(M5).as_dual_quat()
    agree(lambda s: s.RigidTransform.from_dual_quat(d))
    agree(lambda s: s.RigidTransform.from_dual_quat(d[:, [3, 0, 1, 2, 7, 4, 5, 6]], scalar_first=True))
    agree(lambda s: s.RigidTransform.from_dual_quat(-d))  # the double cover: the same transforms
    drifted = 1.1 * d + np.r_[[0.0] * 4, [0.01] * 4]  # off unit norm and off orthogonality
    agree(lambda s: s.RigidTransform.from_dual_quat(drifted), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_dual_quat([0, 0, 0, 2, 1, 0, 0, 0]).as_dual_quat())


def test_quaternion_signs_are_scipys():
    """scipy derives every quaternion it hands out from its stored matrices (largest
    component positive); the drop-in gives the same arrays, not only the same rotations."""
    q = sst.Rotation.random(300, rng=5).as_quat()
    q[:150] *= -1
    for build in (lambda s: s.RigidTransform.from_rotation(s.Rotation.from_quat(q)),
                  lambda s: s.RigidTransform.from_components(np.ones((300, 3)), s.Rotation.from_quat(q))):  # fmt: skip
        agree(lambda s: build(s).rotation)
        agree(lambda s: build(s).as_components()[1])
        agree(lambda s: build(s).as_dual_quat())
        agree(lambda s: build(s).as_dual_quat(scalar_first=True))
    axis = np.pi / 2 * np.vstack([np.eye(3), -np.eye(3), [[1, 1, 0], [0, -1, 1]]])  # ties between components
    agree(lambda s: s.RigidTransform.from_rotation(s.Rotation.from_rotvec(axis)).rotation)


@pytest.mark.parametrize("num,shape", [(None, None), (0, None), (3, None), (None, 4), (None, (2, 3)), (None, ())])
def test_identity(num, shape):
    agree(lambda s: s.RigidTransform.identity(num, shape=shape))


def test_concatenate():
    agree(lambda s: s.RigidTransform.concatenate([s.RigidTransform.from_matrix(M5[0]), s.RigidTransform.from_matrix(M5[1:])]))
    agree(lambda s: s.RigidTransform.concatenate(s.RigidTransform.from_matrix(M5)))
    agree(lambda s: s.RigidTransform.concatenate([s.RigidTransform.identity(0), s.RigidTransform.identity(2)]))
    for m in MODULES:  # a single transform given alone comes back as a copy
        tf = m.RigidTransform.from_matrix(M5)
        assert m.RigidTransform.concatenate(tf) is not tf


# -- operations -------------------------------------------------------------------------------


def test_apply_shapes_and_values():
    v = np.arange(15.0).reshape(5, 3)
    for m, shape_v in [(M5, (5, 3)), (M5, (3,)), (M5[0], (5, 3)), (M5[0], (3,)), (M5[:1], (3,)), (M5[:1], (4, 3)),
                       (_rng_matrices((2,)), (2, 2, 3)), (M5[0], (2, 4, 3)), (np.zeros((0, 4, 4)), (3,))]:  # fmt: skip
        x = np.arange(float(np.prod(shape_v))).reshape(shape_v)
        for inverse in (False, True):
            agree(lambda s: s.RigidTransform.from_matrix(m).apply(x, inverse=inverse), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(M5).apply(v.tolist()), tol=4 * TOL)
    for m in MODULES:  # inverse=True undoes the transform
        tf = m.RigidTransform.from_matrix(M5)
        np.testing.assert_allclose(tf.apply(tf.apply(v), inverse=True), v, atol=64 * TOL)


def test_composition_and_inverse():
    b = _rng_matrices(seed=11)
    agree(lambda s: s.RigidTransform.from_matrix(M5) * s.RigidTransform.from_matrix(b), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(M5) * s.RigidTransform.from_matrix(b[0]), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(M5[0]) * s.RigidTransform.from_matrix(b[0]), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(_rng_matrices((2, 3))) * s.RigidTransform.from_matrix(b[:3]), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(M5) * s.RigidTransform.from_matrix(M5).inv(), tol=4 * TOL)
    for m in MODULES:  # the matrix product, the right operand applied first
        x, y = m.RigidTransform.from_matrix(M5), m.RigidTransform.from_matrix(b)
        np.testing.assert_allclose((x * y).as_matrix(), M5 @ b, atol=16 * TOL)
        np.testing.assert_allclose(x.inv().as_matrix(), np.linalg.inv(M5), atol=16 * TOL)
        with pytest.raises(TypeError):
            x * m.Rotation.identity()  # scipy composes transforms with transforms only
        with pytest.raises(TypeError):
            m.Rotation.identity() * x


@pytest.mark.parametrize("n", [0, 1, -1, 2, -2, 0.5, 0.3, -2.5, 3.7, np.float64(0.25)])
def test_pow(n):
    """scipy's definition: ``from_exp_coords(as_exp_coords() * n)``, computed by scipy. Its
    own ``**`` is off that by up to 1.5e-7 for some exponents (0.3, 3.7 here: checked with
    mpmath in test_pow_matches_the_matrix_power); the drop-in's is within eps of it."""
    for m in (M5, M5[0]):
        want = sst.RigidTransform.from_exp_coords(sst.RigidTransform.from_matrix(m).as_exp_coords() * n)
        close(want, ost.RigidTransform.from_matrix(m) ** n, 16 * TOL)
        np.testing.assert_allclose((sst.RigidTransform.from_matrix(m) ** n).as_matrix(), want.as_matrix(), rtol=0, atol=1e-6)


@pytest.mark.parametrize("n", [0.3, 3.7, -0.5])
def test_pow_matches_the_matrix_power(n):
    mpmath = pytest.importorskip("mpmath", reason="mpmath is the oracle for matrix powers")
    mpmath.mp.dps = 40
    for m in M5[:2]:
        exact = np.array(mpmath.expm(n * mpmath.logm(mpmath.matrix(m.tolist()))).tolist(), dtype=float)
        np.testing.assert_allclose((ost.RigidTransform.from_matrix(m) ** n).as_matrix(), exact, rtol=0, atol=16 * TOL)


def test_pow_of_pure_rotations_is_rotation_pow():
    rv = np.random.default_rng(4).standard_normal((5, 3))
    for n in (2.5, -0.7):
        agree(lambda s: (s.Rotation.from_rotvec(rv) ** n).as_matrix(), tol=16 * TOL)
        r = ost.Rotation.from_rotvec(rv)
        np.testing.assert_allclose((ost.RigidTransform.from_rotation(r) ** n).rotation.as_matrix(), (r ** n).as_matrix(), atol=16 * TOL)
    agree(lambda s: s.RigidTransform.from_components([1, 2, 3], s.Rotation.from_rotvec([np.pi, 0, 0])) ** 0.5, tol=16 * TOL)


def test_mean():
    w = np.array([1.0, 2.0, 3.0, 0.5, 4.0])
    agree(lambda s: s.RigidTransform.from_matrix(M5).mean(), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(M5).mean(w), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(M5).mean(weights=w.tolist(), axis=0), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(M5).mean(axis=(0,)), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(M5).mean(axis=-1), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(M5[0]).mean(), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(M5[0]).mean([2.0]), tol=4 * TOL)
    for m in MODULES:  # the mean of the components
        tf = m.RigidTransform.from_matrix(M5)
        mean = tf.mean(w)
        np.testing.assert_allclose(mean.translation, w @ tf.translation / w.sum(), atol=4 * TOL)
        np.testing.assert_allclose(mean.rotation.as_matrix(), tf.rotation.mean(w).as_matrix(), atol=4 * TOL)


# -- batch behaviour --------------------------------------------------------------------------


@pytest.mark.parametrize("index", [0, -1, slice(1, 3), slice(None), [0, 3], np.array([4, 0, 4]), np.array(2),
                                   np.array([True, False, True, False, True]), slice(5, 9)])  # fmt: skip
def test_indexing(index):
    agree(lambda s: s.RigidTransform.from_matrix(M5)[index])


def test_len_iter_single_shape():
    agree(lambda s: [x.as_matrix() for x in s.RigidTransform.from_matrix(M5)])
    agree(lambda s: (len(s.RigidTransform.from_matrix(M5)), len(s.RigidTransform.identity(0))))
    agree(lambda s: (s.RigidTransform.identity().shape, s.RigidTransform.identity(1).single, s.RigidTransform.identity(shape=(2, 3)).shape))
    for m in MODULES:
        assert not bool(m.RigidTransform.identity(0))  # truth through len(), as scipy's
        assert bool(m.RigidTransform.identity(2))


@pytest.mark.parametrize("index,value", [(0, "one"), (-1, "one"), (slice(1, 3), "two"), (np.array([0, 2]), "two"),
                                         (np.array([True, False, True, False, False]), "one"), (slice(None), "one")])  # fmt: skip
def test_setitem(index, value):
    def run(s):
        tf = s.RigidTransform.from_matrix(M5)
        v = s.RigidTransform.from_translation([9.0, 8.0, 7.0] if value == "one" else [[9.0, 8.0, 7.0], [1.0, 2.0, 3.0]])
        tf[index] = v
        return tf
    agree(run)


def test_setitem_does_not_reach_other_objects():
    tf = ost.RigidTransform.from_matrix(M5)
    before = tf.as_matrix()
    rot, part, copy = tf.rotation, tf[1:3], ost.RigidTransform.concatenate(tf)
    items, one = list(tf), tf[:1].mean()
    more = [tf ** 1, tf[[0, 1]], tf[np.array([True] * 5)], tf.inv().inv(), ost.RigidTransform.concatenate([tf])]
    kept = [x.as_matrix() for x in items + [one] + more]
    r = ost.Rotation.from_rotvec([0.1, 0.2, 0.3])
    tf2 = ost.RigidTransform.from_rotation(r)
    tf[1] = ost.RigidTransform.identity()
    rot[2] = ost.Rotation.identity()
    r_all = ost.Rotation.from_rotvec([[0.1, 0.2, 0.3]] * 2)
    tf3 = ost.RigidTransform.from_components([1, 2, 3], r_all)
    r_all[0] = ost.Rotation.identity()
    np.testing.assert_array_equal(part.as_matrix(), before[1:3])
    assert all(np.array_equal(k, x.as_matrix()) for k, x in zip(kept, items + [one] + more))
    snapshot = tf.as_matrix()
    with pytest.raises(ValueError):
        tf[0:2] = ost.RigidTransform.from_translation(np.ones((3, 3)))
    np.testing.assert_array_equal(tf.as_matrix(), snapshot)  # a failed assignment writes nothing
    np.testing.assert_array_equal(copy.as_matrix(), before)
    np.testing.assert_array_equal(tf.as_matrix()[2], before[2])
    np.testing.assert_array_equal(tf2.rotation.as_quat(), r.as_quat())
    np.testing.assert_array_equal(tf3.rotation.as_quat()[0], r.as_quat())


def test_empty_transforms():
    for m in MODULES:
        e = m.RigidTransform.from_matrix(np.zeros((0, 4, 4)))
        assert len(e) == 0 and e.shape == (0,)
        assert e.apply(np.zeros((0, 3))).shape == (0, 3)
        assert (e * m.RigidTransform.identity()).shape == (0,)
        assert e.inv().shape == (e ** 0.5).shape == e[:].shape == (0,)
        assert m.RigidTransform.concatenate([e, e]).shape == (0,)
        with pytest.raises(IndexError):
            e[0]


def test_pickle_and_repr():
    for m in MODULES:
        for x in (m.RigidTransform.from_matrix(M5), m.RigidTransform.from_matrix(M5[0])):
            y = pickle.loads(pickle.dumps(x))
            assert type(y) is type(x) and y.single == x.single
            np.testing.assert_allclose(y.as_matrix(), x.as_matrix(), atol=4 * TOL)  # scipy re-projects its matrices
            if m is ost:
                np.testing.assert_array_equal(y.as_matrix(), x.as_matrix())  # the stored arrays, bit for bit
    agree(lambda s: repr(s.RigidTransform.identity()).splitlines())
    agree(lambda s: repr(s.RigidTransform.identity(2)).splitlines())
    assert eval(repr(ost.RigidTransform.identity(2)), {"RigidTransform": ost.RigidTransform, "array": np.array}).shape == (2,)


# -- validation: scipy's exception classes and phrases ------------------------------------------


def _row(row):
    m = np.eye(4)
    m[3] = row
    return m


def _block(block):
    m = np.eye(4)
    m[:3, :3] = block
    return m


T = lambda s: s.RigidTransform  # noqa: E731
BAD = [
    (lambda s: T(s).from_matrix(np.eye(3)), "Expected `matrix` to have shape (..., 4, 4), got (3, 3)", ValueError),
    (lambda s: T(s)(np.eye(4)[:3]), "Expected `matrix` to have shape (..., 4, 4), got (3, 4)", ValueError),
    (lambda s: T(s).from_matrix(_row([0, 0, 0, 2])), "Expected last row of transformation matrix 0 to be exactly [0, 0, 0, 1]", ValueError),
    (lambda s: T(s).from_matrix(np.stack([np.eye(4), _row([0, 0.1, 0, 1])])), "Expected last row of transformation matrix 1 to be exactly", ValueError),
    (lambda s: T(s).from_matrix(_block(np.diag([-1.0, 1, 1]))), "Non-positive determinant (left-handed or null coordinate frame) in rotation matrix 0", ValueError),
    (lambda s: T(s).from_matrix(np.stack([M5, M5 @ np.diag([1, 1, -1.0, 1])])[:, 2]), "Non-positive determinant", ValueError),
    (lambda s: T(s).from_matrix(_block(np.zeros((3, 3)))), "Non-positive determinant", ValueError),
    (lambda s: T(s).from_rotation(np.eye(3)), "Expected `rotation` to be a `Rotation` instance", TypeError),
    (lambda s: T(s).from_components([1, 2, 3], np.eye(3)), "Expected `rotation` to be a `Rotation` instance", TypeError),
    (lambda s: T(s).from_translation([1, 2]), "Expected `translation` to have shape (..., 3), got (2,)", ValueError),
    (lambda s: T(s).from_translation(1.0), "Expected `translation` to have shape (..., 3), got ()", ValueError),
    (lambda s: T(s).from_components([1, 2], s.Rotation.identity()), "Expected `translation` to have shape", ValueError),
    (lambda s: T(s).from_components(np.zeros((2, 3)), s.Rotation.identity(3)), "Cannot broadcast (2,) transforms in first to (3,) transforms", ValueError),
    (lambda s: T(s).from_exp_coords([1, 2, 3]), "Expected `exp_coords` to have shape (..., 6), got (3,)", ValueError),
    (lambda s: T(s).from_dual_quat([1, 2, 3]), "Expected `dual_quat` to have shape", ValueError),
    (lambda s: T(s).identity(2, shape=(2,)), "Only one of `num` and `shape` can be specified.", ValueError),
    (lambda s: T(s).identity(shape=[2]), "`shape` must be an int or a tuple of ints or None.", ValueError),
    (lambda s: T(s).identity(shape=2.0), "`shape` must be an int or a tuple of ints or None.", ValueError),
    (lambda s: T(s).identity(2.0), "'float' object cannot be interpreted as an integer", TypeError),
    (lambda s: T(s).identity(-1), "negative dimensions are not allowed", ValueError),
    (lambda s: T(s).identity(2) * T(s).identity(3), "Cannot broadcast (2,) transforms in first to (3,) transforms in second object.", ValueError),
    (lambda s: T(s).identity().apply([1, 2]), "Expected vector to have shape", ValueError),
    (lambda s: T(s).identity(2).apply(np.zeros((3, 3))), "operands could not be broadcast together", ValueError),
    (lambda s: T(s).identity() ** np.array([1.0, 2.0]), "only 0-dimensional arrays can be converted to Python scalars", TypeError),
    (lambda s: T(s).identity() ** "a", "must be real number, not str", TypeError),
    (lambda s: len(T(s).identity()), "Single transform has no len", TypeError),
    (lambda s: bool(T(s).identity()), "Single transform has no len", TypeError),
    (lambda s: T(s).identity()[0], "Single transform is not subscriptable.", TypeError),
    (lambda s: T(s).identity().__setitem__(0, T(s).identity()), "Single transform is not subscriptable.", TypeError),
    (lambda s: T(s).identity(3).__setitem__(0, s.Rotation.identity()), "value must be a RigidTransform object", TypeError),
    (lambda s: T(s).identity(3).__setitem__(slice(0, 2), T(s).identity(3)), "could not broadcast input array from shape", ValueError),
    (lambda s: list(T(s).identity()), "Single transform is not iterable.", TypeError),
    (lambda s: T(s).identity(2)[5], "index 5 is out of bounds for axis 0 with size 2", IndexError),
    (lambda s: T(s).identity(0)[np.array([0])], "cannot take from an empty array", IndexError),
    (lambda s: T(s).identity(2)[1.0], "only integers, slices", IndexError),
    (lambda s: T(s).concatenate([T(s).identity(), s.Rotation.identity()]), "input must contain RigidTransform objects only", TypeError),
    (lambda s: T(s).concatenate([]), "", IndexError),
    (lambda s: T(s).identity(0).mean(), "Mean of an empty transform set is undefined.", ValueError),
    (lambda s: T(s).identity(3).mean(weights=[1, 2]), "Expected `weights` to have number of values equal to number of transforms, got 2 values and 3 transforms.", ValueError),
    (lambda s: T(s).identity(3).mean(weights=[[1, 2, 3]]), "Expected `weights` to be 1 dimensional, got (1, 3).", ValueError),
    (lambda s: T(s).identity(3).mean(weights=2.0), "Expected `weights` to be 1 dimensional, got ().", ValueError),
    (lambda s: T(s).identity(3).mean(weights=[1, -2, 1]), "`weights` must be non-negative.", ValueError),
    (lambda s: T(s).identity(3).mean(axis=1), "axis (1,) is out of bounds for transform with shape (3,).", ValueError),
    (lambda s: T(s).identity(3).mean(axis=1.0), "`axis` must be None, int, or tuple of ints.", ValueError),
    (lambda s: T(s).identity(shape=(2, 3)).mean(np.ones(3)), "Expected `weights` to match transform shape", ValueError),
    (lambda s: T(s).identity(shape=(2, 3))[:, 1], "only integers, slices", IndexError),
]  # fmt: skip


@pytest.mark.parametrize("fn,phrase,exc", BAD, ids=[b[1][:40] or "empty" for b in BAD])
def test_errors_as_scipy(fn, phrase, exc):
    raises_alike(fn, phrase, exc)


def test_messages_keep_orientations_explanation():
    with pytest.raises(ValueError, match=r"^Non-positive determinant .* matrix 1: transformation matrix at index 1 is a reflection"):
        ost.RigidTransform.from_matrix(np.stack([np.eye(4), _block(np.diag([1.0, -1, 1]))]))
    with pytest.raises(ValueError, match=r"^Expected last row of transformation matrix 4 .* at index \(1, 1\) does not have"):
        ost.RigidTransform.from_matrix(np.stack([np.stack([np.eye(4)] * 3), np.stack([np.eye(4), _row([0, 0, 0, 2]), np.eye(4)])]))


# -- deliberate differences (docs/scipy.md) ------------------------------------------------------


@pytest.mark.parametrize("fn", [
    lambda s: T(s).from_matrix(_block([[1, 0, 0], [0, 1, 0], [0, 0, 1]]) + np.pad([[0, 0, 0, np.nan]], ((0, 3), (0, 0)))),
    lambda s: T(s).from_translation([np.inf, 0, 0]),
    lambda s: T(s).from_exp_coords([np.nan, 0, 0, 0, 0, 0]),
    lambda s: T(s).from_dual_quat(np.zeros(8)),
    lambda s: T(s).identity().apply([np.nan, 0, 0]),
    lambda s: T(s).from_translation([1, 0, 0]) ** np.nan,
    lambda s: T(s).identity(3).mean(np.zeros(3)),
])  # fmt: skip
def test_difference_non_finite_and_degenerate_input_raises(fn):
    """scipy returns NaN (or raises a TypeError from inside); the drop-in a ValueError."""
    try:
        fn(sst)
    except (TypeError, ZeroDivisionError):
        pass  # scipy 1.17: all-zero weights fail inside its mean
    with pytest.raises(ValueError):
        fn(ost)


def test_difference_nan_rotation_block_is_value_error():
    m = _block(np.full((3, 3), np.nan))
    with pytest.raises(np.linalg.LinAlgError), np.errstate(invalid="ignore"):
        sst.RigidTransform.from_matrix(m)
    with pytest.raises(ValueError, match="not finite"):
        ost.RigidTransform.from_matrix(m)


def test_difference_normalize_and_copy_flags_are_ignored():
    skew = _block([[1, 0.1, 0], [0, 1, 0], [0, 0, 1]])
    raw = sst.RigidTransform(skew, normalize=False).as_matrix()
    np.testing.assert_array_equal(raw, skew)  # scipy: stored as given
    ours = ost.RigidTransform(skew, normalize=False).as_matrix()
    np.testing.assert_allclose(ours, sst.RigidTransform(skew).as_matrix(), atol=4 * TOL)  # the nearest rotation
    m = M5.copy()
    tf = ost.RigidTransform(m, copy=False)
    before = tf.as_matrix()
    m[0, 0, 3] += 1.0
    np.testing.assert_array_equal(tf.as_matrix(), before)  # always a copy


def test_n_dimensional_batches():
    m = _rng_matrices((2, 3))
    w = np.arange(1.0, 7.0).reshape(2, 3)
    agree(lambda s: s.RigidTransform.from_matrix(m)[1])
    agree(lambda s: s.RigidTransform.from_matrix(m)[0, 1])  # scipy: one indexer, a tuple is an index array
    agree(lambda s: s.RigidTransform.from_matrix(m).mean(axis=1), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(m).mean(w), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.from_matrix(m).mean(w, axis=(0, 1)), tol=4 * TOL)
    agree(lambda s: s.RigidTransform.concatenate([s.RigidTransform.from_matrix(m), s.RigidTransform.from_matrix(m[:1])]))
    agree(lambda s: s.RigidTransform.from_matrix(m).as_dual_quat())
    agree(lambda s: s.RigidTransform.from_matrix(m).apply(np.ones(3)), tol=4 * TOL)


def test_benchmark_runs_as_a_smoke_test():
    from benchmarks import dropin_bench

    rows = dropin_bench.run((1, 3), list(dropin_bench.RIGID_OPERATIONS), repeats=1, budget=1e-4)
    assert {(op, n) for op, n, *_ in rows} == {(op, n) for op in dropin_bench.RIGID_OPERATIONS for n in (1, 3)}
    assert all(ours > 0 and theirs > 0 for *_, ours, theirs in rows)


def test_attributes_may_be_set_as_on_scipys():
    for m in MODULES:
        for obj in (m.RigidTransform.identity(), m.Rotation.identity()):
            obj.label = "base"
            assert obj.label == "base"


def test_difference_concatenate_takes_any_iterable():
    with pytest.raises(TypeError):
        sst.RigidTransform.concatenate(x for x in [sst.RigidTransform.identity()] * 2)
    assert ost.RigidTransform.concatenate(x for x in [ost.RigidTransform.identity()] * 2).shape == (2,)
