"""Interpolation on unit quaternion arrays ``(..., 4)``: pairwise lerp, nlerp and slerp,
powers of rotations, sign continuity, and key-frame curves (piecewise slerp, Squad, the
C2 rotation spline) prepared and evaluated on arrays. Formulas:
``orientation._kernels.interpolation``.

``path`` chooses which of ``b`` and ``-b`` an interpolation heads for: ``"short"`` (the
rotation by at most pi; at exactly a half turn, ``b`` as given), ``"long"`` (the other
arc) or ``"given"`` (the quaternions as stored). Key-frame functions take key
quaternions made sign-continuous by :func:`key_quats`, strictly increasing float64 key
times ``(n,)`` and query times of any shape (outside the key times, the end segments
extrapolate); the facades check the times.

References: K. Shoemake, "Animating rotation with quaternion curves", SIGGRAPH 1985
(slerp, and spherical Bezier control points); K. Shoemake, "Quaternion calculus and
fast animation", SIGGRAPH 1987 course notes (Squad); the rotation spline follows
scipy's ``RotationSpline`` and the note it cites, "Smooth attitude interpolation"
(https://github.com/scipy/scipy/files/2932755/attitude_interpolation.pdf).
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from .._kernels import interpolation as _ki
from .._validate import choice
from ._seam import array_api
from ._plumbing import c_twin, map_rows

__all__ = [
    "quat_lerp", "quat_nlerp", "quat_slerp", "quat_power", "sign_continuous",
    "key_quats", "slerp_arcs", "slerp_keys", "squad_controls", "squad_keys", "spline_time_exponent",
    "spline_times", "spline_coefficients", "spline_keys",
]  # fmt: skip

Path = Literal["short", "long", "given"]
_PATHS = {"short": _ki.SHORT, "long": _ki.LONG, "given": _ki.GIVEN}
# the rotation spline's solve for the inner keys' rates: tolerance and iteration bound
_SPLINE_TOL = 1e-14
_SPLINE_MAX_ITER = 100
# key intervals the rotation spline is computed at: [2^-ORDINARY, 2^ORDINARY] as given;
# others are scaled, which works while they span at most 2^SPAN (its coefficients go
# with the cube of each interval, and 2^(3 SPAN / 2) leaves room for their numerators)
_SPLINE_ORDINARY = 64
_SPLINE_SPAN = 640


def _path(path: str) -> int:
    return _PATHS[choice(path, "path", tuple(_PATHS))]


def _pairwise(fn: Any, loop: Any, a: np.ndarray, b: np.ndarray, t: np.ndarray, code: int, what: str = "") -> np.ndarray:
    if type(t) is not np.ndarray:  # a number: the fraction of every pair, in the pairs' dtype
        single = getattr(a, "dtype", None) == np.float32 and getattr(b, "dtype", None) == np.float32
        t = np.asarray(t, dtype=np.float32 if single else np.float64)
    return map_rows(
        lambda *v: fn(*v, code),
        lambda a_, b_, t_, out: loop(a_, b_, t_, out, code),
        [(a, 1), (b, 1), (t, 0)],
        [(4,)],
        what,
        status=bool(what),
    )[0]


@c_twin
@array_api
def quat_slerp(a: np.ndarray, b: np.ndarray, t: np.ndarray, path: Path = "short") -> np.ndarray:
    """``a (a^-1 b)^t`` for unit quaternions ``a, b (..., 4)`` and ``t (...)``, broadcasting.

    Exact: within one eps plus one eps times the angle travelled, from 1e-12 rad to pi.
    """
    return _pairwise(_ki.slerp, _ki.slerp_rows, a, b, t, _path(path))


def quat_lerp(a: np.ndarray, b: np.ndarray, t: np.ndarray, path: Path = "short") -> np.ndarray:
    """``a + t (b - a)`` (not normalised), ``b``'s sign chosen by ``path``, broadcasting."""
    return _pairwise(_ki.lerp, _ki.lerp_rows, a, b, t, _path(path))


def quat_nlerp(a: np.ndarray, b: np.ndarray, t: np.ndarray, path: Path = "short") -> np.ndarray:
    """:func:`quat_lerp` normalised; ValueError where it passes through zero."""
    return _pairwise(_ki.nlerp, _ki.nlerp_rows, a, b, t, _path(path), "nlerp between opposite quaternions")


@array_api
def quat_power(q: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``q^t`` of unit quaternions along the principal (at most pi) arc: slerp from the
    identity to ``q``. An exact half turn keeps the axis of its stored quaternion."""
    one = np.array([1.0, 0.0, 0.0, 0.0], dtype=q.dtype)
    return _pairwise(_ki.slerp, _ki.slerp_rows, one, q, t, _ki.SHORT)


def sign_continuous(q: np.ndarray, axis: int = 0) -> np.ndarray:
    """``q`` ``(..., 4)`` with signs chosen so each quaternion's dot with its predecessor
    along the batch axis ``axis`` is non-negative (the first keeps its sign)."""
    if q.ndim < 2:
        return q
    ax = axis % (q.ndim - 1)
    q = np.moveaxis(q, ax, 0)
    flip = np.sum(q[1:] * q[:-1], axis=-1) < 0.0
    odd = np.concatenate([np.zeros((1,) + flip.shape[1:], dtype=bool), np.cumsum(flip, axis=0) % 2 == 1])
    return np.moveaxis(np.where(odd[..., None], -q, q), 0, ax)


# -- key-frame curves ---------------------------------------------------------------------


@array_api
def key_quats(quats: np.ndarray) -> np.ndarray:
    """Key quaternions ``(n, 4)`` as the key-frame functions take them: float64,
    contiguous, sign-continuous."""
    return np.ascontiguousarray(sign_continuous(quats.astype(np.float64)))


@array_api
def slerp_arcs(keys: np.ndarray) -> np.ndarray:
    """The arcs ``(n - 1, 4)`` between consecutive keys that :func:`slerp_keys` follows."""
    arcs = np.empty((len(keys) - 1, 4))
    _ki.arcs_rows(keys, arcs)
    return arcs


@array_api
def squad_controls(keys: np.ndarray) -> np.ndarray:
    """Shoemake's inner control points ``(n, 4)``: ``s_k = q_k exp(-(log(q_k^-1 q_k+1) +
    log(q_k^-1 q_k-1)) / 4)`` (Shoemake 1987), the end keys being their own."""
    controls = np.empty_like(keys)
    _ki.squad_controls_rows(keys, controls)
    return controls


@array_api
def spline_time_exponent(times: np.ndarray) -> int:
    """The exponent ``k`` such that the rotation spline through key times ``times`` is
    computed at the times ``ldexp(times, k)``: 0 when every key interval is within
    ``[2^-64, 2^64]``, else the one that centres the intervals' binary exponents on 0.
    Scaling by a power of two is exact, so the curve is the same and only the rates'
    units change (:func:`spline_keys` converts them back).

    ValueError for intervals differing by more than a factor ``2^640``: no one time unit
    keeps the cubes of all of them, which the spline's coefficients take, within the
    float range.
    """
    halved = 0
    with np.errstate(over="ignore"):
        dt = np.diff(times)
    if not np.isfinite(dt).all():  # an interval beyond the float range: its half is not
        dt, halved = np.diff(times * 0.5), 1
    return _time_exponent(float(dt.min()), float(dt.max()), halved)


def _time_exponent(lo: float, hi: float, halved: int) -> int:
    """:func:`spline_time_exponent` of the smallest and largest key intervals ``lo, hi``
    (of the times halved ``halved`` times)."""
    e_lo, e_hi = math.frexp(lo)[1] + halved, math.frexp(hi)[1] + halved
    if e_hi - e_lo > _SPLINE_SPAN:
        raise ValueError(
            f"expected key times whose intervals a rotation spline can represent: key intervals from {lo:.3g} to "
            f"{hi:.3g} differ by more than a factor 2^{_SPLINE_SPAN}, beyond the float range of its cubic coefficients"
        )
    if -_SPLINE_ORDINARY <= e_lo and e_hi <= _SPLINE_ORDINARY:
        return 0
    return -((e_lo + e_hi) // 2)


@array_api
def spline_times(times: np.ndarray, exponent: int) -> np.ndarray:
    """Key times ``times * 2^exponent`` (:func:`spline_time_exponent`), exact."""
    return np.ldexp(times, exponent) if exponent else times


@array_api
def spline_coefficients(keys: np.ndarray, times: np.ndarray) -> np.ndarray:
    """The rotation spline's cubic coefficients ``(n - 1, 9)``: on segment ``k`` the rotation
    is ``q_k exp(r(tau))``, ``r`` a cubic in the rotation vector, ``tau = t - times[k]``.

    The angular rates at the inner keys are solved for so that the angular acceleration
    is continuous there; at the end keys they are those of the end segments'
    constant-rate arcs (scipy's ``RotationSpline``, built on the right Jacobian of SO(3)
    and its inverse). ``times`` must be scaled as :func:`spline_time_exponent` says.
    """
    arcs = slerp_arcs(keys)
    rv = 2.0 * arcs[:, :1] * arcs[:, 1:]
    dt = np.diff(times)
    m = len(dt)
    rates, rdot = np.empty((m + 1, 3)), np.empty((m, 3))
    used = _ki.spline_rates(
        rv, dt, np.empty((m, 3, 3)), np.empty((m, 3, 3)), rates, rdot, _SPLINE_TOL, _SPLINE_MAX_ITER
    )
    d = dt[:, None]
    w = rates[:-1]
    with np.errstate(all="ignore"):  # a diverged iteration is reported below
        coefficients = np.ascontiguousarray(
            np.hstack([(-2.0 * rv + d * w + d * rdot) / d**3, (3.0 * rv - 2.0 * d * w - d * rdot) / d**2, w])
        )
    if used < 0 or not np.isfinite(coefficients).all():
        raise ValueError(
            "expected key times and rotations a rotation spline can be fitted through: the iteration for its "
            f"angular rates at the keys did not converge in {_SPLINE_MAX_ITER} steps (key intervals from "
            f"{float(dt.min()):.3g} to {float(dt.max()):.3g}); keys this unevenly spaced for the angles between "
            "them have no such spline (scipy's fails too), Slerp and Squad interpolate them"
        )
    return coefficients


def _at(
    loop: Any, width: int, keys: np.ndarray, data: np.ndarray, times: np.ndarray, t: np.ndarray, *extra: Any
) -> tuple[np.ndarray, int]:
    """A key-frame loop ``loop(keys, data, times, query times, *extra, out)`` over ``t``
    flattened: its rows of ``width`` shaped back to ``t.shape + (width,)``, and the flat
    index the loop returns of a query time it has no result for (-1 if none)."""
    flat = np.ascontiguousarray(t.reshape(-1), dtype=np.float64)
    out = np.empty((flat.shape[0], width))
    bad = loop(keys, data, times, flat, *extra, out) if flat.shape[0] else None
    return out.reshape(t.shape + (width,)), -1 if bad is None else int(bad)


@c_twin
@array_api
def slerp_keys(keys: np.ndarray, arcs: np.ndarray, times: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Piecewise slerp through ``keys`` at ``times``: unit quaternions ``t.shape + (4,)``."""
    return _at(_ki.slerp_keys_rows, 4, keys, arcs, times, t)[0]


@array_api
def squad_keys(keys: np.ndarray, controls: np.ndarray, times: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Squad through ``keys`` with ``controls`` (:func:`squad_controls`): ``squad(q_k,
    q_k+1, s_k, s_k+1; u) = slerp(slerp(q_k, q_k+1; u), slerp(s_k, s_k+1; u); 2u(1 - u))``,
    ``u`` the fraction of the segment elapsed; unit quaternions ``t.shape + (4,)``."""
    return _at(_ki.squad_keys_rows, 4, keys, controls, times, t)[0]


@array_api
def spline_keys(
    keys: np.ndarray, coefficients: np.ndarray, times: np.ndarray, t: np.ndarray, order: int = 0, exponent: int = 0
) -> np.ndarray:
    """The rotation spline at ``t``: unit quaternions ``t.shape + (4,)`` (``order=0``), or
    body-frame angular velocities (1) or accelerations (2) ``t.shape + (3,)``.

    ``times`` and ``coefficients`` are those of the key times scaled by
    ``2^exponent`` (:func:`spline_time_exponent`); ``t`` and the rates are in the
    original unit (infinite where beyond the float range). ValueError where the rotation
    vector overflows (``t`` extrapolated far outside the key times).
    """
    scaled = np.ldexp(t, exponent) if exponent else t
    out, bad = _at(_ki.spline_keys_rows, 4 if order == 0 else 3, keys, coefficients, times, scaled, order)
    if bad >= 0:
        raise ValueError(
            f"the rotation spline at time {float(t.reshape(-1)[bad])!r} is beyond the float range: its rotation "
            "vector overflows, extrapolated that far from the key times"
        )
    if not (exponent and order):
        return out
    with np.errstate(over="ignore"):
        return np.ldexp(out, exponent * order)
