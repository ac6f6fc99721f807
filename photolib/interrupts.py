"""Ctrl-C and SIGTERM: no traceback, the unfinished outputs removed, exit 130 or 143, promptly.

While a command runs, :func:`handling_interrupts` turns SIGINT and SIGTERM into
:class:`Interrupted` (a :class:`KeyboardInterrupt`, so that no ``except Exception`` swallows it)
in the main thread: the command unwinds, its ``with`` blocks remove their temporaries, and
:func:`photolib.cli.main` (and the grade command) returns ``128 + signal number``. Two things can keep an unwind from
ending -- a library thread that waits for a block that will never come, or a long C call -- so
the first signal also starts a watchdog: if the command is still running ``GRACE`` seconds later,
or when a second signal comes, the temporaries are removed and the process ends at once
(:func:`os._exit`) with the same status.

>>> Interrupted(15).status
143
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Iterator

from .outputs import remove_temporaries

__all__ = ["Interrupted", "handling_interrupts", "GRACE", "SIGNALS"]

#: Seconds an interrupted command gets to unwind before the process is ended.
GRACE = 2.0

#: The signals handled.
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived; ``status`` is the exit status (128 + the signal number)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)
        self.status = 128 + self.signum


def _stop_now(signum: int) -> None:
    """Remove the temporaries, say why on stderr (unbuffered) and end the process."""
    remove_temporaries()
    with contextlib.suppress(OSError):
        os.write(2, f"interrupted ({signal.Signals(signum).name})\n".encode())
    os._exit(128 + signum)


@contextlib.contextmanager
def handling_interrupts() -> Iterator[None]:
    """Inside: SIGINT and SIGTERM raise :class:`Interrupted` in the main thread (see the module).

    Outside the main thread (where Python cannot install signal handlers) it does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    running = threading.Event()
    running.set()
    first: list[int] = []

    def watchdog(signum: int) -> None:
        if running.is_set():
            _stop_now(signum)

    def handler(signum: int, frame: object) -> None:
        if first:  # a second signal: do not wait for the unwind
            _stop_now(first[0])
        first.append(signum)
        timer = threading.Timer(GRACE, watchdog, args=(signum,))
        timer.daemon = True
        timer.start()
        raise Interrupted(signum)

    previous = {s: signal.signal(s, handler) for s in SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        running.clear()
