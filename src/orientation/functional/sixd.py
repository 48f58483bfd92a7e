"""Representations people learn with, on numpy and on every array-API library alike (one
formula, written for any namespace: numpy's here, no kernel): the 6D continuous
representation and the 9D special-Procrustes map.

* 6D (Zhou, Barnes, Lu, Yang, Li, "On the continuity of rotation representations in
  neural networks", CVPR 2019): two of a rotation matrix's vectors, mapped back by
  Gram-Schmidt, ``b1 = N(a1)``, ``b2 = N(a2 - (b1.a2) b1)``, ``b3 = b1 x b2``. Which two
  vectors is the field's trap (pytorch3d uses rows, the paper columns), so the layout
  is a required argument: ``"columns"`` reads ``(r00, r10, r20, r01, r11, r21)`` (the
  first two columns, one after the other: the paper's), ``"rows"`` reads
  ``(r00, r01, r02, r10, r11, r12)`` (the first two rows: pytorch3d's
  ``matrix_to_rotation_6d``).
* 9D (Levinson et al., "An analysis of SVD for deep rotation estimation", NeurIPS
  2020): any ``3 x 3`` matrix to the nearest rotation, ``U diag(1, 1, det(U V^T)) V^T``.
  Its derivative is written out (below), because the generic SVD derivative has factors
  ``1 / (s_i^2 - s_j^2)`` that are infinite at repeated singular values, at ``M = I`` for
  one, where the projection itself is perfectly smooth.
"""

from __future__ import annotations

import math
from typing import Any

from .._backend import (
    as_float, check_rows, cross, eps, is_lazy, namespace, poison, quiet, require, row_text, stack, sum_last, where_text,
)  # fmt: skip

__all__ = ["matrix_from_6d", "sixd_from_matrix", "special_procrustes", "LAYOUTS"]

LAYOUTS = ("columns", "rows")


def _layout(layout: Any) -> str:
    if layout not in LAYOUTS:
        raise ValueError(
            f"expected layout 'columns' (the first two columns, Zhou et al.'s) or 'rows' (the first two rows, "
            f"pytorch3d's), got {layout!r}"
        )
    return layout


PARALLEL = 16.0
"""In eps of the dtype: a second vector whose part perpendicular to the first is at most
this much of its part along it (an angle of at most 16 eps) is parallel within rounding,
and the pair is rejected: that part is rounding noise, and its direction no rotation's."""


def matrix_from_6d(x: Any, layout: str) -> Any:
    """Rotation matrices ``(..., 3, 3)`` of 6D vectors ``(..., 6)`` laid out as
    ``layout`` ("columns" or "rows"). ValueError (eager) or NaN (traced) where the two
    vectors are zero, non-finite or parallel within rounding (:data:`PARALLEL`), or so
    small or large that their squared norms leave the normal float range.

    Gram-Schmidt with the second vector made perpendicular to the first twice ("twice is
    enough", Parlett 1980, The Symmetric Eigenvalue Problem, 6-9): once, its rounding
    error along the first vector is up to about eps ``|a2|``, so a nearly parallel pair
    would give columns that are not orthogonal."""
    _layout(layout)
    xp = namespace(x)
    require(x, 6, "6D vectors")
    x = as_float(xp, x)
    # vectors (..., 3) and their dot products: about half the operations of the same
    # formula component by component (at a thousand rows each operation's launch counts)
    lazy = is_lazy(x)
    tiny = _TINY32 if eps(x) > 1e-10 else _TINY64
    with quiet(xp):
        b1, t1 = _unit(xp, x[..., :3], lazy, tiny)
        a2 = x[..., 3:]
        d = sum_last(xp, b1 * a2, keepdims=True)
        u = a2 - d * b1
        u = u - sum_last(xp, b1 * u, keepdims=True) * b1
        b2, t2 = _unit(xp, u, lazy, xp.maximum(PARALLEL * eps(x) * xp.abs(d), xp.full_like(d, tiny)))
        b3 = cross(xp, b1, b2)
    bad = check_rows(xp, lazy, x, t1 + t2, lambda i: _bad_text(xp, x, i))
    # columns: b1, b2, b3 are the columns (stacked on the last axis); rows: the rows
    m = xp.stack([b1, b2, b3], axis=-1 if layout == "columns" else -2)
    return poison(xp, bad, m)  # traced bad input: NaN (eager has raised)


_TINY32 = 1.0842021724855044e-19
_TINY64 = 1.4916681462400413e-154
"""The square roots of the least normal float32 and float64: a vector shorter than this
has a subnormal squared norm, too inexact to normalise by."""


def _bad_text(xp: Any, x: Any, i: Any) -> str:
    row = x[i + (...,)] if i else x
    what = "has zero or parallel vectors" if bool(xp.all(xp.isfinite(row))) else "is not finite (contains NaN or infinity)"
    return f"6D vector{where_text(i)} {what}: got {row_text(x, i, 1)}"


def _unit(xp: Any, a: Any, lazy: bool, least: Any) -> tuple[Any, Any]:
    """``a / |a|`` for vectors ``(..., 3)``, and ``(..., 1)`` numbers that are finite
    exactly where ``least < |a| < inf`` (``least``: a number or an array ``(..., 1)``).
    Eager: ``log(|a| - least)``, NaN below, ``-inf`` at ``least``, for the caller to
    report. Traced: the double where, so the poisoned rows' gradients stay finite; under
    ``torch.compile`` the other rows get the eager bits (XLA's fused sums may differ by
    an ulp)."""
    n = sum_last(xp, a * a, keepdims=True)
    if lazy:
        ok = (xp.sqrt(n) > least) & (n < math.inf)
        return a / xp.sqrt(xp.where(ok, n, xp.ones_like(n))), xp.where(ok, n, xp.full_like(n, math.inf))
    s = xp.sqrt(n)
    return a / s, xp.log(s - least)


def sixd_from_matrix(m: Any, layout: str) -> Any:
    """6D vectors ``(..., 6)`` of rotation matrices ``(..., 3, 3)``: the first two columns
    (``"columns"``) or rows (``"rows"``), one vector after the other."""
    _layout(layout)
    xp = namespace(m)
    require(m, (3, 3), "matrices")
    if layout == "columns":
        cs = [m[..., i, j] for j in range(2) for i in range(3)]
    else:
        cs = [m[..., i, j] for i in range(2) for j in range(3)]
    return stack(xp, cs)


# -- the special-Procrustes projection and its derivative -------------------------------------


def _svd_parts(xp: Any, m: Any) -> tuple[Any, Any, Any]:
    """``(U', sigma, V^T)`` with ``M = U' diag(sigma) V^T``, ``R = U' V^T`` in SO(3):
    the SVD with the sign of ``det(U V^T)`` moved into the last column of ``U`` and the
    last singular value (``sigma_3 = d s_3`` is negative for ``det M < 0``)."""
    u, s, vh = xp.linalg.svd(m, full_matrices=False)
    d = xp.linalg.det(u @ vh)
    sign = xp.where(d < 0.0, -xp.ones_like(d), xp.ones_like(d))
    one = xp.ones_like(sign)
    flip = stack(xp, [one, one, sign])
    return u * flip[..., None, :], s * flip, vh


def _gap(xp: Any, sigma: Any) -> Any:
    """``K_ij = sigma_i + sigma_j`` and where it is (nearly) 0, 1 with a mask: there the
    projection is not unique (``det M < 0`` with ``s_2 = s_3``) and the derivative's
    pseudo-inverse drops the term, as roma's does."""
    k = sigma[..., :, None] + sigma[..., None, :]
    scale = xp.abs(sigma[..., 0])[..., None, None]
    tiny = xp.abs(k) <= 1e-12 * scale
    return xp.where(tiny, xp.ones_like(k), k), tiny


def _transpose(xp: Any, a: Any) -> Any:
    return xp.swapaxes(a, -1, -2) if hasattr(xp, "swapaxes") else xp.matrix_transpose(a)


def procrustes_jvp(xp: Any, up: Any, sigma: Any, vh: Any, dm: Any) -> Any:
    """``dR = U' X V^T`` with ``X_ij = (C_ij - C_ji) / (sigma_i + sigma_j)``,
    ``C = U'^T dM V``: the derivative of ``R = U' V^T`` (from ``dM = dU S V^T + U dS V^T +
    U S dV^T`` with ``U^T dU`` and ``V^T dV`` skew)."""
    v = _transpose(xp, vh)
    c = _transpose(xp, up) @ dm @ v
    k, tiny = _gap(xp, sigma)
    x = xp.where(tiny, xp.zeros_like(c), (c - _transpose(xp, c)) / k)
    return up @ x @ vh


def procrustes_vjp(xp: Any, up: Any, sigma: Any, vh: Any, g: Any) -> Any:
    """The adjoint of :func:`procrustes_jvp`: ``dL/dM = U' A V^T`` with
    ``A = (H - H^T) / (sigma_i + sigma_j)``, ``H = U'^T G V``."""
    v = _transpose(xp, vh)
    h = _transpose(xp, up) @ g @ v
    k, tiny = _gap(xp, sigma)
    a = xp.where(tiny, xp.zeros_like(h), (h - _transpose(xp, h)) / k)
    return up @ a @ vh


def special_procrustes(m: Any) -> Any:
    """The rotations ``(..., 3, 3)`` nearest (Frobenius norm) to matrices ``(..., 3, 3)``,
    ``U diag(1, 1, det(U V^T)) V^T``; numpy, torch, JAX or any array-API library.

    The gradient (torch autograd, ``torch.func``, JAX ``grad``/``jvp``) is the
    projection's own, finite at repeated singular values; where the projection is not
    unique (``det M < 0`` and ``s_2 = s_3``, or rank below 2) the undetermined term is
    dropped (returned as 0). NaN or infinite entries give NaN (no error: any matrix has a
    nearest rotation).
    """
    require(m, (3, 3), "matrices")
    xp = namespace(m)
    module = type(m).__module__
    if module.startswith("torch"):
        return _torch_procrustes()(m)
    if module.startswith("jax"):
        return _jax_procrustes()(m)
    up, _, vh = _svd_parts(xp, m)
    return up @ vh


_CACHE: dict[str, Any] = {}


def _torch_procrustes() -> Any:
    """The special Procrustes map on torch tensors as an ``autograd.Function`` with its
    derivatives written out. Under ``torch.compile`` it is one without the forward-mode
    rule (``jvp``): Dynamo traces no Function that has one (a graph break, an error with
    ``fullgraph=True``, wherever a gradient is needed), and forward mode is not what a
    compiled region asks of it."""
    fn = _CACHE.get("torch")
    if fn is None:
        import torch

        class SpecialProcrustesVjp(torch.autograd.Function):
            generate_vmap_rule = True

            @staticmethod
            def forward(m: Any) -> Any:
                up, sigma, vh = _svd_parts(torch, m)
                return up @ vh, up, sigma, vh

            @staticmethod
            def setup_context(ctx: Any, inputs: Any, output: Any) -> None:
                _, up, sigma, vh = output
                ctx.save_for_backward(up, sigma, vh)
                ctx.save_for_forward(up, sigma, vh)
                ctx.mark_non_differentiable(up, sigma, vh)

            @staticmethod
            def backward(ctx: Any, g: Any, *unused: Any) -> Any:
                up, sigma, vh = ctx.saved_tensors
                return procrustes_vjp(torch, up, sigma, vh, g)

        class SpecialProcrustes(SpecialProcrustesVjp):
            @staticmethod
            def jvp(ctx: Any, dm: Any) -> Any:
                up, sigma, vh = ctx.saved_tensors
                return procrustes_jvp(torch, up, sigma, vh, dm), None, None, None

        def fn(m: Any) -> Any:
            f = SpecialProcrustesVjp if torch.compiler.is_compiling() else SpecialProcrustes
            return f.apply(m)[0]

        _CACHE["torch"] = fn
    return fn


def _jax_procrustes() -> Any:
    fn = _CACHE.get("jax")
    if fn is None:
        import jax
        import jax.numpy as jnp

        @jax.custom_jvp
        def projection(m: Any) -> Any:
            up, _, vh = _svd_parts(jnp, m)
            return up @ vh

        @projection.defjvp
        def _jvp(primals: Any, tangents: Any) -> Any:
            (m,), (dm,) = primals, tangents
            up, sigma, vh = _svd_parts(jnp, m)
            return up @ vh, procrustes_jvp(jnp, up, sigma, vh, dm)

        fn = _CACHE["jax"] = projection
    return fn
