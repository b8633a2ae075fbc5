"""``stagesep run``: one separation, its headline numbers as a table or JSON."""

from __future__ import annotations

import json

from ..atomicio import json_safe
from ..runs.result import HEADLINE_KEYS, HEADLINE_UNITS
from ..runs.simulate import SeparationStalled, simulate
from .common import add_vehicle_arguments, output_units, units_note, vehicle_from_args
from .errors import NoResult
from ..trajectory.state import add_staging_state_option, staged_vehicle

__all__ = ["register", "table"]


def _missing_note(summary: dict, vehicle) -> str:
    """Why the keys shown as ``--`` have no number ('' if every key has one): the outputs
    registry's availability rule for this model and vehicle."""
    from ..models.table import unavailable_outputs

    why = unavailable_outputs(summary["model"], vehicle)
    missing = [k for k in HEADLINE_KEYS if summary[k] != summary[k]]
    reasons = {}
    for k in missing:
        if k in why:
            reasons.setdefault(why[k], []).append(HEADLINE_UNITS[k][0])
    text = [f"{', '.join(labels)}: {reason}" for reason, labels in reasons.items()]
    if "t_recontact_s" in missing and "t_recontact_s" not in why:
        text.append("recontact time: the stages did not close again")
    return ("  (--: " + "; ".join(text) + ")") if text else ""


def table(summary: dict, vehicle, units: str = "US", note: str = "") -> str:
    """The headline numbers as an aligned text table, in ``units`` ("US" or "SI"); ``note``
    (the flags given and how they were read) under the title."""
    from ..inputs.units import headline_unit, headline_value

    lines = [f"stagesep: {vehicle.name}, model {summary['model']}, {units} units",
             *([f"  {note}"] if note else []), ""]
    width = max(len(HEADLINE_UNITS[k][0]) for k in HEADLINE_KEYS)
    for k in HEADLINE_KEYS:
        label = HEADLINE_UNITS[k][0]
        value = headline_value(k, summary[k], units)
        shown = f"{value:>12.4f}" if value == value else f"{'--':>12}"   # NaN: not computed
        lines.append(f"  {label:<{width}}  {shown}  {headline_unit(k, units)}")
    missing = _missing_note(summary, vehicle)
    if missing:
        lines.append(missing)
    if summary.get("t_recontact_s", float("nan")) == summary.get("t_recontact_s"):
        lines.append(f"  RECONTACT: the stages close again at t = {summary['t_recontact_s']:.4f} s "
                     "(relative axial velocity negative before the aft end cleared)")
    return "\n".join(lines)


def _cmd_run(args) -> int:
    vehicle = staged_vehicle(vehicle_from_args(args), args)
    try:
        result = simulate(vehicle, model=args.model)
    except SeparationStalled:
        raise
    except RuntimeError as exc:       # solve_ivp failed, or a phase did not end by t_max
        raise NoResult(str(exc)) from exc
    summary = result.summary()
    code, why = result.trust()           # the one trust rule (summary() blanks such numbers)
    if code:
        raise NoResult(why.removeprefix("no result: "))
    if args.json:
        print(json.dumps(json_safe(summary), indent=None, sort_keys=False, allow_nan=False))
    else:
        print(table(summary, vehicle, output_units(args), units_note(args)))
    return 0


def register(sub) -> None:
    """Add ``run`` to the sub-command parsers."""
    run = sub.add_parser("run", help="simulate one separation and print its headline numbers")
    add_vehicle_arguments(run)
    run.add_argument("--json", action="store_true", help="print one JSON object")
    add_staging_state_option(run)
    run.set_defaults(func=_cmd_run)
