"""Distances between rotations and Wahba's problem on arrays of any array-API library:
the formulas of :func:`orientation._kernels.quaternion.geodesic` and
:func:`orientation._kernels.geometry.align_rows`, branch-free.

Same names, arguments and results as :mod:`orientation.functional.geometry`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._backend import (
    asarray_like, check, eps, is_foreign, is_lazy, is_torch, namespace, parts, poison, safe_norm, sign_nonneg, stack,
)  # fmt: skip
from .._validate import as_array, choice
from ..functional.geometry import vector_pairs, warn_not_unique
from ..functional.sixd import _transpose
from ._ops import amax, count, cross
from .matrix import matrix_from_quat
from .quaternion import product
from .rotvec import _constant

__all__ = ["distance", "align_vectors", "group_reduce"]


def distance(p: Any, q: Any, metric: str = "geodesic") -> Any:
    """Distance ``(...)`` between the rotations of unit quaternions ``p`` and ``q``,
    broadcasting (see :func:`orientation.functional.distance` for the metrics).

    The geodesic angle is ``2 atan2(|p ^ q|, |p . q|)``, the angle between the lines of
    ``p`` and ``q`` in R^4 doubled, from the six components ``p_i q_j - p_j q_i`` of the
    wedge product. (The kernels split each product exactly by fma, which the array API
    has no name for: here the products are rounded, so tiny angles are accurate to an
    eps absolute rather than relative.) Gradient: where the rotations coincide (the
    bottom of the cone) the value returned is 0, the least-norm subgradient, never NaN.
    """
    choice(metric, "metric", ("geodesic", "chordal_quaternion", "chordal_matrix"))
    xp = namespace(p, q)
    pw, px, py, pz = parts(p, 4)
    qw, qx, qy, qz = parts(q, 4)
    wedge = [pw * qx - px * qw, pw * qy - py * qw, pw * qz - pz * qw,
             px * qy - py * qx, px * qz - pz * qx, py * qz - pz * qy]  # fmt: skip
    sine = safe_norm(xp, sum(b * b for b in wedge))
    t = 2.0 * xp.atan2(sine, xp.abs(pw * qw + px * qx + py * qy + pz * qz))
    if metric == "geodesic":
        return t
    if metric == "chordal_quaternion":
        return 2.0 * xp.sin(0.25 * t)
    return 2.0 * math.sqrt(2.0) * xp.sin(0.5 * t)


# -- the top eigenpair of a symmetric 4x4 matrix, with a derivative that stays finite -------


def group_reduce(q: Any, left: Any = None, right: Any = None) -> tuple[Any, Any, Any]:
    """``l q r`` with ``l`` from ``left`` ``(m, 4)`` and ``r`` from ``right`` ``(k, 4)``
    (the identity alone where None) of the smallest angle, and the chosen indices ``(n,)``
    over ``q`` flattened: see :func:`orientation.functional.geometry.group_reduce` (ties
    to the first ``l``, then the first ``r``: ``argmax`` takes the first of equal values).
    The product is picked by a one-hot sum, so it differentiates in ``q``, ``left`` and
    ``right``."""
    ref = next(x for x in (q, left, right) if is_foreign(x))
    xp = namespace(q, left, right)
    identity = asarray_like(xp, np.array([[1.0, 0.0, 0.0, 0.0]]), ref)
    ql = identity if left is None else asarray_like(xp, left, ref)
    qr = identity if right is None else asarray_like(xp, right, ref)
    p = xp.reshape(asarray_like(xp, q, ref), (-1, 4))
    n, m, k = p.shape[0], ql.shape[0], qr.shape[0]
    # |w| of l p r for every p, l, r; the largest is the smallest angle
    lpr = product(xp, product(xp, ql[None, :, None, :], p[:, None, None, :]), qr[None, None, :, :])
    lpr = xp.reshape(lpr, (n, m * k, 4))
    best = xp.argmax(xp.abs(lpr[..., 0]), axis=1)
    pick = xp.reshape(xp.arange(m * k), (1, m * k)) == best[:, None]
    out = xp.sum(xp.where(pick[..., None], lpr, xp.zeros_like(lpr)), axis=1)
    return xp.reshape(out, tuple(q.shape)), best // k, best % k


def top_eigh(xp: Any, m: Any) -> tuple[Any, Any, Any]:
    """``(lambda_1, lambda_2, v)``: the largest and second largest eigenvalue of symmetric
    matrices ``m`` ``(..., 4, 4)`` and a unit eigenvector ``(..., 4)`` of the largest
    (``xp.linalg.eigh``, which torch, JAX and array_api_strict have).

    The derivative is written out rather than taken from ``eigh``'s: that one divides by
    every difference of eigenvalues, so it is NaN wherever two of the *lower* ones
    coincide (the moment matrix of identical rotations, Davenport's matrix of three
    orthogonal pairs), though the top eigenvector is smooth there. Here the solve runs on
    a constant copy ``m0`` of ``m`` and the results are ``v + sum_i v_i (v_i^T (m - m0) v)
    / (lambda_1 - lambda_i)`` and ``lambda + v^T (m - m0) v``: the same values (``m - m0``
    is exactly 0) with the first derivatives of first-order perturbation theory
    (Magnus, "On differentiating eigenvalues and eigenvectors", Econometric Theory 1(2),
    1985, eqs. 6-7), which need only the gaps to the top eigenvalue. Terms whose gap is
    below ``64 eps`` of the matrix's scale (a top eigenvalue that is not simple: no
    derivative exists) are dropped, as the projection's pseudo-inverse in
    :func:`orientation.functional.sixd.special_procrustes` drops its own. Second
    derivatives of these results are not the eigenvector's (they are 0).
    """
    m0 = _constant(xp, m)
    vals, vecs = xp.linalg.eigh(m0)
    d = m - m0
    v = vecs[..., :, 3]
    dv = (d @ v[..., None])[..., 0]
    l1, l2 = vals[..., 3], vals[..., 2]
    scale = amax(xp, xp.abs(vals), -1)
    tiny = 64.0 * eps(m) * scale
    out = v
    for i in range(3):
        vi = vecs[..., :, i]
        g = l1 - vals[..., i]
        dropped = g <= tiny
        c = xp.where(dropped, xp.zeros_like(g), xp.sum(vi * dv, axis=-1) / xp.where(dropped, xp.ones_like(g), g))
        out = out + c[..., None] * vi
    v2 = vecs[..., :, 2]
    return l1 + xp.sum(v * dv, axis=-1), l2 + xp.sum(v2 * (d @ v2[..., None])[..., 0], axis=-1), out


# -- Wahba's problem -----------------------------------------------------------------------


def _perpendicular(xp: Any, u: Any) -> Any:
    """:func:`orientation._kernels.geometry.perpendicular` of unit vectors ``(..., 3)``:
    ``u`` crossed with the coordinate axis least aligned with it (the first on ties)."""
    x, y, z = parts(u, 3)
    ax, ay, az = xp.abs(x), xp.abs(y), xp.abs(z)
    zero = xp.zeros_like(x)
    first = (ax <= ay) & (ax <= az)
    second = ~first & (ay <= az)
    px = xp.where(first, zero, xp.where(second, -z, y))
    py = xp.where(first, z, xp.where(second, zero, -x))
    pz = xp.where(first, -y, xp.where(second, x, zero))
    p = stack(xp, [px, py, pz])
    n2 = xp.sum(p * p, axis=-1, keepdims=True)
    return p / xp.sqrt(xp.where(n2 > 0.0, n2, xp.ones_like(n2)))


def _unit(xp: Any, v: Any) -> Any:
    """``v / |v|`` for nonzero vectors ``(..., 3)`` of any size: first scaled by their
    largest entry (a constant: the direction does not depend on it)."""
    big = _constant(xp, amax(xp, xp.abs(v), -1, keepdims=True))
    s = v / xp.where(big > 0.0, big, xp.ones_like(big))
    n2 = xp.sum(s * s, axis=-1, keepdims=True)
    return s / xp.sqrt(xp.where(n2 > 0.0, n2, xp.ones_like(n2)))


def shortest_arc(xp: Any, u: Any, v: Any) -> Any:
    """The unit quaternions ``(..., 4)`` of the smallest rotations taking directions ``u``
    to ``v`` ``(..., 3)``: :func:`orientation._kernels.geometry.shortest_arc`, with
    ``m = |u + v|``, ``d = |u - v|`` of the unit vectors (Kahan's angle
    ``2 atan2(d, m)``) and ``q = (m, 2 (u x v) / m) / sqrt(m^2 + d^2)`` (the kernel's
    ``d / |u x v|`` is ``2 / m``, which has no 0/0 at ``u = v``). Exactly antiparallel
    vectors get the half turn about :func:`_perpendicular` of ``u``; the double ``where``
    keeps that branch's gradient finite (0)."""
    u, v = _unit(xp, u), _unit(xp, v)
    c = cross(xp, u, v)
    s = u + v
    m2 = xp.sum(s * s, axis=-1, keepdims=True)
    dd = u - v
    d2 = xp.sum(dd * dd, axis=-1, keepdims=True)
    parallel = xp.sum(c * c, axis=-1, keepdims=True) <= 0.0
    anti = (m2 <= 0.0) | (parallel & (xp.sum(u * v, axis=-1, keepdims=True) < 0.0))
    m = safe_norm(xp, xp.where(anti, xp.ones_like(m2), m2))
    r = 1.0 / xp.sqrt(xp.where(anti, xp.ones_like(m2), m2 + d2))
    general = stack(xp, [(m * r)[..., 0], *parts(c * (2.0 * r / m), 3)])
    half = stack(xp, [xp.zeros_like(m2[..., 0]), *parts(_perpendicular(xp, u), 3)])
    return xp.where(anti, half, general)


def _shape_of(x: Any) -> tuple[int, ...]:
    return tuple(int(d) for d in x.shape)


def pair_batch(a: Any, b: Any, sw: tuple[int, ...]) -> tuple[int, ...]:
    sa, sb = _shape_of(a)[:-2], _shape_of(b)[:-2]
    try:
        return tuple(np.broadcast_shapes(sa, sb, sw))
    except ValueError:
        raise ValueError(f"batch shapes of a {sa}, b {sb} and weights {sw} do not broadcast") from None


def take(xp: Any, x: Any, ref: Any, tail: tuple[int, ...], name: str) -> Any:
    """``x`` (an array of ``ref``'s library, or anything numpy reads) checked as
    :func:`orientation._validate.as_array` checks it, in ``ref``'s library."""
    if is_foreign(x):
        return as_array(x, tail, name)
    return asarray_like(xp, as_array(x, tail, name), ref)


def pair_weights(xp: Any, weights: Any, ref: Any, like: Any, n: int, what: str) -> Any:
    """Weights ``(..., n)`` of ``n`` pairs (each a ``what``), checked for their shape only;
    ones like ``like[..., 0]`` where None."""
    if weights is None:
        return xp.ones_like(like[..., 0])
    w = take(xp, weights, ref, (), "weights")
    if w.ndim == 0 or int(w.shape[-1]) != n:
        raise ValueError(f"expected weights of shape (..., {n}), one per {what}, got {_shape_of(w)}")
    return w


def _say(text: str) -> Any:
    return lambda index: text


def align_vectors(a: Any, b: Any, weights: Any = None, *, return_sensitivity: bool = False) -> tuple[Any, ...]:
    """The rotations minimising ``sum w |a - R b|^2`` for pairs ``(..., n, 3)``: see
    :func:`orientation.functional.geometry.align_vectors` (the same arguments, results,
    warnings and errors).

    Davenport's q-method: the top eigenvector of ``K`` by :func:`top_eigh` (``eigh``
    with the derivative of the top eigenvector written out), on ``a``, ``b`` and the
    weights each divided by their largest entry in the problem (constants; the rotation
    does not change), so vectors of 1e-200 or 1e200 neither underflow nor overflow. One
    pair is the shortest arc; an infinite weight aligns its pair by the shortest arc and
    then turns about it by the kernel's closed-form angle. The RMS residual is summed
    directly, in units of the problem's largest entry. Gradients are finite everywhere:
    where the solution is not unique (the warning's problems) the undetermined terms are
    dropped. Traced invalid input (zero or non-finite vectors, negative, NaN or all-zero
    weights, two infinite ones) gives NaN for its problem.
    """
    ref = next(x for x in (a, b, weights) if is_foreign(x))
    xp = namespace(a, b, weights)
    va, vb, n = vector_pairs(take(xp, a, ref, (3,), "vectors a"), take(xp, b, ref, (3,), "vectors b"))
    w = pair_weights(xp, weights, ref, va, n, "vector pair")
    batch = pair_batch(va, vb, () if weights is None else _shape_of(w)[:-1])
    va, vb = xp.broadcast_to(va, batch + (n, 3)), xp.broadcast_to(vb, batch + (n, 3))
    w = xp.broadcast_to(w, batch + (n,))
    subject = next((x for x in (va, vb, w) if is_lazy(x)), va)
    primary = xp.isinf(w)
    invalid = xp.zeros_like(w[..., 0], dtype=xp.bool)
    if weights is not None:
        negative = ~(w >= 0.0)
        check(subject, negative, _say("expected nonnegative weights, got negative or NaN values"))
        two = xp.sum(xp.where(primary, xp.ones_like(w), xp.zeros_like(w)), axis=-1) > 1.0
        check(subject, two, _say("expected at most one infinite weight per problem"))
        none = ~xp.any(w > 0.0, axis=-1)
        text = "a positive weight for the single pair, got 0" if n == 1 else (
            "some positive weight in every problem, got all-zero weights"
        )
        check(subject, none, _say("expected " + text))
        invalid = xp.any(negative, axis=-1) | two | none
    if return_sensitivity:
        infinite = "the sensitivity matrix is infinite for a single pair or an infinite weight"
        if n == 1:
            raise ValueError(infinite)
        check(subject, xp.any(primary, axis=-1), _say(infinite))
    za, zb = xp.all(va == 0.0, axis=-1), xp.all(vb == 0.0, axis=-1)

    def zero_text(index: Any) -> str:
        name = "a" if bool(xp.all(va[index + (...,)] == 0.0)) else "b"
        return f"expected nonzero vectors, got a zero vector in {name} at index {index}"

    check(subject, za | zb, zero_text)
    nonfinite = ~xp.isfinite(xp.sum(va, axis=-1) + xp.sum(vb, axis=-1))
    check(subject, nonfinite, lambda index: f"expected finite vectors, got NaN or infinity at index {index}")
    invalid = invalid | xp.any(za | zb | nonfinite, axis=-1)

    # each problem's vectors and finite weights over their largest entry (constants)
    sa = _constant(xp, amax(xp, xp.abs(va), (-2, -1), keepdims=True))
    sb = _constant(xp, amax(xp, xp.abs(vb), (-2, -1), keepdims=True))
    sa, sb = (xp.where((s > 0.0) & (s < math.inf), s, xp.ones_like(s)) for s in (sa, sb))
    ua, ub = va / sa, vb / sb
    wf = xp.where(primary | ~(w >= 0.0), xp.zeros_like(w), w)  # the primary pair stays out of the sums
    sw = _constant(xp, amax(xp, wf, -1, keepdims=True))
    ww = wf / xp.where((sw > 0.0) & (sw < math.inf), sw, xp.ones_like(sw))
    if n == 1:
        q = shortest_arc(xp, ub[..., 0, :], ua[..., 0, :])
        gap = lam = None
    else:
        q, gap, lam, bmat = davenport(xp, ua, ub, ww)
        saa = xp.sum(ww * xp.sum(ua * ua, axis=-1), axis=-1)
        sbb = xp.sum(ww * xp.sum(ub * ub, axis=-1), axis=-1)
        if weights is not None and (is_lazy(subject) or bool(xp.any(primary))):
            has = xp.any(primary, axis=-1)
            qp, gp = _primary(xp, ua, ub, ww, primary)
            q = xp.where(has[..., None], qp, q)
            gap = xp.where(has, gp, gap)
        degenerate = gap <= 64.0 * eps(q) * xp.sqrt(saa * sbb)
        if not is_lazy(subject):
            k = count(xp, degenerate)
            if k:
                warn_not_unique(k, math.prod(batch))
    q = poison(xp, invalid, q)
    # the RMS residual, in units of the larger of the two sets' largest entries
    e = xp.where(sa > sb, sa, sb)
    r = matrix_from_quat(q)
    dv = va / e - (vb / e) @ _transpose(xp, r)
    d2 = xp.sum(dv * dv, axis=-1)
    if n == 1:
        ssd = d2[..., 0]
    else:
        total = xp.sum(ww, axis=-1)
        ssd = xp.sum(ww * d2, axis=-1) / xp.where(total > 0.0, total, xp.ones_like(total))
    rms = e[..., 0, 0] * safe_norm(xp, ssd)
    if not return_sensitivity:
        return q, rms
    s = bmat @ _transpose(xp, r)
    s = 0.5 * (s + _transpose(xp, s))
    eye = xp.eye(3, dtype=s.dtype) if not is_torch(xp) else xp.eye(3, dtype=s.dtype, device=s.device)
    h = lam[..., None, None] * eye - s
    singular = degenerate | ~(xp.linalg.det(h) > 0.0)
    check(subject, singular, _say("the sensitivity matrix is infinite: the vectors do not determine the rotation"))
    h = xp.where(singular[..., None, None], xp.broadcast_to(eye, h.shape), h)
    sens = xp.mean(ww, axis=-1)[..., None, None] * xp.linalg.inv(h) / sa / sb
    bad = invalid | singular | xp.any(primary, axis=-1)
    return q, rms, poison(xp, bad[..., None], sens)


def davenport(xp: Any, a: Any, b: Any, w: Any) -> tuple[Any, Any, Any, Any]:
    """Davenport's q-method for pairs ``a, b (..., n, 3)`` with weights ``w (..., n)``:
    the quaternion (``w >= 0``), the top eigenvalue gap, the top eigenvalue and
    ``B = sum w a b^T``; ``K = [[tr B, z^T], [z, B + B^T - tr(B) I]]`` with
    ``z = (B21 - B12, B02 - B20, B10 - B01)``, :func:`orientation._kernels.geometry.davenport_top`."""
    bmat = _transpose(xp, a * w[..., None]) @ b
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = (bmat[..., i, j] for i in range(3) for j in range(3))
    tr = b00 + b11 + b22
    z0, z1, z2 = b21 - b12, b02 - b20, b10 - b01
    s01, s02, s12 = b01 + b10, b02 + b20, b12 + b21
    k = stack(xp, [
        tr, z0, z1, z2,
        z0, 2.0 * b00 - tr, s01, s02,
        z1, s01, 2.0 * b11 - tr, s12,
        z2, s02, s12, 2.0 * b22 - tr,
    ])  # fmt: skip
    l1, l2, v = top_eigh(xp, xp.reshape(k, tuple(k.shape[:-1]) + (4, 4)))
    return v * sign_nonneg(xp, v[..., :1]), l1 - l2, l1, bmat


def _primary(xp: Any, a: Any, b: Any, w: Any, primary: Any) -> tuple[Any, Any]:
    """The pair marked ``primary`` (one per problem) aligned exactly by the shortest arc
    ``q0``, then the turn ``phi`` about its direction ``n`` that best fits the others:
    ``atan2(sum w a.(n x b'), sum w (a.b' - (n.a)(n.b')))``, ``b' = q0 b``
    (:func:`orientation._kernels.geometry._primary_twist`); and the amplitude of that
    objective in ``phi``, 0 where every angle is as good. ``w`` is 0 at the primary pair."""
    mask = primary[..., None]
    pa = xp.sum(xp.where(mask, a, xp.zeros_like(a)), axis=-2)
    pb = xp.sum(xp.where(mask, b, xp.zeros_like(b)), axis=-2)
    # problems without a primary pair (their result is not used) get the x axis for it:
    # the shortest arc of zero vectors would be a zero quaternion, NaN on the way back
    none = ~xp.any(mask, axis=-2)
    zero = xp.zeros_like(pa[..., 0])
    x_axis = stack(xp, [xp.ones_like(zero), zero, zero])
    pa, pb = xp.where(none, x_axis, pa), xp.where(none, x_axis, pb)
    q0 = shortest_arc(xp, pb, pa)
    axis = _unit(xp, pa)
    bq = b @ _transpose(xp, matrix_from_quat(q0))
    na = xp.broadcast_to(axis[..., None, :], tuple(bq.shape))
    c = cross(xp, na, bq)
    ys = xp.sum(w * xp.sum(a * c, axis=-1), axis=-1)
    xs = xp.sum(w * (xp.sum(a * bq, axis=-1) - xp.sum(na * a, axis=-1) * xp.sum(na * bq, axis=-1)), axis=-1)
    g2 = xs * xs + ys * ys
    flat = g2 <= 0.0
    h = 0.5 * xp.atan2(xp.where(flat, xp.zeros_like(ys), ys), xp.where(flat, xp.ones_like(xs), xs))
    twist = stack(xp, [xp.cos(h), *parts(xp.sin(h)[..., None] * axis, 3)])
    q = product(xp, twist, q0)
    return q * sign_nonneg(xp, q[..., :1]), safe_norm(xp, g2)
