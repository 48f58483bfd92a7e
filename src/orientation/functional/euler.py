"""Euler and Davenport angles: sequences, conversions, gimbal lock, continuity.

A sequence names up to three axes and whether they are intrinsic (each rotation about
an axis of the frame the previous ones moved) or extrinsic (about fixed axes). The
scipy string form is accepted everywhere: UPPER CASE is intrinsic and lower case is
extrinsic, so ``"ZYX"`` is intrinsic z-y'-x'' (yaw, pitch, roll) and ``"xyz"`` is the
same rotation as extrinsic x, then y, then z. :class:`EulerSequence` says it in words.

Angles are in the sequence's order. Intrinsic ``"ZYX"`` with ``(a, b, c)`` is
``R = Rz(a) Ry(b) Rx(c)``; extrinsic ``"xyz"`` with ``(a, b, c)`` is
``R = Rz(c) Ry(b) Rx(a)``. Active rotations of column vectors, quaternions
``(w, x, y, z)``.

Ranges returned by :func:`euler_from_quat`: the first and third angles lie in
(-pi, pi]; the middle angle in [-pi/2, pi/2] for Tait-Bryan sequences (three distinct
axes) and in [0, pi] for proper Euler sequences (first axis = last axis).

Gimbal lock is the middle angle at +-pi/2 (Tait-Bryan) or 0, pi (proper), where the
rotation fixes only the sum or the difference of the first and third angles. Within
``lock_tol`` (4 eps of the dtype by default) of it the third angle is set to 0 and the
first carries the whole rotation about the locked axis; how many rotations that
concerned is reported by ``gimbal`` ("warn", "raise" or "ignore"). Anywhere else,
however close to the lock, the angles reproduce the rotation to rounding (the split
between the first and third angle is then sensitive: it moves by about
``eps / distance`` under a rounding-size change of the rotation). :func:`gimbal_lock`
gives the distance of each rotation to the lock and a mask for a tolerance of your own.

Formulas: ``orientation._kernels.euler``. Angles and quaternions are float32 or float64
numpy arrays (the facades validate); sequences are strings or :class:`EulerSequence`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._kernels import euler as _ke
from .._validate import choice, warn
from ._seam import array_api
from ._plumbing import DEG_PER_RAD, F64, c_twin, map_rows

__all__ = [
    "EulerSequence", "SEQUENCES", "quat_from_euler", "euler_from_quat", "gimbal_lock", "lock_tolerance",
    "quat_from_davenport", "davenport_from_quat", "nearest_euler", "unwrap_euler", "interpolate_euler",
]  # fmt: skip

SEQUENCES = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ")
"""The twelve three-axis sequences: six Tait-Bryan, then six proper Euler."""

_AXIS = {"X": 0, "Y": 1, "Z": 2}
_KINDS = ("intrinsic", "extrinsic")


def _sequence_error(seq: Any, why: str) -> ValueError:
    return ValueError(
        f"invalid Euler sequence {seq!r}: {why}. Expected 1 to 3 of the axes x, y, z with no axis "
        "twice in a row, all UPPER CASE for intrinsic or all lower case for extrinsic (scipy's rule); "
        f"the three-axis sequences are {' '.join(SEQUENCES)} (or lower case)"
    )


@dataclass(frozen=True)
class EulerSequence:
    """An axis sequence and whether it is intrinsic or extrinsic; frozen and hashable.

    Parameters
    ----------
    axes : str
        1 to 3 letters from x, y, z (either case), no axis twice in a row: ``"ZYX"``.
    kind : {"intrinsic", "extrinsic"}
        Intrinsic rotations turn about the axes of the moving frame (``R = R1 R2 R3``);
        extrinsic ones about fixed axes, in order (``R = R3 R2 R1``).

    Examples
    --------
    >>> EulerSequence("ZYX", "intrinsic")
    EulerSequence('ZYX', 'intrinsic')
    >>> EulerSequence.parse("xyz")
    EulerSequence('XYZ', 'extrinsic')
    """

    axes: str
    kind: str

    def __post_init__(self) -> None:
        if not isinstance(self.axes, str):
            raise TypeError(f"expected the axes as a string such as 'ZYX', got {type(self.axes).__name__}")
        axes = self.axes.upper()
        if not 1 <= len(axes) <= 3 or any(a not in _AXIS for a in axes):
            raise _sequence_error(self.axes, "unknown axis letters or wrong length")
        if any(a == b for a, b in zip(axes, axes[1:])):
            raise _sequence_error(self.axes, "an axis repeats twice in a row, which is one rotation, not two")
        choice(self.kind, "kind", _KINDS)
        object.__setattr__(self, "axes", axes)

    @classmethod
    def parse(cls, seq: str | EulerSequence) -> EulerSequence:
        """A sequence from scipy's string form (UPPER = intrinsic, lower = extrinsic)."""
        if isinstance(seq, EulerSequence):
            return seq
        try:
            return _parse(seq)
        except TypeError:
            raise _not_a_sequence(seq) from None  # unhashable, so no string

    @property
    def intrinsic(self) -> bool:
        return self.kind == "intrinsic"

    @property
    def extrinsic(self) -> bool:
        return self.kind == "extrinsic"

    @property
    def proper(self) -> bool:
        """Whether the first axis is also the last (ZXZ, ...): the middle angle is in [0, pi]."""
        return len(self.axes) == 3 and self.axes[0] == self.axes[2]

    @property
    def scipy(self) -> str:
        """The same sequence in scipy's string form."""
        return self.axes if self.intrinsic else self.axes.lower()

    @property
    def indices(self) -> tuple[int, ...]:
        return tuple(_AXIS[a] for a in self.axes)

    def three_axes(self, what: str) -> tuple[int, int, int]:
        """The axis indices of a three-axis sequence; ValueError saying ``what`` needs one otherwise."""
        if len(self.axes) != 3:
            raise ValueError(f"{what} needs a three-axis sequence, got {self!r}")
        i, j, k = self.indices
        return i, j, k

    def __repr__(self) -> str:
        return f"EulerSequence({self.axes!r}, {self.kind!r})"

    def __str__(self) -> str:
        if self.intrinsic:
            return "intrinsic " + "-".join(a + "'" * n for n, a in enumerate(self.axes))
        return "extrinsic " + "-".join(self.axes.lower())


def _not_a_sequence(seq: Any) -> TypeError:
    return TypeError(f"expected an Euler sequence as a string such as 'ZYX' or an EulerSequence, got {seq!r}")


@functools.lru_cache(maxsize=256)
def _parse(seq: Any) -> EulerSequence:
    if not isinstance(seq, str):
        raise _not_a_sequence(seq)
    if seq.isupper():
        return EulerSequence(seq, "intrinsic")
    if seq.islower():
        return EulerSequence(seq, "extrinsic")
    raise _sequence_error(seq, "mixed upper and lower case, so neither intrinsic nor extrinsic")


_LOCK_TOL = {np.dtype(np.float64): 4.0 * float(np.finfo(np.float64).eps),
             np.dtype(np.float32): 4.0 * float(np.finfo(np.float32).eps)}  # fmt: skip


_LOCK_TOL_64 = _LOCK_TOL[F64]


def lock_tolerance(dtype: np.dtype, tol: float | None = None) -> float:
    """The distance to gimbal lock (radians) within which :func:`euler_from_quat` counts a
    rotation of ``dtype`` as locked: ``tol`` if given, else 4 eps of the dtype."""
    return _LOCK_TOL.get(dtype, _LOCK_TOL_64) if tol is None else float(tol)


_PLANS: dict[Any, tuple[EulerSequence, int, int, int, bool]] = {}  # valid sequences only: a few dozen


def _plan(seq: Any) -> tuple[EulerSequence, int, int, int, bool]:
    """The parsed sequence with its padded axis indices (-1 for absent axes)."""
    try:
        plan = _PLANS.get(seq)
    except TypeError:
        raise _not_a_sequence(seq) from None  # unhashable, so no string
    if plan is None:
        s = EulerSequence.parse(seq)
        i, j, k = s.indices + (-1,) * (3 - len(s.axes))
        plan = _PLANS[seq] = s, i, j, k, s.intrinsic
    return plan


def _report(n_locked: int, size: int, seq: Any, gimbal: str) -> None:
    if n_locked and gimbal != "ignore":
        message = (
            # "Gimbal lock detected" first: the words scipy's warning begins with, which filters match
            f"Gimbal lock detected: {n_locked} of {size} rotations are at gimbal lock for {seq}: only the sum "
            "or difference of the "
            "first and third angles is determined, so the third angle was set to 0 and the first carries "
            "the whole rotation about the locked axis"
        )
        if gimbal == "raise":
            raise ValueError(message + "; gimbal='warn' or 'ignore' returns such angles")
        warn(message + "; gimbal='ignore' silences this, gimbal='raise' makes it an error")


@c_twin
def quat_from_euler_one(
    angles: np.ndarray, i: int, j: int, k: int, intrinsic: bool, degrees: bool
) -> np.ndarray | None:
    """The unit quaternion ``(4,)`` of three Euler angles ``(3,)`` about basis axes
    ``(i, j, k)``, in their dtype; None where an angle is not finite."""
    a, b, c = angles.tolist()
    w, x, y, z, status = _ke.quat_from_euler(a, b, c, i, j, k, intrinsic, degrees)
    return np.array((w, x, y, z), angles.dtype) if status == _ke.OK else None


@array_api
def quat_from_euler(
    seq: str | EulerSequence, angles: np.ndarray, *, degrees: bool = False, out: np.ndarray | None = None
) -> np.ndarray:
    """Unit quaternions ``(..., 4)`` of Euler angles.

    Parameters
    ----------
    seq : str or EulerSequence
        1 to 3 axes (scipy string form or an :class:`EulerSequence`).
    angles : ndarray, shape (..., n) for n axes, or (...) for one axis
        In the sequence's order; degrees are reduced exactly (multiples of 90 degrees
        give exact quaternions). NaN or infinity is a ValueError naming the index.
    out : ndarray, optional
        An array of the result's shape and dtype to write it into and return (numpy only;
        see the module docstring of :mod:`orientation.functional`).
    """
    s, i, j, k, intrinsic = _plan(seq)
    deg = bool(degrees)
    n = len(s.axes)
    if angles.ndim == 1 and n == 3 and angles.shape[0] == 3 and out is None:
        q = quat_from_euler_one(angles, i, j, k, intrinsic, deg)
        if q is not None:
            return q
    if n == 1:
        angles = angles[..., None]
    elif angles.ndim == 0 or angles.shape[-1] != n:
        raise ValueError(f"expected angles of shape (..., {n}) for the {n}-axis sequence {s}, got {angles.shape}")
    if n < 3:
        angles = np.concatenate([angles, np.zeros(angles.shape[:-1] + (3 - n,), angles.dtype)], axis=-1)
    return map_rows(
        lambda a, b, c: _ke.quat_from_euler(a, b, c, i, j, k, intrinsic, deg),
        lambda rows, out: _ke.quat_from_euler_rows(rows, out, i, j, k, intrinsic, deg),
        [(angles, 1)], [(4,)], "Euler angles", status=True, out=out,
    )[0]  # fmt: skip


@c_twin
def euler_from_quat_one(
    q: np.ndarray, i: int, j: int, k: int, intrinsic: bool, scale: float, lock_tol: float
) -> tuple[np.ndarray, bool]:
    """Euler angles ``(3,)`` of one unit quaternion ``(4,)``, in its dtype, about basis
    axes ``(i, j, k)``, and whether it is within ``lock_tol`` of gimbal lock."""
    w, x, y, z = q.tolist()
    t1, t2, t3, locked = _ke.euler_from_quat(w, x, y, z, i, j, k, intrinsic, scale, lock_tol)
    return np.array((t1, t2, t3), q.dtype), locked


@array_api
def euler_from_quat(
    q: np.ndarray,
    seq: str | EulerSequence,
    degrees: bool = False,
    gimbal: str = "warn",
    lock_tol: float | None = None,
    *,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Euler angles ``(..., 3)`` of unit quaternions ``(..., 4)``, in the sequence's order.

    Ranges and the gimbal-lock rule are in the module docstring. ``gimbal`` is "warn"
    (one warning per call naming how many rotations), "raise" (ValueError) or "ignore".
    ``lock_tol`` (radians) is the distance to the singularity below which a rotation counts
    as locked; 4 eps of the dtype by default. (The options may be passed by position too:
    ``Rotation.as_euler`` does, a keyword call costing a single item 4%.) ``out``: an
    array of the result's shape and dtype to write it into and return (numpy only; see
    the module docstring of :mod:`orientation.functional`).
    """
    s, i, j, k, intrinsic = _plan(seq)
    if k < 0:
        s.three_axes("as_euler")
    if gimbal != "warn":
        choice(gimbal, "gimbal", ("warn", "raise", "ignore"))
    scale = DEG_PER_RAD if degrees else 1.0
    dtype = q.dtype
    # lock_tolerance with its float64 case first: the call alone would cost a single as_euler 8%
    tol = (_LOCK_TOL_64 if dtype is F64 else lock_tolerance(dtype)) if lock_tol is None else float(lock_tol)
    if q.ndim == 1 and out is None:
        angles, locked = euler_from_quat_one(q, i, j, k, intrinsic, scale, tol)
        if locked:
            _report(1, 1, s, gimbal)
        return angles
    angles, n_locked = _angles(q, i, j, k, intrinsic, scale, tol, out)
    _report(n_locked, q.size // 4, s, gimbal)
    return angles


def euler_from_quat_counted(
    q: np.ndarray, seq: str | EulerSequence, degrees: bool = False, lock_tol: float | None = None
) -> tuple[np.ndarray, int]:
    """:func:`euler_from_quat` (numpy arrays) without the gimbal-lock warning: the angles
    and how many of the rotations are at gimbal lock.

    For callers that report gimbal lock themselves from several threads at once (the
    command's conversion of a file): a warning filter is the whole process's, so one
    thread catching its warnings may catch another's or miss its own.
    """
    s, i, j, k, intrinsic = _plan(seq)
    if k < 0:
        s.three_axes("as_euler")
    return _angles(q, i, j, k, intrinsic, DEG_PER_RAD if degrees else 1.0, lock_tolerance(q.dtype, lock_tol))


def _angles(
    q: np.ndarray, i: int, j: int, k: int, intrinsic: bool, scale: float, tol: float, out: np.ndarray | None = None
) -> tuple[np.ndarray, int]:
    box = [0]

    def one(w: float, x: float, y: float, z: float) -> tuple[float, ...]:
        r = _ke.euler_from_quat(w, x, y, z, i, j, k, intrinsic, scale, tol)
        box[0] = int(r[3])
        return r

    def loop(rows: np.ndarray, out: np.ndarray) -> None:
        box[0] = _ke.euler_from_quat_rows(rows, out, i, j, k, intrinsic, scale, tol)

    angles = map_rows(one, loop, [(q, 1)], [(3,)], out=out)[0]
    return angles, box[0]


def gimbal_lock(
    q: np.ndarray, seq: str | EulerSequence, *, tol: float | None = None, degrees: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Which rotations are at gimbal lock for ``seq``, and how far each is from it.

    Returns
    -------
    locked : ndarray of bool, shape (...)
        ``distance <= tol``; ``tol`` defaults to the ``lock_tol`` of
        :func:`euler_from_quat`, so ``locked`` marks exactly the rotations whose third
        angle that function sets to 0.
    distance : ndarray, shape (...)
        Angle in [0, pi/2] from the middle Euler angle to the nearest singular value,
        accurate to rounding however small.
    """
    s = EulerSequence.parse(seq)
    i, j, k = s.three_axes("gimbal_lock")
    intrinsic = s.intrinsic
    dist = map_rows(
        lambda w, x, y, z: _ke.euler_lock_distance(w, x, y, z, i, j, k, intrinsic),
        lambda rows, out: _ke.euler_lock_distance_rows(rows, out, i, j, k, intrinsic),
        [(q, 1)], [()],
    )[0]  # fmt: skip
    limit = lock_tolerance(q.dtype, tol / DEG_PER_RAD if degrees and tol is not None else tol)
    # The kernels test tan(d/2) <= tol/2; for tol of a few eps that is d <= tol.
    locked = np.asarray(dist <= limit)
    return (locked if locked.ndim else locked[()]), (dist * DEG_PER_RAD if degrees else dist)


def _davenport_axes(axes: np.ndarray) -> np.ndarray:
    a = np.asarray(axes, dtype=np.float64)
    if a.shape != (3, 3):
        raise ValueError(f"expected three axes as an array of shape (3, 3), got {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError("expected finite axes, got NaN or infinity")
    n = np.linalg.norm(a, axis=1)
    if (n == 0).any():
        raise ValueError(f"expected nonzero axes, got {a.tolist()}")
    a = a / n[:, None]
    tol = 16 * np.finfo(np.float64).eps
    if abs(a[0] @ a[1]) > tol or abs(a[1] @ a[2]) > tol:
        raise ValueError(
            "expected Davenport axes with the second orthogonal to the first and to the third, got dot products "
            f"{a[0] @ a[1]:.3g} and {a[1] @ a[2]:.3g}"
        )
    return a


def _davenport_name(n: np.ndarray, kind: str) -> str:
    """Unit axes ``n`` ``(3, 3)`` as the gimbal-lock warning names them."""
    return f"the Davenport axes {n.tolist()} ({kind})"


@array_api
def quat_from_davenport(axes: np.ndarray, kind: str, angles: np.ndarray, *, degrees: bool = False) -> np.ndarray:
    """Unit quaternions ``(..., 4)`` of rotations by ``angles`` ``(..., 3)`` about three axes.

    ``axes`` is ``(3, 3)``, one axis per row (normalised here), each successive pair
    orthogonal; ``kind`` is "intrinsic" or "extrinsic". Arrays of another library go to
    :func:`orientation.xp.quat_from_davenport` (axes of that library may be batched).
    """
    n = _davenport_axes(axes)
    intrinsic, deg = choice(kind, "kind", _KINDS) == "intrinsic", bool(degrees)
    if angles.ndim == 0 or angles.shape[-1] != 3:
        raise ValueError(f"expected angles of shape (..., 3), got {angles.shape}")
    flat = n.ravel().tolist()
    return map_rows(
        lambda a, b, c: _ke.quat_from_davenport(a, b, c, *flat, intrinsic, deg),
        lambda rows, out: _ke.quat_from_davenport_rows(rows, out, n, intrinsic, deg),
        [(angles, 1)], [(4,)], "Davenport angles", status=True,
    )[0]  # fmt: skip


@array_api
def davenport_from_quat(
    q: np.ndarray, axes: np.ndarray, kind: str, *, degrees: bool = False, gimbal: str = "warn",
    lock_tol: float | None = None,
) -> np.ndarray:
    """Davenport angles ``(..., 3)`` about ``axes`` of unit quaternions ``(..., 4)``.

    The first and third angles are in (-pi, pi]; the middle one in ``[-lam, pi - lam]``
    where ``lam >= 0`` and ``[-pi - lam, -lam]`` where ``lam < 0``, ``lam`` the signed
    angle ``atan2((n1 x n2) . n3, n1 . n3)`` from the first axis ``n1`` to the third
    ``n3`` about the second ``n2``, taken in the extrinsic order (an intrinsic
    sequence's axes reversed), as scipy's ``as_davenport``. Gimbal lock is handled as by
    :func:`euler_from_quat`.
    """
    n = _davenport_axes(axes)
    intrinsic = choice(kind, "kind", _KINDS) == "intrinsic"
    choice(gimbal, "gimbal", ("warn", "raise", "ignore"))
    n1, n2, n3 = (n[2], n[1], n[0]) if intrinsic else (n[0], n[1], n[2])
    lam = math.atan2(float(np.cross(n1, n2) @ n3), float(n1 @ n3))
    flip = lam < 0.0
    if flip:
        n2, lam = -n2, -lam
    scale, tol = DEG_PER_RAD if degrees else 1.0, lock_tolerance(q.dtype, lock_tol)
    a1, a2 = n1.tolist(), n2.tolist()
    box = [0]

    def one(w: float, x: float, y: float, z: float) -> tuple[float, ...]:
        r = _ke.davenport_from_quat(w, x, y, z, *a1, *a2, lam, flip, intrinsic, scale, tol)
        box[0] = int(r[3])
        return r

    def loop(rows: np.ndarray, out: np.ndarray) -> None:
        box[0] = _ke.davenport_from_quat_rows(rows, out, n1, n2, lam, flip, intrinsic, scale, tol)

    angles = map_rows(one, loop, [(q, 1)], [(3,)])[0]
    _report(box[0], q.size // 4, _davenport_name(n, kind), gimbal)
    return angles


# -- continuity ------------------------------------------------------------------------


def _equivalence(seq: str | EulerSequence, degrees: bool) -> tuple[bool, float, float, float]:
    s = EulerSequence.parse(seq)
    i, j, k = s.three_axes("Euler angle continuity")
    half = 180.0 if degrees else math.pi
    # the kernels' sign: that of the permutation in extrinsic order (reversed if intrinsic)
    first = k if s.intrinsic else i
    sign3 = 1.0 if s.proper or (j - first) % 3 == 1 else -1.0
    # The angle-space tolerance at the lock; twice the kernels' so every row they locked counts.
    return s.proper, sign3, half, 8.0 * float(np.finfo(np.float64).eps) * (DEG_PER_RAD if degrees else 1.0)


def nearest_euler(angles: np.ndarray, hint: np.ndarray, seq: str | EulerSequence, *, degrees: bool = False) -> np.ndarray:
    """Of the Euler triples equal as rotations to ``angles`` ``(..., 3)``, the nearest to ``hint``.

    Nearness is the Euclidean distance of the triples; results may leave the standard
    ranges (a 2 pi shift is allowed), which is what continuous curves need. At gimbal
    lock the free split of the first and third angle is chosen nearest to the hint.
    Shapes broadcast.
    """
    proper, sign3, half, tol = _equivalence(seq, degrees)
    return map_rows(
        lambda a, b, c, d, e, f: _ke.nearest_equivalent(a, b, c, d, e, f, proper, sign3, half, tol),
        lambda t, h, out: _ke.nearest_rows(t, h, out, proper, sign3, half, tol),
        [(angles, 1), (hint, 1)], [(3,)],
    )[0]  # fmt: skip


def unwrap_euler(angles: np.ndarray, seq: str | EulerSequence, *, degrees: bool = False, axis: int = -2) -> np.ndarray:
    """A time series of Euler angles made continuous, like ``numpy.unwrap`` for triples.

    Each sample along ``axis`` is replaced by the equivalent triple nearest the one
    before (the first is kept), so 2 pi jumps, jumps between the two branches of the
    middle angle, and arbitrary splits at gimbal lock all disappear; every sample still
    stands for the same rotation.

    Parameters
    ----------
    angles : ndarray, shape (..., T, 3)
        Samples along ``axis`` (the one before the last by default).
    """
    proper, sign3, half, tol = _equivalence(seq, degrees)
    if angles.ndim < 2 or angles.shape[-1] != 3:
        raise ValueError(f"expected a time series of Euler angles of shape (..., T, 3), got {angles.shape}")
    moved = np.moveaxis(angles, axis, -2)
    length = moved.shape[-2]
    rows = np.ascontiguousarray(moved, dtype=np.float64).reshape(-1, 3)
    out = np.empty_like(rows)
    if rows.shape[0]:
        _ke.unwrap_rows(rows, out, length, proper, sign3, half, tol)
    return np.moveaxis(out.reshape(moved.shape).astype(angles.dtype, copy=False), -2, axis)


def interpolate_euler(
    start: np.ndarray, end: np.ndarray, t: np.ndarray, *, degrees: bool = False
) -> np.ndarray:
    """Component-wise linear interpolation of Euler angles, each the short way round.

    ``start + t * d`` with ``d = end - start`` reduced to [-pi, pi), so 170 to -170 degrees
    goes through 180, not through 0; the result is reduced to (-pi, pi]. This is the naive
    method, for comparison with slerp: it is not a constant-speed path, and near gimbal
    lock it can swing far from the geodesic.

    Parameters
    ----------
    start, end : ndarray, shape (..., 3)
    t : ndarray, shape (...)
        Fractions; 0 gives ``start`` and 1 gives ``end`` (up to the reduction). Shapes broadcast.
    """
    half = 180.0 if degrees else math.pi
    d = np.remainder(end - start + half, 2.0 * half) - half
    out = start + np.asarray(t)[..., None] * d
    return half - np.remainder(half - out, 2.0 * half)
