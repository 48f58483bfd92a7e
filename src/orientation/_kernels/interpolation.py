"""Interpolation kernels: slerp and its relatives, Squad, and the C2 rotation spline.

Quaternions are scalar-first ``(w, x, y, z)`` and unit. Every slerp in the library is
``a (a^-1 b)^t`` computed by three scalar functions:

* :func:`arc` gives the half-angle ``h`` and unit axis ``n`` of ``a^-1 b`` (so that
  ``a^-1 b = cos h + n sin h``) after choosing the sign of ``b`` for the path;
* :func:`fraction` gives the increment ``(a^-1 b)^t - 1`` from ``t h`` and ``n``;
* :func:`advance` gives ``a + a p``.

Working with the difference ``b - a`` and the increment ``(a^-1 b)^t - 1`` instead of
``a^-1 b`` and ``(a^-1 b)^t`` keeps small arcs exact: ``b - a`` is computed with one
rounding relative to itself, so the axis and ``h = atan2(|v|, w)`` are accurate to a
few eps relative to the angle (``acos`` of the dot product, or the vector part of the
product ``a^-1 b``, would lose everything below ~1e-8 rad), and the result is ``a``
plus an increment accurate relative to its size, rounded once.
"""

from __future__ import annotations

import math

from . import kernel, rows, scalar
from .calculus import jacobian_coefficients, jacobian_rate_coefficients, right_jacobian, right_jacobian_inv
from .quaternion import multiply, norm3, normalize
from .status import OK
from .trig import atan2
from .rotvec import quat_from_rotvec

SHORT, LONG, GIVEN = 0, 1, 2


@scalar
def arc(aw, ax, ay, az, bw, bx, by, bz, path):
    """Half-angle ``h`` in [0, pi] and unit axis of ``a^-1 b``, b's sign set by ``path``.

    ``SHORT`` negates ``b`` when ``a.b < 0`` (``h <= pi/2``: the rotation by at most
    pi), ``LONG`` when ``a.b > 0``, ``GIVEN`` never. Ends exactly a half turn apart
    (``a.b = 0``) keep ``b`` as given. ``a^-1 b = +-1`` (no axis) gets the x axis.
    """
    d = aw * bw + ax * bx + ay * by + az * bz
    e = 1.0 if d >= 0.0 else -1.0  # the sign of b nearer to a
    g = 1.0  # the sign of b on the path
    if (path == SHORT and d < 0.0) or (path == LONG and d > 0.0):
        g = -1.0
    # vec(a* (e b - a)) = e vec(a* b) exactly, since a* a is real; e b - a is the small
    # difference, computed with one rounding relative to itself.
    _, vx, vy, vz = multiply(aw, -ax, -ay, -az, e * bw - aw, e * bx - ax, e * by - ay, e * bz - az)
    vx, vy, vz, d = g * e * vx, g * e * vy, g * e * vz, g * d
    s = norm3(vx, vy, vz)
    if s == 0.0:
        return (0.0 if d >= 0.0 else math.pi), 1.0, 0.0, 0.0
    return atan2(s, d), vx / s, vy / s, vz / s


@scalar
def fraction(h, nx, ny, nz, t):
    """``(cos h + n sin h)^t - 1 = (-2 sin^2(t h / 2), n sin(t h))``, free of cancellation."""
    th = t * h
    s = math.sin(0.5 * th)
    k = math.sin(th)
    return -2.0 * s * s, k * nx, k * ny, k * nz


@scalar
def advance(aw, ax, ay, az, pw, px, py, pz):
    """``a + a p``: ``a`` moved by the increment ``p``."""
    w, x, y, z = multiply(aw, ax, ay, az, pw, px, py, pz)
    return aw + w, ax + x, ay + y, az + z


@scalar
def slerp(aw, ax, ay, az, bw, bx, by, bz, t, path):
    """``a (a^-1 b)^t`` along the great arc chosen by ``path`` (Shoemake 1985)."""
    h, nx, ny, nz = arc(aw, ax, ay, az, bw, bx, by, bz, path)
    pw, px, py, pz = fraction(h, nx, ny, nz, t)
    return advance(aw, ax, ay, az, pw, px, py, pz)


@scalar
def lerp(aw, ax, ay, az, bw, bx, by, bz, t, path):
    """``a + t (b - a)`` with b's sign set by ``path`` as in :func:`arc`."""
    d = aw * bw + ax * bx + ay * by + az * bz
    if (path == SHORT and d < 0.0) or (path == LONG and d > 0.0):
        bw, bx, by, bz = -bw, -bx, -by, -bz
    return aw + t * (bw - aw), ax + t * (bx - ax), ay + t * (by - ay), az + t * (bz - az)


@scalar
def nlerp(aw, ax, ay, az, bw, bx, by, bz, t, path):
    """:func:`lerp` normalised, and a status (ZERO where the lerp passes through 0)."""
    return normalize(*lerp(aw, ax, ay, az, bw, bx, by, bz, t, path))


@scalar
def locate(times, x, k):
    """Segment ``k`` with ``times[k] <= x <= times[k + 1]``, trying the guess ``k`` first.

    Takes the key times array (not floats); ``x`` must lie in ``[times[0], times[-1]]``.
    Sorted queries reuse the previous segment, so the search is O(1) per query for them.
    """
    last = times.shape[0] - 2
    if times[k] <= x <= times[k + 1]:
        return k
    lo, hi = 0, last
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if times[mid] <= x:
            lo = mid
        else:
            hi = mid - 1
    return lo


@scalar
def segment_fraction(x, t0, t1):
    """``(x - t0) / (t1 - t0)``, the fraction of the segment ``[t0, t1]`` elapsed at ``x``;
    where the segment is longer than the largest float, the same from the halved times
    (exact, but for the last bit of a subnormal ``x``: nothing beside such a segment)."""
    d = t1 - t0
    if d == math.inf:
        return (0.5 * x - 0.5 * t0) / (0.5 * t1 - 0.5 * t0)
    return (x - t0) / d


slerp_rows = rows(slerp, (4, 4, 0), (4,), params=('path',))


lerp_rows = rows(lerp, (4, 4, 0), (4,), params=('path',))
nlerp_rows = rows(nlerp, (4, 4, 0), (4,), status=True, params=('path',))


@kernel
def arcs_rows(q, out):
    """Short arcs between consecutive keys: ``(h, nx, ny, nz)`` per segment."""
    for i in range(out.shape[0]):
        h, x, y, z = arc(q[i, 0], q[i, 1], q[i, 2], q[i, 3], q[i + 1, 0], q[i + 1, 1], q[i + 1, 2], q[i + 1, 3], SHORT)
        out[i, 0] = h
        out[i, 1] = x
        out[i, 2] = y
        out[i, 3] = z


@kernel
def slerp_keys_rows(q, arcs, times, t, out):
    """Piecewise slerp through keys ``q`` at ``times``, evaluated at ``t`` (in range)."""
    k = 0
    for i in range(out.shape[0]):
        k = locate(times, t[i], k)
        u = segment_fraction(t[i], times[k], times[k + 1])
        pw, px, py, pz = fraction(arcs[k, 0], arcs[k, 1], arcs[k, 2], arcs[k, 3], u)
        w, x, y, z = advance(q[k, 0], q[k, 1], q[k, 2], q[k, 3], pw, px, py, pz)
        out[i, 0] = w
        out[i, 1] = x
        out[i, 2] = y
        out[i, 3] = z


# -- Squad ------------------------------------------------------------------------------


@kernel
def squad_controls_rows(q, out):
    """Shoemake's inner control points ``s_i = q_i exp(-(log(q_i^-1 q_i+1) + log(q_i^-1 q_i-1)) / 4)``.

    The end keys are their own control points. ``q`` must be sign-continuous.
    """
    n = q.shape[0]
    for c in range(4):
        out[0, c] = q[0, c]
        out[n - 1, c] = q[n - 1, c]
    for i in range(1, n - 1):
        w, x, y, z = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        h1, ax, ay, az = arc(w, x, y, z, q[i + 1, 0], q[i + 1, 1], q[i + 1, 2], q[i + 1, 3], GIVEN)
        h0, bx, by, bz = arc(w, x, y, z, q[i - 1, 0], q[i - 1, 1], q[i - 1, 2], q[i - 1, 3], GIVEN)
        # exp(u) for a pure quaternion u is the rotation by the rotation vector 2u.
        ew, ex, ey, ez, _ = quat_from_rotvec(
            -0.5 * (h1 * ax + h0 * bx), -0.5 * (h1 * ay + h0 * by), -0.5 * (h1 * az + h0 * bz)
        )
        w, x, y, z = multiply(w, x, y, z, ew, ex, ey, ez)
        out[i, 0] = w
        out[i, 1] = x
        out[i, 2] = y
        out[i, 3] = z


@kernel
def squad_keys_rows(q, s, times, t, out):
    """``slerp(slerp(q_k, q_k+1, u), slerp(s_k, s_k+1, u), 2u(1 - u))`` at each ``t``."""
    k = 0
    for i in range(out.shape[0]):
        k = locate(times, t[i], k)
        u = segment_fraction(t[i], times[k], times[k + 1])
        j = k + 1
        aw, ax, ay, az = slerp(q[k, 0], q[k, 1], q[k, 2], q[k, 3], q[j, 0], q[j, 1], q[j, 2], q[j, 3], u, GIVEN)
        bw, bx, by, bz = slerp(s[k, 0], s[k, 1], s[k, 2], s[k, 3], s[j, 0], s[j, 1], s[j, 2], s[j, 3], u, GIVEN)
        w, x, y, z = slerp(aw, ax, ay, az, bw, bx, by, bz, 2.0 * u * (1.0 - u), GIVEN)
        out[i, 0] = w
        out[i, 1] = x
        out[i, 2] = y
        out[i, 3] = z


# -- rotation spline -------------------------------------------------------------------
#
# The spline follows scipy's RotationSpline and the note it cites ("Smooth attitude
# interpolation", https://github.com/scipy/scipy/files/2932755/attitude_interpolation.pdf):
# on segment k the rotation is q_k exp(r(tau)) with r a cubic rotation vector, r(0) = 0,
# r(dt_k) = log(q_k^-1 q_k+1); the angular rates w_k at the keys are chosen so that the
# angular acceleration is continuous, which is a block-tridiagonal system in the w_k with
# a term quadratic in r' solved by fixed-point iteration. Rates are body-frame:
# w = J(r) r' with J the right Jacobian of SO(3), and r' = J(r)^-1 w (the Jacobians and
# their coefficients are those of .calculus).


@scalar
def quadratic_term(rx, ry, rz, vx, vy, vz):
    """The part of the angular acceleration quadratic in the rotation-vector rate ``v = r'``:
    ``(r.r') (d1 r x r' + d2 r x (r x r')) + c2 r' x (r x r')``, with ``c2`` the ``b`` of
    :func:`.calculus.jacobian_coefficients` and ``d1, d2`` its and ``a``'s rates of change,
    :func:`.calculus.jacobian_rate_coefficients` (the derivative of ``J_r(r(t)) r'``)."""
    theta = norm3(rx, ry, rz)
    _, c2 = jacobian_coefficients(theta)
    d1, d2 = jacobian_rate_coefficients(theta)
    dp = rx * vx + ry * vy + rz * vz
    cx, cy, cz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
    ccx, ccy, ccz = ry * cz - rz * cy, rz * cx - rx * cz, rx * cy - ry * cx
    dcx, dcy, dcz = vy * cz - vz * cy, vz * cx - vx * cz, vx * cy - vy * cx
    return (
        dp * (d1 * cx + d2 * ccx) + c2 * dcx,
        dp * (d1 * cy + d2 * ccy) + c2 * dcy,
        dp * (d1 * cz + d2 * ccz) + c2 * dcz,
    )


@scalar
def matvec(m, k, vx, vy, vz, scale):
    """``scale * M_k v`` for the 3x3 matrix ``M_k = m[k]`` (an ``(n, 3, 3)`` array)."""
    return (
        scale * (m[k, 0, 0] * vx + m[k, 0, 1] * vy + m[k, 0, 2] * vz),
        scale * (m[k, 1, 0] * vx + m[k, 1, 1] * vy + m[k, 1, 2] * vz),
        scale * (m[k, 2, 0] * vx + m[k, 2, 1] * vy + m[k, 2, 2] * vz),
    )


@scalar
def inverse3(m):
    """Inverse of a 3x3 array by cofactors (the blocks inverted here are diagonally dominant)."""
    a, b, c = m[0, 0], m[0, 1], m[0, 2]
    d, e, f = m[1, 0], m[1, 1], m[1, 2]
    g, h, i = m[2, 0], m[2, 1], m[2, 2]
    A, B, C = e * i - f * h, f * g - d * i, d * h - e * g
    r = 1.0 / (a * A + b * B + c * C)
    out = m.copy()
    out[0, 0], out[0, 1], out[0, 2] = A * r, (c * h - b * i) * r, (b * f - c * e) * r
    out[1, 0], out[1, 1], out[1, 2] = B * r, (a * i - c * g) * r, (c * d - a * f) * r
    out[2, 0], out[2, 1], out[2, 2] = C * r, (b * g - a * h) * r, (a * e - b * d) * r
    return out


@kernel
def spline_rates(rv, dt, jac, jinv, rates, rdot, tol, max_iter):
    """Angular rates at the keys making the angular acceleration continuous.

    ``rv (m, 3)``: rotation vectors of the segments, ``dt (m,)``: their durations,
    ``jac, jinv (m, 3, 3)``: scratch for ``J(rv_k)`` and ``J(rv_k)^-1``. Writes ``rates
    (m + 1, 3)`` (the end rates stay ``rv / dt`` of the end segments) and ``rdot (m, 3)``
    (``r'`` at each segment's end). Row ``j`` of the system is the continuity of the
    acceleration at key ``j + 1``; it is block tridiagonal with blocks ``2 J_j / dt_j``,
    ``4 (1/dt_j + 1/dt_j+1) I`` and ``2 J^-1_j+1 / dt_j+1`` and is solved by block
    elimination (no pivoting is needed: the blocks are diagonally dominant since
    ``|J| <= 1`` and ``|J^-1| <= pi/2`` for angles up to pi). Returns the iterations used,
    or -1 if the iteration did not converge within ``max_iter`` (it diverges where the
    keys are too unevenly spaced for their angles).
    """
    m = rv.shape[0]
    # the iteration stops when no rate moves by more than tol relative to the segments'
    # largest mean rate: an absolute floor of 1 would stop it at once for key intervals
    # of 2^20 and more, whose rates are tiny
    unit = 0.0
    for k in range(m):
        unit = max(unit, abs(rv[k, 0]) / dt[k], abs(rv[k, 1]) / dt[k], abs(rv[k, 2]) / dt[k])
    for k in range(m):
        e = right_jacobian(rv[k, 0], rv[k, 1], rv[k, 2])
        f = right_jacobian_inv(rv[k, 0], rv[k, 1], rv[k, 2])
        for r in range(3):
            for c in range(3):
                jac[k, r, c] = e[3 * r + c]
                jinv[k, r, c] = f[3 * r + c]
            rates[k, r] = rv[k, r] / dt[k]
    for r in range(3):
        rates[m, r] = rv[m - 1, r] / dt[m - 1]
    p = m - 1
    b0 = rv[:p].copy()
    for j in range(p):
        for r in range(3):
            b0[j, r] = 6.0 * (rv[j, r] / dt[j] ** 2 + rv[j + 1, r] / dt[j + 1] ** 2)
    if p > 0:
        gx, gy, gz = matvec(jac, 0, rates[0, 0], rates[0, 1], rates[0, 2], 2.0 / dt[0])
        b0[0, 0] -= gx
        b0[0, 1] -= gy
        b0[0, 2] -= gz
        gx, gy, gz = matvec(jinv, m - 1, rates[m, 0], rates[m, 1], rates[m, 2], 2.0 / dt[m - 1])
        b0[p - 1, 0] -= gx
        b0[p - 1, 1] -= gy
        b0[p - 1, 2] -= gz
    cp = jac[:p].copy()
    y = b0.copy()
    used = 0
    done = True
    for it in range(max_iter if p > 0 else 0):
        used = it + 1
        for j in range(p):
            vx, vy, vz = matvec(jinv, j, rates[j + 1, 0], rates[j + 1, 1], rates[j + 1, 2], 1.0)
            qx, qy, qz = quadratic_term(rv[j, 0], rv[j, 1], rv[j, 2], vx, vy, vz)
            y[j, 0] = b0[j, 0] - qx
            y[j, 1] = b0[j, 1] - qy
            y[j, 2] = b0[j, 2] - qz
        for j in range(p):
            s = cp[j].copy()
            for r in range(3):
                for c in range(3):
                    s[r, c] = 4.0 * (1.0 / dt[j] + 1.0 / dt[j + 1]) if r == c else 0.0
            if j > 0:
                lo = 2.0 / dt[j]
                for r in range(3):
                    for c in range(3):
                        acc = 0.0
                        for k in range(3):
                            acc += jac[j, r, k] * cp[j - 1, k, c]
                        s[r, c] -= lo * acc
                    y[j, r] -= lo * (jac[j, r, 0] * y[j - 1, 0] + jac[j, r, 1] * y[j - 1, 1] + jac[j, r, 2] * y[j - 1, 2])
            si = inverse3(s)
            up = 2.0 / dt[j + 1]
            for r in range(3):
                for c in range(3):
                    acc = si[r, 0] * jinv[j + 1, 0, c] + si[r, 1] * jinv[j + 1, 1, c] + si[r, 2] * jinv[j + 1, 2, c]
                    cp[j, r, c] = up * acc
            gx = si[0, 0] * y[j, 0] + si[0, 1] * y[j, 1] + si[0, 2] * y[j, 2]
            gy = si[1, 0] * y[j, 0] + si[1, 1] * y[j, 1] + si[1, 2] * y[j, 2]
            gz = si[2, 0] * y[j, 0] + si[2, 1] * y[j, 1] + si[2, 2] * y[j, 2]
            y[j, 0] = gx
            y[j, 1] = gy
            y[j, 2] = gz
        done = True
        for j in range(p - 1, -1, -1):
            for r in range(3):
                x = y[j, r]
                if j < p - 1:
                    x -= cp[j, r, 0] * rates[j + 2, 0] + cp[j, r, 1] * rates[j + 2, 1] + cp[j, r, 2] * rates[j + 2, 2]
                done &= abs(x - rates[j + 1, r]) <= tol * (unit + abs(x))
                rates[j + 1, r] = x
        if done:
            break
    for j in range(m):
        vx, vy, vz = matvec(jinv, j, rates[j + 1, 0], rates[j + 1, 1], rates[j + 1, 2], 1.0)
        rdot[j, 0] = vx
        rdot[j, 1] = vy
        rdot[j, 2] = vz
    return used if done else -1


@kernel
def spline_keys_rows(q, coeff, times, t, order, out):
    """Rotation (``order`` 0, ``out (n, 4)``), body angular rate (1) or acceleration (2,
    ``out (n, 3)``) of the spline with cubic rotation-vector coefficients ``coeff (m, 9)``
    (``r = ((c0 tau + c1) tau + c2) tau`` on segment k, ``tau = t - times[k]``).
    Returns the index of the first ``t`` where the rotation vector is beyond the float
    range (extrapolated far outside the key times), or -1."""
    k = 0
    for i in range(out.shape[0]):
        k = locate(times, t[i], k)
        tau = t[i] - times[k]
        c = coeff[k]
        rx = ((c[0] * tau + c[3]) * tau + c[6]) * tau
        ry = ((c[1] * tau + c[4]) * tau + c[7]) * tau
        rz = ((c[2] * tau + c[5]) * tau + c[8]) * tau
        if order == 0:
            ew, ex, ey, ez, status = quat_from_rotvec(rx, ry, rz)
            if status != OK:
                return i
            w, x, y, z = multiply(q[k, 0], q[k, 1], q[k, 2], q[k, 3], ew, ex, ey, ez)
            out[i, 0] = w
            out[i, 1] = x
            out[i, 2] = y
            out[i, 3] = z
            continue
        vx = (3.0 * c[0] * tau + 2.0 * c[3]) * tau + c[6]
        vy = (3.0 * c[1] * tau + 2.0 * c[4]) * tau + c[7]
        vz = (3.0 * c[2] * tau + 2.0 * c[5]) * tau + c[8]
        j = right_jacobian(rx, ry, rz)
        if order == 1:
            ax, ay, az = vx, vy, vz
            qx, qy, qz = 0.0, 0.0, 0.0
        else:
            ax, ay, az = 6.0 * c[0] * tau + 2.0 * c[3], 6.0 * c[1] * tau + 2.0 * c[4], 6.0 * c[2] * tau + 2.0 * c[5]
            qx, qy, qz = quadratic_term(rx, ry, rz, vx, vy, vz)
        out[i, 0] = j[0] * ax + j[1] * ay + j[2] * az + qx
        out[i, 1] = j[3] * ax + j[4] * ay + j[5] * az + qy
        out[i, 2] = j[6] * ax + j[7] * ay + j[8] * az + qz
    return -1
