"""Command line: ``stagesep run`` (one case); sweeps and Monte Carlo via :mod:`cli_batch`.

Bad input ends with exit code 2 and one line on stderr naming the parameter;
a separation that stalls (binding) ends with exit code 3.
"""

from __future__ import annotations

import argparse
import json
import sys

from .result import HEADLINE_KEYS, HEADLINE_UNITS
from .simulate import MODELS, SeparationStalled, simulate
from .vehicle import InputError, scanner
from .vehicle_io import load_vehicle

__all__ = ["main", "add_vehicle_arguments", "vehicle_from_args"]

#: flag -> (Vehicle.replace name, help)
VEHICLE_FLAGS = {
    "--q0": ("q0", "initial pitch rate, rad/s"),
    "--r0": ("r0", "initial yaw rate, rad/s"),
    "--spin": ("spin", "spin (roll) rate p0, rad/s"),
    "--shoe-spacing": ("shoe_spacing", "rear-to-front shoe spacing, ft (moves the front shoe and the rail end)"),
    "--phase1-travel": ("phase1_travel", "sliding travel until the front shoes come free, ft"),
    "--mu": ("mu", "shoe/rail friction coefficient"),
    "--dx0": ("dx0", "initial separation velocity, ft/s"),
    "--u1": ("u1", "forward speed of the upper stage, ft/s"),
}


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        self.exit(2, f"stagesep: error: {message}\n")


def add_vehicle_arguments(parser: argparse.ArgumentParser, multi: bool = False) -> None:
    """Add the vehicle/condition flags of ``stagesep run`` to ``parser``.

    With ``multi=True`` values are kept as strings (lists and ranges are parsed
    by the sweep commands).
    """
    num = str if multi else float
    parser.add_argument("--vehicle", metavar="FILE", help="vehicle TOML file (US or SI units)")
    parser.add_argument("--case", type=str if multi else int, default=None,
                        help="Scanner case 1, 2 or 3 (Eq. 63 initial rates; default 1)")
    parser.add_argument("--phase-deg", type=num, default=None,
                        help="instead of --case: phase angle on the Eq. 63 circle, deg")
    for flag, (_, text) in VEHICLE_FLAGS.items():
        parser.add_argument(flag, type=num, default=None, help=text)
    parser.add_argument("--model", default="exact", choices=MODELS if not multi else None,
                        help="exact | longren | corrected (default exact)")


def vehicle_from_args(args):
    """Build the vehicle that the parsed flags describe."""
    changes = {dest: getattr(args, flag[2:].replace("-", "_")) for flag, (dest, _) in VEHICLE_FLAGS.items()}
    changes = {k: v for k, v in changes.items() if v is not None}
    case, phase = args.case, args.phase_deg
    if args.vehicle:
        if case is not None or phase is not None:
            raise InputError("--case", case if case is not None else phase,
                             "cannot be combined with --vehicle (set --q0/--r0 instead)")
        vehicle = load_vehicle(args.vehicle)
        return vehicle.replace(**changes) if changes else vehicle
    if phase is not None:
        return scanner(None, phase_deg=phase, **changes)
    return scanner(1 if case is None else case, **changes)


def _table(summary: dict, vehicle) -> str:
    lines = [f"stagesep: {vehicle.name}, model {summary['model']}", ""]
    width = max(len(HEADLINE_UNITS[k][0]) for k in HEADLINE_KEYS)
    for k in HEADLINE_KEYS:
        label, unit = HEADLINE_UNITS[k]
        lines.append(f"  {label:<{width}}  {summary[k]:>12.4f}  {unit}")
    return "\n".join(lines)


def _cmd_run(args) -> int:
    vehicle = vehicle_from_args(args)
    summary = simulate(vehicle, model=args.model).summary()
    if args.json:
        print(json.dumps(summary, indent=None, sort_keys=False))
    else:
        print(_table(summary, vehicle))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="stagesep", description="Stage-separation dynamics of spin-stabilized rockets (Longren).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="simulate one separation and print its headline numbers")
    add_vehicle_arguments(run)
    run.add_argument("--json", action="store_true", help="print one JSON object")
    run.set_defaults(func=_cmd_run)
    try:
        from . import cli_batch
    except ImportError:  # batch commands not installed in this build
        cli_batch = None
    if cli_batch is not None and hasattr(cli_batch, "register"):
        cli_batch.register(sub, add_vehicle_arguments)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as exc:
        print(f"stagesep: error: {exc}", file=sys.stderr)
        return 2
    except SeparationStalled as exc:
        print(f"stagesep: {exc}", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
