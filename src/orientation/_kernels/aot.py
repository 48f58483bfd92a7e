"""Ahead-of-time compiled loop kernels: the compiled loops of whole-array conversions
without numba at run time.

numba's import (about 0.4 s) and the loading of its cached kernels (0.1-0.2 s) are a
fixed cost that a process converting one file pays once, and that is most of the
command's time beside cheap columnar I/O. At install, ``setup.py`` compiles the loop
kernels named in ``_kernels.AOT_SIGNATURES`` ahead of time (``numba.pycc``, with the options a
kernel is jit-compiled with: ``error_model="numpy"``, so that the loops vectorise as the
jit-compiled ones do) into an extension module named after a hash of this package's
kernel sources (``_kernels.aot_module_name``). A kernel finds its compiled loop by that name,
so a kernel whose source changed after the install finds none and is jit-compiled as
before. The module is built for x86-64-v3 (AVX2, FMA) and used only where the CPU says it
has those; elsewhere, and where it was not built, the kernels are compiled by numba. Its
results are the jit-compiled kernels' bit for bit (the same LLVM from the same source,
without contraction or reassociation; tests/test_aot.py).

``python -m orientation._kernels.aot DIR`` builds the module into ``DIR``.
"""

from __future__ import annotations

import glob
import os
import sys
from typing import Any

import numba.pycc.compiler as pycc_compiler
from numba.core.compiler import Flags
from numba.pycc import CC

from . import AOT_PREFIX, AOT_SIGNATURES, AOT_TARGET, _rebind, aot_module_name
from . import euler, matrix, quaternion, rotvec  # noqa: F401  (the kernels' modules, looked up by name)


class _KernelFlags(Flags):
    """The jit-compiled kernels' flags (``_kernels._njit``): their error model (no
    division checks, whose branches would keep the loops from vectorising) and
    ``nogil`` (the wrapper releases the GIL around the loop, so the command's reading,
    converting and writing threads overlap)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.error_model = "numpy"
        self.release_gil = True


def build(directory: str) -> str:
    """Compile the loops of ``AOT_SIGNATURES`` into ``directory`` (and delete the modules
    of earlier sources there); returns the module's name."""
    name = aot_module_name()
    cc = CC(name)
    cc.output_dir = directory
    cc.target_cpu = AOT_TARGET
    cc.verbose = False
    for kernel, (module, signature, _) in AOT_SIGNATURES.items():
        fn = getattr(sys.modules[f"{__package__}.{module}"], kernel)
        cc.export(kernel, signature)(_rebind(fn.py))
    saved = pycc_compiler.Flags
    pycc_compiler.Flags = _KernelFlags
    try:
        cc.compile()
    finally:
        pycc_compiler.Flags = saved
    for old in glob.glob(os.path.join(directory, AOT_PREFIX + "*")):
        if os.path.isfile(old) and not os.path.basename(old).startswith(name + "."):
            os.remove(old)
    return name


if __name__ == "__main__":
    print(build(sys.argv[1]))
