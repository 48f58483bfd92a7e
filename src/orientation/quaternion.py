"""``Quaternion``: general (not only unit) quaternions as an immutable array type.

Stored as ``(..., 4)`` scalar-first ``(w, x, y, z)``; ``*`` is the Hamilton product
``(s, v)(s', v') = (s s' - v.v', s v' + s' v + v x v')``, so ``i j = k = -j i``.
Real numbers (and real arrays of the batch shape) mix in as quaternions with zero
vector part. Division is on the right: ``p / q = p q^-1``.

The class validates and wraps; the algebra is :mod:`orientation.functional.quaternion`.
It knows nothing of rotations: ``Rotation.from_quat(q)`` takes a Quaternion and
``Rotation.as_quaternion()`` gives one.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import functional as F
from . import _arrays as A
from ._backend import check, namespace, pytree, row_text, where_text
from ._validate import as_array, finite

__all__ = ["Quaternion", "one", "i", "j", "k"]


def _wrap(c: Any) -> Quaternion:
    q = object.__new__(Quaternion)
    q._c = c
    return q


def _real(x: Any) -> NDArray[np.floating] | None:
    """``x`` as a real array if it is a real number or array of them, else None."""
    if isinstance(x, numbers.Real):
        return np.asarray(x, dtype=np.float64)
    if A.foreign(x):
        return x
    if isinstance(x, np.ndarray) and x.dtype.kind in "iuf":
        return x if x.dtype.kind == "f" else x.astype(np.float64)
    return None


def _nonzero(c: NDArray[np.floating], what: str) -> None:
    """ValueError, saying what could not be done, where a quaternion of ``c`` is zero or non-finite."""
    n = F.quat_norm(c)
    if A.foreign(c):
        xp = namespace(c)
        bad = ~(xp.isfinite(n) & (n > 0.0))
        check(c, bad, lambda i: f"cannot {what} a quaternion that is zero or not finite{where_text(i)}: got {row_text(c, i, 1)}")
        return
    bad = ~(np.isfinite(n) & (n > 0))
    if np.any(bad):
        idx = np.argwhere(np.atleast_1d(bad))[0]
        where = f" at index {tuple(idx.tolist())}" if c.ndim > 1 else ""
        kind = "zero" if np.atleast_1d(n)[tuple(idx)] == 0 else "not finite"
        raise ValueError(f"cannot {what} a quaternion that is {kind}{where}: got {c[tuple(idx)].tolist() if c.ndim > 1 else c.tolist()}")


@pytree(lambda q: ((q._c,), None), lambda aux, children: _wrap(children[0]))
class Quaternion:
    """Quaternions ``w + x i + y j + z k`` of any batch shape.

    ``Quaternion(w, x, y, z)`` broadcasts its four components; also
    :meth:`from_array` ``(..., 4)`` and :meth:`from_scalar_vector`. The constants
    ``Quaternion.one, .i, .j, .k`` are the basis.
    """

    __slots__ = ("_c",)
    _c: NDArray[np.floating]
    __hash__ = None  # type: ignore[assignment]

    one: Quaternion
    i: Quaternion
    j: Quaternion
    k: Quaternion

    def __init__(self, w: ArrayLike = 0.0, x: ArrayLike = 0.0, y: ArrayLike = 0.0, z: ArrayLike = 0.0) -> None:
        parts = [as_array(p, (), name) for p, name in zip((w, x, y, z), "wxyz")]
        try:
            parts = np.broadcast_arrays(*parts)
        except ValueError:
            raise ValueError(f"component shapes {[p.shape for p in parts]} do not broadcast") from None
        self._c = np.stack(parts, axis=-1)

    @classmethod
    def from_array(cls, components: ArrayLike) -> Quaternion:
        """From ``(..., 4)`` components ``(w, x, y, z)`` (copied)."""
        c = as_array(components, (4,), "quaternion components")
        return _wrap(A.copy(c) if A.foreign(c) else np.array(c))

    @classmethod
    def from_scalar_vector(cls, scalar: ArrayLike, vector: ArrayLike) -> Quaternion:
        """From a scalar part ``(...)`` and a vector part ``(..., 3)``."""
        v = as_array(vector, (3,), "vector parts")
        s = as_array(scalar, (), "scalar parts")
        return cls(s, v[..., 0], v[..., 1], v[..., 2])

    # -- components -----------------------------------------------------------------

    w = property(lambda self: A.copy(self._c[..., 0]), doc="Scalar part ``(...)``.")
    x = property(lambda self: A.copy(self._c[..., 1]), doc="``i`` component ``(...)``.")
    y = property(lambda self: A.copy(self._c[..., 2]), doc="``j`` component ``(...)``.")
    z = property(lambda self: A.copy(self._c[..., 3]), doc="``k`` component ``(...)``.")
    scalar = w
    vector = property(lambda self: A.copy(self._c[..., 1:]), doc="Vector part ``(..., 3)``.")
    components = property(lambda self: A.copy(self._c), doc="``(..., 4)`` array ``(w, x, y, z)``.")

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self._c.shape)[:-1]

    @property
    def dtype(self) -> np.dtype:
        return self._c.dtype

    # -- algebra -------------------------------------------------------------------------

    def _lift(self, r: NDArray[np.floating]) -> NDArray[np.floating]:
        """A real array as quaternion components ``(r, 0, 0, 0)``."""
        if A.foreign(r) or A.foreign(self._c):
            xp = namespace(r, self._c)
            r = r if A.foreign(r) else xp.asarray(r.tolist(), dtype=self._c.dtype)  # a number or numpy array
            z = xp.zeros_like(r)
            return xp.stack([r, z, z, z], axis=-1)
        c = np.zeros(r.shape + (4,), dtype=np.result_type(r, self._c))
        c[..., 0] = r
        return c

    def _other(self, other: Any) -> NDArray[np.floating] | None:
        if isinstance(other, Quaternion):
            return other._c
        r = _real(other)
        return None if r is None else self._lift(r)

    def __add__(self, other: Any) -> Quaternion:
        o = self._other(other)
        return NotImplemented if o is None else _wrap(self._c + o)

    __radd__ = __add__

    def __sub__(self, other: Any) -> Quaternion:
        o = self._other(other)
        return NotImplemented if o is None else _wrap(self._c - o)

    def __rsub__(self, other: Any) -> Quaternion:
        o = self._other(other)
        return NotImplemented if o is None else _wrap(o - self._c)

    def __neg__(self) -> Quaternion:
        return _wrap(-self._c)

    def __pos__(self) -> Quaternion:
        return self

    def __mul__(self, other: Any) -> Quaternion:
        if isinstance(other, Quaternion):
            return _wrap(F.quat_multiply(self._c, other._c))
        return self._scaled(other)

    def __rmul__(self, other: Any) -> Quaternion:
        return self._scaled(other)

    def _scaled(self, other: Any) -> Quaternion:
        if isinstance(other, numbers.Real) and A.foreign(self._c):
            return _wrap(self._c * float(other))  # a number joins any library's array as it is
        r = _real(other)
        return NotImplemented if r is None else _wrap(self._c * r[..., None])

    def __truediv__(self, other: Any) -> Quaternion:
        if isinstance(other, Quaternion):
            return self * other.inverse()
        r = _real(other)
        if r is None:
            return NotImplemented
        if not np.all(np.isfinite(r) & (r != 0)):
            raise ValueError(f"cannot divide a quaternion by zero or a non-finite number: got {r.tolist()}")
        return _wrap(self._c / r[..., None])

    def __rtruediv__(self, other: Any) -> Quaternion:
        r = _real(other)
        return NotImplemented if r is None else self.inverse() * r

    def __pow__(self, t: Any) -> Quaternion:
        """Real power ``q^t = exp(t log q)``, broadcasting ``t`` (finite; ValueError
        naming the first NaN or infinity); ``0^t`` is 0 for ``t > 0``."""
        r = _real(t)
        if r is None:
            return NotImplemented
        return _wrap(F.quat_real_power(self._c, finite(r, "exponents")))

    def __eq__(self, other: object) -> Any:
        o = self._other(other)
        return NotImplemented if o is None else A.all_last(self._c == o)

    def __ne__(self, other: object) -> Any:
        eq = self.__eq__(other)
        return eq if eq is NotImplemented else ~eq

    def conjugate(self) -> Quaternion:
        """``w - x i - y j - z k``."""
        return _wrap(F.quat_conjugate(self._c))

    def norm(self) -> NDArray[np.floating]:
        """``|q|`` ``(...)``, safe against overflow and underflow."""
        return F.quat_norm(self._c)

    __abs__ = norm

    def normalized(self) -> Quaternion:
        """``q / |q|``; ValueError for a zero or non-finite quaternion."""
        _nonzero(self._c, "normalise")
        return _wrap(F.quat_normalize(self._c))

    def inverse(self) -> Quaternion:
        """``q* / |q|^2``; ValueError for a zero or non-finite quaternion."""
        _nonzero(self._c, "invert")
        return _wrap(F.quat_inverse(self._c))

    def dot(self, other: Quaternion) -> NDArray[np.floating]:
        """Euclidean dot product of the components ``(...)``."""
        return F.quat_dot(self._c, other._c)

    def exp(self) -> Quaternion:
        return _wrap(F.quat_exp(self._c))

    def log(self) -> Quaternion:
        """Principal logarithm; ValueError for zero. For negative reals it is ``log|q| + pi i``."""
        return _wrap(F.quat_log(self._c))

    def polar(self) -> tuple[NDArray[np.floating], NDArray[np.floating], NDArray[np.floating]]:
        """``(|q|, angle, axis)`` with ``q = |q| (cos angle + axis sin angle)``.

        ``angle`` is in [0, pi] and ``axis`` a unit vector ``(..., 3)``; where the vector part
        is zero the axis is x. ValueError for a zero or non-finite quaternion.
        """
        _nonzero(self._c, "take the polar form of")
        return F.quat_polar(self._c)

    # -- batch behaviour ---------------------------------------------------------------

    def __len__(self) -> int:
        if self._c.ndim == 1:
            raise TypeError("a single quaternion (shape ()) has no len()")
        return self._c.shape[0]

    def __getitem__(self, index: Any) -> Quaternion:
        if self._c.ndim == 1:
            raise TypeError("a single quaternion (shape ()) cannot be indexed")
        idx = index if isinstance(index, tuple) else (index,)
        np.broadcast_to(np.False_, self.shape)[idx]  # IndexError if it reaches past the batch axes
        if any(e is Ellipsis for e in idx):
            idx = idx + (slice(None),)
        elif A.foreign(self._c):
            idx = idx + (Ellipsis,)  # the array API specifies no implicit trailing axes
        return _wrap(self._c[idx])

    def __iter__(self) -> Iterator[Quaternion]:
        for n in range(len(self)):
            yield _wrap(self._c[n])

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        return (_wrap, (self._c,))

    def __repr__(self) -> str:
        if A.foreign(self._c):
            return f"Quaternion.from_array({A.text(self._c)})  # (w, x, y, z), shape {self.shape}"
        if self._c.ndim == 1:
            w, x, y, z = self._c.tolist()
            return f"Quaternion({w!r}, {x!r}, {y!r}, {z!r})"
        body = np.array2string(self._c, separator=", ", precision=17, threshold=24, prefix="    ")
        return f"Quaternion.from_array({body})  # (w, x, y, z), shape {self.shape}"


one = Quaternion(1.0)
i = Quaternion(0.0, 1.0)
j = Quaternion(0.0, 0.0, 1.0)
k = Quaternion(0.0, 0.0, 0.0, 1.0)
Quaternion.one, Quaternion.i, Quaternion.j, Quaternion.k = one, i, j, k
