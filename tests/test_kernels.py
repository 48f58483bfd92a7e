"""The kernel machinery: compiled and plain-Python kernels agree, and nothing compiles at import."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from orientation import Quaternion, Rotation, ops
from orientation import functional as F
from orientation._kernels import compiled_only, jit_disabled, jit_enabled, kernel
from orientation._kernels import matrix as km
from orientation._kernels import quaternion as kq
from orientation._kernels.quaternion import rotation_angle
from orientation._kernels.quaternion import norm3_split

G = np.random.default_rng(11)
Q = G.standard_normal((64, 4))
Q[::5, 1:] *= 1e-10
Q[1::5, 0] = 0.0
Q[2::5, 0] *= -1
U = ops.quat_normalize(Q)
V = G.standard_normal((64, 3)) * np.logspace(-12, 1, 64)[:, None]
M = ops.matrix_from_quat(U) + G.standard_normal((64, 3, 3)) * np.where(np.arange(64) % 2, 0.0, 1e-3)[:, None, None]

# every batch operation of the functional layer, on inputs that reach all its branches
OPERATIONS = {
    "quat_normalize": lambda: ops.quat_normalize(Q),
    "quat_normalize tiny": lambda: ops.quat_normalize(Q * 1e-200),
    "quat_normalize xyzw": lambda: ops.quat_normalize(Q, scalar_first=False),
    "quat_normalize xyzw tiny": lambda: ops.quat_normalize(Q * 1e-200, scalar_first=False),
    "quat_to_xyzw": lambda: ops.quat_to_xyzw(U),
    "quat_multiply": lambda: ops.quat_multiply(Q, Q[::-1]),
    "quat_compose": lambda: ops.quat_compose(U, U[::-1]),
    "quat_conjugate": lambda: ops.quat_conjugate(Q),
    "quat_rotate": lambda: ops.quat_rotate(U, V),
    "quat_angle": lambda: ops.quat_angle(U),
    "quat_canonical": lambda: ops.quat_canonical(Q),
    "quat_largest_positive": lambda: F.quat_largest_positive(Q),
    "quat_norm": lambda: ops.quat_norm(Q),
    "quat_exp": lambda: ops.quat_exp(Q),
    "quat_log": lambda: ops.quat_log(Q),
    "quat_polar": lambda: ops.quat_polar(Q),
    "matrix_from_quat": lambda: ops.matrix_from_quat(U),
    "quat_from_matrix": lambda: ops.quat_from_matrix(M),
    "matrix_residual": lambda: ops.matrix_residual(M),
    "quat_from_rotvec": lambda: ops.quat_from_rotvec(V),
    "rotvec_from_quat": lambda: ops.rotvec_from_quat(U),
    "quat_from_axis_angle": lambda: ops.quat_from_axis_angle(V, V[:, 0]),
    "axis_angle_from_quat": lambda: ops.axis_angle_from_quat(U),
    "quat_from_mrp": lambda: ops.quat_from_mrp(V * 1e3),
    "mrp_from_quat": lambda: ops.mrp_from_quat(U),
}


def _flat(result):
    return np.concatenate([np.ravel(r) for r in (result if isinstance(result, tuple) else (result,))])


@pytest.mark.parametrize("name", OPERATIONS)
def test_compiled_matches_python(name):
    """The compiled kernels are the Python kernels: same results up to libm's last bit."""
    compiled = _flat(OPERATIONS[name]())
    with jit_disabled():
        python = _flat(OPERATIONS[name]())
    scale = np.maximum(np.abs(python), np.finfo(np.float64).tiny)
    assert np.all(np.abs(compiled - python) <= 2 * np.finfo(np.float64).eps * scale)


def test_single_item_path_matches_batch_path():
    """A single item goes through the scalar functions, a batch through the loops: same answers."""
    for n in range(0, 64, 7):
        assert np.array_equal(ops.matrix_from_quat(U[n]), ops.matrix_from_quat(U)[n])
        assert np.array_equal(ops.quat_from_matrix(M[n])[0], ops.quat_from_matrix(M)[0][n])
        assert np.array_equal(ops.quat_from_rotvec(V[n]), ops.quat_from_rotvec(V)[n])
        assert np.array_equal(ops.quat_normalize(Q[n]), ops.quat_normalize(Q)[n])
        assert np.array_equal(ops.quat_normalize(Q[n], scalar_first=False), ops.quat_normalize(Q, scalar_first=False)[n])
        assert np.array_equal(ops.quat_normalize(Q[n][[1, 2, 3, 0]], scalar_first=False), ops.quat_normalize(Q[n]))
        assert np.array_equal(ops.quat_to_xyzw(U[n]), U[n][[1, 2, 3, 0]])


@kernel
def _norm3_split_rows(v, out):
    for i in range(v.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = norm3_split(v[i, 0], v[i, 1], v[i, 2])


@kernel
def _rotation_angle_each_row(q, out):
    for i in range(q.shape[0]):
        out[i] = rotation_angle(q[i, 0], q[i, 1], q[i, 2], q[i, 3])


def test_angle_rows_redo_the_rows_whose_squares_leave_the_range(jit):
    """The angle loop's branch-free pass and its second pass are rotation_angle row by row."""
    q = U.copy()
    q[3] = [1.0, 1e-160, -1e-170, 0.0]  # squares below 1e-300: scaled by norm3
    q[9] = [1.0, 5e-324, 0.0, 0.0]
    q[11] = [1.0, 0.0, 0.0, 0.0]  # zero vector part: in the first pass
    each = np.empty(len(q))
    _rotation_angle_each_row(q, each)
    assert np.array_equal(ops.quat_angle(q), each)
    assert each[3] == 2 * np.hypot(1e-160, 1e-170) and each[9] == 1e-323 and each[11] == 0.0
    assert np.array_equal(ops.quat_angle(U), ops.quat_angle(np.concatenate([U, q[:12]]))[: len(U)])


def test_matrix_rows_redo_the_rows_that_are_no_rotation_up_to_rounding(jit):
    """quat_from_matrix_rows' branch-free pass and its second pass are quat_from_matrix row
    by row, residuals included, and it names the first row whose status is not OK."""
    rot = ops.matrix_from_quat(U).reshape(-1, 9)
    odd = [
        rot[:6] * (1.0 + 1e-3),  # far from orthonormal: projected first
        rot[6:9] * (1.0 + 8e-15),  # residual just above the threshold
        rot[9:12] * 1e200,  # residual overflows: scaled
        rot[12:14] * 1e-200,
        np.eye(3).reshape(1, 9) + 1e-16,  # within rounding of the identity
        np.array([[-1.0, 0, 0, 0, -1.0, 0, 0, 0, 1.0]]),  # a half turn: rotation, w = 0
    ]
    m = np.ascontiguousarray(np.concatenate([rot, *odd])[G.permutation(len(rot) + 16)])
    q, res = np.empty((len(m), 4)), np.empty(len(m))
    assert km.quat_from_matrix_rows(m, q, res) == -1
    want = [km.quat_from_matrix(*row) for row in m.tolist()]
    assert np.array_equal(q, [w[:4] for w in want]) and np.array_equal(res, [w[4] for w in want])
    assert all(w[5] == 0 for w in want) and np.count_nonzero(res > km.EXACT_RESIDUAL) >= 13
    for bad, status in ((rot[0] * [-1.0] * 9, "reflection"), (np.zeros(9), "singular"), (np.full(9, np.nan), "nonfinite")):
        for at in (0, 17, len(m) - 1):
            b = m.copy()
            b[at] = bad
            b[at + 1 :: 5] = -b[at + 1 :: 5]  # later bad rows do not hide the first
            assert km.quat_from_matrix_rows(b, np.empty((len(b), 4)), np.empty(len(b))) == at, status


def test_norm3_split_compiled_and_interpreted_agree_bit_for_bit():
    """The split norm compiled in a loop and called as Python, on every range."""
    v = G.standard_normal((3000, 3)) * 10.0 ** G.uniform(-170, 170, (3000, 1))
    v[::7, 1:] = 0.0
    v[1::7, 0] = np.inf
    v[2::7, 2] = np.nan
    compiled = np.empty_like(v)
    _norm3_split_rows(v, compiled)
    python = np.array([norm3_split(*row) for row in v.tolist()])
    assert np.array_equal(compiled, python, equal_nan=True)


def test_jit_switch():
    assert jit_enabled()
    with jit_disabled():
        assert not jit_enabled()
    assert jit_enabled()
    assert isinstance(kq.normalize_rows, kernel) and kq.normalize_rows.__name__ == "normalize_rows"


def test_every_loop_kernel_runs(monkeypatch):
    """The registry's operations (and the few that act along a batch axis) run every loop
    kernel of every kernel module: counted by running them, not by reading names."""
    import importlib
    import pkgutil

    import orientation._kernels as kernels
    from orientation import RotationSpline, Slerp, Squad, calculus, interpolate_euler, sign_continuous, unwrap_euler
    from tests import edge_cases
    from tests.registry import OPERATIONS

    loops = {
        obj
        for info in pkgutil.iter_modules(kernels.__path__)
        for obj in vars(importlib.import_module(f"orientation._kernels.{info.name}")).values()
        if isinstance(obj, kernel)
    }
    ran = set()
    call = kernel.__call__
    monkeypatch.setattr(kernel, "__call__", lambda self, *args: (ran.add(self), call(self, *args))[1])
    q = edge_cases.quaternions()[::9]
    for op in OPERATIONS:
        op.call(*op.inputs(q))
    r = Rotation.from_quat(q)
    times = np.arange(len(q), dtype=float)
    for cls in (Slerp, Squad, RotationSpline):
        cls(times, r)(times[:-1] + 0.5, *((1,) if cls is RotationSpline else ()))
    angles = r.as_euler("ZYX", gimbal="ignore")
    unwrap_euler(angles, "ZYX"), interpolate_euler(angles[0], angles[1], np.linspace(0, 1, 3))
    sign_continuous(r), Rotation.from_quat(q[:, [1, 2, 3, 0]], scalar_first=False), r.as_quat(canonical=True)
    r.integrate(np.ones((len(q), 3)), 1e-3), ops.matrix_residual(r.as_matrix()), Quaternion.from_array(q).exp()
    calculus.integrate_series(q[0], np.ones((4, 3)), 1e-3), Rotation.random(5000, rng=1).mean()
    missing = sorted(f"{k.__module__}.{k.__name__}" for k in loops - ran)
    assert not missing, f"loop kernels no operation ran: {missing}"


def test_import_compiles_nothing():
    code = (
        "import sys, orientation\n"
        "from orientation import Rotation\n"
        "m = Rotation.from_rotvec([0.1, 0.2, 0.3]).as_matrix()\n"
        "q = orientation.Quaternion(1.0, 2.0, 3.0, 4.0) ** 0.5\n"
        "print('numba' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_facades_use_the_functional_layer():
    r = Rotation.from_quat(Q)
    assert np.array_equal(r.as_quat(), ops.quat_normalize(Q))
    assert np.array_equal(r.as_matrix(), ops.matrix_from_quat(ops.quat_normalize(Q)))
    assert np.array_equal((Quaternion.from_array(Q) * Quaternion.from_array(Q)).components, ops.quat_multiply(Q, Q))


def _layouts(k: kernel) -> set[str]:
    """The layouts of the arrays numba compiled ``k`` for (none if it never compiled)."""
    if k._compiled is None:
        return set()
    return {t.layout for sig in k._compiled.signatures for t in sig if hasattr(t, "layout")}


def test_column_major_and_sliced_arrays_go_through_c_ordered_copies():
    """A pandas or Polars block is column-major: the kernels take it, and write an output
    given in any layout, without numba compiling them anew for strided arrays."""
    q = G.standard_normal((3000, 4))
    wide = np.zeros((3000, 9))
    wide[:, 1::2] = q
    calls = {
        "normalize": lambda x: F.quat_normalize(x),
        "euler": lambda x: F.euler_from_quat(F.quat_normalize(x), "ZYX"),
        "matrix": lambda x: F.matrix_from_quat(x),
        "rotvec": lambda x: F.rotvec_from_quat(x),
        "multiply": lambda x: F.quat_multiply(x, x[::-1]),
        "from matrix": lambda x: F.quat_from_matrix(np.asfortranarray(F.matrix_from_quat(x).reshape(-1, 9)).reshape(-1, 3, 3))[0],
    }
    with compiled_only():  # however small the process's first batches, compiled
        for name, f in calls.items():
            want = f(q)
            for strided in (np.asfortranarray(q), wide[:, 1::2]):
                assert not strided.flags.c_contiguous
                assert f(strided).tobytes() == np.ascontiguousarray(want).tobytes(), name
    # nothing compiled for another layout: the kernels with a loop compiled ahead of time
    # compile nothing at all, multiply_rows (jit-compiled) compiles for C-contiguous rows
    kernels = [kq.normalize_fast_rows, kq.normalize_rows, kq.multiply_rows, km.matrix_from_quat_rows, km.quat_from_matrix_rows]
    assert all(_layouts(k) <= {"C"} for k in kernels), {k.__name__: _layouts(k) for k in kernels}
    assert _layouts(kq.multiply_rows) == {"C"}
    # an output of another layout is written where it is
    out = np.asfortranarray(np.full((3000, 4), np.nan))
    assert kq.normalize_rows(np.asfortranarray(q), out) == -1
    assert out.tobytes(order="A") == np.asfortranarray(F.quat_normalize(q)).tobytes(order="A")


def test_strided_inputs_are_never_written_and_outputs_always_are():
    """Only the copies a kernel wrote go back: an input read through a copy is left
    alone (one that warns when written, from ``np.broadcast_arrays``, does not warn), an
    output that shares memory with a strided input gets what was written, and a read-only
    strided output is an error rather than a result thrown away."""
    import warnings

    q = G.standard_normal((3000, 4))
    shared = np.broadcast_arrays(q[:, ::-1], np.zeros((3000, 1)))[0]  # writeable, warns on write
    assert not shared.flags.c_contiguous
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = F.quat_normalize(shared)
    assert got.tobytes() == F.quat_normalize(np.ascontiguousarray(q[:, ::-1])).tobytes()
    x = q.copy()
    want = F.quat_normalize(np.ascontiguousarray(x[::-1]))
    assert kq.normalize_rows(x[::-1], x) == -1  # the input is x reversed; x is the output
    assert x.tobytes() == want.tobytes()
    out = np.asfortranarray(np.zeros((3000, 4)))
    out.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        kq.normalize_rows(np.asfortranarray(q), out)
