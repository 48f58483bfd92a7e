"""Distances between rotations on arrays of any array-API library: the formula of
:func:`orientation._kernels.quaternion.geodesic`, branch-free.

Same names, arguments and results as :mod:`orientation.functional.geometry`.
"""

from __future__ import annotations

import math
from typing import Any

from .._backend import namespace, parts, safe_norm
from .._validate import choice

__all__ = ["distance"]


def distance(p: Any, q: Any, metric: str = "geodesic") -> Any:
    """Distance ``(...)`` between the rotations of unit quaternions ``p`` and ``q``,
    broadcasting (see :func:`orientation.functional.distance` for the metrics).

    The geodesic angle is ``2 atan2(|p ^ q|, |p . q|)``, the angle between the lines of
    ``p`` and ``q`` in R^4 doubled, from the six components ``p_i q_j - p_j q_i`` of the
    wedge product. (The kernels split each product exactly by fma, which the array API
    has no name for: here the products are rounded, so tiny angles are accurate to an
    eps absolute rather than relative.) Gradient: where the rotations coincide (the
    bottom of the cone) the value returned is 0, the least-norm subgradient, never NaN.
    """
    choice(metric, "metric", ("geodesic", "chordal_quaternion", "chordal_matrix"))
    xp = namespace(p, q)
    pw, px, py, pz = parts(p, 4)
    qw, qx, qy, qz = parts(q, 4)
    wedge = [pw * qx - px * qw, pw * qy - py * qw, pw * qz - pz * qw,
             px * qy - py * qx, px * qz - pz * qx, py * qz - pz * qy]  # fmt: skip
    sine = safe_norm(xp, sum(b * b for b in wedge))
    t = 2.0 * xp.atan2(sine, xp.abs(pw * qw + px * qx + py * qy + pz * qz))
    if metric == "geodesic":
        return t
    if metric == "chordal_quaternion":
        return 2.0 * xp.sin(0.25 * t)
    return 2.0 * math.sqrt(2.0) * xp.sin(0.5 * t)
