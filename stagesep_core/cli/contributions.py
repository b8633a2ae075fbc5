"""``stagesep contributions``: which dispersion drives each output, and its tail.

Sobol first-order and total indices (SALib, the batch engine as the model) of each
output, and the tail drivers: each input's shift in the worst 1 - p of a Monte Carlo.
"""

from __future__ import annotations

import json

from ..studies.sensitivity import sobol_indices, tail_drivers
from ..studies.montecarlo import monte_carlo
from .errors import NoResult
from .dispersion_flags import add_dispersions_option, dispersions_of
from .common import (add_run_options, add_vehicle_arguments, batch_model_help, check_run_options,
                     executor_for, vehicle_from_args)

__all__ = ["register"]

#: Fewest samples in a tail (``tail_drivers``' default).
MIN_TAIL = 20

_EPILOG = """\
Sobol indices: first order = the share of an output's variance an input explains
alone; total = alone and in interactions (total - first order: interactions).  From
SALib's Saltelli design of N base samples: N (d + 2) runs for d dispersed inputs, each
uniform variate mapped by its dispersion's inverse CDF (the Monte Carlo's own inputs).
Tail drivers: in a Monte Carlo of --tail-samples, the worst 1 - p of each output (at
least 20 samples); each input's tail mean minus its mean, in standard deviations
(azimuths as cos/sin).  Example:
stagesep contributions --vehicle examples/kestrel.toml --samples 1024 --json
"""


def _cmd_contributions(args) -> int:
    from ..inputs.parameters import InputError

    check_run_options(args)
    vehicle = vehicle_from_args(args)
    dispersions = dispersions_of(args, vehicle)        # as check and montecarlo: flags centre them
    if args.tail_samples < 2 * MIN_TAIL:    # else the tail is the whole sample: no shift at all
        raise InputError("--tail-samples", args.tail_samples,
                         f"must be a whole number >= {2 * MIN_TAIL}: the tail is at least "
                         f"{MIN_TAIL} samples and at most half of them")
    if not 0.0 < args.probability < 1.0:                  # before any run; NaN too
        raise InputError("--probability", args.probability,
                         "must be in (0, 1): the tail is the worst 1 - P")
    with executor_for(args) as ex:
        sob = sobol_indices(vehicle, dispersions, samples=args.samples, model=args.model,
                            seed=args.seed, executor=ex, progress=not args.no_progress)
        mc = monte_carlo(args.tail_samples, args.seed, dispersions=dispersions, vehicle=vehicle,
                         model=args.model, executor=ex, progress=not args.no_progress)
    if not sob:                 # never exit 0 with nothing to show
        raise NoResult("no output has Sobol indices (every run failed or no input is dispersed)")
    tails = {k: tail_drivers(mc, k, probability=args.probability, min_tail=MIN_TAIL) for k in sob}
    if args.json:
        doc = {"vehicle": vehicle.name, "model": args.model, "seed": args.seed,
               "sobol": {k: s.to_json() for k, s in sob.items()},
               "tail_drivers": {k: dict(t, drivers=[vars(d) for d in t["drivers"]])
                                for k, t in tails.items()}}
        print(json.dumps(doc, allow_nan=False))
        return 0
    for k, s in sob.items():
        print(s.format_table())
        top = ", ".join(f"{d.input} {d.shift_sigma:+.2f} sigma" for d in tails[k]["drivers"][:3])
        print(f"  tail drivers (worst {tails[k]['tail']} of {tails[k]['completed']}): {top}\n")
    return 0


def register(sub) -> None:
    """Add ``contributions`` to the sub-command parsers."""
    import argparse

    p = sub.add_parser("contributions", help="Sobol indices and tail drivers of each output",
                       epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_vehicle_arguments(p)
    batch_model_help(p)
    p.add_argument("--samples", type=int, default=1024, metavar="N",
                   help="Saltelli base samples, a power of 2 (default 1024)")
    p.add_argument("--tail-samples", type=int, default=4000, metavar="N",
                   help="Monte Carlo samples of the tail drivers (default 4000)")
    p.add_argument("--probability", type=float, default=0.99865, metavar="P",
                   help="the tail is the worst 1 - P (default 0.99865)")
    p.add_argument("--seed", type=int, default=1, metavar="S", help="seed (default 1)")
    add_dispersions_option(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_run_options(p)
    p.set_defaults(func=_cmd_contributions)
