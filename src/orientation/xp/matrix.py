"""Rotation matrices ``(..., 3, 3)`` on arrays of any array-API library: the formulas of
:mod:`orientation._kernels.matrix` (the matrix of a quaternion; Shepperd-Markley's
largest-diagonal quaternion with one power step), branch-free.

Same names, arguments and results as :mod:`orientation.functional.matrix`.
"""

from __future__ import annotations

import math
from typing import Any

from .._backend import (
    check, check_rows, eps, is_lazy, namespace, poison, quiet, require, row_text, sum_last, traced_if, where_text,
)  # fmt: skip
from ._ops import floor, parts, recip, stack
from ..functional.sixd import special_procrustes
from .quaternion import norm2

__all__ = ["matrix_from_quat", "quat_from_matrix", "matrix_residual", "polar"]

EXACT_RESIDUAL = 16.0
"""In eps of the dtype: below this orthonormality residual a matrix is a rotation up to
rounding (:data:`orientation._kernels.matrix.EXACT_RESIDUAL`); above it, it is first
projected on SO(3) by :func:`polar`."""


def matrix_from_quat(q: Any) -> Any:
    """``R = I + s (w [v]x + [v]x^2)``, ``s = 2 / |q|^2`` (the rounding of a stored unit
    quaternion cancels); the nine entries stacked once and viewed as ``(3, 3)``."""
    xp = namespace(q)
    w, x, y, z = parts(q, 4)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    s = recip(xp, w * w + xx + yy + zz) * 2.0
    n = -s  # 1 + (-s) a is 1 - s a to the bit, without torch's Python-level reflected subtraction
    m = stack(xp, [
        n * (yy + zz) + 1.0, s * (xy - wz), s * (xz + wy),
        s * (xy + wz), n * (xx + zz) + 1.0, s * (yz - wx),
        s * (xz - wy), s * (yz + wx), n * (xx + yy) + 1.0,
    ])  # fmt: skip
    return xp.reshape(m, tuple(m.shape[:-1]) + (3, 3))


def _entries(m: Any, views: bool = False) -> list[Any]:
    """The nine entries of matrices ``(..., 3, 3)``, row by row: on torch copied to
    contiguous arrays (faster to compute with) unless ``views``."""
    require(m, (3, 3), "matrices")
    if not views and type(m).__module__.startswith("torch"):
        return parts(m.reshape(tuple(m.shape[:-2]) + (9,)), 9, contiguous=True)
    return [m[..., i, j] for i in range(3) for j in range(3)]


def _residual(xp: Any, e: list[Any]) -> Any:
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = e
    a = m00 * m00 + m10 * m10 + m20 * m20 - 1.0
    b = m01 * m01 + m11 * m11 + m21 * m21 - 1.0
    c = m02 * m02 + m12 * m12 + m22 * m22 - 1.0
    d = m00 * m01 + m10 * m11 + m20 * m21
    f = m00 * m02 + m10 * m12 + m20 * m22
    g = m01 * m02 + m11 * m12 + m21 * m22
    r2 = a * a + b * b + c * c + 2.0 * (d * d + f * f + g * g)
    zero = r2 <= 0.0
    return xp.where(zero, xp.zeros_like(r2), xp.sqrt(xp.where(zero, xp.ones_like(r2), r2)))


def matrix_residual(m: Any) -> Any:
    """Orthonormality residual ``|M^T M - I|_F`` ``(...)``."""
    return _residual(namespace(m), _entries(m))


def _determinant(e: list[Any]) -> Any:
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = e
    return m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20) + m02 * (m10 * m21 - m11 * m20)


def _scaled(xp: Any, e: list[Any]) -> list[Any]:
    """The entries ``e`` of matrices divided by their largest entry (a zero matrix as it
    is), as the numpy kernel scales a matrix to project: then neither the determinant
    nor the polar iteration over- or underflows."""
    k = xp.abs(e[0])
    for a in e[1:]:
        k = xp.maximum(k, xp.abs(a))
    k = xp.where(k > 0.0, k, xp.ones_like(k))
    return [a / k for a in e]


def _scaled_determinant(xp: Any, e: list[Any]) -> Any:
    """The determinant of the scaled entries: of the sign of the determinant where that
    of the entries as they are over- or underflows (``1e200 R``: ``inf - inf``;
    ``1e-120 R``: 0)."""
    return _determinant(_scaled(xp, e))


def shepperd(xp: Any, e: list[Any]) -> Any:
    """Unit quaternions ``(..., 4)`` (``w >= 0``) of nearly orthonormal matrices given as
    their 9 entries: the column of ``S = 4 q q^T`` with the largest diagonal element
    (Markley 2008), taken *before* anything is divided or rooted (so an unused candidate
    cannot put a NaN into a gradient), then one power step ``S c`` and the normalisation,
    as :func:`orientation._kernels.matrix.shepperd`, component by component (elementwise
    operations, which a compiler fuses into one loop; a batched ``4 x 4`` product and a
    gather of the column by its index took JAX's compiled program 10x as long)."""
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = e
    t = m00 + m11 + m22
    s00, s11 = 1.0 + t, 1.0 + m00 - m11 - m22
    s22, s33 = 1.0 + m11 - m00 - m22, 1.0 + m22 - m00 - m11
    s01, s02, s03 = m21 - m12, m02 - m20, m10 - m01
    s12, s13, s23 = m01 + m10, m02 + m20, m12 + m21
    # the kernel's comparisons: the first largest diagonal element (ties to the lower index)
    c0 = (t >= m00) & (t >= m11) & (t >= m22)
    c1 = (m00 >= m11) & (m00 >= m22)
    c2 = m11 >= m22

    def pick(a: Any, b: Any, c: Any, d: Any) -> Any:
        return xp.where(c0, a, xp.where(c1, b, xp.where(c2, c, d)))

    w, x, y, z = pick(s00, s01, s02, s03), pick(s01, s11, s12, s13), pick(s02, s12, s22, s23), pick(s03, s13, s23, s33)
    c = stack(xp, [
        s00 * w + s01 * x + s02 * y + s03 * z,
        s01 * w + s11 * x + s12 * y + s13 * z,
        s02 * w + s12 * x + s22 * y + s23 * z,
        s03 * w + s13 * x + s23 * y + s33 * z,
    ])  # fmt: skip
    n2 = sum_last(xp, c * c, keepdims=True)
    # n2 >= 1 for every matrix that is not rejected; the floor keeps the others finite
    r = recip(xp, xp.sqrt(floor(xp, n2, 1e-30)))
    return c * xp.where(c[..., :1] < 0.0, -r, r)


def quat_from_matrix(m: Any) -> tuple[Any, Any]:
    """Unit quaternions ``(..., 4)`` of the rotations nearest (Frobenius) to matrices
    ``(..., 3, 3)``, and the residuals ``|M^T M - I|_F`` ``(...)``.

    A matrix whose residual exceeds 16 eps is first projected: by :func:`polar` (the
    numpy path's iteration) for eager input, by the SVD of
    :func:`orientation.functional.special_procrustes` for traced input (a small graph;
    the same rotation to about 30 eps). Eager input with none such skips that projection (one
    boolean read from the device, not a copy of the data); traced input computes it and
    selects it with ``where`` (under ``jax.jit`` and ``torch.compile`` only for a batch
    that has such a matrix: ``lax.cond``, ``torch.cond``; under ``vmap`` always). ValueError (eager) or NaN (traced) for non-finite,
    singular or reflecting matrices.
    """
    xp = namespace(m)
    with quiet(xp):  # array_api_strict's numpy warns of the overflow of huge entries
        return _quat_from_matrix(xp, m)


def _quat_from_matrix(xp: Any, m: Any) -> tuple[Any, Any]:
    e = _entries(m)
    res = _residual(xp, e)
    d = _determinant(e)

    def message(index: Any) -> str:
        row = m[index + (...,)] if index else m
        dv = float(_scaled_determinant(xp, _entries(row)))
        what = (
            "is not finite (contains NaN or infinity)" if not math.isfinite(dv) or not bool(xp.all(xp.isfinite(row)))
            else "is a reflection (determinant < 0), not a rotation" if dv < 0.0
            else "is singular (determinant 0), not a rotation"
        )  # fmt: skip
        return f"matrix{where_text(index)} {what}: got {row_text(m, index, 2)}"

    tol = EXACT_RESIDUAL * eps(m)
    s9 = xp.sum(xp.reshape(m, tuple(m.shape[:-2]) + (9,)), axis=-1)  # finite for finite matrices
    if not is_lazy(m):
        # eager: one reduction tells that every matrix is finite with det > 0 (the sum of
        # the entries, made NaN where det <= 0), and one number whether any needs the
        # projection. A finite matrix with huge entries can have a NaN residual (inf - inf
        # in a column's dot product): it is infinite, so that matrix is projected. Only
        # when that sum is not finite is the sign of the determinant taken again from the
        # scaled entries, as the numpy kernel takes it (1e200 R: inf - inf; 1e-120 R: 0)
        ok = xp.where(d > 0.0, s9, xp.full_like(s9, math.nan))
        if not bool(xp.abs(xp.sum(ok)) < math.inf):
            ok = xp.where((d > 0.0) | (_scaled_determinant(xp, e) > 0.0), s9, xp.full_like(s9, math.nan))
        check_rows(xp, False, m, ok, message)
        res = xp.where(xp.isnan(res), xp.full_like(res, math.inf), res)
        if math.prod(res.shape) and bool(xp.max(res) > tol):
            e = _projected(xp, e, res > tol, polar)
        return shepperd(xp, e), res
    finite = xp.isfinite(s9)
    res = xp.where(finite & ~xp.isnan(res), res, xp.full_like(res, math.inf))
    over = finite & (res > tol)
    q = shepperd(xp, e)
    # traced: one SVD (special_procrustes, its derivative written out) keeps the graph
    # small; 12 unrolled Newton steps take XLA minutes to differentiate. Under jax.jit
    # and torch.compile it runs only for a batch that has a matrix to project, and
    # replaces the quaternions (the branch reads the entries again from m): so the
    # quaternions of the matrices as they are come out of the same loop as the residual
    # and the checks (under jax.jit 2x faster than a branch on the nine entries, which
    # wrote them out before Shepperd's formula read them). Only there is the sign of the
    # determinant also taken from the scaled entries, for the matrices to project (those
    # whose determinant over- or underflows are among them). The NaN of invalid input
    # goes on the output, where a loss that leaves those rows out gives them gradient 0
    # (in the normalisation factor it made the gradient NaN, and so any parameter's);
    # the check reads it there
    def projected(qs: list[Any]) -> list[Any]:
        # views: the copy's derivative is a strided array, and torch.cond's derivative
        # needs the two branches' derivatives in m of the same strides
        em = _entries(m, views=True)
        bad = over & ~((d > 0.0) | (_scaled_determinant(xp, em) > 0.0))
        return [poison(xp, bad, shepperd(xp, _projected(xp, em, over & ~bad, _svd_entries)))]

    q = traced_if(m, xp.any(over), projected, lambda qs: qs, [q])[0]
    q = poison(xp, ~finite | (~(d > 0.0) & ~over), q)
    check(m, xp.isnan(q[..., 0]), message)
    return q, res


def _projected(xp: Any, e: list[Any], safe: Any, project: Any) -> list[Any]:
    """The entries ``e`` with those of the matrices marked ``safe`` replaced by their
    projection ``project(xp, entries)``. Double where: the others enter the projection as
    I, whose iteration is smooth, so no NaN reaches a gradient."""
    one, zero = xp.ones_like(e[0]), xp.zeros_like(e[0])
    eye = [one, zero, zero, zero, one, zero, zero, zero, one]
    projected = project(xp, [xp.where(safe, a, b) for a, b in zip(e, eye)])
    return [xp.where(safe, a, b) for a, b in zip(projected, e)]


def _svd_entries(xp: Any, e: list[Any]) -> list[Any]:
    """The entries of :func:`orientation.functional.special_procrustes` of entries ``e``."""
    return _entries(special_procrustes(xp.stack([stack(xp, e[i : i + 3]) for i in (0, 3, 6)], axis=-2)))


POLAR_ITERATIONS = 12
"""Newton steps of :func:`polar`: with the determinant scaling, matrices of condition up
to 1e8 converge in fewer (Higham 1986, Byers & Xu 2008); a fixed count keeps the
formula branch-free."""


def polar(xp: Any, e: list[Any]) -> list[Any]:
    """The orthogonal polar factor of matrices with ``det > 0`` (the rotation nearest in
    the Frobenius norm), as 9 entries: Newton's ``X <- (g X + X^-T / g) / 2``, scaled by
    ``g = |det X|^(-1/3)`` until the step is below 1e-2 (then unscaled, quadratic), as
    :func:`orientation._kernels.matrix.polar`, for :data:`POLAR_ITERATIONS` steps. The
    matrix is first divided by its largest entry (the factor does not depend on scale)."""
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = _scaled(xp, e)
    scaled = xp.ones_like(m00) > 0.0
    for _ in range(POLAR_ITERATIONS):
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
        g = xp.where(scaled, xp.abs(det) ** (-1.0 / 3.0), xp.ones_like(det))
        p = 0.5 * g
        q = 0.5 / (g * det)
        n = [p * m00 + q * a00, p * m01 + q * a01, p * m02 + q * a02,
             p * m10 + q * a10, p * m11 + q * a11, p * m12 + q * a12,
             p * m20 + q * a20, p * m21 + q * a21, p * m22 + q * a22]  # fmt: skip
        old = [m00, m01, m02, m10, m11, m12, m20, m21, m22]
        step2 = sum(((a - b) * (a - b) for a, b in zip(n[1:], old[1:])), (n[0] - old[0]) * (n[0] - old[0]))
        scaled = scaled & ~(step2 < 1e-4)
        m00, m01, m02, m10, m11, m12, m20, m21, m22 = n
    return [m00, m01, m02, m10, m11, m12, m20, m21, m22]
