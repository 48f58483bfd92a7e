"""Calculus on SO(3): exponential and logarithm, hat and vee, adjoint, Jacobians, and
angular velocity with its exact integration.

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
    hat, left_jacobian, left_jacobian_inv, right_jacobian, right_jacobian_inv, vee,
)  # fmt: skip
from .functional.matrix import matrix_from_quat
from .functional.rotvec import quat_from_rotvec, rotvec_from_quat
from .rotation import as_unit_quats

__all__ = [
    "exp", "log", "hat", "vee", "adjoint",
    "left_jacobian", "right_jacobian", "left_jacobian_inv", "right_jacobian_inv",
    "angular_velocity", "angular_velocity_series", "integrate", "integrate_series",
    "euler_rates_to_angular_velocity", "angular_velocity_to_euler_rates",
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
