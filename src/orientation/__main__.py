"""``python -m orientation``: the command line; with no arguments, the sample orientation shown.

``orientation`` (the console script) and ``python -m orientation`` both run :func:`main`
and end the process with :func:`leave`.
With no arguments it runs ``orientation show`` on the sample orientation, 2 rad about
the axis (1, 2, 3): every representation side by side, and the round trips.
"""

from __future__ import annotations

import os
import sys
from typing import TYPE_CHECKING, NoReturn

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


def leave(status: int) -> NoReturn:
    """End the command's process with exit status ``status``, skipping the interpreter's teardown.

    Every file the command wrote is written, closed and in place when :func:`main`
    returns, and its threads have ended; what is left is Python freeing every module's
    objects one by one, about 20 ms of a 10-row conversion's 170 (paired whole-process
    runs: 0.90x wall). Where anything may still need the teardown (a thread still running,
    ``multiprocessing`` loaded: a Dask cluster's processes) it exits the usual way.
    """
    import threading

    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):  # a closed pipe: the usual exit reports it as before
        sys.exit(status)
    running = [t for t in threading.enumerate() if t is not threading.main_thread() and t.is_alive()]
    if running or "multiprocessing" in sys.modules:
        sys.exit(status)
    if "logging" in sys.modules:
        import logging

        logging.shutdown()
    os._exit(status)


def run() -> NoReturn:
    """The console script ``orientation``."""
    leave(main())


if __name__ == "__main__":
    leave(main())
