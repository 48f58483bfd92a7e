"""Euler and Davenport angles: sequences, conversions, gimbal lock, continuity.

This is :mod:`orientation.functional.euler` (arrays in, arrays out), where the
conventions, ranges and the gimbal-lock rule are stated; ``Rotation.from_euler``,
``as_euler``, ``gimbal_lock``, ``from_davenport`` and ``as_davenport`` call it.
"""

from __future__ import annotations

from .functional.euler import *  # noqa: F403
from .functional.euler import __all__  # noqa: F401
