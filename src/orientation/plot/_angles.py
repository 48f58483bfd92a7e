"""Euler angles over time: the wrap at a half turn drawn as it is, gimbal lock shaded."""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from matplotlib.collections import QuadMesh
from matplotlib.colors import LinearSegmentedColormap, Normalize
from matplotlib.legend import Legend
from matplotlib.patches import Patch
from matplotlib.ticker import FuncFormatter, MultipleLocator
from numpy.typing import ArrayLike, NDArray

from ..euler import EulerSequence, unwrap_euler
from ..rotation import Rotation
from ._common import AXIS_COLORS, CONVENTION, one_axes, rotation_series, time_samples

_LOCK = (1.0, 0.55, 0.0)  # orange
_LOCK_MAP = LinearSegmentedColormap.from_list("gimbal_lock", [(*_LOCK, 0.0), (*_LOCK, 0.45)])
_PRIME = "\u2032"  # the moving frame's axes: Y', X''
_EPS = float(np.finfo(np.float64).eps)


class EulerPlot(NamedTuple):
    """What :func:`euler` drew."""

    ax: Any
    #: the three angles, Line2D; a NaN in y breaks a line (wraps and jumps, see :func:`euler`)
    lines: tuple[Any, Any, Any]
    #: the gimbal-lock shading, a QuadMesh whose array is 1 - distance / lock_threshold (>= 0)
    shading: Any
    legend: Legend | None


def angle_pieces(
    t: NDArray[np.float64], a: NDArray[np.float64], u: NDArray[np.float64], half: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One angle's samples ``a`` (in (-half, half]) as a line with breaks, ``(x, y)``.

    ``u`` is the same angle made continuous (:func:`orientation.unwrap_euler`). Where
    ``a - u`` changes by a whole turn between two samples, the angle went once through
    the half turn: the line goes on to +-half at the time it got there (linearly between
    the samples), breaks, and comes back from the other side. Where ``a`` jumps by more
    than ``u`` moves (the other branch of the angles, or the arbitrary split at gimbal
    lock), the line only breaks. Anything else, such as the middle angle turning back at
    its limit, is a line.
    """
    da, du = np.diff(a), np.diff(u)
    offset = da - du
    tol = 256 * _EPS * (np.abs(u[1:]) + np.abs(u[:-1]) + half)
    wraps = np.abs(np.abs(offset) - 2 * half) <= tol
    jumps = ~wraps & (np.abs(offset) > tol) & (np.abs(da) > np.abs(du) + tol)
    xs, ys, start = [], [], 0
    for k in np.flatnonzero(wraps | jumps):
        xs.append(t[start : k + 1])
        ys.append(a[start : k + 1])
        if wraps[k]:
            edge = math.copysign(half, du[k])
            crossing = t[k] + (edge - a[k]) / du[k] * (t[k + 1] - t[k])
            xs.append(np.array([crossing, crossing, crossing]))
            ys.append(np.array([edge, np.nan, -edge]))
        else:
            xs.append(np.array([(t[k] + t[k + 1]) / 2]))
            ys.append(np.array([np.nan]))
        start = k + 1
    xs.append(t[start:])
    ys.append(a[start:])
    return np.concatenate(xs), np.concatenate(ys)


def _names(s: EulerSequence) -> tuple[list[str], str]:
    if s.intrinsic:
        labels = [f"\u03c6{i + 1} about {axis}{_PRIME * i}" for i, axis in enumerate(s.axes)]
        product = " ".join(f"R{axis.lower()}(\u03c6{i + 1})" for i, axis in enumerate(s.axes))
    else:
        labels = [f"\u03c6{i + 1} about fixed {axis.lower()}" for i, axis in enumerate(s.axes)]
        product = " ".join(f"R{axis.lower()}(\u03c6{i + 1})" for i, axis in reversed(list(enumerate(s.axes))))
    return labels, f"{s.axes} {s.kind}: R = {product}"


def _pi_ticks(value: float, _: Any) -> str:
    halves = round(2 * value / math.pi)
    if halves == 0:
        return "0"
    sign = "\u2212" if halves < 0 else ""
    n = abs(halves)
    return sign + ("\u03c0/2" if n == 1 else "\u03c0" if n == 2 else f"{n}\u03c0/2" if n % 2 else f"{n // 2}\u03c0")


def _shade(ax: Any, t: NDArray[np.float64], strength: NDArray[np.float64]) -> QuadMesh:
    edges = np.concatenate([t[:1], (t[1:] + t[:-1]) / 2, t[-1:]])
    coords = np.stack(np.meshgrid(edges, [0.0, 1.0]), axis=-1)  # y in axes fractions: full height
    mesh = QuadMesh(coords, cmap=_LOCK_MAP, norm=Normalize(0.0, 1.0), transform=ax.get_xaxis_transform(), zorder=0)
    mesh.set_array(strength)
    ax.add_collection(mesh, autolim=False)
    return mesh


def euler(
    r: Rotation,
    seq: str | EulerSequence,
    times: ArrayLike | None = None,
    *,
    degrees: bool = False,
    unwrap: bool = False,
    lock_threshold: float | None = None,
    ax: Any = None,
    legend: bool = True,
) -> EulerPlot:
    """Draw a motion's Euler angles over time, with the distance to gimbal lock shaded.

    Without ``unwrap`` the angles are :meth:`Rotation.as_euler`'s, in (-pi, pi]; a line
    that reaches the half turn goes on to the edge and comes back from the other edge,
    with no vertical line across the plot; where the angles jump (passing the gimbal
    lock, the first and third angles jump by a half turn) the lines break. With
    ``unwrap`` they are made continuous by :func:`orientation.unwrap_euler` and may leave
    the interval.

    The background is shaded where the distance to gimbal lock
    (:meth:`Rotation.gimbal_lock`: the middle angle's distance to its singular values)
    is below ``lock_threshold``, darker the closer.

    Parameters
    ----------
    r : Rotation, shape (T,)
        The orientations over time, T >= 2.
    seq : str or EulerSequence
        A three-axis sequence: "ZYX" (upper case: intrinsic), "xyz" (lower case:
        extrinsic), "ZXZ", ...
    times : array_like, shape (T,), optional
        Strictly increasing sample times; 0, 1, ... by default.
    degrees : bool
        Angles (and ``lock_threshold``) in degrees, else radians.
    lock_threshold : float, optional
        Shade where the distance to gimbal lock is below this; 15 degrees by default.
    ax : matplotlib 2D axes, optional
        Drawn on if given, else a new figure.

    Returns
    -------
    EulerPlot
    """
    r = rotation_series(r)
    s = EulerSequence.parse(seq)
    if len(s.axes) != 3:
        raise ValueError(f"expected a three-axis Euler sequence such as 'ZYX', got {seq!r}")
    t = time_samples(times, r.shape[0])
    half = 180.0 if degrees else math.pi
    threshold = half / 12 if lock_threshold is None else float(lock_threshold)
    if not (np.isfinite(threshold) and threshold > 0):
        raise ValueError(f"expected a positive finite lock_threshold, got {lock_threshold!r}")
    ax = one_axes(ax, "2d", "euler", (8.0, 4.2))
    angles = np.asarray(r.as_euler(s, degrees=degrees, gimbal="ignore"), dtype=np.float64)
    unwrapped = unwrap_euler(angles, s, degrees=degrees)
    labels, product = _names(s)
    lines = []
    for i in range(3):
        if unwrap:
            x, y = t, unwrapped[:, i]
        else:
            x, y = angle_pieces(t, angles[:, i], unwrapped[:, i], half)
        (line,) = ax.plot(x, y, color=AXIS_COLORS[i], linewidth=1.6, label=labels[i], zorder=2)
        lines.append(line)
    distance = np.asarray(r.gimbal_lock(s, degrees=degrees)[1], dtype=np.float64)
    shading = _shade(ax, t, np.clip(1.0 - distance / threshold, 0.0, 1.0))
    ax.set_xlim(t[0], t[-1])
    if not unwrap:
        ax.set_ylim(-1.05 * half, 1.05 * half)
    low, high = ax.get_ylim()
    ax.yaxis.set_major_locator(MultipleLocator(half / 2 if high - low <= 4.5 * half else half))
    if not degrees:
        ax.yaxis.set_major_formatter(FuncFormatter(_pi_ticks))
    ax.set_xlabel("t")
    ax.set_ylabel(f"angle ({'degrees' if degrees else 'radians'})")
    ax.grid(True, alpha=0.3)
    made = None
    if legend:
        singular = "0 or \u03c0" if s.proper else "\u00b1\u03c0/2"
        if degrees:
            singular = "0\u00b0 or 180\u00b0" if s.proper else "\u00b190\u00b0"
        unit = "\u00b0" if degrees else " rad"
        lock = Patch(facecolor=(*_LOCK, 0.45), label=f"gimbal lock near: \u03c62 within {threshold:g}{unit} of {singular}")
        handles = [*lines, lock]
        made = ax.legend(handles=handles, title=f"{product}\n{CONVENTION}", fontsize="small",
                         loc="upper left", bbox_to_anchor=(1.01, 1.0))  # fmt: skip
    return EulerPlot(ax, (lines[0], lines[1], lines[2]), shading, made)
