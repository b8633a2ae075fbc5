"""``stagesep run``: one separation, its headline numbers as a table or JSON."""

from __future__ import annotations

import json

from ..atomicio import json_safe
from ..result import HEADLINE_KEYS, HEADLINE_UNITS
from ..simulate import SeparationStalled, simulate
from .common import add_vehicle_arguments, output_units, units_note, vehicle_from_args
from .errors import NoResult

__all__ = ["register", "table"]


#: Headline keys only the exact model gives (the upper stage's angular momentum).
_EXACT_ONLY = ("upper_momentum_pointing_deg", "upper_coning_half_angle_deg")


def _missing_note(summary: dict) -> str:
    """Why the keys shown as ``--`` have no number ('' if every key has one)."""
    missing = [k for k in HEADLINE_KEYS if summary[k] != summary[k]]
    if not missing:
        return ""
    why = []
    if any(k in _EXACT_ONLY for k in missing) and summary["model"] != "exact":
        why.append("pointing needs the exact model")
    if any(k not in _EXACT_ONLY for k in missing):
        why.append("clearance needs the vehicle's aft-end and bore geometry")
    return "  (--: not computed: " + "; ".join(why or ["not given by this model"]) + ")"


def table(summary: dict, vehicle, units: str = "US", note: str = "") -> str:
    """The headline numbers as an aligned text table, in ``units`` ("US" or "SI"); ``note``
    (the flags given and how they were read) under the title."""
    from ..units import headline_unit, headline_value

    lines = [f"stagesep: {vehicle.name}, model {summary['model']}, {units} units",
             *([f"  {note}"] if note else []), ""]
    width = max(len(HEADLINE_UNITS[k][0]) for k in HEADLINE_KEYS)
    for k in HEADLINE_KEYS:
        label = HEADLINE_UNITS[k][0]
        value = headline_value(k, summary[k], units)
        shown = f"{value:>12.4f}" if value == value else f"{'--':>12}"   # NaN: not computed
        lines.append(f"  {label:<{width}}  {shown}  {headline_unit(k, units)}")
    missing = _missing_note(summary)
    if missing:
        lines.append(missing)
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
    run.set_defaults(func=_cmd_run)
