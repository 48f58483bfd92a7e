"""Compiled kernels: plain Python that numba compiles lazily.

Two kinds of function live in this package:

* ``@scalar`` functions take and return Python floats (tuples of them). They hold every
  formula of the library, once. A single rotation is computed by calling them directly,
  so converting one rotation never imports numba and never compiles anything.
* ``@kernel`` functions are loops over 2-D ``float64`` arrays that call the scalar
  functions row by row and write into a preallocated ``out``. They are compiled by numba
  on first call (``cache=True``, never fastmath) and memoised.

When a kernel is compiled, the scalar functions it names are swapped for their compiled
twins (compiled the same way, recursively), so one Python source serves both paths.
``NUMBA_DISABLE_JIT=1``, or :func:`jit_disabled`, runs every kernel as plain Python, which
lets tests see inside the kernel bodies.

The commonest single-rotation calls also have C twins (``src/orientation/_single.c``,
which names the scalar functions each one writes out): a change to one of those scalar
functions needs the same change there, and ``tests/test_single.py`` fails until the two
agree bit for bit.
"""

from __future__ import annotations

import contextlib
import dis
import functools
import os
import types
from collections.abc import Callable, Iterator
from typing import Any

__all__ = ["scalar", "kernel", "jit_disabled", "jit_enabled"]

_ENV_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0").strip() not in ("", "0")
_state = {"jit": not _ENV_DISABLED}

_SCALAR_MARK = "_orientation_scalar"
_INLINE = "_orientation_inline"
_COMPILED_BY = "_orientation_compiled_by"
_compiled_scalars: dict[Callable[..., Any], Any] = {}


def scalar(
    fn: Callable[..., Any] | None = None,
    *,
    inline: bool = False,
    compiled: Callable[[], Any] | None = None,
) -> Any:
    """Mark a float-in, float-out function as usable inside kernels.

    The function is the one implementation of its formula: a single item calls it as
    Python, and a compiled kernel calls its compiled copy, so the two give the same bits.

    ``inline=True`` has numba inline the compiled function into its callers: LLVM's own
    inliner leaves functions of a few dozen operations (an ``atan2``) as calls, and a
    call in a loop's body keeps the loop from vectorising. It costs compile time, so it
    is kept for the small functions on the hot paths.

    With ``compiled=factory``, compiled kernels call what ``factory()`` returns (a numba
    intrinsic for an instruction Python has no name for, such as a fused multiply-add)
    and Python calls the decorated function, which must compute the same correctly
    rounded result. The factory runs only when a kernel compiles, so it may import numba.
    """

    def mark(source: Callable[..., Any]) -> Callable[..., Any]:
        setattr(source, _SCALAR_MARK, True)
        setattr(source, _INLINE, inline)
        if compiled is not None:
            setattr(source, _COMPILED_BY, compiled)
        return source

    return mark if fn is None else mark(fn)


def _rebind(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Copy of ``fn`` whose globals name compiled twins of the scalar functions it calls."""
    import numba

    namespace = dict(fn.__globals__)
    # LOAD_GLOBAL names only: co_names also holds attribute names such as the exp of math.exp
    names = {ins.argval for ins in dis.get_instructions(fn) if ins.opname == "LOAD_GLOBAL"}
    for name in names:
        target = namespace.get(name)
        if getattr(target, _SCALAR_MARK, False):
            if target not in _compiled_scalars and hasattr(target, _COMPILED_BY):
                _compiled_scalars[target] = getattr(target, _COMPILED_BY)()
            elif target not in _compiled_scalars:
                options = {"inline": "always"} if getattr(target, _INLINE, False) else {}
                _compiled_scalars[target] = numba.njit(cache=True, error_model="numpy", **options)(_rebind(target))
            namespace[name] = _compiled_scalars[target]
    clone = types.FunctionType(
        fn.__code__, namespace, fn.__name__, fn.__defaults__, fn.__closure__
    )
    clone.__qualname__ = fn.__qualname__
    clone.__module__ = fn.__module__
    return clone


class kernel:
    """A loop kernel: compiled by numba on first call, run as Python when jit is off."""


    def __init__(self, fn: Callable[..., Any]) -> None:
        self.py = fn
        self._compiled: Any = None
        functools.update_wrapper(self, fn)  # type: ignore[arg-type]

    def compiled(self) -> Any:
        """The numba dispatcher, compiling (or loading from the disk cache) on first use."""
        if self._compiled is None:
            import numba

            # error_model="numpy": 1/0 gives inf instead of raising, which also keeps the
            # loops free of per-division checks; callers validate inputs instead.
            self._compiled = numba.njit(cache=True, nogil=True, error_model="numpy")(
                _rebind(self.py)
            )
        return self._compiled

    def __call__(self, *args: Any) -> Any:
        if _state["jit"]:
            return self.compiled()(*args)
        import numpy as np

        # as compiled with error_model="numpy": overflow and 0/0 give inf/nan quietly
        with np.errstate(all="ignore"):
            return self.py(*args)


def jit_enabled() -> bool:
    """Whether kernels currently run compiled."""
    return _state["jit"]


@contextlib.contextmanager
def jit_disabled() -> Iterator[None]:
    """Run every kernel as plain Python inside the ``with`` block (for tests and coverage)."""
    previous = _state["jit"]
    _state["jit"] = False
    try:
        yield
    finally:
        _state["jit"] = previous
