"""Pictures of orientations, drawn with matplotlib (``pip install orientation[plot]``).

* :func:`frame`: body axes as arrows, x red, y green, z blue, at given positions;

Every function draws on the axes it is given (``ax=``) or on a new figure, and returns
what it drew (a named tuple of matplotlib artists, starting with the axes). The convention
drawn is the library's: active rotations of column vectors, ``v' = R v``, so a
rotation's body axes are the columns of its matrix; quaternions are ``(w, x, y, z)``.

``import orientation`` does not import matplotlib; this module does.
"""

from ._common import AXIS_COLORS
from ._frames import Arrow3D, FramePlot, frame

__all__ = [
    "frame",
    "FramePlot", "Arrow3D",
    "AXIS_COLORS",
]  # fmt: skip
