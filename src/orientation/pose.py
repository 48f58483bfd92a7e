"""``RigidTransform``: an immutable batch of proper rigid motions (poses, SE(3)); pose
interpolation (:func:`pose_slerp`, :class:`PoseSlerp`, :class:`PoseSpline`).

Conventions, stated once (the rotation conventions are :class:`Rotation`'s):

* a transform acts on column vectors, ``p' = R p + t``: rotation first, then translation;
  its matrix is ``[[R, t], [0, 0, 0, 1]]``. Read ``T_a_b`` as the pose of frame ``b`` in
  frame ``a``: it maps ``b`` coordinates to ``a`` coordinates;
* ``T1 * T2`` (also ``T1 @ T2``) applies ``T2`` first, as ``M1 @ M2`` does, so
  ``T_a_c = T_a_b * T_b_c``;
* stored as unit quaternions ``(w, x, y, z)`` (Hamilton, active) and translations;
* exponential coordinates are the se(3) twist ``(phi, rho)``, six numbers, the rotation
  vector first as in scipy (Sophus, manif and jaxlie put ``rho`` first); ``rho`` is not
  the translation but ``J_l(phi)^-1 t``;
* dual quaternions are the real part ``q`` then the dual part ``(0, t) q / 2``, each
  scalar-first unless ``scalar_first=False`` (scipy's layout, both halves ``(x, y, z, w)``).

Every method validates its input, calls :mod:`orientation.functional` (``functional.pose``
and the rotation functions) on the stored arrays and wraps the result; no formula is
written here.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _arrays as A
from ._backend import pytree
from . import functional as F
from ._validate import as_array, as_shape, choice, finite, warn
from .functional.pose import Path, matrix_from_pose, pose_apply, pose_from_matrix, pose_multiply
from .interpolation import key_times, query_times
from .rotation import Rotation, _default_tol, orthonormality_policy
from .rotation import _wrap as _rotation

__all__ = ["RigidTransform", "pose_slerp", "PoseSlerp", "PoseSpline", "normalize_dual_quat"]

_CONVENTION = "p' = R p + t on column vectors; quaternions active, Hamilton, scalar-first (w, x, y, z)"


def _wrap(q: Any, t: Any) -> RigidTransform:
    p = object.__new__(RigidTransform)
    p._q = q
    p._t = t
    return p


def _parts(x: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(q, t)`` of a RigidTransform, or of a Rotation (zero translation), for ``*``."""
    if isinstance(x, RigidTransform):
        return x._q, x._t
    q = x._q
    return q, A.zeros(q, tuple(q.shape[:-1]) + (3,))


@pytree(lambda p: ((p._q, p._t), None), lambda aux, children: _wrap(*children))
class RigidTransform:
    """A batch of rigid transforms of any shape ``(...)``; a single one has shape ``()``.

    Build one with ``from_matrix``, ``from_components``, ``from_translation``,
    ``from_rotation``, ``from_dual_quat``, ``from_exp_coords``, ``identity`` or ``random``;
    read it with the matching ``as_*`` method or the ``rotation`` and ``translation``
    properties. Transforms are immutable (module docstring for the conventions).

    ``T1 * T2`` (also ``@``) applies ``T2`` first; a :class:`Rotation` on either side counts
    as a transform without translation. ``T.inv()``, ``T ** s`` (the screw motion, real
    ``s``), ``T.apply(points)`` and ``T.apply(vectors, translate=False)``.
    ``T1 == T2`` is exact equality, elementwise (``q`` and ``-q`` are one rotation); see
    :meth:`approx_equal` and the distances :meth:`angle_to`, :meth:`translation_distance`
    and :meth:`distance`.
    """

    __slots__ = ("_q", "_t")
    _q: NDArray[np.floating]
    _t: NDArray[np.floating]
    __hash__ = None  # type: ignore[assignment]

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError(
            "build rigid transforms with RigidTransform.from_matrix, from_components, from_translation, "
            "from_rotation, from_dual_quat, from_exp_coords, identity or random"
        )

    # -- construction --------------------------------------------------------------------

    @classmethod
    def from_matrix(
        cls, matrix: ArrayLike, *, non_orthonormal: str = "project", tol: float | None = None
    ) -> RigidTransform:
        """Rigid transforms from homogeneous matrices ``[[R, t], [0, 0, 0, 1]]``.

        Parameters
        ----------
        matrix : array_like, shape (..., 4, 4)
            The last row must be exactly ``[0, 0, 0, 1]`` (ValueError naming the matrix
            otherwise, its entries printed in full). The rotation block follows
            :meth:`Rotation.from_matrix`: replaced by the nearest rotation (Frobenius) if it
            is not orthonormal, ValueError if it is a reflection or singular.
        non_orthonormal, tol
            As for :meth:`Rotation.from_matrix`: ``"project"`` silently, ``"warn"`` or
            ``"raise"`` when a residual ``|R^T R - I|_F`` exceeds ``tol``.
        """
        choice(non_orthonormal, "non_orthonormal", ("project", "warn", "raise"))
        m = as_array(matrix, (4, 4), "transformation matrices")
        q, t, res = pose_from_matrix(m)
        orthonormality_policy(res, m.dtype, non_orthonormal, tol)
        return _wrap(q, t)

    @classmethod
    def from_components(cls, translation: ArrayLike, rotation: Rotation) -> RigidTransform:
        """Rigid transforms ``p' = R p + t`` from translations ``(..., 3)`` and a
        :class:`Rotation` (translation first, as scipy orders them); batch shapes broadcast."""
        if not isinstance(rotation, Rotation):
            raise TypeError(f"expected rotation as a Rotation, got {type(rotation).__name__}")
        t = as_array(translation, (3,), "translations")
        return _wrap(*F.pose_from_components(t, rotation._q))

    @classmethod
    def from_translation(cls, translation: ArrayLike) -> RigidTransform:
        """Pure translations ``(..., 3)`` (identity rotations)."""
        t = as_array(translation, (3,), "translations")
        return _wrap(*F.pose_from_components(t, A.like([1.0, 0.0, 0.0, 0.0], t)))

    @classmethod
    def from_rotation(cls, rotation: Rotation) -> RigidTransform:
        """Pure rotations (zero translations) of a :class:`Rotation`."""
        if not isinstance(rotation, Rotation):
            raise TypeError(f"expected rotation as a Rotation, got {type(rotation).__name__}")
        q = rotation._q
        return _wrap(q, A.zeros(q, tuple(q.shape[:-1]) + (3,)))

    @classmethod
    def from_dual_quat(
        cls,
        dual_quat: ArrayLike,
        *,
        scalar_first: bool = True,
        non_unit: str = "raise",
        tol: float | None = None,
    ) -> RigidTransform:
        """Rigid transforms from unit dual quaternions ``r + e d``, ``d = (0, t) r / 2``.

        Parameters
        ----------
        dual_quat : array_like, shape (..., 8)
            The real part then the dual part, each ``(w, x, y, z)``, or ``(x, y, z, w)``
            with ``scalar_first=False`` (scipy's layout). A zero real part, NaN or
            infinity is a ValueError naming the index.
        non_unit : {"raise", "warn", "normalize"}
            What to do when a dual quaternion is further than ``tol`` from unit
            (``| |r| - 1 |`` or the cosine between ``r`` and ``d``): raise (the default;
            :func:`normalize_dual_quat` gives the nearest unit ones), warn, or silently use
            the nearest unit one (scipy's behaviour). Within ``tol`` the nearest unit one
            is used.
        tol : float, optional
            The square root of the dtype's eps by default (1.5e-8 for float64).
        """
        choice(non_unit, "non_unit", ("raise", "warn", "normalize"))
        d = as_array(dual_quat, (8,), "dual quaternions")
        q, t, norm_res, cos_res = F.pose_from_dual_quat(d, scalar_first=scalar_first)
        if non_unit != "normalize":
            limit = _default_tol(d.dtype) if tol is None else float(tol)
            if d.ndim == 1 and max(abs(float(norm_res)), abs(float(cos_res))) <= limit:
                return _wrap(q, t)  # one dual quaternion, unit: no numpy on scalars
            a, b = abs(norm_res), abs(cos_res)
            off = (a + b + abs(a - b)) / 2.0  # max(a, b), in any array library
            over = off > limit
            n, worst = A.count_and_max(over, off)
            if n:
                first = A.first_index(over)
                where = f" (the first at index {first})" if d.ndim > 1 else ""
                message = (
                    f"{n} of {A.size(over)} dual quaternions are not unit{where}: | |real| - 1 | and "
                    f"|cos(real, dual)| up to {worst:.3g} > tol {limit:.3g}"
                )
                if non_unit == "raise":
                    raise ValueError(message + "; normalize_dual_quat() or non_unit='normalize' gives the nearest unit ones")
                warn(message + "; the nearest unit ones were used")
        return _wrap(q, t)

    @classmethod
    def from_exp_coords(cls, exp_coords: ArrayLike) -> RigidTransform:
        """The se(3) exponential of twists ``(..., 6)``: rotation vector ``phi`` then ``rho``,
        giving ``(Exp(phi), J_l(phi) rho)`` (scipy's order and meaning)."""
        return _wrap(*F.pose_from_exp_coords(as_array(exp_coords, (6,), "exponential coordinates")))

    @classmethod
    def align_points(
        cls, a: ArrayLike, b: ArrayLike, weights: ArrayLike | None = None, *, scale: bool = False,
        degenerate: str = "warn",
    ) -> tuple[Any, ...]:
        """The rigid transforms that best map points ``b`` onto points ``a`` (Kabsch; with
        ``scale=True``, Umeyama's similarity): ``min sum_i w_i |a_i - (s R b_i + t)|^2``.

        Parameters
        ----------
        a, b : array_like, shape (..., n, 3)
            Corresponding points: the transform takes frame B to frame A (``T_a_b``), as
            :meth:`Rotation.align_vectors` orders its vectors. Leading batch axes broadcast
            and give independent problems.
        weights : array_like, shape (..., n), optional
            Finite, nonnegative, some positive in each problem; ones by default.
        scale : bool
            Also fit a uniform scale ``s``, so that ``a ~ T.apply(s * b)``.
        degenerate : {"warn", "raise", "ignore"}
            Coincident points (any rotation fits) and collinear ones (the turn about their
            line is free) have no unique rotation; by default an OrientationWarning says
            how many and which kind, and one optimal transform is returned.

        Returns
        -------
        transform : RigidTransform, shape (...)
            Always a proper rotation: a mirror image is fitted by the best rotation (with
            its residual), never by a reflection.
        scale : ndarray, shape (...)
            Only with ``scale=True``.
        rms : ndarray, shape (...)
            The weighted RMS residual ``sqrt(sum w |a - s R b - t|^2 / sum w)``.
        """
        q, t, s, rms = F.pose_align_points(a, b, weights, scale=scale, degenerate=degenerate)
        return (_wrap(q, t), s, rms) if scale else (_wrap(q, t), rms)

    @classmethod
    def identity(cls, shape: int | Sequence[int] = ()) -> RigidTransform:
        """Identity transforms of the given batch shape."""
        s = as_shape(shape)
        q = np.zeros(s + (4,))
        q[..., 0] = 1.0
        return _wrap(q, np.zeros(s + (3,)))

    @classmethod
    def random(
        cls, shape: int | Sequence[int] = (), rng: Any = None, *, translation_scale: float = 1.0
    ) -> RigidTransform:
        """Rotations uniform on SO(3) with translations normal of standard deviation
        ``translation_scale`` per axis; ``rng`` as for :meth:`Rotation.random`."""
        g = np.random.default_rng(rng)
        s = as_shape(shape)
        q = F.quat_normalize(g.standard_normal(s + (4,)))
        return _wrap(q, float(translation_scale) * g.standard_normal(s + (3,)))

    @classmethod
    def concatenate(cls, transforms: Iterable[RigidTransform], axis: int = 0) -> RigidTransform:
        """Join batches along a batch axis; single transforms count as batches of one."""
        items = list(transforms)
        if not all(isinstance(p, RigidTransform) for p in items):
            raise TypeError("expected RigidTransform objects to concatenate")
        q = Rotation.concatenate([_rotation(p._q) for p in items], axis)._q
        ts = [p._t if p._t.ndim > 1 else p._t[None] for p in items]
        return _wrap(q, np.concatenate(ts, axis=axis - 1 if axis < 0 else axis).astype(q.dtype, copy=False))

    # -- export ------------------------------------------------------------------------------

    def as_matrix(self) -> NDArray[np.floating]:
        """Homogeneous matrices ``(..., 4, 4)`` ``[[R, t], [0, 0, 0, 1]]``."""
        return matrix_from_pose(self._q, self._t)

    def as_components(self) -> tuple[NDArray[np.floating], Rotation]:
        """``(translation (..., 3), rotation)``, in scipy's order."""
        return A.copy(self._t), _rotation(self._q)

    def as_dual_quat(self, *, scalar_first: bool = True, canonical: bool = False) -> NDArray[np.floating]:
        """Unit dual quaternions ``(..., 8)``: real part ``q``, dual part ``(0, t) q / 2``,
        each ``(w, x, y, z)``, or ``(x, y, z, w)`` with ``scalar_first=False``.

        ``q`` and ``-q`` (both halves negated) are one transform; the stored sign is used,
        or with ``canonical=True`` the one with ``w > 0`` (ties as :meth:`Rotation.as_quat`).
        """
        q = F.quat_canonical(self._q) if canonical else self._q
        return F.dual_quat_from_pose(q, self._t, scalar_first=scalar_first)

    def as_exp_coords(self) -> NDArray[np.floating]:
        """The principal se(3) logarithm ``(..., 6)``: rotation vector ``phi`` (angle in
        [0, pi]) then ``rho = J_l(phi)^-1 t``, so :meth:`from_exp_coords` gives it back."""
        return F.exp_coords_from_pose(self._q, self._t)

    @property
    def rotation(self) -> Rotation:
        """The rotations, as a :class:`Rotation` of the same shape."""
        return _rotation(self._q)

    @property
    def translation(self) -> NDArray[np.floating]:
        """The translations ``(..., 3)`` (a copy)."""
        return A.copy(self._t)

    # -- group operations --------------------------------------------------------------------

    def __mul__(self, other: RigidTransform | Rotation) -> RigidTransform:
        if not isinstance(other, RigidTransform | Rotation):
            return NotImplemented
        qb, tb = _parts(other)
        return _wrap(*pose_multiply(self._q, self._t, qb, tb))

    def __rmul__(self, other: Rotation) -> RigidTransform:
        if not isinstance(other, Rotation):
            return NotImplemented
        qa, ta = _parts(other)
        return _wrap(*pose_multiply(qa, ta, self._q, self._t))

    __matmul__ = __mul__
    __rmatmul__ = __rmul__

    def inv(self) -> RigidTransform:
        """The inverse transforms ``(R^T, -R^T t)``."""
        return _wrap(*F.pose_inverse(self._q, self._t))

    def power(self, s: ArrayLike) -> RigidTransform:
        """``T^s = Exp(s Log T)``: ``s`` ``(...)`` of the way along the screw motion from the
        identity to ``T``, broadcasting with the batch. The rotation part is
        :meth:`Rotation.power` (the principal arc: ``0.5`` of a 240 degree turn is -60
        degrees); ``T ** s`` is the same."""
        return _wrap(*F.pose_power(self._q, self._t, finite(s, "exponents")))

    def __pow__(self, s: ArrayLike, modulus: None = None) -> RigidTransform:
        if modulus is not None:
            return NotImplemented
        return self.power(s)

    def apply(self, points: ArrayLike, *, translate: bool = True, inverse: bool = False) -> NDArray[np.floating]:
        """Transform points ``(..., 3)``: ``R p + t``; ``inverse=True`` gives ``R^T (p - t)``.

        ``translate=False`` transforms free vectors (directions, velocities): ``R v``, or
        ``R^T v`` with ``inverse``. The batch shapes of the transforms and the points
        broadcast; a NaN or infinite point is a ValueError naming its index.
        """
        p = as_array(points, (3,), "points" if translate else "vectors")
        return pose_apply(self._q, self._t, p, translate=translate, inverse=inverse)

    # -- comparison, distances, statistics ----------------------------------------------------

    def angle_to(self, other: RigidTransform) -> NDArray[np.floating]:
        """The rotation parts' distance: the angle in [0, pi] of ``R_self^T R_other``."""
        return self.rotation.angle_to(_other(other).rotation)

    def translation_distance(self, other: RigidTransform) -> NDArray[np.floating]:
        """The translation parts' distance ``|t_other - t_self|`` (also the length of the
        translation of ``self.inv() * other``)."""
        o = _other(other)
        return F.pose_distance(self._q, self._t, o._q, o._t)[1]

    def distance(self, other: RigidTransform, length_scale: float) -> NDArray[np.floating]:
        """A combined distance ``sqrt(|t_other - t_self|^2 + (length_scale * angle)^2)``,
        in units of length: ``length_scale`` is the length that counts as much as a
        radian of rotation (say the size of the object or the working distance), and
        must be given. ``angle`` is :meth:`angle_to`. It is a metric (the product of the
        Euclidean metric and the geodesic metric of SO(3)), invariant under rotations and
        translations of the world frame."""
        o = _other(other)
        scale = float(length_scale)
        if not (math.isfinite(scale) and scale >= 0.0):  # math: torch.compile traces numpy on numbers as tensors
            raise ValueError(f"expected a finite, nonnegative length_scale, got {length_scale!r}")
        return F.pose_distance(self._q, self._t, o._q, o._t, scale)[2]

    def approx_equal(
        self,
        other: RigidTransform,
        atol: float | None = None,
        *,
        translation_atol: float | None = None,
        translation_rtol: float | None = None,
        degrees: bool = False,
    ) -> Any:
        """Whether the transforms are close, elementwise: the rotations within ``atol`` (an
        angle, as :meth:`Rotation.approx_equal`) and the translations within
        ``translation_atol + translation_rtol * max(|t_self|, |t_other|)``. Each tolerance
        defaults to the square root of the dtype's eps (1.5e-8 for float64); the absolute
        one is in the translations' units."""
        o = _other(other)
        default = _default_tol(self._q.dtype)
        atol_t = default if translation_atol is None else float(translation_atol)
        rtol_t = default if translation_rtol is None else float(translation_rtol)
        _, dist, _ = F.pose_distance(self._q, self._t, o._q, o._t)
        na, nb = A.norm_last(self._t), A.norm_last(o._t)
        size = (na + nb + abs(na - nb)) / 2.0  # max(na, nb), in any library
        return self.rotation.approx_equal(o.rotation, atol, degrees=degrees) & (dist <= atol_t + rtol_t * size)

    def __eq__(self, other: object) -> Any:
        if not isinstance(other, RigidTransform):
            return NotImplemented
        return (self.rotation == other.rotation) & A.all_last(self._t == other._t)

    def __ne__(self, other: object) -> Any:
        eq = self.__eq__(other)
        return eq if eq is NotImplemented else ~eq

    def mean(self, weights: ArrayLike | None = None, *, axis: int | tuple[int, ...] | None = None) -> RigidTransform:
        """The mean transform over batch axes ``axis`` (all by default): the rotation is the
        chordal mean of :meth:`Rotation.mean`, the translation the weighted arithmetic
        mean. ``weights`` (nonnegative, broadcastable to the batch shape) weigh both."""
        return _wrap(*F.pose_mean(self._q, self._t, weights, axis=axis))

    # -- batch behaviour -----------------------------------------------------------------------

    # the batch is the rotations' (both read the stored quaternions, ``_q``)
    shape = Rotation.shape
    ndim = Rotation.ndim
    size = Rotation.size
    dtype = Rotation.dtype

    def __len__(self) -> int:
        if self._q.ndim == 1:
            raise TypeError("a single rigid transform (shape ()) has no len()")
        return self._q.shape[0]

    def __getitem__(self, index: Any) -> RigidTransform:
        if self._q.ndim == 1:
            raise TypeError("a single rigid transform (shape ()) cannot be indexed")
        q = _rotation(self._q)[index]._q  # Rotation's checks of the index
        idx = index if isinstance(index, tuple) else (index,)
        if any(i is Ellipsis for i in idx):
            idx = idx + (slice(None),)
        elif A.foreign(self._t):
            idx = idx + (Ellipsis,)  # the array API specifies no implicit trailing axes
        return _wrap(q, self._t[idx])

    def __iter__(self) -> Iterator[RigidTransform]:
        for i in range(len(self)):
            yield _wrap(self._q[i], self._t[i])

    def reshape(self, *shape: Any) -> RigidTransform:
        """The same transforms with a new batch shape."""
        q = _rotation(self._q).reshape(*shape)._q
        return _wrap(q, A.reshape(self._t, tuple(q.shape[:-1]) + (3,)))

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        return (_wrap, (self._q, self._t))

    def __repr__(self) -> str:
        return (
            f"RigidTransform(shape={self.shape}, quat_wxyz={A.text(self._q)}, translation={A.text(self._t)}, "
            f"convention={_CONVENTION!r})"
        )


def _other(x: Any) -> RigidTransform:
    if not isinstance(x, RigidTransform):
        raise TypeError(f"expected a RigidTransform, got {type(x).__name__}")
    return x


def normalize_dual_quat(dual_quat: ArrayLike, *, scalar_first: bool = True) -> NDArray[np.floating]:
    """The unit dual quaternions ``(..., 8)`` nearest to drifted ones: both parts divided by
    the real part's norm, the dual part's component along the real part removed; in the
    input's layout (``scalar_first=False`` for scipy's). A zero real part, NaN or infinity is
    a ValueError naming the index."""
    return F.normalize_dual_quat(as_array(dual_quat, (8,), "dual quaternions"), scalar_first=scalar_first)


# -- interpolation ---------------------------------------------------------------------------------


def pose_slerp(a: RigidTransform, b: RigidTransform, t: ArrayLike, *, path: Path = "decoupled") -> RigidTransform:
    """Interpolate between rigid transforms: ``t`` ``(...)`` of the way from ``a`` to ``b``.

    Parameters
    ----------
    a, b : RigidTransform
        The ends; their batch shapes and that of ``t`` broadcast.
    t : array_like
        Fractions, finite; 0 gives ``a``, values outside [0, 1] extrapolate.
    path : {"decoupled", "screw"}
        ``"decoupled"``: the rotation by :func:`orientation.slerp` (short arc) and the
        translation on the straight line between the ends (exactly ``a`` and ``b``'s
        translations at 0 and 1). ``"screw"``: ScLERP, ``a (a^-1 b)^t``, the motion at
        constant twist (a helix about the screw axis, as the dual quaternion
        interpolation ``q0 (q0* q1)^t``), with the same rotations. The screw depends on
        the frame the poses are given in; the decoupled path's translation does not
        depend on the rotations.
    """
    pa, pb = _other(a), _other(b)
    s = finite(t, "interpolation parameters t")
    return _wrap(*F.pose_slerp(pa._q, pa._t, pb._q, pb._t, s, path))


class PoseSlerp:
    """Piecewise :func:`pose_slerp` through key transforms at increasing times.

    Parameters
    ----------
    times : array_like, shape (n,)
        Strictly increasing key times, ``n >= 2``.
    poses : RigidTransform, shape (n,)
    path : {"decoupled", "screw"}
        As for :func:`pose_slerp`, on each segment.
    extrapolate : bool
        Query times outside ``[times[0], times[-1]]`` are a ValueError unless True, when
        the first and last segments extend beyond their keys along the same path. Never
        clamped.

    Calling the interpolator at times ``(...)`` gives a RigidTransform of shape ``(...)``
    (float64).
    """

    def __init__(self, times: ArrayLike, poses: RigidTransform, *, path: Path = "decoupled", extrapolate: bool = False) -> None:
        p = _other(poses)
        if p.ndim != 1:
            raise ValueError(f"expected poses of shape (n,), got shape {p.shape}")
        choice(path, "path", ("decoupled", "screw"))
        self.times = key_times(times, len(p), "poses", p._q)
        self.path = path
        self.extrapolate = bool(extrapolate)
        if A.foreign(p._q):  # arrays of another library stay in it
            self._q, self._t = p._q, p._t
        else:
            self._q = np.ascontiguousarray(p._q, dtype=np.float64)
            self._t = np.ascontiguousarray(p._t, dtype=np.float64)

    def __call__(self, times: ArrayLike) -> RigidTransform:
        x = _queries(times, self.times, self._q, self.extrapolate, "PoseSlerp")
        return _wrap(*F.pose_slerp_keys(self._q, self._t, self.times, x, self.path))


def _queries(times: ArrayLike, keys: Any, ref: Any, extrapolate: bool, cls: str) -> Any:
    """Query times, a ValueError naming the first outside the key times unless ``extrapolate``."""
    return query_times(times, keys, ref, extrapolate, f"; {cls}(..., extrapolate=True) extends the end segments")


class PoseSpline:
    """A C2 spline through key transforms: continuous velocities and accelerations.

    The rotation is :class:`orientation.RotationSpline` through the key rotations (the same
    curve, to the bit): a cubic rotation vector on each segment, the angular acceleration
    continuous at the inner keys. The translation is the cubic spline through the key
    translations with continuous acceleration, its rates at the end keys those of the end
    segments' straight lines (the rotation spline's rule). The two parts are interpolated
    each in its own space (as ``pose_slerp``'s ``"decoupled"`` path), so the translation's
    curve does not depend on the rotations.

    Parameters
    ----------
    times : array_like, shape (n,)
        Strictly increasing key times, ``n >= 2``, of any spacing (as for RotationSpline).
    poses : RigidTransform, shape (n,)
    extrapolate : bool
        Query times outside ``[times[0], times[-1]]`` are a ValueError unless True, when
        the end segments' cubics continue beyond their keys. Never clamped.

    Poses held in another array-API library (torch, JAX, ...) give poses and rates in
    that library and dtype, differentiable in the keys and the query times.
    """

    def __init__(self, times: ArrayLike, poses: RigidTransform, *, extrapolate: bool = False) -> None:
        p = _other(poses)
        if p.ndim != 1:
            raise ValueError(f"expected poses of shape (n,), got shape {p.shape}")
        self.times = key_times(times, len(p), "poses", p._q)
        self.extrapolate = bool(extrapolate)
        self._spline = F.pose_spline_coefficients(p._q, p._t, self.times)

    def __call__(self, times: ArrayLike, order: int = 0, *, frame: str = "body") -> Any:
        """Poses (``order=0``), twists (1) or their time derivatives (2) at ``times (...)``.

        Rates are ``(..., 6)``, rotation part first, per time unit of the key times:
        ``frame="body"`` the body twist ``(omega_b, R^T t')`` (``T' = T hat(xi)``),
        ``"spatial"`` the spatial twist ``(omega_s, t' - omega_s x t)`` (``T' = hat(xi) T``),
        ``"world"`` ``(omega_s, t')``, the angular velocity in world axes and the velocity
        of the body's origin; ``order=2`` differentiates the same six numbers in time (see
        :func:`orientation.functional.pose.pose_spline_keys`).
        """
        if order not in (0, 1, 2):
            raise ValueError(f"expected order 0 (poses), 1 (twists) or 2 (their rates of change), got {order!r}")
        choice(frame, "frame", ("body", "spatial", "world"))
        x = _queries(times, self.times, self._spline[0], self.extrapolate, "PoseSpline")
        out = F.pose_spline_keys(self._spline, x, order, frame)
        return _wrap(*out) if order == 0 else out
