"""The C twins of the single-item paths (``orientation._single``): built, and bit for bit
the plain-Python path they stand in for, on every input; every other input and every
error goes to the Python function unchanged."""

from __future__ import annotations

import copy
import ctypes
import ctypes.util
import inspect
import itertools
import math
import pickle
import platform
import typing
import warnings
import weakref
import re
import shutil
import sysconfig

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from orientation import Rotation, ops
from orientation.functional import euler
from orientation.functional import interpolation as fi
from tests import edge_cases
from tests.registry import OPERATIONS

try:
    from orientation import _single
except ImportError:
    _single = None

# Without a C compiler the package installs without its C twins (single items then take
# the Python path, which the other test modules cover); with one, they must be there.
_CC = (sysconfig.get_config_var("CC") or "cc").split()[0]
pytestmark = pytest.mark.skipif(
    _single is None and shutil.which(_CC) is None,
    reason=f"no C compiler ({_CC}) to build orientation._single with: single items take the Python path",
)

#: the functions with a C twin: the ``twin`` facets of the registry of operations
TWINS = list(dict.fromkeys(op.twin for op in OPERATIONS if op.twin is not None))
#: those that take one quaternion
QUAT_TWINS = [twin for twin in TWINS if list(inspect.signature(twin).parameters) == ["q"]]


def bits(x) -> tuple:
    """Type, dtype, shape and exact bytes: equal only for identical results (-0.0 != 0.0);
    a tuple of results (axis and angle) item by item."""
    if isinstance(x, tuple):
        return tuple(bits(v) for v in x)
    a = np.asarray(x)
    return type(x), a.dtype, a.shape, a.tobytes()


def same(twin, *args) -> None:
    assert bits(twin(*args)) == bits(twin.__wrapped__(*args)), (twin.__name__, [np.asarray(a).tolist() for a in args])


def test_the_extension_is_built_and_serves_ops():
    assert _single is not None, f"orientation._single was not built, though {_CC} is here: see the install's output"
    assert sorted(_single.NAMES) == sorted(f.__name__ for f in TWINS)
    for twin in TWINS:
        assert isinstance(twin, _single.Single)
        assert callable(twin.__wrapped__) and twin.__wrapped__.__name__ == twin.__name__
        assert twin.__doc__ == twin.__wrapped__.__doc__ and twin.__module__.startswith("orientation.functional.")
        assert repr(twin.__wrapped__) in repr(twin)


def test_a_function_without_a_twin_is_refused():
    def compose(q):  # pragma: no cover - never called
        return q

    with pytest.raises(ValueError, match="no C twin for a function named 'compose'"):
        _single.Single(compose)
    with pytest.raises(TypeError):
        _single.Single(ops.quat_angle.__wrapped__, extra=1)


@pytest.mark.parametrize("twin", QUAT_TWINS, ids=lambda f: f.__name__)
def test_quaternion_exporters_match_the_python_path_on_the_edge_bank(twin):
    bank = edge_cases.quaternions()
    for q in np.concatenate([bank, -bank]):
        same(twin, q)
        same(twin, q.astype(np.float32))


def test_rotation_vectors_and_rotate_match_on_the_edge_bank():
    bank = edge_cases.quaternions()
    vectors = [Rotation.from_quat(q).as_rotvec() for q in bank]
    for v in vectors + [np.zeros(3), -np.zeros(3)]:
        same(ops.quat_from_rotvec, v)
        same(ops.quat_from_rotvec, v.astype(np.float32))
    for q, v in zip(bank, vectors[::-1]):
        same(ops.quat_rotate, q, v)
        same(ops.quat_rotate, q.astype(np.float32), v.astype(np.float32))
        same(ops.quat_rotate, q.astype(np.float32), v)


# rotation vectors from the subnormal to the float limit, and angles near multiples of pi
magnitudes = st.sampled_from([0.0, 5e-324, 1e-310, 1e-160, 1e-154, 1e-12, 1.0, math.pi, 2 * math.pi, 1e6, 1e150, 1e160, 1e300])
components = st.floats(allow_nan=False, allow_infinity=False, width=64)


@given(st.tuples(components, components, components), magnitudes)
def test_rotation_vectors_match_for_any_size(v, size):
    v = np.array(v)
    m = np.max(np.abs(v))
    if m > 0 and size > 0:
        v = v / m * size
    try:
        q = ops.quat_from_rotvec.__wrapped__(v)
    except ValueError as python_error:  # a norm beyond the float range
        with pytest.raises(ValueError, match=re.escape(str(python_error))):
            ops.quat_from_rotvec(v)
        return
    same(ops.quat_from_rotvec, v)
    for twin in QUAT_TWINS:
        same(twin, q)


@given(st.lists(components, min_size=4, max_size=4), st.lists(components, min_size=3, max_size=3))
def test_rotate_matches_for_any_vector(q, v):
    q = np.array(q)
    if not 1e-100 < np.max(np.abs(q)) < 1e100:
        q = np.array([1.0, 0.0, 0.0, 0.0])
    same(ops.quat_rotate, ops.quat_normalize(q), np.array(v))


def test_other_inputs_take_the_python_path():
    q = Rotation.random(rng=1).as_quat()
    batch = Rotation.random(5, rng=2).as_quat()
    # batches, integer and float16 arrays, byte-swapped and unaligned arrays, subclasses
    swapped = q.astype(">f8")
    raw = np.zeros(4 * 8 + 1, np.uint8)
    unaligned = raw[1:].view(np.float64)
    unaligned[:] = q
    for arg in [batch, batch[:1], q.astype(np.float16), swapped, unaligned, np.ma.masked_array(q)]:
        for twin in QUAT_TWINS:
            assert bits(twin(arg)) == bits(twin.__wrapped__(arg))
    assert not unaligned.flags.aligned and swapped.dtype.byteorder == ">"


def test_strided_and_read_only_items_are_served():
    q = Rotation.random(rng=3).as_quat()
    strided = np.repeat(q, 2)[::2]
    frozen = q.copy()
    frozen.flags.writeable = False
    for arg in [strided, frozen]:
        for twin in QUAT_TWINS:
            same(twin, arg)


def test_errors_are_the_python_paths():
    for bad in [np.array([np.nan, 0.0, 1.0]), np.array([np.inf, 0.0, 0.0]), np.array([1.7e308, 1.7e308, 1.7e308])]:
        with pytest.raises(ValueError) as c_error:
            ops.quat_from_rotvec(bad)
        with pytest.raises(ValueError) as python_error:
            ops.quat_from_rotvec.__wrapped__(bad)
        assert str(c_error.value) == str(python_error.value)
    with pytest.raises(ValueError, match="expected finite vectors"):
        ops.quat_rotate(np.array([1.0, 0, 0, 0]), np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(TypeError):
        ops.quat_angle()
    with pytest.raises(TypeError):
        ops.quat_angle(np.array([1.0, 0, 0, 0]), extra=True)


SEQUENCES = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"]


def _near_lock(seq: str) -> np.ndarray:
    """Quaternions at, within a few eps of, and 1e-9 away from this sequence's gimbal lock,
    and rotations about one or two of its axes."""
    lock = 0.0 if seq[0] == seq[2] else 90.0
    rows = []
    for middle in [lock, -lock, 180.0 - lock] + [lock + d for d in (1e-14, -3e-14, 1e-9, -1e-7)]:
        rows.append(Rotation.from_euler(seq, [37.0, middle, -121.0], degrees=True).as_quat())
    # single-axis and two-axis rotations: angles of exactly (signed) zero and of 180
    values = (0.0, -0.0, 30.0, -30.0, 180.0)
    for angles in itertools.product(values, (0.0, -0.0, 20.0, -20.0), values):
        rows.append(Rotation.from_euler(seq, angles, degrees=True).as_quat())
    return np.array(rows)


@pytest.mark.parametrize("seq", SEQUENCES + [s.lower() for s in SEQUENCES])
def test_euler_angles_match_the_python_path(seq):
    bank = np.concatenate([edge_cases.quaternions(), -edge_cases.quaternions()[:50], _near_lock(seq.upper())])
    plan = euler._plan(seq)
    seen_locked = False
    for q in bank:
        for scale in (1.0, euler.DEG_PER_RAD):
            for tol in (euler._LOCK_TOL_64, 1e-6):
                for item in (q, q.astype(np.float32)):
                    args = (item, *plan[1:], scale, tol)
                    c_angles, c_locked = euler.euler_from_quat_one(*args)
                    py_angles, py_locked = euler.euler_from_quat_one.__wrapped__(*args)
                    assert bits(c_angles) == bits(py_angles) and c_locked is py_locked, (seq, q.tolist(), scale, tol)
                    seen_locked |= py_locked
    assert seen_locked
    # far from unit: squares beyond the float range, lock tolerances that cannot trigger
    for q in (np.full(4, 1e200), np.array([1.7e308, 0.0, -1.7e308, 1.0]), np.array([1e160, -1e160, 3.0, 1e155])):
        for tol in (0.0, 5e-324, euler._LOCK_TOL_64):
            args = (q, *plan[1:], 1.0, tol)
            assert outcome(euler.euler_from_quat_one, *args) == outcome(euler.euler_from_quat_one.__wrapped__, *args)


# degrees: multiples of 45 and 90 (exact quaternions), halves of odd numbers (Python's
# round() rounds half to even), signed zeros, beyond one turn, near 2^52 (reduced in
# integers above); radians: small, multiples of pi, large
DEGREES = [0.0, -0.0, 45.0, -45.0, 90.0, -90.0, 135.0, 180.0, -180.0, 270.0, 360.0, -360.0, 540.0, 900.0, 1e-300,
           0.1, -30.0, 89.99999999999999, 90.00000000000001, 179.99999999999997, 45.00000000000001, 1e6 + 0.5,
           -7.5e8, 4503599627370495.5, 4503599627370496.0, -9.9e15, 1e300]  # fmt: skip
RADIANS = [0.0, -0.0, 1e-300, 1e-9, 0.5, math.pi, -math.pi, 2 * math.pi, 100.0, 1e8, 1e300]


@pytest.mark.parametrize("seq", SEQUENCES + [s.lower() for s in SEQUENCES])
def test_euler_to_quaternion_matches_the_python_path(seq):
    _, i, j, k, intrinsic = euler._plan(seq)
    rng = np.random.default_rng(9)
    for degrees, values in ((True, DEGREES), (False, RADIANS)):
        triples = [np.array(t) for t in itertools.product(values[::3], values[1::3], values[2::3])]
        triples += [np.array(t) for t in itertools.product((0.0, -0.0, 360.0, -360.0), repeat=3)]
        triples += [rng.uniform(-400, 400, 3) for _ in range(200)] + [rng.uniform(-400, 400, 3).round() for _ in range(50)]
        for angles in triples:
            for item in (angles, angles.astype(np.float32)) if np.all(np.abs(angles) < 1e38) else (angles,):
                args = (item, i, j, k, intrinsic, degrees)
                assert outcome(euler.quat_from_euler_one, *args) == outcome(euler.quat_from_euler_one.__wrapped__, *args), (
                    seq, angles.tolist(), degrees)  # fmt: skip


def test_degrees_round_half_to_even_in_any_rounding_mode():
    """Python's round() does not follow the FPU's rounding mode; the twin must not either."""
    libm = ctypes.CDLL(ctypes.util.find_library("m"))
    FE_UPWARD, FE_DOWNWARD, FE_TOWARDZERO = 0x800, 0x400, 0xC00  # x86-64 <fenv.h>
    if platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip("the FE_* values above are x86-64's")
    _, i, j, k, intrinsic = euler._plan("xyz")
    for mode in (FE_UPWARD, FE_DOWNWARD, FE_TOWARDZERO):
        results = []
        libm.fesetround(mode)
        try:
            for angle in (100.0, -100.0, 180.0, 540.0, -900.0, 0.1, 359.9):
                a = np.array([angle, 0.0, 0.0])
                results.append((outcome(euler.quat_from_euler_one, a, i, j, k, intrinsic, True),
                                outcome(euler.quat_from_euler_one.__wrapped__, a, i, j, k, intrinsic, True)))  # fmt: skip
        finally:
            libm.fesetround(0)
        assert all(c == p for c, p in results), mode


def test_euler_to_quaternion_leaves_odd_arguments_to_python():
    a = np.array([10.0, 20.0, 30.0])
    for args in [(a, 0, 1, 2, True), (a, 0, 1, 2, True, 1), (a, 0, 0, 2, True, False), (a, 0, 1, 2, 1, False),
                 (a, np.int64(0), 1, 2, True, False), (a, 2**80, 1, 2, True, False), (a[:2], 0, 1, 2, True, False),
                 (np.array([np.nan, 0, 0]), 0, 1, 2, True, False), (np.array([0, np.inf, 0]), 0, 1, 2, True, True),
                 (a.astype(">f8"), 0, 1, 2, True, True), (a[None], 0, 1, 2, True, True)]:  # fmt: skip
        assert outcome(euler.quat_from_euler_one, *args) == outcome(euler.quat_from_euler_one.__wrapped__, *args), args


def test_the_facade_calls_the_euler_twin_with_the_types_it_serves():
    """Exact ints, a bool and floats: anything else would quietly take the slower Python path."""
    for seq in SEQUENCES + ["zyx", euler.EulerSequence("ZYX", "extrinsic")]:
        _, i, j, k, intrinsic = euler._plan(seq)
        assert type(i) is type(j) is type(k) is int and type(intrinsic) is bool
    assert type(euler.DEG_PER_RAD) is float and type(euler._LOCK_TOL_64) is float
    assert all(type(t) is float for t in euler._LOCK_TOL.values())


def test_euler_twin_leaves_odd_arguments_to_python():
    q = Rotation.random(rng=5).as_quat()
    for args in [(q, 0, 1, 2, True, 1.0), (q, 0, 0, 2, False, 1.0, 1e-15), (q, 0, 1, 3, False, 1.0, 1e-15),
                 (q, np.int64(0), 1, 2, False, 1.0, 1e-15), (q, 0, 1, 2, 1, 1.0, 1e-15), (q, 0, 1, 2, False, 1, 1e-15),
                 (q, 2**70, 1, 2, False, 1.0, 1e-15), (q, -1, 1, 2, False, 1.0, 1e-15), (q[:3], 0, 1, 2, False, 1.0, 1e-15)]:  # fmt: skip
        assert outcome(euler.euler_from_quat_one, *args) == outcome(euler.euler_from_quat_one.__wrapped__, *args)


def outcome(f, *args):
    try:
        result = f(*args)
        return tuple(map(bits, result)) if type(result) is tuple else bits(result)
    except Exception as exc:  # the Python path's error, whatever it is, must be the C path's
        return type(exc), str(exc)


def test_quaternions_that_are_no_rotation_behave_as_in_python():
    odd = [np.zeros(4), np.full(4, 1e-200), np.full(4, 1e200), np.array([0.0, 0.0, 0.0, 1e-170]),
           np.array([np.inf, 0, 0, 0]), np.array([np.nan, 1.0, 0, 0]), np.array([2.0, 0, 0, 0])]  # fmt: skip
    for q in odd:
        for twin in QUAT_TWINS:
            assert outcome(twin, q) == outcome(twin.__wrapped__, q), (twin.__name__, q)
        v = np.array([1.0, -2.0, 3.0])
        assert outcome(ops.quat_rotate, q, v) == outcome(ops.quat_rotate.__wrapped__, q, v), q


def test_twins_pickle_copy_and_document_as_the_functions_do():
    for twin in TWINS:
        assert pickle.loads(pickle.dumps(twin)) is twin
        assert copy.copy(twin) is twin and copy.deepcopy({"f": twin})["f"] is twin
        assert weakref.ref(twin)() is twin
        assert inspect.isroutine(twin) and inspect.signature(twin) == inspect.signature(twin.__wrapped__)
        assert typing.get_type_hints(twin) == typing.get_type_hints(twin.__wrapped__)
        assert twin.__qualname__ == twin.__name__ and twin.__annotations__ is twin.__wrapped__.__annotations__

    class Holder:
        angle = ops.quat_angle

    assert Holder().angle is ops.quat_angle  # not bound, as a builtin function is not


def test_non_finite_components_take_the_python_path():
    """Their NaNs are CPython's (libm passes a NaN's sign and payload through), and the
    errors are the Python path's."""
    payload = np.array([0x7FF8000000000123, 0xFFF8000000000000], np.uint64).view(np.float64)
    q = Rotation.random(rng=6).as_quat()
    v = np.array([0.3, -0.2, 0.1])
    for bad in [np.nan, -np.nan, np.inf, -np.inf, *payload]:
        for n in range(4):
            p = q.copy()
            p[n] = bad
            for twin in QUAT_TWINS:
                assert outcome(twin, p) == outcome(twin.__wrapped__, p), (twin.__name__, p)
            assert outcome(ops.quat_rotate, p, v) == outcome(ops.quat_rotate.__wrapped__, p, v)
            plan = euler._plan("ZYX")[1:]
            assert outcome(euler.euler_from_quat_one, p, *plan, 1.0, 1e-15) == outcome(
                euler.euler_from_quat_one.__wrapped__, p, *plan, 1.0, 1e-15
            )
        for n in range(3):
            u = v.copy()
            u[n] = bad
            assert outcome(ops.quat_from_rotvec, u) == outcome(ops.quat_from_rotvec.__wrapped__, u), u
            assert outcome(ops.quat_rotate, q, u) == outcome(ops.quat_rotate.__wrapped__, q, u), u


def test_a_float32_overflow_warns_as_in_python():
    q = Rotation.from_rotvec([0.3, -0.7, 0.2]).as_quat().astype(np.float32)
    v = np.full(3, 3e38, np.float32)
    caught = []
    for f in (ops.quat_rotate, ops.quat_rotate.__wrapped__):
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            caught.append((bits(f(q, v)), [(w.category, str(w.message)) for w in seen]))
    assert caught[0] == caught[1] and caught[0][1], caught


def test_vector_twins_leave_other_inputs_to_python():
    q = Rotation.random(rng=7).as_quat()
    v = np.array([0.3, -0.2, 0.1])
    qs, vs = Rotation.random(4, rng=8).as_quat(), np.arange(12.0).reshape(4, 3)
    for args in [(qs, vs), (q, vs), (qs, v), (q, v.astype(">f8")), (q.astype(">f8"), v), (q, v[:2]), (q[:3], v)]:
        assert outcome(ops.quat_rotate, *args) == outcome(ops.quat_rotate.__wrapped__, *args)
    for arg in [vs, v.astype(">f8"), v[None], np.repeat(v, 2)[::2], v[::-1], v.astype(np.float16)]:
        assert outcome(ops.quat_from_rotvec, arg) == outcome(ops.quat_from_rotvec.__wrapped__, arg)


def test_rotation_vectors_at_the_range_boundaries():
    """Norms whose squares sit at the compensated norm's range limits (1e-300, 1e300),
    a few ulps either side, along an axis and along a diagonal."""
    for limit in (1e-150, 1e150, 1e-154, 1e154):
        for norm in [limit * (1 + k * 2.0**-52) for k in range(-4, 5)]:
            for direction in (np.array([1.0, 0, 0]), np.array([1.0, -1.0, 1.0]) / math.sqrt(3), np.array([0.6, 0, -0.8])):
                v = direction * norm
                same(ops.quat_from_rotvec, v)
                q = Rotation.from_rotvec(v).as_quat()
                for twin in QUAT_TWINS:
                    same(twin, q)


def test_results_are_fresh_writable_arrays_and_rotations_still_pickle():
    r = Rotation.random(rng=4)
    a, b = r.as_matrix(), r.as_matrix()
    assert a is not b and a.flags.writeable and a.flags.c_contiguous and not np.shares_memory(a, b)
    a[0, 0] = 7.0
    assert r.as_matrix()[0, 0] != 7.0
    assert type(r.magnitude()) is np.float64 and type(Rotation.from_quat(r.as_quat().astype(np.float32)).magnitude()) is np.float32
    assert pickle.loads(pickle.dumps(r)) == r


def _slerp_ends() -> list[tuple[np.ndarray, np.ndarray]]:
    """Pairs from the edge bank: each quaternion against a spread of others, its own
    negative, itself and an orthogonal one (ends a half turn apart, ``a.b = 0``)."""
    bank = edge_cases.quaternions()
    pairs = [(a, bank[(7 * i + j) % len(bank)]) for i, a in enumerate(bank) for j in (1, 331)]
    for a in bank[::5]:
        pairs += [(a, a), (a, -a), (a, np.array([-a[1], a[0], -a[3], a[2]]))]
    return pairs


def test_slerp_matches_the_python_path_on_the_edge_bank():
    for a, b in _slerp_ends():
        for t in (0.0, -0.0, 1e-300, 1e-9, 0.3, 1.0, -0.5, 1e6):
            for path in ("short", "long", "given"):
                for dtypes in ((np.float64,) * 3, (np.float32,) * 3, (np.float32, np.float32, np.float64)):
                    args = (a.astype(dtypes[0]), b.astype(dtypes[1]), np.array(t, dtypes[2]), path)
                    same(fi.quat_slerp, *args)
                same(fi.quat_slerp, a, b, np.array(t))  # path omitted: short


def test_slerp_leaves_other_inputs_to_python():
    a, b = Rotation.random(2, rng=5).as_quat()
    t = np.array(0.25)
    for args in [(a, b, 0.25), (a, b, np.float64(0.25)), (a, b, np.array([0.25])), (a, b, t, "sideways"),
                 (a, b, t, 0), (a, b, np.array(np.nan)), (a, b, np.array(np.inf)), (a, b, t.astype(np.float16)),
                 (a[None], b, t), (a, b[:3], t), (a, b), (a, b, t, "short", None)]:  # fmt: skip
        assert outcome(fi.quat_slerp, *args) == outcome(fi.quat_slerp.__wrapped__, *args), args
    assert bits(fi.quat_slerp(a, b, t, path="long")) == bits(fi.quat_slerp.__wrapped__(a, b, t, "long"))


def test_slerp_keys_match_the_python_path():
    rng = np.random.default_rng(11)
    keys = fi.key_quats(np.concatenate([Rotation.random(6, rng=rng).as_quat(), edge_cases.quaternions()[:40]]))
    arcs = fi.slerp_arcs(keys)
    # ordinary spacing, a segment longer than the largest float, subnormal spacing
    spread = [np.cumsum(rng.uniform(0.1, 1.0, len(keys))), np.concatenate([np.linspace(-1.7e308, -1e308, len(keys) // 2), np.linspace(1e308, 1.7e308, len(keys) - len(keys) // 2)]),
              np.cumsum(rng.uniform(1e-300, 2e-300, len(keys)))]  # fmt: skip
    for times in spread:
        f = rng.uniform(0.0, 1.0, (4, 1))
        inside = ((1.0 - f) * times[:-1] + f * times[1:]).ravel()
        queries = np.concatenate([times, inside, [np.nextafter(times[0], np.inf), np.nextafter(times[-1], -np.inf)]])
        for x in queries:
            same(fi.slerp_keys, keys, arcs, times, np.array(x))
    # two keys: one segment
    same(fi.slerp_keys, keys[:2], arcs[:1], np.array([0.0, 1.0]), np.array(0.75))
    # anything else takes the Python path: float32 queries, batches of queries, strided or float32 keys
    times = spread[0]
    for args in [(keys, arcs, times, np.array(times[3], np.float32)), (keys, arcs, times, times[2:4]),
                 (keys[::2], arcs[::2], times[::2], np.array(times[2])), (keys.astype(np.float32), arcs, times, np.array(times[1])),
                 (keys, arcs[:-1], times, np.array(times[1])), (keys, arcs, times, float(times[1]))]:  # fmt: skip
        assert outcome(fi.slerp_keys, *args) == outcome(fi.slerp_keys.__wrapped__, *args)
