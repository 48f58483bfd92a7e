"""Kernels of calculus on SO(3): Jacobians of the exponential map and integration.

The exponential and logarithm themselves are :func:`.rotvec.quat_from_rotvec` and
:func:`.rotvec.rotvec_from_quat`: a rotation vector is the Lie algebra element.

Jacobians follow Solà, Deray and Atchuthan, "A micro Lie theory for state estimation in
robotics", arXiv:1812.01537, 2018, App. B (eqs. 143-146), with ``phi = theta u``::

    J_l(phi)      = I + a [phi]x + b [phi]x^2,   a = (1 - cos t)/t^2,  b = (t - sin t)/t^3
    J_l(phi)^-1   = I - [phi]x / 2 + c [phi]x^2, c = 1/t^2 - (1 + cos t)/(2 t sin t)
    J_r(phi)      = J_l(-phi) = J_l(phi)^T,      J_r(phi)^-1 = J_l(-phi)^-1

Matrices are returned row-major as 9 floats.
"""

from __future__ import annotations

import math

from . import kernel, rows, scalar
from .quaternion import multiply, norm3, unit_fast
from .rotvec import quat_from_rotvec

# Below THETA_SERIES the coefficients b and c come from their Taylor series. Direct
# evaluation of b = (t - sin t)/t^3 loses about 6 eps / t^2 (relative) to the cancellation
# in t - sin t, and c about 12 eps / t^2; at t = 0.5 that is 24 and 48 eps relative in a
# term whose share of J is t^2 b ~ t^2/6, so at most 1 eps of J. Below 0.5 the series
# with the terms below are exact to under 1e-18 relative: the first omitted term of b is
# t^16/19! * 6 < 1e-18, and the ratio of successive terms of c is about (t / 2 pi)^2,
# so its ninth term is below 2e-18 of the first.
THETA_SERIES = 0.5

# b = sum_k (-1)^k t^(2k) / (2k + 3)!
_B = (
    1.0 / 6.0, -1.0 / 120.0, 1.0 / 5040.0, -1.0 / 362880.0, 1.0 / 39916800.0,
    -1.0 / 6227020800.0, 1.0 / 1307674368000.0, -1.0 / 355687428096000.0,
)  # fmt: skip
# c = sum_{n>=1} |B_2n| t^(2n - 2) / (2n)!  (B_2n Bernoulli numbers: 1/6, 1/30, 1/42,
# 1/30, 5/66, 691/2730, 7/6, 3617/510)
_C = (
    1.0 / 12.0, 1.0 / 720.0, 1.0 / 30240.0, 1.0 / 1209600.0, 1.0 / 47900160.0,
    691.0 / 1307674368000.0, 1.0 / 74724249600.0, 3617.0 / (510.0 * 20922789888000.0),
)  # fmt: skip
_B0, _B1, _B2, _B3, _B4, _B5, _B6, _B7 = _B
_C0, _C1, _C2, _C3, _C4, _C5, _C6, _C7 = _C


@scalar
def _series_b(t2):
    return _B0 + t2 * (_B1 + t2 * (_B2 + t2 * (_B3 + t2 * (_B4 + t2 * (_B5 + t2 * (_B6 + t2 * _B7))))))


@scalar
def _series_c(t2):
    return _C0 + t2 * (_C1 + t2 * (_C2 + t2 * (_C3 + t2 * (_C4 + t2 * (_C5 + t2 * (_C6 + t2 * _C7))))))


@scalar
def _compose(x, y, z, d, a, b):
    """``d I + a [phi]x + b [phi]x^2`` row-major, with ``[phi]x^2 = phi phi^T - t^2 I``."""
    t2 = x * x + y * y + z * z
    e = d - b * t2
    return (
        e + b * x * x, b * x * y - a * z, b * x * z + a * y,
        b * y * x + a * z, e + b * y * y, b * y * z - a * x,
        b * z * x - a * y, b * z * y + a * x, e + b * z * z,
    )  # fmt: skip


@scalar
def series(t2, a, weighted):
    """``sum_j (-1)^j k_j t2^j / (2j + a)!`` with ``k_j = 2j + 2`` if ``weighted`` else 1.

    The Taylor series of the numerators that cancel near ``t = 0`` (``t2 = t^2``), summed
    to twelve terms: for ``t2 < 4`` the first omitted one is below 1e-20 of the sum.
    """
    fact = 1.0
    for m in range(2, a + 1):
        fact *= m
    total = 0.0
    p = 1.0
    for j in range(12):
        total += (2.0 * j + 2.0 if weighted else 1.0) * p / fact
        p *= -t2
        fact *= (2 * j + a + 1) * (2 * j + a + 2)
    return total


@scalar
def jacobian_coefficients(t):
    """``(a, b)`` of ``J_l(phi) = I + a [phi]x + b [phi]x^2`` at ``t = |phi|``:
    ``a = (1 - cos t)/t^2``, ``b = (t - sin t)/t^3``."""
    h = 0.5 * t
    # a = (1 - cos t)/t^2 = (sin(t/2)/(t/2))^2 / 2 has no cancellation; 1/2 at t = 0
    s = math.sin(h) / h if h > 0.0 else 1.0  # h, not t: t/2 of the least subnormal is 0
    b = _series_b(t * t) if t < THETA_SERIES else (t - math.sin(t)) / (t * t * t)
    return 0.5 * s * s, b


@scalar
def jacobian_inv_coefficient(t):
    """``c`` of ``J_l(phi)^-1 = I - [phi]x / 2 + c [phi]x^2`` at ``t = |phi|``:
    ``c = 1/t^2 - (1 + cos t)/(2 t sin t)``."""
    if t < THETA_SERIES:
        return _series_c(t * t)
    h = 0.5 * t
    # (1 + cos t) / sin t = cot(t/2), written with the half angle so t = pi is exact
    return 1.0 / (t * t) - math.cos(h) / (2.0 * t * math.sin(h))


@scalar
def jacobian_rate_coefficients(t):
    """``(d1, d2)``, the rates of change of :func:`jacobian_coefficients` ``(a, b)`` with the
    angle: ``a'(t) / t = -d1`` and ``b'(t) / t = d2``, with
    ``d1 = (2 - 2 cos t - t sin t) / t^4`` and ``d2 = (3 sin t - 2 t - t cos t) / t^5``.

    Both cancel catastrophically as t -> 0, so below t = 2 their numerators are summed
    as their (factorial-decaying, alternating) Taylor series, :func:`series`. From t = 2
    on, the closed forms lose at most ~25 eps (d2, whose numerator is 0.32 against terms
    of size 8 there).
    """
    t2 = t * t
    if t < 2.0:
        return series(t2, 4, True), -series(t2, 5, True)
    s, co = math.sin(t), math.cos(t)
    return (2.0 - 2.0 * co - t * s) / (t2 * t2), (3.0 * s - 2.0 * t - t * co) / (t2 * t2 * t)


@scalar
def left_jacobian(x, y, z):
    """``J_l(phi)`` (Solà et al. 2018, eq. 145), 9 floats row-major."""
    a, b = jacobian_coefficients(norm3(x, y, z))
    return _compose(x, y, z, 1.0, a, b)


@scalar
def left_jacobian_inv(x, y, z):
    """``J_l(phi)^-1`` (Solà et al. 2018, eq. 146), 9 floats row-major.

    Singular at ``|phi| = 2 pi`` (and its multiples), where the exponential map is not
    locally invertible; finite for every ``|phi| < 2 pi``, pi included.
    """
    return _compose(x, y, z, 1.0, -0.5, jacobian_inv_coefficient(norm3(x, y, z)))


@scalar
def right_jacobian(x, y, z):
    """``J_r(phi) = J_l(-phi)`` (Solà et al. 2018, eq. 143)."""
    return left_jacobian(-x, -y, -z)


@scalar
def right_jacobian_inv(x, y, z):
    """``J_r(phi)^-1 = J_l(-phi)^-1`` (Solà et al. 2018, eq. 144)."""
    return left_jacobian_inv(-x, -y, -z)


@scalar
def integrate_step(w, x, y, z, ox, oy, oz, dt, world):
    """``q exp(omega dt)`` (body-frame omega) or ``exp(omega dt) q`` (world frame), renormalised.

    Exact for an angular velocity constant over the step: the solution of
    ``dq/dt = q (0, omega) / 2`` is ``q(t) exp(omega t)``.
    """
    ew, ex, ey, ez, status = quat_from_rotvec(ox * dt, oy * dt, oz * dt)
    if world:
        a, b, c, d = multiply(ew, ex, ey, ez, w, x, y, z)
    else:
        a, b, c, d = multiply(w, x, y, z, ew, ex, ey, ez)
    a, b, c, d, n2 = unit_fast(a, b, c, d)
    return a, b, c, d, status


left_jacobian_rows = rows(left_jacobian, (3,), (9,))


left_jacobian_inv_rows = rows(left_jacobian_inv, (3,), (9,))


right_jacobian_rows = rows(right_jacobian, (3,), (9,))


right_jacobian_inv_rows = rows(right_jacobian_inv, (3,), (9,))


@kernel
def integrate_series_rows(q0, omega, dt, world, out):
    """Integrate ``m`` independent series of ``n`` steps.

    ``q0`` is ``(m, 4)``; ``omega`` is ``(n * m, 3)`` (step-major: row ``k m + j`` is step
    ``k`` of series ``j``), ``dt`` is ``(n * m,)``; ``out`` is ``((n + 1) m, 4)`` and gets
    ``q0`` followed by the orientation after each step. Returns the index of the first
    non-finite ``omega dt`` row, or -1.
    """
    m = q0.shape[0]
    n = omega.shape[0] // m if m > 0 else 0
    for j in range(m):
        out[j, 0] = q0[j, 0]
        out[j, 1] = q0[j, 1]
        out[j, 2] = q0[j, 2]
        out[j, 3] = q0[j, 3]
    for k in range(n):
        for j in range(m):
            r = k * m + j
            a, b, c, d, status = integrate_step(
                out[r, 0], out[r, 1], out[r, 2], out[r, 3], omega[r, 0], omega[r, 1], omega[r, 2], dt[r], world
            )
            if status != 0:
                return r
            out[r + m, 0] = a
            out[r + m, 1] = b
            out[r + m, 2] = c
            out[r + m, 3] = d
    return -1
