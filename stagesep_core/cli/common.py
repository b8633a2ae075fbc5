"""What the ``stagesep`` commands share: the parser class, the vehicle flags
(help from the parameter registry), their units, their conflicts, output paths, workers.

Units of the flags
------------------
A study has one unit system (:func:`study_units`): ``--units``, else the vehicle file's
``units``, else US.  A plain number given to a vehicle flag is read in that system
(``--shoe-spacing 0.3`` is 0.3 m for an SI vehicle, 0.3 ft for Scanner), and a number may
carry its unit instead (``0.3m``, ``30cm``, ``1ft``, ``4rev/s``, ``240rpm``, ``65m/s``):
the same flag never means two things.  The units a flag accepts are :data:`FLAG_UNITS`.
"""

from __future__ import annotations

import argparse
import math
import os
import re
from collections import Counter
from contextlib import contextmanager

from ..inputs import parameters as reg
from ..inputs import units as _units
from ..atomicio import check_output_path
from ..signals import reset_in_worker
from ..runs.simulate import MODELS
from ..inputs.vehicle import InputError, scanner
from ..inputs.vehicle_io import load_vehicle

__all__ = ["Parser", "VEHICLE_FLAGS", "add_vehicle_arguments", "vehicle_from_args",
           "check_vehicle_flags", "check_model_takes", "check_output_path", "add_run_options", "check_run_options",
           "executor_for", "check_counts", "study_units", "FLAG_QUANTITY", "FLAG_UNITS", "flag_value",
           "flag_values", "flag_help", "units_note",
           "batch_model_help", "output_units", "failure_counts", "MAX_WORKERS"]

#: flag -> registry (and Vehicle.replace) name
VEHICLE_FLAGS = {
    "--q0": "q0", "--r0": "r0", "--spin": "spin", "--shoe-spacing": "shoe_spacing",
    "--phase1-travel": "phase1_travel", "--mu": "mu", "--dx0": "dx0", "--u1": "u1",
}
#: registry name -> quantity of :mod:`stagesep_core.inputs.units` (the unit a plain number is read in)
FLAG_QUANTITY = {"q0": "spin", "r0": "spin", "spin": "spin", "shoe_spacing": "length",
                 "phase1_travel": "length", "mu": "ratio", "dx0": "speed", "u1": "speed"}

_M = 1.0 / _units.factor("length", "SI")       # ft per m
#: Units a flag value may carry, per quantity: suffix -> core units (ft, ft/s, rad/s) per one.
FLAG_UNITS = {
    "length": {"ft": 1.0, "in": 1.0 / 12.0, "m": _M, "cm": 0.01 * _M, "mm": 1e-3 * _M},
    "speed": {"ft/s": 1.0, "m/s": _M},
    "spin": {"rad/s": 1.0, "rev/s": 2.0 * math.pi, "rpm": 2.0 * math.pi / 60.0,
             "deg/s": math.pi / 180.0},
    "ratio": {},
}
#: Units that are a fraction of a study unit: divided (correctly rounded), then converted as
#: that unit is, so "30cm", "0.3m" and an SI study's plain 0.3 are one float.
_FRACTION_OF = {"cm": ("m", 100.0), "mm": ("m", 1000.0), "in": ("ft", 12.0)}
_NUMBER = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:inf|nan))"
                     r"\s*([A-Za-z/]*)\s*$")

#: Most parallel workers a command starts.
MAX_WORKERS = 64


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (exit 2), no usage dump."""

    def error(self, message):
        self.exit(2, f"stagesep: error: {message}\n")


def _dest(flag: str) -> str:
    return flag[2:].replace("-", "_")


def add_vehicle_arguments(parser: argparse.ArgumentParser, multi: bool = False) -> None:
    """Add the vehicle/condition flags of ``stagesep run`` to ``parser``.

    With ``multi=True`` values are kept as strings (lists and ranges are parsed
    by the sweep commands).
    """
    num = str if multi else float
    parser.add_argument("--vehicle", metavar="FILE", help="vehicle TOML file (US or SI units; "
                        "keys in docs/parameters.md)")
    parser.add_argument("--case", type=str if multi else int, default=None,
                        help="Scanner case 1, 2 or 3 (Eq. 63 initial rates; default 1)")
    parser.add_argument("--phase-deg", type=num, default=None,
                        help="instead of --case: phase angle on the Eq. 63 circle, deg")
    for flag, name in VEHICLE_FLAGS.items():
        parser.add_argument(flag, default=None, help=flag_help(name, multi))
    parser.add_argument("--model", default="exact", choices=MODELS if not multi else None,
                        help="exact | longren | corrected (default exact)")
    parser.add_argument("--units", choices=("us", "si"), default=None,
                        help="the study's units: of the flags above (a plain number), the "
                             "printed table and the CSV: us (lb, ft, ft/s) or si (N, m, m/s); "
                             "default: the vehicle file's, else us (JSON keys stay in the core's "
                             "US units)")


def study_units(args) -> str:
    """"US" or "SI", the study's units: ``--units``, else the vehicle file's, else US."""
    if getattr(args, "units", None):
        return args.units.upper()
    return _units.file_system(args.vehicle) if getattr(args, "vehicle", None) else "US"


#: The units of the printed tables and CSV files are the study's.
output_units = study_units


def flag_help(name: str, multi: bool = False) -> str:
    """Help of a vehicle flag: meaning, the unit a plain number is read in, the units it
    may carry, the allowed range in both systems."""
    p = reg.get(name)
    quantity = FLAG_QUANTITY[name]
    us, si = _units.unit(quantity, "US"), _units.unit(quantity, "SI")
    if quantity == "ratio":
        unit = "no unit"
    elif us == si:
        unit = f"{us} (or with a unit: {', '.join(FLAG_UNITS[quantity])})"
    else:
        unit = (f"{us}, {si} in an SI study (or with a unit: "
                f"{', '.join(FLAG_UNITS[quantity])}, e.g. 0.3{si})")
    ranges = p.range_text() if us == si else f"{p.range_text()} = {p.range_text(si=True)}"
    dflt = "not given" if p.default is None else f"{p.default:g}"
    lists = "; a number, list A,B or range START:STOP:N" if multi else ""
    return f"{p.meaning}; {unit}{lists}; allowed {ranges} (Scanner {dflt})"


def _split(flag: str, text, system: str) -> tuple[float, float]:
    """(number as written, core units per unit written) of one flag value."""
    quantity = FLAG_QUANTITY[VEHICLE_FLAGS[flag]]
    m = _NUMBER.match(str(text))
    if m is None:
        raise InputError(flag, text, _value_rule(quantity, system))
    x, suffix = float(m.group(1)), m.group(2)
    if not suffix:
        return x, 1.0 / _units.factor(quantity, system)
    if suffix not in FLAG_UNITS[quantity]:
        raise InputError(flag, text, f"unit {suffix!r} not allowed; "
                         + _value_rule(quantity, system))
    return x, FLAG_UNITS[quantity][suffix]


def flag_value(flag: str, text, system: str) -> tuple[float, bool]:
    """One number of a vehicle flag in the core's unit, and whether it was converted.

    ``text`` is a plain number in the study's units ``system`` or a number with one of
    the flag's :data:`FLAG_UNITS` (``"0.3m"``, ``"4rev/s"``).
    """
    x, f = _split(flag, text, system)
    return _core(flag, text, x, f, system), f != 1.0


def _core(flag: str, text, x: float, f: float, system: str) -> float:
    """``x`` (as written, ``f`` core units per unit written) in core units.  A plain number
    in the study's units is converted as the vehicle file's and the API's numbers are
    (``units.from_display``), so that ``--shoe-spacing 0.3`` and ``shoe_spacing=0.3`` are the
    same float: an ulp apart, two runs differ at the integrator's tolerance."""
    if f == 1.0:
        return x
    quantity, suffix = FLAG_QUANTITY[VEHICLE_FLAGS[flag]], _NUMBER.match(str(text)).group(2)
    if not suffix:
        return _units.from_display(x, quantity, system)
    if suffix in _FRACTION_OF:                          # "30cm" is 0.3 m as if typed so
        suffix, x = _FRACTION_OF[suffix][0], x / _FRACTION_OF[suffix][1]
    if suffix == _units.unit(quantity, "SI"):          # "0.3m" is the SI study's plain 0.3
        return _units.from_display(x, quantity, "SI")
    if suffix == _units.unit(quantity, "US"):
        return x
    return x * f


def _value_rule(quantity: str, system: str) -> str:
    plain = _units.unit(quantity, system)
    if quantity == "ratio":
        return "must be a plain number (no unit)"
    example = {"length": "0.3m", "speed": "20m/s", "spin": "4rev/s"}[quantity]   # its own unit
    return (f"must be a number in the study's units ({plain}, {system}) or a number with "
            f"one of the units {', '.join(FLAG_UNITS[quantity])} (e.g. {example})")


def _check_range(flag: str, text, values, system: str) -> None:
    """A converted flag value outside the registry's range, said in the study's units.
    ``dx0`` = 0 exactly (release from rest) is the vehicle's to accept or refuse, as the
    file's 0 is: accepted when springs or thrust drive the separation."""
    import numpy as np

    p = reg.get(VEHICLE_FLAGS[flag])
    values = np.asarray(values, dtype=float)
    if VEHICLE_FLAGS[flag] == "dx0":
        values = values[values != 0.0]
    if not all(p.contains(values)):
        raise InputError(flag, text, f"must lie in {p.range_text(system == 'SI')}"
                         + ("" if system == "US" else f" = {p.range_text()}"))


def flag_values(flag: str, spec, system: str):
    """A sweep flag (a number, a list A,B or a range START:STOP:N, each number plain in
    the study's units or with a unit) in core units: ``spec`` unchanged when nothing
    needs converting (a US study, no units; the sweep parses it), else an array."""
    import numpy as np

    text = str(spec).strip()
    try:
        return _flag_grid(flag, spec, text, system)
    except InputError as exc:             # name the whole spec the user gave
        if exc.value == text:
            raise
        raise InputError(flag, text, exc.allowed) from None


def _has_unit(text) -> bool:
    m = _NUMBER.match(str(text))
    return bool(m and m.group(2))


def _flag_grid(flag: str, spec, text: str, system: str):
    import numpy as np

    parts = text.split(":")
    if len(parts) == 3 and "," not in text:
        (a, fa), (b, fb) = _split(flag, parts[0], system), _split(flag, parts[1], system)
        if fa == fb == 1.0 and not (_has_unit(parts[0]) or _has_unit(parts[1])):
            return spec                   # plain numbers in the core's units: as given
        from ..studies.sweeps import parse_values

        # the range is spaced in the unit of START (round values in the CSV), then converted
        grid = parse_values(flag, f"{a!r}:{b * fb / fa!r}:{parts[2]}") * fa
    elif ":" not in text and all(x.strip() for x in text.split(",")):
        items = text.split(",")
        pairs = [_split(flag, x, system) for x in items]
        if all(f == 1.0 for _, f in pairs) and not any(map(_has_unit, items)):
            return spec
        grid = np.array([_core(flag, t, x, f, system) for t, (x, f) in zip(items, pairs)],
                        dtype=float)
    else:
        return spec                       # malformed: the sweep's own parser says what is wrong
    _check_range(flag, spec, grid, system)
    return grid


def units_note(args) -> str:
    """One line naming the vehicle flags given and the values they were read as
    ('' if none): ``"flags (SI units): --shoe-spacing 0.3 = 0.3 m"``."""
    system = study_units(args)
    given = []
    for flag, name in VEHICLE_FLAGS.items():
        text = getattr(args, _dest(flag), None)
        if text is None:
            continue
        quantity = FLAG_QUANTITY[name]
        unit = "" if quantity == "ratio" else " " + _units.unit(quantity, system)
        text = str(text).strip()
        if "," in text or ":" in text:     # a sweep's list or range: its unit, not its values
            given.append(f"{flag} {text}" + (f" (plain numbers in{unit})" if unit else ""))
            continue
        value, _ = flag_value(flag, text, system)
        shown = _units.to_display(value, quantity, system)
        given.append(f"{flag} {text} = {shown:.6g}{unit}")
    return f"flags ({system} units): " + "; ".join(given) if given else ""


def check_vehicle_flags(args) -> None:
    """Refuse empty or conflicting vehicle flags, the same way in every command."""
    given = {f: getattr(args, _dest(f), None) for f in ("--vehicle", "--case", "--phase-deg")}
    if given["--vehicle"] is not None and not str(given["--vehicle"]).strip():
        raise InputError("--vehicle", given["--vehicle"], "must be a file name (got an empty string)")
    if given["--vehicle"] is not None:
        for flag in ("--case", "--phase-deg"):
            if given[flag] is not None:
                raise InputError(flag, given[flag],
                                 "cannot be combined with --vehicle (set --q0/--r0 instead)")
    if given["--case"] is not None and given["--phase-deg"] is not None:
        raise InputError("--case", given["--case"], "cannot be combined with --phase-deg")
    for flag in ("--case", "--phase-deg", *VEHICLE_FLAGS):
        value = getattr(args, _dest(flag), None)
        if isinstance(value, str) and not value.strip():
            raise InputError(flag, value, "must not be empty")


def vehicle_from_args(args):
    """Build the vehicle that the parsed (single-valued) flags describe."""
    check_vehicle_flags(args)
    system = study_units(args)
    changes = {}
    for flag, name in VEHICLE_FLAGS.items():
        text = getattr(args, _dest(flag))
        if text is None:
            continue
        value, converted = flag_value(flag, text, system)
        if converted:                     # out of range: said in the units the user gave
            _check_range(flag, text, [value], system)
        changes[name] = value
    if args.vehicle is not None:
        vehicle = load_vehicle(args.vehicle)
        vehicle = vehicle.replace(**changes) if changes else vehicle
    elif args.phase_deg is not None:
        vehicle = scanner(None, phase_deg=args.phase_deg, **changes)
    else:
        vehicle = scanner(1 if args.case is None else args.case, **changes)
    check_model_takes(vehicle, getattr(args, "model", None))
    return vehicle


def check_model_takes(vehicle, model) -> None:
    """Refuse a model that cannot take ``vehicle`` before any sampling, the same way in
    every command (``run`` gets this InputError from the model itself): a reduced model
    and a separation system or the exact model's mass properties.  A sweep or Monte Carlo
    would otherwise give every row "invalid input" and exit 0."""
    from ..models.params import check_reduced, params_from_vehicle
    from ..runs.model_scope import REDUCED_MODELS

    if model in REDUCED_MODELS:
        check_reduced(params_from_vehicle(vehicle), model)


def batch_model_help(p) -> None:
    """The sweep commands run exact and corrected on the batch engine; say so in --help."""
    for action in p._actions:
        if action.dest == "model":
            action.help = ("exact | longren | corrected (default exact; exact and corrected on "
                           "the compiled batch engine, longren case by case)")


def add_run_options(p) -> None:
    """Workers, executor, chunking, progress and tolerance flags of sweep/montecarlo."""
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help=f"parallel workers, 1-{MAX_WORKERS} (default: the number of CPUs; 1 = serial)")
    p.add_argument("--executor", choices=("thread", "process"), default="thread",
                   help="thread (default; the batch engine releases the GIL) or process")
    p.add_argument("--chunk-size", type=int, default=None, metavar="N",
                   help="cases per chunk handed to a worker")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bar (by default one appears on stderr after 1.5 s)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="send the chunks to a dask distributed cluster (tcp://host:8786; "
                        "the optional extra stagesep[dask]); same samples and results")
    p.add_argument("--rtol", type=float, default=None, metavar="X",
                   help="integrator relative tolerance, in [1e-14, 1e-3] (default on the batch "
                        "engine: 1e-8 exact, 1e-7 corrected; the one-case path uses 1e-10)")


def check_run_options(args) -> None:
    """Check --workers, --chunk-size and --rtol before any work (naming the flag)."""
    from ..inputs.parameters import check_tolerances
    from ..runs.runner import MAX_CHUNK

    _workers(args.workers)
    check_counts(args)
    if args.chunk_size is not None and not 1 <= args.chunk_size <= MAX_CHUNK:
        raise InputError("--chunk-size", args.chunk_size,
                         f"must be a whole number in [1, {MAX_CHUNK:,}]")
    check_tolerances(args.rtol, None, names=("--rtol", "--atol"))


#: Largest --samples / --seed: numpy's seeds and counts are 64-bit.
MAX_COUNT = 2 ** 63 - 1


def check_counts(args, flags=("--samples", "--seed")) -> None:
    """Refuse a negative or 64-bit-overflowing ``--samples``/``--seed`` (a 400-digit
    number once ended as "internal error: OverflowError")."""
    for flag in flags:
        value = getattr(args, _dest(flag), None)
        if isinstance(value, str):          # check's --samples may be "auto" (checked there)
            continue
        if value is not None and not 0 <= value <= MAX_COUNT:
            text = str(value)
            shown = text if len(text) <= 24 else f"{text[:12]}...({len(text)} digits)"
            raise InputError(flag, shown, f"must be a whole number in [0, 2^63 - 1]")


def _workers(value) -> int:
    if value is None:
        return os.cpu_count() or 1
    if not 1 <= value <= MAX_WORKERS:
        raise InputError("--workers", value, f"must be a whole number in [1, {MAX_WORKERS}]")
    return value




@contextmanager
def executor_for(args):
    """The executor of ``--workers``/``--executor`` (None for one worker), or of a dask
    cluster's ``--scheduler``, shut down after."""
    if getattr(args, "scheduler", None) is not None and not args.scheduler.strip():
        raise InputError("--scheduler", args.scheduler, "must be an address, e.g. tcp://host:8786")
    if getattr(args, "scheduler", None):
        with _cluster(args.scheduler) as ex:
            yield ex
        return
    workers = _workers(args.workers)
    if workers <= 1:
        yield None
        return
    if args.executor == "process":
        from concurrent.futures import ProcessPoolExecutor

        ex = ProcessPoolExecutor(workers, initializer=reset_in_worker)
    else:
        from concurrent.futures import ThreadPoolExecutor

        ex = ThreadPoolExecutor(workers)
    try:
        yield ex
    except BaseException:
        ex.shutdown(wait=False, cancel_futures=True)
        # worker processes busy with a chunk would run on (holding the caller's pipes)
        # after we exit: end them (the executor keeps them in `_processes`)
        for proc in list((getattr(ex, "_processes", None) or {}).values()):
            proc.terminate()
        raise
    else:
        ex.shutdown()


#: Seconds to wait for a dask scheduler to answer before ``--scheduler`` is bad input.
SCHEDULER_TIMEOUT_S = 10


@contextmanager
def _cluster(address: str):
    """A dask ``distributed.Client`` of ``--scheduler`` as an Executor."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler", address, "needs dask distributed: pip install "
                         "'stagesep[dask]'") from None
    try:
        client = Client(address, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, TimeoutError) as exc:
        raise InputError("--scheduler", address, f"no dask scheduler there ({exc})") from None
    try:
        yield client.get_executor()
    finally:
        client.close()


def failure_counts(table) -> str:
    """``"3 x reason; 1 x reason"`` over the rows without numbers ('' if none)."""
    def kind(text):     # "invalid input: upper.mass = -1: ..." -> "invalid input: upper.mass"
        return text.split(" = ")[0] if text.startswith("invalid input:") else text

    counts = Counter(kind(table.status_text(i)) for i in (table.status != 0).nonzero()[0])
    return "; ".join(f"{n} x {text}" for text, n in counts.most_common(4)) + (
        f"; ... ({len(counts) - 4} more reasons)" if len(counts) > 4 else "")
