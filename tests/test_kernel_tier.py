"""A process's first small batches run the kernels as Python; they give the compiled kernels' bits.

Every public operation of the registry is computed on the edge bank twice, with its
kernels interpreted (what a first small batch runs) and compiled, and the two must be
identical bit for bit; a fresh process converting a thousand rotations must not import
numba, and one converting more than the allowance must.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from orientation import _kernels
from orientation._kernels import compiled_only, jit_disabled
from tests import edge_cases
from tests.registry import OPERATIONS
from tests.test_single_batch import _bits, _plain

_BANK = edge_cases.quaternions()


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("op", OPERATIONS, ids=lambda op: op.name)
def test_interpreted_batch_equals_compiled_batch(op, dtype):
    args = op.inputs(_BANK.astype(dtype))
    with compiled_only():
        compiled = _bits(_plain(op.call(*args)))
    with jit_disabled():  # the kernels' Python, as the first batches of a process run them
        interpreted = _bits(_plain(op.call(*args)))
    assert interpreted == compiled, f"{op.name} ({np.dtype(dtype).name})"


_FIRST_BATCH = """
import sys
import numpy as np
from orientation import Rotation
n = int(sys.argv[1])
rng = np.random.default_rng(7)
q = rng.standard_normal((n, 4))
r = Rotation.from_quat(q)
# composition: a kernel with no loop compiled ahead of time (the others may have one)
out = [r.as_matrix(), r.as_euler("ZYX"), Rotation.from_rotvec(r.as_rotvec()).as_quat(),
       Rotation.from_matrix(r.as_matrix()).as_quat(), (r * r).as_quat()]
sys.stdout.buffer.write(("numba" in sys.modules).to_bytes(1, "little") + b"".join(a.tobytes() for a in out))
"""


def _fresh(n: int) -> tuple[bool, bytes]:
    done = subprocess.run([sys.executable, "-c", _FIRST_BATCH, str(n)], capture_output=True, check=True)
    return bool(done.stdout[0]), done.stdout[1:]


def test_a_first_batch_of_a_thousand_loads_no_numba_and_gives_the_compiled_bits():
    numba_loaded, got = _fresh(1000)
    assert not numba_loaded
    from orientation import Rotation

    rng = np.random.default_rng(7)
    q = rng.standard_normal((1000, 4))
    with compiled_only():
        r = Rotation.from_quat(q)
        want = [r.as_matrix(), r.as_euler("ZYX"), Rotation.from_rotvec(r.as_rotvec()).as_quat(),
                Rotation.from_matrix(r.as_matrix()).as_quat(), (r * r).as_quat()]  # fmt: skip
    assert got == b"".join(a.tobytes() for a in want)


def test_a_batch_beyond_the_allowance_compiles():
    n = _kernels.INTERPRETED_ELEMENTS // 4 + 1
    numba_loaded, _ = _fresh(n)
    assert numba_loaded


def test_compiled_only_restores_the_allowance():
    before = _kernels._state["interpret"]
    with compiled_only():
        assert _kernels._state["interpret"] == 0
    assert _kernels._state["interpret"] == before


@pytest.mark.parametrize("setting, numba_loaded", [("0", True), ("not a number", False)])
def test_the_allowance_is_read_from_the_environment(setting, numba_loaded):
    import os

    env = dict(os.environ, ORIENTATION_INTERPRETED_ELEMENTS=setting)
    done = subprocess.run([sys.executable, "-c", _FIRST_BATCH, "10"], capture_output=True, check=True, env=env)
    assert bool(done.stdout[0]) is numba_loaded



def test_the_command_reading_and_converting_threads_load_numba_together(tmp_path):
    """The command normalises in its reading thread and converts in another; past the C
    loops' allowance both load numba, about together: importing it in two threads at
    once handed one of them partly initialised modules (in 2 of 6 runs, before a lock)."""
    src = tmp_path / "q.npy"
    np.save(src, np.random.default_rng(2).standard_normal((3_000_000, 4)))
    cmd = [sys.executable, "-m", "orientation", "convert", "--from", "quat", "--to", "euler:ZYX", "-i", str(src),
           "-o", str(tmp_path / "out.npy"), "-q"]  # fmt: skip
    for _ in range(4):
        done = subprocess.run(cmd, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr[-2000:]
