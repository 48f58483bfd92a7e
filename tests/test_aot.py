"""The loop kernels compiled ahead of time (``orientation._kernels.aot``, built at install):
built for the current kernel sources, bit for bit the jit-compiled kernels, used in place of
numba (a process converting whole arrays never imports it), and not used once a kernel's
source has changed."""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import orientation._kernels as K
from orientation import Rotation
from orientation.functional import euler

from . import edge_cases

pytestmark = pytest.mark.skipif(
    not K._cpu_has_aot_target(), reason=f"this CPU lacks the instructions of {K.AOT_TARGET} the loops are built for"
)


def _kernel(name: str) -> K.kernel:
    return getattr(importlib.import_module(f"orientation._kernels.{K.AOT_SIGNATURES[name][0]}"), name)


def test_every_loop_is_built_for_these_sources():
    """``make test``'s install builds them (setup.py); a numba without ``numba.pycc`` would
    be the one reason not to, and this numba has it."""
    pytest.importorskip("numba.pycc", reason="this numba has no numba.pycc to compile ahead of time with")
    assert sorted(K.aot_loops()) == sorted(K.AOT_SIGNATURES), f"orientation.{K.aot_module_name()} was not built: see the install"
    for name in K.AOT_SIGNATURES:
        assert _kernel(name).aot is K.aot_loops()[name]


def _quats() -> np.ndarray:
    bank = edge_cases.quaternions()
    g = np.random.default_rng(8)
    q = np.concatenate([bank, -bank, g.standard_normal((500, 4))])
    return np.ascontiguousarray(q / np.linalg.norm(q, axis=1, keepdims=True))


def _odd_quats() -> np.ndarray:
    """Far from unit, zero, tiny, huge, non-finite."""
    q = _quats()[:200]
    odd = [q * 3.0, q * 1e-200, q * 1e200, np.zeros((2, 4)), np.full((2, 4), np.nan), np.array([[np.inf, 0, 0, 0]] * 2)]
    return np.ascontiguousarray(np.concatenate(odd))


def _runs(name: str) -> list[tuple]:
    """Argument tuples for kernel ``name``: inputs, then fresh outputs, then parameters."""
    q, odd = _quats(), _odd_quats()
    n, m = len(q), len(odd)
    if name == "matrix_from_quat_rows":
        return [(q, np.empty((n, 9))), (odd, np.empty((m, 9)))]
    if name == "quat_from_matrix_rows":
        mats = Rotation.from_quat(q).as_matrix().reshape(n, 9)
        bad = np.concatenate([mats[:50] * 1.001, mats[:50] * -1.0, np.full((2, 9), np.nan), np.zeros((2, 9))])
        rows = np.ascontiguousarray(np.concatenate([mats, bad]))
        return [(rows, np.empty((len(rows), 4)), np.empty(len(rows)))]
    if name == "euler_from_quat_rows":
        locks = [Rotation.from_euler("ZYX", [30.0, mid, 40.0], degrees=True).as_quat() for mid in (90.0, -90.0, 90.0 - 1e-9)]
        rows = np.ascontiguousarray(np.concatenate([q, locks]))
        runs = []
        for seq in ["XYZ", "ZYX", "ZXZ", "YXY", "xyz", "zyx", "zxz", "xzx"]:
            _, i, j, k, intrinsic = euler._plan(seq)
            for scale, tol in ((1.0, euler._LOCK_TOL_64), (euler.DEG_PER_RAD, 1e-6)):
                runs.append((rows, np.empty((len(rows), 3)), i, j, k, intrinsic, scale, tol))
        return runs
    if name in ("normalize_fast_rows", "normalize_fast_xyzw_rows", "normalize_rows"):
        return [(q, np.empty((n, 4))), (odd, np.empty((m, 4)))]
    if name in ("xyzw_from_quat_rows", "rotvec_from_quat_rows"):
        return [(q, np.empty((n, 4 if name.startswith("xyzw") else 3)))]
    if name == "quat_from_rotvec_rows":
        v = Rotation.from_quat(q).as_rotvec()
        extra = [v * 1e-300, v * 1e160, v * 1e300, v * 7.0, np.full((2, 3), np.nan)]
        rows = np.ascontiguousarray(np.concatenate([v] + extra))
        return [(rows, np.empty((len(rows), 4)))]
    raise AssertionError(f"no inputs for {name}")


@pytest.mark.parametrize("name", sorted(K.AOT_SIGNATURES))
def test_the_loops_are_the_jit_compiled_kernels_bit_for_bit(name):
    kernel = _kernel(name)
    if kernel.aot is None:
        pytest.fail(f"{name} has no ahead-of-time loop (test_every_loop_is_built_for_these_sources says why)")
    jit = kernel.compiled()
    for args in _runs(name):
        ours = [np.zeros_like(a) + a if isinstance(a, np.ndarray) else a for a in args]
        theirs = [np.zeros_like(a) + a if isinstance(a, np.ndarray) else a for a in args]
        r1, r2 = kernel.aot(*ours), jit(*theirs)
        assert r1 == r2, (name, r1, r2)
        for a, b in zip(ours, theirs):
            if isinstance(a, np.ndarray):  # the outputs (inputs are read only)
                assert a.tobytes() == b.tobytes(), name


def test_other_argument_types_take_the_jit_compiled_kernel():
    """A strided input is no ``f8[:, ::1]`` (the compiled wrapper would read it as one):
    the call goes on to numba, with the same results; so do float32 and read-only outputs."""
    q = _quats()
    strided = np.repeat(q, 2, axis=0)[::2]
    assert not strided.flags.c_contiguous
    assert Rotation.from_quat(strided).as_matrix().tobytes() == Rotation.from_quat(q).as_matrix().tobytes()
    assert (Rotation.from_quat(q).as_euler("ZYX", gimbal="ignore").tobytes()
            == Rotation.from_quat(strided).as_euler("ZYX", gimbal="ignore").tobytes())
    kernel = _kernel("matrix_from_quat_rows")
    out = np.empty((len(q), 9))
    frozen = out.copy()
    frozen.flags.writeable = False
    for args in [(strided, out), (q.astype(np.float32), out), (q, frozen), (q, out[:, :4]), (q[0], out[0]), (q,)]:
        assert not K._aot_takes(kernel._aot_arrays, args)
    assert K._aot_takes(kernel._aot_arrays, (q, out))
    readonly = q.copy()
    readonly.flags.writeable = False
    assert K._aot_takes(kernel._aot_arrays, (readonly, out))  # inputs may be read only


def test_a_changed_kernel_source_finds_no_loop(tmp_path, monkeypatch):
    """The module is named after the sources' hash: one changed byte in any kernel file,
    and the loops of the old sources are not found (numba compiles the new ones)."""
    copy = tmp_path / "_kernels"
    shutil.copytree(K._KERNEL_SOURCES, copy, ignore=shutil.ignore_patterns("__pycache__"))
    installed = K.aot_module_name()
    assert sorted(K.aot_loops.__wrapped__()) == sorted(K.AOT_SIGNATURES)
    monkeypatch.setattr(K, "_KERNEL_SOURCES", str(copy))
    assert K.aot_module_name() == installed  # the same bytes elsewhere: the same module
    with open(copy / "matrix.py", "a") as f:
        f.write("\n# changed\n")
    assert K.aot_module_name() != installed
    assert K.aot_loops.__wrapped__() == {}


def test_whole_array_conversions_never_import_numba():
    code = (
        "import sys, numpy as np\n"
        "from orientation import Rotation\n"
        "q = np.random.default_rng(1).standard_normal((300000, 4))\n"
        "r = Rotation.from_quat(q)\n"
        "r.as_euler('ZYX'); Rotation.from_matrix(r.as_matrix()); Rotation.from_rotvec(r.as_rotvec())\n"
        "r.as_quat(scalar_first=False); Rotation.from_quat(np.ascontiguousarray(q[:, [1, 2, 3, 0]]), scalar_first=False)\n"
        "print('numba' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
