"""``python -m photolib``: the command line (see :mod:`photolib.cli`).

Ctrl-C or SIGTERM while the library is still being imported ends the process at once with the
usual status (130 / 143) instead of a traceback; once the command runs, :mod:`photolib.cli`
handles the signals itself (unfinished outputs removed, earlier files untouched).
"""

import os
import signal
import sys


def _exit_now(signum, frame):  # noqa: ARG001 (signal handler signature)
    os._exit(128 + signum)


for _sig in (signal.SIGINT, signal.SIGTERM):
    signal.signal(_sig, _exit_now)

from .cli import main  # noqa: E402 (after the handlers, so that an early Ctrl-C is quiet)

sys.exit(main())
