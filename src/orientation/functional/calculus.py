"""Calculus on SO(3): hat and vee, Jacobians, angular velocity with its exact integration,
and the kinematics of Euler angles; on SE(3): hat and vee, the adjoint, Jacobians, twists
between poses and their exact integration. (The exponential and logarithm maps are
:func:`.rotvec.quat_from_rotvec` and :func:`.rotvec.rotvec_from_quat`; the adjoint of a
rotation is its matrix, :func:`.matrix.matrix_from_quat`.)

Functions take and return plain arrays: rotation vectors ``(..., 3)`` (the Lie algebra,
axis times angle in radians; array_like, checked here), unit quaternions ``(..., 4)``
scalar-first ``(w, x, y, z)`` (float arrays), matrices ``(..., 3, 3)``. Batch shapes
broadcast. Formulas: ``orientation._kernels.calculus`` (Jacobians, integration steps).

Conventions (Solà, Deray & Atchuthan, "A micro Lie theory for state estimation in
robotics", arXiv:1812.01537, 2018, whose equation numbers are cited):

* ``exp(phi)`` is the rotation by ``|phi|`` about ``phi / |phi|`` (eq. 133 ff.), ``log``
  its inverse with angle in [0, pi];
* the right Jacobian relates a body-frame (right) perturbation, the left Jacobian a
  world-frame (left) one: ``exp(phi + d) ~ exp(phi) exp(J_r(phi) d)`` and
  ``exp(phi + d) ~ exp(J_l(phi) d) exp(phi)`` (eqs. 41, 44);
* angular velocity in the **body frame** ``omega_b`` satisfies ``dR/dt = R [omega_b]x``,
  in the **world frame** ``omega_w = R omega_b`` satisfies ``dR/dt = [omega_w]x R``, for
  ``R`` taking body coordinates to world coordinates (active, column vectors).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._backend import asarray_like, namespace
from .._kernels import calculus as _kc
from .._validate import as_array, choice, warn
from ._plumbing import RAD_PER_DEG, map_rows
from ._seam import array_api
from .euler import EulerSequence, lock_tolerance
from .pose import exp_coords_from_pose, pose_from_exp_coords, pose_inverse, pose_multiply
from .quaternion import quat_compose, quat_conjugate, quat_multiply, quat_rotate
from .rotvec import quat_from_axis_angle, quat_from_rotvec, rotvec_from_quat

__all__ = [
    "hat", "vee", "left_jacobian", "right_jacobian", "left_jacobian_inv", "right_jacobian_inv",
    "angular_velocity", "angular_velocity_series", "integrate", "integrate_series",
    "angular_velocity_from_euler_rates", "euler_rates_from_angular_velocity",
    "se3_hat", "se3_vee", "se3_adjoint", "se3_left_jacobian", "se3_right_jacobian", "se3_left_jacobian_inv",
    "se3_right_jacobian_inv", "pose_twist", "pose_integrate",
]  # fmt: skip

Frame = Literal["body", "world"]
TwistFrame = Literal["body", "spatial"]


def _vec(v: Any, name: str) -> np.ndarray:
    a = as_array(v, (3,), name)
    if not np.isfinite(a).all():
        raise ValueError(f"expected finite {name}, got NaN or infinity")
    return a


@array_api
def hat(v: ArrayLike) -> NDArray[np.floating]:
    """Skew matrices ``[v]x`` ``(..., 3, 3)`` with ``[v]x u = v x u`` (Solà et al. eq. 9)."""
    a = as_array(v, (3,), "vectors")
    x, y, z = a[..., 0], a[..., 1], a[..., 2]
    zero = np.zeros_like(x)
    return np.stack([zero, -z, y, z, zero, -x, -y, x, zero], axis=-1).reshape(a.shape[:-1] + (3, 3))


@array_api
def vee(m: ArrayLike) -> NDArray[np.floating]:
    """Inverse of :func:`hat`: ``(m21 - m12, m02 - m20, m10 - m01) / 2`` for ``(..., 3, 3)``.

    Exact for skew matrices; for any other matrix it is ``vee`` of its skew part.
    """
    a = as_array(m, (3, 3), "matrices")
    x = a[..., 2, 1] - a[..., 1, 2]
    y = a[..., 0, 2] - a[..., 2, 0]
    z = a[..., 1, 0] - a[..., 0, 1]
    return 0.5 * np.stack([x, y, z], axis=-1)


def _jacobian(fn: Any, loop: Any, rotvec: ArrayLike) -> NDArray[np.floating]:
    v = _vec(rotvec, "rotation vectors")
    return map_rows(fn, loop, [(v, 1)], [(3, 3)])[0]


@array_api
def left_jacobian(rotvec: ArrayLike) -> NDArray[np.floating]:
    """Left Jacobian ``J_l(phi)`` ``(..., 3, 3)`` of the exponential map (Solà et al. eq. 145).

    ``J_l(phi) = I + (1 - cos t)/t^2 [phi]x + (t - sin t)/t^3 [phi]x^2``; a Taylor series
    below ``t = 0.5`` (see ``orientation._kernels.calculus.THETA_SERIES``).
    """
    return _jacobian(_kc.left_jacobian, _kc.left_jacobian_rows, rotvec)


@array_api
def right_jacobian(rotvec: ArrayLike) -> NDArray[np.floating]:
    """Right Jacobian ``J_r(phi) = J_l(-phi) = J_l(phi)^T`` (Solà et al. eq. 143)."""
    return _jacobian(_kc.right_jacobian, _kc.right_jacobian_rows, rotvec)


@array_api
def left_jacobian_inv(rotvec: ArrayLike) -> NDArray[np.floating]:
    """``J_l(phi)^-1 = I - [phi]x / 2 + (1/t^2 - (1 + cos t)/(2 t sin t)) [phi]x^2``
    (Solà et al. eq. 146); infinite at ``|phi| = 2 pi``."""
    return _jacobian(_kc.left_jacobian_inv, _kc.left_jacobian_inv_rows, rotvec)


@array_api
def right_jacobian_inv(rotvec: ArrayLike) -> NDArray[np.floating]:
    """``J_r(phi)^-1 = J_l(-phi)^-1`` (Solà et al. eq. 144)."""
    return _jacobian(_kc.right_jacobian_inv, _kc.right_jacobian_inv_rows, rotvec)


def _dt(dt: ArrayLike) -> np.ndarray:
    d = as_array(dt, (), "time steps")
    if not (np.isfinite(d).all() and (d > 0).all()):
        raise ValueError(f"expected finite positive time steps, got {np.asarray(dt).tolist()}")
    return d


def _steps(d: np.ndarray, like: Any) -> Any:
    """Time steps ``(...)`` as a column ``(..., 1)`` beside vectors ``like``, in their library."""
    d = d[..., None]
    return d if type(like) is np.ndarray else asarray_like(namespace(like), d, like)


def angular_velocity(q0: np.ndarray, q1: np.ndarray, dt: ArrayLike, frame: Frame = "body") -> NDArray[np.floating]:
    """Constant angular velocity ``(..., 3)`` (rad per unit of ``dt``) turning unit
    quaternions ``q0`` into ``q1`` in time ``dt``, taking the shortest way (angle at most pi).

    ``frame="body"``: ``log(q0* q1) / dt``, so that ``q1 = q0 exp(omega dt)``;
    ``frame="world"``: ``log(q1 q0*) / dt``, so that ``q1 = exp(omega dt) q0``.
    """
    choice(frame, "frame", ("body", "world"))
    pc = quat_conjugate(q0)
    rel = quat_multiply(pc, q1) if frame == "body" else quat_multiply(q1, pc)
    v = rotvec_from_quat(rel)
    return v / _steps(_dt(dt), v)


def angular_velocity_series(q: np.ndarray, dt: ArrayLike, frame: Frame = "body") -> NDArray[np.floating]:
    """Angular velocities ``(n - 1, ..., 3)`` between consecutive unit quaternions ``(n, ..., 4)``.

    Sample ``k`` is taken at the start of step ``k`` of length ``dt[k]`` (a scalar, or
    ``(n - 1, ...)``); each velocity is the constant one of :func:`angular_velocity` over
    its step, so :func:`integrate_series` reproduces the samples.
    """
    if q.ndim < 2 or q.shape[0] < 2:
        raise ValueError(f"expected a series of at least 2 orientations along the first axis, got shape {q.shape[:-1]}")
    d = _dt(dt)
    if d.ndim:  # (n - 1,) or (n - 1, ...): align its first axis with the steps
        d = d.reshape(d.shape + (1,) * (q.ndim - 1 - d.ndim))
    return angular_velocity(q[:-1], q[1:], d, frame)


def integrate(q: np.ndarray, omega: ArrayLike, dt: ArrayLike, frame: Frame = "body") -> NDArray[np.floating]:
    """Orientation ``(..., 4)`` after rotating unit quaternions ``q`` at constant ``omega``
    ``(..., 3)`` for ``dt``.

    The exact solution of ``dq/dt = q (0, omega_b) / 2`` (body) or ``(0, omega_w) q / 2``
    (world): ``q exp(omega dt)`` or ``exp(omega dt) q`` (Solà et al. eqs. 22-23), not an
    Euler forward step.
    """
    choice(frame, "frame", ("body", "world"))
    w = _vec(omega, "angular velocities")
    step = quat_from_rotvec(w * _steps(_dt(dt), w))
    return quat_compose(q, step) if frame == "body" else quat_compose(step, q)


def overflow_text(step: int, item: tuple[int, ...], omega: str, dt: str) -> str:
    """What :func:`integrate_series` says of a step whose ``omega dt`` is not finite."""
    where = f" (item {item})" if item else ""
    return f"step {step}{where}: omega dt overflows (the step's rotation vector is not finite): omega = {omega}, dt = {dt}"


@array_api
def integrate_series(q: np.ndarray, omega: ArrayLike, dt: ArrayLike, frame: Frame = "body") -> NDArray[np.floating]:
    """Orientations ``(n + 1, ..., 4)`` from unit quaternions ``q`` ``(..., 4)`` through ``n`` steps.

    ``omega`` ``(n, ..., 3)`` is held constant over each step of length ``dt`` (a scalar
    or ``(n, ...)``) and each step is the exact exponential of :func:`integrate`
    (a zero-order hold). The running products of the steps are a scan, each product
    renormalised, so there is no drift in norm and the rounding grows with ``log n``
    rather than ``n``: 10^4 random steps come within 2.5-2.75 eps of the exact
    running product (they drifted to 20-23 eps when taken one after the other).
    """
    choice(frame, "frame", ("body", "world"))
    w = _vec(omega, "angular velocities")
    if w.ndim < 2:
        raise ValueError(f"expected angular velocities of shape (n, ..., 3), got {w.shape}")
    d = _dt(dt)
    batch = np.broadcast_shapes(q.shape[:-1], w.shape[1:-1], d.shape[1:] if d.ndim else ())
    n = w.shape[0]
    q0 = np.ascontiguousarray(np.broadcast_to(q, batch + (4,)), dtype=np.float64).reshape(-1, 4)
    om = np.ascontiguousarray(np.broadcast_to(w, (n,) + batch + (3,)), dtype=np.float64).reshape(-1, 3)
    if d.ndim:  # (n,) or (n, ...): align its first axis with the steps
        d = d.reshape(d.shape + (1,) * (len(batch) + 1 - d.ndim))
    dd = np.ascontiguousarray(np.broadcast_to(d, (n,) + batch), dtype=np.float64).reshape(-1)
    out = np.empty(((n + 1) * q0.shape[0], 4))
    r = int(_kc.integrate_series_rows(q0, om, dd, frame == "world", out))
    if r >= 0:
        step, item = divmod(r, q0.shape[0])
        item_index = tuple(int(i) for i in np.unravel_index(item, batch)) if batch else ()
        raise ValueError(overflow_text(step, item_index, str(om[r].tolist()), repr(float(dd[r]))))
    dtype = np.float32 if q.dtype == np.float32 and w.dtype == np.float32 else np.float64
    return out.reshape((n + 1,) + batch + (4,)).astype(dtype, copy=False)


# -- Euler angle kinematics -------------------------------------------------------------


def _euler_rate_matrix(angles: np.ndarray, seq: Any, frame: str) -> tuple[np.ndarray, np.ndarray]:
    """``E (..., 3, 3)`` with ``omega = E rates``, and the quaternion of the angles.

    Intrinsic ``R = R1(a) R2(b) R3(c)``: ``omega_w = e1 a' + R1 e2 b' + R1 R2 e3 c'``;
    extrinsic ``R = R3(c) R2(b) R1(a)``: ``omega_w = R3 R2 e1 a' + R3 e2 b' + e3 c'``;
    ``omega_b = R^T omega_w``. Derived by differentiating the product term by term: a
    rotation about the fixed unit axis ``e`` at rate ``a'`` has ``dR/dt = a' [e]x R``, and
    ``A [e]x A^T = [A e]x`` moves each axis into the world frame. The angles may be of any
    library (the quaternion functions dispatch); numpy's axes are float64.
    """
    intrinsic, (i, j, k) = _euler_axes(seq)
    xp = namespace(angles)
    shape = tuple(angles.shape)
    eye = np.eye(3)
    e = [xp.broadcast_to(eye[n] if xp is np else asarray_like(xp, eye[n], angles), shape) for n in (i, j, k)]
    q = [quat_from_axis_angle(e[n], angles[..., n]) for n in range(3)]
    if intrinsic:
        r1, r12 = q[0], quat_multiply(q[0], q[1])
        cols = [e[0], quat_rotate(r1, e[1]), quat_rotate(r12, e[2])]
        full = quat_multiply(r12, q[2])
    else:
        r3, r32 = q[2], quat_multiply(q[2], q[1])
        cols = [quat_rotate(r32, e[0]), quat_rotate(r3, e[1]), e[2]]
        full = quat_multiply(r32, q[0])
    if frame == "body":
        inv = quat_conjugate(full)
        cols = [quat_rotate(inv, c) for c in cols]
    return xp.stack(cols, axis=-1), full


def _euler_axes(seq: Any) -> tuple[bool, tuple[int, int, int]]:
    """Whether ``seq`` is intrinsic, and the indices of its three axes."""
    s = EulerSequence.parse(seq)
    return s.intrinsic, s.three_axes("Euler angle kinematics")


def _report_rates_lock(n: int, size: int, seq: Any, gimbal: str) -> None:
    """Warn or raise, as ``gimbal`` says, that ``n`` of ``size`` rotations are at gimbal lock."""
    if not n or gimbal == "ignore":
        return
    message = (
        f"{n} of {size} rotations are at gimbal lock for {seq}: the Euler angle rates are not determined "
        "there and were set to NaN"
    )
    if gimbal == "raise":
        raise ValueError(message + "; gimbal='warn' or 'ignore' returns NaN instead")
    warn(message + "; gimbal='ignore' silences this, gimbal='raise' makes it an error")


def _euler_args(angles: ArrayLike, rates: ArrayLike, what: str, degrees: bool) -> tuple[np.ndarray, np.ndarray]:
    a = _vec(angles, "Euler angles")
    r = _vec(rates, what)
    scale = RAD_PER_DEG if degrees else 1.0
    a, r = np.broadcast_arrays(a * scale, r * (scale if what == "Euler angle rates" else 1.0))
    return a, r


@array_api
def angular_velocity_from_euler_rates(
    angles: ArrayLike, rates: ArrayLike, seq: Any, *, frame: Frame = "body", degrees: bool = False
) -> NDArray[np.floating]:
    """Angular velocity ``(..., 3)`` of a rotation whose Euler angles ``(..., 3)`` in the
    sequence ``seq`` (any of the 12, intrinsic or extrinsic, as in :mod:`.euler`)
    change at ``rates`` ``(..., 3)``.

    ``frame`` as in :func:`angular_velocity`. With ``degrees=True`` angles and rates are in
    degrees (per unit time); the angular velocity is always in radians per unit time.
    """
    choice(frame, "frame", ("body", "world"))
    a, r = _euler_args(angles, rates, "Euler angle rates", degrees)
    e, _ = _euler_rate_matrix(a, seq, frame)
    return np.einsum("...ij,...j->...i", e, r)


@array_api
def euler_rates_from_angular_velocity(
    angles: ArrayLike,
    omega: ArrayLike,
    seq: Any,
    *,
    frame: Frame = "body",
    degrees: bool = False,
    gimbal: str = "warn",
    lock_tol: float | None = None,
) -> NDArray[np.floating]:
    """Euler angle rates ``(..., 3)`` of a rotation with Euler angles ``(..., 3)`` turning at
    ``omega`` ``(..., 3)``: the inverse of :func:`angular_velocity_from_euler_rates`.

    At gimbal lock (the middle angle at +-pi/2 for Tait-Bryan sequences, 0 or pi for
    proper ones) the kinematic matrix is singular, ``|det E| = |cos b|`` or ``|sin b|``:
    the rates of the first and third angles are not determined. Rotations with
    ``|det E| <= lock_tol`` (4 eps by default, as :func:`.euler.euler_from_quat`)
    get NaN rates and are counted: ``gimbal="warn"`` warns, ``"raise"`` raises
    ValueError, ``"ignore"`` is silent. Near the lock the rates are finite and grow like
    ``1 / |det E|``.
    """
    choice(frame, "frame", ("body", "world"))
    choice(gimbal, "gimbal", ("warn", "raise", "ignore"))
    a, w = _euler_args(angles, omega, "angular velocities", degrees)
    e, _ = _euler_rate_matrix(a, seq, frame)
    det = np.linalg.det(e)
    locked = np.abs(det) <= lock_tolerance(np.dtype(np.float64), lock_tol)
    safe = np.where(locked[..., None, None], np.eye(3), e)
    rates = np.linalg.solve(safe, w[..., None])[..., 0]
    rates = np.where(locked[..., None], np.nan, rates)
    _report_rates_lock(int(np.count_nonzero(locked)), locked.size, seq, gimbal)
    return rates / RAD_PER_DEG if degrees else rates


# -- SE(3) ------------------------------------------------------------------------------
#
# Twists ``xi (..., 6)`` are ``(phi, rho)``, rotation vector first, as the exponential
# coordinates of :mod:`.pose` (whose ``pose_from_exp_coords`` and ``exp_coords_from_pose``
# are the exponential and logarithm); poses are ``(q, t)`` array pairs. Formulas and
# sources: ``orientation._kernels.calculus`` (the SE(3) section).


@array_api
def se3_hat(xi: ArrayLike) -> NDArray[np.floating]:
    """The se(3) matrices ``(..., 4, 4)`` ``[[ [phi]x, rho ], [0, 0, 0, 0]]`` of twists
    ``(phi, rho)``, so that ``Exp(xi) = expm(hat(xi))``."""
    a = as_array(xi, (6,), "twists")
    out = np.zeros(a.shape[:-1] + (4, 4), a.dtype if a.dtype == np.float32 else np.float64)
    out[..., :3, :3] = hat(a[..., :3])
    out[..., :3, 3] = a[..., 3:]
    return out


@array_api
def se3_vee(m: ArrayLike) -> NDArray[np.floating]:
    """Inverse of :func:`se3_hat` for ``(..., 4, 4)``: :func:`vee` of the rotation block
    (its skew part) then the translation column; the last row is ignored."""
    a = as_array(m, (4, 4), "se(3) matrices")
    return np.concatenate([vee(a[..., :3, :3]), a[..., :3, 3]], axis=-1)


def _twist_matrices(fn: Any, loop: Any, xi: ArrayLike) -> NDArray[np.floating]:
    v = as_array(xi, (6,), "twists")
    if not np.isfinite(v).all():
        raise ValueError("expected finite twists, got NaN or infinity")
    return map_rows(fn, loop, [(v, 1)], [(6, 6)])[0]


@array_api
def se3_left_jacobian(xi: ArrayLike) -> NDArray[np.floating]:
    """Left Jacobian ``(..., 6, 6)`` of the SE(3) exponential, ``[[J_l(phi), 0], [Q, J_l(phi)]]``
    in the ``(phi, rho)`` order: ``Exp(xi + d) ~ Exp(J_l(xi) d) Exp(xi)`` (Barfoot &
    Furgale 2014, eq. 102, for ``Q``; Solà et al. eq. 180)."""
    return _twist_matrices(_kc.se3_left_jacobian, _kc.se3_left_jacobian_rows, xi)


@array_api
def se3_right_jacobian(xi: ArrayLike) -> NDArray[np.floating]:
    """Right Jacobian ``J_r(xi) = J_l(-xi)`` ``(..., 6, 6)``: ``Exp(xi + d) ~ Exp(xi) Exp(J_r(xi) d)``."""
    return _twist_matrices(_kc.se3_right_jacobian, _kc.se3_right_jacobian_rows, xi)


@array_api
def se3_left_jacobian_inv(xi: ArrayLike) -> NDArray[np.floating]:
    """``J_l(xi)^-1 = [[J^-1, 0], [-J^-1 Q J^-1, J^-1]]`` ``(..., 6, 6)``, ``J^-1 = J_l(phi)^-1``;
    infinite at ``|phi| = 2 pi``."""
    return _twist_matrices(_kc.se3_left_jacobian_inv, _kc.se3_left_jacobian_inv_rows, xi)


@array_api
def se3_right_jacobian_inv(xi: ArrayLike) -> NDArray[np.floating]:
    """``J_r(xi)^-1 = J_l(-xi)^-1`` ``(..., 6, 6)``."""
    return _twist_matrices(_kc.se3_right_jacobian_inv, _kc.se3_right_jacobian_inv_rows, xi)


@array_api
def se3_adjoint(q: np.ndarray, t: np.ndarray) -> NDArray[np.floating]:
    """Adjoint matrices ``(..., 6, 6)`` ``[[R, 0], [[t]x R, R]]`` of poses ``(q, t)``:
    ``T Exp(xi) T^-1 = Exp(Ad_T xi)`` (Solà et al. eq. 175, in the ``(phi, rho)`` order)."""
    return map_rows(_kc.se3_adjoint, _kc.se3_adjoint_rows, [(q, 1), (t, 1)], [(6, 6)])[0]


def pose_twist(
    q0: np.ndarray, t0: np.ndarray, q1: np.ndarray, t1: np.ndarray, dt: ArrayLike, frame: TwistFrame = "body"
) -> NDArray[np.floating]:
    """The constant twist ``(..., 6)`` ``(omega, v)`` (per unit of ``dt``) moving pose 0 to
    pose 1 in time ``dt``, along the principal logarithm (rotation by at most pi).

    ``frame="body"``: ``Log(T0^-1 T1) / dt``, so that ``T1 = T0 Exp(xi dt)``; its ``omega``
    is :func:`angular_velocity`'s body one and ``v`` the velocity of the body origin in
    body axes when the motion is pure translation. ``frame="spatial"``:
    ``Log(T1 T0^-1) / dt``, so that ``T1 = Exp(xi dt) T0`` (the twist in world
    coordinates; ``v`` is the velocity of the world point at the origin). The two are
    related by the adjoint, ``xi_s = Ad_T0 xi_b``.
    """
    choice(frame, "frame", ("body", "spatial"))
    qi, ti = pose_inverse(q0, t0)
    rel = pose_multiply(qi, ti, q1, t1) if frame == "body" else pose_multiply(q1, t1, qi, ti)
    return exp_coords_from_pose(*rel) / _dt(dt)[..., None]


def pose_integrate(
    q: np.ndarray, t: np.ndarray, xi: ArrayLike, dt: ArrayLike, frame: TwistFrame = "body"
) -> tuple[np.ndarray, np.ndarray]:
    """Poses after moving at the constant twist ``xi`` ``(..., 6)`` for ``dt``: the exact
    ``T Exp(xi dt)`` (body twist) or ``Exp(xi dt) T`` (spatial), :func:`pose_twist`'s
    inverse."""
    choice(frame, "frame", ("body", "spatial"))
    v = as_array(xi, (6,), "twists")
    step = pose_from_exp_coords(v * _dt(dt)[..., None])
    return pose_multiply(q, t, *step) if frame == "body" else pose_multiply(*step, q, t)
