"""SIGTERM and SIGHUP handled like Ctrl-C.

``kill PID`` (SIGTERM) or a closed terminal (SIGHUP) would end Python at once:
no message, and a half-written output's temporary file left behind.  Inside
:func:`handled_signals` they raise :class:`Terminated` instead, a
``KeyboardInterrupt`` -- so every clean-up path that handles Ctrl-C (the atomic
writer removes its temporary file, executors are shut down) handles them too --
and the command exits ``128 + signal number`` (143, 129) with one line.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

__all__ = ["Terminated", "HANDLED", "handled_signals", "exit_code", "reset_in_worker"]

#: The signals turned into :class:`Terminated` (SIGINT stays Python's KeyboardInterrupt).
HANDLED = tuple(s for s in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None))
                if s is not None)


class Terminated(KeyboardInterrupt):
    """The process was asked to stop by a signal (``signum``: SIGTERM or SIGHUP)."""

    def __init__(self, signum: int):
        self.signum = int(signum)
        super().__init__(signal.Signals(self.signum).name)

    @property
    def name(self) -> str:
        """``"SIGTERM"`` or ``"SIGHUP"``."""
        return signal.Signals(self.signum).name


def _raise(signum, frame):
    raise Terminated(signum)


def exit_code(exc: BaseException) -> int:
    """128 + the signal number (as a shell reports it): 143 SIGTERM, 129 SIGHUP, 130 Ctrl-C."""
    return 128 + (exc.signum if isinstance(exc, Terminated) else int(signal.SIGINT))


@contextmanager
def handled_signals():
    """SIGTERM/SIGHUP raise :class:`Terminated` inside the block (main thread only;
    elsewhere the block runs unchanged); the previous handlers are restored after."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.signal(s, _raise) for s in HANDLED}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


def reset_in_worker() -> None:  # pragma: no cover - runs in worker processes
    """In a worker process: Ctrl-C is the parent's to handle, SIGTERM/SIGHUP end the
    worker at once (a forked worker inherits :func:`_raise`, and a Terminated raised in
    a task would be sent back as its result while the worker lived on)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for s in HANDLED:
        signal.signal(s, signal.SIG_DFL)
