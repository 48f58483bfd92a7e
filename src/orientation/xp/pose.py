"""Rigid transforms (poses ``(q, t)``) on arrays of any array-API library: the formulas
of :mod:`orientation._kernels.pose`, branch-free, on the rotation formulas beside this
module. Same names, arguments and results as :mod:`orientation.functional.pose`.

Gradients: the exponential coordinates' ``J_l(phi)`` and ``J_l(phi)^-1`` take their
coefficients from series in ``|phi|^2`` below ``|phi| = 0.5`` (the kernels' series and
threshold, :data:`orientation._kernels.calculus.THETA_SERIES`), selected by the double
``where``, so ``Exp`` and ``Log`` have finite, correct derivatives at the identity; the
rotation parts are :mod:`.rotvec`'s (see there for the half turn). Pose slerp and its
piecewise curve through keys follow the kernel's two paths (decoupled, screw).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._backend import (
    asarray_like, batch_shape, check, eps, is_foreign, is_lazy, join_queries, namespace, parts, poison, row_text,
    safe_norm, sqrt_where, stack, where_text,
)  # fmt: skip
from .._kernels.pose import _DRIFT, DECOUPLED
from .._validate import choice
from ..functional.geometry import DEGENERATE_GAP
from ..functional.pose import _COINCIDENT, _PATHS, degenerate_report
from ..functional.sixd import _transpose
from .calculus import jacobian_coefficients
from .geometry import davenport, distance, pair_batch, pair_weights
from .geometry import take as take_like
from ._ops import amax, cat, count, cross
from .interpolation import locate, quat_power, quat_slerp, take
from .matrix import matrix_from_quat, quat_from_matrix
from .quaternion import norm2, product, quat_conjugate, quat_rotate
from .rotvec import _constant, quat_from_rotvec, rotvec_from_quat
from .statistics import grouped, grouping, mean, set_weights

__all__ = [
    "pose_from_matrix", "matrix_from_pose", "pose_from_components", "pose_multiply", "pose_inverse", "pose_apply",
    "pose_from_exp_coords", "exp_coords_from_pose", "dual_quat_from_pose", "pose_from_dual_quat",
    "normalize_dual_quat", "pose_power", "pose_distance", "pose_slerp", "pose_slerp_keys", "pose_align_points",
    "pose_mean",
]  # fmt: skip


def _broadcast(xp: Any, a: Any, ta: int, b: Any, tb: int) -> tuple[Any, Any]:
    """``a`` and ``b`` broadcast to one batch shape (their trailing ``ta``, ``tb`` axes kept)."""
    batch = batch_shape((a, ta), (b, tb))
    sa, sb = tuple(a.shape), tuple(b.shape)
    if batch != sa[: len(sa) - ta]:
        a = xp.broadcast_to(a, batch + sa[len(sa) - ta :])
    if batch != sb[: len(sb) - tb]:
        b = xp.broadcast_to(b, batch + sb[len(sb) - tb :])
    return a, b


def _finite_rows(xp: Any, a: Any, what: str) -> Any:
    cs = parts(a, a.shape[-1])
    bad = ~xp.isfinite(sum(cs[1:], cs[0]))
    check(a, bad, lambda i: f"{what}{where_text(i)} is not finite (contains NaN or infinity): got {row_text(a, i, 1)}")
    return bad


def _jacobian_apply(xp: Any, phi: Any, v: Any, inverse: bool, coefficients: Any = None) -> Any:
    """``J_l(phi) v = v + a phi x v + b phi x (phi x v)``, or with ``inverse``
    ``J_l(phi)^-1 v``: the kernels' coefficients (:func:`.calculus.jacobian_coefficients`),
    or ``coefficients``, those ``(a, b)`` of ``phi`` computed before."""
    if coefficients is None:
        coefficients = jacobian_coefficients(xp, xp.sum(phi * phi, axis=-1, keepdims=True), inverse)
    a, b = coefficients
    c1 = cross(xp, phi, v)
    return v + a * c1 + b * cross(xp, phi, c1)


def pose_from_matrix(m: Any) -> tuple[Any, Any, Any]:
    """Poses ``(q, t)`` of homogeneous matrices ``(..., 4, 4)`` and the residuals
    ``|M^T M - I|_F`` of their rotation blocks; ValueError (eager) or NaN (traced) for a
    non-finite matrix or a last row other than exactly ``[0, 0, 0, 1]`` (and the rotation
    block's errors, as :func:`.matrix.quat_from_matrix`)."""
    xp = namespace(m)
    t = m[..., :3, 3]
    last = m[..., 3, :]
    finite = xp.isfinite(t[..., 0] + t[..., 1] + t[..., 2] + last[..., 0] + last[..., 1] + last[..., 2] + last[..., 3])
    exact = (last[..., 0] == 0.0) & (last[..., 1] == 0.0) & (last[..., 2] == 0.0) & (last[..., 3] == 1.0)

    def message(i: Any) -> str:
        row = m[i + (...,)] if i else m
        ok = bool(xp.all(xp.isfinite(row[..., :3, 3]))) and bool(xp.all(xp.isfinite(row[..., 3, :])))
        what = "does not have the last row [0, 0, 0, 1] exactly" if ok else "is not finite (contains NaN or infinity)"
        return f"transformation matrix{where_text(i)} {what}: got {row_text(m, i, 2)}"

    bad = ~(finite & exact)
    check(m, bad, message)
    q, res = quat_from_matrix(m[..., :3, :3])
    return poison(xp, bad, q), poison(xp, bad, t), res


def matrix_from_pose(q: Any, t: Any) -> Any:
    """Homogeneous matrices ``(..., 4, 4)`` ``[[R, t], [0, 0, 0, 1]]``."""
    xp = namespace(q, t)
    q, t = _broadcast(xp, q, 1, t, 1)
    r = matrix_from_quat(q)
    top = cat(xp, [r, t[..., :, None]])
    zero = xp.zeros_like(t[..., :1])
    bottom = cat(xp, [zero, zero, zero, xp.ones_like(zero)])[..., None, :]
    return cat(xp, [top, bottom], axis=-2)


def pose_from_components(t: Any, q: Any) -> tuple[Any, Any]:
    """Poses ``(q, t)`` of translations ``(..., 3)`` and unit quaternions ``(..., 4)``,
    broadcast to one batch shape; ValueError (eager) naming a NaN or infinite translation."""
    xp = namespace(t, q)
    bad = _finite_rows(xp, t, "translation")
    q, t = _broadcast(xp, q, 1, t, 1)
    return q, poison(xp, xp.broadcast_to(bad, tuple(t.shape[:-1])), t)


def _undrifted(xp: Any, q: Any) -> Any:
    """``q``, normalised where ``|q|^2`` is more than the kernel's ``_DRIFT`` from 1."""
    n2 = xp.sum(q * q, axis=-1, keepdims=True)
    off = xp.abs(n2 - 1.0) > _DRIFT
    return q * xp.where(off, 1.0 / xp.sqrt(xp.where(n2 > 0.0, n2, xp.ones_like(n2))), xp.ones_like(n2))


def pose_multiply(qa: Any, ta: Any, qb: Any, tb: Any) -> tuple[Any, Any]:
    """The composition ``a b`` (``b`` applied first): ``(qa qb, Ra tb + ta)``, broadcasting."""
    xp = namespace(qa, ta, qb, tb)
    qa, qb = _broadcast(xp, qa, 1, qb, 1)
    q = _undrifted(xp, product(xp, qa, qb))
    return q, quat_rotate(qa, tb) + ta


def pose_inverse(q: Any, t: Any) -> tuple[Any, Any]:
    """The inverse poses ``(q*, -R^T t)``."""
    xp = namespace(q, t)
    w, x, y, z = parts(q, 4)
    qc = stack(xp, [w, -x, -y, -z])
    return qc, -quat_rotate(qc, t)


def pose_apply(q: Any, t: Any, p: Any, *, translate: bool = True, inverse: bool = False) -> Any:
    """Points ``p`` ``(..., 3)`` moved by the poses: ``R p + t``, or ``R^T (p - t)`` with
    ``inverse``; with ``translate=False``, ``R p`` or ``R^T p``. ValueError (eager) naming
    a NaN or infinite point."""
    xp = namespace(q, t, p)
    bad = _finite_rows(xp, p, "point" if translate else "vector")
    if inverse:
        w, x, y, z = parts(q, 4)
        out = quat_rotate(stack(xp, [w, -x, -y, -z]), p - t if translate else p)
    else:
        out = quat_rotate(q, p) + t if translate else quat_rotate(q, p)
    return poison(xp, xp.broadcast_to(bad, tuple(out.shape[:-1])), out)


def pose_from_exp_coords(e: Any) -> tuple[Any, Any]:
    """Poses ``Exp(phi, rho) = (Exp(phi), J_l(phi) rho)`` of twists ``(..., 6)``, rotation
    vector first; ValueError (eager) or NaN (traced) for a non-finite twist."""
    xp = namespace(e)
    phi, rho = e[..., :3], e[..., 3:]
    bad = _finite_rows(xp, rho, "exponential coordinates")
    q = quat_from_rotvec(phi)
    return q, poison(xp, bad, _jacobian_apply(xp, phi, rho, inverse=False))


def exp_coords_from_pose(q: Any, t: Any) -> Any:
    """The principal logarithm ``(..., 6)``: ``phi`` (angle in [0, pi], the ``w >= 0``
    quaternion's) then ``rho = J_l(phi)^-1 t``."""
    xp = namespace(q, t)
    q, t = _broadcast(xp, q, 1, t, 1)
    phi = rotvec_from_quat(q)
    return cat(xp, [phi, _jacobian_apply(xp, phi, t, inverse=True)])


def dual_quat_from_pose(q: Any, t: Any, *, scalar_first: bool = True) -> Any:
    """Unit dual quaternions ``(..., 8)``: ``q``, then ``(0, t) q / 2``, each half
    ``(w, x, y, z)``, or ``(x, y, z, w)`` with ``scalar_first=False``."""
    xp = namespace(q, t)
    q, t = _broadcast(xp, q, 1, t, 1)
    d = 0.5 * product(xp, cat(xp, [xp.zeros_like(t[..., :1]), t]), q)
    if scalar_first:
        return cat(xp, [q, d])
    return cat(xp, [q[..., 1:], q[..., :1], d[..., 1:], d[..., :1]])


def _dual_parts(xp: Any, d: Any, scalar_first: bool) -> tuple[Any, Any, Any, Any]:
    """``(r / |r|, dual / |r|, |r|, bad)`` of dual quaternions, halves ``(w, x, y, z)``."""
    if scalar_first:
        r, du = d[..., :4], d[..., 4:]
    else:
        r = cat(xp, [d[..., 3:4], d[..., :3]])
        du = cat(xp, [d[..., 7:8], d[..., 4:7]])
    n2 = norm2(parts(r, 4))
    bad = ~(xp.isfinite(n2 + xp.sum(du, axis=-1)) & (n2 > 0.0))

    def message(i: Any) -> str:
        row = d[i + (...,)] if i else d
        zero = bool(xp.all(xp.isfinite(row))) and not bool(xp.any(row[..., :4] != 0.0))
        what = "is zero" if zero else "is not finite (contains NaN or infinity)"
        return f"dual quaternion{where_text(i)} {what}: got {row_text(d, i, 1)}"

    check(d, bad, message)
    n = xp.sqrt(xp.where(bad, xp.ones_like(n2), n2))[..., None]
    return r / n, du / n, n[..., 0], bad


def pose_from_dual_quat(d: Any, *, scalar_first: bool = True) -> tuple[Any, Any, Any, Any]:
    """Poses ``(q, t)`` of dual quaternions ``(..., 8)`` (the nearest unit one's), with
    ``|r| - 1`` and the cosine between the real and dual parts; ValueError (eager) or NaN
    (traced) for a zero real part, NaN or infinity."""
    xp = namespace(d)
    q, du, n, bad = _dual_parts(xp, d, scalar_first)
    w, x, y, z = parts(q, 4)
    t = 2.0 * product(xp, du, stack(xp, [w, -x, -y, -z]))[..., 1:]
    size2 = xp.sum(du * du, axis=-1)
    size = sqrt_where(xp, size2 <= 0.0, size2)
    cosine = xp.where(size2 > 0.0, xp.sum(q * du, axis=-1) / size, xp.zeros_like(size2))
    return poison(xp, bad, q), poison(xp, bad, t), n - 1.0, cosine


def normalize_dual_quat(d: Any, *, scalar_first: bool = True) -> Any:
    """The unit dual quaternions nearest to ``d`` (both parts over ``|r|``, the dual
    part's component along the real part removed), in the input's layout."""
    xp = namespace(d)
    q, du, _, bad = _dual_parts(xp, d, scalar_first)
    du = du - xp.sum(q * du, axis=-1, keepdims=True) * q
    out = cat(xp, [q, du]) if scalar_first else cat(xp, [q[..., 1:], q[..., :1], du[..., 1:], du[..., :1]])
    return poison(xp, bad, out)



def pose_power(q: Any, t: Any, s: Any) -> tuple[Any, Any]:
    """``T^s = Exp(s Log T)`` for real ``s`` ``(...)``, broadcasting: the rotation part
    :func:`.interpolation.quat_power` (the principal arc), the translation
    ``J_l(s phi) s rho`` with ``(phi, rho) = Log T``."""
    xp = namespace(q, t, s)
    s = asarray_like(xp, s, q)[..., None]
    log = exp_coords_from_pose(q, t)
    phi, rho = log[..., :3], log[..., 3:]
    return quat_power(q, s[..., 0]), _jacobian_apply(xp, s * phi, s * rho, inverse=False)


def pose_distance(qa: Any, ta: Any, qb: Any, tb: Any, length_scale: Any = 0.0) -> tuple[Any, Any, Any]:
    """``(angle, |tb - ta|, sqrt(|tb - ta|^2 + (length_scale angle)^2))``, each ``(...)``,
    broadcasting; gradient 0 (the least-norm subgradient) where a distance is 0."""
    xp = namespace(qa, ta, qb, tb)
    angle = distance(qa, qb)
    d = tb - ta
    d2 = xp.sum(d * d, axis=-1)
    scaled = angle * float(length_scale)
    return angle, safe_norm(xp, d2), safe_norm(xp, d2 + scaled * scaled)


def pose_slerp(qa: Any, ta: Any, qb: Any, tb: Any, s: Any, path: str = "decoupled") -> tuple[Any, Any]:
    """Poses a fraction ``s`` ``(...)`` of the way from ``a`` to ``b``, broadcasting: the
    rotation by slerp on the short arc; the translation on the straight line (exact at
    both ends, from the nearer one) or (``path="screw"``) ``ta + Ra J_l(s phi) s rho``,
    ``(phi, rho)`` the principal twist of ``a^-1 b`` (the kernel's formulas)."""
    code = _PATHS[choice(path, "path", tuple(_PATHS))]
    xp = namespace(qa, ta, qb, tb, s)
    s = asarray_like(xp, s, qa)
    return _pose_slerp(xp, qa, ta, qb, tb, s, code)


def _pose_slerp(xp: Any, qa: Any, ta: Any, qb: Any, tb: Any, s: Any, code: int) -> tuple[Any, Any]:
    q = quat_slerp(qa, qb, s)
    d = tb - ta
    s1 = s[..., None]
    if code == DECOUPLED:
        return q, xp.where(s1 <= 0.5, ta + s1 * d, tb - (1.0 - s1) * d)
    qc = quat_conjugate(qa)
    log = exp_coords_from_pose(*_broadcast(xp, product(xp, *_broadcast(xp, qc, 1, qb, 1)), 1, quat_rotate(qc, d), 1))
    phi, rho = _broadcast(xp, s1 * log[..., :3], 1, s1 * log[..., 3:], 1)
    return q, ta + quat_rotate(qa, _jacobian_apply(xp, phi, rho, inverse=False))


def pose_slerp_keys(q: Any, t: Any, times: Any, x: Any, path: str = "decoupled") -> tuple[Any, Any]:
    """Piecewise :func:`pose_slerp` through key poses ``q (n, 4)``, ``t (n, 3)`` at
    increasing ``times (n,)``, at ``x`` of any shape (the end segments extend beyond the
    keys); differentiable in the keys, the key times and ``x``."""
    code = _PATHS[choice(path, "path", tuple(_PATHS))]
    xp = namespace(q, t, times, x)
    if not is_foreign(q):  # a numpy curve at queries of another library
        x, q, t, times = join_queries(xp, x, q, t, times)
    times = asarray_like(xp, times, q)
    x = asarray_like(xp, x, q)
    flat = xp.reshape(x, (-1,))
    seg = locate(xp, times, flat)
    nxt = seg + 1
    t0, t1 = take(xp, times, seg), take(xp, times, nxt)
    oq, ot = _pose_slerp(xp, take(xp, q, seg), take(xp, t, seg), take(xp, q, nxt), take(xp, t, nxt),
                         (flat - t0) / (t1 - t0), code)  # fmt: skip
    return xp.reshape(oq, tuple(x.shape) + (4,)), xp.reshape(ot, tuple(x.shape) + (3,))


def pose_align_points(
    a: Any, b: Any, weights: Any = None, *, scale: bool = False, degenerate: str = "warn"
) -> tuple[Any, Any, Any, Any]:
    """The rigid motions (with ``scale``, similarities) best mapping points ``b`` onto
    ``a`` ``(..., n, 3)``: see :func:`orientation.functional.pose.pose_align_points` (the
    same arguments, results, warnings and errors).

    The kernel's method (:func:`orientation._kernels.pose.align_points_rows`): centroids
    summed relative to the first point, Davenport's q-method on the centred points
    (:func:`.geometry.top_eigh`, whose derivative stays finite where the rotation is not
    unique), Umeyama's scale ``lambda_max / sum w |b_c|^2``, the residual summed directly.
    Points whose centred sums are all 0 (every point of a set the same) get the identity,
    as the kernel's Jacobi solve gives. Under tracing nothing is reported; with
    ``degenerate="raise"`` the degenerate problems are NaN, as invalid input is.
    """
    choice(degenerate, "degenerate", ("warn", "raise", "ignore"))
    ref = next(x for x in (a, b, weights) if is_foreign(x))
    xp = namespace(a, b, weights)
    pa, pb = take_like(xp, a, ref, (3,), "points a"), take_like(xp, b, ref, (3,), "points b")
    if pa.ndim < 2 or pb.ndim < 2 or pa.shape[-2] != pb.shape[-2]:
        raise ValueError(
            "expected point sets a and b of shapes (..., n, 3) with the same n, "
            f"got {tuple(pa.shape)} and {tuple(pb.shape)}"
        )
    n = int(pa.shape[-2])
    if n == 0:
        raise ValueError("expected at least one pair of points, got none")
    subject = next((x for x in (pa, pb, weights) if is_foreign(x) and is_lazy(x)), pa)
    invalid = []
    for name, v in (("a", pa), ("b", pb)):
        bad = ~xp.isfinite(xp.sum(v, axis=-1))
        check(subject, bad, lambda i, name=name: f"expected finite points, got NaN or infinity in {name} at index {i}")
        invalid.append(xp.any(bad, axis=-1))
    w = pair_weights(xp, weights, ref, pa, n, "point pair")
    if weights is not None:
        bad = ~(xp.isfinite(w) & (w >= 0.0))
        check(subject, bad, lambda i: "expected finite nonnegative weights, got negative, infinite or NaN values")
        invalid.append(xp.any(bad, axis=-1))
        w = xp.where(bad, xp.zeros_like(w), w)
    batch = pair_batch(pa, pb, () if weights is None else tuple(w.shape)[:-1])
    pa, pb = xp.broadcast_to(pa, batch + (n, 3)), xp.broadcast_to(pb, batch + (n, 3))
    w = xp.broadcast_to(w, batch + (n,))
    total = xp.sum(w, axis=-1)
    none = ~(total > 0.0)
    check(subject, none, lambda i: "expected some positive weight in every problem, got all-zero weights")
    invalid = [xp.broadcast_to(x, batch) for x in invalid] + [none]
    total = xp.where(none, xp.ones_like(total), total)[..., None]
    # centroids relative to the first point: sets far from the origin keep their spread's digits
    a0, b0 = pa[..., :1, :], pb[..., :1, :]
    ca = a0 + xp.sum(w[..., None] * (pa - a0), axis=-2, keepdims=True) / total[..., None]
    cb = b0 + xp.sum(w[..., None] * (pb - b0), axis=-2, keepdims=True) / total[..., None]
    ac, bc = pa - ca, pb - cb
    q, gap, lam, _ = davenport(xp, ac, bc, w)
    saa = xp.sum(w * xp.sum(ac * ac, axis=-1), axis=-1)
    sbb = xp.sum(w * xp.sum(bc * bc, axis=-1), axis=-1)
    flat = (saa <= 0.0) | (sbb <= 0.0)  # all points of a set coincide: K = 0, the identity
    identity = cat(xp, [xp.ones_like(q[..., :1]), xp.zeros_like(q[..., 1:])])
    q = xp.where(flat[..., None], identity, q)
    if scale:
        k = xp.where(sbb > 0.0, lam / xp.where(sbb > 0.0, sbb, xp.ones_like(sbb)), xp.ones_like(sbb))
    else:
        k = xp.ones_like(sbb)
    r = k[..., None, None] * matrix_from_quat(q)
    t = ca[..., 0, :] - (r @ cb[..., 0, :, None])[..., 0]
    d = ac - bc @ _transpose(xp, r)
    rms = safe_norm(xp, xp.sum(w * xp.sum(d * d, axis=-1), axis=-1) / total[..., 0])
    spread = [saa / total[..., 0], sbb / total[..., 0], xp.sqrt(saa * sbb)]
    if not is_lazy(subject):
        over = ~xp.isfinite(xp.sum(t, axis=-1) + rms + spread[0] + spread[1] + spread[2])
        check(subject, over, lambda i: "the points are too large: their weighted sums overflow")
    if degenerate != "ignore":
        tol = _COINCIDENT * eps(q)
        size_a = amax(xp, xp.abs(pa), (-2, -1))
        size_b = amax(xp, xp.abs(pb), (-2, -1))
        same = (xp.sqrt(spread[0]) <= tol * size_a) | (xp.sqrt(spread[1]) <= tol * size_b)
        line = ~same & (gap <= DEGENERATE_GAP * spread[2])
        if is_lazy(subject):
            if degenerate == "raise":
                invalid.append(same | line)
        else:
            k_same, k_line = count(xp, same), count(xp, line)
            if k_same or k_line:
                flags = xp.where(same | line, xp.ones_like(spread[2]), xp.zeros_like(spread[2]))
                first = np.unravel_index(int(xp.argmax(xp.reshape(flags, (-1,)))), batch) if batch else ()
                degenerate_report(k_same, k_line, math.prod(batch), first, degenerate)
    bad = invalid[0]
    for x in invalid[1:]:
        bad = bad | x
    s, rms = poison(xp, bad, k[..., None])[..., 0], poison(xp, bad, rms[..., None])[..., 0]
    return poison(xp, bad, q), poison(xp, bad, t), s, rms


def pose_mean(q: Any, t: Any, weights: Any = None, *, axis: int | tuple[int, ...] | None = None) -> tuple[Any, Any]:
    """Mean poses over the batch axes ``axis`` (all by default): the chordal mean of
    :func:`.statistics.mean` (its checks of the weights and of a unique mean) and the
    weighted mean of the translations, the weights of each set over their largest
    first (:func:`orientation._kernels.pose.mean_translation_rows`)."""
    xp = namespace(q, t, weights)
    qm = mean(q, weights, axis=axis)
    group = grouping(tuple(int(d) for d in q.shape[:-1]), axis)
    ts = grouped(xp, t, group, (3,))
    w = set_weights(xp, weights, q, group)
    if w is None:
        return qm, xp.mean(ts, axis=-2)
    w = xp.where(xp.isfinite(w) & (w >= 0.0), w, xp.zeros_like(w))
    top = _constant(xp, amax(xp, w, -1, keepdims=True))
    w = w / xp.where(top > 0.0, top, xp.ones_like(top))
    total = xp.sum(w, axis=-1, keepdims=True)
    return qm, xp.sum(w[..., None] * ts, axis=-2) / xp.where(total > 0.0, total, xp.ones_like(total))
