"""``stagesep sweep``: a grid of separations -> CSV (one row per case)."""

from __future__ import annotations

import argparse
import sys

from ..atomicio import check_distinct
from ..studies.sweeps import sweep
from ..inputs.vehicle import InputError, scanner
from ..inputs.vehicle_io import load_vehicle
from .common import (VEHICLE_FLAGS, output_units, add_run_options, add_vehicle_arguments,
                     check_model_takes, check_output_path, check_run_options, check_vehicle_flags, executor_for,
                     failure_counts, batch_model_help, flag_values, study_units, units_note)

__all__ = ["register", "MULTI_FLAGS", "SCALAR_FLAGS"]

#: Flags of ``stagesep run`` that a sweep accepts as lists/ranges.
MULTI_FLAGS = ("case", "spin", "shoe_spacing", "phase1_travel", "mu")
#: Flags of ``stagesep run`` that stay single numbers in a sweep.
SCALAR_FLAGS = ("q0", "r0", "dx0", "u1", "phase_deg")

_EPILOG = """\
Lists and ranges: --case, --spin, --shoe-spacing, --phase1-travel and --mu take
a number, a comma list (2.541,5.082) or a range START:STOP:N (N points, both
ends included); the sweep runs the full grid, rows in C order over
(case, spin, shoe spacing, phase-1 travel, mu).  Values must lie in the ranges
of docs/parameters.md.  A row without numbers says why in its status column.
Units: a plain number is in the study's units (--units, else the vehicle file's,
else US: ft, ft/s; SI: m, m/s; spin rad/s in both); a number may carry its unit
instead: 0.3m, 30cm, 1ft, 4rev/s, 240rpm (a range: 0.2m:0.6m:21).  The CSV is
in the same units.
Example: stagesep sweep --spin 20:40:100 --shoe-spacing 2:6:100 --out map.csv
Example: stagesep sweep --vehicle examples/kestrel.toml --shoe-spacing 0.2:0.6:21
"""


def _flag(dest):
    return "--" + dest.replace("_", "-")


def _single(args, dest):
    """A scalar flag of a multi parser (kept as str): one number, or None."""
    text = getattr(args, dest, None)
    if text is None:
        return None
    if "," in text or ":" in text:
        raise InputError(_flag(dest), text, "must be one number (lists and ranges only for "
                         "--case, --spin, --shoe-spacing, --phase1-travel, --mu)")
    if _flag(dest) in VEHICLE_FLAGS:
        value = flag_values(_flag(dest), text, study_units(args))
        return float(value[0]) if not isinstance(value, str) else float(value)
    try:
        return float(text)
    except ValueError:
        raise InputError(_flag(dest), text, "must be one number") from None


def _cmd_sweep(args) -> int:
    # Everything that can be checked is checked before the computation starts.
    if args.out is not None:
        check_output_path(args.out, "--out")
        check_distinct({"--out": args.out}, {"--vehicle": args.vehicle})
    check_vehicle_flags(args)
    check_run_options(args)
    vehicle = None if args.vehicle is None else load_vehicle(args.vehicle)
    check_model_takes(vehicle if vehicle is not None else scanner(1), args.model)
    system = study_units(args)
    multi = {k: getattr(args, k) for k in MULTI_FLAGS}
    for k, spec in multi.items():
        if spec is not None and _flag(k) in VEHICLE_FLAGS:
            multi[k] = flag_values(_flag(k), spec, system)   # in the study's units, or as given
    fixed = {k: _single(args, k) for k in SCALAR_FLAGS}
    with executor_for(args) as ex:
        res = sweep(vehicle, model=args.model, executor=ex, chunk_size=args.chunk_size,
                    progress=not args.no_progress, rtol=args.rtol, **multi, **fixed)
    if args.out is None:
        res.to_csv(sys.stdout, units=output_units(args))
        return 0
    res.to_csv(args.out, units=output_units(args))
    msg = f"stagesep sweep: {len(res)} cases ({' x '.join(map(str, res.shape))}) -> {args.out}"
    note = units_note(args)
    msg += f" ({output_units(args)} units)" + (f"; {note}" if note else "")
    n_bad = int((res.status != 0).sum())
    if n_bad:
        msg += f"; {n_bad} without numbers: {failure_counts(res)}"
    print(msg, file=sys.stderr)
    return 0


def register(sub) -> None:
    """Add ``sweep`` to the sub-command parsers."""
    sw = sub.add_parser("sweep", help="run a grid of separations (lists/ranges of parameters) -> CSV",
                        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_vehicle_arguments(sw, multi=True)
    batch_model_help(sw)
    sw.add_argument("--out", metavar="FILE.csv", help="write the table here (default: stdout); "
                    "written atomically: complete or not at all")
    add_run_options(sw)
    sw.set_defaults(func=_cmd_sweep)
