"""``python -m orientation``: the command line; with no arguments, the sample orientation shown.

``orientation`` (the console script) and ``python -m orientation`` both run :func:`main`.
With no arguments it runs ``orientation show`` on the sample orientation, 2 rad about
the axis (1, 2, 3): every representation side by side, and the round trips.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the command line imports only what a call needs
    from . import Rotation


def show(r: Rotation) -> str:
    """Every representation of one rotation, side by side, and the round trip through each."""
    from .cli.show import show as _show

    return _show(r.as_quat())


def main(argv: list[str] | None = None) -> int:
    """Run the command line (``show`` on the sample when there are no arguments)."""
    from .cli import main as cli_main

    args = sys.argv[1:] if argv is None else list(argv)
    return cli_main(args or ["show"])


if __name__ == "__main__":
    sys.exit(main())
