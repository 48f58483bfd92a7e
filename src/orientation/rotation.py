"""``Rotation``: an immutable batch of 3D rotations, stored as unit quaternions.

Conventions, stated once:

* quaternions are scalar-first ``(w, x, y, z)``; ``scalar_first=False`` reads and
  writes ``(x, y, z, w)`` as scipy, ROS and glTF do;
* products are Hamilton's (``ij = k``);
* rotations are active and act on column vectors: ``v' = R v = q v q*``;
* ``r1 * r2`` applies ``r2`` first, as the matrix product ``R1 @ R2`` does;
* angles are radians unless ``degrees=True``.

Every method validates its input, calls :mod:`orientation.functional` on the stored
``(..., 4)`` array (one function, where the operation is one) and wraps the result; no
formula is written here.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _arrays as A
from ._backend import foreign, joined, pytree
from . import functional as F
from ._validate import as_array, as_shape, choice, finite, warn
from .functional import RAD_PER_DEG
from .functional.euler import euler_from_quat, quat_from_euler
from .functional.matrix import matrix_from_quat
from .functional.quaternion import quat_angle, quat_compose, quat_conjugate, quat_normalize, quat_rotate
from .functional.rotvec import quat_from_rotvec, rotvec_from_quat
from .quaternion import Quaternion

# the functional functions' numpy paths beneath the array-API seam, which the commonest
# single calls take for numpy arrays (the seam's dispatch cost them a quarter to a third)
_euler_from_quat_np = euler_from_quat.__wrapped__
_quat_from_euler_np = quat_from_euler.__wrapped__
_quat_normalize_np = quat_normalize.__wrapped__
_quat_conjugate_np = quat_conjugate.__wrapped__

__all__ = ["Rotation", "orthonormalize", "orthonormality_residual", "as_unit_quats"]


def _wrap(q: Any) -> Rotation:
    r = object.__new__(Rotation)
    r._q = q
    return r


def _check_units(convention: Any, degrees: bool | None) -> None:
    """A convention carries its units; an explicit ``degrees=`` must not contradict them."""
    if degrees is not None and bool(degrees) != convention.degrees:
        unit = "degrees" if convention.degrees else "radians"
        raise ValueError(f"{convention.name} angles are in {unit}; drop degrees= or pass degrees={convention.degrees}")


def _default_tol(dtype: Any) -> float:
    return math.sqrt(A.eps(dtype))


def orthonormality_policy(res: Any, dtype: np.dtype, non_orthonormal: str, tol: float | None) -> None:
    """What :meth:`Rotation.from_matrix` does about matrices that are not orthonormal,
    given their residuals ``|M^T M - I|_F``, once they are replaced by the nearest
    rotations: nothing (``"project"``), or a warning (``"warn"``) or ValueError
    (``"raise"``) when some residual exceeds ``tol`` (the square root of ``dtype``'s eps
    by default). Also the policy of the rotation blocks of rigid transforms."""
    if non_orthonormal == "project":
        return
    limit = _default_tol(dtype) if tol is None else float(tol)
    over = res > limit
    n, worst = A.count_and_max(over, res)
    if n:
        message = (
            f"{n} of {A.size(over)} matrices are not orthonormal (|M^T M - I| up to "
            f"{worst:.3g} > tol {limit:.3g})"
        )
        if non_orthonormal == "raise":
            raise ValueError(message + "; non_orthonormal='project' uses the nearest rotations")
        warn(message + "; the nearest rotations were used")


def as_unit_quats(x: Any, name: str = "quaternions") -> NDArray[np.floating]:
    """The unit quaternions ``(..., 4)`` of a :class:`Rotation` (as stored), or of
    array_like quaternions (validated and normalised): how the facade modules
    (``orientation.geometry``, ``.statistics``, ``.calculus``) read a rotation argument."""
    if isinstance(x, Rotation):
        return x._q
    q = as_array(x, (4,), name)
    return _quat_normalize_np(q) if type(q) is np.ndarray else quat_normalize(q)


@pytree(lambda r: ((r._q,), None), lambda aux, children: _wrap(children[0]))
class Rotation:
    """A batch of rotations of any shape ``(...)``; a single rotation has shape ``()``.

    Build one with a ``from_*`` class method (``from_quat``, ``from_matrix``,
    ``from_rotvec``, ``from_axis_angle``, ``from_mrp``), ``identity`` or ``random``; read it
    with the matching ``as_*`` method. Rotations are immutable.

    Composition ``r1 * r2`` (also ``r1 @ r2``) applies ``r2`` first. ``r == s`` is exact
    equality of rotations (``q`` and ``-q`` are the same rotation), elementwise over the
    batch; use :meth:`approx_equal` for a tolerance and :meth:`angle_to` for the distance.
    """

    __slots__ = ("_q",)
    _q: NDArray[np.floating]
    __hash__ = None  # type: ignore[assignment]

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError(
            "build rotations with Rotation.from_quat, from_matrix, from_rotvec, "
            "from_axis_angle, from_mrp, identity or random"
        )

    # -- construction --------------------------------------------------------------

    @classmethod
    def from_quat(cls, quat: ArrayLike, *, scalar_first: bool = True) -> Rotation:
        """Rotations from quaternions, normalised.

        Parameters
        ----------
        quat : array_like, shape (..., 4)
            ``(w, x, y, z)``, or ``(x, y, z, w)`` with ``scalar_first=False``. Any nonzero
            finite length (1e-200 or 1e200 included) is normalised; a zero or non-finite
            quaternion is a ValueError naming its index. A :class:`Quaternion` is accepted.
        """
        if isinstance(quat, Quaternion):
            quat = quat.components
        q = as_array(quat, (4,), "quaternions")
        return _wrap((_quat_normalize_np if type(q) is np.ndarray else quat_normalize)(q, scalar_first=scalar_first))

    @classmethod
    def from_matrix(
        cls, matrix: ArrayLike, *, non_orthonormal: str = "project", tol: float | None = None
    ) -> Rotation:
        """Rotations from 3x3 matrices (active, acting on column vectors).

        Parameters
        ----------
        matrix : array_like, shape (..., 3, 3)
        non_orthonormal : {"project", "warn", "raise"}
            A matrix that is not orthonormal is always replaced by the rotation nearest to
            it in the Frobenius norm (its orthogonal polar factor). ``"project"`` does so
            silently; ``"warn"`` also warns, and ``"raise"`` raises ValueError instead,
            when some matrix has a residual ``|M^T M - I|_F`` above ``tol``.
        tol : float, optional
            Defaults to the square root of the input dtype's eps (1.5e-8 for float64).

        A matrix with ``det <= 0`` (a reflection, or singular) or with NaN/inf entries is
        a ValueError: it has no nearest rotation worth returning. See also
        :func:`orthonormality_residual` and :func:`orthonormalize`.
        """
        choice(non_orthonormal, "non_orthonormal", ("project", "warn", "raise"))
        m = as_array(matrix, (3, 3), "matrices")
        q, res = F.quat_from_matrix(m)
        orthonormality_policy(res, m.dtype, non_orthonormal, tol)
        return _wrap(q)

    @classmethod
    def from_rotvec(cls, rotvec: ArrayLike, *, degrees: bool = False) -> Rotation:
        """Rotations from rotation vectors ``(..., 3)``: axis times angle."""
        v = as_array(rotvec, (3,), "rotation vectors")
        return _wrap(quat_from_rotvec(v * RAD_PER_DEG if degrees else v))

    @classmethod
    def from_axis_angle(cls, axis: ArrayLike, angle: ArrayLike, *, degrees: bool = False) -> Rotation:
        """Rotations by ``angle`` ``(...)`` about ``axis`` ``(..., 3)`` (normalised; nonzero)."""
        a = as_array(axis, (3,), "axes")
        t = as_array(angle, (), "angles")
        if A.foreign(t):
            pass  # checked (eager) or made NaN (traced) by the array-API path
        elif not (math.isfinite(t) if t.ndim == 0 else np.isfinite(t).all()):
            raise ValueError(f"expected finite angles, got {t.tolist() if t.size < 8 else 'NaN or infinity'}")
        return _wrap(F.quat_from_axis_angle(a, t * RAD_PER_DEG if degrees else t))

    @classmethod
    def from_mrp(cls, mrp: ArrayLike) -> Rotation:
        """Rotations from modified Rodrigues parameters ``(..., 3)``: ``axis tan(angle/4)``."""
        return _wrap(F.quat_from_mrp(as_array(mrp, (3,), "MRPs")))

    @classmethod
    def from_6d(cls, sixd: ArrayLike, layout: str) -> Rotation:
        """Rotations from 6D vectors ``(..., 6)`` (Zhou et al. 2019): two of a matrix's
        vectors, Gram-Schmidt orthonormalised. ``layout`` is required: ``"columns"``
        (the first two columns, ``(r00, r10, r20, r01, r11, r21)``: the paper's) or
        ``"rows"`` (the first two rows, ``(r00, r01, r02, r10, r11, r12)``:
        pytorch3d's). See :mod:`orientation.functional.sixd`."""
        return _wrap(F.quat_from_matrix(F.matrix_from_6d(as_array(sixd, (6,), "6D vectors"), layout))[0])

    def as_6d(self, layout: str) -> NDArray[np.floating]:
        """6D vectors ``(..., 6)``: the first two columns or rows of the matrices (``layout``
        ``"columns"`` or ``"rows"``, required), one vector after the other."""
        return F.sixd_from_matrix(matrix_from_quat(self._q), layout)

    @classmethod
    def from_procrustes(cls, matrix: ArrayLike) -> Rotation:
        """Rotations nearest (Frobenius) to any matrices ``(..., 3, 3)``, reflections
        included: ``U diag(1, 1, det(U V^T)) V^T`` (the 9D representation, Levinson et al.
        2020), with a gradient that stays finite at repeated singular values. See
        :func:`orientation.functional.special_procrustes`."""
        m = as_array(matrix, (3, 3), "matrices")
        return _wrap(F.quat_from_matrix(F.special_procrustes(m))[0])

    @classmethod
    def identity(cls, shape: int | Sequence[int] = ()) -> Rotation:
        """Identity rotations of the given batch shape."""
        q = np.zeros(as_shape(shape) + (4,))
        q[..., 0] = 1.0
        return _wrap(q)

    @classmethod
    def random(cls, shape: int | Sequence[int] = (), rng: Any = None) -> Rotation:
        """Rotations uniform on SO(3) (normalised Gaussian quaternions).

        ``rng`` is a ``numpy.random.Generator`` or anything ``default_rng`` takes.
        """
        g = np.random.default_rng(rng)
        q = g.standard_normal(as_shape(shape) + (4,))
        return _wrap(quat_normalize(q))

    @classmethod
    def concatenate(cls, rotations: Iterable[Rotation], axis: int = 0) -> Rotation:
        """Join batches along a batch axis; single rotations count as batches of one."""
        qs = [r._q if r._q.ndim > 1 else A.reshape(r._q, (1, 4)) for r in rotations]
        if not qs:
            raise ValueError("expected at least one Rotation to concatenate, got none")
        ref = next((q for q in qs if foreign(q)), None)
        if ref is not None:  # numpy rotations join another library's
            qs = list(joined(qs, ref))
        try:
            return _wrap(A.concat(qs, axis=axis - 1 if axis < 0 else axis))
        except (ValueError, IndexError, RuntimeError, TypeError, np.exceptions.AxisError):
            shapes = ", ".join(str(q.shape[:-1]) for q in qs)
            raise ValueError(f"cannot concatenate batches of shapes {shapes} along batch axis {axis}") from None

    # -- export ---------------------------------------------------------------------

    def as_quat(self, *, scalar_first: bool = True, canonical: bool = False) -> NDArray[np.floating]:
        """Unit quaternions ``(..., 4)``, ``(w, x, y, z)`` unless ``scalar_first=False``.

        ``canonical=True`` picks, of ``q`` and ``-q``, the one with ``w > 0`` (ties broken
        by the first nonzero of x, y, z).
        """
        if scalar_first and not canonical:
            q = self._q
            return q.copy() if type(q) is np.ndarray else A.copy(q)  # (torch tensors have no copy())
        q = F.quat_canonical(self._q) if canonical else self._q
        return q if scalar_first else F.xyzw_from_quat(q)

    def as_matrix(self) -> NDArray[np.floating]:
        """Rotation matrices ``(..., 3, 3)``, acting on column vectors."""
        return matrix_from_quat(self._q)

    def as_rotvec(self, *, degrees: bool = False) -> NDArray[np.floating]:
        """Rotation vectors ``(..., 3)`` with angle (norm) in [0, pi]."""
        v = rotvec_from_quat(self._q)
        return v / RAD_PER_DEG if degrees else v

    def as_axis_angle(self, *, degrees: bool = False) -> tuple[NDArray[np.floating], NDArray[np.floating]]:
        """Unit axes ``(..., 3)`` and angles ``(...)`` in [0, pi]; the identity gets the x axis."""
        axis, angle = F.axis_angle_from_quat(self._q)
        return axis, (angle / RAD_PER_DEG if degrees else angle)

    def as_mrp(self) -> NDArray[np.floating]:
        """Modified Rodrigues parameters ``(..., 3)``, the set with norm at most 1."""
        return F.mrp_from_quat(self._q)

    def as_quaternion(self) -> Quaternion:
        """The unit quaternions as a :class:`Quaternion`."""
        return Quaternion.from_array(self._q)

    # -- Euler and Davenport angles (conventions, ranges, gimbal lock: orientation.euler) --

    @classmethod
    def from_euler(cls, seq: Any, angles: ArrayLike, *, degrees: bool | None = None) -> Rotation:
        """Rotations from Euler angles about 1 to 3 basis axes.

        Parameters
        ----------
        seq : str or EulerSequence
            ``"ZYX"`` (UPPER CASE: intrinsic, ``R = Rz Ry Rx``), ``"xyz"`` (lower case:
            extrinsic, x first), ``"z"``, ``"xy"``..., or ``EulerSequence("ZYX", "intrinsic")``.
        angles : array_like, shape (..., n) for n axes, or (...) for one axis
            In the sequence's order. Degrees are reduced exactly, so multiples of 90
            degrees give exact quaternions.

        ``seq`` may also be a tool's convention (``orientation.conventions.UNITY``): the
        angles are then in its storage order and its own units; ``degrees``, if given,
        must agree with those units.
        """
        if hasattr(seq, "to_rotation"):
            _check_units(seq, degrees)
            return seq.to_rotation(angles)
        a = as_array(angles, (), "Euler angles")
        # numpy angles skip the seam's dispatch (a third of a single from_euler's time)
        return _wrap((_quat_from_euler_np if type(a) is np.ndarray else quat_from_euler)(seq, a, degrees=bool(degrees)))

    def as_euler(
        self,
        seq: Any,
        *,
        degrees: bool | None = None,
        gimbal: str = "warn",
        hint: ArrayLike | None = None,
        lock_tol: float | None = None,
    ) -> NDArray[np.floating]:
        """Euler angles ``(..., 3)`` for a three-axis sequence, in its order.

        The first and third angles are in (-pi, pi]; the middle one in [-pi/2, pi/2]
        (Tait-Bryan) or [0, pi] (proper Euler). They reproduce the rotation to rounding
        everywhere, however close to gimbal lock. Within ``lock_tol`` (4 eps) of the lock
        the third angle is set to 0 and the first carries the whole rotation about the
        locked axis; ``gimbal`` ("warn", "raise", "ignore") says what to do about it
        (see :meth:`gimbal_lock`).

        hint : array_like, shape (..., 3), optional
            Previous angles (same units): among the triples that give these rotations,
            return the nearest to ``hint`` instead, 2 pi shifts included, the free split
            at gimbal lock chosen nearest too; no gimbal warning is then given.

        ``seq`` may also be a tool's convention (``orientation.conventions.UNITY``): the
        angles come in its storage order and units.
        """
        if type(seq) is not str and hasattr(seq, "from_rotation"):
            _check_units(seq, degrees)
            if hint is not None or lock_tol is not None:
                raise ValueError(f"hint= and lock_tol= take an Euler sequence, not the convention {seq.name!r}")
            return seq.from_rotation(self, gimbal=gimbal)
        degrees = bool(degrees)
        if hint is None:
            # stored numpy quaternions skip the seam's dispatch (a third of a single as_euler's time)
            return (_euler_from_quat_np if type(self._q) is np.ndarray else euler_from_quat)(
                self._q, seq, degrees, gimbal, lock_tol
            )
        angles = euler_from_quat(self._q, seq, degrees=degrees, gimbal="ignore", lock_tol=lock_tol)
        h = as_array(hint, (3,), "hint angles")
        if not np.isfinite(h).all():
            raise ValueError("expected finite hint angles, got NaN or infinity")
        return F.nearest_euler(angles, h, seq, degrees=degrees)

    def gimbal_lock(
        self, seq: Any, *, tol: float | None = None, degrees: bool = False
    ) -> tuple[NDArray[np.bool_], NDArray[np.floating]]:
        """``(locked, distance)``: a mask ``(...)`` of rotations within ``tol`` of gimbal lock
        for ``seq`` and each one's distance ``(...)`` to it, the angle in [0, pi/2] from the
        middle Euler angle to its nearest singular value (``tol`` defaults to the one
        :meth:`as_euler` uses)."""
        return F.gimbal_lock(self._q, seq, tol=tol, degrees=degrees)

    @classmethod
    def from_davenport(cls, axes: ArrayLike, kind: str, angles: ArrayLike, *, degrees: bool = False) -> Rotation:
        """Rotations by ``angles`` ``(..., 3)`` about three axes ``(3, 3)`` (one per row, the
        middle one orthogonal to the other two); ``kind`` is "intrinsic" or "extrinsic".
        Tensors (angles or axes) stay in their library."""
        a = as_array(angles, (3,), "Davenport angles")
        return _wrap(F.quat_from_davenport(axes if A.foreign(axes) else np.asarray(axes), kind, a, degrees=degrees))

    def as_davenport(
        self, axes: ArrayLike, kind: str, *, degrees: bool = False, gimbal: str = "warn"
    ) -> NDArray[np.floating]:
        """Davenport angles ``(..., 3)`` about ``axes``; the middle one in
        ``[-lam, pi - lam]`` (``lam >= 0``) or ``[-pi - lam, -lam]`` (``lam < 0``), ``lam``
        the signed angle from the first axis to the third about the second, in the
        extrinsic order (see :func:`orientation.functional.davenport_from_quat`)."""
        return F.davenport_from_quat(self._q, axes if A.foreign(axes) else np.asarray(axes), kind, degrees=degrees,
                                     gimbal=gimbal)

    # -- group operations --------------------------------------------------------------

    def __mul__(self, other: Rotation) -> Rotation:
        if not isinstance(other, Rotation):
            return NotImplemented
        return _wrap(quat_compose(self._q, other._q))

    __matmul__ = __mul__

    def inv(self) -> Rotation:
        """The inverse rotations."""
        q = self._q
        return _wrap((_quat_conjugate_np if type(q) is np.ndarray else quat_conjugate)(q))

    def power(self, t: ArrayLike) -> Rotation:
        """Fractional rotations ``r^t``: ``t`` ``(...)`` times the angle, about the same axis.

        The principal angle in [0, pi] is scaled (an exact half turn keeps the axis of its
        stored quaternion), so ``r.power(0.5)`` is the rotation halfway to ``r`` and
        ``r.power(-1)`` is ``r.inv()``. ``t`` broadcasts with the batch; ``r ** t`` is the
        same. It is :func:`orientation.interpolation.slerp` from the identity, exact to eps.
        """
        if A.foreign(self._q) and isinstance(t, int | float) and math.isfinite(t):
            return _wrap(F.quat_power(self._q, t))  # joins the tensor's library there (no numpy array in between)
        return _wrap(F.quat_power(self._q, finite(t, "exponents")))

    def __pow__(self, t: ArrayLike, modulus: None = None) -> Rotation:
        if modulus is not None:
            return NotImplemented
        return self.power(t)

    def apply(self, vectors: ArrayLike, *, inverse: bool = False) -> NDArray[np.floating]:
        """Rotate vectors ``(..., 3)``: ``R v`` (or ``R^T v`` with ``inverse=True``).

        The batch shapes of the rotations and the vectors broadcast.
        """
        v = as_array(vectors, (3,), "vectors")
        return quat_rotate(quat_conjugate(self._q) if inverse else self._q, v)

    def magnitude(self) -> NDArray[np.floating]:
        """Rotation angles in [0, pi]."""
        return quat_angle(self._q)

    def angle_to(self, other: Rotation) -> NDArray[np.floating]:
        """Geodesic distance: the angle in [0, pi] of ``self.inv() * other``, broadcasting;
        accurate to a few eps relative at every angle (``distance(other)``)."""
        return F.distance(self._q, as_unit_quats(other))

    def approx_equal(self, other: Rotation, atol: float | None = None, *, degrees: bool = False) -> Any:
        """Whether the rotations are within ``atol`` (an angle) of each other, elementwise.

        ``q`` and ``-q`` are the same rotation. ``atol`` defaults to the square root of
        the dtype's eps (1.5e-8 rad for float64).
        """
        limit = _default_tol(self._q.dtype) if atol is None else float(atol) * (RAD_PER_DEG if degrees else 1.0)
        return self.angle_to(other) <= limit

    def __eq__(self, other: object) -> Any:
        if not isinstance(other, Rotation):
            return NotImplemented
        p, q = self._q, other._q
        return A.all_last(p == q) | A.all_last(p == -q)

    def __ne__(self, other: object) -> Any:
        eq = self.__eq__(other)
        return eq if eq is NotImplemented else ~eq

    # -- geometry, statistics and calculus (orientation.functional.geometry, .statistics, .calculus) --

    @classmethod
    def exp(cls, rotvec: ArrayLike) -> Rotation:
        """Exponential map of rotation vectors ``(..., 3)`` (same as :meth:`from_rotvec`)."""
        return _wrap(quat_from_rotvec(as_array(rotvec, (3,), "rotation vectors")))

    def log(self) -> NDArray[np.floating]:
        """Logarithm map: rotation vectors ``(..., 3)`` with angle in [0, pi]."""
        return rotvec_from_quat(self._q)

    @classmethod
    def between(cls, u: ArrayLike, v: ArrayLike) -> Rotation:
        """Shortest-arc rotations taking directions ``u`` to ``v`` ``(..., 3)``; see
        :func:`orientation.geometry.between` for the antiparallel case."""
        return _wrap(F.between(u, v))

    @classmethod
    def look_at(cls, forward: ArrayLike, up: ArrayLike, *, forward_axis: Any = "x", up_axis: Any = "z") -> Rotation:
        """Rotations pointing ``forward_axis`` along ``forward``, ``up_axis`` toward ``up``;
        see :func:`orientation.geometry.look_at`."""
        return _wrap(F.look_at(forward, up, forward_axis=forward_axis, up_axis=up_axis))

    @classmethod
    def from_basis(cls, x: ArrayLike | None = None, y: ArrayLike | None = None, z: ArrayLike | None = None) -> Rotation:
        """Rotations from two of the images of the body axes; see :func:`orientation.geometry.from_basis`."""
        return _wrap(F.quat_from_basis(x, y, z))

    @classmethod
    def align_vectors(
        cls, a: ArrayLike, b: ArrayLike, weights: ArrayLike | None = None, *, return_sensitivity: bool = False
    ) -> tuple[Any, ...]:
        """Rotations ``R`` minimising ``sum w |a - R b|^2`` over ``(..., n, 3)`` pairs, with the
        weighted RMS residual (and sensitivity); see :func:`orientation.geometry.align_vectors`."""
        q, *rest = F.align_vectors(a, b, weights, return_sensitivity=return_sensitivity)
        return (_wrap(q), *rest)

    def mean(
        self,
        weights: ArrayLike | None = None,
        *,
        axis: int | tuple[int, ...] | None = None,
        method: str = "chordal",
        max_iterations: int = 64,
        tol: float | None = None,
        return_info: bool = False,
    ) -> Any:
        """Mean rotation (chordal, geodesic or median) over batch axes; see
        :func:`orientation.statistics.mean`."""
        result = F.mean(
            self._q, weights, axis=axis, method=method, max_iterations=max_iterations, tol=tol, return_info=return_info
        )
        return (_wrap(result[0]), result[1]) if return_info else _wrap(result)

    def sample(self, spread: ArrayLike, shape: int | Sequence[int] = (), rng: Any = None) -> Rotation:
        """Random rotations ``self * exp(spread e)``, ``e`` standard normal; see
        :func:`orientation.statistics.sample`."""
        return _wrap(F.sample(self._q, spread, as_shape(shape), rng))

    def swing_twist(self, axis: ArrayLike) -> tuple[Rotation, Rotation]:
        """``(swing, twist)`` with ``self = swing * twist`` and ``twist`` about ``axis``."""
        swing, twist = F.swing_twist(self._q, axis)
        return _wrap(swing), _wrap(twist)

    def distance(self, other: Rotation, metric: str = "geodesic") -> NDArray[np.floating]:
        """Distance to ``other``: ``"geodesic"``, ``"chordal_quaternion"`` or ``"chordal_matrix"``."""
        return F.distance(self._q, as_unit_quats(other), metric)

    def angular_velocity(self, other: Rotation, dt: ArrayLike, frame: str = "body") -> NDArray[np.floating]:
        """Constant angular velocity ``(..., 3)`` taking ``self`` to ``other`` in ``dt``; see
        :func:`orientation.calculus.angular_velocity`."""
        return F.angular_velocity(self._q, as_unit_quats(other), dt, frame)

    def integrate(self, omega: ArrayLike, dt: ArrayLike, frame: str = "body") -> Rotation:
        """Rotations after turning at constant ``omega`` for ``dt`` (exact exponential); see
        :func:`orientation.calculus.integrate`."""
        return _wrap(F.integrate(self._q, omega, dt, frame))

    # -- batch behaviour --------------------------------------------------------------

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self._q.shape)[:-1]

    @property
    def ndim(self) -> int:
        return self._q.ndim - 1

    @property
    def size(self) -> int:
        return A.size(self._q) // 4

    @property
    def dtype(self) -> np.dtype:
        return self._q.dtype

    def __len__(self) -> int:
        if self._q.ndim == 1:
            raise TypeError("a single rotation (shape ()) has no len()")
        return self._q.shape[0]

    def __getitem__(self, index: Any) -> Rotation:
        if self._q.ndim == 1:
            raise TypeError("a single rotation (shape ()) cannot be indexed")
        idx = index if isinstance(index, tuple) else (index,)
        np.broadcast_to(np.False_, self.shape)[idx]  # IndexError if it reaches past the batch axes
        if any(i is Ellipsis for i in idx):
            idx = idx + (slice(None),)
        elif A.foreign(self._q):
            idx = idx + (Ellipsis,)  # the array API specifies no implicit trailing axes
        return _wrap(self._q[idx])

    def __iter__(self) -> Iterator[Rotation]:
        for i in range(len(self)):
            yield _wrap(self._q[i])

    def reshape(self, *shape: Any) -> Rotation:
        """The same rotations with a new batch shape."""
        new = as_shape(shape[0] if len(shape) == 1 else shape)
        try:
            return _wrap(A.reshape(self._q, new + (4,)))
        except (ValueError, RuntimeError, TypeError):
            raise ValueError(f"cannot reshape {self.size} rotations of batch shape {self.shape} to {new}") from None

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        return (_wrap, (self._q,))

    def __repr__(self) -> str:
        body = A.text(self._q)
        return (
            f"Rotation(shape={self.shape}, quat_wxyz={body}, "
            "convention='active, column vectors, Hamilton, scalar-first (w, x, y, z)')"
        )


def orthonormality_residual(matrix: ArrayLike) -> NDArray[np.floating]:
    """``|M^T M - I|_F`` for matrices ``(..., 3, 3)``: 0 for an exact rotation."""
    return F.matrix_residual(as_array(matrix, (3, 3), "matrices"))


def orthonormalize(matrix: ArrayLike) -> NDArray[np.floating]:
    """The rotation matrices nearest (Frobenius norm) to matrices with ``det > 0``."""
    return Rotation.from_matrix(matrix).as_matrix()
