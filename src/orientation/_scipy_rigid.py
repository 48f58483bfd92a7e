"""``orientation.scipy.RigidTransform``: scipy 1.17's ``RigidTransform`` API, defaults and
error types over :class:`orientation.RigidTransform`.

Each drop-in transform holds an :class:`orientation.RigidTransform` (``_p``: unit
quaternions and translations, never shared with another object, so ``__setitem__``
writes into them in place, as scipy's does) and every call goes to
it after scipy's argument checks; results come back in scipy's layouts (scalar-last dual
quaternions unless ``scalar_first=True``; a transform built from one item is ``single``).
Quaternions handed out (``rotation``, ``as_components``, ``as_dual_quat``) carry the sign
scipy's own would, since scipy derives them from its stored matrices. The deliberate
differences are listed in ``docs/scipy.md``.
"""

from __future__ import annotations

import operator
from collections.abc import Iterable, Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _arrays as A
from . import functional as _F
from ._backend import asarray_like, foreign, namespace
from .pose import RigidTransform as _Pose
from .pose import _wrap as _pose
from .rotation import Rotation as _Rotation
from .rotation import _wrap as _rotation
from ._scipy_rotation import (
    Rotation, _f64, _first_false, _identity_like, _join, _new, _one_library, _scipy_error, _scipy_shape, _scipy_sign,
)  # fmt: skip

__all__ = ["RigidTransform"]

_ONE = np.array([1.0, 0.0, 0.0, 0.0])


def _make(p: _Pose) -> RigidTransform:
    tf = object.__new__(RigidTransform)
    tf._p = p
    return tf


def _restore(q: np.ndarray, t: np.ndarray) -> RigidTransform:
    """Unpickling: the stored arrays as they were, bit for bit."""
    if foreign(q):
        return _make(_pose(q, t))
    return _make(_pose(np.array(q, dtype=np.float64), np.array(t, dtype=np.float64)))


def _pose_of_matrix(matrix: Any) -> _Pose:
    m = _f64(matrix, "matrix", 0)
    if m.ndim < 2 or m.shape[-2:] != (4, 4):
        raise ValueError(f"Expected `matrix` to have shape (..., 4, 4), got {m.shape}.")
    try:
        return _Pose.from_matrix(m)
    except ValueError as exc:
        raise _scipy_error(exc, m.shape[:-2]) from None


def _quat_of(rotation: Any) -> np.ndarray:
    """The scalar-first quaternions of a drop-in (or orientation) Rotation."""
    if isinstance(rotation, Rotation):
        return rotation._r._q
    if isinstance(rotation, _Rotation):
        return rotation._q
    raise TypeError(f"Expected `rotation` to be a `Rotation` instance, got {type(rotation)}.")


class RigidTransform:
    """Rigid transforms ``p' = R p + t`` with the API of ``scipy.spatial.transform.RigidTransform`` 1.17.

    Parameters
    ----------
    matrix : array_like, shape (..., 4, 4)
        Homogeneous matrices ``[[R, t], [0, 0, 0, 1]]``; the rotation block is replaced by
        the nearest rotation (Frobenius) when it is not orthonormal.
    normalize, copy : bool
        Accepted for compatibility: the input is always checked, projected and copied.
    """

    __slots__ = ("_p", "__weakref__", "__dict__")  # __dict__: attributes may be set, as on scipy's
    _p: _Pose

    def __init__(self, matrix: ArrayLike, normalize: bool = True, copy: bool = True):
        self._p = _pose_of_matrix(matrix)

    # -- construction ---------------------------------------------------------------------

    @staticmethod
    def from_matrix(matrix: ArrayLike) -> RigidTransform:
        """Transforms from homogeneous matrices ``(..., 4, 4)``; the last row must be
        exactly ``[0, 0, 0, 1]`` and the rotation block have a positive determinant."""
        return _make(_pose_of_matrix(matrix))

    @staticmethod
    def from_rotation(rotation: Rotation) -> RigidTransform:
        """Pure rotations (zero translations)."""
        q = _quat_of(rotation)
        return _make(_Pose.from_rotation(_rotation(A.copy(q))))

    @staticmethod
    def from_translation(translation: ArrayLike) -> RigidTransform:
        """Pure translations ``(..., 3)``."""
        return _make(_Pose.from_translation(_f64(translation, "translation", 3)))

    @staticmethod
    def from_components(translation: ArrayLike, rotation: Rotation) -> RigidTransform:
        """``from_translation(translation) * from_rotation(rotation)``: rotate, then
        translate; the batch shapes broadcast."""
        q = _quat_of(rotation)
        t = _f64(translation, "translation", 3)
        if type(t) is not type(q):
            _one_library("a transform's components", t, q)
        try:
            return _make(_Pose.from_components(t, _rotation(q)))
        except ValueError as exc:
            raise _broadcast_error(exc, t.shape[:-1], q.shape[:-1]) from None

    @staticmethod
    def from_exp_coords(exp_coords: ArrayLike) -> RigidTransform:
        """The se(3) exponential of twists ``(..., 6)``: rotation vector, then the
        translational part (scipy's order)."""
        return _make(_Pose.from_exp_coords(_f64(exp_coords, "exp_coords", 6)))

    @staticmethod
    def from_dual_quat(dual_quat: ArrayLike, *, scalar_first: bool = False) -> RigidTransform:
        """Transforms from dual quaternions ``(..., 8)`` (real part, then dual part, each
        ``(x, y, z, w)`` unless ``scalar_first``), normalised to the nearest unit ones."""
        d = _f64(dual_quat, "dual_quat", 8)
        return _make(_Pose.from_dual_quat(d, scalar_first=scalar_first, non_unit="normalize"))

    @staticmethod
    def identity(num: int | None = None, *, shape: int | tuple[int, ...] | None = None) -> RigidTransform:
        """Identity transforms: single by default, ``num`` of them, or of batch ``shape``."""
        return _make(_Pose.identity(_scipy_shape(num, shape, operator.index)))

    @staticmethod
    def concatenate(transforms: RigidTransform | Iterable[RigidTransform]) -> RigidTransform:
        """Transforms joined along the first batch axis; single ones count as one."""
        if isinstance(transforms, RigidTransform):
            return _make(_pose(A.copy(transforms._p._q), A.copy(transforms._p._t)))
        items = list(transforms)
        if not all(isinstance(x, RigidTransform) for x in items):
            raise TypeError("input must contain RigidTransform objects only")
        if not items:
            raise IndexError("expected at least one RigidTransform to concatenate, got none")
        qs = [x._p._q for x in items]
        _one_library("the transforms to concatenate", *qs)
        if not foreign(qs[0]):
            return _make(_Pose.concatenate([x._p for x in items]))
        q, t = ([A.reshape(a, (1, n)) if a.ndim == 1 else a for a in arrays]
                for arrays, n in ((qs, 4), ([x._p._t for x in items], 3)))  # fmt: skip
        return _make(_pose(A.concat(q, 0), A.concat(t, 0)))

    # -- statistics -----------------------------------------------------------------------

    def mean(self, weights: ArrayLike | None = None, axis: None | int | tuple[int, ...] = None) -> RigidTransform:
        """The chordal mean rotation and the (weighted) mean translation over ``axis``
        (all batch axes by default)."""
        p = self._p
        if p.ndim == 0:
            p = _pose(p._q[None, ...], p._t[None, ...])
        batch = p.shape
        if batch[0] == 0:
            raise ValueError("Mean of an empty transform set is undefined.")
        if axis is not None and not isinstance(axis, int | tuple):
            raise ValueError("`axis` must be None, int, or tuple of ints.")
        axes = (axis,) if isinstance(axis, int) else axis
        if axes and (min(axes) < -len(batch) or max(axes) > len(batch) - 1):
            raise ValueError(f"axis {axes} is out of bounds for transform with shape {batch}.")
        w = None
        if weights is not None:
            w = _join(p._q, _f64(weights, "weights", 0))
            if len(batch) == 1:
                if w.ndim != 1:
                    raise ValueError(f"Expected `weights` to be 1 dimensional, got {tuple(w.shape)}.")
                if w.shape[0] != batch[0]:
                    raise ValueError(
                        "Expected `weights` to have number of values equal to number of transforms, got "
                        f"{w.shape[0]} values and {batch[0]} transforms."
                    )
            elif tuple(w.shape) != batch:
                raise ValueError(
                    f"Expected `weights` to match transform shape, got shape {tuple(w.shape)} for {batch} transformations."
                )
            if _first_false(~(w < 0)):  # NaN is not negative, as in scipy
                raise ValueError("`weights` must be non-negative.")
        if batch == (1,) and axis != () and (w is None or bool(w[0] > 0)):
            return _make(_pose(A.copy(p._q[0]), A.copy(p._t[0])))  # one transform: its own mean, exactly
        return _make(p.mean(w, axis=axis))

    # -- export ---------------------------------------------------------------------------

    def as_matrix(self) -> NDArray[np.float64]:
        """Homogeneous matrices ``(..., 4, 4)``."""
        return self._p.as_matrix()

    def as_components(self) -> tuple[NDArray[np.float64], Rotation]:
        """``(translation, rotation)``."""
        return self.translation, self.rotation

    def as_exp_coords(self) -> NDArray[np.float64]:
        """Exponential coordinates ``(..., 6)``: rotation vector (angle in [0, pi]), then
        the translational part."""
        return self._p.as_exp_coords()

    def as_dual_quat(self, *, scalar_first: bool = False) -> NDArray[np.float64]:
        """Unit dual quaternions ``(..., 8)``, each half ``(x, y, z, w)`` unless ``scalar_first``."""
        p = self._p
        return _F.dual_quat_from_pose(_scipy_sign(p._q), p._t, scalar_first=scalar_first)

    @property
    def rotation(self) -> Rotation:
        """The rotation parts, as a drop-in ``Rotation`` of the same shape."""
        return _new(_scipy_sign(self._p._q))

    @property
    def translation(self) -> NDArray[np.float64]:
        """The translation parts ``(..., 3)`` (a copy)."""
        return self._p.translation

    # -- operations -----------------------------------------------------------------------

    def __mul__(self, other: RigidTransform) -> RigidTransform:
        if not isinstance(other, RigidTransform):
            return NotImplemented
        if type(self._p._q) is not type(other._p._q):
            _one_library("a composition", self._p._q, other._p._q)
        try:
            return _make(self._p * other._p)
        except ValueError as exc:
            raise _broadcast_error(exc, self.shape, other.shape) from None

    def __pow__(self, n: float) -> RigidTransform:
        if not isinstance(n, int | float):
            a = np.asarray(n)
            if a.dtype.kind not in "biuf":
                raise TypeError(f"must be real number, not {type(n).__name__}")
            if a.ndim:
                raise TypeError(
                    f"expected a real scalar exponent, got an array of shape {a.shape}: only 0-dimensional "
                    "arrays can be converted to Python scalars"
                )
            n = float(a)
        p = self._p
        if n == 0:
            return _make(_pose(_identity_like(p._q), p._t * 0.0) if foreign(p._q) else _Pose.identity(p.shape))
        if n == 1:
            return _make(_pose(A.copy(p._q), A.copy(p._t)))
        if n == -1:
            return _make(p.inv())
        return _make(p ** n)

    def inv(self) -> RigidTransform:
        """The inverse transforms."""
        return _make(self._p.inv())

    def apply(self, vector: ArrayLike, inverse: bool = False) -> NDArray[np.float64]:
        """``R v + t`` for points ``(..., 3)`` (``R^T (v - t)`` with ``inverse``); the batch
        shapes of the transforms and the points broadcast."""
        v = _f64(vector, "vector", 0)
        if v.ndim == 0 or v.shape[-1] != 3:
            raise ValueError(f"Expected vector to have shape (..., 3), got {tuple(v.shape)}.")
        q = self._p._q
        if type(q) is not type(v):
            _one_library("a transform and its points", q, v)
        if foreign(q) and v.dtype != q.dtype:  # scipy's: in the transforms' dtype
            v = asarray_like(namespace(q), v, q)
        try:
            return self._p.apply(v, inverse=inverse)
        except ValueError as exc:
            if "do not broadcast" not in str(exc):
                raise
            raise ValueError(
                f"operands could not be broadcast together: {self.shape} transforms and vectors of shape {v.shape}"
            ) from None

    # -- batch behaviour ------------------------------------------------------------------

    @property
    def single(self) -> bool:
        """Whether this is one transform (built from one item, shape ``()``)."""
        return self._p._q.ndim == 1

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self._p._q.shape[:-1])

    def __len__(self) -> int:
        if self._p._q.ndim == 1:
            raise TypeError("Single transform has no len")
        return self._p._q.shape[0]

    def __getitem__(self, indexer: Any) -> RigidTransform:
        p = self._p
        if p._q.ndim == 1:
            raise TypeError("Single transform is not subscriptable.")
        # scipy's rule: one indexer, as if indexing a 1-D sequence (a tuple is an index array)
        if isinstance(indexer, np.ndarray) and indexer.dtype.kind in "iu":
            if p._q.shape[0] == 0:
                raise IndexError("cannot take from an empty array")
            return _make(_pose(np.take(p._q, indexer, axis=0), np.take(p._t, indexer, axis=0)))
        if isinstance(indexer, np.ndarray) and indexer.dtype == bool:
            return _make(_pose(p._q[indexer], p._t[indexer]))
        return _make(_pose(A.copy(p._q[indexer, ...]), A.copy(p._t[indexer, ...])))

    def __setitem__(self, indexer: Any, value: RigidTransform) -> None:
        p = self._p
        if p._q.ndim == 1:
            raise TypeError("Single transform is not subscriptable.")
        if not isinstance(value, RigidTransform):
            raise TypeError("value must be a RigidTransform object")
        q, t = p._q, p._t
        _one_library("an assignment", q, value._p._q)
        if hasattr(q, "at"):  # JAX arrays are immutable: the storage takes the updated copies
            p._q, p._t = q.at[indexer].set(value._p._q), t.at[indexer].set(value._p._t)
            return
        # q and t have the same batch shape, so the second assignment succeeds if the first
        # did, and a refused one writes nothing
        q[indexer] = value._p._q
        t[indexer] = value._p._t

    def __iter__(self) -> Iterator[RigidTransform]:
        if self._p._q.ndim == 1:
            raise TypeError("Single transform is not iterable.")
        for item in self._p:
            yield _make(_pose(A.copy(item._q), A.copy(item._t)))

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        return (_restore, (self._p._q, self._p._t))

    def __repr__(self) -> str:
        m = f"{self.as_matrix()!r}".splitlines()
        m[1:] = [" " * 27 + line for line in m[1:]]
        return "RigidTransform.from_matrix(" + "\n".join(m) + ")"


def _broadcast_error(exc: ValueError, first: tuple[int, ...], second: tuple[int, ...]) -> ValueError:
    """scipy's words for transforms whose batch shapes do not broadcast."""
    if "do not broadcast" not in str(exc):
        return exc
    return ValueError(f"Cannot broadcast {first} transforms in first to {second} transforms in second object.")
