"""SIGTERM and SIGHUP handled like Ctrl-C.

``kill PID`` (SIGTERM) or a closed terminal (SIGHUP) would end Python at once:
no message, and a half-written output's temporary file left behind.  Inside
:func:`handled_signals` they raise :class:`Terminated` instead, a
``KeyboardInterrupt`` -- so every clean-up path that handles Ctrl-C (the atomic
writer removes its temporary file, executors are shut down) handles them too --
and the command exits ``128 + signal number`` (143, 129) with one line.

In the ``stagesep`` process itself (not when the package is imported by other code), a
signal while it starts (the imports take a second or two) ends it at once with the same
one line (:func:`command_startup`), and a second Ctrl-C, SIGTERM or SIGHUP is ignored
during the first one's clean-up and after it (:func:`command_started`,
:func:`after_interrupt`): one line, exit 130 (143, 129), never a traceback.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from contextlib import contextmanager

__all__ = ["Terminated", "HANDLED", "handled_signals", "exit_code", "reset_in_worker",
           "command_startup", "command_started", "after_interrupt"]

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
    if _AS_COMMAND:                        # a second one during the clean-up: ignored
        for s in HANDLED:
            signal.signal(s, signal.SIG_IGN)
    raise Terminated(signum)


#: True in the ``stagesep`` command's own process (:func:`command_startup`).
_AS_COMMAND = False


def _is_command() -> bool:
    argv = getattr(sys, "orig_argv", [])
    as_module = any(a == "-m" and b in ("stagesep_core", "stagesep_core.cli")
                    for a, b in zip(argv, argv[1:]))
    return as_module or os.path.basename(sys.argv[0] if sys.argv else "") == "stagesep"


def _line(signum: int) -> bytes:
    what = ("interrupted" if signum == signal.SIGINT
            else f"terminated ({signal.Signals(signum).name})")
    return f"stagesep: {what}; no output file was written\n".encode()


def _exit_at_once(signum, frame):  # pragma: no cover - ends the process
    try:
        os.write(2, _line(signum))
    finally:
        os._exit(128 + int(signum))


def command_startup() -> None:
    """In the ``stagesep`` process (``stagesep ...``, ``python -m stagesep_core``): until
    :func:`command_started`, Ctrl-C, SIGTERM and SIGHUP end it at once in one line (a
    KeyboardInterrupt inside an import printed a traceback).  Elsewhere: nothing."""
    global _AS_COMMAND
    if not _is_command() or threading.current_thread() is not threading.main_thread():
        return
    _AS_COMMAND = True
    for s in (signal.SIGINT, *HANDLED):
        signal.signal(s, _exit_at_once)


def _first_interrupt(signum, frame):
    signal.signal(signal.SIGINT, signal.SIG_IGN)       # a second Ctrl-C during the clean-up
    raise KeyboardInterrupt


def command_started() -> None:
    """The command's work begins: Ctrl-C raises KeyboardInterrupt again (the clean-up paths
    handle it), once; SIGTERM/SIGHUP are :func:`handled_signals`'."""
    if _AS_COMMAND and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _first_interrupt)
        for s in HANDLED:
            signal.signal(s, signal.SIG_DFL)


def after_interrupt(exc: BaseException) -> None:
    """The interrupt's one line is said and the process is ending: further signals are
    ignored (a Python handler would be reset to the default one while the interpreter
    finalizes, and a second Ctrl-C there killed the process by SIGINT instead of exit 130).
    The end is bounded: worker threads finish the chunk they hold (the rest is cancelled)."""
    if not (_AS_COMMAND and threading.current_thread() is threading.main_thread()):
        return
    for s in (signal.SIGINT, *HANDLED):
        signal.signal(s, signal.SIG_IGN)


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
