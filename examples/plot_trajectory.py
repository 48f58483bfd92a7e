"""
A tumbling body
===============

A body spinning about its own z axis while that axis precesses about the world's z
axis (torque-free motion of a symmetric top), drawn twice. Left: where each body
axis points over time, traces on the unit sphere. Right: the same motion as rotation
vectors (angle times axis) in the ball of radius pi. Each point of the ball is one
rotation, except on its boundary, where the two ends of a diameter are the same half
turn: the path leaves the ball there and comes back at the opposite point, and each
such pair is numbered alike.

Run ``python examples/plot_trajectory.py`` to see it, or give a file name to save it.
"""

import sys

import matplotlib.pyplot as plt
import numpy as np

from orientation import Rotation
from orientation import plot

times = np.linspace(0.0, 7.0, 400)
precession = Rotation.from_axis_angle([0, 0, 1], 0.8 * times)
nutation = Rotation.from_axis_angle([1, 0, 0], 1.0)
spin = Rotation.from_axis_angle([0, 0, 1], 1.3 * times)
body = precession * nutation * spin

drawn = plot.trajectory(body, times)
fig = drawn.sphere_ax.figure

if len(sys.argv) > 1:
    fig.savefig(sys.argv[1], dpi=100)
else:
    plt.show()
