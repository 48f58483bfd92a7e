"""
The hypersphere of quaternions
==============================

Unit quaternions are the points of a sphere in four dimensions, S3, and each rotation
is two antipodal points of it, ``q`` and ``-q``. Seen stereographically from
``w = -1``, the identity is the origin, the half turns fill the unit sphere, and a
rotation's two points lie on a line through the origin, one inside the unit sphere
(``w > 0``) and one outside. Here, two clouds of rotations: one around a turn of 100
degrees, whose ``-q`` lie far out, and one around a half turn, whose ``q`` and ``-q``
both lie near the unit sphere, on opposite sides.

Run ``python examples/plot_hypersphere.py`` to see it, or give a file name to save it.
"""

import sys

import matplotlib.pyplot as plt

from orientation import Rotation
from orientation import plot

turn = Rotation.from_axis_angle([1, 1, 0], 100, degrees=True).sample(0.15, 20, rng=1)
half = Rotation.from_axis_angle([0, 0, 1], 175, degrees=True).sample(0.15, 20, rng=2)

drawn = plot.hypersphere(turn, radius=2.5, label="about 100\u00b0", color="tab:purple")
plot.hypersphere(half, radius=2.5, label="about 175\u00b0", color="tab:orange", ax=drawn.ax)
fig = drawn.ax.figure

if len(sys.argv) > 1:
    fig.savefig(sys.argv[1], dpi=100)
else:
    plt.show()
