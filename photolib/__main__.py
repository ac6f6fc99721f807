"""``python -m photolib``: the command line (see :mod:`photolib.cli`).

Ctrl-C or SIGTERM while the command line is still being imported ends the process at once with
the usual status (130 / 143) and the line ``interrupted (SIGINT)`` instead of a traceback; once
the command runs, :mod:`photolib.cli` handles the signals itself (unfinished outputs removed,
earlier files untouched). ``python -m`` imports the package first: its ``__init__`` is lazy and
imports nothing (see :mod:`photolib`), so these handlers are in place a few milliseconds after
Python starts.
"""

import os
import signal
import sys


def _exit_now(signum, frame):  # noqa: ARG001 (signal handler signature)
    try:
        os.write(2, f"interrupted ({signal.Signals(signum).name})\n".encode())
    finally:
        os._exit(128 + signum)


for _sig in (signal.SIGINT, signal.SIGTERM):
    signal.signal(_sig, _exit_now)

from .cli import main  # noqa: E402 (after the handlers, so that an early Ctrl-C is quiet)

sys.exit(main())
