"""What every plot shares: the matplotlib import, axes checks, input checks, spheres."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

try:
    from matplotlib.axes import Axes
    from matplotlib.ticker import MaxNLocator
except ImportError as error:  # pragma: no cover - exercised in a subprocess without matplotlib
    raise ImportError(
        "orientation.plot needs matplotlib, which is not installed: pip install orientation[plot]"
    ) from error

from ..rotation import Rotation

# x red, y green, z blue: the colours every 3D tool gives a frame's axes
AXIS_COLORS = ("#d62728", "#2ca02c", "#1f77b4")
AXIS_NAMES = ("x", "y", "z")
CONVENTION = "active rotation of column vectors: v\u2032 = R v"
BODY_AXES = "body axes = columns of R"

_GUIDE = "0.75"  # the grey of spheres and reference lines


def new_axes(kinds: tuple[str, ...], size: tuple[float, float]) -> tuple[Any, ...]:
    """A new figure with one axes per entry of ``kinds`` ("3d" or "2d"), side by side."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=size, layout="constrained")
    return tuple(
        fig.add_subplot(1, len(kinds), i + 1, projection="3d" if kind == "3d" else None)
        for i, kind in enumerate(kinds)
    )


def check_axes(ax: Any, kind: str, what: str) -> None:
    """Raise a TypeError unless ``ax`` is a matplotlib axes of ``kind`` ("3d" or "2d")."""
    if not isinstance(ax, Axes):
        raise TypeError(f"expected a matplotlib Axes for {what}, got {type(ax).__name__}")
    is_3d = ax.name == "3d"
    if kind == "3d" and not is_3d:
        raise TypeError(
            f"expected a 3D axes (projection='3d') for {what}, got a 2D {ax.name!r} axes: "
            "create it with fig.add_subplot(projection='3d')"
        )
    if kind == "2d" and is_3d:
        raise TypeError(f"expected a 2D axes for {what}, got a 3D axes")


def one_axes(ax: Any, kind: str, what: str, size: tuple[float, float]) -> Any:
    """``ax`` checked to be of ``kind`` ("3d" or "2d"), or a new figure's when None."""
    if ax is None:
        return new_axes((kind,), size)[0]
    check_axes(ax, kind, what)
    return ax


def axes_pair(ax: Any, kinds: tuple[str, str], what: tuple[str, str], size: tuple[float, float]) -> tuple[Any, Any]:
    """``ax`` as a pair of axes of ``kinds``; None makes a new figure, and one None in the
    pair skips that panel."""
    if ax is None:
        return new_axes(kinds, size)  # type: ignore[return-value]
    if not isinstance(ax, (tuple, list)) or len(ax) != 2:
        raise TypeError(
            f"expected ax as a pair ({what[0]}, {what[1]}) of axes, either of which may be None, "
            f"got {type(ax).__name__}"
        )
    if ax[0] is None and ax[1] is None:
        raise ValueError("expected at least one axes in ax, got (None, None)")
    for a, kind, name in zip(ax, kinds, what):
        if a is not None:
            check_axes(a, kind, name)
    return ax[0], ax[1]


def rotation_series(r: Any, what: str = "r") -> Rotation:
    """``r`` as a 1-D batch of rotations over time, shape (T,) with T >= 2."""
    if not isinstance(r, Rotation):
        raise TypeError(f"expected {what} as an orientation.Rotation, got {type(r).__name__}")
    if r.ndim != 1 or r.shape[0] < 2:
        raise ValueError(f"expected {what} as a batch of rotations over time, shape (T,) with T >= 2, got {r.shape}")
    return r


def single_rotation(r: Any, what: str) -> Rotation:
    if not isinstance(r, Rotation):
        raise TypeError(f"expected {what} as an orientation.Rotation, got {type(r).__name__}")
    if r.shape != ():
        raise ValueError(f"expected {what} as a single rotation, shape (), got {r.shape}")
    return r


def time_samples(times: ArrayLike | None, count: int) -> NDArray[np.float64]:
    """Strictly increasing finite sample times, shape (count,); 0, 1, ... when None."""
    if times is None:
        return np.arange(count, dtype=np.float64)
    t = np.asarray(times, dtype=np.float64)
    if t.shape != (count,):
        raise ValueError(f"expected times of shape ({count},), one per rotation, got {t.shape}")
    if not np.isfinite(t).all():
        raise ValueError("expected finite times, got NaN or infinity")
    if not (np.diff(t) > 0).all():
        raise ValueError(f"expected strictly increasing times, got a step of {np.diff(t).min()!r}")
    return t


def body_axis(axis: Any) -> tuple[NDArray[np.float64], str]:
    """A body axis given as "x", "y", "z" or a vector, as a unit vector and a label."""
    if isinstance(axis, str):
        if axis not in AXIS_NAMES:
            raise ValueError(f"expected the body axis as 'x', 'y', 'z' or a 3-vector, got {axis!r}")
        return np.eye(3)[AXIS_NAMES.index(axis)], f"body {axis} axis"
    v = np.asarray(axis, dtype=np.float64)
    norm = float(np.linalg.norm(v)) if v.shape == (3,) else 0.0
    if v.shape != (3,) or not np.isfinite(norm) or norm == 0.0:
        raise ValueError(f"expected the body axis as 'x', 'y', 'z' or a finite non-zero 3-vector, got {axis!r}")
    return v / norm, "body vector (" + ", ".join(f"{c:.3g}" for c in v / norm) + ")"


def sphere(ax: Any, radius: float = 1.0, **kwargs: Any) -> Any:
    """A faint wireframe sphere about the origin: meridians and parallels every 30 degrees."""
    u, v = np.meshgrid(np.linspace(0.0, 2.0 * np.pi, 13), np.linspace(0.0, np.pi, 7))
    x, y, z = (radius * c for c in (np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)))
    style = {"color": _GUIDE, "linewidth": 0.5, "alpha": 0.6, **kwargs}
    return ax.plot_wireframe(x, y, z, rcount=7, ccount=13, **style)


def cube(ax: Any, center: ArrayLike, half: float) -> None:
    """Equal scales on the three axes: a cube of side ``2 half`` about ``center``."""
    c = np.asarray(center, dtype=np.float64)
    ax.set_xlim(c[0] - half, c[0] + half)
    ax.set_ylim(c[1] - half, c[1] + half)
    ax.set_zlim(c[2] - half, c[2] + half)
    ax.set_box_aspect((1, 1, 1))
    for axis, name in zip((ax.xaxis, ax.yaxis, ax.zaxis), AXIS_NAMES):
        axis.set_major_locator(MaxNLocator(4))
        axis.set_label_text(name)


def legend_below(ax: Any, **kwargs: Any) -> Any:
    """The legend under a 3D axes, where it hides nothing of the view."""
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), fontsize="small", **kwargs)


def polyline(pieces: list[NDArray[np.float64]]) -> NDArray[np.float64]:
    """Pieces of a line, shape (n_i, d) each, as one array with a row of NaN between them,
    which matplotlib draws as a break."""
    if not pieces:
        return np.empty((0, 0))
    gap = np.full((1, pieces[0].shape[1]), np.nan)
    out = [pieces[0]]
    for piece in pieces[1:]:
        out += [gap, piece]
    return np.concatenate(out)
