"""``atan2`` as arithmetic, so loops that need it can vectorise.

A call to libm's ``atan2`` inside a loop kernel cannot be vectorised (numba has no vector
math library here, and fastmath is not used), so loops bound by it run one row at a time.
The function below is a polynomial and exact floating-point steps only, which LLVM turns
into SIMD code once it is inlined into a loop (``inline=True``). It is a
``@scalar(python=...)`` pair: plain-Python calls (a single rotation) go to
``math.atan2``, which is faster there, and ``tests/test_trig.py`` binds the two.

``sincos`` does the same for the rotation-vector loop, for arguments up to
``SINCOS_MAX``; it flags larger ones, which that loop redoes with libm.
"""

from __future__ import annotations

import math

from . import scalar
from .exact import fma

__all__ = ["atan2", "sincos", "SINCOS_MAX"]

_HALF_PI = 0.5 * math.pi
_PI_4 = 0.25 * math.pi

# Cephes atan (S. L. Moshier, Cephes Math Library, atan.c): atan(u) = u + u^3 P(u^2)/Q(u^2)
# on |u| <= 0.66, peak relative error 2.6e-18.
_AP = (-8.750608600031904122785e-1, -1.615753718733365076637e1, -7.500855792314704667340e1,
       -1.228866684490136173410e2, -6.485021904942025371773e1)  # fmt: skip
_AQ = (2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2,
       4.853903996359136964868e2, 1.945506571482613964425e2)  # fmt: skip
_MOREBITS = 6.123233995736765886130e-17  # pi/2 - fl(pi/2)


@scalar(python=math.atan2, inline=True)
def atan2(y, x):
    """``atan2(y, x)`` in [-pi, pi], absolute error about 1 eps (tested against mpmath).

    ``t = min/max`` of ``|x|, |y|`` lies in [0, 1]; above 0.66 Cephes' reduction
    ``(t - 1)/(t + 1)`` (``t - 1`` exact) maps it into the core interval. The octant is
    restored with ``pi/2`` and ``pi`` written as ``fl + _MOREBITS`` terms.
    """
    ax, ay = abs(x), abs(y)
    swap = ay > ax
    n, d = (ax, ay) if swap else (ay, ax)
    t = n / d if d > 0.0 else 0.0
    mid = t > 0.66
    u = (t - 1.0) / (t + 1.0) if mid else t
    z = u * u
    p = (((( _AP[0] * z + _AP[1]) * z + _AP[2]) * z + _AP[3]) * z + _AP[4]) * z
    q = ((((z + _AQ[0]) * z + _AQ[1]) * z + _AQ[2]) * z + _AQ[3]) * z + _AQ[4]
    r = u + u * (p / q)
    if mid:
        r = _PI_4 + (r + 0.5 * _MOREBITS)
    if swap:
        r = _HALF_PI + (_MOREBITS - r)
    if x < 0.0:
        r = math.pi + (2.0 * _MOREBITS - r)
    return math.copysign(r, y)


# Cody & Waite, "Software Manual for the Elementary Functions", Prentice-Hall, 1980,
# ch. 8: x = n pi/2 + r with pi/2 split into parts whose products with n are exact. The
# parts are fdlibm's pio2_1, pio2_2, pio2_3 and pio2_3t (Sun Microsystems, 1993,
# e_rem_pio2.c): 31, 32 and 28 significant bits, then a full double, together within
# 2^-159 of pi/2. For n <= 2^21 the first three products are exact, so the reduction is
# exact up to the last, negligible product; |x| <= _REDUCE_MAX keeps n <= 2^21.
_P1 = 1.57079632673412561417e00
_P2 = 6.07710050630396597660e-11
_P3 = 2.02226624871116645580e-21
_P4 = 8.47842766036889956997e-32
_TWO_OVER_PI = 6.36619772367581382433e-01
_REDUCE_MAX = 2097152.0 * _P1
# Adding and subtracting 1.5 * 2^52 rounds a double below 2^51 to an integer (to nearest).
_ROUND = 6755399441055744.0

# Cephes sin.c (Moshier, Cephes Math Library 2.8, 2000): on [-pi/4, pi/4],
# sin r = r + r^3 S(r^2) and cos r = 1 - r^2/2 + r^4 C(r^2).
_S = (1.58962301576546568060e-10, -2.50507477628578072866e-8, 2.75573136213857245213e-6,
      -1.98412698295895385996e-4, 8.33333333332211858878e-3, -1.66666666666666307295e-1)  # fmt: skip
_C = (-1.13585365213876817300e-11, 2.08757008419747316778e-9, -2.75573141792967388112e-7,
      2.48015872888517045348e-5, -1.38888888888730564116e-3, 4.16666666666665929218e-2)  # fmt: skip


def _libm_sincos(x):
    return math.sin(x), math.cos(x), True


@scalar(python=_libm_sincos, inline=True)
def sincos(x):
    """``(sin x, cos x, exact)`` by reduction modulo pi/2, about 1 ulp (see the tests).

    Beyond ``|x| <= SINCOS_MAX`` (about 3.3e6) ``exact`` is False and the values are
    not sin and cos of ``x``: callers redo those arguments with libm.

    ``|x| - n P1`` is exact (Sterbenz' lemma), the next two parts are subtracted with
    Knuth's TwoSum, so the reduced argument is the double-double ``y0 + y1``. Its
    ``sin`` and ``cos`` use ``sin(y0 + y1) = sin y0 + y1 cos y0`` and
    ``cos(y0 + y1) = cos y0 - y1 sin y0`` (``y1 <= ulp(y0)/2``, so higher terms vanish),
    and ``cos y0 = w + ((1 - w) - r^2/2 + ...)`` with ``w = 1 - r^2/2``, whose rounding
    error ``(1 - w) - r^2/2`` is exact (fdlibm k_cos.c). The quadrant ``n mod 4`` then
    picks and signs the pair. Polynomials and products run as fused multiply-adds (one
    instruction in kernels; evaluated exactly when this source runs as Python, as with
    jit disabled: plain calls go to libm). Every step is a select, not a branch (a libm call under a
    branch would keep a loop from vectorising): larger arguments are clamped and flagged.
    """
    exact = abs(x) <= _REDUCE_MAX
    a = abs(x) if exact else _REDUCE_MAX  # also for nan
    n = (a * _TWO_OVER_PI + _ROUND) - _ROUND
    t = fma(-n, _P1, a)
    w = n * _P2
    r = t - w
    b = r - t
    e = (t - (r - b)) - (w + b)
    w = n * _P3
    y0 = r - w
    b = y0 - r
    e = fma(-n, _P4, e + ((r - (y0 - b)) - (w + b)))
    r = y0 + e
    y1 = e - (r - y0)
    y0 = r
    z = y0 * y0
    sp = fma(fma(fma(fma(fma(_S[0], z, _S[1]), z, _S[2]), z, _S[3]), z, _S[4]), z, _S[5])
    cp = fma(fma(fma(fma(fma(_C[0], z, _C[1]), z, _C[2]), z, _C[3]), z, _C[4]), z, _C[5])
    hz = 0.5 * z
    s = y0 + fma(y0 * z, sp, y1 * (1.0 - hz))
    w = 1.0 - hz
    c = w + (((1.0 - w) - hz) + fma(z * z, cp, -(y0 * y1)))
    k = int(n)  # the quadrant is k mod 4: sin, cos, -sin, -cos from the bits of k
    odd = (k & 1) == 1
    sa = c if odd else s
    ca = s if odd else c
    sa = -sa if (k & 2) == 2 else sa
    ca = -ca if ((k + 1) & 2) == 2 else ca
    return math.copysign(1.0, x) * sa, ca, exact


SINCOS_MAX = _REDUCE_MAX
