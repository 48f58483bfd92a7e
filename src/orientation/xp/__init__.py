"""The formulas of ``orientation`` on arrays of any array-API library: PyTorch, JAX,
CuPy, ``array_api_strict`` (and, for the representations below, numpy).

The functional layer (:mod:`orientation.functional`) sends every array that is not a
numpy array here; numpy stays on the compiled kernels. The results are arrays of the
input's library, device and dtype (float32 stays float32, integers become float64);
nothing is copied to the host. Every formula is written branch-free (``where``, no
Python control flow on values), so it traces (``jax.jit``, ``torch.compile``) and
differentiates, with finite gradients at the identity and at half turns (the double
``where``; each module says what is returned where a gradient does not exist).

Bad input: eager arrays raise the same clear ValueErrors as numpy (a single boolean is
read from the device to decide); traced arrays (JAX tracers, ``torch.compile``,
``torch.func`` transforms) cannot raise, and give NaN where the input was invalid.
Inside :func:`checks`, JAX code gets a ``jax.experimental.checkify`` check as well,
which ``checkify.checkify`` turns into an error value.

This package loads when the first array of another library reaches the functional
layer's seam (:mod:`orientation._xp_slot`), and imports no tensor library itself: torch,
JAX and ``array_api_compat`` are imported when an array of theirs first arrives.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator

from .._backend import _state, is_foreign, jax_setup, namespace, torch_setup
from .. import _xp_slot
from .calculus import *  # noqa: F403
from .euler import *  # noqa: F403
from .geometry import *  # noqa: F403
from .interpolation import *  # noqa: F403
from .matrix import *  # noqa: F403
from .pose import *  # noqa: F403
from .quaternion import *  # noqa: F403
from .rotvec import *  # noqa: F403
from .spline import *  # noqa: F403
from .statistics import *  # noqa: F403
from ..functional.sixd import matrix_from_6d, sixd_from_matrix, special_procrustes  # noqa: F401  (any namespace)

__all__ = ["checks", "is_foreign", "namespace", "prepare_torch"]

_xp_slot.XP.append(sys.modules[__name__])
prepare_torch = torch_setup
if "torch" in sys.modules:
    torch_setup()
if "jax" in sys.modules:
    jax_setup()


@contextlib.contextmanager
def checks() -> Iterator[None]:
    """Within this block, invalid input traced by JAX adds a ``checkify`` check (wrap the
    function in ``jax.experimental.checkify.checkify`` to receive it as an error).

    The check is part of the program when it is traced: a function that ``jax.jit``
    traced before the block is taken from JAX's cache without it, and one traced inside
    the block must be called under ``checkify`` (JAX refuses a check that was not
    functionalised). Trace the function to check inside the block, as
    ``checkify.checkify(jax.jit(f))``, and keep that one for checked calls."""
    old = getattr(_state, "checkify", False)
    _state.checkify = True
    try:
        yield
    finally:
        _state.checkify = old
