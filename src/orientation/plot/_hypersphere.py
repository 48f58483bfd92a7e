"""Unit quaternions, points of the hypersphere S3, projected stereographically to 3D."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from matplotlib.legend import Legend
from numpy.typing import ArrayLike, NDArray

from ..rotation import Rotation
from ._common import cube, legend_below, one_axes, sphere

_GUIDES = "orientation.plot.hypersphere guides"  # marks the unit sphere and origin, drawn once


class HyperspherePlot(NamedTuple):
    """What :func:`hypersphere` drew."""

    ax: Any
    #: the projections of q, Line3D markers, NaN where beyond the view's radius
    q_points: Any
    #: the projections of -q, likewise
    minus_points: Any
    #: dotted lines from each q to its -q through the origin (None without ``pairs``)
    pairs: Any
    legend: Legend | None


def stereographic(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """The stereographic projection from ``w = -1`` of unit quaternions ``(..., 4)``
    ``(w, x, y, z)``: ``(x, y, z) / (1 + w)`` (infinite at ``w = -1``).

    It maps the identity to the origin, the half turns (``w = 0``) to the unit sphere,
    ``w > 0`` inside it and ``w < 0`` outside; ``-q`` goes to ``-p / |p|^2``, the
    inversion of ``q``'s point through the unit sphere and the origin. For ``w >= 0``
    the point is the modified Rodrigues parameters of the rotation.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return q[..., 1:] / (1.0 + q[..., :1])


def _clip(p: NDArray[np.float64], radius: float) -> NDArray[np.float64]:
    norm = np.linalg.norm(p, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore"):
        return np.where(norm > radius, np.nan, p)


def hypersphere(
    q: Rotation | ArrayLike,
    *,
    scalar_first: bool = True,
    radius: float = 3.0,
    pairs: bool = True,
    color: Any = "tab:purple",
    label: str | None = None,
    ax: Any = None,
    legend: bool = True,
) -> HyperspherePlot:
    """Draw unit quaternions stereographically projected to 3D, each ``q`` with ``-q``.

    A rotation is two antipodal points ``q`` and ``-q`` of the unit hypersphere S3. Seen
    from ``w = -1`` (:func:`stereographic`), the identity is the origin, the half turns the
    unit sphere, and ``q``'s two points lie on a line through the origin on either side of
    the unit sphere, one inside and one outside (its inversion); the line between them is
    the projection of the great circle through ``q``, the identity and ``-q``.

    Parameters
    ----------
    q : Rotation or array_like, shape (..., 4)
        Rotations (their quaternions as stored, signs included) or quaternions, normalised.
    scalar_first : bool
        Layout of array input: ``(w, x, y, z)``, or ``(x, y, z, w)`` when False.
    radius : float
        Points farther than this from the origin are left out (near ``w = -1`` they go to
        infinity); the legend counts them.
    pairs : bool
        Join each ``q`` to its ``-q``.
    color, label
        The points' colour, and a name for them in the legend; several sets can be drawn
        on one axes (the unit sphere and the origin are drawn once).
    ax : matplotlib 3D axes, optional
        Drawn on if given, else a new figure.

    Returns
    -------
    HyperspherePlot
    """
    r = q if isinstance(q, Rotation) else Rotation.from_quat(q, scalar_first=scalar_first)
    quat = np.asarray(r.as_quat(), dtype=np.float64).reshape(-1, 4)
    if not (np.isfinite(radius) and radius > 1):
        raise ValueError(f"expected a finite view radius above 1 (the half turns' sphere), got {radius!r}")
    ax = one_axes(ax, "3d", "hypersphere", (7.0, 7.0))
    plus, minus = stereographic(quat), stereographic(-quat)
    shown_plus, shown_minus = _clip(plus, radius), _clip(minus, radius)
    hidden = int(np.isnan(shown_plus[:, 0]).sum() + np.isnan(shown_minus[:, 0]).sum())
    if not any(child.get_gid() == _GUIDES for child in ax.get_children()):
        sphere(ax, label="|p| = 1: w = 0, the half turns", gid=_GUIDES)
        ax.plot([0], [0], [0], marker="+", markersize=12, color="black", linestyle="none",
                label="origin: the identity (\u22121 at infinity)", gid=_GUIDES)  # fmt: skip
    named = f": {label}" if label else ""
    joins = None
    if pairs:
        ends = np.stack([plus, minus], axis=1)
        norm = np.linalg.norm(ends, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            ends = np.where(norm > radius, ends * (radius / norm), ends)
        segments = np.concatenate([ends, np.full((len(ends), 1, 3), np.nan)], axis=1).reshape(-1, 3)
        (joins,) = ax.plot(*segments.T, color=color, linestyle=":", linewidth=0.8, alpha=0.7,
                           label="q to \u2212q through the identity" + named)  # fmt: skip
    (q_points,) = ax.plot(*shown_plus.T, linestyle="none", marker="o", markersize=5, color=color, label="q" + named)
    beyond = f" ({hidden} beyond |p| = {radius:g})" if hidden else ""
    (minus_points,) = ax.plot(*shown_minus.T, linestyle="none", marker="o", markersize=5, markerfacecolor="none",
                              markeredgecolor=color, label="\u2212q, the same rotation" + named + beyond)  # fmt: skip
    cube(ax, (0, 0, 0), radius)
    ax.set_xlabel("x / (1 + w)")
    ax.set_ylabel("y / (1 + w)")
    ax.set_zlabel("z / (1 + w)")
    ax.set_title("unit quaternions seen from w = \u22121")
    made = None
    if legend:
        title = "stereographic projection of q = (w, x, y, z):\np = (x, y, z) / (1 + w)"
        made = legend_below(ax, title=title)
    return HyperspherePlot(ax, q_points, minus_points, joins, made)
