"""The command line's one error boundary and its exit codes.

Every failure of a ``stagesep`` command ends here as one line on stderr; a
Python traceback is printed only with ``--debug``.

====  ==========================================================================
code  meaning
====  ==========================================================================
0     success
1     no result: an internal failure (hint: rerun with ``--debug``), a result
      that cannot be trusted, or an output file that could not be written
2     bad input: a flag, a value, a vehicle or dispersion file (names which)
3     the separation stalled (binding): friction stopped the sliding
4     reserved: a failed requirement check
130   interrupted (Ctrl-C); no partial output file is left
143   terminated (SIGTERM; 129 SIGHUP): as Ctrl-C
====  ==========================================================================
"""

from __future__ import annotations

import os
import sys
import traceback

from ..atomicio import OutputError
from ..inputs.parameters import InputError
from ..signals import Terminated, after_interrupt, exit_code
from ..runs.simulate import SeparationStalled

__all__ = ["EXIT_OK", "EXIT_FAILED", "EXIT_INPUT", "EXIT_BINDING", "EXIT_REQUIREMENT",
           "EXIT_INTERRUPTED", "NoResult", "guarded"]

from ..exitcodes import (EXIT_BINDING, EXIT_FAILED, EXIT_INPUT, EXIT_INTERRUPTED,  # noqa: E402
                         EXIT_OK, EXIT_REQUIREMENT)


class NoResult(Exception):
    """The computation ended without numbers that can be trusted (the message says why)."""


def _say(text: str) -> None:
    print(f"stagesep: {' '.join(str(text).split())}", file=sys.stderr, flush=True)


def _classify(exc: BaseException) -> tuple:
    """(exit code, one-line message) of an exception reaching the boundary."""
    if isinstance(exc, Terminated):
        return exit_code(exc), f"terminated ({exc.name}); no output file was written"
    if isinstance(exc, KeyboardInterrupt):
        return EXIT_INTERRUPTED, "interrupted; no output file was written"
    if isinstance(exc, InputError):
        return EXIT_INPUT, f"error: {exc}"
    if isinstance(exc, SeparationStalled):
        return EXIT_BINDING, str(exc)
    if isinstance(exc, NoResult):
        return EXIT_FAILED, f"no result: {exc}"
    if isinstance(exc, OutputError):
        return EXIT_FAILED, f"error: {exc}"
    if isinstance(exc, BrokenPipeError):
        return EXIT_FAILED, ""           # the reader went away (`| head`): nothing to say
    if isinstance(exc, StdoutError):
        return EXIT_FAILED, f"error: cannot write to standard output: {exc.reason}"
    if isinstance(exc, MemoryError):
        return EXIT_FAILED, "error: out of memory (use a smaller grid or fewer samples)"
    if isinstance(exc, RecursionError):
        return EXIT_FAILED, "internal error: recursion too deep (rerun with --debug for the traceback)"
    text = str(exc).strip() or "(no message)"
    return EXIT_FAILED, (f"internal error: {type(exc).__name__}: {text} "
                         "(rerun with --debug for the traceback)")


def guarded(func, *args, debug: bool = False) -> int:
    """Run ``func(*args) -> int`` behind the error boundary; return the exit code."""
    try:
        code = func(*args)
        _flush_stdout()                  # a full stdout fails here, not after the exit
        return code
    except SystemExit:
        raise
    except BaseException as exc:  # noqa: BLE001 - this is the one boundary
        code, message = _classify(exc)
        if isinstance(exc, (BrokenPipeError, StdoutError)) or _is_stdout_error(exc):
            _silence_stdout()
            if _is_stdout_error(exc):
                exc = StdoutError(exc)
                code, message = _classify(exc)
        if debug:
            traceback.print_exc()
        if message:
            _say(message)
        if isinstance(exc, KeyboardInterrupt):
            after_interrupt(exc)
        return code


class StdoutError(OSError):
    """Standard output cannot be written (a full disk, ``> /dev/full``)."""

    def __init__(self, exc: OSError):
        self.reason = exc.strerror or str(exc)
        super().__init__(exc.errno, self.reason)


def _is_stdout_error(exc) -> bool:
    """An OSError of a print to a full or failing stdout (not a named output file)."""
    import errno

    return (type(exc) is OSError and getattr(exc, "filename", None) is None
            and exc.errno in (errno.ENOSPC, errno.EIO, errno.EDQUOT, errno.EFBIG))


def _flush_stdout() -> None:
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise StdoutError(exc) from exc


def _silence_stdout() -> None:
    """After a closed pipe, point stdout at /dev/null so the exit flush cannot fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass
