"""Command line: ``stagesep sweep`` and ``stagesep montecarlo``.

Registered by :func:`stagesep_core.cli.build_parser` through :func:`register`.
Bad input raises :class:`~stagesep_core.vehicle.InputError` (exit code 2,
one line on stderr naming the flag, the value and what is allowed).
"""

from __future__ import annotations

import json
import os
import sys

from .vehicle import InputError

__all__ = ["register"]

#: Flags of ``stagesep run`` that a sweep accepts as lists/ranges.
MULTI_FLAGS = ("case", "spin", "shoe_spacing", "phase1_travel", "mu")
#: Flags of ``stagesep run`` that stay single numbers in a sweep.
SCALAR_FLAGS = ("q0", "r0", "dx0", "u1", "phase_deg")

_SWEEP_EPILOG = """\
Lists and ranges: --case, --spin, --shoe-spacing, --phase1-travel and --mu take
a number, a comma list (2.541,5.082) or a range START:STOP:N (N points, both
ends included); the sweep runs the full grid, rows in C order over
(case, spin, shoe spacing, phase-1 travel, mu).
Example: stagesep sweep --spin 20:40:100 --shoe-spacing 2:6:100 --out map.csv
"""


def _flag(dest):
    return "--" + dest.replace("_", "-")


def _single(args, dest):
    """A scalar flag of a multi parser (kept as str): one number, or None."""
    text = getattr(args, dest, None)
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        raise InputError(_flag(dest), text, "must be one number (lists and ranges only for "
                         "--case, --spin, --shoe-spacing, --phase1-travel, --mu)") from None


def _workers(value):
    if value is None:
        return os.cpu_count() or 1
    if value < 1:
        raise InputError("--workers", value, "must be a whole number >= 1")
    return value


def _executor(kind, workers):
    """(executor or None, closer)."""
    if workers <= 1:
        return None
    if kind == "process":
        from concurrent.futures import ProcessPoolExecutor

        ex = ProcessPoolExecutor(workers)
    else:
        from concurrent.futures import ThreadPoolExecutor

        ex = ThreadPoolExecutor(workers)
    return ex


def _model_default_corrected(p):
    """The sweep commands run exact and corrected on the batch engine; say so in --help."""
    p.set_defaults(model="exact")
    for action in p._actions:
        if action.dest == "model":
            action.help = ("exact | longren | corrected (default exact; exact and corrected "
                           "on the compiled batch engine, longren case by case)")


def _add_run_options(p):
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="parallel workers (default: the number of CPUs; 1 = serial)")
    p.add_argument("--executor", choices=("thread", "process"), default="thread",
                   help="thread (default; the batch engine releases the GIL) or process")
    p.add_argument("--chunk-size", type=int, default=None, metavar="N",
                   help="cases per chunk handed to a worker")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bar (by default one appears on stderr after 1.5 s)")
    p.add_argument("--rtol", type=float, default=None, metavar="X",
                   help="integrator relative tolerance (default: the batch engine's 1e-7; "
                        "the one-case path uses 1e-10)")


def _cmd_sweep(args) -> int:
    from .sweeps import sweep

    multi = {k: getattr(args, k) for k in MULTI_FLAGS}
    fixed = {k: _single(args, k) for k in SCALAR_FLAGS}
    ex = _executor(args.executor, _workers(args.workers))
    try:
        res = sweep(args.vehicle, model=args.model, executor=ex, chunk_size=args.chunk_size,
                    progress=not args.no_progress, rtol=args.rtol, **multi, **fixed)
    finally:
        if ex is not None:
            ex.shutdown()
    if args.out:
        res.to_csv(args.out)
        n_bad = int((res.status != 0).sum())
        msg = f"stagesep sweep: {len(res)} cases ({' x '.join(map(str, res.shape))}) -> {args.out}"
        if n_bad:
            msg += f"; {n_bad} without numbers (see the status column)"
        print(msg, file=sys.stderr)
    else:
        res.to_csv(sys.stdout)
    return 0


def _cmd_montecarlo(args) -> int:
    from .cli import vehicle_from_args
    from .montecarlo import DEFAULT_CONING_LIMIT_DEG, monte_carlo

    vehicle = vehicle_from_args(args)
    limit = DEFAULT_CONING_LIMIT_DEG if args.coning_limit is None else args.coning_limit
    if not (limit == limit and abs(limit) != float("inf")):
        raise InputError("--coning-limit", args.coning_limit, "must be a finite angle, deg")
    ex = _executor(args.executor, _workers(args.workers))
    try:
        res = monte_carlo(args.samples, args.seed, dispersions=args.dispersions,
                          vehicle=vehicle, model=args.model, executor=ex,
                          chunk_size=args.chunk_size, progress=not args.no_progress,
                          rtol=args.rtol)
    finally:
        if ex is not None:
            ex.shutdown()
    res.to_csv(args.out)
    summ = res.summary(coning_limit_deg=limit)
    if args.summary:
        with open(args.summary, "w") as fh:
            json.dump(summ, fh, indent=1)
    print(_format_summary(summ, args.out))
    return 0


def _format_summary(summ, out) -> str:
    from .result import HEADLINE_UNITS

    lines = [f"stagesep montecarlo: {summ['samples']} samples, seed {summ['seed']}, "
             f"model {summ['model']}, {summ['completed']} completed -> {out}"]
    bad = {k: v for k, v in summ["status_counts"].items() if k != "0"}
    if bad:
        from .sweeps import _status_text

        lines.append("  without numbers: " + "; ".join(
            f"{v} x {_status_text(int(k))}" for k, v in bad.items()))
    qs = list(next(iter(summ["percentiles"].values())).keys())
    width = max(len(HEADLINE_UNITS[k][0]) + len(HEADLINE_UNITS[k][1]) + 3 for k in summ["percentiles"])
    lines.append("")
    lines.append(f"  {'percentile':<{width}}" + "".join(f"{'P' + format(q, 'g'):>11}" for q in qs))
    for key, row in summ["percentiles"].items():
        label, unit = HEADLINE_UNITS[key]
        lines.append(f"  {label + ' (' + unit + ')':<{width}}"
                     + "".join(f"{row[q]:>11.4g}" for q in qs))
    ce = summ["coning_exceedance"]
    lines.append("")
    lines.append(f"  P(coning angle at rear release > {ce['limit']:g} deg) = {ce['p']:.4g} "
                 f"({ce['exceed']}/{ce['n']}); {100 * ce['confidence']:g} % "
                 f"{ce['method']} interval [{ce['ci_low']:.4g}, {ce['ci_high']:.4g}]")
    return "\n".join(lines)


def register(subparsers, add_vehicle_arguments) -> None:
    """Add ``sweep`` and ``montecarlo`` to the ``stagesep`` sub-command parsers.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``parser.add_subparsers()``.
    add_vehicle_arguments : callable
        ``add_vehicle_arguments(parser, multi=False)`` of :mod:`stagesep_core.cli`
        (the flags of ``stagesep run``).
    """
    import argparse

    from .montecarlo import DEFAULT_CONING_LIMIT_DEG, DEFAULT_DISPERSIONS_TOML

    sw = subparsers.add_parser(
        "sweep", help="run a grid of separations (lists/ranges of parameters) -> CSV",
        epilog=_SWEEP_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_vehicle_arguments(sw, multi=True)
    _model_default_corrected(sw)
    sw.add_argument("--out", metavar="FILE.csv", help="write the table here (default: stdout)")
    _add_run_options(sw)
    sw.set_defaults(func=_cmd_sweep)

    mc = subparsers.add_parser(
        "montecarlo", help="Monte Carlo dispersion analysis -> CSV, percentiles, P(coning > limit)",
        epilog="Default dispersions (--dispersions FILE.toml replaces them):\n\n"
               + DEFAULT_DISPERSIONS_TOML,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    add_vehicle_arguments(mc)
    _model_default_corrected(mc)
    mc.add_argument("--samples", type=int, required=True, metavar="N", help="number of samples")
    mc.add_argument("--seed", type=int, required=True, metavar="S",
                    help="seed; sample k draws from numpy.random.default_rng([S, k])")
    mc.add_argument("--dispersions", metavar="FILE.toml", help="dispersions (default: see below)")
    mc.add_argument("--out", metavar="FILE.csv", required=True, help="one row per sample")
    mc.add_argument("--coning-limit", type=float, default=None, metavar="DEG",
                    help=f"coning-angle limit at rear release, deg (default {DEFAULT_CONING_LIMIT_DEG:g})")
    mc.add_argument("--summary", metavar="FILE.json", help="also write the statistics as JSON")
    _add_run_options(mc)
    mc.set_defaults(func=_cmd_montecarlo)
