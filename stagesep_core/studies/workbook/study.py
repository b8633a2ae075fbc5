"""The study a workbook notebook runs: its vehicle, its overrides, checked parameters.

Every notebook declares its parameters in one typed, commented ``parameters``
cell and calls, in the next cell::

    from stagesep_core import study
    S = study.setup(globals())

:func:`setup` checks every parameter (unknown names injected by papermill,
wrong types, bad values: one :class:`ParameterError` naming the parameter,
its value and what is allowed), loads the study's vehicle (``vehicle`` = path
of a TOML file, None = the paper's Scanner), applies the overrides (``spin``,
``shoe_spacing``, ``phase1_travel``, ``mu``, ``q0``, ``r0``, given in the
study's units) and returns a :class:`Study`.

No physics here: the vehicle comes from :mod:`stagesep_core.inputs.vehicle` /
:mod:`stagesep_core.inputs.vehicle_io`, values are only checked and converted.
"""

from __future__ import annotations

import ast
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...inputs import units as _units
from ...runs.simulate import MODELS
from ...inputs.vehicle import DEFAULT_PHASE1_TRAVEL_FT, SCANNER_CASES, InputError, Vehicle, scanner
from ...inputs.vehicle_io import load_vehicle

__all__ = ["ParameterError", "Study", "setup", "check_parameters", "load_study", "find_file",
           "best_in_scan", "RULES", "OVERRIDES"]

ROOT = Path(__file__).resolve().parents[3]   # the repository (stagesep_core/studies/workbook/)

#: Vehicle overrides a notebook may take: name -> quantity (of :mod:`units`).
OVERRIDES = {"spin": "spin", "shoe_spacing": "length", "phase1_travel": "length",
             "mu": "ratio", "q0": "spin", "r0": "spin"}


class ParameterError(InputError):
    """A notebook parameter that is unknown, of the wrong type or out of range.

    In a notebook it prints as one line (no traceback): the parameter, the
    value and what is allowed.
    """

    def _render_traceback_(self):  # IPython: show this instead of a traceback
        return [f"ParameterError: {self}"]


# ---------------------------------------------------------------------------
# rules of the notebook parameters (shared by all notebooks, by name)
# ---------------------------------------------------------------------------
def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _pair(lo_ok):
    return lambda v: (len(v) == 2 and all(_is_number(x) for x in v) and lo_ok(v[0])
                      and v[0] < v[1])


def _models(v) -> bool:
    return bool(v) and all(m in MODELS for m in v) and len(set(v)) == len(v)


_CASES = "Scanner cases 1, 2, 3"
_MODEL_TEXT = ", ".join(f'"{m}"' for m in MODELS)


@dataclass(frozen=True)
class Rule:
    """What a parameter allows: ``ok(value)`` on a value of the declared type."""

    allowed: str
    ok: object = None
    nullable: bool = False


#: name -> Rule.  Overrides (spin, ...) are range-checked by the vehicle itself.
RULES = {
    "vehicle": Rule("the path of a vehicle TOML file (see docs/vehicle-file.md), or None for "
                    "the paper's Scanner", lambda v: bool(v.strip()), True),
    "units": Rule('"US" or "SI", or None for the vehicle file\'s own units',
                  lambda v: v in _units.SYSTEMS, True),
    "cases": Rule(f"a non-empty list of {_CASES} without repeats, or None (Scanner: all "
                  "three; a vehicle file: its own initial rates)",
                  lambda v: bool(v) and all(isinstance(c, int) and not isinstance(c, bool)
                                            and c in SCANNER_CASES for c in v)
                  and len(set(v)) == len(v), True),
    "case": Rule(f"one of {_CASES}, or None (Scanner: case 1; a vehicle file: its own "
                 "initial rates)", lambda v: v in SCANNER_CASES, True),
    "force_case": Rule("one of the study's cases, or None for the first",
                       lambda v: v in SCANNER_CASES, True),
    "model": Rule(f"one of {_MODEL_TEXT}", lambda v: v in MODELS),
    "detail_model": Rule(f"one of {_MODEL_TEXT}", lambda v: v in MODELS),
    "compare_model": Rule(f'"" (none) or one of {_MODEL_TEXT}', lambda v: v in ("",) + MODELS),
    "models": Rule(f"a non-empty list of {_MODEL_TEXT} without repeats", _models),
    "fit_models": Rule(f"a non-empty list of {_MODEL_TEXT} without repeats", _models),
    "spin": Rule("a number > 0 (rad/s), or None for the vehicle's own", None, True),
    "shoe_spacing": Rule("a number > 0 (ft, m for an SI study), or None for the vehicle's own",
                         None, True),
    "phase1_travel": Rule("a number >= 0 (ft, m for an SI study), or None for the vehicle's "
                          "own", None, True),
    "mu": Rule("a number in [0, 2], or None for the vehicle's own", None, True),
    "q0": Rule("a number (rad/s), or None for the vehicle's own", None, True),
    "r0": Rule("a number (rad/s), or None for the vehicle's own", None, True),
    "free_flight_time": Rule("a number in [0, 2] (s)", lambda v: 0.0 <= v <= 2.0),
    "spacing_range": Rule("[min, max] with 0 < min < max <= 10 (multiples of the vehicle's "
                          "shoe spacing)", lambda v: _pair(lambda lo: lo > 0)(v) and v[1] <= 10),
    "spin_range": Rule("[min, max] with 0 < min < max (rad/s), or None for 2/3 to 4/3 of the "
                       "vehicle's spin", _pair(lambda lo: lo > 0), True),
    "travel_range": Rule("[min, max] with 0 <= min < max (multiples of the shoe spacing)",
                         _pair(lambda lo: lo >= 0)),
    "fit_travel_range": Rule("[min, max] with 0 < min < max <= 20 (ft)",
                             lambda v: _pair(lambda lo: lo > 0)(v) and v[1] <= 20),
    "u1_factors": Rule("a non-empty list of numbers in [0, 10] (multiples of the vehicle's u1)",
                       lambda v: bool(v) and all(_is_number(x) and 0 <= x <= 10 for x in v)),
    "u1_exact_factors": Rule("a non-empty list of numbers in [0, 10] (multiples of the "
                             "vehicle's u1)",
                             lambda v: bool(v) and all(_is_number(x) and 0 <= x <= 10 for x in v)),
    "interactive": Rule("True or False"),
    "requirements": Rule("the path of a requirements TOML file (docs/verdicts.md), or None: "
                         "Scanner's examples/scanner-requirements.toml, or <vehicle>-requirements"
                         ".toml beside a vehicle file", lambda v: bool(v.strip()), True),
    "samples": Rule("a whole number from 20 to 200000 (Monte Carlo samples)",
                    lambda v: 20 <= v <= 200_000),
    "tuning_samples": Rule("a whole number from 20 to 100000 (samples per spacing)",
                           lambda v: 20 <= v <= 100_000),
    "seed": Rule("a whole number >= 0", lambda v: v >= 0),
    "tuning_range": Rule("[min, max] with 0 < min < max <= 10 (multiples of the vehicle's "
                         "shoe spacing)", lambda v: _pair(lambda lo: lo > 0)(v) and v[1] <= 10),
}
for _n in ("n_spacing", "n_spin", "n_tuning", "n_spin_scan", "n_travel", "n_fit_travel"):
    RULES[_n] = Rule("a whole number from 3 to 400", lambda v: 3 <= v <= 400)
RULES["n_circle"] = Rule("a whole number from 4 to 720", lambda v: 4 <= v <= 720)

_TYPES = {bool: "True or False", int: "a whole number", float: "a number", str: "a string",
          list: "a list"}
#: Names IPython puts into every namespace (never parameters).
_IPYTHON_NAMES = {"In", "Out", "get_ipython", "exit", "quit", "open"}


def _type_ok(value, typ) -> bool:
    if typ is float:
        return _is_number(value)
    if typ is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, typ)


def _check_one(name: str, value, typ) -> None:
    rule = RULES.get(name)
    if rule is None:
        raise ParameterError(name, value, "declared in the notebook but has no rule in "
                             "stagesep_core.studies.workbook.study.RULES (add one)")
    if value is None:
        if not rule.nullable:
            raise ParameterError(name, value, f"must be {rule.allowed}")
        return
    if typ in _TYPES and not _type_ok(value, typ):
        raise ParameterError(name, value, f"must be {_TYPES[typ]}: {rule.allowed}")
    if rule.ok is not None and not rule.ok(value):
        raise ParameterError(name, value, f"must be {rule.allowed}")


def injected_names(ns: dict) -> list[str]:
    """Names assigned by papermill's injected-parameters cell (a cell whose source
    starts with the line ``# Parameters``), read from IPython's input history."""
    names: list[str] = []
    for src in ns.get("In", []) or []:
        if isinstance(src, str) and src.split("\n", 1)[0].strip() == "# Parameters":
            try:
                tree = ast.parse(src)
            except SyntaxError:
                continue
            names = [t.id for node in tree.body if isinstance(node, ast.Assign)
                     for t in node.targets if isinstance(t, ast.Name)]
    return names


def check_parameters(ns: dict) -> dict:
    """Check the notebook's parameters in its namespace ``ns``; their values by name.

    The declared parameters are the annotated names of the ``parameters`` cell
    (``ns["__annotations__"]``); papermill's injected cell may only assign
    those.  Raises :class:`ParameterError` for the first problem found.
    """
    declared = dict(ns.get("__annotations__", {}))
    if not declared:
        raise ParameterError("parameters", None, "the notebook declares no typed parameters")
    for name in injected_names(ns):
        if name not in declared:
            raise ParameterError(name, ns.get(name), "unknown parameter of this notebook; "
                                 f"allowed: {', '.join(declared)}")
    values = {}
    for name, typ in declared.items():
        _check_one(name, ns.get(name), typ)
        values[name] = ns.get(name)
    return values


# ---------------------------------------------------------------------------
# the study's vehicle
# ---------------------------------------------------------------------------
def shown_path(path) -> str:
    """The path as the report shows it: relative to the project, else the file name."""
    return _shown_path(Path(path))


def _shown_path(path: Path) -> str:
    """The path as the report shows it: relative to the project, else the file name."""
    try:
        return path.resolve().relative_to(ROOT).as_posix()
    except ValueError:
        return path.name


@dataclass(frozen=True)
class Study:
    """The vehicle (one or more initial-rate cases) a notebook studies.

    Attributes
    ----------
    name : str
        ``"Scanner"`` or the vehicle file's ``name``.
    is_scanner : bool
        The built-in Scanner preset (vehicle None).
    is_paper : bool
        Scanner as the paper gives it (no override except the rail travel and
        the cases): only then are the paper's stated results comparable.
    units : {"US", "SI"}
        Units of tables, labels and override values.
    source : str
        Where the vehicle comes from (``"Table 1 of the paper"`` or the file).
    cases : dict
        Label (``"case 1"``, or the vehicle's name) -> :class:`Vehicle`.
    overrides : dict
        The overrides given, in the study's units.
    """

    name: str
    is_scanner: bool
    is_paper: bool
    units: str
    source: str
    cases: dict
    overrides: dict = field(default_factory=dict)

    @property
    def labels(self) -> list[str]:
        return list(self.cases)

    @property
    def base(self) -> Vehicle:
        """The first case's vehicle."""
        return next(iter(self.cases.values()))

    @property
    def what(self) -> str:
        """The study and its first case for a caption, no name twice: ``"Scanner, case 1"``,
        ``"Kestrel"`` (a vehicle file's one case is labelled with its name)."""
        first = self.labels[0]
        return self.name if first == self.name else f"{self.name}, {first}"

    def unit(self, quantity: str) -> str:
        """Unit of a quantity in the study's units (plain text)."""
        return _units.unit(quantity, self.units)

    def show(self, value, quantity: str):
        """A core value (or array) in the study's units."""
        return _units.to_display(value, quantity, self.units)

    def fmt(self, value, quantity: str, spec: str = ".3g") -> str:
        """``"0.774 m"``: a core value in the study's units with its unit."""
        u = self.unit(quantity)
        return f"{format(self.show(value, quantity), spec)} {u}".replace("^2", "²")

    def label(self, case_label: str, model: str | None = None) -> str:
        """Legend/column label naming the case and the model."""
        return f"{case_label}, {model}" if model else case_label


def _apply_overrides(v: Vehicle, given: dict, system: str) -> Vehicle:
    changes = {k: _units.from_display(float(x), OVERRIDES[k], system) for k, x in given.items()}
    try:
        return v.replace(**changes) if changes else v
    except InputError as exc:
        shown = given.get(exc.parameter, exc.value)
        raise ParameterError(exc.parameter, shown, exc.allowed) from None


def find_file(vehicle) -> Path:
    """The file a ``vehicle`` (or ``requirements``) parameter names: absolute, else the first that exists of the
    path relative to the current folder (a notebook kernel's is notebooks/), to the
    repository root (the README's ``examples/kestrel.toml``) and to notebooks/; else the
    path as given (the caller says it is not found)."""
    path = Path(str(vehicle)).expanduser()
    if path.is_absolute():
        return path
    for candidate in (path, ROOT / path, ROOT / "notebooks" / path):
        if candidate.is_file():
            return candidate
    return path


def load_study(vehicle=None, *, units=None, cases=None, **overrides) -> Study:
    """The :class:`Study` of a vehicle file (None: Scanner) with overrides.

    ``overrides`` are :data:`OVERRIDES` names in the study's units (None = the
    vehicle's own).  ``cases`` (Scanner only) selects Eq. (63) cases; a vehicle
    file brings its own initial rates.
    """
    given = {k: v for k, v in overrides.items() if v is not None}
    bad = sorted(set(given) - set(OVERRIDES))
    if bad:
        raise ParameterError(bad[0], given[bad[0]], f"not an override; allowed: {', '.join(OVERRIDES)}")
    if vehicle is None:
        system = units or "US"
        rates_given = "q0" in given or "r0" in given
        if rates_given and cases is not None:
            raise ParameterError("cases", cases, "must be None when q0 or r0 is given "
                                 "(one study with those initial rates)")
        picked = [1] if rates_given else (cases or list(SCANNER_CASES))
        vs = {}
        for c in picked:
            v = scanner(c, phase1_travel=DEFAULT_PHASE1_TRAVEL_FT)
            vs["given rates" if rates_given else f"case {c}"] = _apply_overrides(v, given, system)
        physical = set(given) - {"phase1_travel"}
        return Study("Scanner", True, not physical, system, "Table 1 of the paper", vs, given)
    path = find_file(vehicle)
    if cases is not None:
        raise ParameterError("cases", cases, "must be None with a vehicle file (it gives its own "
                             "initial rates; set q0, r0 to change them)")
    if not path.is_file():
        raise ParameterError("vehicle", str(vehicle), "file not found (a path relative to "
                             "the current folder, the repository root or notebooks/, or "
                             "absolute)")
    system = units or _units.file_system(path)   # a bad file: load_vehicle says why
    try:
        v = load_vehicle(path)
    except InputError as exc:
        raise ParameterError(f"vehicle file {_shown_path(path)}: {exc.parameter}", exc.value,
                             exc.allowed) from None
    v = _apply_overrides(v, given, system)
    return Study(v.name, False, False, system, _shown_path(path), {v.name: v}, given)


def setup(ns: dict) -> Study:
    """Check a notebook's parameters (``globals()``) and return its :class:`Study`."""
    p = check_parameters(ns)
    cases = p.get("cases")
    if p.get("case") is not None:
        cases = [p["case"]]
    study = load_study(p.get("vehicle"), units=p.get("units"), cases=cases,
                       **{k: p.get(k) for k in OVERRIDES if k in p})
    fc = p.get("force_case")
    if fc is not None and f"case {fc}" not in study.cases:
        raise ParameterError("force_case", fc, f"must be one of the study's cases "
                             f"({', '.join(study.labels)}), or None")
    return study


# ---------------------------------------------------------------------------
# reading scans
# ---------------------------------------------------------------------------
def best_in_scan(x, y, *, where=None, table=None) -> dict:
    """The smallest ``y`` of a scan over ``x`` and whether it lies on the scan's edge.

    A minimum at the first or last point (of the points allowed by ``where``)
    is a boundary result: the scan does not bracket an optimum.  ``table``: the
    scan's result table, whose first row's status says why no point has a number.

    Returns ``{"index", "x", "y", "boundary"}``.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    allowed = np.isfinite(y) if where is None else (np.asarray(where, bool) & np.isfinite(y))
    idx = np.flatnonzero(allowed)
    if idx.size == 0:
        why = "" if table is None or not len(table) else f": {table.status_text(0)}"
        raise ValueError(f"no finite point in the scan{why}")
    i = int(idx[np.argmin(y[idx])])
    return {"index": i, "x": float(x[i]), "y": float(y[i]),
            "boundary": bool(i == idx[0] or i == idx[-1])}


def requirements_path(study: Study, given=None, root=None):
    """The requirements file of a study: ``given``, else Scanner's shipped file, else
    ``<vehicle stem>-requirements.toml`` beside the vehicle file; None if there is none."""
    if given:
        return find_file(given)
    root = Path(root) if root else ROOT
    if study.is_scanner:
        p = root / "examples" / "scanner-requirements.toml"
    else:
        src = Path(study.source)
        src = src if src.is_absolute() else root / src
        p = src.with_name(src.stem + "-requirements.toml")
    return p if p.is_file() else None
