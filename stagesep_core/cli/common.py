"""What the ``stagesep`` commands share: the parser class, the vehicle flags
(help from the parameter registry), their conflicts, output paths, workers."""

from __future__ import annotations

import argparse
import os
from collections import Counter
from contextlib import contextmanager

from .. import parameters as reg
from ..atomicio import check_output_path
from ..simulate import MODELS
from ..vehicle import InputError, scanner
from ..vehicle_io import load_vehicle

__all__ = ["Parser", "VEHICLE_FLAGS", "add_vehicle_arguments", "vehicle_from_args",
           "check_vehicle_flags", "check_output_path", "add_run_options", "check_run_options",
           "executor_for",
           "batch_model_help", "output_units", "failure_counts", "MAX_WORKERS"]

#: flag -> registry (and Vehicle.replace) name
VEHICLE_FLAGS = {
    "--q0": "q0", "--r0": "r0", "--spin": "spin", "--shoe-spacing": "shoe_spacing",
    "--phase1-travel": "phase1_travel", "--mu": "mu", "--dx0": "dx0", "--u1": "u1",
}
#: Most parallel workers a command starts.
MAX_WORKERS = 64


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (exit 2), no usage dump."""

    def error(self, message):
        self.exit(2, f"stagesep: error: {message}\n")


def _dest(flag: str) -> str:
    return flag[2:].replace("-", "_")


def add_vehicle_arguments(parser: argparse.ArgumentParser, multi: bool = False) -> None:
    """Add the vehicle/condition flags of ``stagesep run`` to ``parser``.

    With ``multi=True`` values are kept as strings (lists and ranges are parsed
    by the sweep commands).
    """
    num = str if multi else float
    parser.add_argument("--vehicle", metavar="FILE", help="vehicle TOML file (US or SI units; "
                        "keys in docs/parameters.md)")
    parser.add_argument("--case", type=str if multi else int, default=None,
                        help="Scanner case 1, 2 or 3 (Eq. 63 initial rates; default 1)")
    parser.add_argument("--phase-deg", type=num, default=None,
                        help="instead of --case: phase angle on the Eq. 63 circle, deg")
    for flag, name in VEHICLE_FLAGS.items():
        parser.add_argument(flag, type=num, default=None, help=reg.help_text(name))
    parser.add_argument("--model", default="exact", choices=MODELS if not multi else None,
                        help="exact | longren | corrected (default exact)")
    parser.add_argument("--units", choices=("us", "si"), default=None,
                        help="units of the printed table and the CSV: us (lb, ft) or si (N, m); "
                             "default: the vehicle file's, else us (JSON keys stay in the core's "
                             "US units; the flags above stay in the units their help states)")


def output_units(args) -> str:
    """"US" or "SI": ``--units``, else the vehicle file's declared units, else US."""
    from ..units import file_system

    if getattr(args, "units", None):
        return args.units.upper()
    return file_system(args.vehicle) if getattr(args, "vehicle", None) else "US"


def check_vehicle_flags(args) -> None:
    """Refuse empty or conflicting vehicle flags, the same way in every command."""
    given = {f: getattr(args, _dest(f), None) for f in ("--vehicle", "--case", "--phase-deg")}
    if given["--vehicle"] is not None and not str(given["--vehicle"]).strip():
        raise InputError("--vehicle", given["--vehicle"], "must be a file name (got an empty string)")
    if given["--vehicle"] is not None:
        for flag in ("--case", "--phase-deg"):
            if given[flag] is not None:
                raise InputError(flag, given[flag],
                                 "cannot be combined with --vehicle (set --q0/--r0 instead)")
    if given["--case"] is not None and given["--phase-deg"] is not None:
        raise InputError("--case", given["--case"], "cannot be combined with --phase-deg")
    for flag in ("--case", "--phase-deg", *VEHICLE_FLAGS):
        value = getattr(args, _dest(flag), None)
        if isinstance(value, str) and not value.strip():
            raise InputError(flag, value, "must not be empty")


def vehicle_from_args(args):
    """Build the vehicle that the parsed (single-valued) flags describe."""
    check_vehicle_flags(args)
    changes = {name: getattr(args, _dest(flag)) for flag, name in VEHICLE_FLAGS.items()}
    changes = {k: v for k, v in changes.items() if v is not None}
    if args.vehicle is not None:
        vehicle = load_vehicle(args.vehicle)
        return vehicle.replace(**changes) if changes else vehicle
    if args.phase_deg is not None:
        return scanner(None, phase_deg=args.phase_deg, **changes)
    return scanner(1 if args.case is None else args.case, **changes)


def batch_model_help(p) -> None:
    """The sweep commands run exact and corrected on the batch engine; say so in --help."""
    for action in p._actions:
        if action.dest == "model":
            action.help = ("exact | longren | corrected (default exact; exact and corrected on "
                           "the compiled batch engine, longren case by case)")


def add_run_options(p) -> None:
    """Workers, executor, chunking, progress and tolerance flags of sweep/montecarlo."""
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help=f"parallel workers, 1-{MAX_WORKERS} (default: the number of CPUs; 1 = serial)")
    p.add_argument("--executor", choices=("thread", "process"), default="thread",
                   help="thread (default; the batch engine releases the GIL) or process")
    p.add_argument("--chunk-size", type=int, default=None, metavar="N",
                   help="cases per chunk handed to a worker")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bar (by default one appears on stderr after 1.5 s)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="send the chunks to a dask distributed cluster (tcp://host:8786; "
                        "the optional extra stagesep[dask]); same samples and results")
    p.add_argument("--rtol", type=float, default=None, metavar="X",
                   help="integrator relative tolerance, in [1e-14, 1e-3] (default on the batch "
                        "engine: 1e-8 exact, 1e-7 corrected; the one-case path uses 1e-10)")


def check_run_options(args) -> None:
    """Check --workers, --chunk-size and --rtol before any work (naming the flag)."""
    from ..parameters import check_tolerances
    from ..sweeps import MAX_CHUNK

    _workers(args.workers)
    if args.chunk_size is not None and not 1 <= args.chunk_size <= MAX_CHUNK:
        raise InputError("--chunk-size", args.chunk_size,
                         f"must be a whole number in [1, {MAX_CHUNK:,}]")
    check_tolerances(args.rtol, None, names=("--rtol", "--atol"))


def _workers(value) -> int:
    if value is None:
        return os.cpu_count() or 1
    if not 1 <= value <= MAX_WORKERS:
        raise InputError("--workers", value, f"must be a whole number in [1, {MAX_WORKERS}]")
    return value


def _ignore_sigint() -> None:  # pragma: no cover - runs in worker processes
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)   # Ctrl-C is the parent's to handle


@contextmanager
def executor_for(args):
    """The executor of ``--workers``/``--executor`` (None for one worker), or of a dask
    cluster's ``--scheduler``, shut down after."""
    if getattr(args, "scheduler", None):
        with _cluster(args.scheduler) as ex:
            yield ex
        return
    workers = _workers(args.workers)
    if workers <= 1:
        yield None
        return
    if args.executor == "process":
        from concurrent.futures import ProcessPoolExecutor

        ex = ProcessPoolExecutor(workers, initializer=_ignore_sigint)
    else:
        from concurrent.futures import ThreadPoolExecutor

        ex = ThreadPoolExecutor(workers)
    try:
        yield ex
    except BaseException:
        ex.shutdown(wait=False, cancel_futures=True)
        raise
    else:
        ex.shutdown()


@contextmanager
def _cluster(address: str):
    """A dask ``distributed.Client`` of ``--scheduler`` as an Executor."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler", address, "needs dask distributed: pip install "
                         "'stagesep[dask]'") from None
    try:
        client = Client(address, timeout=10)
    except (OSError, TimeoutError) as exc:
        raise InputError("--scheduler", address, f"no dask scheduler there ({exc})") from None
    try:
        yield client.get_executor()
    finally:
        client.close()


def failure_counts(table) -> str:
    """``"3 x reason; 1 x reason"`` over the rows without numbers ('' if none)."""
    def kind(text):     # "invalid input: upper.mass = -1: ..." -> "invalid input: upper.mass"
        return text.split(" = ")[0] if text.startswith("invalid input:") else text

    counts = Counter(kind(table.status_text(i)) for i in (table.status != 0).nonzero()[0])
    return "; ".join(f"{n} x {text}" for text, n in counts.most_common(4)) + (
        f"; ... ({len(counts) - 4} more reasons)" if len(counts) > 4 else "")
