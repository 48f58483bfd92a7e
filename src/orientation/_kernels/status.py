"""Status codes: what a scalar kernel says about an input it has no answer for.

A kernel that can meet such an input returns one of these codes as its last value (a
loop kernel returns the index of the first such row), and the functional layer turns it
into one ValueError that names the input and says, with :data:`TEXT`, what is wrong.
One enumeration for every kernel module, so no two codes collide.
"""

from __future__ import annotations

__all__ = ["OK", "ZERO", "NONFINITE", "REFLECTION", "SINGULAR", "OVERFLOW", "PARALLEL", "LAST_ROW", "TEXT"]

OK = 0
ZERO = 1
NONFINITE = 2
REFLECTION = 3
SINGULAR = 4
OVERFLOW = 5  # finite components whose norm is beyond the float range
PARALLEL = 6  # a frame's primary and secondary directions
LAST_ROW = 7  # a homogeneous matrix whose last row is not [0, 0, 0, 1]

TEXT = {
    ZERO: "is zero",
    NONFINITE: "is not finite (contains NaN or infinity)",
    OVERFLOW: "has a norm beyond the float64 range",
    REFLECTION: "is a reflection (determinant < 0), not a rotation",
    SINGULAR: "is singular (determinant 0), not a rotation",
    PARALLEL: "has parallel primary and secondary directions",
    LAST_ROW: "does not have the last row [0, 0, 0, 1] exactly",
}
"""What each code says about the input, as the end of a sentence naming it."""
