"""Quaternion algebra on arrays ``(..., 4)``, scalar-first ``(w, x, y, z)``, Hamilton's
product: normalising, products, conjugates, rotating vectors, angles, norms, exp, log,
polar form, real powers. Formulas: ``orientation._kernels.quaternion``.

Inputs are float32 or float64 numpy arrays whose last axis is the quaternion (the facades
validate); the result has the batch shape of the inputs broadcast together and is float32
only if every input is.
"""

from __future__ import annotations

import math

import numpy as np

from .._kernels import quaternion as _kq
from ._seam import array_api
from ._plumbing import F32, F64, OK, as_rows, c_twin, fail, map1, map2, map_rows, out_dtype, out_rows, put, shaped

__all__ = [
    "quat_normalize", "xyzw_from_quat", "quat_dot", "quat_multiply", "quat_compose", "quat_conjugate", "quat_inverse",
    "quat_rotate", "quat_angle", "quat_canonical", "quat_norm", "quat_exp", "quat_log", "quat_real_power",
    "quat_polar", "quat_largest_positive",
]  # fmt: skip

_XYZW = np.array([1, 2, 3, 0])


@array_api
def quat_normalize(q: np.ndarray, *, scalar_first: bool = True, out: np.ndarray | None = None) -> np.ndarray:
    """Unit quaternions ``q / |q|`` ``(w, x, y, z)``; ValueError naming the first zero or
    non-finite one. ``scalar_first=False`` reads ``(x, y, z, w)`` (and still returns
    scalar-first quaternions), in the same single pass. ``out``: an array of the result's
    shape and dtype to write it into and return (numpy only; see the module docstring of
    :mod:`orientation.functional`)."""
    target = None
    if out is not None:
        target = out_rows(out, q.shape[:-1], (4,), out_dtype(q), q)
        if target is None or q.ndim == 1:
            return put(out, quat_normalize(q, scalar_first=scalar_first))
    if q.ndim == 1:
        c = q.tolist()
        w, x, y, z, status = _kq.normalize(*c) if scalar_first else _kq.normalize(c[3], c[0], c[1], c[2])
        if status != OK:
            raise fail("quaternion", (), 0, q, status)
        return np.array((w, x, y, z), F32 if q.dtype == F32 else F64)
    rows = as_rows(q, 1)
    units = np.empty(rows.shape) if target is None else target  # C order: the loops write rows
    if not (_kq.normalize_fast_rows if scalar_first else _kq.normalize_fast_xyzw_rows)(rows, units):
        if not scalar_first:
            rows = rows[:, [3, 0, 1, 2]]
        bad = _kq.normalize_rows(rows, units)
        if bad >= 0:
            raise fail("quaternion", q.shape[:-1], bad, rows[bad], _kq.normalize(*rows[bad].tolist())[-1])
    return shaped(units, q.shape[:-1], (4,), out_dtype(q)) if out is None else out


@array_api
def xyzw_from_quat(q: np.ndarray) -> np.ndarray:
    """``(w, x, y, z)`` quaternions as ``(x, y, z, w)``, copied."""
    if q.ndim == 1:
        return q[_XYZW]
    rows = as_rows(q, 1)
    out = np.empty_like(rows)
    _kq.xyzw_from_quat_rows(rows, out)
    return shaped(out, q.shape[:-1], (4,), out_dtype(q))


@array_api
def quat_dot(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Euclidean dot product ``(...)`` of quaternions over the last axis, broadcasting."""
    return np.sum(p * q, axis=-1)


@array_api
def quat_multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product ``p q`` of quaternions, broadcasting, not renormalised (the
    algebra of general quaternions); :func:`quat_compose` composes rotations."""
    return map2(_kq.multiply, _kq.multiply_rows, p, q, (4,))


@c_twin
@array_api
def quat_compose(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The rotation ``p q`` (``q`` acts first) of unit quaternions, broadcasting: their
    Hamilton product, renormalised where ``|p q|^2`` is more than 8 eps (of the result's
    dtype) from 1.

    So a chain of compositions stays within 4 eps of the unit sphere however long it
    is, while ``q`` composed with the identity is ``q``, bit for bit (every rotation
    the library stores is within that bound).
    """
    tol = _kq.COMPOSE_TOL32 if p.dtype == F32 and q.dtype == F32 else _kq.COMPOSE_TOL64
    return map2(_kq.compose, _kq.compose_rows, p, q, (4,), tol)


@array_api
def quat_conjugate(q: np.ndarray) -> np.ndarray:
    """``(w, -x, -y, -z)``: for unit quaternions, the inverse rotation."""
    return map1(_kq.conjugate, _kq.conjugate_rows, q, 1, (4,))


def quat_inverse(q: np.ndarray) -> np.ndarray:
    """``q* / |q|^2`` of nonzero quaternions (zero gives NaN and infinity: callers check)."""
    n = quat_norm(q)[..., None]
    # two divisions by |q| rather than one by |q|^2, which could overflow
    return quat_conjugate(q) / n / n


@c_twin
@array_api
def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``q v q*`` for unit quaternions ``(..., 4)`` and vectors ``(..., 3)``, broadcasting;
    ValueError for a NaN or infinite vector."""
    if q.ndim == 1 and v.ndim == 1:
        x, y, z = c = v.tolist()
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
            raise ValueError(f"expected finite vectors, got {c}")
        return np.array(_kq.rotate(*q.tolist(), x, y, z), F32 if q.dtype == F32 and v.dtype == F32 else F64)
    if not np.isfinite(v).all():
        raise ValueError("expected finite vectors, got NaN or infinity")
    return map2(_kq.rotate, _kq.rotate_rows, q, v, (3,))


@c_twin
@array_api
def quat_angle(q: np.ndarray) -> np.ndarray:
    """Rotation angle ``(...)`` in [0, pi] of unit quaternions."""
    return map1(_kq.rotation_angle, _kq.rotation_angle_rows, q, 1, ())


@array_api
def quat_canonical(q: np.ndarray) -> np.ndarray:
    """Of ``q`` and ``-q``, the one whose first nonzero component is positive."""
    return map1(_kq.canonical, _kq.canonical_rows, q, 1, (4,))


@array_api
def quat_largest_positive(q: np.ndarray) -> np.ndarray:
    """Of ``q`` and ``-q``, the one whose largest component (of x, y, z, w, ties to the
    first) is positive: the sign scipy's ``Rotation.from_matrix`` gives."""
    if q.ndim == 1 and q.dtype == F64:  # one item: the scalar function without map1's bookkeeping
        return np.array(_kq.largest_positive(*q.tolist()))
    return map1(_kq.largest_positive, _kq.largest_positive_rows, q, 1, (4,))


@array_api
def quat_norm(q: np.ndarray) -> np.ndarray:
    """``|q|`` ``(...)``, safe against overflow and underflow."""
    return map1(_kq.norm4, _kq.norm_rows, q, 1, ())


@array_api
def quat_exp(q: np.ndarray) -> np.ndarray:
    """Quaternion exponential."""
    return map1(_kq.exp, _kq.exp_rows, q, 1, (4,))


@array_api
def quat_log(q: np.ndarray) -> np.ndarray:
    """Quaternion logarithm (principal value); ValueError for zero or non-finite input."""
    return map1(_kq.log, _kq.log_rows, q, 1, (4,), "quaternion")


def quat_real_power(q: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Real powers ``q^t = exp(t log q)`` of quaternions ``(..., 4)`` by ``t`` ``(...)``,
    broadcasting, in ``q``'s dtype; ``0^t`` is 0 for ``t > 0``."""
    zero = ((quat_norm(q) == 0) & (t > 0))[..., None]
    base = np.where(zero, np.array([1.0, 0.0, 0.0, 0.0], dtype=q.dtype), q) if zero.any() else q
    return np.where(zero, 0.0, quat_exp(quat_log(base) * t[..., None])).astype(q.dtype)


def quat_polar(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(|q|, angle, axis)`` ``(...), (...), (..., 3)`` with ``q = |q| (cos angle + axis
    sin angle)``; where the vector part is zero the axis is x."""
    n, angle, axis = map_rows(_kq.polar, _kq.polar_rows, [(q, 1)], [(), (), (3,)])
    return n, angle, axis
