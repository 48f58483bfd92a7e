"""Input validation shared by the facades and the functional layer: what was expected,
what arrived; and the one way the library warns."""

from __future__ import annotations

import math
import operator
import os
import sys
import warnings
from typing import Any

import numpy as np

from ._backend import as_float, check, foreign, namespace, row_text, where_text

_F64 = np.dtype(np.float64)
_F32 = np.dtype(np.float32)


class OrientationWarning(UserWarning):
    """Warnings from ``orientation`` (non-orthonormal matrices, gimbal lock, ...).

    Silence with ``warnings.simplefilter("ignore", OrientationWarning)`` or escalate with
    ``"error"``; most functions that warn also take a keyword to raise or ignore instead.
    """


class ConvergenceWarning(OrientationWarning):
    """An iteration stopped at its bound before its step fell below the tolerance, so the
    result is its last iterate rather than the solution: ``mean(method="geodesic")`` and
    ``mean(method="median")`` when ``max_iterations`` runs out.

    Raise ``max_iterations`` or ``tol``, or ask for ``return_info=True`` and check
    ``MeanInfo.converged`` yourself (no warning then). Silence with
    ``warnings.simplefilter("ignore", ConvergenceWarning)``, escalate with ``"error"``.
    """


def _foreign_array(x: Any, tail: tuple[int, ...], name: str) -> Any:
    """:func:`as_array` for a :func:`foreign` array: the same checks, the array kept in
    its library and on its device (integers become float64)."""
    xp = namespace(x)
    try:
        a = as_float(xp, x)
    except TypeError:
        raise TypeError(f"expected real numbers for {name}, got an array of dtype {x.dtype}") from None
    k = len(tail)
    shape = tuple(a.shape)
    if a.ndim < k or shape[a.ndim - k :] != tail:
        raise ValueError(f"expected {name} of shape {shape_text(tail)}, got {shape}")
    return a


def shape_text(tail: tuple[int, ...]) -> str:
    return "(" + ", ".join(["..."] + [str(n) for n in tail]) + ")"


def as_array(x: Any, tail: tuple[int, ...], name: str) -> np.ndarray:
    """``x`` as a float32 or float64 array whose trailing axes are ``tail``.

    float32 stays float32; integers and other real types become float64. Anything else
    (strings, booleans, complex, ragged lists) is a TypeError or ValueError that says
    what was expected and what arrived.
    """
    if type(x) is np.ndarray:
        a = x
    elif foreign(x):
        return _foreign_array(x, tail, name)
    else:
        try:
            a = np.asarray(x)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"expected {name} as an array of real numbers of shape {shape_text(tail)}, "
                f"got {type(x).__name__} that is not a regular array ({exc})"
            ) from None
    dt = a.dtype
    if dt != _F64 and dt != _F32:
        if dt.kind in "iuf":
            a = a.astype(_F64)
        elif dt.kind == "O":
            try:
                if any(v is None for v in a.flat):  # astype would make None a silent NaN
                    raise TypeError
                a = a.astype(_F64)
            except (TypeError, ValueError):
                raise TypeError(f"expected real numbers for {name}, got {_first_not_real(a)}") from None
        else:
            raise TypeError(f"expected real numbers for {name}, got an array of dtype {dt}")
    k = len(tail)
    if a.ndim < k or a.shape[a.ndim - k :] != tail:
        raise ValueError(f"expected {name} of shape {shape_text(tail)}, got {a.shape}")
    return a


def _first_not_real(a: np.ndarray) -> str:
    """The first element of an object array that is None or no real number, and where it is."""
    for i, v in enumerate(a.flat):
        try:
            if v is not None:
                float(v)
                continue
        except (TypeError, ValueError):
            pass
        if a.ndim == 0:
            return repr(v)
        index = np.unravel_index(i, a.shape)
        return f"{v!r} at index {int(index[0]) if a.ndim == 1 else tuple(map(int, index))}"
    return f"objects such as {a.flat[0]!r}"  # each converts alone, not all together


def as_shape(shape: Any) -> tuple[int, ...]:
    """A batch shape from an int or a sequence of ints."""
    try:
        return (operator.index(shape),) if not isinstance(shape, tuple | list) else tuple(map(operator.index, shape))
    except TypeError:
        raise TypeError(f"expected a shape (an int or a tuple of ints), got {shape!r}") from None


def choice(value: str, name: str, options: tuple[str, ...]) -> str:
    if value not in options:
        raise ValueError(f"expected {name} to be one of {', '.join(map(repr, options))}; got {value!r}")
    return value


def finite(x: Any, name: str) -> np.ndarray:
    """``x`` as a float array of any shape whose entries are all finite; the first NaN or
    infinity is a ValueError naming its index."""
    a = as_array(x, (), name)
    if type(a) is np.ndarray and a.ndim == 0 and math.isfinite(a.item()):
        return a  # one value: no reduction
    if foreign(a):
        check(a, ~namespace(a).isfinite(a), lambda i: f"expected finite {name}, got {row_text(a, i, 0)}{where_text(i)}")
        return a
    bad = ~np.isfinite(a)
    if np.any(bad):
        idx = np.argwhere(np.atleast_1d(bad))[0]
        where = f" at index {tuple(int(i) for i in idx)}" if a.ndim else ""
        raise ValueError(f"expected finite {name}, got {np.atleast_1d(a)[tuple(idx)]}{where}")
    return a


_PACKAGE = os.path.dirname(os.path.abspath(__file__)) + os.sep


def warn(message: str, category: type[OrientationWarning] = OrientationWarning) -> None:
    """An OrientationWarning (or ``category``, a subclass) attributed to the caller's own
    line: the first frame outside this package, however many of its layers the call went
    through."""
    frame, level = sys._getframe(1), 2
    while frame.f_back is not None and frame.f_code.co_filename.startswith(_PACKAGE):
        frame, level = frame.f_back, level + 1
    warnings.warn(message, category, stacklevel=level)
