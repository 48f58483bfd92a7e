"""``atan2`` and ``sincos`` as arithmetic: one implementation for single items and loops.

A call to libm's ``atan2`` inside a loop kernel cannot be vectorised (numba has no vector
math library here, and fastmath is not used), so loops bound by it would run one row at
a time. The functions below are polynomials and exact floating-point steps only, which
LLVM turns into SIMD code once they are inlined into a loop (``inline=True``). A single
item runs the same source (interpreted, or in ``orientation._single``'s C, which writes
the same operations out), so a single rotation and its row of a batch get the same bits.

``sincos`` covers arguments up to ``SINCOS_MAX``; it flags larger ones, which callers
redo with libm's ``sin`` and ``cos`` (in both paths alike).
"""

from __future__ import annotations

import math

from . import scalar
from .exact import fast_two_sum, fma

__all__ = ["atan2", "atan2_nonneg", "sincos", "SINCOS_MAX", "RAD_PER_DEG", "DEG_PER_RAD"]

RAD_PER_DEG = math.pi / 180.0
"""Radians in a degree: ``angle * RAD_PER_DEG`` is in radians, ``angle / RAD_PER_DEG`` in degrees."""
DEG_PER_RAD = 180.0 / math.pi
"""Degrees in a radian (not exactly ``1 / RAD_PER_DEG``: each is its own correctly rounded value)."""

_HALF_PI = 0.5 * math.pi

# atan u = u + u^3 R(u^2) on |u| <= 1/4: R is the Chebyshev fit of degree 8 to
# (atan u - u) / u^3 on u^2 in [0, 1/16] (mpmath.chebyfit at 40 digits), within 4.1e-18
# of it; the coefficients from the highest power down.
_R = (-0.041034266985419496, 0.057529943904780285, -0.06658687414697743, 0.07692017877237385,
      -0.09090902874969416, 0.11111111035986847, -0.1428571428525851, 0.19999999999998933,
      -0.3333333333333333)  # fmt: skip
_MOREBITS = 6.123233995736765886130e-17  # pi/2 - fl(pi/2); pi carries twice it

# atan(1/2) and atan(1) = pi/4 as head + tail (to 2^-106 relative): the reduction points.
_ATAN_HALF, _ATAN_HALF_TAIL = 0.4636476090008061, 2.2698777452961687e-17
_PI_4, _PI_4_TAIL = 0.7853981633974483, 3.061616997868383e-17
_TWO_600, _TWO_M900, _TWO_M1000 = 2.0**600, 2.0**-900, 2.0**-1000


@scalar(inline=True)
def atan2(y, x):
    """``atan2(y, x)`` in [-pi, pi] to within about 0.51 ulp, nearly always correctly
    rounded (tested against mpmath), with C99's values at signed zeros and infinities.

    ``t = n/d``, the smaller of ``|x|, |y|`` over the larger, lies in [0, 1]. With ``c``
    the nearest of 0, 1/2 and 1, ``atan t = atan c + atan u``, ``u = (t - c)/(1 + t c)``,
    ``|u| <= 1/4``, where a polynomial approximates ``atan u`` with a tail ``u^3 R(u^2)``
    below 0.006 ``|u|``, so its own roundings hardly count. ``u`` is formed from ``n`` and
    ``d`` directly, ``(n - c d)/(d + c n)``, with each rounding carried as a second, small
    term: ``n - c d`` and ``c n`` are exact, ``d + c n`` is summed exactly (Dekker's
    Fast2Sum), ``u``'s residual is taken by fma, and
    ``atan(u + u_lo) = atan u + u_lo (1 - u^2)`` to first order. The octant is restored
    by exact sums with ``pi/2`` and ``pi`` as ``fl + _MOREBITS`` terms, and the head and
    tail are rounded once at the end. One division (Cephes' atan2 has three), and no
    branch or table lookup (either would keep a loop from vectorising); subnormal
    arguments are scaled up exactly first.
    """
    h, lo = _atan2_quadrant(abs(y), abs(x))
    if math.copysign(1.0, x) < 0.0:
        h, e = fast_two_sum(math.pi, -h)
        lo = e + (2.0 * _MOREBITS - lo)
    return math.copysign(h + lo, y)


@scalar(inline=True)
def atan2_nonneg(y, x):
    """:func:`atan2` of ``y >= 0`` and ``x >= 0`` (or ``x = -0.0`` with ``y > 0``), in
    [0, pi/2]: the same bits for those, without the steps for the other quadrants (the
    angle of a rotation, the middle Euler angle)."""
    h, lo = _atan2_quadrant(y, x)
    return h + lo


@scalar(inline=True)
def _atan2_quadrant(ay, ax):
    """``atan2(ay, ax)`` for ``ay, ax >= 0`` as an unevaluated sum ``h + lo`` (see :func:`atan2`)."""
    swap = ay > ax
    n = ax if swap else ay
    d = ay if swap else ax
    # The special arguments are dealt with beside the main path, not on it (a loop's
    # throughput here is bound by the main path's length): an infinite d gives the
    # octant's diagonal (both infinite) or 0 at the end, in place of what the steps below
    # make of it; d = 0 (so n = 0) becomes a tiny d, giving t = 0 (the signs then pick 0
    # or pi); a subnormal d, whose reciprocal would overflow, is scaled up with n by 2^600,
    # exactly.
    big = d == math.inf
    big_head = _PI_4 if n == math.inf else 0.0
    big_tail = _PI_4_TAIL if n == math.inf else 0.0
    scale = _TWO_600 if d < _TWO_M900 else 1.0
    n, d = n * scale, d * scale
    d = _TWO_M1000 if d < _TWO_M1000 else d  # below every nonzero d once scaled
    low, high = n <= 0.25 * d, n > 0.75 * d
    c = 0.0 if low else (1.0 if high else 0.5)
    head = 0.0 if low else (_PI_4 if high else _ATAN_HALF)
    tail = 0.0 if low else (_PI_4_TAIL if high else _ATAN_HALF_TAIL)
    # u = (t - c)/(1 + t c) with t = n/d, as (n - c d)/(d + c n): n - c d and c n are
    # exact (Sterbenz; c is 0, 1/2 or 1), d + c n is summed exactly, and one division
    num = n - c * d
    den, den_e = fast_two_sum(d, c * n)
    rden = 1.0 / den
    u = num * rden
    u_lo = (fma(-u, den, num) - u * den_e) * rden
    z = u * u
    # R(z) by Estrin's scheme: four independent pairs, then two levels (a shorter chain
    # than Horner's nine steps, so more rows are in flight)
    z2 = z * z
    r01, r23 = fma(_R[0], z, _R[1]), fma(_R[2], z, _R[3])
    r45, r67 = fma(_R[4], z, _R[5]), fma(_R[6], z, _R[7])
    rz = fma(fma(fma(r01, z2, r23), z2 * z2, fma(r45, z2, r67)), z, _R[8])
    h, lo = fast_two_sum(head, u)  # |u| < head, or head = 0
    lo = lo + ((u * z * rz + u_lo * (1.0 - z)) + tail)
    h = big_head if big else h
    lo = big_tail if big else lo
    if swap:
        h, e = fast_two_sum(_HALF_PI, -h)
        lo = e + (_MOREBITS - lo)
    return h, lo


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


@scalar(inline=True)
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
    picks and signs the pair. Polynomials and products run as fused multiply-adds (see
    :mod:`.exact`). Every step is a select, not a branch (a libm call under a branch
    would keep a loop from vectorising): larger arguments are clamped and flagged.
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
