"""``stagesep vehicle``: write a commented vehicle-file template, or check a file."""

from __future__ import annotations

import sys

from ..atomicio import atomic_open, check_output_path
from ..inputs.vehicle_io import check_file, load_vehicle, template
from ..inputs.parameters import InputError

__all__ = ["register"]


def _cmd_vehicle(args) -> int:
    if args.template:
        args.units = args.units or "us"
        text = template(args.units)
        if args.out is not None:
            check_output_path(args.out, "--out")
            with atomic_open(args.out, "w") as fh:
                fh.write(text)
            print(f"stagesep vehicle: template ({args.units.upper()} units) -> {args.out}",
                  file=sys.stderr)
        else:
            sys.stdout.write(text)
        return 0
    for flag, value in (("--out", args.out), ("--units", args.units)):
        if value is not None:           # --check reads the file's own units, writes nothing
            raise InputError(flag, value, "is for --template, not --check")
    problems = check_file(args.check)
    if problems:
        for line in problems:
            print(f"{args.check}: {line}", file=sys.stderr)
        raise InputError("--check", args.check, f"{len(problems)} problem"
                         f"{'s' if len(problems) > 1 else ''} (listed above)")
    load_vehicle(args.check)        # plausibility warnings, one line each (cli.main)
    # its [dispersions] (or <stem>-dispersions.toml beside it) as every command reads them:
    # a broken table passed --check and failed the first montecarlo
    from ..inputs.units import file_system
    from ..studies.sampling import vehicle_dispersions

    vehicle_dispersions(None, args.check, file_system(args.check))
    print(f"{args.check}: ok")
    return 0


def register(sub) -> None:
    """Add ``vehicle`` to the sub-command parsers."""
    p = sub.add_parser("vehicle", help="write a commented vehicle-file template, or check a file")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--template", action="store_true",
                      help="print (or --out) a commented template with Scanner's values")
    what.add_argument("--check", metavar="FILE.toml",
                      help="check a vehicle file: one line per problem on stderr, exit 2 if any")
    p.add_argument("--units", choices=("us", "si"), default=None,
                   help="units of the template (default us)")
    p.add_argument("--out", metavar="FILE.toml", help="write the template here")
    p.set_defaults(func=_cmd_vehicle)
