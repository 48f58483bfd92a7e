"""Rotation matrix kernels: active rotations of column vectors, row-major ``(n, 9)`` rows."""

from __future__ import annotations

import math

import numpy as np

from . import kernel, rows, scalar
from .status import NONFINITE, OK, REFLECTION, SINGULAR


# Below this orthonormality residual a matrix is a rotation up to rounding, and the
# Shepperd-Markley formula applies directly; above it, the matrix is first projected.
# A correctly rounded rotation matrix has a residual of at most about 3 eps.
EXACT_RESIDUAL = 16.0 * 2.220446049250313e-16

_POLAR_MAX_ITERATIONS = 64
_POLAR_STEP_TOL = 4.0 * 2.220446049250313e-16


@scalar
def matrix_from_quat(w, x, y, z):
    """Matrix of a quaternion, ``R = I + s (w[v]x + [v]x^2)`` with ``s = 2 / |q|^2``.

    Dividing by the computed ``|q|^2`` rather than assuming 1 makes the rounding of a
    stored unit quaternion cancel: ``(sqrt(1/2), 0, 0, sqrt(1/2))`` (90 deg about z) has
    ``|q|^2 = 1 + 2^-52`` in floats, and gives exact zeros and ones only this way.
    """
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    s = 2.0 / (w * w + xx + yy + zz)
    return (
        1.0 - s * (yy + zz), s * (xy - wz), s * (xz + wy),
        s * (xy + wz), 1.0 - s * (xx + zz), s * (yz - wx),
        s * (xz - wy), s * (yz + wx), 1.0 - s * (xx + yy),
    )  # fmt: skip


@scalar(inline=True)
def shepperd(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    """Unit quaternion of the rotation nearest to a nearly orthonormal matrix.

    Markley, "Unit Quaternion from Rotation Matrix", J. Guid. Control Dyn. 31(2), 2008,
    after Shepperd (1978): of the four candidate columns of the symmetric matrix
    ``S = 4 q q^T``, take the one with the largest diagonal element, so the square root
    and the normalisation never see a small, cancelling number (no accuracy loss near pi).

    The entries of ``S`` are linear in the matrix, ``S = 3 K + I`` with ``K`` the matrix
    of Bar-Itzhack ("New method for extracting the quaternion from a rotation matrix",
    J. Guid. Control Dyn. 23(6), 2000, eq. 6), so for any matrix the eigenvector of the
    largest eigenvalue of ``S`` is the quaternion of the nearest rotation (Frobenius).
    A column of ``S`` is that eigenvector only up to the matrix's departure ``E`` from
    orthonormality, an error of order ``|E|`` (6 eps for ``|E|`` ~ 8 eps, still under
    :data:`EXACT_RESIDUAL`). One power step ``S c`` multiplies it by ``|E| / 4``, the
    ratio of the other eigenvalues to the largest, which leaves only rounding.
    """
    t = m00 + m11 + m22
    s00, s11 = 1.0 + t, 1.0 + m00 - m11 - m22
    s22, s33 = 1.0 + m11 - m00 - m22, 1.0 + m22 - m00 - m11
    s01, s02, s03 = m21 - m12, m02 - m20, m10 - m01
    s12, s13, s23 = m01 + m10, m02 + m20, m12 + m21
    if t >= m00 and t >= m11 and t >= m22:
        w, x, y, z = s00, s01, s02, s03
    elif m00 >= m11 and m00 >= m22:
        w, x, y, z = s01, s11, s12, s13
    elif m11 >= m22:
        w, x, y, z = s02, s12, s22, s23
    else:
        w, x, y, z = s03, s13, s23, s33
    w, x, y, z = (
        s00 * w + s01 * x + s02 * y + s03 * z,
        s01 * w + s11 * x + s12 * y + s13 * z,
        s02 * w + s12 * x + s22 * y + s23 * z,
        s03 * w + s13 * x + s23 * y + s33 * z,
    )
    r = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0.0:
        r = -r
    return w * r, x * r, y * r, z * r


@scalar(inline=True)
def determinant(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    return m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20) + m02 * (m10 * m21 - m11 * m20)


@scalar(inline=True)
def residual(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    """Orthonormality residual ``|M^T M - I|_F``."""
    a = m00 * m00 + m10 * m10 + m20 * m20 - 1.0
    b = m01 * m01 + m11 * m11 + m21 * m21 - 1.0
    c = m02 * m02 + m12 * m12 + m22 * m22 - 1.0
    d = m00 * m01 + m10 * m11 + m20 * m21
    e = m00 * m02 + m10 * m12 + m20 * m22
    f = m01 * m02 + m11 * m12 + m21 * m22
    return math.sqrt(a * a + b * b + c * c + 2.0 * (d * d + e * e + f * f))


@scalar
def polar(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    """Orthogonal polar factor of a matrix with positive determinant: the rotation nearest
    to it in the Frobenius norm.

    Newton's iteration ``X <- (g X + X^-T / g) / 2`` with determinant scaling
    ``g = |det X|^(-1/3)`` (Higham, "Computing the polar decomposition", SIAM J. Sci.
    Stat. Comput. 7(4), 1986, sec. 3; Byers & Xu, SIAM J. Matrix Anal. Appl. 30(2),
    2008). ``X^-T`` has the columns ``(c1 x c2, c2 x c0, c0 x c1) / det X``. Scaling is
    dropped once the steps are small, where it would only slow the quadratic phase.
    The iteration count is bounded, so no input can hang it.
    """
    scaled = True
    for _ in range(_POLAR_MAX_ITERATIONS):
        # columns c0 = (m00, m10, m20), c1 = (m01, m11, m21), c2 = (m02, m12, m22)
        a00 = m11 * m22 - m21 * m12
        a10 = m21 * m02 - m01 * m22
        a20 = m01 * m12 - m11 * m02
        a01 = m12 * m20 - m22 * m10
        a11 = m22 * m00 - m02 * m20
        a21 = m02 * m10 - m12 * m00
        a02 = m10 * m21 - m20 * m11
        a12 = m20 * m01 - m00 * m21
        a22 = m00 * m11 - m10 * m01
        det = m00 * a00 + m10 * a10 + m20 * a20
        g = abs(det) ** (-1.0 / 3.0) if scaled else 1.0
        p = 0.5 * g
        q = 0.5 / (g * det)
        n00, n01, n02 = p * m00 + q * a00, p * m01 + q * a01, p * m02 + q * a02
        n10, n11, n12 = p * m10 + q * a10, p * m11 + q * a11, p * m12 + q * a12
        n20, n21, n22 = p * m20 + q * a20, p * m21 + q * a21, p * m22 + q * a22
        step = math.sqrt(
            (n00 - m00) ** 2 + (n01 - m01) ** 2 + (n02 - m02) ** 2
            + (n10 - m10) ** 2 + (n11 - m11) ** 2 + (n12 - m12) ** 2
            + (n20 - m20) ** 2 + (n21 - m21) ** 2 + (n22 - m22) ** 2
        )  # fmt: skip
        m00, m01, m02, m10, m11, m12, m20, m21, m22 = n00, n01, n02, n10, n11, n12, n20, n21, n22
        if step < 1e-2:
            scaled = False
        if step <= _POLAR_STEP_TOL:
            break
    return m00, m01, m02, m10, m11, m12, m20, m21, m22


@scalar
def quat_from_matrix(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    """Quaternion of the rotation nearest to a matrix; also its residual and a status.

    Status: OK, NONFINITE, REFLECTION (det < 0) or SINGULAR (det = 0).
    """
    if not (
        math.isfinite(m00) and math.isfinite(m01) and math.isfinite(m02)
        and math.isfinite(m10) and math.isfinite(m11) and math.isfinite(m12)
        and math.isfinite(m20) and math.isfinite(m21) and math.isfinite(m22)
    ):  # fmt: skip
        return 0.0, 0.0, 0.0, 0.0, math.inf, NONFINITE
    res = residual(m00, m01, m02, m10, m11, m12, m20, m21, m22)
    if not res <= EXACT_RESIDUAL:
        if res != res:  # the squares of huge entries overflow: report inf, not nan
            res = math.inf
        # the nearest rotation does not depend on the scale: divide by the largest entry so
        # the determinant and the polar iteration neither overflow nor underflow
        k = max(max(max(abs(m00), abs(m01)), max(abs(m02), abs(m10))),
                max(max(abs(m11), abs(m12)), max(max(abs(m20), abs(m21)), abs(m22))))  # fmt: skip
        if k > 0.0:
            m00, m01, m02, m10, m11, m12, m20, m21, m22 = (
                m00 / k, m01 / k, m02 / k, m10 / k, m11 / k, m12 / k, m20 / k, m21 / k, m22 / k
            )
    d = determinant(m00, m01, m02, m10, m11, m12, m20, m21, m22)
    if d < 0.0:
        return 0.0, 0.0, 0.0, 0.0, res, REFLECTION
    if not d > 0.0:
        return 0.0, 0.0, 0.0, 0.0, res, SINGULAR
    if res > EXACT_RESIDUAL:
        m00, m01, m02, m10, m11, m12, m20, m21, m22 = polar(m00, m01, m02, m10, m11, m12, m20, m21, m22)
    w, x, y, z = shepperd(m00, m01, m02, m10, m11, m12, m20, m21, m22)
    return w, x, y, z, res, OK


matrix_from_quat_rows = rows(matrix_from_quat, (4,), (9,))


@kernel
def quat_from_matrix_rows(m, q, res):
    """:func:`quat_from_matrix` of each row into ``q`` and ``res`` (C-contiguous); the
    first row whose status is not OK, or -1.

    The first pass takes every row as a rotation up to rounding, the common case: its
    residual at most :data:`EXACT_RESIDUAL` and its determinant positive, which
    :func:`quat_from_matrix` would also send straight to :func:`shepperd` (and which
    needs finite entries: a NaN or infinity fails the residual's test). Its body is then
    free of branches, so it vectorises (four times the rate of the row-by-row loop).
    The flat views give the loads and stores constant strides, which vectorising needs.
    The second pass redoes the other rows with :func:`quat_from_matrix`, status included.
    """
    if m.shape[1] != 9 or q.shape[1] != 4:
        raise ValueError("expected rows of widths (9,) in and (4, 0) out")
    n = m.shape[0]
    flat, out = m.ravel(), q.reshape(-1)
    flags = np.empty(n, np.bool_)
    other = 0
    for r in range(n):
        m00, m01, m02 = flat[9 * r], flat[9 * r + 1], flat[9 * r + 2]
        m10, m11, m12 = flat[9 * r + 3], flat[9 * r + 4], flat[9 * r + 5]
        m20, m21, m22 = flat[9 * r + 6], flat[9 * r + 7], flat[9 * r + 8]
        e = residual(m00, m01, m02, m10, m11, m12, m20, m21, m22)
        d = determinant(m00, m01, m02, m10, m11, m12, m20, m21, m22)
        w, x, y, z = shepperd(m00, m01, m02, m10, m11, m12, m20, m21, m22)
        out[4 * r] = w
        out[4 * r + 1] = x
        out[4 * r + 2] = y
        out[4 * r + 3] = z
        res[r] = e
        flag = not ((e <= EXACT_RESIDUAL) & (d > 0.0))
        flags[r] = flag
        other += flag
    if other:
        for r in range(n):
            if flags[r]:
                w, x, y, z, e, st = quat_from_matrix(m[r, 0], m[r, 1], m[r, 2], m[r, 3], m[r, 4], m[r, 5], m[r, 6], m[r, 7], m[r, 8])
                if st != OK:
                    return r
                q[r, 0] = w
                q[r, 1] = x
                q[r, 2] = y
                q[r, 3] = z
                res[r] = e
    return -1


residual_rows = rows(residual, (9,), (0,))
