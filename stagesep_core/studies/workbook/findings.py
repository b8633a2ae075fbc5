"""The typed findings: one record per chapter, filled by its notebook, read by the report.

A notebook hands the numbers its chapter found to the report's summary page and
conclusions as one record of this module (``plots.findings(findings.Phase1(...))``); the
report reads them back with :func:`load` and uses them by attribute
(``f.sensitivity.best.spacing``).  A finding missing, misspelled or of the wrong type fails
where it is written (the dataclass constructor names the argument) or where it is read
(:class:`FindingsError` names ``section.field``), never as a silent blank in the report.

Units are the study's display units where a field says so (``length_unit``, ``speed_unit``);
rates and angles are always deg/s and deg, times s, shares %.  A number a model does not give
is None (JSON has no NaN).  On the wire a record is plain JSON: its fields by name, nested
records as objects, so an executed notebook of an earlier build reads back unchanged.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from dataclasses import dataclass
from typing import ClassVar, Union

from ...inputs.outputs import HEADLINE_KEYS

__all__ = ["FindingsError", "Phase1Row", "Phase1", "Phase2", "Spot", "BestSpot", "WorstSpin", "Circle",
           "RailScan", "Sensitivity", "PaperCheck", "U1Scan", "Drift", "Fit", "Physics",
           "Decision", "Margins", "Robust", "Findings", "SECTIONS", "REQUIRED", "to_json",
           "from_json", "load", "json_safe"]

#: One run's headline numbers (:meth:`SeparationResult.summary`): every key of
#: :data:`HEADLINE_KEYS` (units in ``inputs/outputs.py``) plus ``model``, ``status``, ``vehicle``.
Headline = dict[str, Union[float, str, None]]


class FindingsError(ValueError):
    """A findings record that does not match its schema (names the section and field)."""


# ---------------------------------------------------------------------------
# chapter 01: phase 1
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Phase1Row:
    """Phase 1 of one case in one model."""

    dx_loss_pct: float | None   #: %, separation velocity lost in phase 1 (None: released from rest)
    bound_ratio: float          #: 1, largest friction force / the Eq. (28) bound
    t_front: float              #: s, front-shoe release


@dataclass(frozen=True)
class Phase1:
    """Notebook 01: all shoes on the rails."""

    SECTION: ClassVar[str] = "phase1"
    model: str                  #: model of the histories
    compare_model: str          #: the second model that ran ("" for none)
    rows: dict[str, Phase1Row]  #: "case|model" -> its row (:meth:`row`)
    first: str                  #: label of the study's first case

    def row(self, case: str, model: str) -> Phase1Row | None:
        """The row of ``case`` in ``model``; None when that model did not run."""
        return self.rows.get(f"{case}|{model}")


# ---------------------------------------------------------------------------
# chapter 02: phase 2
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Phase2:
    """Notebook 02: rear shoes only."""

    SECTION: ClassVar[str] = "phase2"
    headline: dict[str, dict[str, Headline]]   #: model -> case label -> headline numbers
    first: str                                 #: label of the study's first case


# ---------------------------------------------------------------------------
# chapter 03: sensitivity to shoe spacing, spin and rail length
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Spot:
    """One spacing of the fine scan at the nominal spin."""

    spacing: float              #: length_unit
    roll: float                 #: deg, roll between the releases
    rate: float                 #: deg/s, upper lateral rate at rear release


@dataclass(frozen=True)
class BestSpot(Spot):
    boundary: bool              #: the best lies on the scan's edge (not an optimum)


@dataclass(frozen=True)
class WorstSpin:
    spin: float                 #: rad/s, the worst spin of the scan for a spacing
    rate: float                 #: deg/s, its rate at rear release


@dataclass(frozen=True)
class Circle:
    """The Eq. (63) circle (the paper's Scanner only): per spacing (nominal, best)."""

    rate_min: list[float]       #: deg/s
    rate_max: list[float]       #: deg/s


@dataclass(frozen=True)
class RailScan:
    travel: list[float]         #: length_unit, [first, last] phase-1 travel scanned
    rate_min: float             #: deg/s, rate at rear release over the scan
    rate_max: float             #: deg/s


@dataclass(frozen=True)
class Sensitivity:
    """Notebook 03."""

    SECTION: ClassVar[str] = "sensitivity"
    model: str
    length_unit: str
    spin: float                 #: rad/s, the vehicle's spin
    nominal: Spot
    best: BestSpot
    worst: list[WorstSpin]      #: [nominal spacing, best spacing]
    spin_range: list[float]     #: rad/s, [min, max] of the spin scan
    circle: Circle | None       #: None: not the paper's Scanner
    rail: RailScan


# ---------------------------------------------------------------------------
# chapter 04: the paper against physics
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class PaperCheck:
    key: str                    #: the headline key of the paper's stated result
    model: float | None         #: the model's value (unit of the paper's result)
    within: bool                #: inside the paper's tolerance


@dataclass(frozen=True)
class U1Scan:
    u1: list[float]             #: speed_unit, forward speeds run
    rate: list[float | None]    #: deg/s, rate at rear release at each
    angle: list[float | None]   #: deg, relative angle at rear release at each


@dataclass(frozen=True)
class Drift:
    energy: float               #: 1, largest (E + W) spread / E0
    momentum: float             #: 1, largest |H - H0| / |H0|


@dataclass(frozen=True)
class Fit:
    travel: float               #: ft, phase-1 travel of the best fit to the paper
    boundary: bool              #: on the scan's edge: no travel reproduces the paper


@dataclass(frozen=True)
class Physics:
    """Notebook 04."""

    SECTION: ClassVar[str] = "physics"
    first: str
    speed_unit: str
    headline: dict[str, Headline]             #: model -> headline numbers (first case)
    paper: dict[str, list[PaperCheck]] | None  #: model -> the paper's results; None: not the paper's Scanner
    u1: dict[str, U1Scan]                     #: model -> its forward-speed scan
    u1_nominal: float                         #: speed_unit, the vehicle's u1
    drift: Drift
    fit: dict[str, Fit]                       #: model -> fit of the rail travel (paper only)
    default_travel_ft: float                  #: ft, the core's default phase-1 travel


# ---------------------------------------------------------------------------
# chapter 05: dispersions, verdict, robust tuning
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Decision:
    """A failed or undetermined requirement (:func:`plots_margins.decision_findings`)."""

    key: str
    label: str
    side: str                               #: "max" or "min"
    outcome: str                            #: "fail" or "undetermined"
    samples: int
    p_exceed_lower: float | None
    p_exceed_upper: float | None
    samples_to_decide: int | None           #: None: decided or beyond reach
    more_samples_would_decide: bool
    top_tail_driver: str | None             #: dispersion slot
    top_tail_driver_label: str | None
    top_tail_shift_sigma: float | None      #: sigma, its shift in the worst samples


@dataclass(frozen=True)
class Margins:
    """Notebook 05's verdict (only with a requirements file)."""

    SECTION: ClassVar[str] = "margins"
    verdict: str                            #: "pass", "fail" or "undetermined"
    samples: int
    decisions: list[Decision]
    joint: dict | None                      #: the all-requirements statement, as the verdict gives it
    pointing_nominal: float | None          #: deg
    pointing_bound: float | None            #: deg
    pointing_inherited: float | None        #: deg
    pointing_from_separation: float | None  #: deg
    failed: int                             #: samples that failed to run
    probability: float                      #: 1
    confidence: float                       #: 1
    model: str
    requirements: str                       #: the requirements file as shown
    illustrative: bool                      #: every limit's source says "illustrative"
    rows: list[list[str]]                   #: the verdict table's rows, as printed


@dataclass(frozen=True)
class Robust:
    """Notebook 05's robust tuning of the shoe spacing."""

    SECTION: ClassVar[str] = "robust"
    best_spacing: float                     #: length_unit
    length_unit: str
    boundary: bool                          #: the best lies on the scan's edge
    rate_bound_best: float                  #: deg/s
    rate_bound_nominal: float               #: deg/s
    angle_bound_best: float                 #: deg
    angle_bound_nominal: float              #: deg
    scatter: str                            #: what the tuning Monte Carlo disperses, in words


#: section -> record type, and the sections every report needs.
SECTIONS = {cls.SECTION: cls for cls in (Phase1, Phase2, Sensitivity, Physics, Margins, Robust)}
REQUIRED = ("phase1", "phase2", "sensitivity", "physics")


@dataclass(frozen=True)
class Findings:
    """Every chapter's record of one study (``margins``, ``robust``: None when not run)."""

    phase1: Phase1
    phase2: Phase2
    sensitivity: Sensitivity
    physics: Physics
    margins: Margins | None = None
    robust: Robust | None = None


# ---------------------------------------------------------------------------
# the wire: plain JSON
# ---------------------------------------------------------------------------
def json_safe(x):
    """``x`` with every non-finite float as None, tuples as lists, records as dicts."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        x = {f.name: getattr(x, f.name) for f in dataclasses.fields(x)}
    if isinstance(x, float):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, dict):
        return {str(k): json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    if hasattr(x, "tolist") and not isinstance(x, (str, bytes)):   # numpy: array or scalar
        return json_safe(x.tolist())
    return x


def to_json(record) -> dict:
    """``{"section": ..., "data": ...}``: what a notebook displays for the report."""
    if type(record) not in SECTIONS.values():
        raise FindingsError(f"not a findings record: {type(record).__name__}")
    return {"section": record.SECTION, "data": json_safe(record)}


def _fail(where: str, value, expected) -> FindingsError:
    return FindingsError(f"findings {where}: {value!r} is not {expected}")


def _build(tp, value, where: str):
    """``value`` (plain JSON) as the type ``tp`` of a record's field."""
    origin = typing.get_origin(tp)
    if origin in (Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None:
            if type(None) in args:
                return None
            raise _fail(where, value, tp)
        for arg in (a for a in args if a is not type(None)):
            try:
                return _build(arg, value, where)
            except FindingsError:
                continue
        raise _fail(where, value, tp)
    if dataclasses.is_dataclass(tp):
        return _record(tp, value, where)
    if origin is dict:
        if not isinstance(value, dict):
            raise _fail(where, value, "a mapping")
        _, vt = typing.get_args(tp)
        return {k: _build(vt, v, f"{where}[{k!r}]") for k, v in value.items()}
    if origin is list:
        if not isinstance(value, list):
            raise _fail(where, value, "a list")
        (vt,) = typing.get_args(tp)
        return [_build(vt, v, f"{where}[{i}]") for i, v in enumerate(value)]
    if tp is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise _fail(where, value, "a number")
    if tp in (int, str, bool) or tp is dict:
        if isinstance(value, tp) and not (tp is int and isinstance(value, bool)):
            return value
        raise _fail(where, value, f"a {tp.__name__}")
    raise FindingsError(f"findings {where}: no reader for the type {tp}")  # pragma: no cover


def _record(cls, data, where: str):
    if not isinstance(data, dict):
        raise _fail(where, data, f"a {cls.__name__} record")
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise FindingsError(f"findings {where}.{unknown[0]}: not a field of {cls.__name__} "
                            f"(fields: {', '.join(names)})")
    values = {}
    for f in dataclasses.fields(cls):
        if f.name not in data:
            if f.default is not dataclasses.MISSING:
                continue
            raise FindingsError(f"findings {where}.{f.name}: missing ({cls.__name__})")
        values[f.name] = _build(hints[f.name], data[f.name], f"{where}.{f.name}")
    out = cls(**values)
    _check_headlines(out, where)
    return out


def _check_headlines(record, where: str) -> None:
    """Every headline mapping holds every headline key (a summary of another model or
    build would lack some)."""
    tables = {Phase2: lambda r: [(f"headline[{m!r}][{c!r}]", h) for m, cs in r.headline.items()
                                 for c, h in cs.items()],
              Physics: lambda r: [(f"headline[{m!r}]", h) for m, h in r.headline.items()]}
    for name, h in tables.get(type(record), lambda r: [])(record):
        missing = [k for k in HEADLINE_KEYS if k not in h]
        if missing:
            raise FindingsError(f"findings {where}.{name}: missing headline key {missing[0]}")


def from_json(section: str, data) -> object:
    """The record of ``section`` from its JSON ``data``."""
    if section not in SECTIONS:
        raise FindingsError(f"findings section {section!r}: unknown (sections: "
                            f"{', '.join(SECTIONS)})")
    return _record(SECTIONS[section], data, section)


def load(sections: dict) -> Findings:
    """:class:`Findings` from ``{section: data}`` as the report build collects them."""
    missing = [s for s in REQUIRED if s not in sections]
    if missing:
        raise FindingsError(f"findings missing from the notebooks: {missing}")
    return Findings(**{s: from_json(s, d) for s, d in sections.items()})
