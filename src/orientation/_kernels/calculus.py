"""Kernels of calculus on SO(3) and SE(3): Jacobians of the exponential maps, the adjoint
of a pose, and integration.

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
from .matrix import matrix_from_quat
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
def then(w, x, y, z, a, b, c, d, world):
    """The rotation ``(w, x, y, z)`` followed by ``(a, b, c, d)``, renormalised: ``p q``
    for body-frame steps, ``q p`` for world-frame ones."""
    if world:
        e, f, g, h = multiply(a, b, c, d, w, x, y, z)
    else:
        e, f, g, h = multiply(w, x, y, z, a, b, c, d)
    e, f, g, h, n2 = unit_fast(e, f, g, h)
    return e, f, g, h


# -- SE(3) ---------------------------------------------------------------------------------
#
# Twists are ``xi = (phi, rho)``, rotation vector first (scipy's order, as the pose
# kernels'); the se(3) hat is ``[[ [phi]x, rho ], [0, 0]]`` and ``ad_xi = [[K, 0], [P, K]]``
# with ``K = [phi]x``, ``P = [rho]x``. In this order the Jacobians are block lower
# triangular (Barfoot & Furgale, "Associating uncertainty with three-dimensional poses for
# use in estimation problems", IEEE T-RO 30(3), 2014, eqs. 100-102, there with ``rho``
# first and the blocks transposed accordingly; Solà et al. 2018, eqs. 179-180):
#
#     J_l(xi) = [[J_l(phi), 0], [Q(phi, rho), J_l(phi)]],  J_r(xi) = J_l(-xi),
#     J_l(xi)^-1 = [[J^-1, 0], [-J^-1 Q J^-1, J^-1]],  J^-1 = J_l(phi)^-1,
#     Q = sum_{n,m >= 0} K^n P K^m / (n + m + 2)!
#       = P/2 + a (KP + PK + KPK) + b2 (K^2 P + P K^2 - 3 KPK) + c3 (KPK^2 + K^2 PK),
#
# with a = (t - sin t)/t^3 (the b of jacobian_coefficients), b2 = (t^2/2 + cos t - 1)/t^4
# and c3 = (2 t - 3 sin t + t cos t)/(2 t^5) = -d2/2 (jacobian_rate_coefficients). b2 and
# c3 cancel as t -> 0 and are summed as series below t = 2, as d1 and d2 are: Q is then
# P/2 + (KP + PK)/6 + ... to the last bit at t = 0, and every coefficient is a smooth
# function of t^2, with no 1/sin t anywhere, so half turns are ordinary points.


@scalar
def _mm(a, b):
    """The product of two row-major 3x3 matrices (9-tuples)."""
    return (
        a[0] * b[0] + a[1] * b[3] + a[2] * b[6], a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
        a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
        a[3] * b[0] + a[4] * b[3] + a[5] * b[6], a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
        a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
        a[6] * b[0] + a[7] * b[3] + a[8] * b[6], a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
        a[6] * b[2] + a[7] * b[5] + a[8] * b[8],
    )  # fmt: skip


@scalar
def _skew(x, y, z):
    """``[v]x`` row-major."""
    return 0.0, -z, y, z, 0.0, -x, -y, x, 0.0


@scalar
def _block6(a, b, c):
    """``[[A, 0], [C, B]]`` row-major as 36 floats, from 9-tuples."""
    return (
        a[0], a[1], a[2], 0.0, 0.0, 0.0,
        a[3], a[4], a[5], 0.0, 0.0, 0.0,
        a[6], a[7], a[8], 0.0, 0.0, 0.0,
        c[0], c[1], c[2], b[0], b[1], b[2],
        c[3], c[4], c[5], b[3], b[4], b[5],
        c[6], c[7], c[8], b[6], b[7], b[8],
    )  # fmt: skip


@scalar
def se3_q(px, py, pz, rx, ry, rz):
    """``Q(phi, rho)``, the lower left block of the SE(3) left Jacobian, row-major."""
    t = norm3(px, py, pz)
    _, a = jacobian_coefficients(t)
    _, d2 = jacobian_rate_coefficients(t)
    t2 = t * t
    if t < 2.0:
        b2 = series(t2, 4, False)
    else:
        h = math.sin(0.5 * t)
        b2 = (0.5 * t2 - 2.0 * h * h) / (t2 * t2)  # 1 - cos t = 2 sin^2(t/2)
    c3 = -0.5 * d2
    k, p = _skew(px, py, pz), _skew(rx, ry, rz)
    kp, pk = _mm(k, p), _mm(p, k)
    kpk = _mm(k, pk)
    kkp, pkk = _mm(k, kp), _mm(pk, k)
    kpkk, kkpk = _mm(kpk, k), _mm(k, kpk)
    return (
        0.5 * p[0] + a * (kp[0] + pk[0] + kpk[0]) + b2 * (kkp[0] + pkk[0] - 3.0 * kpk[0]) + c3 * (kpkk[0] + kkpk[0]),
        0.5 * p[1] + a * (kp[1] + pk[1] + kpk[1]) + b2 * (kkp[1] + pkk[1] - 3.0 * kpk[1]) + c3 * (kpkk[1] + kkpk[1]),
        0.5 * p[2] + a * (kp[2] + pk[2] + kpk[2]) + b2 * (kkp[2] + pkk[2] - 3.0 * kpk[2]) + c3 * (kpkk[2] + kkpk[2]),
        0.5 * p[3] + a * (kp[3] + pk[3] + kpk[3]) + b2 * (kkp[3] + pkk[3] - 3.0 * kpk[3]) + c3 * (kpkk[3] + kkpk[3]),
        0.5 * p[4] + a * (kp[4] + pk[4] + kpk[4]) + b2 * (kkp[4] + pkk[4] - 3.0 * kpk[4]) + c3 * (kpkk[4] + kkpk[4]),
        0.5 * p[5] + a * (kp[5] + pk[5] + kpk[5]) + b2 * (kkp[5] + pkk[5] - 3.0 * kpk[5]) + c3 * (kpkk[5] + kkpk[5]),
        0.5 * p[6] + a * (kp[6] + pk[6] + kpk[6]) + b2 * (kkp[6] + pkk[6] - 3.0 * kpk[6]) + c3 * (kpkk[6] + kkpk[6]),
        0.5 * p[7] + a * (kp[7] + pk[7] + kpk[7]) + b2 * (kkp[7] + pkk[7] - 3.0 * kpk[7]) + c3 * (kpkk[7] + kkpk[7]),
        0.5 * p[8] + a * (kp[8] + pk[8] + kpk[8]) + b2 * (kkp[8] + pkk[8] - 3.0 * kpk[8]) + c3 * (kpkk[8] + kkpk[8]),
    )  # fmt: skip


@scalar
def se3_left_jacobian(px, py, pz, rx, ry, rz):
    """``J_l(xi)`` of the twist ``(phi, rho)``, 36 floats row-major."""
    j = left_jacobian(px, py, pz)
    return _block6(j, j, se3_q(px, py, pz, rx, ry, rz))


@scalar
def se3_left_jacobian_inv(px, py, pz, rx, ry, rz):
    """``J_l(xi)^-1 = [[J^-1, 0], [-J^-1 Q J^-1, J^-1]]``, 36 floats row-major; singular
    where ``J_l(phi)`` is, at ``|phi| = 2 pi``."""
    ji = left_jacobian_inv(px, py, pz)
    c = _mm(ji, _mm(se3_q(px, py, pz, rx, ry, rz), ji))
    return _block6(ji, ji, (-c[0], -c[1], -c[2], -c[3], -c[4], -c[5], -c[6], -c[7], -c[8]))


@scalar
def se3_right_jacobian(px, py, pz, rx, ry, rz):
    """``J_r(xi) = J_l(-xi)``."""
    return se3_left_jacobian(-px, -py, -pz, -rx, -ry, -rz)


@scalar
def se3_right_jacobian_inv(px, py, pz, rx, ry, rz):
    """``J_r(xi)^-1 = J_l(-xi)^-1``."""
    return se3_left_jacobian_inv(-px, -py, -pz, -rx, -ry, -rz)


@scalar
def se3_adjoint(w, x, y, z, tx, ty, tz):
    """``Ad_T = [[R, 0], [[t]x R, R]]`` of the pose ``(q, t)``, 36 floats row-major, so that
    ``T Exp(xi) T^-1 = Exp(Ad_T xi)`` (Solà et al. 2018, eq. 175, in this order)."""
    r = matrix_from_quat(w, x, y, z)
    return _block6(r, r, _mm(_skew(tx, ty, tz), r))


left_jacobian_rows = rows(left_jacobian, (3,), (9,))


left_jacobian_inv_rows = rows(left_jacobian_inv, (3,), (9,))


right_jacobian_rows = rows(right_jacobian, (3,), (9,))


right_jacobian_inv_rows = rows(right_jacobian_inv, (3,), (9,))


se3_left_jacobian_rows = rows(se3_left_jacobian, (6,), (36,))


se3_left_jacobian_inv_rows = rows(se3_left_jacobian_inv, (6,), (36,))


se3_right_jacobian_rows = rows(se3_right_jacobian, (6,), (36,))


se3_right_jacobian_inv_rows = rows(se3_right_jacobian_inv, (6,), (36,))


se3_adjoint_rows = rows(se3_adjoint, (4, 3), (36,))


@kernel
def integrate_series_rows(q0, omega, dt, world, out):
    """Integrate ``m`` independent series of ``n`` steps.

    ``q0`` is ``(m, 4)``; ``omega`` is ``(n * m, 3)`` (step-major: row ``k m + j`` is step
    ``k`` of series ``j``), ``dt`` is ``(n * m,)``; ``out`` is ``((n + 1) m, 4)`` and gets
    ``q0`` followed by the orientation after each step. Returns the index of the first
    non-finite ``omega dt`` row, or -1.

    The steps' exponentials are taken first, then their running products by the scan of
    Brent and Kung (1982, "A regular layout for parallel adders"): products of pairs,
    of pairs of pairs, and so on, then the prefixes these leave, each product
    renormalised. Every running product is then at most ``2 ceil(log2 n) + 1`` products deep, so
    its rounding grows with ``log n``, not ``n`` as when the steps are taken one after
    the other: 10^4 random steps came within 2.5-2.75 eps (largest component) of the
    exact running product, against 20-23 eps step after step, in about twice the
    products and no more time (the exponentials dominate).
    """
    m = q0.shape[0]
    n = omega.shape[0] // m if m > 0 else 0
    for j in range(m):
        out[j, 0] = q0[j, 0]
        out[j, 1] = q0[j, 1]
        out[j, 2] = q0[j, 2]
        out[j, 3] = q0[j, 3]
    for r in range(n * m):
        a, b, c, d, status = quat_from_rotvec(omega[r, 0] * dt[r], omega[r, 1] * dt[r], omega[r, 2] * dt[r])
        if status != 0:
            return r
        out[r + m, 0] = a
        out[r + m, 1] = b
        out[r + m, 2] = c
        out[r + m, 3] = d
    # step k of series j is row (k + 1) m + j; after the first sweep step k holds the
    # product of the 2s steps ending at it where k + 1 is a multiple of 2s
    s = 1
    while s < n:
        for k in range(2 * s - 1, n, 2 * s):
            _fold(out, (k - s + 1) * m, (k + 1) * m, m, world)
        s *= 2
    s //= 2
    while s >= 1:
        for k in range(3 * s - 1, n, 2 * s):
            _fold(out, (k - s + 1) * m, (k + 1) * m, m, world)
        s //= 2
    for k in range(n):
        _fold(out, 0, (k + 1) * m, m, world)
    return -1


@scalar
def _fold(out, earlier, later, m, world):
    """Rows ``later .. later + m`` of ``out`` become the rows ``earlier ..`` followed by them."""
    for j in range(m):
        i, r = earlier + j, later + j
        a, b, c, d = then(out[i, 0], out[i, 1], out[i, 2], out[i, 3], out[r, 0], out[r, 1], out[r, 2], out[r, 3], world)
        out[r, 0] = a
        out[r, 1] = b
        out[r, 2] = c
        out[r, 3] = d
