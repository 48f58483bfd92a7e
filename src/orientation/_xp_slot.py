"""Where the functional layer's seam finds :mod:`orientation.xp`, without importing it:
``orientation.xp`` puts itself in :data:`XP` when it is imported, and the package sets
:data:`LOAD` to import it, so the first array of another library that reaches the seam
loads it (``import orientation`` alone does not: the command line and numpy programs
never need it). This module imports nothing, so no layer imports another back.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

XP: list[Any] = []
""":mod:`orientation.xp`, once imported."""

LOAD: list[Callable[[], Any]] = []
"""The package's import of :mod:`orientation.xp` (set by ``orientation/__init__``)."""


def xp() -> Any:
    """:mod:`orientation.xp`, imported on first need."""
    if not XP:
        LOAD[0]()
    return XP[0]
