"""Interpolating orientations: pairwise lerp, nlerp and slerp; key-frame Slerp, Squad and
a C2 rotation spline; sign continuity of quaternion sequences.

Quaternions are scalar-first ``(w, x, y, z)`` unit quaternions; ``q`` and ``-q`` are the
same rotation but different points of the hypersphere, and which of the two an
interpolator uses for an end decides the path. ``path`` says which:

* ``"short"`` (default): the arc of the rotation by at most pi from ``a`` to ``b``
  (``b`` is negated when ``a.b < 0``). Ends exactly a half turn apart (``a.b = 0``)
  have two equally short paths; the one towards ``b`` as given is taken.
* ``"long"``: the other arc, by ``2 pi`` minus that angle (``b`` negated when
  ``a.b > 0``). From a rotation to itself this is a full turn, about the x axis.
* ``"given"``: the arc between the quaternions as stored, whatever their signs.

:func:`slerp` is exact: within one eps (rounding the result) plus one eps times the
angle travelled, from 1e-12 rad to pi, checked against mpmath on the same inputs.

References: K. Shoemake, "Animating rotation with quaternion curves", SIGGRAPH 1985
(slerp, and spherical Bezier control points); K. Shoemake, "Quaternion calculus and
fast animation", SIGGRAPH 1987 course notes (Squad); the rotation spline follows
scipy's ``RotationSpline`` and the note it cites, "Smooth attitude interpolation"
(https://github.com/scipy/scipy/files/2932755/attitude_interpolation.pdf).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._kernels import interpolation as _ki
from ._validate import choice
from .ops import _map, asarray
from .rotation import Rotation, _wrap

__all__ = [
    "lerp", "nlerp", "slerp", "sign_continuous", "Slerp", "Squad", "RotationSpline",
    "quat_lerp", "quat_nlerp", "quat_slerp", "quat_power",
]  # fmt: skip

Path = Literal["short", "long", "given"]
_PATHS = {"short": _ki.SHORT, "long": _ki.LONG, "given": _ki.GIVEN}


def _path(path: str) -> int:
    return _PATHS[choice(path, "path", tuple(_PATHS))]


# -- functional layer: unit quaternion arrays in, arrays out ---------------------------


def _pairwise(fn: Any, loop: Any, a: np.ndarray, b: np.ndarray, t: np.ndarray, code: int, what: str = "") -> np.ndarray:
    return _map(
        lambda *v: fn(*v, code),
        lambda a_, b_, t_, out: loop(a_, b_, t_, out, code),
        [(a, 1), (b, 1), (t, 0)],
        [(4,)],
        what,
        status=bool(what),
    )[0]


def quat_slerp(a: np.ndarray, b: np.ndarray, t: np.ndarray, path: str = "short") -> np.ndarray:
    """``a (a^-1 b)^t`` for unit quaternions ``a, b (..., 4)`` and ``t (...)``, broadcasting."""
    return _pairwise(_ki.slerp, _ki.slerp_rows, a, b, t, _path(path))


def quat_lerp(a: np.ndarray, b: np.ndarray, t: np.ndarray, path: str = "short") -> np.ndarray:
    """``a + t (b - a)`` (not normalised), ``b``'s sign chosen by ``path``, broadcasting."""
    return _pairwise(_ki.lerp, _ki.lerp_rows, a, b, t, _path(path))


def quat_nlerp(a: np.ndarray, b: np.ndarray, t: np.ndarray, path: str = "short") -> np.ndarray:
    """:func:`quat_lerp` normalised; ValueError where it passes through zero."""
    return _pairwise(_ki.nlerp, _ki.nlerp_rows, a, b, t, _path(path), "nlerp between opposite quaternions")


def quat_power(q: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``q^t`` along the principal (at most pi) arc: slerp from the identity to ``q``."""
    one = np.array([1.0, 0.0, 0.0, 0.0], dtype=q.dtype)
    return _pairwise(_ki.slerp, _ki.slerp_rows, one, q, t, _ki.SHORT)


# -- validation ------------------------------------------------------------------------------


def _quats(x: Any, name: str) -> tuple[np.ndarray, bool]:
    """Quaternions of ``x`` (a Rotation or unit quaternions ``(..., 4)``); whether a Rotation."""
    if isinstance(x, Rotation):
        return x._q, True
    return asarray(x, (4,), name), False


def _finite(t: Any, name: str) -> np.ndarray:
    a = asarray(t, (), name)
    bad = ~np.isfinite(a)
    if np.any(bad):
        idx = np.argwhere(np.atleast_1d(bad))[0]
        where = f" at index {tuple(int(i) for i in idx)}" if a.ndim else ""
        raise ValueError(f"expected finite {name}, got {np.atleast_1d(a)[tuple(idx)]}{where}")
    return a


def _pair(a: Any, b: Any, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    qa, ra = _quats(a, "start quaternions")
    qb, rb = _quats(b, "end quaternions")
    if ra != rb:
        raise TypeError("expected both ends as Rotation or both as quaternion arrays, got one of each")
    return qa, qb, _finite(t, "interpolation parameters t"), ra


# -- pairwise interpolation -----------------------------------------------------------------


def lerp(a: Rotation | ArrayLike, b: Rotation | ArrayLike, t: ArrayLike, *, path: Path = "short") -> NDArray[np.floating]:
    """Linear interpolation ``a + t (b - a)`` of quaternions (the result is not unit).

    Parameters
    ----------
    a, b : Rotation or array_like, shape (..., 4)
        The ends, as rotations or as unit quaternions ``(w, x, y, z)``.
    t : array_like, shape (...)
        Interpolation parameters; 0 gives ``a``, 1 gives ``b`` (or ``-b``, see ``path``).
        The batch shapes of ``a``, ``b`` and ``t`` broadcast.
    path : {"short", "long", "given"}
        Which sign of ``b`` to use (module docstring).

    Returns
    -------
    ndarray, shape (..., 4)
        Quaternions, always an array: they are rotations only after normalising (:func:`nlerp`).
    """
    qa, qb, tt, _ = _pair(a, b, t)
    return quat_lerp(qa, qb, tt, path)


def nlerp(a: Rotation | ArrayLike, b: Rotation | ArrayLike, t: ArrayLike, *, path: Path = "short") -> Any:
    """Normalised :func:`lerp`: cheap, on the slerp arc but not at constant speed.

    Same parameters as :func:`lerp`. Returns a Rotation for Rotation ends, else unit
    quaternions ``(..., 4)``. ValueError where the lerp passes through zero (opposite
    quaternions at ``t = 1/2``, only possible with ``path="long"`` or ``"given"``).
    """
    qa, qb, tt, rot = _pair(a, b, t)
    q = quat_nlerp(qa, qb, tt, path)
    return _wrap(q) if rot else q


def slerp(a: Rotation | ArrayLike, b: Rotation | ArrayLike, t: ArrayLike, *, path: Path = "short") -> Any:
    """Spherical linear interpolation ``a (a^-1 b)^t`` (Shoemake 1985), exact.

    Parameters
    ----------
    a, b : Rotation or array_like, shape (..., 4)
        The ends, as rotations or as unit quaternions ``(w, x, y, z)``.
    t : array_like, shape (...)
        Fractions of the way from ``a`` to ``b``, at constant angular speed; values
        outside [0, 1] extrapolate along the same great circle. Must be finite.
        The batch shapes of ``a``, ``b`` and ``t`` broadcast.
    path : {"short", "long", "given"}
        Which of the two arcs between the orientations to follow (module docstring).
        With ``"short"``, ``q`` and ``-q`` are the same orientation and give no motion.

    Returns
    -------
    Rotation or ndarray, shape (..., 4)
        A Rotation for Rotation ends, else unit quaternions.

    Examples
    --------
    Interpolating Euler angles component by component follows a path that depends on
    the sequence the angles are in; slerp follows the one geodesic whatever
    representation the ends came in:

    >>> from orientation import Rotation, slerp
    >>> a = Rotation.from_rotvec([0.3, -1.2, 0.4])
    >>> b = Rotation.from_rotvec([-0.9, 0.5, 1.1])
    >>> def euler_mid(seq):
    ...     return Rotation.from_euler(seq, (a.as_euler(seq) + b.as_euler(seq)) / 2)
    >>> round(float(euler_mid("xyz").angle_to(euler_mid("zyx"))), 3)
    0.457
    >>> ends = [Rotation.from_euler("zyx", r.as_euler("zyx")) for r in (a, b)]
    >>> bool(slerp(*ends, 0.5).angle_to(slerp(a, b, 0.5)) < 1e-15)
    True
    """
    qa, qb, tt, rot = _pair(a, b, t)
    q = quat_slerp(qa, qb, tt, path)
    return _wrap(q) if rot else q


def sign_continuous(quat: Any, axis: int = 0) -> Any:
    """The same rotations with signs chosen so each quaternion's dot with its predecessor along
    ``axis`` is non-negative (the first keeps its sign).

    Parameters
    ----------
    quat : Rotation or array_like, shape (..., 4)
    axis : int
        The batch axis along which the sequence runs.

    Returns
    -------
    Rotation or ndarray, shape (..., 4)
        Of the same type as ``quat``.
    """
    q, rot = _quats(quat, "quaternions")
    if q.ndim < 2:
        return quat
    ax = axis % (q.ndim - 1)
    q = np.moveaxis(q, ax, 0)
    flip = np.sum(q[1:] * q[:-1], axis=-1) < 0.0
    odd = np.concatenate([np.zeros((1,) + flip.shape[1:], dtype=bool), np.cumsum(flip, axis=0) % 2 == 1])
    out = np.moveaxis(np.where(odd[..., None], -q, q), 0, ax)
    return _wrap(out) if rot else out


# -- key-frame interpolators -------------------------------------------------------------------


class _Keys:
    """Validated key times ``(n,)`` and sign-continuous key quaternions ``(n, 4)``."""

    times: NDArray[np.float64]
    quats: NDArray[np.float64]

    def __init__(self, times: ArrayLike, rotations: Rotation) -> None:
        if not isinstance(rotations, Rotation):
            raise TypeError(f"expected rotations as a Rotation of shape (n,), got {type(rotations).__name__}")
        if rotations.ndim != 1:
            raise ValueError(f"expected rotations of shape (n,), got shape {rotations.shape}")
        t = np.asarray(_finite(times, "key times"), dtype=np.float64)
        if t.ndim != 1:
            raise ValueError(f"expected key times of shape (n,), got {t.shape}")
        if len(t) < 2:
            raise ValueError(f"expected at least two keys, got {len(t)}")
        if len(t) != len(rotations):
            raise ValueError(f"expected as many key times as rotations, got {len(t)} times and {len(rotations)} rotations")
        dt = np.diff(t)
        if np.any(dt <= 0):
            i = int(np.argmax(dt <= 0))
            raise ValueError(f"expected strictly increasing key times, got times[{i + 1}] = {t[i + 1]} after times[{i}] = {t[i]}")
        self.times = t
        self.quats = np.ascontiguousarray(sign_continuous(rotations._q.astype(np.float64)))

    def queries(self, times: ArrayLike) -> tuple[NDArray[np.float64], tuple[int, ...]]:
        """Query times as a contiguous float64 ``(m,)`` array, and their shape."""
        t = np.asarray(_finite(times, "times"), dtype=np.float64)
        lo, hi = self.times[0], self.times[-1]
        outside = (t < lo) | (t > hi)
        if np.any(outside):
            i = int(np.argmax(outside.ravel()))
            raise ValueError(f"expected times within the key times [{lo}, {hi}], got {t.ravel()[i]} at index {i}")
        return np.ascontiguousarray(t.ravel()), t.shape

    def evaluate(self, loop: Any, controls: np.ndarray, times: ArrayLike) -> Rotation:
        """The rotations ``loop(quats, controls, key times, query times, out)`` fills."""
        t, shape = self.queries(times)
        out = np.empty((len(t), 4))
        loop(self.quats, controls, self.times, t, out)
        return _wrap(out.reshape(shape + (4,)))


class Slerp:
    """Piecewise slerp through key rotations at increasing times (like scipy's ``Slerp``).

    Parameters
    ----------
    times : array_like, shape (n,)
        Strictly increasing key times, ``n >= 2``; spacing may be uneven.
    rotations : Rotation, shape (n,)
        The key orientations. Each segment follows the short arc between its keys.

    Calling the interpolator at times ``(...)`` within ``[times[0], times[-1]]`` gives a
    Rotation of shape ``(...)``; the angular velocity is constant on each segment.
    """

    def __init__(self, times: ArrayLike, rotations: Rotation) -> None:
        self._keys = _Keys(times, rotations)
        q = self._keys.quats
        self._arcs = np.empty((len(q) - 1, 4))
        _ki.arcs_rows(q, self._arcs)

    @property
    def times(self) -> NDArray[np.float64]:
        return self._keys.times

    def __call__(self, times: ArrayLike) -> Rotation:
        return self._keys.evaluate(_ki.slerp_keys_rows, self._arcs, times)


class Squad:
    """Shoemake's spherical quadrangle interpolation through key rotations.

    ``squad(q_k, q_k+1, s_k, s_k+1; u) = slerp(slerp(q_k, q_k+1; u), slerp(s_k, s_k+1; u);
    2u(1 - u))`` with ``u`` the fraction of the segment elapsed and inner control points
    ``s_k = q_k exp(-(log(q_k^-1 q_k+1) + log(q_k^-1 q_k-1)) / 4)`` (Shoemake 1987), the end
    keys being their own control points. The curve passes through the keys with a
    continuous tangent direction; the control points are those for evenly spaced keys, so
    with uneven times the angular speed jumps at the keys (use :class:`RotationSpline`
    for a C2 curve).

    Parameters
    ----------
    times : array_like, shape (n,)
        Strictly increasing key times, ``n >= 2``.
    rotations : Rotation, shape (n,)
        The key orientations (made sign-continuous before use).
    """

    def __init__(self, times: ArrayLike, rotations: Rotation) -> None:
        self._keys = _Keys(times, rotations)
        self._controls = np.empty_like(self._keys.quats)
        _ki.squad_controls_rows(self._keys.quats, self._controls)

    @property
    def times(self) -> NDArray[np.float64]:
        return self._keys.times

    def __call__(self, times: ArrayLike) -> Rotation:
        return self._keys.evaluate(_ki.squad_keys_rows, self._controls, times)


class RotationSpline:
    """Cubic spline through key rotations with continuous angular velocity and acceleration.

    On segment ``k`` the rotation is ``q_k exp(r(tau))`` with ``r`` a cubic in the rotation
    vector, ``tau = t - times[k]``. The angular rates at the inner keys are solved for so
    that the angular acceleration is continuous there; at the end keys they are those of
    the end segments' constant-rate arcs. This is the construction of scipy's
    ``RotationSpline`` ("Smooth attitude interpolation", see the module docstring), built
    on the right Jacobian of SO(3) and its inverse, so the curves agree with scipy's.

    Parameters
    ----------
    times : array_like, shape (n,)
        Strictly increasing key times, ``n >= 2``.
    rotations : Rotation, shape (n,)
        The key orientations.
    """

    _TOL = 1e-14
    _MAX_ITER = 100

    def __init__(self, times: ArrayLike, rotations: Rotation) -> None:
        self._keys = _Keys(times, rotations)
        q, t = self._keys.quats, self._keys.times
        arcs = np.empty((len(q) - 1, 4))
        _ki.arcs_rows(q, arcs)
        rv = 2.0 * arcs[:, :1] * arcs[:, 1:]
        dt = np.diff(t)
        m = len(dt)
        rates, rdot = np.empty((m + 1, 3)), np.empty((m, 3))
        _ki.spline_rates(rv, dt, np.empty((m, 3, 3)), np.empty((m, 3, 3)), rates, rdot, self._TOL, self._MAX_ITER)
        d = dt[:, None]
        w = rates[:-1]
        self._coeff = np.ascontiguousarray(
            np.hstack([(-2.0 * rv + d * w + d * rdot) / d**3, (3.0 * rv - 2.0 * d * w - d * rdot) / d**2, w])
        )

    @property
    def times(self) -> NDArray[np.float64]:
        return self._keys.times

    def __call__(self, times: ArrayLike, order: int = 0) -> Any:
        """Rotations (``order=0``), or body-frame angular velocities (1) or accelerations (2).

        Parameters
        ----------
        times : array_like, shape (...)
            Within ``[times[0], times[-1]]``.
        order : {0, 1, 2}

        Returns
        -------
        Rotation, shape (...), or ndarray, shape (..., 3)
            Rates are in the body frame (``q' = q (0, w) / 2``), in rad per time unit.
        """
        if order not in (0, 1, 2):
            raise ValueError(f"expected order 0 (rotations), 1 (angular velocity) or 2 (angular acceleration), got {order!r}")
        t, shape = self._keys.queries(times)
        out = np.empty((len(t), 4 if order == 0 else 3))
        _ki.spline_keys_rows(self._keys.quats, self._coeff, self._keys.times, t, order, out)
        if order == 0:
            return _wrap(out.reshape(shape + (4,)))
        return out.reshape(shape + (3,))
