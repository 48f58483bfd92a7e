"""Array operations the formulas of :mod:`orientation.xp` call many times per call, with
the least Python between them: at a thousand rows an eager library's time goes to
launching operations, so each one counts.

No formula of a rotation is here.
"""

from __future__ import annotations

from typing import Any

from .. import _backend
from .._backend import cross  # noqa: F401  (the formulas import it from here)

__all__: list[str] = []


def stack(xp: Any, cs: list[Any]) -> Any:
    """Components back into an array ``(..., len(cs))``: :func:`orientation._backend.stack`
    without its broadcasting when every component has the same shape (the usual case)."""
    shape = cs[0].shape
    for c in cs[1:]:
        if c.shape != shape:
            return _backend.stack(xp, cs)
    return xp.stack(cs, axis=-1)


def recip(xp: Any, a: Any) -> Any:
    """``1 / a``: torch's own ``reciprocal`` (``1.0 / tensor`` goes through a Python
    wrapper that calls it), the division elsewhere."""
    return xp.reciprocal(a) if _backend.is_torch(xp) else 1.0 / a


def floor(xp: Any, a: Any, lo: float) -> Any:
    """``max(a, lo)`` for a number ``lo`` (one operation on torch)."""
    if _backend.is_torch(xp):
        return xp.clamp_min(a, lo)
    return xp.where(a > lo, a, xp.full_like(a, lo))


def parts(a: Any, n: int, contiguous: bool = False) -> list[Any]:
    """The ``n`` components along the last axis of ``a``: :func:`orientation._backend.parts`.

    ``contiguous``: on torch they are first copied to contiguous rows (one copy), for
    the nine entries of a matrix, each of which enters many operations: at 10^6 rows
    an operation on a strided component costs several times one on contiguous memory.
    For a quaternion's or a vector's components the copy costs more than it saves
    (at a thousand rows it is three more calls; at 10^6 a fresh block of memory)."""
    if contiguous and type(a).__module__.startswith("torch") and a.ndim > 1:
        return list(a.movedim(-1, 0).contiguous().unbind(0))
    return _backend.parts(a, n)


def cat(xp: Any, arrays: list[Any], axis: int = -1) -> Any:
    """``arrays`` joined along ``axis`` (torch's ``cat``, the array API's ``concat``)."""
    return xp.cat(arrays, axis) if _backend.is_torch(xp) else xp.concat(arrays, axis=axis)


def amax(xp: Any, a: Any, axis: Any, keepdims: bool = False) -> Any:
    """The largest entry along ``axis`` (an int or a tuple): torch's ``amax`` (its ``max``
    with an axis returns indices too), the array API's ``max`` elsewhere."""
    if _backend.is_torch(xp):
        return xp.amax(a, dim=axis, keepdim=keepdims)
    return xp.max(a, axis=axis, keepdims=keepdims)


def count(xp: Any, mask: Any) -> int:
    """How many entries of a boolean array are True (read from the device)."""
    return int(xp.sum(mask.to(xp.int64) if _backend.is_torch(xp) else xp.astype(mask, xp.int64)))


def permute(xp: Any, a: Any, axes: tuple[int, ...]) -> Any:
    """``a`` with its axes in the order ``axes`` (torch's ``permute``, the array API's ``permute_dims``)."""
    return a.permute(axes) if _backend.is_torch(xp) else xp.permute_dims(a, axes)
