"""``stagesep montecarlo``: dispersion analysis -> CSV, percentiles, P(coning > limit)."""

from __future__ import annotations

import argparse
import json

from ..atomicio import atomic_open, beside_inputs, check_distinct, json_safe
from ..studies.montecarlo import (DEFAULT_CONING_LIMIT_DEG, DEFAULT_DISPERSIONS_TOML, check_limit,
                          monte_carlo)
from ..runs.result import HEADLINE_UNITS
from .dispersion_flags import add_dispersions_option, dispersions_of
from .common import (add_run_options, output_units, add_vehicle_arguments, check_output_path,
                     check_run_options, executor_for, failure_counts, batch_model_help,
                     vehicle_from_args)

__all__ = ["register", "format_summary"]


def _cmd_montecarlo(args) -> int:
    # Everything that can be checked is checked before the computation starts.
    check_output_path(args.out, "--out")
    if args.summary is not None:
        check_output_path(args.summary, "--summary")
    check_distinct({"--out": args.out, "--summary": args.summary},
                   {"--vehicle": args.vehicle, "--dispersions": args.dispersions,
                    **beside_inputs(args.vehicle)})
    limit = check_limit(DEFAULT_CONING_LIMIT_DEG if args.coning_limit is None else args.coning_limit)
    check_run_options(args)
    vehicle = vehicle_from_args(args)
    dispersions = dispersions_of(args, vehicle)
    with executor_for(args) as ex:
        res = monte_carlo(args.samples, args.seed, dispersions=dispersions, vehicle=vehicle,
                          model=args.model, executor=ex, chunk_size=args.chunk_size,
                          progress=not args.no_progress, rtol=args.rtol)
    summ = res.summary(coning_limit_deg=limit)
    res.to_csv(args.out, units=output_units(args))
    if args.summary:
        with atomic_open(args.summary, "w") as fh:
            json.dump(json_safe(summ), fh, indent=1, allow_nan=False)
    print(format_summary(summ, args.out, failure_counts(res), output_units(args)))
    return 0


def _cell(x) -> str:
    """A percentile as the table shows it: ``--`` when the model gives no number (as run)."""
    return f"{x:>11.4g}" if x is not None and x == x else f"{'--':>11}"


def format_summary(summ, out, failures="", units: str = "US") -> str:
    """The statistics of :meth:`MonteCarloResult.summary` as text, in ``units``."""
    from ..inputs.units import headline_unit, headline_value

    lines = [f"stagesep montecarlo: {summ['samples']} samples, seed {summ['seed']}, "
             f"model {summ['model']}, {summ['completed']} completed -> {out}"]
    if failures:
        lines.append("  without numbers: " + failures)
    qs = list(next(iter(summ["percentiles"].values())).keys())
    width = max(len(HEADLINE_UNITS[k][0]) + len(headline_unit(k, units)) + 3
                for k in summ["percentiles"])
    lines.append("")
    lines.append(f"  {'percentile':<{width}}" + "".join(f"{'P' + format(q, 'g'):>11}" for q in qs))
    for key, row in summ["percentiles"].items():
        label, unit = HEADLINE_UNITS[key][0], headline_unit(key, units)
        lines.append(f"  {label + ' (' + unit + ')':<{width}}"
                     + "".join(_cell(headline_value(key, row[q], units)) for q in qs))
    ce = summ["coning_exceedance"]
    lines.append("")
    lines.append(f"  P(coning angle at rear release > {ce['limit']:g} deg) = {ce['p']:.4g} "
                 f"({ce['exceed']}/{ce['n']}); {100 * ce['confidence']:g} % "
                 f"{ce['method']} interval [{ce['ci_low']:.4g}, {ce['ci_high']:.4g}]")
    return "\n".join(lines)


def register(sub) -> None:
    """Add ``montecarlo`` to the sub-command parsers."""
    mc = sub.add_parser(
        "montecarlo", help="Monte Carlo dispersion analysis -> CSV, percentiles, P(coning > limit)",
        epilog="Default dispersions (--dispersions FILE.toml replaces them):\n\n"
               + DEFAULT_DISPERSIONS_TOML,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    add_vehicle_arguments(mc)
    batch_model_help(mc)
    mc.add_argument("--samples", type=int, required=True, metavar="N", help="number of samples")
    mc.add_argument("--seed", type=int, required=True, metavar="S",
                    help="seed; sample k draws from numpy.random.default_rng([S, k])")
    add_dispersions_option(mc, defaults="those below")
    mc.add_argument("--out", metavar="FILE.csv", required=True,
                    help="one row per sample (written atomically)")
    mc.add_argument("--coning-limit", type=float, default=None, metavar="DEG",
                    help=f"coning-angle limit at rear release, in (0, 90) deg "
                         f"(default {DEFAULT_CONING_LIMIT_DEG:g})")
    mc.add_argument("--summary", metavar="FILE.json", help="also write the statistics as JSON")
    add_run_options(mc)
    mc.set_defaults(func=_cmd_montecarlo)
