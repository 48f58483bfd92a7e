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


def keep_freed_pages() -> None:
    """Have the command's ``malloc`` keep the pages of freed blocks for the next ones.

    A file is converted chunk by chunk, each chunk's arrays a few megabytes. glibc's
    ``malloc`` maps blocks that large afresh and gives them back when freed, and trims a
    heap whose top is free, so every chunk paid page faults and the zeroing of its pages
    again: a quarter of a ``.npy`` -> ``.npy`` conversion's system time and a tenth of its
    wall time (10^7 quaternions to ZYX angles, paired whole-process runs: 0.89x wall,
    0.71x system time; Parquet -> Parquet 0.98x). Blocks up to 32 MiB (glibc's largest
    threshold) now come from the heap, which is not trimmed. Memory stays bounded by the
    chunks in flight; the pools only take a few chunks longer to settle (Parquet ->
    Parquet peaks 8 MiB higher at a million rows, the same at 12.6 million). Only the
    command's own process (the console script, ``python -m orientation``) does this;
    :func:`main` called from a program leaves its allocator alone. Linux with glibc only
    (musl ignores ``mallopt``).
    """
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (AttributeError, OSError, TypeError):
        return
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    m_trim_threshold, m_mmap_threshold = -1, -3  # glibc's malloc.h
    mallopt(m_mmap_threshold, 32 << 20)
    mallopt(m_trim_threshold, 1 << 30)


def leave(status: int) -> NoReturn:
    """End the command's process with exit status ``status``; after a success, without
    the interpreter's teardown.

    Every file a successful command wrote is written, closed and in place when
    :func:`main` returns, and its threads have ended; what is left is Python freeing every
    module's objects one by one, about 20 ms of a 10-row conversion's 170 (paired
    whole-process runs: 0.90x wall). It exits the usual way after an error or an
    interrupt (an output being abandoned may still have buffers to flush), and where
    anything else may need the teardown: a thread still running, ``multiprocessing``
    loaded (a Dask cluster's processes), a profiler, tracer or coverage measurement that
    writes its data at exit.
    """
    import threading

    if status != 0 or sys.getprofile() is not None or sys.gettrace() is not None or "coverage" in sys.modules:
        sys.exit(status)
    try:
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
    except (AttributeError, OSError, ValueError):  # a closed pipe: the usual exit reports it as before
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
    keep_freed_pages()
    leave(main())


if __name__ == "__main__":
    keep_freed_pages()
    leave(main())
