"""``orientation explore``: a local web page to look at orientations.

:func:`serve` starts a server on 127.0.0.1 only (a free port unless one is given) with
one page: every representation of one orientation side by side, editable (each edit
updates every other field, with the round trip in eps; the library's own message marks
invalid input), a 3D view of a model with its body axes and the world axes of a chosen
tool's convention, Euler sliders turning a drawn gimbal with a gimbal-lock light, and
slerp (short and long) against Euler interpolation between two orientations, with the
paths of the model's nose. The page draws; every number comes from the library through
the JSON API of :mod:`orientation.explore.api`. three.js (MIT licence, shipped in
``static/three``) draws the 3D views, so the page needs no network.
"""

from .server import ExploreServer, serve

__all__ = ["ExploreServer", "serve"]
