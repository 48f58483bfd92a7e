"""Unit quaternions carried from one representation's tool axes into another's.

Converting between two named conventions (``--from unity --to ros``, or
``orientation.arrow.convert(..., "unity", "ros")``) also maps one tool's axes onto the
other's; between anything else the quaternions pass through. The command line's
pipeline and :mod:`orientation.arrow` both convert through here.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import conventions
from .rotation import Rotation

__all__ = ["between"]


def between(q: np.ndarray, source: Any, target: Any) -> np.ndarray:
    """``q`` ``(..., 4)`` in ``target``'s tool's axes when both representations are named conventions."""
    a, b = source.convention, target.convention
    if a is None or b is None or a is b:
        return q
    return conventions.convert_rotation(Rotation.from_quat(q), from_=a, to=b).as_quat()
