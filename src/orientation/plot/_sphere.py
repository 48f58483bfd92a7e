"""Motions on the sphere of directions and in the ball of rotation vectors."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from matplotlib.legend import Legend
from numpy.typing import ArrayLike, NDArray

from ..euler import EulerSequence, interpolate_euler
from ..interpolation import slerp
from ..rotation import Rotation
from ._common import (
    AXIS_COLORS, AXIS_NAMES, BODY_AXES, CONVENTION,
    axes_pair, body_axis, cube, legend_below, polyline, rotation_series, single_rotation, sphere, time_samples,
)  # fmt: skip

_PATH = "tab:purple"
_EULER_COLORS = ("tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray")


class TrajectoryPlot(NamedTuple):
    """What :func:`trajectory` drew (None for a panel that was skipped)."""

    sphere_ax: Any
    ball_ax: Any
    #: the path of each body axis on the unit sphere, Line3D
    traces: tuple[Any, ...]
    #: the rotation vectors, Line3D; NaN rows break it where it leaves the ball
    rotvec_path: Any
    #: the points where the path leaves the ball and comes back, Line3D markers, as
    #: consecutive (leaving, entering) pairs of antipodal points
    antipodes: Any
    legends: tuple[Legend | None, Legend | None]


def rotvec_pieces(r: Rotation) -> tuple[list[NDArray[np.float64]], NDArray[np.float64]]:
    """The rotation vectors of a motion as pieces inside the ball of radius pi, and the
    points ``(n, 2, 3)`` where it crosses the boundary (leaving, then entering opposite).

    Rotation vectors come from the quaternions with ``w >= 0``; consecutive samples whose
    quaternions have a negative dot product are joined by a short arc through ``w = 0``,
    where the rotation vector jumps from ``pi n`` to ``-pi n``, the same half turn.
    """
    v = np.asarray(r.as_rotvec(), dtype=np.float64)
    q = np.asarray(r.as_quat(), dtype=np.float64)
    # the sign as_rotvec used: w >= 0, and along v where w == 0
    flip = (q[:, 0] < 0) | ((q[:, 0] == 0) & (np.einsum("ij,ij->i", q[:, 1:], v) < 0))
    q = np.where(flip[:, None], -q, q)
    ks = np.flatnonzero(np.einsum("ij,ij->i", q[:-1], q[1:]) < 0)
    # on the short arc from q[k] to -q[k+1], the point with w = 0 is w[k+1] q[k] - w[k] q[k+1]
    n = q[ks + 1, :1] * q[ks, 1:] - q[ks, :1] * q[ks + 1, 1:]
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    both_half_turns = norm[:, 0] == 0  # then the arc stays on the boundary: leave where it is
    n[both_half_turns], norm[both_half_turns] = q[ks[both_half_turns], 1:], 1.0
    leave = math.pi * n / norm
    bounds = [0, *(ks + 1), len(v)]
    pieces = [
        np.concatenate([-leave[i - 1 : i] if i else v[:0], v[bounds[i] : bounds[i + 1]], leave[i : i + 1]])
        for i in range(len(bounds) - 1)
    ]
    return pieces, np.stack([leave, -leave], axis=1)


def _line(ax: Any, points: NDArray[np.float64], **kwargs: Any) -> Any:
    (line,) = ax.plot(points[:, 0], points[:, 1], points[:, 2], **kwargs)
    return line


def _ends(ax: Any, starts: NDArray[np.float64], ends: NDArray[np.float64], t: NDArray[np.float64]) -> None:
    style = {"linestyle": "none", "markeredgecolor": "black", "markerfacecolor": "white", "zorder": 5}
    _line(ax, starts, marker="o", label=f"start, t = {t[0]:g}", **style)
    _line(ax, ends, marker="s", label=f"end, t = {t[-1]:g}", **style)


def trajectory(
    r: Rotation,
    times: ArrayLike | None = None,
    *,
    ax: Any = None,
    body_axes: str = "xyz",
    legend: bool = True,
) -> TrajectoryPlot:
    """Draw a motion twice: where each body axis points over time, as traces on the unit
    sphere; and its rotation vectors, as a path inside the ball of radius pi.

    Each point of the ball is one rotation, but the two ends of a diameter on its boundary
    (``pi n`` and ``-pi n``, a half turn either way about ``n``) are the same rotation: a
    motion through a half turn leaves the ball and comes back at the opposite point. The
    path is broken there (no chord is drawn through the ball), and each such pair of points
    is marked and numbered alike.

    Parameters
    ----------
    r : Rotation, shape (T,)
        The orientations over time, T >= 2; consecutive samples are joined by straight lines.
    times : array_like, shape (T,), optional
        Strictly increasing sample times (0, 1, ... by default), named at the start and end.
    ax : pair of matplotlib 3D axes, optional
        ``(sphere_ax, ball_ax)``; either may be None to skip that panel. A new figure with
        both when omitted.
    body_axes : str
        Which body axes to trace, a subset of "xyz" (x red, y green, z blue).

    Returns
    -------
    TrajectoryPlot
    """
    r = rotation_series(r)
    t = time_samples(times, r.shape[0])
    if not body_axes or any(c not in AXIS_NAMES for c in body_axes) or len(set(body_axes)) != len(body_axes):
        raise ValueError(f"expected body_axes as distinct letters from 'xyz', got {body_axes!r}")
    sphere_ax, ball_ax = axes_pair(ax, ("3d", "3d"), ("sphere_ax", "ball_ax"), (11.0, 5.2))
    traces: tuple[Any, ...] = ()
    path = antipodes = None
    legends: list[Legend | None] = [None, None]
    if sphere_ax is not None:
        columns = np.asarray(r.as_matrix(), dtype=np.float64)
        sphere(sphere_ax)
        traces = tuple(
            _line(sphere_ax, columns[:, :, j], color=AXIS_COLORS[j], linewidth=1.5, label=f"{name}: R[:, {j}]")
            for j, name in ((AXIS_NAMES.index(c), c) for c in body_axes)
        )  # fmt: skip
        picked = [AXIS_NAMES.index(c) for c in body_axes]
        _ends(sphere_ax, columns[0][:, picked].T, columns[-1][:, picked].T, t)
        cube(sphere_ax, (0, 0, 0), 1.0)
        sphere_ax.set_title("where each body axis points")
        if legend:
            legends[0] = legend_below(sphere_ax, title=f"{BODY_AXES}\n{CONVENTION}", ncols=2)
    if ball_ax is not None:
        pieces, crossings = rotvec_pieces(r)
        sphere(ball_ax, math.pi)
        path = _line(ball_ax, polyline(pieces), color=_PATH, linewidth=1.5, label="rotation vector \u03b8 n")
        antipodes = _line(ball_ax, crossings.reshape(-1, 3), linestyle="none", marker="o",
                          markersize=7, markerfacecolor="none", markeredgecolor=_PATH, markeredgewidth=1.5,
                          label="|\u03b8| = \u03c0: each numbered pair is one rotation")  # fmt: skip
        for i, pair in enumerate(crossings):
            for p in pair:
                ball_ax.text(*(1.08 * p), str(i + 1), color=_PATH, fontsize="small", ha="center", va="center")
        v = np.asarray(r.as_rotvec(), dtype=np.float64)
        _ends(ball_ax, v[:1], v[-1:], t)
        cube(ball_ax, (0, 0, 0), math.pi)
        ball_ax.set_title("rotation vectors in the ball of radius \u03c0")
        if legend:
            legends[1] = legend_below(ball_ax, title=f"{CONVENTION}\n\u03b8 n: angle \u03b8 about axis n")
    return TrajectoryPlot(sphere_ax, ball_ax, traces, path, antipodes, (legends[0], legends[1]))


class InterpolationPlot(NamedTuple):
    """What :func:`compare_interpolations` drew, keyed by method: each Euler sequence as
    given, "slerp short" and "slerp long" (None for a panel that was skipped)."""

    sphere_ax: Any
    speed_ax: Any
    #: where the body axis points along each path, Line3D on the unit sphere
    paths: dict[str, Any]
    #: angular speed along each path against t, Line2D at the midpoints of the steps
    speeds: dict[str, Any]
    legends: tuple[Legend | None, Legend | None]


def _interpolations(
    a: Rotation, b: Rotation, seqs: Sequence[str | EulerSequence], t: NDArray[np.float64]
) -> dict[str, tuple[Rotation, str]]:
    out = {}
    for seq in seqs:
        s = EulerSequence.parse(seq)
        if len(s.axes) != 3:
            raise ValueError(f"expected three-axis Euler sequences, got {seq!r}")
        angles = interpolate_euler(a.as_euler(s, gimbal="ignore"), b.as_euler(s, gimbal="ignore"), t)
        out[str(seq) if isinstance(seq, str) else s.scipy] = (Rotation.from_euler(s, angles), f"Euler {s.axes} ({s.kind})")
    out["slerp short"] = (slerp(a, b, t), "slerp, the short way")
    out["slerp long"] = (slerp(a, b, t, path="long"), "slerp, the long way")
    return out


def compare_interpolations(
    a: Rotation,
    b: Rotation,
    *,
    seqs: Sequence[str | EulerSequence] = ("ZYX", "XYZ", "ZXZ"),
    axis: str | ArrayLike = "x",
    steps: int = 201,
    degrees: bool = False,
    ax: Any = None,
    legend: bool = True,
) -> InterpolationPlot:
    """Interpolate from ``a`` to ``b`` by Euler angles in several sequences and by slerp
    (short and long way), and draw where a body axis points along each path and how fast
    each path turns.

    Linear interpolation of Euler angles (:func:`orientation.interpolate_euler`) follows a
    different path for each sequence, at a varying speed; slerp follows the one geodesic,
    at the constant speed of the angle between the ends (short) or of 2 pi minus it (long).

    Parameters
    ----------
    a, b : Rotation, shape ()
        The ends.
    seqs : sequence of str or EulerSequence
        Three-axis Euler sequences to interpolate in ("ZYX" intrinsic, "xyz" extrinsic, ...).
    axis : "x", "y", "z" or array_like, shape (3,)
        The body axis (or any body vector, such as a nose) whose direction is drawn.
    steps : int
        Samples along each path, t = 0 ... 1.
    degrees : bool
        Angular speed in degrees (else radians) per unit t.
    ax : (3D axes, 2D axes), optional
        ``(sphere_ax, speed_ax)``; either may be None to skip that panel. A new figure with
        both when omitted.

    Returns
    -------
    InterpolationPlot
    """
    a, b = single_rotation(a, "a"), single_rotation(b, "b")
    if not isinstance(steps, (int, np.integer)) or steps < 3:
        raise ValueError(f"expected steps as an integer >= 3, got {steps!r}")
    if isinstance(seqs, (str, EulerSequence)) or len(seqs) == 0:
        raise ValueError(f"expected a non-empty sequence of Euler sequences such as ('ZYX', 'ZXZ'), got {seqs!r}")
    u, axis_label = body_axis(axis)
    t = np.linspace(0.0, 1.0, steps)
    methods = _interpolations(a, b, seqs, t)
    fresh = ax is None
    sphere_ax, speed_ax = axes_pair(ax, ("3d", "2d"), ("sphere_ax", "speed_ax"), (11.0, 5.0))
    styles = {key: {"color": _EULER_COLORS[i % len(_EULER_COLORS)]} for i, key in enumerate(methods)}
    styles["slerp short"] = {"color": "black"}
    styles["slerp long"] = {"color": "black", "linestyle": "--"}
    paths, speeds = {}, {}
    legends: list[Legend | None] = [None, None]
    if sphere_ax is not None:
        sphere(sphere_ax)
        for key, (path, label) in methods.items():
            paths[key] = _line(sphere_ax, np.asarray(path.apply(u), dtype=np.float64), linewidth=1.5,
                               label=label, **styles[key])  # fmt: skip
        for name, end in (("a", a), ("b", b)):
            p = np.asarray(end.apply(u), dtype=np.float64)
            sphere_ax.plot(*p[:, None], marker="o", color="black", linestyle="none")
            sphere_ax.text(*(1.12 * p), name, fontsize="medium", ha="center", va="center")
        cube(sphere_ax, (0, 0, 0), 1.0)
        if fresh:  # look at the paths, toward the midpoint of the short way but not from a pole
            x, y, z = np.asarray(slerp(a, b, 0.5).apply(u), dtype=np.float64)
            sphere_ax.view_init(max(-50.0, min(50.0, math.degrees(math.asin(z)))), math.degrees(math.atan2(y, x)))
        sphere_ax.set_title(f"where the {axis_label} points")
        if legend:
            legends[0] = legend_below(sphere_ax, title=CONVENTION, ncols=2)
    if speed_ax is not None:
        middle = (t[1:] + t[:-1]) / 2
        scale = 180.0 / math.pi if degrees else 1.0
        for key, (path, label) in methods.items():
            speed = np.asarray(path[1:].angle_to(path[:-1]), dtype=np.float64) / np.diff(t) * scale
            (speeds[key],) = speed_ax.plot(middle, speed, linewidth=1.5, label=label, **styles[key])
        speed_ax.set_xlim(0.0, 1.0)
        speed_ax.set_ylim(bottom=0.0)
        speed_ax.set_xlabel("t")
        speed_ax.set_ylabel(f"angular speed ({'degrees' if degrees else 'radians'} per unit t)")
        speed_ax.set_title("how fast each path turns")
        speed_ax.grid(True, alpha=0.3)
        if legend:
            legends[1] = speed_ax.legend(title="geodesic angle between samples / \u0394t", fontsize="small")
    return InterpolationPlot(sphere_ax, speed_ax, paths, speeds, (legends[0], legends[1]))
