"""``orientation.scipy`` against ``scipy.spatial.transform``: the same calls through both.

Results are compared as rotations (``q`` and ``-q`` alike) or as arrays, to a budget in
eps; exceptions by class (scipy's class, or a ValueError where scipy raises a subclass
of it such as LinAlgError); warnings by whether a UserWarning was given. The deliberate
differences listed in docs/scipy.md are tested as such, not skipped silently.
"""

from __future__ import annotations

import inspect
import pickle
import re
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial import transform as sst

import orientation
from orientation import scipy as ost

EPS = float(np.finfo(np.float64).eps)
TOL = 64 * EPS
MODULES = {"scipy": sst, "dropin": ost}
fast = settings(max_examples=25)


def call(mod, fn):
    """``(result, exception, warned)`` of ``fn(mod)``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            return fn(mod), None, any(issubclass(w.category, UserWarning) for w in caught)
        except Exception as exc:  # compared by class below
            return None, exc, any(issubclass(w.category, UserWarning) for w in caught)


def same_rotations(a, b, tol=TOL):
    assert a.shape == b.shape and a.single == b.single
    p, q = a.as_quat(), b.as_quat()
    assert np.all(np.minimum(np.abs(p - q).max(axis=-1, initial=0), np.abs(p + q).max(axis=-1, initial=0)) <= tol)


def same(a, b, tol=TOL):
    if isinstance(a, sst.Rotation):
        assert isinstance(b, ost.Rotation)
        same_rotations(a, b, tol)
    elif isinstance(a, tuple):
        assert isinstance(b, tuple) and len(a) == len(b)
        for x, y in zip(a, b):
            same(x, y, tol)
    elif a is None:
        assert b is None
    else:
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape and a.dtype == b.dtype
        if a.dtype.kind == "f":
            np.testing.assert_allclose(b, a, rtol=0, atol=tol * max(1.0, float(np.max(np.abs(a), initial=0))))
        else:
            np.testing.assert_array_equal(b, a)


def agree(fn, tol=TOL, warn=True):
    """Run ``fn`` through both modules and compare results, exception classes and warnings."""
    (a, ea, wa), (b, eb, wb) = call(sst, fn), call(ost, fn)
    if ea is not None or eb is not None:
        assert ea is not None and eb is not None, f"scipy: {ea!r}, drop-in: {eb!r}"
        assert isinstance(eb, type(ea)) or (isinstance(ea, ValueError) and type(eb) is ValueError), (ea, eb)
        return
    same(a, b, tol)
    if warn:
        assert wa == wb


# -- strategies ---------------------------------------------------------------------------

finite = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
batch_shapes = st.sampled_from([(), (1,), (3,), (2, 3), (0,)])


@st.composite
def arrays(draw, tail, shape=None):
    shape = draw(batch_shapes) if shape is None else shape
    return draw(hnp.arrays(np.float64, shape + tail, elements=finite))


@st.composite
def quats(draw, shape=None):
    q = draw(arrays((4,), shape))
    return np.where(np.linalg.norm(q, axis=-1, keepdims=True) > 1e-3, q, [0.0, 0.0, 0.0, 1.0])


EDGE_QUATS = [
    [0, 0, 0, 1], [0, 0, 0, -1], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [1, 1, 0, 0],
    [1e-12, 0, 0, 1], [0.5, 0.5, 0.5, -0.5], [1e-150, 0, 0, 1e-150], [1e150, 1e150, 0, 0],
    np.sin(np.pi / 4) * np.array([0, 1, 0, 1]),
]  # fmt: skip
MALFORMED = [[0, 0, 0, 0], [1, 2, 3], [[1, 2, 3, 4], [5, 6, 7]], "abcd", [np.nan, 0, 0, 1], np.ones((2, 5)), [1j, 0, 0, 1]]
SEQS = ["xyz", "zyx", "ZYX", "XYZ", "zxz", "ZXZ", "yxy", "x", "xy", "Zy"]


# -- signatures ---------------------------------------------------------------------------


@pytest.mark.parametrize("cls", ["Rotation", "Slerp", "RotationSpline"])
def test_public_signatures_match_scipy(cls):
    strip = lambda sig: [(p.name, p.kind, p.default) for p in sig.parameters.values()]  # noqa: E731
    a, b = getattr(sst, cls), getattr(ost, cls)
    names = [n for n in dir(a) if not n.startswith("_") or n in ("__init__", "__call__", "__getitem__", "__setitem__",
             "__pow__", "__mul__", "__getstate__", "__setstate__", "__len__", "__iter__", "__bool__", "__repr__")]  # fmt: skip
    for name in names:
        if name in ("MAX_ITER", "TOL"):
            continue
        fa, fb = getattr(a, name), getattr(b, name)
        if isinstance(inspect.getattr_static(a, name), property):
            assert isinstance(inspect.getattr_static(b, name), property), name
            continue
        if inspect.isroutine(fa) and not isinstance(inspect.getattr_static(a, name), type(object.__init__)):
            assert strip(inspect.signature(fa)) == strip(inspect.signature(fb)), name
            assert type(inspect.getattr_static(a, name)) is type(inspect.getattr_static(b, name)), name


# -- construction and export --------------------------------------------------------------


@fast
@given(quats(), st.booleans(), st.booleans())
def test_quat_round_trip(q, scalar_first, canonical):
    agree(lambda m: m.Rotation.from_quat(q, scalar_first=scalar_first).as_quat(canonical, scalar_first=scalar_first))
    agree(lambda m: m.Rotation(q, scalar_first=scalar_first))


@pytest.mark.parametrize("q", EDGE_QUATS + MALFORMED, ids=repr)
def test_quat_edge_and_malformed(q):
    agree(lambda m: m.Rotation.from_quat(q))
    agree(lambda m: m.Rotation.from_quat(q).as_quat(canonical=True))


@fast
@given(quats())
def test_conversions(q):
    for fn in ("as_matrix", "magnitude"):
        agree(lambda m: getattr(m.Rotation.from_quat(q), fn)())
    if q.size and np.max(sst.Rotation.from_quat(q).magnitude()) < np.pi - 1e-6:  # half turns: either sign
        agree(lambda m: m.Rotation.from_quat(q).as_rotvec())
        agree(lambda m: m.Rotation.from_quat(q).as_mrp())
        agree(lambda m: m.Rotation.from_quat(q).as_rotvec(degrees=True), tol=TOL * 180)
    agree(lambda m: m.Rotation.from_matrix(m.Rotation.from_quat(q).as_matrix()))
    agree(lambda m: m.Rotation.from_rotvec(m.Rotation.from_quat(q).as_rotvec()))
    agree(lambda m: m.Rotation.from_mrp(m.Rotation.from_quat(q).as_mrp()))


@fast
@given(arrays((3,)), st.booleans())
def test_from_rotvec(v, degrees):
    agree(lambda m: m.Rotation.from_rotvec(v * (30 if degrees else 1), degrees=degrees), tol=TOL * 8)


@fast
@given(arrays((3, 3)))
def test_from_matrix_general(mat):
    ok = np.all(np.linalg.det(mat) > 1e-3) if mat.size else True
    if ok and mat.size and np.max(np.linalg.cond(mat)) < 1e3:
        agree(lambda m: m.Rotation.from_matrix(mat), tol=1e-9)


@pytest.mark.parametrize("mat", [np.eye(3) * 2, -np.eye(3), np.zeros((3, 3)), np.eye(4), np.ones(3), np.eye(3)[None]])
def test_from_matrix_edge(mat):
    agree(lambda m: m.Rotation.from_matrix(mat))


@fast
@given(arrays((3,)), st.sampled_from(SEQS), st.booleans())
def test_euler(angles, seq, degrees):
    n = len(seq)
    a = angles[..., :n] * (50 if degrees else 1)
    agree(lambda m: m.Rotation.from_euler(seq, a, degrees=degrees), tol=TOL * 8)
    if n == 3:
        # angles differ only in ranges at +-pi and near gimbal lock: compare the rotations they give
        r = sst.Rotation.from_euler(seq, a, degrees=degrees)
        for m in MODULES.values():
            back = m.Rotation.from_euler(seq, m.Rotation.from_quat(r.as_quat()).as_euler(seq, degrees, suppress_warnings=True), degrees)
            same_rotations(r, sst.Rotation.from_quat(back.as_quat()), tol=1e-6 if m is sst else TOL * 8)


@pytest.mark.parametrize("seq", ["xyz", "ZYX", "zxz", "XYX"])
@pytest.mark.parametrize("middle", [0.0, np.pi / 2, -np.pi / 2, np.pi])
def test_gimbal_lock_warns_and_zeroes_the_third_angle(seq, middle):
    if (seq[0] == seq[2]) == (abs(middle) == np.pi / 2):
        return
    a = [0.3, middle, 0.2]
    agree(lambda m: m.Rotation.from_euler(seq, a).as_euler(seq), tol=1e-12)
    agree(lambda m: m.Rotation.from_euler(seq, a).as_euler(seq, suppress_warnings=True), tol=1e-12)


@pytest.mark.parametrize("seq,angles", [("xyz", [1, 2]), ("xYz", [1, 2, 3]), ("xxz", [1, 2, 3]), ("", []),
                                        ("xyzx", [1, 2, 3, 4]), ("x", [1, 2]), ("x", 1), ("x", [[1]]), ("xy", [[1, 2]]),
                                        (3, [1, 2, 3]), ("xyz", [[[1, 2, 3]]])])  # fmt: skip
def test_euler_shapes_and_errors(seq, angles):
    agree(lambda m: m.Rotation.from_euler(seq, angles))
    agree(lambda m: m.Rotation.identity().as_euler(seq))


@fast
@given(arrays((3,), ()), st.sampled_from(["e", "extrinsic", "i", "intrinsic"]), st.integers(1, 3))
def test_davenport(angles, order, n):
    axes = sst.Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix()[:n]
    agree(lambda m: m.Rotation.from_davenport(axes, order, angles[:n]), tol=TOL * 8)
    if n == 3:
        r = sst.Rotation.from_davenport(axes, order, angles)
        for m in MODULES.values():
            got = m.Rotation.from_quat(r.as_quat()).as_davenport(axes, order, suppress_warnings=True)
            same_rotations(r, sst.Rotation.from_davenport(axes, order, got), tol=1e-6)


@pytest.mark.parametrize("axes,order,angles", [(np.eye(3), "E", [1, 2, 3]), (np.eye(3), 1, [1, 2, 3]),
                                               ([1, 0, 0], "e", [1, 2]), (np.eye(4), "e", [1, 2, 3, 4]),
                                               ([[1, 0, 0], [1, 0, 0], [0, 0, 1]], "e", [1, 2, 3]),
                                               ([2, 0, 0], "e", 1), (np.eye(3), "e", [[1, 2, 3]])])  # fmt: skip
def test_davenport_edge(axes, order, angles):
    agree(lambda m: m.Rotation.from_davenport(axes, order, angles))
    agree(lambda m: m.Rotation.identity().as_davenport(np.asarray(axes, float)[:2], "e"))


# -- operations ---------------------------------------------------------------------------


@fast
@given(quats(), quats(), st.booleans())
def test_compose_inv_apply_approx_equal(p, q, inverse):
    agree(lambda m: m.Rotation.from_quat(p) * m.Rotation.from_quat(q))
    agree(lambda m: m.Rotation.from_quat(p).inv())
    agree(lambda m: m.Rotation.from_quat(p).apply(q[..., :3], inverse=inverse), tol=TOL * 16)
    agree(lambda m: m.Rotation.from_quat(p).approx_equal(m.Rotation.from_quat(q)))
    agree(lambda m: m.Rotation.from_quat(p).approx_equal(m.Rotation.from_quat(p), atol=1, degrees=True))


def test_operation_edges():
    one = lambda m: m.Rotation.from_rotvec([1, 0, 0])  # noqa: E731
    agree(lambda m: one(m) * 3)
    agree(lambda m: one(m) @ one(m))
    agree(lambda m: m.Rotation.identity(2) * m.Rotation.identity(3))
    agree(lambda m: m.Rotation.identity().apply([1, 2]))
    agree(lambda m: m.Rotation.identity(2).apply(np.ones((3, 3))))
    agree(lambda m: m.Rotation.identity().apply([[1, 2, 3]]))
    agree(lambda m: m.Rotation.identity().approx_equal(m.Rotation.identity(), degrees=True))
    for n in (0, 1, -1, 0.5, 2.5, -3, np.array([2.0]), np.array([2.0, 3.0])):
        agree(lambda m: one(m) ** n)
    agree(lambda m: pow(one(m), 2, 3))
    assert bool(ost.Rotation.identity(0)) and ost.Rotation.identity() != ost.Rotation.identity()


@fast
@given(quats(shape=(5,)), st.floats(-3, 3))
def test_pow(q, n):
    assume(np.max(sst.Rotation.from_quat(q).magnitude()) < np.pi - 1e-6)  # a half turn's axis sign is free
    agree(lambda m: m.Rotation.from_quat(q) ** n, tol=TOL * 32)


# -- batch behaviour ------------------------------------------------------------------------


def test_single_len_index_iter():
    for expr in (len, list, lambda r: r[0], lambda r: r.__setitem__(0, r)):
        agree(lambda m: expr(m.Rotation.from_quat([0, 0, 0, 1])))
    q = np.random.default_rng(3).standard_normal((4, 3, 4))
    for index in (0, -1, 5, slice(1, 3), (0, 1), [True, False, True, False], np.array([1, 1, 0]),
                  np.array([True, False, True, False]), None, Ellipsis):  # fmt: skip
        agree(lambda m: m.Rotation.from_quat(q)[index])
    agree(lambda m: [r for r in m.Rotation.from_quat(q)][2])
    agree(lambda m: len(m.Rotation.from_quat(q)))
    for shape in ((4,), (1, 4), (2, 3, 4)):
        agree(lambda m: (m.Rotation.from_quat(np.ones(shape)).shape, m.Rotation.from_quat(np.ones(shape)).single))


@pytest.mark.parametrize("index,value", [(1, "single"), ([0, 2], "two"), (slice(0, 2), "single"), (5, "single"),
                                         (0, "two"), (0, 1.0)])  # fmt: skip
def test_setitem(index, value):
    def fn(m):
        r = m.Rotation.identity(3)
        v = {"single": m.Rotation.from_rotvec([1, 0, 0]), "two": m.Rotation.from_rotvec([[1, 0, 0], [0, 1, 0]])}
        r[index] = v.get(value, value)
        return r

    agree(fn)


def test_identity_random_concatenate():
    for kw in ({}, {"num": 3}, {"shape": (2, 3)}, {"shape": 3}, {"num": 0}, {"num": 1}, {"num": 3, "shape": 2}, {"num": -1}):
        agree(lambda m: m.Rotation.identity(**kw))
    agree(lambda m: (m.Rotation.random().shape, m.Rotation.random().single))
    for args, kw in [((3, 0), {}), ((3,), {"rng": 0}), ((3,), {"random_state": 0}),
                     ((), {"shape": (2, 3), "rng": 1}), ((3,), {"shape": 3}), ((2, "generator"), {})]:  # fmt: skip
        fresh = lambda: tuple(np.random.default_rng(4) if a == "generator" else a for a in args)  # noqa: E731
        agree(lambda m: m.Rotation.random(*fresh(), **kw))
    for rots in ("list", "single", "batch", "empty", "bad", "nd"):
        agree(lambda m: m.Rotation.concatenate({
            "list": [m.Rotation.identity(), m.Rotation.random(2, rng=1)], "single": m.Rotation.identity(),
            "batch": m.Rotation.identity(2), "empty": [], "bad": [1],
            "nd": [m.Rotation.identity(shape=(2, 3)), m.Rotation.identity(shape=(1, 3))]}[rots]))  # fmt: skip


def test_pickle_getstate_repr():
    for r in (ost.Rotation.random(rng=2), ost.Rotation.random(3, rng=2), ost.Rotation.random(shape=(2, 2), rng=2)):
        s = sst.Rotation.from_quat(r.as_quat())
        same_rotations(s, pickle.loads(pickle.dumps(r)))
        state, sstate = r.__getstate__(), s.__getstate__()
        assert state[1] == sstate[1] and state[0].shape == sstate[0].shape
        np.testing.assert_allclose(state[0], sstate[0], atol=TOL)
        assert re.sub(r"\d", "0", repr(r)) == re.sub(r"\d", "0", repr(s))
    assert repr(ost.Rotation.identity(0)) == repr(sst.Rotation.identity(0))
    assert repr(ost.Rotation.identity(2)) == repr(sst.Rotation.identity(2))


# -- mean, reduce, groups, alignment ----------------------------------------------------------


@fast
@given(quats(shape=(6,)), hnp.arrays(np.float64, (6,), elements=st.floats(0.1, 5)))
def test_mean(q, w):
    r = sst.Rotation.from_quat(q)
    spread = r.mean().inv() * r
    try:
        gap = float(orientation.Rotation.from_quat(q, scalar_first=False).mean(return_info=True)[1].gap)
    except ValueError:  # no unique mean
        gap = 0.0
    # a unique mean, well separated and well conditioned (the mean moves by about eps / gap)
    if np.max(spread.magnitude()) < 2.5 and gap > 1e-6:
        agree(lambda m: m.Rotation.from_quat(q).mean(), tol=1e-9)
        agree(lambda m: m.Rotation.from_quat(q).mean(w), tol=1e-9)


def test_mean_axes_and_errors():
    q = np.random.default_rng(5).standard_normal((2, 3, 4)) * 0.1 + [0, 0, 0, 1]
    for kw in ({"axis": 1}, {"axis": 0}, {"axis": (0, 1)}, {"axis": ()}, {"axis": 2}, {"axis": [0]},
               {"weights": np.ones(3)}, {"weights": np.ones((2, 1))}, {"weights": -np.ones(3)}):  # fmt: skip
        agree(lambda m: m.Rotation.from_quat(q).mean(**kw), tol=1e-9)
    for kw in ({"weights": [1, 2]}, {"weights": 5.0}, {"weights": [-1, 1, 1]}, {"weights": [np.nan, 1, 1]}):
        agree(lambda m: m.Rotation.identity(3).mean(**kw))
    agree(lambda m: m.Rotation.identity(0).mean())
    agree(lambda m: m.Rotation.identity().mean(axis=0))


@pytest.mark.parametrize("group", ["I", "O", "T", "C1", "C4", "D1", "D3", "D6", "C0", "Q", 3, "D", "Cx"])
@pytest.mark.parametrize("axis", ["Z", "x", "y", "w"])
def test_create_group(group, axis):
    agree(lambda m: m.Rotation.create_group(group, axis), tol=TOL * 8)


@fast
@given(quats(shape=(5,)))
def test_reduce(q):
    for left, right in (("O", None), (None, "C4"), ("D3", "T"), (None, None)):
        def fn(m, left=left, right=right):
            g = lambda name: None if name is None else m.Rotation.create_group(name)  # noqa: E731
            rot, li, ri = m.Rotation.from_quat(q).reduce(g(left), g(right), return_indices=True)
            return rot.magnitude(), None if li is None else li.shape, None if ri is None else ri.shape

        agree(fn, tol=1e-9)
    agree(lambda m: m.Rotation.from_quat(q[0]).reduce(m.Rotation.create_group("C2"), return_indices=True)[1:])


@fast
@given(hnp.arrays(np.float64, (4, 3), elements=finite), quats(shape=()), hnp.arrays(np.float64, (4,), elements=st.floats(0.1, 5)))
def test_align_vectors(b, q, w):
    if np.min(np.linalg.norm(b, axis=-1)) < 0.1 or np.linalg.svd(b, compute_uv=False)[1] < 0.1:
        return
    a = sst.Rotation.from_quat(q).apply(b) + 0.01 * np.sin(b)
    agree(lambda m: m.Rotation.align_vectors(a, b), tol=1e-9)
    agree(lambda m: m.Rotation.align_vectors(a, b, w, return_sensitivity=True), tol=1e-7)
    agree(lambda m: m.Rotation.align_vectors(a, b, [np.inf, 1, 2, 3]), tol=1e-9)
    if a[0] @ b[0] > -0.99 * np.linalg.norm(a[0]) * np.linalg.norm(b[0]):  # antiparallel: no unique shortest arc
        agree(lambda m: m.Rotation.align_vectors(a[0], b[0]), tol=1e-9)


@pytest.mark.parametrize("a,b,kw", [([1, 0, 0], [1, 0], {}), ([[1, 0, 0], [0, 1, 0]], [[0, 1, 0], [1, 0, 0]], {"weights": [np.inf, np.inf]}),
                                    ([[1, 0, 0], [0, 1, 0]], [[0, 1, 0], [1, 0, 0]], {"weights": [-1, 1]}),
                                    ([[1, 0, 0]], [[0, 1, 0]], {"return_sensitivity": True}), ([0, 0, 0], [0, 1, 0], {}),
                                    (np.ones((2, 2, 3)), np.ones((2, 2, 3)), {}),
                                    ([[1, 0, 0], [2, 0, 0]], [[0, 1, 0], [0, 2, 0]], {})])  # fmt: skip
def test_align_vectors_edge(a, b, kw):
    agree(lambda m: m.Rotation.align_vectors(a, b, **kw), tol=1e-9)


# -- interpolation ------------------------------------------------------------------------------


def test_slerp_quaternions_have_scipys_sign():
    """Slerp's quaternions as scipy's, sign included (scipy's ``r_k exp(alpha v_k)``), for
    keys on both sides of each other's hemisphere, between keys and on them."""
    g = np.random.default_rng(21)
    q = g.standard_normal((8, 4))
    times = np.cumsum(g.uniform(0.2, 1.5, 8))
    ts = np.concatenate([g.uniform(times[0], times[-1], 200), times])
    agree(lambda m: m.Slerp(times, m.Rotation.from_quat(q))(ts).as_quat(), tol=1e-12)
    agree(lambda m: m.Slerp(times, m.Rotation.from_quat(q))(ts[3]).as_quat(), tol=1e-12)


@settings(max_examples=15)
@given(quats(shape=(5,)), hnp.arrays(np.float64, (5,), elements=st.floats(0.1, 2)), hnp.arrays(np.float64, (7,), elements=st.floats(0, 1)))
def test_slerp_and_spline(q, dt, u):
    # keys a trajectory of turns below ~1 rad each: there scipy's iteration for the spline's
    # knot rates converges; over larger turns it stops short of C2 continuity (its angular
    # acceleration jumps at the knots), and orientation's own tests check continuity instead
    steps = sst.Rotation.from_rotvec(0.3 * sst.Rotation.from_quat(q).as_rotvec())
    path = [steps[0]]
    for n in range(1, len(q)):
        path.append(steps[n] * path[-1])
    q = sst.Rotation.concatenate(path).as_quat()
    times = np.cumsum(dt)
    ts = times[0] + u * (times[-1] - times[0])
    agree(lambda m: m.Slerp(times, m.Rotation.from_quat(q))(ts), tol=1e-12)
    agree(lambda m: m.Slerp(times, m.Rotation.from_quat(q))(ts[0]), tol=1e-12)
    for order in (0, 1, 2):
        # scipy stops solving for the rates at a step of 1e-9 (RotationSpline.TOL), orientation at 1e-14;
        # the difference grows through the second derivative
        agree(lambda m: m.RotationSpline(times, m.Rotation.from_quat(q))(ts, order), tol=1e-4)
        agree(lambda m: m.RotationSpline(times, m.Rotation.from_quat(q))(ts[0], order), tol=1e-4)
    outside = [times[0] - 0.3, times[-1] + 0.2]
    agree(lambda m: m.RotationSpline(times, m.Rotation.from_quat(q))(outside), tol=1e-4)
    agree(lambda m: m.Slerp(times, m.Rotation.from_quat(q))(outside))


def test_interpolator_errors():
    rs = lambda m, n=4: m.Rotation.random(n, rng=0)  # noqa: E731
    t = [0, 1, 2, 3]
    for cls in ("Slerp", "RotationSpline"):
        for fn in (lambda m: getattr(m, cls)(t, rs(m)[0]), lambda m: getattr(m, cls)([0], rs(m, 1)),
                   lambda m: getattr(m, cls)([0, 1], rs(m)), lambda m: getattr(m, cls)([0, 0, 1, 2], rs(m)),
                   lambda m: getattr(m, cls)([t], rs(m)), lambda m: getattr(m, cls)(t, m.Rotation.identity(shape=(4, 2))),
                   lambda m: getattr(m, cls)(t, rs(m))([[1.5]]), lambda m: getattr(m, cls)(t, rs(m))([]),
                   lambda m: getattr(m, cls)(t, rs(m)).times):  # fmt: skip
            agree(fn)
    agree(lambda m: m.Slerp(t, rs(m))(3.5))
    agree(lambda m: m.Slerp(t, rs(m))(np.nan))
    agree(lambda m: m.RotationSpline(t, rs(m))(1.5, 3))
    agree(lambda m: (m.Slerp(t, rs(m)).timedelta, m.Slerp(t, rs(m)).rotvecs, m.Slerp(t, rs(m)).rotations))


# -- deliberate differences (docs/scipy.md) --------------------------------------------------------


@pytest.mark.parametrize("fn", [
    lambda m: m.Rotation.from_quat([np.inf, 0, 0, 1]),
    lambda m: m.Rotation.from_rotvec([np.nan, 0, 0]),
    lambda m: m.Rotation.from_rotvec([1, 0, 0]) ** np.nan,
    lambda m: m.Rotation.identity(3).mean([0, 0, 0]),
    lambda m: m.Rotation.from_quat([[0, 0, 0, 1], [1, 0, 0, 0]]).mean(),
    lambda m: m.Slerp([0, 1, 2, np.nan], m.Rotation.random(4, rng=0)),
    lambda m: m.RotationSpline([0, 1], m.Rotation.random(2, rng=0))(np.nan, 1),
])  # fmt: skip
def test_scipy_returns_nan_or_arbitrary_where_dropin_raises(fn):
    assert call(sst, fn)[1] is None
    with pytest.raises(ValueError):
        fn(ost)


@pytest.mark.parametrize(
    "q, message",
    [
        ([1j, 0, 0, 1], r"^expected `quat` as an array of real numbers, got an array of dtype complex128$"),
        (["a", "b", "c", "d"], r"^expected `quat` as an array of real numbers: could not convert string to float: .*'a'"),
        ([[1, 0, 0, 1], [1, 0]], r"^expected `quat` as an array of real numbers, got a ragged sequence \(setting an"),
    ],
)
def test_messages_for_what_is_not_real_numbers(q, message):
    agree(lambda m: m.Rotation.from_quat(q))  # scipy's exception class: ValueError
    with pytest.raises(ValueError, match=message):
        ost.Rotation.from_quat(q)


def test_repeated_composition_stays_unit_as_scipy_does():
    """scipy's own stability test, through the drop-in: both stay on the unit sphere."""
    r, rs = ost.Rotation.random(100, rng=0), ost.Rotation.random(100, rng=1)
    sr, srs = sst.Rotation.from_quat(r.as_quat()), sst.Rotation.from_quat(rs.as_quat())
    for _ in range(50):
        rs, srs = rs * r * rs, srs * sr * srs
        assert np.max(np.abs(np.linalg.norm(rs.as_quat(), axis=-1) - 1)) <= 6 * EPS
    assert np.max(np.abs(np.linalg.norm(srs.as_quat(), axis=-1) - 1)) <= 6 * EPS
    one = ost.Rotation.identity()
    assert np.array_equal((rs * one).as_quat(), rs.as_quat())


def test_scalar_quaternion_is_a_value_error():
    with pytest.raises(IndexError):
        sst.Rotation.from_quat(3.0)
    with pytest.raises(ValueError):
        ost.Rotation.from_quat(3.0)


def test_dropin_more_exact():
    tiny, huge = [1e-200, 0, 0, 1e-200], [1e200, 1e200, 0, 0]
    with pytest.raises(ValueError):
        sst.Rotation.from_quat(tiny)  # scipy: "zero norm"
    same_rotations(sst.Rotation.from_quat([1, 0, 0, 1]), ost.Rotation.from_quat(tiny))
    same_rotations(sst.Rotation.from_quat([1, 1, 0, 0]), ost.Rotation.from_quat(huge))
    a = sst.Rotation.align_vectors([1, 0, 0], [0, 1, 0])[1]
    assert ost.Rotation.align_vectors([1, 0, 0], [0, 1, 0])[1] <= a
    b = np.random.default_rng(3).standard_normal((5, 3))
    turn = sst.Rotation.from_rotvec([0.3, -0.2, 0.9])
    assert sst.Rotation.align_vectors(turn.apply(b) * 1e-200, b * 1e-200)[0].magnitude() == 0.0  # scipy: identity
    with pytest.raises(np.linalg.LinAlgError):
        sst.Rotation.align_vectors(turn.apply(b) * 1e200, b * 1e200)
    for scale in (1e-200, 1e200):
        same_rotations(turn, ost.Rotation.align_vectors(turn.apply(b) * scale, b * scale)[0])
    r = ost.Rotation.from_euler("xyz", [0.3, np.pi / 2 - 1e-9, 0.2])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        angles = r.as_euler("xyz")  # scipy warns within 1e-7 of the lock and zeroes the third angle
    same_rotations(sst.Rotation.from_quat(r.as_quat()), ost.Rotation.from_euler("xyz", angles))


# -- scipy's words: exception classes, message phrases, warnings ----------------------------------


def raises_alike(fn, phrase, exc=ValueError):
    """Both raise ``exc`` (scipy's class) and both messages contain scipy's ``phrase``."""
    for m in MODULES.values():
        with pytest.raises(exc) as info:
            fn(m)
        assert phrase in str(info.value), (m.__name__, str(info.value))


R = lambda m: m.Rotation  # noqa: E731
ROTATION_BAD = [
    (lambda m: R(m).from_quat([1, 2, 3]), "Expected `quat` to have shape", ValueError),
    (lambda m: R(m).from_quat([0, 0, 0, 0]), "Found zero norm quaternions in `quat`", ValueError),
    (lambda m: R(m).from_quat([[0, 0, 0, 1], [0, 0, 0, 0]]), "Found zero norm quaternions in `quat`", ValueError),
    (lambda m: R(m)([1, 2, 3]), "Expected `quat` to have shape", ValueError),
    (lambda m: R(m).from_matrix(np.eye(4)), "Expected `matrix` to have shape", ValueError),
    (lambda m: R(m).from_matrix(np.diag([-1.0, 1, 1])), "Non-positive determinant (left-handed or null coordinate frame) in rotation matrix 0", ValueError),
    (lambda m: R(m).from_matrix(np.stack([np.eye(3), np.diag([1.0, 1, -1])])), "Non-positive determinant (left-handed or null coordinate frame) in rotation matrix 1", ValueError),
    (lambda m: R(m).from_matrix(np.zeros((3, 3))), "Non-positive determinant", ValueError),
    (lambda m: R(m).from_rotvec([1, 2]), "Expected `rot_vec` to have shape", ValueError),
    (lambda m: R(m).from_rotvec(np.zeros((2, 4))), "Expected `rot_vec` to have shape", ValueError),
    (lambda m: R(m).from_mrp([1, 2]), "Expected `mrp` to have shape", ValueError),
    (lambda m: R(m).from_euler("xyzz", [1, 2, 3, 4]), "Expected axis specification to be a non-empty string of upto 3 characters", ValueError),
    (lambda m: R(m).from_euler("xYz", [1, 2, 3]), "Expected axes from `seq` to be from ['x', 'y', 'z'] or ['X', 'Y', 'Z'], got xYz", ValueError),
    (lambda m: R(m).from_euler("abc", [1, 2, 3]), "Expected axes from `seq` to be from", ValueError),
    (lambda m: R(m).from_euler("xxz", [1, 2, 3]), "Expected consecutive axes to be different, got xxz", ValueError),
    (lambda m: R(m).from_euler("xyz", [1, 2]), "Expected last dimension of `angles` to match number of sequence axes specified, got 2", ValueError),
    (lambda m: R(m).identity().as_euler("xy"), "Expected 3 axes, got xy.", ValueError),
    (lambda m: R(m).identity().as_euler("xyx y"[:4]), "Expected 3 axes", ValueError),
    (lambda m: R(m).identity().as_euler("xYz"), "Expected axes from `seq` to be from", ValueError),
    (lambda m: R(m).from_davenport(np.eye(4)[:, :3], "e", [1, 2, 3, 4]), "Expected up to 3 axes, got 4", ValueError),
    (lambda m: R(m).from_davenport(np.zeros((3, 4)), "e", [1, 2, 3]), "Axes must be vectors of length 3", ValueError),
    (lambda m: R(m).from_davenport([[1, 0, 0], [1, 1, 0], [0, 0, 1]], "e", [1, 2, 3]), "Consecutive axes must be orthogonal.", ValueError),
    (lambda m: R(m).from_davenport(np.eye(3), "e", [1, 2]), "Expected `angles` to match number of axes", ValueError),
    (lambda m: R(m).from_davenport(np.tile(np.eye(3), (5, 1, 1)), "e", np.zeros((4, 3))), "Expected `angles` to match number of axes", ValueError),
    (lambda m: R(m).from_davenport(np.eye(3), "x", [1, 2, 3]), "order should be 'e'/'extrinsic' for extrinsic sequences or 'i'/", ValueError),
    (lambda m: R(m).identity().as_davenport(np.eye(3)[:2], "e"), "Expected 3 axes, got", ValueError),
    (lambda m: R(m).identity().as_davenport(np.zeros((3, 4)), "e"), "Axes must be vectors of length 3", ValueError),
    (lambda m: R(m).random(3).as_davenport(np.eye(3), "x"), "order should be 'e'/'extrinsic'", ValueError),
    (lambda m: R(m).identity(shape=2.0), "`shape` must be an int or a tuple of ints or None.", ValueError),
    (lambda m: R(m).identity(shape=[2, 3]), "`shape` must be an int or a tuple of ints or None.", ValueError),
    (lambda m: R(m).identity(2, shape=2), "Only one of `num` or `shape` can be specified.", ValueError),
    (lambda m: R(m).identity(-1), "negative dimensions are not allowed", ValueError),
    (lambda m: R(m).identity("2"), "Argument 'num' has incorrect type (expected int, got str)", TypeError),
    (lambda m: R(m).random(shape=2.0), "`shape` must be an int or a tuple of ints or None.", ValueError),
    (lambda m: R(m).random(shape=[2, 3]), "`shape` must be an int or a tuple of ints or None.", ValueError),
    (lambda m: R(m).random(2, shape=2), "Only one of `num` or `shape` can be specified.", ValueError),
    (lambda m: R(m).random(-1), "negative dimensions are not allowed", ValueError),
    (lambda m: R(m).random(2) * R(m).random(3), "Cannot broadcast (2,) rotations in first to (3,) rotations in second object.", ValueError),
    (lambda m: R(m).random(2).apply(np.zeros((3, 3))), "Cannot broadcast", ValueError),
    (lambda m: R(m).identity(2).approx_equal(R(m).identity(3)), "Expected broadcastable shapes in both rotations", ValueError),
    (lambda m: R(m).random(2).apply(np.zeros((3, 2))), "Expected input of shape (..., 3), got (3, 2).", ValueError),
    (lambda m: R(m).random(3).mean([1, 2]), "Expected `weights` to have number of values equal to number of rotations", ValueError),
    (lambda m: R(m).random(3).mean(np.ones((3, 1))), "Expected `weights` to be 1 dimensional", ValueError),
    (lambda m: R(m).random(3).mean([1, 2, -1]), "`weights` must be non-negative.", ValueError),
    (lambda m: R(m).align_vectors(np.zeros((2, 3)), np.zeros((3, 3))), "Expected inputs `a` and `b` to have same shapes, got (2, 3) and (3, 3) respectively", ValueError),
    (lambda m: R(m).align_vectors(np.eye(3), np.eye(3), weights=[1, 2]), "Expected `weights` to have number of values equal to number of input vectors, got 2 values and 3 vectors.", ValueError),
    (lambda m: R(m).align_vectors(np.eye(3), np.eye(3), weights=[[1, 2, 3]]), "Expected `weights` to be 1 dimensional", ValueError),
    (lambda m: R(m).align_vectors(np.eye(3), np.eye(3), weights=[1, 2, -1]), "`weights` may not contain negative values", ValueError),
    (lambda m: R(m).align_vectors([[0, 0, 0]], [[1, 0, 0]]), "Cannot align zero length primary vectors", ValueError),
    (lambda m: R(m).align_vectors([[1, 0, 0], [0, 1, 0]], [[0, 0, 0], [1, 0, 0]], weights=[np.inf, 1]), "Cannot align zero length primary vectors", ValueError),
]  # fmt: skip


@pytest.mark.parametrize("fn,phrase,exc", ROTATION_BAD, ids=[b[1][:40] for b in ROTATION_BAD])
def test_errors_in_scipys_words(fn, phrase, exc):
    raises_alike(fn, phrase, exc)


@pytest.mark.parametrize("call_", [
    lambda m: m.Rotation.from_euler("xyz", [0.1, np.pi / 2, 0.2]).as_euler("xyz"),
    lambda m: m.Rotation.from_euler("ZXZ", [[0.1, 0.0, 0.2], [0.1, 0.5, 0.2]]).as_euler("ZXZ"),
    lambda m: m.Rotation.from_euler("xyz", [0.1, np.pi / 2, 0.2]).as_davenport(np.eye(3), "e"),
])  # fmt: skip
def test_gimbal_warning_category_and_words(call_):
    """scipy's filters keep working: the warning is a UserWarning beginning "Gimbal lock detected"."""
    for m in MODULES.values():
        with pytest.warns(UserWarning, match=r"^Gimbal lock detected"):
            call_(m)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            warnings.filterwarnings("ignore", "Gimbal lock")
            call_(m)


def test_davenport_batched_axes():
    rng = np.random.default_rng(2)
    frames = sst.Rotation.random(5, rng=3).as_matrix()  # rows: orthonormal axes, batched
    angles = rng.uniform(-1, 1, (5, 3))
    for order in ("e", "intrinsic"):
        agree(lambda m: m.Rotation.from_davenport(frames, order, angles), tol=8 * TOL)
        agree(lambda m: m.Rotation.from_davenport(frames, order, angles[0]), tol=8 * TOL)  # angles broadcast
        agree(lambda m: m.Rotation.from_davenport(frames[:, :2], order, angles[:, :2]), tol=8 * TOL)
        agree(lambda m: m.Rotation.from_davenport(frames[:, :1], order, angles[:, :1]), tol=8 * TOL)
        agree(lambda m: m.Rotation.from_davenport(np.stack([frames[0]] * 3 + [frames[1]] * 2), order, angles), tol=8 * TOL)
        # scipy 1.17's NumPy path takes batched axes in as_davenport for rotations of 2+ batch axes
        r = sst.Rotation.random(shape=(4, 5), rng=1)
        agree(lambda m: m.Rotation.from_quat(r.as_quat()).as_davenport(frames, order), tol=64 * TOL)


def test_difference_as_davenport_batched_axes_on_one_batch_axis():
    """scipy 1.17 (NumPy) raises "Buffer has wrong number of dimensions" for batched axes
    with a single rotation or a 1-D batch; the drop-in broadcasts them as scipy documents."""
    frames = sst.Rotation.random(5, rng=3).as_matrix()
    q = sst.Rotation.random(5, rng=4).as_quat()
    with pytest.raises(ValueError, match="Buffer has wrong number of dimensions"):
        sst.Rotation.from_quat(q).as_davenport(frames, "e")
    got = ost.Rotation.from_quat(q).as_davenport(frames, "e")
    want = [sst.Rotation.from_quat(q[i]).as_davenport(frames[i], "e") for i in range(5)]
    np.testing.assert_allclose(got, want, rtol=0, atol=64 * TOL)
    single = ost.Rotation.from_quat(q[0]).as_davenport(frames, "e")
    np.testing.assert_allclose(single, [sst.Rotation.from_quat(q[0]).as_davenport(f, "e") for f in frames], rtol=0, atol=64 * TOL)


@pytest.mark.parametrize("num,shape", [(None, None), (3, None), (3.0, None), (None, 4), (None, (2, 3)), (None, ()), (0, None)])
def test_identity_and_random_shapes(num, shape):
    agree(lambda m: m.Rotation.identity(num, shape=shape))
    agree(lambda m: m.Rotation.random(num, rng=np.random.RandomState(5), shape=shape) if num != 3.0 else m.Rotation.identity())


def test_quaternion_signs_of_from_matrix_and_align_vectors_are_scipys():
    """scipy's from_matrix (and align_vectors, which solves through it) makes the largest
    quaternion component positive; the drop-in returns the same arrays."""
    exact = lambda fn: (lambda a, b: np.testing.assert_array_equal(np.sign(b), np.sign(a)))(fn(sst), fn(ost))  # noqa: E731
    m = sst.Rotation.random(500, rng=7).as_matrix()
    exact(lambda s: s.Rotation.from_matrix(m).as_quat())
    agree(lambda s: s.Rotation.from_matrix(m).as_quat())
    ties = sst.Rotation.from_rotvec(np.pi / 2 * np.vstack([np.eye(3), -np.eye(3)])).as_matrix()
    agree(lambda s: s.Rotation.from_matrix(ties).as_quat())
    agree(lambda s: s.Rotation.from_matrix(m[0]).as_quat())
    pairs = np.random.default_rng(9).standard_normal((100, 2, 4, 3))
    exact(lambda s: np.array([s.Rotation.align_vectors(a, b)[0].as_quat() for a, b in pairs]))
    agree(lambda s: np.array([s.Rotation.align_vectors(a, b, weights=[np.inf, 1, 1, 1])[0].as_quat() for a, b in pairs]), tol=1e-12)
    agree(lambda s: np.array([s.Rotation.align_vectors(a[0], b[0])[0].as_quat() for a, b in pairs]), tol=1e-12)


def test_read_only_quat_attribute_as_scipy_stores_it():
    for q in ([0, 0, 1, 1], np.random.default_rng(1).standard_normal((2, 3, 4))):
        agree(lambda m: m.Rotation.from_quat(q)._quat)
    r = ost.Rotation.from_quat([0.0, 0.0, 1.0, 1.0])
    with pytest.raises(ValueError):
        r._quat[0, 0] = 1.0  # a difference: scipy's is its writable storage
    with pytest.raises(AttributeError):
        r._quat = np.zeros((1, 4))


def test_setitem_reaches_no_other_object():
    """Assignment is in place (as scipy's, O(1) for one item), and no other object shares
    the array: results of operations, interpolators and transforms built from it stay."""
    base = ost.Rotation.random(4, rng=0)
    before, stored = base.as_quat(), base._r._q.copy()
    derived = [ost.RigidTransform.from_rotation(base), ost.RigidTransform.from_components([1, 2, 3], base), base[1:3],
               base[[0, 1]], base ** 1, ost.Rotation.concatenate(base), ost.Rotation.concatenate([base]), base.reduce()]
    slerp, spline = ost.Slerp(np.arange(4.0), base), ost.RotationSpline(np.arange(4.0), base)
    at, rate = slerp([0.5, 2.5]).as_quat(), spline([0.5, 2.5], 1)
    kept = [d.as_matrix() for d in derived]
    base[0] = ost.Rotation.identity()
    base[1:3] = ost.Rotation.identity()
    agree(lambda m: (lambda r: (r.__setitem__(slice(1, 3), m.Rotation.identity()), r.as_quat())[1])(m.Rotation.from_quat(before)))
    assert all(np.array_equal(k, d.as_matrix()) for k, d in zip(kept, derived))
    np.testing.assert_array_equal(derived[0]._p._q, stored)
    np.testing.assert_array_equal(slerp([0.5, 2.5]).as_quat(), at)
    np.testing.assert_array_equal(spline([0.5, 2.5], 1), rate)
    np.testing.assert_array_equal(base.as_quat()[3], before[3])


def test_difference_shape_takes_numpy_integers():
    with pytest.raises(ValueError, match="`shape` must be an int or a tuple of ints or None."):
        sst.Rotation.identity(shape=np.int64(2))
    assert ost.Rotation.identity(shape=np.int64(2)).shape == ost.Rotation.random(shape=np.int64(2)).shape == (2,)
    assert ost.RigidTransform.identity(shape=np.int64(2)).shape == (2,)


def test_difference_as_davenport_refuses_axes_off_orthogonal_either_way():
    """scipy's as_davenport compares the dot products with 1e-7 without their sign, so axes
    at 135 degrees pass; the drop-in refuses them (and anything beyond 16 eps) in scipy's words."""
    axes = np.array([[1.0, 0, 0], [-1, 1, 0], [0, 0, 1]])
    assert sst.Rotation.random(3, rng=0).as_davenport(axes, "e").shape == (3, 3)
    with pytest.raises(ValueError, match="^Consecutive axes must be orthogonal"):
        ost.Rotation.random(3, rng=0).as_davenport(axes, "e")
    with pytest.raises(ValueError, match="^Consecutive axes must be orthogonal"):
        ost.Rotation.random(3, rng=0).as_davenport(np.stack([axes] * 3), "e")


def test_sign_rule_single_item_is_its_row_of_a_batch():
    """The kernel behind scipy's sign gives a single quaternion the bits of its row."""
    from orientation import functional as F

    q = np.concatenate([ost.Rotation.random(200, rng=3)._r._q, -np.eye(4), np.sqrt(0.5) * np.array(
        [[1, 0, 0, -1], [0, 1, -1, 0], [-1, -1, 0, 0], [0, 0, 1, 1]])])  # fmt: skip
    batch = F.quat_largest_positive(q)
    assert all(np.array_equal(F.quat_largest_positive(q[i]), batch[i]) for i in range(len(q)))
    k = np.argmax(np.abs(batch[:, [1, 2, 3, 0]]), axis=-1)  # the largest of x, y, z, w (first on ties)
    assert np.all(batch[:, [1, 2, 3, 0]][np.arange(len(q)), k] > 0)
    assert np.all((batch == q).all(axis=-1) | (batch == -q).all(axis=-1))
