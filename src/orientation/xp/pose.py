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

from typing import Any

from .._backend import (
    asarray_like, batch_shape, check, namespace, parts, poison, row_text, safe_norm, sqrt_where, stack,
    where_text,
)  # fmt: skip
from .._kernels.pose import _DRIFT, DECOUPLED
from ..functional.pose import _PATHS
from .._validate import choice
from .calculus import jacobian_coefficients
from .geometry import distance
from ._ops import cat, cross
from .interpolation import locate, quat_power, quat_slerp, take
from .matrix import matrix_from_quat, quat_from_matrix
from .quaternion import norm2, product, quat_conjugate, quat_rotate
from .rotvec import quat_from_rotvec, rotvec_from_quat

__all__ = [
    "pose_from_matrix", "matrix_from_pose", "pose_from_components", "pose_multiply", "pose_inverse", "pose_apply",
    "pose_from_exp_coords", "exp_coords_from_pose", "dual_quat_from_pose", "pose_from_dual_quat",
    "normalize_dual_quat", "pose_power", "pose_distance", "pose_slerp", "pose_slerp_keys",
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


def _jacobian_apply(xp: Any, phi: Any, v: Any, inverse: bool) -> Any:
    """``J_l(phi) v = v + a phi x v + b phi x (phi x v)``, or with ``inverse``
    ``J_l(phi)^-1 v``: the kernels' coefficients (:func:`.calculus.jacobian_coefficients`)."""
    a, b = jacobian_coefficients(xp, xp.sum(phi * phi, axis=-1, keepdims=True), inverse)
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
    times = asarray_like(xp, times, q)
    x = asarray_like(xp, x, q)
    flat = xp.reshape(x, (-1,))
    seg = locate(xp, times, flat)
    nxt = seg + 1
    t0, t1 = take(xp, times, seg), take(xp, times, nxt)
    oq, ot = _pose_slerp(xp, take(xp, q, seg), take(xp, t, seg), take(xp, q, nxt), take(xp, t, nxt),
                         (flat - t0) / (t1 - t0), code)  # fmt: skip
    return xp.reshape(oq, tuple(x.shape) + (4,)), xp.reshape(ot, tuple(x.shape) + (3,))
