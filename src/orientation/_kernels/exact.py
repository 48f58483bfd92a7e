"""Error-free transformations: a product or a sum as a rounded value plus its exact error.

``fma(a, b, c)`` rounds ``a * b + c`` once. Compiled kernels get it as the hardware
instruction (LLVM's ``llvm.fma.f64``, which vectorises); interpreted code gets libm's
``fma`` through ``orientation._single`` where that module is built, else ``math.fma``
(Python 3.13+), else libm's through ctypes (checked on known products first), else an
exact rational evaluation: all correctly rounded, so every path gives the same bits.
"""

from __future__ import annotations

import math
from typing import Any

from . import scalar

__all__ = ["fma", "square", "two_sum", "fast_two_sum"]

def _llvm_fma() -> Any:
    """A numba intrinsic that emits ``llvm.fma.f64`` on float64 arguments."""
    from llvmlite import ir
    from numba.core import types
    from numba.extending import intrinsic

    @intrinsic
    def fma_f64(typingctx: Any, a: Any, b: Any, c: Any) -> Any:
        if not all(isinstance(t, types.Float) for t in (a, b, c)):
            return None
        signature = types.float64(a, b, c)

        def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
            values = [context.cast(builder, v, t, types.float64) for v, t in zip(args, sig.args)]
            d = ir.DoubleType()
            fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
            return builder.call(fn, values)

        return signature, codegen

    return fma_f64


def _fma_exact(a: float, b: float, c: float) -> float:
    """``a * b + c`` evaluated exactly in rationals, then rounded once (to nearest even)."""
    if not (math.isfinite(a) and math.isfinite(b)):
        return a * b + c
    if not math.isfinite(c):
        return c  # a finite product, even one beyond the float range, plus inf or nan
    from fractions import Fraction

    value = Fraction(a) * Fraction(b) + Fraction(c)
    if not value:
        return (a * b) + c  # an exact zero, with IEEE's sign rule
    try:
        return float(value)  # int / int: correctly rounded
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def _fma_math(a: float, b: float, c: float) -> float:
    """``math.fma``, quiet as the instruction is: it raises where IEEE 754 gives inf or NaN."""
    try:
        return math.fma(a, b, c)  # type: ignore[attr-defined]
    except (ValueError, OverflowError):
        return _fma_exact(a, b, c)


def _fma_libm() -> Any:
    """The C library's ``fma`` through ctypes (about 0.3 us a call), if it rounds once on
    a few products whose single rounding is known; else None."""
    try:
        import ctypes
        import ctypes.util

        lib = ctypes.CDLL(ctypes.util.find_library("m") or ctypes.util.find_library("c"))
        f = lib.fma
        f.restype, f.argtypes = ctypes.c_double, (ctypes.c_double,) * 3
    except (OSError, AttributeError, TypeError):
        return None
    probes = ((1.0 + 2.0**-52, 1.0 - 2.0**-52, -1.0), (0.1, 10.0, -1.0), (1e308, 10.0, -1e308), (3.0, 1.0 / 3.0, -1.0))
    return f if all(f(*p) == _fma_exact(*p) for p in probes) else None


try:
    from .._single import fma as _fma
except ImportError:  # built without a C compiler: math.fma (3.13+), libm's, or exact rationals
    _fma = _fma_math if hasattr(math, "fma") else (_fma_libm() or _fma_exact)


@scalar(compiled=_llvm_fma)
def fma(a, b, c):
    """``a * b + c`` with a single rounding."""
    return _fma(a, b, c)


@scalar(inline=True)
def square(a):
    """``a * a = p + e`` exactly, for ``|a| < 1e150``: ``e = fma(a, a, -p)``."""
    p = a * a
    return p, fma(a, a, -p)


@scalar(inline=True)
def two_sum(a, b):
    """``a + b = s + e`` exactly (Knuth, TAOCP vol. 2, sec. 4.2.2, Theorem B)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@scalar(inline=True)
def fast_two_sum(a, b):
    """``a + b = s + e`` exactly when ``a = 0`` or ``|a| >= |b|`` (Dekker's Fast2Sum, "A
    floating-point technique for extending the available precision", Numer. Math. 18,
    1971): three operations where :func:`two_sum` takes six."""
    s = a + b
    return s, b - (s - a)
