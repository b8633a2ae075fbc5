"""``stagesep run``: one separation, its headline numbers as a table or JSON."""

from __future__ import annotations

import json

from ..result import HEADLINE_KEYS, HEADLINE_UNITS
from ..simulate import SeparationStalled, simulate
from ..sweeps import untrusted
from .common import add_vehicle_arguments, output_units, vehicle_from_args
from .errors import NoResult

__all__ = ["register", "table"]


def table(summary: dict, vehicle, units: str = "US") -> str:
    """The headline numbers as an aligned text table, in ``units`` ("US" or "SI")."""
    from ..units import headline_unit, headline_value

    lines = [f"stagesep: {vehicle.name}, model {summary['model']}, {units} units", ""]
    width = max(len(HEADLINE_UNITS[k][0]) for k in HEADLINE_KEYS)
    for k in HEADLINE_KEYS:
        label = HEADLINE_UNITS[k][0]
        value = headline_value(k, summary[k], units)
        shown = f"{value:>12.4f}" if value == value else f"{'--':>12}"   # NaN: not computed
        lines.append(f"  {label:<{width}}  {shown}  {headline_unit(k, units)}")
    if any(summary[k] != summary[k] for k in HEADLINE_KEYS):
        rc = summary.get("t_recontact_s", 0.0)
        lines.append("  (--: not computed: pointing needs the exact model, clearance the vehicle's "
                     "aft-end and bore geometry" + ("; recontact time: the stages did not close "
                                                    "again)" if rc != rc else ")"))
    if summary.get("t_recontact_s", float("nan")) == summary.get("t_recontact_s"):  # issue 16
        lines.append(f"  RECONTACT: the stages close again at t = {summary['t_recontact_s']:.4f} s "
                     "(relative axial velocity negative before the aft end cleared)")
    return "\n".join(lines)


def _cmd_run(args) -> int:
    vehicle = vehicle_from_args(args)
    try:
        result = simulate(vehicle, model=args.model)
    except SeparationStalled:
        raise
    except RuntimeError as exc:       # solve_ivp failed, or a phase did not end by t_max
        raise NoResult(str(exc)) from exc
    summary = result.summary()
    code, why = untrusted(result, summary)
    if code:
        raise NoResult(why.removeprefix("no result: "))
    if args.json:
        clean = {k: (None if isinstance(v, float) and v != v else v) for k, v in summary.items()}
        print(json.dumps(clean, indent=None, sort_keys=False, allow_nan=False))   # NaN -> null
    else:
        print(table(summary, vehicle, output_units(args)))
    return 0


def register(sub) -> None:
    """Add ``run`` to the sub-command parsers."""
    run = sub.add_parser("run", help="simulate one separation and print its headline numbers")
    add_vehicle_arguments(run)
    run.add_argument("--json", action="store_true", help="print one JSON object")
    run.set_defaults(func=_cmd_run)
