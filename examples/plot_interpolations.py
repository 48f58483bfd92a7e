"""
Euler interpolation against slerp
=================================

From one orientation to another by interpolating Euler angles linearly, in three
sequences, and by slerp, the short way and the long way. Left: where the body's x axis
(its nose) points along each path. Right: how fast each path turns. Each Euler sequence
takes its own path, at a speed that varies, and near gimbal lock (both ends here are
pitched up steeply) it swings far out; slerp follows the one geodesic at constant
speed: the angle between the ends, or a full turn minus it the long way.

Run ``python examples/plot_interpolations.py`` to see it, or give a file name to save it.
"""

import sys

import matplotlib.pyplot as plt

from orientation import Rotation
from orientation import plot

a = Rotation.from_euler("ZYX", [-170, -70, -60], degrees=True)
b = Rotation.from_euler("ZYX", [0, -80, 30], degrees=True)

drawn = plot.compare_interpolations(a, b, seqs=("ZYX", "XYZ", "ZXZ"), axis="x", degrees=True)
fig = drawn.sphere_ax.figure

if len(sys.argv) > 1:
    fig.savefig(sys.argv[1], dpi=100)
else:
    plt.show()
