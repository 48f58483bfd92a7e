"""The C row loops (``orientation._single.rows``) give the compiled kernels' bits and results.

Each loop kernel with a C loop is run both ways on the edge bank (every Euler sequence,
gimbal lock and 1e-12 from it, degrees, rotation vectors at the range boundaries,
non-finite rows) and on random rows: the same bytes out and the same result (first bad
row, number at gimbal lock, whether every row was safe), whether the rows the C loop
leaves run through the kernel's Python or, past the process's allowance, through the
compiled kernel. Through the public functions: float32, broadcasting, non-contiguous
input (the kernel serves it) and errors are as without the C loops. A fresh process
converting Euler angles, the loop that serves every batch, never imports numba.
"""

from __future__ import annotations

import contextlib
import subprocess
import sys

import numpy as np
import pytest

from orientation import _kernels, _single, ops
from orientation._kernels import compiled_only
from orientation._kernels import euler as ke
from orientation._kernels import matrix as km
from orientation._kernels import quaternion as kq
from orientation._kernels import rotvec as kr
from orientation.euler import euler_from_quat, quat_from_euler
from orientation.functional.euler import _plan, lock_tolerance
from tests import edge_cases

SEQUENCES = [a + b + c for a in "xyz" for b in "xyz" for c in "xyz" if a != b != c]
SEQUENCES += [s.upper() for s in SEQUENCES]
KERNELS = [
    km.matrix_from_quat_rows, kr.rotvec_from_quat_rows, kr.quat_from_rotvec_rows, ke.euler_from_quat_rows,
    ke.quat_from_euler_rows, kq.normalize_fast_rows, kq.normalize_fast_xyzw_rows, kq.normalize_rows,
]  # fmt: skip
_BANK = edge_cases.quaternions()
_RNG = np.random.default_rng(20261223)


def _quaternions() -> np.ndarray:
    """The bank, random rows, and rows no rotation has: zero, tiny, huge, non-finite."""
    odd = [[0.0] * 4, [1e-200, 0, 0, 1e-200], [1e200, 1e200, 0, 0], [np.nan, 0, 0, 1], [1, np.inf, 0, 0], [2, 0, 0, 0]]
    return np.concatenate([_BANK, _RNG.standard_normal((500, 4)), odd])


def _angles(seq: str, degrees: bool) -> np.ndarray:
    """Euler angles of the bank in ``seq`` (gimbal lock included), random ones, and odd ones."""
    with np.errstate(all="ignore"):
        a = euler_from_quat(_BANK, seq, degrees=degrees, gimbal="ignore")
    scale = 180.0 / np.pi if degrees else 1.0
    odd = [[0.0, 0.0, 0.0], [-0.0, np.pi, -np.pi], [1e300, 1.0, 2.0], [4503599627370496.0, 90.0, -45.0],
           [135.0, 180.0, 270.0], [-450.0, 0.5, 1e-300]]  # fmt: skip
    return np.concatenate([a, _RNG.uniform(-4.0, 4.0, (500, 3)) * scale, odd])


def _rotvecs() -> np.ndarray:
    small = _RNG.standard_normal((100, 3)) * 1e-9
    big = _RNG.standard_normal((100, 3)) * 2.0**26
    odd = [[0.0] * 3, [1e-200, 0, 0], [1e200, 1e200, 0], [1e308, 1e308, 1e308], [2.0**26, 0, 0], [np.pi, 0, 0]]
    return np.concatenate([ops.rotvec_from_quat(ops.quat_normalize(_BANK)), small, big, odd])


def _calls():
    """``(id, kernel, input rows, out shape, parameters)``: every loop on its bank."""
    q = _quaternions()
    yield "matrix", km.matrix_from_quat_rows, q, 9, ()
    yield "rotvec", kr.rotvec_from_quat_rows, q, 3, ()
    yield "normalize_fast", kq.normalize_fast_rows, q, 4, ()
    yield "normalize_fast_xyzw", kq.normalize_fast_xyzw_rows, q, 4, ()
    yield "normalize", kq.normalize_rows, q, 4, ()
    yield "from_rotvec", kr.quat_from_rotvec_rows, _rotvecs(), 4, ()
    for seq in SEQUENCES:
        _, i, j, k, intrinsic = _plan(seq)
        for degrees in (False, True):
            scale = 180.0 / np.pi if degrees else 1.0
            yield f"euler-{seq}-{degrees}", ke.euler_from_quat_rows, q, 3, (i, j, k, intrinsic, scale, lock_tolerance(q.dtype))
            yield f"from_euler-{seq}-{degrees}", ke.quat_from_euler_rows, _angles(seq, degrees), 4, (i, j, k, intrinsic, degrees)


CALLS = list(_calls())


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _compare(kernel, a, width, params) -> None:
    """The C loop with its leftovers, against the compiled kernel: the same result and bytes."""
    want_out = np.full((len(a), width), -1.0)
    want = kernel.compiled()(a, want_out, *params)
    got_out = np.full((len(a), width), -1.0)
    got = _kernels._run_c(kernel, kernel.c_loop, (a, got_out, *params))
    assert got == want and type(got) is type(want)
    if kernel.c_loop[1] == "first" and want >= 0:  # the compiled kernel stops at the bad row
        want_out, got_out = want_out[:want], got_out[:want]
    assert got_out.tobytes() == want_out.tobytes()


def test_every_loop_is_a_kernel_with_its_arguments():
    assert sorted(_single.LOOPS) == sorted(k.__name__ for k in KERNELS)
    assert [k.c_loop[0] for k in sorted(KERNELS, key=lambda k: k.c_loop[0])] == list(range(len(KERNELS)))
    assert {k.c_loop[1] for k in KERNELS} <= set(_kernels._FIRST_RESULT)


@pytest.mark.parametrize("call", CALLS, ids=[c[0] for c in CALLS])
def test_a_loop_and_its_leftovers_interpreted_give_the_compiled_bits(call):
    _, kernel, a, width, params = call
    before = _kernels._state["interpret"]
    _kernels._state["interpret"] = 10**9  # every row the C loop leaves runs as Python
    try:
        _compare(kernel, a, width, params)
    finally:
        _kernels._state["interpret"] = before


@pytest.mark.parametrize("call", CALLS[:8], ids=[c[0] for c in CALLS[:8]])
def test_leftovers_past_the_allowance_go_to_the_compiled_kernel(call):
    _, kernel, a, width, params = call
    with compiled_only():
        _compare(kernel, a, width, params)


def test_random_rows_leave_nothing_to_python():
    for _, kernel, a, width, params in CALLS:
        finite = a[np.isfinite(a).all(axis=1) & (np.abs(a) < 1e10).all(axis=1) & (np.abs(a) > 1e-100).any(axis=1)]
        rows = _RNG.permutation(finite)[:50]
        left = _single.rows(kernel.c_loop[0], rows, np.empty((len(rows), width)), *params)
        assert left is not None
        # only gimbal lock (Euler angles) and |q| far from 1 are left: none among these
        if kernel is not ke.euler_from_quat_rows:
            assert len(left) == 0


@pytest.mark.parametrize("call", CALLS, ids=[c[0] for c in CALLS])
def test_strided_rows_are_read_as_they_are_with_the_same_bits(call):
    """Column-major rows (a Parquet chunk's columns) and slices: the loop reads them in
    place and writes what it writes from C-contiguous rows, leaving the same rows."""
    _, kernel, a, width, params = call
    want_out = np.full((len(a), width), -1.0)
    want = _single.rows(kernel.c_loop[0], a, want_out, *params)
    wide = np.zeros((len(a), 2 * a.shape[1] + 1))
    wide[:, 1::2] = a
    for strided in (np.asfortranarray(a), wide[:, 1::2], np.ascontiguousarray(a[::-1])[::-1]):
        assert not strided.flags.c_contiguous and np.array_equal(strided, a, equal_nan=True)
        got_out = np.full((len(a), width), -1.0)
        got = _single.rows(kernel.c_loop[0], strided, got_out, *params)
        assert got is not None and got.tolist() == want.tolist()
        assert got_out.tobytes() == want_out.tobytes()


@pytest.mark.parametrize(
    "a, out, params",
    [
        (np.zeros((4, 4), np.float32), np.empty((4, 9)), ()),  # float32 rows
        (np.zeros((4, 4)), np.empty((4, 9))[::-1], ()),  # written rows not contiguous
        (np.zeros((4, 4)), np.asfortranarray(np.empty((4, 9))), ()),
        (np.zeros((4, 4)), _read_only(np.empty((4, 9))), ()),
        (np.zeros((4, 8)).view(np.uint8)[:, 4:-28].view(np.float64), np.empty((4, 9)), ()),  # misaligned
        (np.zeros((4, 4)), np.empty((5, 9)), ()),  # rows differ
        (np.zeros((4, 3)), np.empty((4, 9)), ()),  # widths
        (np.zeros((4, 4)), np.empty((4, 9)), (1,)),  # parameters
        (np.zeros((4, 4)).astype(">f8"), np.empty((4, 9)), ()),
        (np.zeros((4, 4)), np.empty((4, 9)).view(np.int64), ()),
        ([[0.0] * 4], np.empty((1, 9)), ()),
    ],
)
def test_arguments_it_does_not_serve_go_to_the_kernel(a, out, params):
    assert _single.rows(km.matrix_from_quat_rows.c_loop[0], a, out, *params) is None


@pytest.mark.parametrize("params", [(0, 1, -1, True, False), (0, 0, 1, True, False), (0, 1, 2**70, True, False),
                                    (0, 1, 0, 1, False), (0, 1, 0, True, 0.0), (0.0, 1, 0, True, False)])  # fmt: skip
def test_euler_parameters_it_does_not_serve_go_to_the_kernel(params):
    out = np.empty((2, 4))
    assert _single.rows(ke.quat_from_euler_rows.c_loop[0], np.zeros((2, 3)), out, *params) is None


@contextlib.contextmanager
def _without_c_loops():
    """The kernels as they were before the C loops: compiled, however small the batch."""
    saved = {k: k.c_loop for k in KERNELS}
    for k in KERNELS:
        k.c_loop = None
    try:
        with compiled_only():
            yield
    finally:
        for k, c in saved.items():
            k.c_loop = c


def _outcome(f, *args):
    try:
        with np.errstate(all="ignore"):
            out = f(*args)
    except ValueError as e:
        return "ValueError", str(e)
    outs = out if isinstance(out, tuple) else (out,)
    return tuple((o.dtype, o.shape, o.tobytes()) for o in outs)


PUBLIC = {
    "from_euler ZYX": lambda a: quat_from_euler("ZYX", a[..., :3]),
    "from_euler xyx degrees": lambda a: quat_from_euler("xyx", a[..., :3] * 90.0, degrees=True),
    "from_euler xy (two axes)": lambda a: quat_from_euler("xy", a[..., :2]),
    "as_euler ZYX": lambda a: euler_from_quat(a, "ZYX", gimbal="ignore"),
    "matrix": lambda a: ops.matrix_from_quat(a),
    "rotvec": lambda a: ops.rotvec_from_quat(a),
    "from_rotvec": lambda a: ops.quat_from_rotvec(a[..., :3]),
    "normalize": lambda a: ops.quat_normalize(a),
    "normalize xyzw": lambda a: ops.quat_normalize(a, scalar_first=False),
}


def _inputs():
    q = _RNG.standard_normal((300, 4))
    yield "float64", q
    yield "float32", q.astype(np.float32)
    yield "batch (3, 100)", q.reshape(3, 100, 4)
    yield "not contiguous", np.repeat(q, 2, axis=1)[:, ::2]
    yield "reversed", q[::-1]
    yield "locked", ops.quat_normalize(np.tile([[1.0, 0.0, 1.0, 0.0], [0.5, 0.5, 0.5, 0.5]], (10, 1)))
    for what in (np.nan, np.inf, 0.0):
        bad = q.copy()
        bad[[7, 11]] = what
        yield f"rows 7 and 11 {what}", bad


INPUTS = list(_inputs())


@pytest.mark.parametrize("name", PUBLIC)
@pytest.mark.parametrize("case", INPUTS, ids=[c[0] for c in INPUTS])
def test_public_functions_are_as_without_c_loops(name, case):
    f, x = PUBLIC[name], case[1]
    got = _outcome(f, x)
    with _without_c_loops():
        want = _outcome(f, x)
    assert got == want


_FRESH = """
import sys
import numpy as np
from orientation import ops
from orientation.euler import euler_from_quat, quat_from_euler
rng = np.random.default_rng(3)
angles = rng.uniform(-3.0, 3.0, (int(sys.argv[1]), 3))
out = [quat_from_euler("ZYX", angles)]
if sys.argv[2] == "both ways":
    q = ops.quat_normalize(rng.standard_normal((300_000, 4)))
    out += [euler_from_quat(q, "ZYX"), ops.matrix_from_quat(q)]
sys.stdout.buffer.write(("numba" in sys.modules).to_bytes(1, "little") + b"".join(a.tobytes() for a in out))
"""


def _fresh(*args: str) -> tuple[bool, bytes]:
    done = subprocess.run([sys.executable, "-c", _FRESH, *args], capture_output=True, check=True)
    return bool(done.stdout[0]), done.stdout[1:]


def test_a_fresh_process_converting_euler_angles_never_imports_numba():
    """2 x 10^6 rows: far beyond the allowance, but this loop serves every batch."""
    numba_loaded, got = _fresh("2000000", "one way")
    assert not numba_loaded
    angles = np.random.default_rng(3).uniform(-3.0, 3.0, (2_000_000, 3))
    with _without_c_loops():
        assert got == quat_from_euler("ZYX", angles).tobytes()


def test_a_first_batch_of_300_000_quaternions_to_angles_and_matrices_loads_no_numba():
    """Beyond what the process interprets, within what its C loops may run."""
    assert 300_000 * 7 > _kernels.INTERPRETED_ELEMENTS >= 300_000 * (8 + 7 + 13) // _kernels.C_LOOP_SHARE
    numba_loaded, got = _fresh("1000", "both ways")
    assert not numba_loaded
    rng = np.random.default_rng(3)
    angles = rng.uniform(-3.0, 3.0, (1000, 3))
    with _without_c_loops():
        q = ops.quat_normalize(rng.standard_normal((300_000, 4)))
        want = [quat_from_euler("ZYX", angles), euler_from_quat(q, "ZYX"), ops.matrix_from_quat(q)]
    assert got == b"".join(a.tobytes() for a in want)


def test_past_that_the_compiled_kernel_takes_over():
    """2 x 10^6 quaternions to matrices: more than a C loop may run before the compiled kernel."""
    k = km.matrix_from_quat_rows
    q = ops.quat_normalize(_RNG.standard_normal((2_000_000, 4)))
    before = _kernels._state["interpret"]
    _kernels._state["interpret"], k._compiled = _kernels.INTERPRETED_ELEMENTS, None
    try:
        got = ops.matrix_from_quat(q)
        if k.aot is not None:  # the loop compiled ahead of time (_kernels.aot) takes every batch, the first too
            assert _kernels._state["interpret"] == _kernels.INTERPRETED_ELEMENTS and k._compiled is None
        else:  # the C loop's share of the allowance used up, then numba's compiled loop
            assert _kernels._state["interpret"] == 0 and k._compiled is not None
    finally:
        _kernels._state["interpret"] = before
    with _without_c_loops():
        assert got.tobytes() == ops.matrix_from_quat(q).tobytes()
