"""Command line: ``stagesep run | sweep | montecarlo | check | vehicle``.

One module per command (:mod:`.run`, :mod:`.sweep`, :mod:`.montecarlo`, :mod:`.check`,
:mod:`.vehicle`),
the shared flags in :mod:`.common`, and one error boundary in :mod:`.errors` with the
exit codes of :mod:`stagesep_core.exitcodes` (2 bad input, 3 binding, 4 a requirement
not met, 130 Ctrl-C, 1 no result).  The imports
form a tree: this module imports the commands, they import ``common`` and
``errors``, nothing imports back.
"""

from __future__ import annotations

import argparse
import sys
import warnings

from . import check, contributions, montecarlo, run, sweep, vehicle
from ..signals import command_started, handled_signals
from .common import Parser
from .errors import guarded

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    """The ``stagesep`` parser with its sub-commands."""
    parser = Parser(prog="stagesep",
                    description="Stage-separation dynamics of spin-stabilized rockets (Longren).")
    parser.add_argument("--debug", action="store_true",
                        help="on failure, print the Python traceback too")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for command in (run, sweep, montecarlo, check, contributions, vehicle):
        command.register(sub)
    for p in sub.choices.values():     # `stagesep run --debug ...` works as well
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="on failure, print the Python traceback too")
    return parser


def main(argv=None) -> int:
    """Run the command line; return the exit code (see :mod:`.errors`)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv

    def parse_and_run():
        args = build_parser().parse_args(argv)
        return args.func(args)

    command_started()
    with warnings.catch_warnings(), handled_signals():
        warnings.showwarning = _one_line_warning
        return guarded(parse_and_run, debug=debug)


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    """A warning on the terminal as one line: ``stagesep: warning: ...``."""
    from ..inputs.textsafe import terminal_text

    print(f"stagesep: warning: {terminal_text(' '.join(str(message).split()))}",
          file=sys.stderr, flush=True)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
