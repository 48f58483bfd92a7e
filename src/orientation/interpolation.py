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

The functions and classes here validate, take a Rotation or arrays, and call
:mod:`orientation.functional.interpolation` (arrays only; its ``quat_slerp``,
``quat_lerp``, ``quat_nlerp`` and ``quat_power`` are also here), which cites the sources.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _arrays as A
from . import functional as F
from ._backend import asarray_like, check, is_lazy, namespace, torch_tracing
from ._validate import as_array, finite
from .functional.interpolation import Path, quat_lerp, quat_nlerp, quat_power, quat_slerp
from .rotation import Rotation, _wrap

__all__ = [
    "lerp", "nlerp", "slerp", "sign_continuous", "Slerp", "Squad", "RotationSpline",
    "quat_lerp", "quat_nlerp", "quat_slerp", "quat_power",
]  # fmt: skip

# -- validation ------------------------------------------------------------------------------


def _quats(x: Any, name: str) -> tuple[np.ndarray, bool]:
    """Quaternions of ``x`` (a Rotation or unit quaternions ``(..., 4)``); whether a Rotation."""
    if isinstance(x, Rotation):
        return x._q, True
    return as_array(x, (4,), name), False


def _pair(a: Any, b: Any, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    qa, ra = _quats(a, "start quaternions")
    qb, rb = _quats(b, "end quaternions")
    if ra != rb:
        raise TypeError("expected both ends as Rotation or both as quaternion arrays, got one of each")
    return qa, qb, finite(t, "interpolation parameters t"), ra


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
    out = F.sign_continuous(q, axis)
    return _wrap(out) if rot else out


# -- key-frame interpolators -------------------------------------------------------------------


def _nan_where(bad: Any, t: Any) -> Any:
    """Times ``t`` with NaN where ``bad`` holds (it broadcasts), for traced input: eager
    input has raised already, traced input cannot, and NaN times give NaN rotations."""
    if not (is_lazy(t) or is_lazy(bad)):
        return t
    xp = namespace(t, bad)
    return xp.where(bad, xp.full_like(t, float("nan")), t)


def key_times(times: ArrayLike, n: int, what: str, keys: Any = None) -> NDArray[np.float64]:
    """Key times as float64 ``(n,)``, checked: finite, at least two, one per key (``n``
    keys, called ``what`` in messages), strictly increasing. Arrays of another
    array-API library stay in it (their checks read single booleans only); so do the
    times of tensor ``keys`` traced by ``torch.compile``, which cannot read numpy ones."""
    if not A.foreign(times) and A.foreign(keys) and torch_tracing():
        xp = namespace(keys)
        times = xp.as_tensor(times, dtype=xp.float64, device=keys.device)
    if A.foreign(times):
        t = finite(times, "key times")
        _key_count(tuple(t.shape), n, what)
        bad = t[1:] <= t[:-1]
        check(t, bad, lambda i: f"expected strictly increasing key times, got times[{i[0] + 1}] = {float(t[i[0] + 1])} "
                                f"after times[{i[0]}] = {float(t[i[0]])}")  # fmt: skip
        return _nan_where(namespace(t).any(bad), t)
    t = np.asarray(finite(times, "key times"), dtype=np.float64)
    _key_count(t.shape, n, what)
    with np.errstate(over="ignore"):  # an interval beyond the float range is positive all the same
        dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0))
        raise ValueError(f"expected strictly increasing key times, got times[{i + 1}] = {t[i + 1]} after times[{i}] = {t[i]}")
    return t


def _key_count(shape: tuple[int, ...], n: int, what: str) -> None:
    """ValueError unless key times of ``shape`` are ``(n,)`` with ``n >= 2``."""
    if len(shape) != 1:
        raise ValueError(f"expected key times of shape (n,), got {shape}")
    if shape[0] < 2:
        raise ValueError(f"expected at least two keys, got {shape[0]}")
    if shape[0] != n:
        raise ValueError(f"expected as many key times as {what}, got {shape[0]} times and {n} {what}")


class _Keys:
    """Validated key times ``(n,)`` and sign-continuous key quaternions ``(n, 4)``."""

    times: NDArray[np.float64]
    quats: NDArray[np.float64]

    def __init__(self, times: ArrayLike, rotations: Rotation) -> None:
        if not isinstance(rotations, Rotation):
            raise TypeError(f"expected rotations as a Rotation of shape (n,), got {type(rotations).__name__}")
        if rotations.ndim != 1:
            raise ValueError(f"expected rotations of shape (n,), got shape {rotations.shape}")
        self.times = key_times(times, len(rotations), "rotations", rotations._q)
        self.quats = F.key_quats(rotations._q)

    def queries(self, times: ArrayLike) -> NDArray[np.float64]:
        """Query times checked to lie within the key times (:func:`query_times`)."""
        return query_times(times, self.times, self.quats)


def query_times(times: ArrayLike, keys: Any, ref: Any, extrapolate: bool = False, hint: str = "") -> Any:
    """Query times as a float64 array, checked to lie within the key times ``keys`` unless
    ``extrapolate`` (``hint`` ends the message). Arrays of another array-API library, or
    queries of keys (``keys``, or the key data ``ref``) held in one, stay there: their
    check reads one boolean, and traced ones get NaN where outside."""
    if A.foreign(times) or A.foreign(keys) or A.foreign(ref):
        t = finite(times, "times")
        if not A.foreign(t):  # numpy queries of keys held in another library join it
            like = ref if A.foreign(ref) else keys
            t = asarray_like(namespace(like), np.asarray(t, dtype=np.float64), like)
        if extrapolate:
            return t
        lo, hi = keys[0], keys[-1]
        lo, hi = (lo, hi) if A.foreign(lo) else (float(lo), float(hi))
        outside = (t < lo) | (t > hi)
        flat = namespace(t).reshape(t, (-1,))
        check(outside, namespace(t).reshape(outside, (-1,)), lambda i: f"expected times within the key times "
              f"[{float(lo)}, {float(hi)}], got {float(flat[i[0]])} at index {i[0]}{hint}")  # fmt: skip
        return _nan_where(outside, t)
    t = np.asarray(finite(times, "times"), dtype=np.float64)
    if extrapolate:
        return t
    lo, hi = keys[0], keys[-1]
    if t.ndim == 0 and lo <= t.item() <= hi:
        return t  # one query: no reduction
    outside = (t < lo) | (t > hi)
    if np.any(outside):
        i = int(np.argmax(outside.ravel()))
        raise ValueError(f"expected times within the key times [{lo}, {hi}], got {t.ravel()[i]} at index {i}{hint}")
    return t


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
        self._arcs = F.slerp_arcs(self._keys.quats)

    @property
    def times(self) -> NDArray[np.float64]:
        return self._keys.times

    def __call__(self, times: ArrayLike) -> Rotation:
        k = self._keys
        return _wrap(F.slerp_keys(k.quats, self._arcs, k.times, k.queries(times)))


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
        self._controls = F.squad_controls(self._keys.quats)

    @property
    def times(self) -> NDArray[np.float64]:
        return self._keys.times

    def __call__(self, times: ArrayLike) -> Rotation:
        k = self._keys
        return _wrap(F.squad_keys(k.quats, self._controls, k.times, k.queries(times)))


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
        Strictly increasing key times, ``n >= 2``, of any spacing: the spline is computed
        in a time unit where the key intervals are moderate (scaled exactly, by a power of
        two), so its curve does not depend on the unit of the times. Intervals differing
        by more than a factor ``2^640``, or keys too unevenly spaced for the angles
        between them (the rates' iteration diverges), are a ValueError.
    rotations : Rotation, shape (n,)
        The key orientations.
    """

    def __init__(self, times: ArrayLike, rotations: Rotation) -> None:
        self._keys = _Keys(times, rotations)
        t = self._keys.times
        # computed in a time unit where the key intervals are moderate (the same curve)
        self._exponent = F.spline_time_exponent(t)
        self._times = F.spline_times(t, self._exponent)
        self._coeff = F.spline_coefficients(self._keys.quats, self._times)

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
        return self._at(self._keys.queries(times), order)

    def _at(self, t: NDArray[np.float64], order: int) -> Any:
        """:meth:`__call__` at float64 times ``t``, unchecked (outside the key times the end
        segments extrapolate)."""
        out = F.spline_keys(self._keys.quats, self._coeff, self._times, t, order, self._exponent)
        return _wrap(out) if order == 0 else out
