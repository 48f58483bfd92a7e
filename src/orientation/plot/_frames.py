"""Frames: the body axes of rotations (or rigid transforms) as arrows in a 3D axes."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch
from mpl_toolkits.mplot3d import proj3d
from numpy.typing import ArrayLike, NDArray

from ._common import AXIS_COLORS, AXIS_NAMES, BODY_AXES, CONVENTION, cube, legend_below, one_axes


class Arrow3D(FancyArrowPatch):
    """An arrow from ``start`` to ``end`` (3D points) whose head is drawn in the projected
    view, so it looks like an arrow from any viewpoint."""

    def __init__(self, start: ArrayLike, end: ArrayLike, **kwargs: Any) -> None:
        super().__init__((0.0, 0.0), (0.0, 0.0), shrinkA=0.0, shrinkB=0.0, **kwargs)
        self.start = np.array(start, dtype=np.float64)
        self.end = np.array(end, dtype=np.float64)

    def do_3d_projection(self, renderer: Any = None) -> float:
        xs, ys, zs = proj3d.proj_transform(*np.stack([self.start, self.end]).T, self.axes.M)
        self.set_positions((xs[0], ys[0]), (xs[1], ys[1]))
        return float(np.min(zs))


class FramePlot(NamedTuple):
    """What :func:`frame` drew."""

    ax: Any
    #: one ``(x, y, z)`` triple of arrows per frame, frames in the batch's C order
    arrows: list[tuple[Arrow3D, Arrow3D, Arrow3D]]
    legend: Legend | None


def _matrices_and_positions(r: Any, position: ArrayLike | None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    if hasattr(r, "rotation") and hasattr(r, "translation"):
        if position is not None:
            raise ValueError("a rigid transform carries its own positions (its translation): pass position=None")
        rotation, position = r.rotation, r.translation
    else:
        rotation = r
    if not hasattr(rotation, "as_matrix"):
        raise TypeError(
            "expected a Rotation (or another object with as_matrix()) or a rigid transform with "
            f".rotation and .translation, got {type(r).__name__}"
        )
    m = np.asarray(rotation.as_matrix(), dtype=np.float64)
    p = np.zeros(3) if position is None else np.asarray(position, dtype=np.float64)
    if p.ndim == 0 or p.shape[-1] != 3:
        raise ValueError(f"expected positions of shape (..., 3), got {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError("expected finite positions, got NaN or infinity")
    try:
        shape = np.broadcast_shapes(m.shape[:-2], p.shape[:-1])
    except ValueError:
        raise ValueError(
            f"expected positions whose batch shape broadcasts with the rotations' {m.shape[:-2]}, "
            f"got positions of shape {p.shape}"
        ) from None
    return (np.broadcast_to(m, shape + (3, 3)).reshape(-1, 3, 3), np.broadcast_to(p, shape + (3,)).reshape(-1, 3))


def frame(
    r: Any,
    position: ArrayLike | None = None,
    *,
    ax: Any = None,
    length: float = 1.0,
    linewidth: float = 1.5,
    alpha: float = 1.0,
    legend: bool = True,
) -> FramePlot:
    """Draw the three body axes of each rotation as arrows: x red, y green, z blue.

    The arrows of a rotation ``R`` at position ``p`` go from ``p`` to ``p + length R[:, j]``:
    the body axes of an active rotation of column vectors are the columns of its matrix
    (the images of the world axes), which the legend states.

    Parameters
    ----------
    r : Rotation, shape (...), or a rigid transform
        Any object with ``as_matrix()`` returning ``(..., 3, 3)``; or a rigid transform with
        ``.rotation`` and ``.translation`` ``(..., 3)`` (scipy's ``RigidTransform``), drawn at
        its translations.
    position : array_like, shape (..., 3), optional
        Where each frame stands (the origin by default); broadcasts with ``r``'s shape.
    ax : matplotlib 3D axes, optional
        Drawn on if given (its limits grow to fit); else a new figure with a cubic view.
    length : float
        Length of each arrow.
    legend : bool
        Add the legend naming the axes and the convention.

    Returns
    -------
    FramePlot
        ``(ax, arrows, legend)``; ``arrows[i][j]`` is body axis ``j`` of frame ``i``
        (frames in the C order of the batch), an :class:`Arrow3D` with ``start`` and ``end``.
    """
    matrices, positions = _matrices_and_positions(r, position)
    if not (np.isfinite(length) and length > 0):
        raise ValueError(f"expected a positive finite arrow length, got {length!r}")
    fresh = ax is None
    ax = one_axes(ax, "3d", "frame", (6.0, 6.0))
    had_data = ax.has_data()
    arrows = []
    for m, p in zip(matrices, positions):
        triple = tuple(
            Arrow3D(p, p + length * m[:, j], color=AXIS_COLORS[j], linewidth=linewidth, alpha=alpha,
                    arrowstyle="-|>", mutation_scale=12)
            for j in range(3)
        )  # fmt: skip
        for arrow in triple:
            ax.add_artist(arrow)
        arrows.append(triple)
    ends = np.concatenate([positions, (positions[:, :, None] + length * matrices).transpose(0, 2, 1).reshape(-1, 3)])
    if fresh:
        low, high = ends.min(axis=0), ends.max(axis=0)
        cube(ax, (low + high) / 2, 0.55 * max(float((high - low).max()), length))
    elif len(ends):
        ax.auto_scale_xyz(ends[:, 0], ends[:, 1], ends[:, 2], had_data)
    made = None
    if legend:
        handles = [Line2D([], [], color=c, linewidth=2) for c in AXIS_COLORS]
        labels = [f"{name}: R[:, {j}]" for j, name in enumerate(AXIS_NAMES)]
        made = legend_below(ax, handles=handles, labels=labels, title=f"{BODY_AXES}\n{CONVENTION}", ncols=3)
    return FramePlot(ax, arrows, made)  # type: ignore[arg-type]
