"""scipy's ``Rotation``, ``Slerp`` and ``RotationSpline`` over orientation's layers, for
:mod:`orientation.scipy` (which documents the drop-in); ``_scipy_rigid`` builds
``RigidTransform`` on them."""

from __future__ import annotations

import ast
import inspect
import math
import operator
import os
import re
import warnings
from collections.abc import Iterable, Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _arrays as A
from . import functional as _F
from . import interpolation as _interp
from . import statistics as _statistics
from ._backend import asarray_like, foreign, is_lazy, namespace
from .functional import RAD_PER_DEG
from .rotation import Rotation as _Rotation
from .rotation import _wrap
from .xp.interpolation import take

__all__ = ["Rotation", "Slerp", "RotationSpline"]

_F64 = np.dtype(np.float64)
_XYZW = np.array([1, 2, 3, 0])
_WXYZ = np.array([3, 0, 1, 2])
_KIND = {"e": "extrinsic", "extrinsic": "extrinsic", "i": "intrinsic", "intrinsic": "intrinsic"}


def _davenport_kind(order: Any) -> str:
    """scipy's Davenport ``order`` ("e"/"extrinsic", "i"/"intrinsic") in words, with its errors."""
    if not isinstance(order, str):
        raise TypeError(f"expected order as a string, got {type(order).__name__}")
    if order not in _KIND:
        raise ValueError(
            "order should be 'e'/'extrinsic' for extrinsic sequences or 'i'/'intrinsic' for intrinsic "
            f"sequences, got {order}"
        )
    return _KIND[order]


# scipy reads SCIPY_ARRAY_API once, when it is imported, and any non-empty value ("0"
# included) turns its array-API mode on (scipy._lib._array_api_override); the drop-in reads
# it the same way when it is imported
ARRAY_API = bool(os.environ.get("SCIPY_ARRAY_API", False))


def _library(x: Any) -> str:
    """The array library of ``x`` in words (``torch.Tensor`` for its subclasses too,
    ``numpy.ndarray``, ...)."""
    t = type(x)
    if any(c.__module__.startswith("torch") for c in t.__mro__[:-1]):
        return "torch.Tensor"
    return f"{t.__module__.split('.')[0]}.{t.__name__}"


def _xp_arg(x: Any, name: str, tail: int) -> Any:
    """Another library's array ``x`` kept in its library (array-API mode): real floating
    dtypes as they are, integers and booleans in the library's default float, as scipy's."""
    xp = namespace(x)
    kind = str(x.dtype)
    if "complex" in kind or not any(k in kind for k in ("float", "int", "bool")):
        raise ValueError(f"expected `{name}` as an array of real numbers, got a {_library(x)} of dtype {x.dtype}")
    if "float" not in kind:
        x = xp.asarray(x, dtype=xp.asarray(1.0).dtype)
    if tail and (x.ndim == 0 or x.shape[-1] != tail):
        raise ValueError(f"Expected `{name}` to have shape (..., {tail}), got {tuple(x.shape)}.")
    return x


def _one_library(what: str, *arrays: Any) -> None:
    """TypeError unless ``arrays`` (array-API mode) all come from one array library."""
    libs = {_library(a) for a in arrays}
    if len(libs) > 1:
        raise TypeError(f"expected the arrays of {what} from one array library, got {' and '.join(sorted(libs))}")


def _f64(x: Any, name: str, tail: int) -> np.ndarray:
    """``x`` as float64 with ``tail`` as its last axis length (0: any shape); ValueError
    otherwise. Another library's array stays in its library with SCIPY_ARRAY_API set, and
    becomes a numpy array without it (scipy's default)."""
    if type(x) is not np.ndarray and foreign(x):
        if ARRAY_API:
            return _xp_arg(x, name, tail)
        x = np.asarray(x)
    if type(x) is not np.ndarray or x.dtype != _F64:
        expected = f"expected `{name}` as an array of real numbers"
        try:
            x = np.asarray(x)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{expected}, got a ragged sequence ({exc})") from None
        if x.dtype.kind not in "biufUSO":
            raise ValueError(f"{expected}, got an array of dtype {x.dtype}")
        try:
            x = x.astype(_F64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{expected}: {exc}") from None
    if tail and (x.ndim == 0 or x.shape[-1] != tail):
        raise ValueError(f"Expected `{name}` to have shape (..., {tail}), got {x.shape}.")
    return x


_AT_INDEX = re.compile(r" at index (\d+|\([\d, ]*\))")


def _flat_index(message: str, batch: tuple[int, ...]) -> int:
    """The flat index (scipy's "matrix 3") of the item an orientation message names."""
    found = _AT_INDEX.search(message)
    if not found:
        return 0
    index = ast.literal_eval(found.group(1))
    return int(np.ravel_multi_index(index, batch)) if isinstance(index, tuple) else int(index)


def _scipy_error(exc: ValueError, batch: tuple[int, ...]) -> ValueError:
    """orientation's ValueError ``exc`` about an item of a batch of shape ``batch``, with
    scipy's phrase for that failure in front (code and tests match on it)."""
    text = str(exc)
    if "is a reflection" in text or "is singular" in text:
        return ValueError(
            "Non-positive determinant (left-handed or null coordinate frame) in rotation matrix "
            f"{_flat_index(text, batch)}: {text}"
        )
    if "does not have the last row" in text:
        return ValueError(
            f"Expected last row of transformation matrix {_flat_index(text, batch)} to be exactly [0, 0, 0, 1]: {text}"
        )
    if "quaternion" in text and " is zero" in text:
        return ValueError(f"Found zero norm quaternions in `quat`: {text}")
    return exc


def _orthogonal_axes(call: Any) -> Any:
    """``call()``, orientation's refusal of Davenport axes that are not orthogonal given
    scipy's words first."""
    try:
        return call()
    except ValueError as exc:
        if "orthogonal" not in str(exc):
            raise
        raise ValueError(f"Consecutive axes must be orthogonal: {exc}") from None


def _scipy_sign(q: np.ndarray) -> np.ndarray:
    """The quaternions ``q`` (scalar-first) or their negatives, with the sign scipy's
    ``from_matrix`` gives; scipy's ``align_vectors`` and everything its ``RigidTransform``
    hands out go through its ``from_matrix``."""
    return _F.quat_largest_positive(q)


def _rotation_count(num: Any) -> int:
    """``num`` as scipy's Rotation reads it: a number (``2.0`` and ``2.5`` are 2), not a string."""
    if isinstance(num, str | bytes):
        raise TypeError(f"Argument 'num' has incorrect type (expected int, got {type(num).__name__})")
    return int(num)


def _scipy_shape(num: Any, shape: Any, count: Any = _rotation_count) -> tuple[int, ...]:
    """A batch shape from scipy's ``num`` / ``shape`` arguments, with scipy's rules and words
    (``count`` reads ``num``: Rotation's takes ``2.0``; RigidTransform's, ``operator.index``,
    does not)."""
    if num is not None and shape is not None:
        raise ValueError(f"Only one of `num` {'or' if count is _rotation_count else 'and'} `shape` can be specified.")
    if num is None and shape is None:
        return ()
    if shape is None:
        dims: tuple[int, ...] = (count(num),)
    elif isinstance(shape, tuple):
        dims = tuple(map(operator.index, shape))
    elif hasattr(shape, "__index__") and not isinstance(shape, bool):
        dims = (operator.index(shape),)
    else:
        raise ValueError("`shape` must be an int or a tuple of ints or None.")
    if any(d < 0 for d in dims):
        raise ValueError("negative dimensions are not allowed")
    return dims


def _wxyz(q: Any) -> Any:
    """Scalar-last quaternions ``(..., 4)`` scalar-first, as they are (not normalised)."""
    return q[..., _WXYZ] if type(q) is np.ndarray else A.concat([q[..., 3:], q[..., :3]], -1)


def _identity_like(q: Any) -> Any:
    """Identity quaternions of ``q``'s shape, library and dtype."""
    if type(q) is np.ndarray:
        return np.broadcast_to(np.array([1.0, 0.0, 0.0, 0.0]), q.shape).copy()
    return namespace(q).broadcast_to(A.like([1.0, 0.0, 0.0, 0.0], q), tuple(q.shape)) * 1.0


def _join(q: Any, x: Any) -> Any:
    """``x`` (times, vectors) in the library of the stored quaternions ``q``, as scipy puts
    it: numpy input joins another library's rotations in their dtype, another library's
    input to numpy rotations becomes a numpy array."""
    if foreign(q):
        if not foreign(x):
            return A.like(x, q)
        _one_library("rotations and their arguments", q, x)
        return x
    return np.asarray(x, _F64) if foreign(x) else x


def _first_false(cond: Any) -> bool:
    """Whether any of ``cond`` is False (read from the device for another library's
    array); False for a traced one (``jax.jit``, ``torch.compile``), whose values cannot
    be read: as scipy's checks, those of the drop-in are skipped there (the functional
    layer gives NaN for invalid traced input)."""
    if type(cond) is np.ndarray:
        return not np.all(cond)
    return not is_lazy(cond) and not bool(namespace(cond).all(cond))


def _new(q: np.ndarray) -> Rotation:
    """A drop-in rotation around unit scalar-first quaternions (not copied or checked)."""
    rot = object.__new__(Rotation)
    rot._r = _wrap(q)
    return rot


def _from_xyzw(q: np.ndarray) -> np.ndarray:
    return _F.quat_normalize(q, scalar_first=False)


def _quat_arg(quat: Any, scalar_first: bool) -> np.ndarray:
    q = _f64(quat, "quat", 4)
    try:
        return _F.quat_normalize(q) if scalar_first else _from_xyzw(q)
    except ValueError as exc:
        raise _scipy_error(exc, q.shape[:-1]) from None


def _scipy_angles(angles: Any) -> np.ndarray:
    """Angles ``(..., n)`` the way scipy reads them: a scalar is one angle, and ``(n,)`` is single."""
    a = _f64(angles, "angles", 0)
    return a[None] if a.ndim == 0 else a


def _scipy_seq(seq: Any, n_axes: int | None = None) -> str:
    """An Euler sequence checked by scipy's rules, in scipy's words (TypeError for a non-string)."""
    if not isinstance(seq, str):
        raise TypeError(f"expected the Euler sequence as a string such as 'xyz', got {seq!r}")
    if n_axes is not None and len(seq) != n_axes:
        raise ValueError(f"Expected {n_axes} axes, got {seq}.")
    if not 1 <= len(seq) <= 3:
        raise ValueError(f"Expected axis specification to be a non-empty string of upto 3 characters, got {seq}")
    if not (set(seq) <= set("xyz") or set(seq) <= set("XYZ")):
        raise ValueError(f"Expected axes from `seq` to be from ['x', 'y', 'z'] or ['X', 'Y', 'Z'], got {seq}")
    if any(a == b for a, b in zip(seq, seq[1:])):
        raise ValueError(f"Expected consecutive axes to be different, got {seq}")
    return seq


def _per_axes_set(axes: np.ndarray, width: int, fn: Any) -> np.ndarray:
    """``fn(axes_set (n, 3), rows)`` ``(len(rows), width)`` for each distinct set of axes
    among ``axes`` ``(M, n, 3)``, gathered into ``(M, width)``: batched Davenport axes go
    to the functional layer one set at a time."""
    sets, inverse = np.unique(axes.reshape(len(axes), -1), axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    out = np.empty((len(axes), width))
    for g in range(len(sets)):
        rows = np.flatnonzero(inverse == g)
        out[rows] = fn(sets[g].reshape(axes.shape[1:]), rows)
    return out


def _davenport_quat(unit: Any, kind: str, a: Any, degrees: bool) -> Any:
    """Quaternions ``(..., 4)`` of angles ``a`` ``(..., n)`` about ``n`` (1 to 3) unit axes
    ``(n, 3)`` (or, of another library than numpy, ``(..., n, 3)`` broadcasting with ``a``)."""
    n = unit.shape[-2]
    if n == 1:
        return _F.quat_from_axis_angle(unit[..., 0, :], a[..., 0] * RAD_PER_DEG if degrees else a[..., 0])
    if n == 2:
        # a third rotation about the first axis by 0 makes it a three-axis sequence
        unit = A.concat([unit, unit[..., :1, :]], -2)
        a = A.concat([a, A.zeros(a, tuple(a.shape[:-1]) + (1,))], -1)
    return _F.quat_from_davenport(unit, kind, a, degrees=degrees)


def _broadcast(a: Any, shape: tuple[int, ...]) -> Any:
    """``a`` broadcast to ``shape`` (a view), in its library."""
    return namespace(a).broadcast_to(a, shape)


def _legacy_random_state(seed: Any) -> Any:
    """scipy's ``check_random_state``: the generator behind ``random_state=`` and a positional ``rng``."""
    if seed is None or seed is np.random:
        return np.random.mtrand._rand
    if isinstance(seed, np.random.RandomState | np.random.Generator):
        return seed
    return np.random.RandomState(seed)


def _random_signature(
    num: int | None = None, rng: np.random.Generator | None = None, *, shape: tuple[int, ...] | None = None,
    random_state: Any = None,
) -> Rotation:
    raise NotImplementedError


_RANDOM = inspect.signature(_random_signature)


class Rotation:
    """Rotations in 3 dimensions, with the API of ``scipy.spatial.transform.Rotation`` 1.17.

    Parameters
    ----------
    quat : array_like, shape (..., 4)
        Quaternions ``(x, y, z, w)``, or ``(w, x, y, z)`` with ``scalar_first=True``.
    normalize, copy : bool
        Accepted for compatibility: the quaternions are always normalised into a new array.
    scalar_first : bool
        Whether the scalar part comes first.
    """

    __slots__ = ("_r", "__weakref__", "__dict__")  # __dict__: attributes may be set, as on scipy's
    _r: _Rotation

    def __init__(self, quat: ArrayLike, normalize: bool = True, copy: bool = True, scalar_first: bool = False):
        self._r = _wrap(_quat_arg(quat, scalar_first))

    # -- construction ---------------------------------------------------------------------

    @staticmethod
    def from_quat(quat: ArrayLike, *, scalar_first: bool = False) -> Rotation:
        """Rotations from quaternions ``(..., 4)``, normalised; zero or non-finite ones raise ValueError."""
        return _new(_quat_arg(quat, scalar_first))

    @staticmethod
    def from_matrix(matrix: ArrayLike, *, assume_valid: bool = False) -> Rotation:
        """Rotations nearest (Frobenius norm) to matrices ``(..., 3, 3)`` with positive determinant.

        ``assume_valid`` is accepted for compatibility; valid matrices give the same result either way.
        """
        m = _f64(matrix, "matrix", 0)
        if m.ndim < 2 or m.shape[-2:] != (3, 3):
            raise ValueError(f"Expected `matrix` to have shape (..., 3, 3), got {m.shape}")
        try:
            q = _F.quat_from_matrix(m)[0]
        except ValueError as exc:
            raise _scipy_error(exc, m.shape[:-2]) from None
        return _new(_scipy_sign(q))

    @staticmethod
    def from_rotvec(rotvec: ArrayLike, degrees: bool = False) -> Rotation:
        """Rotations from rotation vectors ``(..., 3)`` (axis times angle)."""
        v = _f64(rotvec, "rot_vec", 3)
        return _new(_F.quat_from_rotvec(v * RAD_PER_DEG if degrees else v))

    @staticmethod
    def from_mrp(mrp: ArrayLike) -> Rotation:
        """Rotations from modified Rodrigues parameters ``(..., 3)``."""
        return _new(_F.quat_from_mrp(_f64(mrp, "mrp", 3)))

    @staticmethod
    def from_euler(seq: str, angles: ArrayLike, degrees: bool = False) -> Rotation:
        """Rotations from Euler angles ``(..., n)`` about the ``n`` (1 to 3) axes of ``seq``.

        ``seq`` is scipy's string: UPPER CASE intrinsic, lower case extrinsic. A scalar angle
        is allowed for one axis; angles of shape ``(n,)`` give a single rotation.
        """
        n = len(_scipy_seq(seq))
        a = _scipy_angles(angles)
        if a.shape[-1] != n:
            raise ValueError(
                "Expected last dimension of `angles` to match number of sequence axes specified, got "
                f"{a.shape[-1]} (angles of shape {a.shape} for the {n} axes of {seq!r})."
            )
        return _new(_F.quat_from_euler(seq, a[..., 0] if n == 1 else a, degrees=degrees))

    @staticmethod
    def from_davenport(axes: ArrayLike, order: str, angles: ArrayLike | float, degrees: bool = False) -> Rotation:
        """Rotations by ``angles`` ``(..., n)`` about ``n`` (1 to 3) axes ``(..., n, 3)``, each
        orthogonal to the next; ``order`` is "e"/"extrinsic" or "i"/"intrinsic". The batch
        shapes of ``axes`` and ``angles`` broadcast, as in scipy 1.17."""
        kind = _davenport_kind(order)
        ax = _f64(axes, "axes", 0)
        if ax.ndim == 0 or ax.shape[-1] != 3:
            raise ValueError(f"Axes must be vectors of length 3, got axes of shape {tuple(ax.shape)}.")
        ax = ax[None] if ax.ndim == 1 else ax
        n = ax.shape[-2]
        if not 1 <= n <= 3:
            raise ValueError(f"Expected up to 3 axes, got {n}")
        unit = ax / A.norm_last(ax)[..., None]
        xp = namespace(unit)
        if _first_false(~(xp.abs(xp.sum(unit[..., :-1, :] * unit[..., 1:, :], axis=-1)) > 1e-7)):
            raise ValueError("Consecutive axes must be orthogonal.")
        # the angles join the axes' library, as scipy's: numpy axes make tensor angles numpy
        a = _join(unit, _scipy_angles(angles))
        try:
            batch = np.broadcast_shapes(tuple(ax.shape[:-2]), tuple(a.shape[:-1])) if a.shape[-1] == n else None
        except ValueError:
            batch = None
        if batch is None:
            raise ValueError(
                f"Expected `angles` to match number of axes, got {tuple(a.shape)} angles and {tuple(ax.shape)} axes."
            )
        if ax.ndim == 2:
            return _new(_orthogonal_axes(lambda: _davenport_quat(unit, kind, a, degrees)))
        if foreign(unit):  # the array-API path takes batched axes as they are
            return _new(_orthogonal_axes(lambda: _davenport_quat(
                _broadcast(unit, batch + (n, 3)), kind, _broadcast(a, batch + (n,)), degrees)))
        rows = np.broadcast_to(a, batch + (n,)).reshape(-1, n)
        axes_b = np.broadcast_to(unit, batch + (n, 3)).reshape(-1, n, 3)
        q = _orthogonal_axes(lambda: _per_axes_set(axes_b, 4, lambda u, i: _davenport_quat(u, kind, rows[i], degrees)))
        return _new(q.reshape(batch + (4,)))

    @staticmethod
    def identity(num: int | None = None, *, shape: int | tuple[int, ...] | None = None) -> Rotation:
        """Identity rotations: single by default, ``num`` of them, or of batch ``shape``."""
        batch = _scipy_shape(num, shape)
        q = np.zeros(batch + (4,))
        q[..., 0] = 1.0
        return _new(q)

    @staticmethod
    def random(*args: Any, **kwargs: Any) -> Rotation:
        """Uniformly distributed rotations (normalised Gaussian quaternions, as scipy draws them).

        Signature ``random(num=None, rng=None, *, shape=None, random_state=None)``. ``rng``
        given by keyword goes through ``numpy.random.default_rng``; ``random_state`` and a
        positional ``rng`` keep scipy's legacy meaning (``None`` is numpy's global state, an
        int seeds a ``RandomState``), so seeded code draws the same rotations as with scipy.
        """
        bound = _RANDOM.bind(*args, **kwargs).arguments
        num, rng, shape = bound.get("num"), bound.get("rng"), bound.get("shape")
        batch = _scipy_shape(num, shape)
        if "random_state" in bound:
            if "rng" in bound:
                raise TypeError("random() got both `rng` and `random_state`; pass only `rng`")
            gen = _legacy_random_state(bound["random_state"])
        else:
            gen = _legacy_random_state(rng) if len(args) >= 2 else np.random.default_rng(rng)
        return _new(_from_xyzw(gen.normal(size=batch + (4,))))

    random.__func__.__signature__ = _RANDOM  # type: ignore[attr-defined]

    @staticmethod
    def concatenate(rotations: Rotation | Iterable[Rotation]) -> Rotation:
        """Rotations joined along the first batch axis; single rotations count as one."""
        if isinstance(rotations, Rotation):
            return _new(A.copy(rotations._r._q))
        rots = list(rotations)
        if not all(isinstance(r, Rotation) for r in rots):
            raise TypeError("input must contain Rotation objects only")
        if not rots:
            raise IndexError("expected at least one Rotation to concatenate, got none")
        qs = [r._r._q for r in rots]
        _one_library("the rotations to concatenate", *qs)
        return _new(A.concat([A.reshape(q, (1, 4)) if q.ndim == 1 else q for q in qs], 0))

    @classmethod
    def create_group(cls, group: str, axis: str = "Z") -> Rotation:
        """The rotation group "I", "O", "T", "Dn" or "Cn" (principal axis ``axis`` for the last two),
        in scipy's order of elements."""
        return _create_group(group, axis)

    # -- export ---------------------------------------------------------------------------

    def as_quat(self, canonical: bool = False, *, scalar_first: bool = False) -> NDArray[np.float64]:
        """Unit quaternions ``(..., 4)``, ``(x, y, z, w)`` unless ``scalar_first``; ``canonical``
        picks ``w > 0`` (ties broken by the first nonzero of x, y, z)."""
        q = self._r._q
        if canonical:
            q = _F.quat_canonical(q)
        elif scalar_first:
            return A.copy(q)
        if scalar_first:
            return q
        return _F.xyzw_from_quat(q)

    def as_matrix(self) -> NDArray[np.float64]:
        """Rotation matrices ``(..., 3, 3)``."""
        return _F.matrix_from_quat(self._r._q)

    def as_rotvec(self, degrees: bool = False) -> NDArray[np.float64]:
        """Rotation vectors ``(..., 3)`` with norm in [0, pi]."""
        v = _F.rotvec_from_quat(self._r._q)
        return v / RAD_PER_DEG if degrees else v

    def as_mrp(self) -> NDArray[np.float64]:
        """Modified Rodrigues parameters ``(..., 3)`` with norm at most 1."""
        return _F.mrp_from_quat(self._r._q)

    def as_euler(self, seq: str, degrees: bool = False, *, suppress_warnings: bool = False) -> NDArray[np.float64]:
        """Euler angles ``(..., 3)`` for a three-axis ``seq``; at gimbal lock the third angle is 0
        and a warning beginning "Gimbal lock detected" (a UserWarning) is given unless
        ``suppress_warnings``."""
        return self._r.as_euler(_scipy_seq(seq, 3), degrees=degrees, gimbal="ignore" if suppress_warnings else "warn")

    def as_davenport(
        self, axes: ArrayLike, order: str, degrees: bool = False, *, suppress_warnings: bool = False
    ) -> NDArray[np.float64]:
        """Davenport angles ``(..., 3)`` about three axes ``(..., 3, 3)``, each orthogonal to
        the next; batched axes broadcast with the rotations, as in scipy 1.17."""
        kind = _davenport_kind(order)
        q = self._r._q
        # the axes join the rotations' library, as scipy's
        ax = _join(q, _f64(axes, "axes", 0))
        if ax.ndim < 2 or ax.shape[-2] != 3:
            raise ValueError(f"Expected 3 axes, got {ax.shape[-2] if ax.ndim >= 2 else tuple(ax.shape)}.")
        if ax.shape[-1] != 3:
            raise ValueError(f"Axes must be vectors of length 3, got axes of shape {tuple(ax.shape)}.")
        gimbal = "ignore" if suppress_warnings else "warn"
        if ax.ndim == 2:
            return _orthogonal_axes(lambda: self._r.as_davenport(ax, kind, degrees=degrees, gimbal=gimbal))
        try:
            batch = np.broadcast_shapes(tuple(ax.shape[:-2]), tuple(q.shape[:-1]))
        except ValueError:
            raise ValueError(
                f"Expected `axes` to match number of rotations, got {tuple(ax.shape)} axes and {tuple(q.shape[:-1])} "
                "rotations."
            ) from None
        if foreign(q):  # the array-API path takes batched axes as they are
            return _orthogonal_axes(lambda: _F.davenport_from_quat(
                _broadcast(q, batch + (4,)), _broadcast(ax, batch + (3, 3)), kind, degrees=degrees, gimbal=gimbal))
        rows = np.broadcast_to(q, batch + (4,)).reshape(-1, 4)
        axes_b = np.broadcast_to(ax, batch + (3, 3)).reshape(-1, 3, 3)
        angles = _orthogonal_axes(
            lambda: _per_axes_set(
                axes_b, 3, lambda u, i: _F.davenport_from_quat(rows[i], u, kind, degrees=degrees, gimbal=gimbal)
            )
        )
        return angles.reshape(batch + (3,))

    # -- operations -----------------------------------------------------------------------

    def __mul__(self, other: Rotation) -> Rotation:
        if not isinstance(other, Rotation):
            return NotImplemented
        p, q = self._r._q, other._r._q
        if type(p) is not type(q):
            _one_library("a composition", p, q)
        try:
            return _new(_F.quat_compose(p, q))
        except ValueError as exc:
            if "do not broadcast" not in str(exc):
                raise
            raise ValueError(
                f"Cannot broadcast {self.shape} rotations in first to {other.shape} rotations in second object."
            ) from None

    def __pow__(self, n: float | ArrayLike, modulus: None = None) -> Rotation:
        if modulus is not None:
            raise NotImplementedError("modulus not supported")
        t = np.asarray(n)
        if t.shape == (1,):
            t = t[0]
        elif t.ndim:
            raise ValueError("Array exponent must be a scalar")
        q = self._r._q
        if t == 0:
            return _new(_identity_like(q))
        if t == 1 or t == -1:
            return _new(A.copy(q) if t == 1 else _F.quat_conjugate(q))
        return _new(self._r.power(t)._q)

    def inv(self) -> Rotation:
        """The inverse rotations."""
        return _new(_F.quat_conjugate(self._r._q))

    def apply(self, vectors: ArrayLike, inverse: bool = False) -> NDArray[np.float64]:
        """Rotate vectors ``(..., 3)`` (by the inverses with ``inverse``); batch shapes broadcast."""
        v = _f64(vectors, "vectors", 0)
        if v.ndim == 0 or v.shape[-1] != 3:
            raise ValueError(f"Expected input of shape (..., 3), got {tuple(v.shape)}.")
        q = self._r._q
        if type(q) is not np.ndarray or type(v) is not np.ndarray:
            v = _join(q, v)
            if foreign(q) and v.dtype != q.dtype:  # scipy's: in the rotations' dtype
                v = asarray_like(namespace(q), v, q)
        try:
            return _F.quat_rotate(_F.quat_conjugate(q) if inverse else q, v)
        except ValueError as exc:
            if "do not broadcast" not in str(exc):
                raise
            raise ValueError(f"Cannot broadcast {self.shape} rotations to {tuple(v.shape[:-1])} vectors.") from None

    def magnitude(self) -> NDArray[np.float64]:
        """Rotation angles in [0, pi]."""
        return _F.quat_angle(self._r._q)

    def approx_equal(self, other: Rotation, atol: float | None = None, degrees: bool = False) -> NDArray[np.bool_]:
        """Whether the angle between the rotations is below ``atol`` (1e-8 rad by default), broadcasting."""
        if atol is None:
            if degrees:
                warnings.warn("atol must be set to use the degrees flag, defaulting to 1e-8 radians.", stacklevel=2)
            atol = 1e-8
        elif degrees:
            atol = atol * RAD_PER_DEG
        _one_library("a comparison", self._r._q, other._r._q)
        try:
            angle = self._r.angle_to(other._r)
        except ValueError as exc:
            if "do not broadcast" not in str(exc):
                raise
            raise ValueError(
                f"Expected broadcastable shapes in both rotations, got {self.shape} rotations in first and "
                f"{other.shape} rotations in second object."
            ) from None
        near = angle < atol
        return A.reshape(near, (1,)) if near.ndim == 0 else near

    def mean(self, weights: ArrayLike | None = None, axis: None | int | tuple[int, ...] = None) -> Rotation:
        """The chordal mean (Markley et al. 2007) over ``axis`` (all batch axes by default)."""
        q = A.reshape(self._r._q, (1, 4)) if self._r._q.ndim == 1 else self._r._q
        if q.shape[0] == 0:
            raise ValueError("Mean of an empty rotation set is undefined.")
        if axis is not None and not isinstance(axis, int | tuple):
            raise ValueError("`axis` must be None, int, or tuple of ints.")
        axes = (axis,) if isinstance(axis, int) else axis
        if axes and (min(axes) < -(q.ndim - 1) or max(axes) > q.ndim - 2):
            raise ValueError(f"axis {axes} is out of bounds for rotation with shape {q.shape[:-1]}.")
        if weights is not None:
            w = _join(q, _f64(weights, "weights", 0))
            if q.ndim == 2 and w.ndim != 1:
                raise ValueError(f"Expected `weights` to be 1 dimensional, got {tuple(w.shape)}.")
            if q.ndim == 2 and w.shape[0] != q.shape[0]:
                raise ValueError(
                    "Expected `weights` to have number of values equal to number of rotations, got "
                    f"{w.shape[0]} values and {q.shape[0]} rotations."
                )
            if _first_false(~(w < 0)):  # NaN is not negative, as in scipy
                raise ValueError("`weights` must be non-negative.")
            weights = w
        return _new(_statistics.mean(q, weights, axis=axis))

    def reduce(
        self, left: Rotation | None = None, right: Rotation | None = None, return_indices: bool = False
    ) -> Rotation | tuple[Rotation, NDArray[np.intp] | None, NDArray[np.intp] | None]:
        """``l * self * r`` with ``l`` from ``left`` and ``r`` from ``right`` chosen to give the
        smallest angle, for each rotation; with ``return_indices``, also the chosen indices."""
        if left is None and right is None:
            rot = _new(A.copy(self._r._q))
            return (rot, None, None) if return_indices else rot
        _one_library("a reduction", *(r._r._q for r in (self, left, right) if r is not None))
        ql = None if left is None else A.reshape(left._r._q, (-1, 4))
        qr = None if right is None else A.reshape(right._r._q, (-1, 4))
        q, li, ri = _F.group_reduce(self._r._q, ql, qr)
        rot = _new(q)
        if not return_indices:
            return rot
        batch = tuple(self._r._q.shape[:-1]) or (1,)
        return rot, (None if left is None else A.reshape(li, batch)), (None if right is None else A.reshape(ri, batch))

    @staticmethod
    def align_vectors(
        a: ArrayLike, b: ArrayLike, weights: ArrayLike | None = None, return_sensitivity: bool = False
    ) -> tuple[Rotation, float] | tuple[Rotation, float, NDArray[np.float64]]:
        """The rotation ``R`` minimising ``sum w |a - R b|^2`` over pairs ``(N, 3)``, and
        ``rssd = sqrt(sum w |a - R b|^2)`` (pairs with infinite weight left out of the sum),
        then the sensitivity matrix ``(3, 3)`` with ``return_sensitivity``."""
        va, vb = _f64(a, "a", 3), _f64(b, "b", 3)
        w = None if weights is None else _f64(weights, "weights", 0)
        ref = next((x for x in (va, vb, w) if type(x) is not np.ndarray and foreign(x)), None)
        if ref is not None:  # numpy arguments join the other library's, as scipy's
            va, vb, w = (x if x is None else _join(ref, x) for x in (va, vb, w))
        va, vb = (va[None, ...] if va.ndim == 1 else va), (vb[None, ...] if vb.ndim == 1 else vb)
        if va.shape != vb.shape or va.ndim > 2:
            raise ValueError(
                f"Expected inputs `a` and `b` to have same shapes, got {tuple(va.shape)} and {tuple(vb.shape)} "
                "respectively (both (3,) or (N, 3))."
            )
        n = va.shape[0]
        w = A.like(np.ones(n), va) if w is None else w
        if w.ndim != 1:
            raise ValueError(f"Expected `weights` to be 1 dimensional, got shape {tuple(w.shape)}.")
        if n > 1 and w.shape[0] != n:
            raise ValueError(
                "Expected `weights` to have number of values equal to number of input vectors, got "
                f"{w.shape[0]} values and {n} vectors."
            )
        if _first_false(~(w < 0)):  # NaN is not negative, as in scipy
            raise ValueError("`weights` may not contain negative values")
        xp = namespace(w)
        infinite = xp.isinf(w)
        # traced weights cannot be counted: taken as finite here (the functional layer
        # weighs an infinite one as the primary pair, by where, and the sign follows it)
        n_inf = 1 if n == 1 else 0 if is_lazy(infinite) else A.count_and_max(infinite, w)[0]
        if n_inf > 1:
            raise ValueError("Only one infinite weight is allowed")
        if n_inf and return_sensitivity:
            raise ValueError("Cannot return sensitivity matrix with an infinite weight or one vector pair")
        w = xp.broadcast_to(w, (n,))
        try:
            q, rms, *sens = _F.align_vectors(va, vb, w, return_sensitivity=return_sensitivity)
        except ValueError as exc:
            primary = 0 if n == 1 else A.first_index(infinite)[0] if n_inf else -1
            if re.search(rf"zero vector in [ab] at index \({primary},\)", str(exc)):
                raise ValueError(f"Cannot align zero length primary vectors: {exc}") from None
            raise
        if is_lazy(infinite) and n > 1:  # traced: scipy's sign only where no weight is infinite
            q = xp.where(xp.any(infinite), q, _scipy_sign(q))
        elif not n_inf:
            q = _scipy_sign(q)  # scipy solves through its from_matrix
        if ref is None:
            finite = float(np.sum(w[np.isfinite(w)]))
            rssd = np.float64(float(rms) * math.sqrt(finite) if finite > 0 else 0.0)
            return (_new(q), rssd, *sens)
        finite = xp.sum(xp.where(xp.isfinite(w), w, xp.zeros_like(w)))
        rssd = rms * xp.sqrt(finite)
        if not n_inf or _library(ref).startswith("jax"):
            # scipy's rssd of float32 input is in the library's default float dtype (float64
            # for JAX with 64-bit floats and for array_api_strict) on its least-squares path,
            # and on its exact-pair path for JAX (measured, scipy 1.17.1)
            rssd = rssd + xp.zeros_like(rssd, dtype=xp.asarray(1.0).dtype)
        return (_new(q), rssd, *sens)

    # -- batch behaviour ------------------------------------------------------------------

    @property
    def _quat(self) -> NDArray[np.float64]:
        """The quaternions as scipy stores them, scalar-last, ``(1, 4)`` for a single rotation;
        read-only (a copy: ``Rotation`` keeps them scalar-first)."""
        q = self._r._q
        out = _F.xyzw_from_quat(A.reshape(q, (1, 4)) if q.ndim == 1 else q)
        if type(out) is np.ndarray:
            out.flags.writeable = False
        return out

    @property
    def single(self) -> bool:
        """Whether this is one rotation (built from one item, shape ``()``)."""
        return self._r._q.ndim == 1

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self._r._q.shape[:-1])

    def __bool__(self) -> bool:
        return True

    def __len__(self) -> int:
        if self._r._q.ndim == 1:
            raise TypeError("Single rotation has no len().")
        return self._r._q.shape[0]

    def __getitem__(self, indexer: Any) -> Rotation:
        q = self._r._q
        if q.ndim == 1:
            raise TypeError("Single rotation is not subscriptable.")
        if isinstance(indexer, np.ndarray) and indexer.dtype.kind in "iu":
            if q.shape[0] == 0:
                raise IndexError("cannot do a non-empty take from an empty axes.")
            return _new(np.take(q, indexer, axis=0))
        if isinstance(indexer, np.ndarray) and indexer.dtype == bool:
            return _new(q[indexer])
        return _new(A.copy(q[indexer, ...]))

    def __setitem__(self, indexer: Any, value: Rotation) -> None:
        q = self._r._q
        if q.ndim == 1:
            raise TypeError("Single rotation is not subscriptable.")
        if not isinstance(value, Rotation):
            raise TypeError("value must be a Rotation object")
        _one_library("an assignment", q, value._r._q)
        # in place, as scipy's: no other object shares the array (every constructor and
        # operation of the drop-in makes a new one), so nothing else changes; JAX arrays
        # are immutable, so the storage takes the updated copy
        if hasattr(q, "at"):
            self._r._q = q.at[indexer, ...].set(value._r._q)
        else:
            q[indexer, ...] = value._r._q

    def __iter__(self) -> Iterator[Rotation]:
        q = self._r._q
        if q.ndim == 1:
            raise TypeError("Single rotation is not iterable.")
        for i in range(q.shape[0]):
            yield _new(A.copy(q[i, ...]))

    def __getstate__(self) -> tuple[NDArray[np.float64], bool]:
        q = self._r._q
        return _F.xyzw_from_quat(A.reshape(q, (1, 4)) if q.ndim == 1 else q), q.ndim == 1

    def __setstate__(self, state: tuple[ArrayLike, bool]) -> None:
        quat, single = state
        q = _wxyz(quat if foreign(quat) else np.array(quat, dtype=_F64))
        self._r = _wrap(q[0] if single else q)

    def __repr__(self) -> str:
        m = f"{self.as_matrix()!r}".splitlines()
        m[1:] = [" " * 21 + line for line in m[1:]]
        return "Rotation.from_matrix(" + "\n".join(m) + ")"


# -- finite rotation groups (the element order of scipy's _rotation_groups) --------------

_ICOSAHEDRAL = (
    "+a+b+c0 +a+b-c0 +a+c0+b +a+c0-b +a-b+c0 +a-b-c0 +a-c0+b +a-c0-b +a0+b+c +a0+b-c +a0-b+c +a0-b-c "
    "+b+a0+c +b+a0-c +b+c+a0 +b+c-a0 +b-a0+c +b-a0-c +b-c+a0 +b-c-a0 +b0+c+a +b0+c-a +b0-c+a +b0-c-a "
    "+c+a+b0 +c+a-b0 +c+b0+a +c+b0-a +c-a+b0 +c-a-b0 +c-b0+a +c-b0-a +c0+a+b +c0+a-b +c0-a+b +c0-a-b "
    "0+a+c+b 0+a+c-b 0+a-c+b 0+a-c-b 0+b+a+c 0+b+a-c 0+b-a+c 0+b-a-c 0+c+b+a 0+c+b-a 0+c-b+a 0+c-b-a"
)
_OCTAHEDRAL = "c00c 0c0c 00cc 00-cc 0-c0c -c00c 0cc0 0-cc0 c0c0 -c0c0 cc00 -cc00"


def _table(text: str, values: dict[str, float]) -> np.ndarray:
    """Quaternion rows ``(x, y, z, w)`` from tokens such as ``+a-b0+c``."""
    rows = []
    for token in text.split():
        row, sign = [], 1.0
        for ch in token:
            if ch in "+-":
                sign = -1.0 if ch == "-" else 1.0
            else:
                row.append(sign * values[ch] if ch != "0" else 0.0)
                sign = 1.0
        rows.append(row)
    return np.array(rows)


def _tetrahedral() -> np.ndarray:
    c = 0.5
    g2 = [(c, s1 * c, s2 * c, s3 * c) for s3 in (1, -1) for s1 in (-1, 1) for s2 in (-1, 1)]
    return np.concatenate([np.eye(4), np.array(g2)])


def _cyclic(n: int, axis: int) -> np.ndarray:
    rv = np.zeros((n, 3))
    rv[:, axis] = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return _F.quat_from_rotvec(rv)


def _create_group(group: Any, axis: str) -> Rotation:
    if not isinstance(group, str):
        raise ValueError("`group` argument must be a string")
    if axis not in ("x", "y", "z", "X", "Y", "Z"):
        raise ValueError("`axis` must be one of x, y, z, X, Y, Z")
    if group in ("I", "O", "T"):
        symbol, order = group, 1
    elif group[:1] in ("C", "D") and group[1:].isdigit():
        symbol, order = group[:1], int(group[1:])
    else:
        raise ValueError("`group` must be one of 'I', 'O', 'T', 'Dn', 'Cn'")
    if order < 1:
        raise ValueError("Group order must be positive")
    k = "xyz".index(axis.lower())
    if symbol == "T":
        return _new(_from_xyzw(_tetrahedral()))
    if symbol == "O":
        return _new(_from_xyzw(np.concatenate([_tetrahedral(), _table(_OCTAHEDRAL, {"c": math.sqrt(0.5)})])))
    if symbol == "I":
        phi = (1 + math.sqrt(5)) / 2
        ico = _table(_ICOSAHEDRAL, {"a": 0.5, "b": 0.5 / phi, "c": phi / 2})
        return _new(_from_xyzw(np.concatenate([_tetrahedral(), ico])))
    if symbol == "C":
        return _new(_cyclic(order, k))
    # Dn: Cn, then half turns about n axes perpendicular to the principal one
    thetas = np.linspace(0, np.pi, order, endpoint=False)
    rv = np.roll(np.pi * np.stack([np.zeros(order), np.cos(thetas), np.sin(thetas)], axis=-1), k, axis=1)
    return _new(np.concatenate([_cyclic(order, k), _F.quat_from_rotvec(rv)]))


# -- interpolation ------------------------------------------------------------------------


def _keys(times: Any, rotations: Any) -> tuple[np.ndarray, Rotation]:
    if not isinstance(rotations, Rotation):
        raise TypeError("`rotations` must be a `Rotation` instance.")
    if rotations.single or len(rotations) <= 1:
        raise ValueError("`rotations` must be a sequence of at least 2 rotations.")
    if rotations._r._q.ndim > 2:
        raise ValueError("Rotations with more than 1 leading dimension are not supported.")
    t = _join(rotations._r._q, _f64(times, "times", 0))
    if t.ndim != 1:
        raise ValueError(f"Expected times to be specified in a 1 dimensional array, got {t.ndim} dimensions.")
    if t.shape[0] != len(rotations):
        raise ValueError(
            "Expected number of rotations to be equal to number of timestamps given, got "
            f"{len(rotations)} rotations and {t.shape[0]} timestamps."
        )
    with np.errstate(over="ignore"):  # an interval beyond the float range is positive all the same
        if np.any(np.diff(t) <= 0) if type(t) is np.ndarray else _first_false(t[1:] > t[:-1]):
            raise ValueError("Times must be in strictly increasing order.")
    return t, rotations


def _query(times: Any) -> np.ndarray:
    t = _f64(times, "times", 0)
    if t.ndim > 1:
        raise ValueError("`times` must be at most 1-dimensional.")
    return t


class Slerp:
    """Spherical linear interpolation between key rotations, as scipy's ``Slerp``.

    Parameters
    ----------
    times : array_like, shape (N,)
        Strictly increasing key times, ``N >= 2``.
    rotations : Rotation, shape (N,)
        The key rotations; each segment turns about a fixed axis at constant rate.
    """

    def __init__(self, times: ArrayLike, rotations: Rotation):
        self.times, rotations = _keys(times, rotations)
        with np.errstate(over="ignore"):
            self.timedelta = self.times[1:] - self.times[:-1]
        self.rotations = rotations[:-1]
        self.rotvecs = (self.rotations.inv() * rotations[1:]).as_rotvec()
        self._slerp = _interp.Slerp(self.times, _wrap(A.copy(rotations._r._q)))  # later assignments to rotations leave it

    def __call__(self, times: ArrayLike) -> Rotation:
        """Rotations at ``times`` (a scalar or ``(M,)``) within ``[times[0], times[-1]]``."""
        t = _join(self.times, _query(times))
        lo, hi = self.times[0], self.times[-1]
        if _first_false((t >= lo) & (t <= hi)):
            raise ValueError(
                f"Interpolation times must be within the range [{float(lo)}, {float(hi)}], both inclusive."
            )
        return _new(_scipy_slerp_sign(self._slerp(t)._q, self.rotations._r._q, self.times, t))


def _scipy_slerp_sign(q: Any, keys: Any, times: Any, t: Any) -> Any:
    """The slerped quaternions ``q`` with scipy's sign: scipy's ``Slerp`` gives
    ``r_k exp(alpha v_k)`` for the segment ``k`` that ``t`` is in (at an inner key the one
    before it), whose ``exp`` has ``w >= 0``, so its quaternion is within 90 degrees of
    the segment's first key ``r_k`` as stored (``keys``, scalar first)."""
    xp = namespace(q, keys, t)
    k = xp.clip(xp.searchsorted(times, xp.reshape(t, (-1,)), side="left") - 1, 0, keys.shape[0] - 1)
    start = xp.reshape(take(xp, keys, k), tuple(q.shape))
    flip = xp.sum(q * start, axis=-1, keepdims=True) < 0.0
    return xp.where(flip, -q, q)


class RotationSpline:
    """Interpolate rotations with continuous angular rate and acceleration, as scipy's
    ``RotationSpline`` (same construction, same curve).

    Parameters
    ----------
    times : array_like, shape (N,)
        Strictly increasing key times, ``N >= 2``.
    rotations : Rotation, shape (N,)
        The key rotations.
    """

    def __init__(self, times: ArrayLike, rotations: Rotation):
        self.times, self.rotations = _keys(times, rotations)
        self._spline = _interp.RotationSpline(self.times, _wrap(A.copy(rotations._r._q)))

    def __call__(self, times: ArrayLike, order: int = 0) -> Rotation | NDArray[np.float64]:
        """Rotations (``order=0``), angular rates (1) or angular accelerations (2) at ``times``.

        Rates are in the body frame, ``(3,)`` or ``(M, 3)``. Times outside the key times
        extrapolate the end segments' polynomials, as scipy's do.
        """
        if order not in (0, 1, 2):
            raise ValueError("`order` must be 0, 1 or 2.")
        t = _join(self.times, _query(times))
        if _first_false(namespace(t).isfinite(t)):
            raise ValueError("expected finite times, got NaN or infinity")
        out = self._spline._at(t, order)
        return _new(out._q) if order == 0 else out
