"""
Frames
======

The body axes of a vehicle driving once round a banked loop, drawn as frames (x red,
y green, z blue) at its positions, with the world frame at the origin. Each frame is
the rotation's matrix read by columns: the body's x axis is ``R[:, 0]`` in world
coordinates, because rotations act actively on column vectors (``v' = R v``).

Run ``python examples/plot_frame.py`` to see it, or give a file name to save it.
"""

import sys

import matplotlib.pyplot as plt
import numpy as np

from orientation import Rotation
from orientation import plot

angle = np.linspace(0.0, 2.0 * np.pi, 9)[:-1]
positions = np.stack([4.0 * np.cos(angle), 4.0 * np.sin(angle), 1.0 + np.sin(2.0 * angle)], axis=-1)
# driving counter-clockwise: forward along the tangent, leaning into the turn
tangents = np.stack([-np.sin(angle), np.cos(angle), 2.0 * np.cos(2.0 * angle) / 4.0], axis=-1)
lean = np.stack([-np.cos(angle), -np.sin(angle), np.full_like(angle, 2.0)], axis=-1)
vehicle = Rotation.look_at(tangents, lean)

world = plot.frame(Rotation.identity(), length=1.5, linewidth=2.5, legend=False)
drawn = plot.frame(vehicle, positions, ax=world.ax, length=1.5)
drawn.ax.set_title("a vehicle's body axes round a banked loop")
drawn.ax.set_xlim(-5, 5)
drawn.ax.set_ylim(-5, 5)
drawn.ax.set_zlim(-4, 6)
fig = drawn.ax.figure

if len(sys.argv) > 1:
    fig.savefig(sys.argv[1], dpi=100)
else:
    plt.show()
