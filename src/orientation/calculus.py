"""Calculus on SO(3): exponential and logarithm, hat and vee, adjoint, Jacobians, and
angular velocity with its exact integration; the same on SE(3) (``se3_*``, :func:`twist`
and :func:`integrate_twist`) for :class:`~orientation.RigidTransform`.

The functions of :mod:`orientation.functional.calculus`, where each is documented and its
conventions stated, taking a :class:`~orientation.Rotation` or array_like quaternions
``(..., 4)`` (normalised first) wherever they take quaternions; here also the exponential
and logarithm maps and the adjoint, which are conversions of
:mod:`orientation.functional.rotvec` and :mod:`orientation.functional.matrix`.
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike, NDArray

from ._validate import as_array
from .functional import calculus as _fc
from .functional.calculus import (
    hat, left_jacobian, left_jacobian_inv, right_jacobian, right_jacobian_inv, se3_hat, se3_left_jacobian,
    se3_left_jacobian_inv, se3_right_jacobian, se3_right_jacobian_inv, se3_vee, vee,
)  # fmt: skip
from .functional.matrix import matrix_from_quat
from .functional.rotvec import quat_from_rotvec, rotvec_from_quat
from .pose import RigidTransform, _wrap
from .rotation import as_unit_quats

__all__ = [
    "exp", "log", "hat", "vee", "adjoint",
    "left_jacobian", "right_jacobian", "left_jacobian_inv", "right_jacobian_inv",
    "angular_velocity", "angular_velocity_series", "integrate", "integrate_series",
    "euler_rates_to_angular_velocity", "angular_velocity_to_euler_rates",
    "se3_exp", "se3_log", "se3_hat", "se3_vee", "se3_adjoint", "se3_left_jacobian", "se3_right_jacobian",
    "se3_left_jacobian_inv", "se3_right_jacobian_inv", "twist", "integrate_twist",
]  # fmt: skip

Frame = _fc.Frame
euler_rates_to_angular_velocity = _fc.angular_velocity_from_euler_rates
angular_velocity_to_euler_rates = _fc.euler_rates_from_angular_velocity


def exp(rotvec: ArrayLike) -> NDArray[Any]:
    """Exponential map: unit quaternions ``(..., 4)`` of rotation vectors ``(..., 3)``.

    Accurate to about 1 eps at every angle (``sin(t/2)/t`` has no cancellation).
    """
    return quat_from_rotvec(as_array(rotvec, (3,), "rotation vectors"))


def log(quat: Any) -> NDArray[Any]:
    """Logarithm map: rotation vectors ``(..., 3)`` with angle in [0, pi].

    ``2 atan2(|v|, w) / |v|`` is accurate near 0 and near pi alike; at exactly pi the
    sign of the axis is that of the quaternion's vector part (``w >= 0`` chosen first).
    """
    return rotvec_from_quat(as_unit_quats(quat))


def adjoint(quat: Any) -> NDArray[Any]:
    """Adjoint matrices ``(..., 3, 3)``: ``Ad_R = R`` on SO(3) (Solà et al. eq. 139), so that
    ``R exp(phi) = exp(Ad_R phi) R``."""
    return matrix_from_quat(as_unit_quats(quat))


def angular_velocity(q0: Any, q1: Any, dt: ArrayLike, frame: Frame = "body") -> NDArray[Any]:
    """:func:`orientation.functional.calculus.angular_velocity` of Rotations or quaternions."""
    return _fc.angular_velocity(as_unit_quats(q0), as_unit_quats(q1), dt, frame)


def angular_velocity_series(quat: Any, dt: ArrayLike, frame: Frame = "body") -> NDArray[Any]:
    """:func:`orientation.functional.calculus.angular_velocity_series` of a Rotation or quaternions."""
    return _fc.angular_velocity_series(as_unit_quats(quat), dt, frame)


def integrate(quat: Any, omega: ArrayLike, dt: ArrayLike, frame: Frame = "body") -> NDArray[Any]:
    """:func:`orientation.functional.calculus.integrate` from a Rotation or quaternions."""
    return _fc.integrate(as_unit_quats(quat), omega, dt, frame)


def integrate_series(quat: Any, omega: ArrayLike, dt: ArrayLike, frame: Frame = "body") -> NDArray[Any]:
    """:func:`orientation.functional.calculus.integrate_series` from a Rotation or quaternions."""
    return _fc.integrate_series(as_unit_quats(quat), omega, dt, frame)


# -- SE(3) ---------------------------------------------------------------------------------
#
# Twists are ``(..., 6)``, ``(phi, rho)`` or as velocities ``(omega, v)``: the rotation
# part first, as RigidTransform's exponential coordinates (scipy's order; Sophus, manif
# and jaxlie put the translation part first). Poses are RigidTransforms, or homogeneous
# matrices ``(..., 4, 4)`` read as :meth:`RigidTransform.from_matrix` reads them.

TwistFrame = _fc.TwistFrame


def _pose_arrays(x: Any) -> tuple[Any, Any]:
    p = x if isinstance(x, RigidTransform) else RigidTransform.from_matrix(x)
    return p._q, p._t


def se3_exp(twist: ArrayLike) -> RigidTransform:
    """Exponential map: the rigid transforms ``Exp(phi, rho) = (Exp(phi), J_l(phi) rho)`` of
    twists ``(..., 6)`` (:meth:`RigidTransform.from_exp_coords`)."""
    return RigidTransform.from_exp_coords(twist)


def se3_log(pose: Any) -> NDArray[Any]:
    """Logarithm map: twists ``(..., 6)``, rotation angle in [0, pi]
    (:meth:`RigidTransform.as_exp_coords`)."""
    return _fc.exp_coords_from_pose(*_pose_arrays(pose))


def se3_adjoint(pose: Any) -> NDArray[Any]:
    """Adjoint matrices ``(..., 6, 6)`` ``[[R, 0], [[t]x R, R]]``, so that
    ``T Exp(xi) T^-1 = Exp(Ad_T xi)``; also ``xi_spatial = Ad_T xi_body``."""
    return _fc.se3_adjoint(*_pose_arrays(pose))


def twist(pose0: Any, pose1: Any, dt: ArrayLike, frame: TwistFrame = "body") -> NDArray[Any]:
    """:func:`orientation.functional.calculus.pose_twist`: the constant twist ``(..., 6)``
    ``(omega, v)`` taking ``pose0`` to ``pose1`` in ``dt``; ``frame`` ``"body"``
    (``T1 = T0 Exp(xi dt)``) or ``"spatial"`` (``T1 = Exp(xi dt) T0``)."""
    return _fc.pose_twist(*_pose_arrays(pose0), *_pose_arrays(pose1), dt, frame)


def integrate_twist(pose: Any, twist: ArrayLike, dt: ArrayLike, frame: TwistFrame = "body") -> RigidTransform:
    """:func:`orientation.functional.calculus.pose_integrate`: poses after moving at the
    constant ``twist`` ``(..., 6)`` for ``dt`` (exact; the inverse of :func:`twist`)."""
    return _wrap(*_fc.pose_integrate(*_pose_arrays(pose), twist, dt, frame))
