"""Pictures of orientations, drawn with matplotlib (``pip install orientation[plot]``).

* :func:`frame`: body axes as arrows, x red, y green, z blue, at given positions;
* :func:`trajectory`: a motion as body-axis traces on the unit sphere and as a path of
  rotation vectors in the ball of radius pi;
* :func:`euler`: Euler angles over time, the wrap drawn as it is, gimbal lock shaded;
* :func:`compare_interpolations`: Euler interpolation in several sequences against slerp,
  on the sphere and by angular speed;
* :func:`hypersphere`: unit quaternions projected stereographically, ``q`` with ``-q``.

Every function draws on the axes it is given (``ax=``) or on a new figure, and returns
what it drew (a named tuple of matplotlib artists, starting with the axes). The convention
drawn is the library's: active rotations of column vectors, ``v' = R v``, so a
rotation's body axes are the columns of its matrix; quaternions are ``(w, x, y, z)``.

``import orientation`` does not import matplotlib; this module does.
"""

from ._common import AXIS_COLORS
from ._angles import EulerPlot, euler
from ._frames import Arrow3D, FramePlot, frame
from ._hypersphere import HyperspherePlot, hypersphere, stereographic
from ._sphere import InterpolationPlot, TrajectoryPlot, compare_interpolations, trajectory

__all__ = [
    "frame", "trajectory", "euler", "compare_interpolations", "hypersphere", "stereographic",
    "FramePlot", "TrajectoryPlot", "EulerPlot", "InterpolationPlot", "HyperspherePlot", "Arrow3D",
    "AXIS_COLORS",
]  # fmt: skip
