"""``stagesep check``: requirements against the nominal separation and a statistical bound.

Exit 0 when every requirement is met, 4 when any is not (or cannot be shown met:
too few samples for the bound), 2 on bad input.
"""

from __future__ import annotations

import json

from ..studies.requirements import load_requirements
from ..studies.verdict import check
from ..studies.sampling import vehicle_dispersions
from .dispersion_flags import add_dispersions_option, dispersions_of
from .common import (MAX_COUNT, add_run_options, add_vehicle_arguments, batch_model_help,
                     check_run_options, executor_for, output_units, vehicle_from_args)

__all__ = ["register"]

_EPILOG = """\
The requirements file names headline keys with a max or min limit (units as in the
key's name, US or SI: tipoff_moment_peak_ft_lb or tipoff_moment_peak_N_m) and,
optionally, the statistics of the bound:

    [limits]
    upper_lateral_rate_at_rear_release_deg_s = { max = 15.0, source = "..." }
    [statistics]            # the defaults
    probability = 0.99865
    confidence = 0.90

Each requirement is pass (the one-sided Clopper-Pearson upper bound on its exceedance
probability is <= 1 - p; the same as the order-statistic bound within the limit), FAIL
(the lower bound is > 1 - p, or the nominal is beyond the limit) or undetermined (the
samples cannot decide; the table gives the N that likely would).  Failed samples count
as exceedances.  --samples auto (the default) draws in planned looks (N1, 2 N1, ...,
--max-samples) until every requirement is decided, each look at the confidence
1 - (1 - c)/K so that over the K looks the error rates stay <= 1 - c (docs/verdicts.md).
--samples N: one fixed N; --samples 0: nominal only.  Example:
stagesep check --requirements examples/scanner-requirements.toml --samples auto
"""


def _samples(text: str):
    """``auto`` or a whole number >= 0."""
    from ..inputs.parameters import InputError

    if text == "auto":
        return "auto"
    try:
        n = int(text)
    except ValueError:
        n = -1
    if not 0 <= n <= MAX_COUNT:
        shown = text if len(text) <= 24 else f"{text[:12]}...({len(text)} digits)"
        raise InputError("--samples", shown, "must be 'auto' or a whole number in [0, 2^63 - 1]")
    return n


def _cmd_check(args) -> int:
    check_run_options(args)
    vehicle = vehicle_from_args(args)
    requirements = load_requirements(args.requirements)
    samples = _samples(args.samples)
    if samples:
        dispersions = dispersions_of(args, vehicle)
    else:                          # nominal only: the dispersions are read and checked, unused
        vehicle_dispersions(args.dispersions, getattr(args, "vehicle", None), output_units(args))
        dispersions = None
    with executor_for(args) as ex:
        verdict = check(vehicle, requirements, samples=samples, seed=args.seed,
                        dispersions=dispersions, model=args.model, executor=ex,
                        progress=not args.no_progress, rtol=args.rtol,
                        max_samples=args.max_samples, chunk_size=args.chunk_size)
    units = output_units(args)              # --units, else the vehicle file's
    if args.json:
        print(json.dumps(verdict.to_json(units), allow_nan=False))
    else:
        print(verdict.format_table(units))
    return verdict.exit_code()


def register(sub) -> None:
    """Add ``check`` to the sub-command parsers."""
    import argparse

    p = sub.add_parser("check", help="requirements: value, limit, margin, pass/fail "
                                     "(nominal, and a statistical bound with --samples)",
                       epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_vehicle_arguments(p)
    batch_model_help(p)
    p.add_argument("--requirements", metavar="FILE.toml", required=True,
                   help="limits (and statistics) to check")
    p.add_argument("--samples", default="auto", metavar="N|auto",
                   help="Monte Carlo samples: auto (default: sequential until decided), "
                        "N, or 0 (nominal only)")
    p.add_argument("--max-samples", type=int, default=None, metavar="M",
                   help="largest N of --samples auto (default 100000)")
    p.add_argument("--seed", type=int, default=1, metavar="S",
                   help="seed; sample k draws from numpy.random.default_rng([S, k]) (default 1)")
    add_dispersions_option(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_run_options(p)
    p.set_defaults(func=_cmd_check)
