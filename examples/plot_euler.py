"""
Euler angles over time
======================

An aircraft turning at a steady rate while it flies a loop: its pitch climbs through
the vertical, where the yaw-pitch-roll (ZYX) angles meet gimbal lock. Top: the angles
as ``as_euler`` gives them, in (-180, 180]; a line reaching 180 degrees goes on from
-180 (no vertical line is drawn across), and where the angles jump as the aircraft
passes the vertical the lines break. Bottom: the same angles made continuous with
``unwrap_euler``. The background darkens as the motion nears gimbal lock.

Run ``python examples/plot_euler.py`` to see it, or give a file name to save it.
"""

import sys

import matplotlib.pyplot as plt
import numpy as np

from orientation import Rotation
from orientation import plot

times = np.linspace(0.0, 10.0, 500)
yaw = Rotation.from_axis_angle([0, 0, 1], np.radians(50.0) * times)
loop = Rotation.from_axis_angle([0, 1, 0], -np.radians(130.0) * np.sin(np.pi * times / 10.0))
roll = Rotation.from_axis_angle([1, 0, 0], np.radians(25.0) * np.sin(2.0 * np.pi * times / 5.0))
aircraft = yaw * loop * roll

fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7), sharex=True, layout="constrained")
plot.euler(aircraft, "ZYX", times, degrees=True, ax=top)
plot.euler(aircraft, "ZYX", times, degrees=True, unwrap=True, ax=bottom, legend=False)
top.set_title("as_euler: each angle in (\u2212180\u00b0, 180\u00b0]")
bottom.set_title("unwrap_euler: the same rotations, continuous angles")
bottom.set_xlabel("t (s)")
top.set_xlabel("")

if len(sys.argv) > 1:
    fig.savefig(sys.argv[1], dpi=100)
else:
    plt.show()
