"""The paper's stated results for Scanner and how a model compares with them.

Longren gives only a handful of numbers for the Scanner example (his Fig. 2 is
not in the OCR); they are collected here with the tolerance to which the text
states them.  Phase-1 travel (where the rails end) is not given, so the
comparison is made as a function of it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.table import PAPER_MODEL
from ..runs.simulate import simulate
from ..inputs.vehicle import scanner

__all__ = ["PaperResult", "PAPER_RESULTS", "compare", "travel_scan", "fit_phase1_travel"]


@dataclass(frozen=True)
class PaperResult:
    """One stated result: headline key, value, tolerance, unit and the paper's words."""

    key: str
    value: float
    tolerance: float
    unit: str
    quote: str


#: Results stated in the text ("Illustrative Example"), tolerance = how loosely stated.
PAPER_RESULTS = (
    PaperResult("upper_lateral_rate_peak_deg_s", 30.0, 5.0, "deg/s",
                "peak rotation rates of near 30 deg/sec are attained"),
    PaperResult("relative_angle_at_rear_release_deg", 0.26, 0.03, "deg",
                "relative angle ... reaches a peak of 0.26 deg when the rear guide shoes come free"),
    PaperResult("separation_velocity_decrease_pct", 6.0, 0.5, "%",
                "friction force is large enough to produce a 6% decrease in separation velocity"),
    PaperResult("roll_between_releases_deg", 180.0, 45.0, "deg",
                "the vehicle rolls through about 180 deg between release of the front and rear shoes"),
)


def compare(summary: dict) -> list[dict]:
    """Each stated result beside a model's value: rows with ``key, paper, model, error, within``."""
    rows = []
    for res in PAPER_RESULTS:
        value = summary[res.key]
        rows.append(dict(key=res.key, quote=res.quote, unit=res.unit, paper=res.value,
                         tolerance=res.tolerance, model=value, error=value - res.value,
                         within=abs(value - res.value) <= res.tolerance))
    return rows


def travel_scan(travels, model: str = PAPER_MODEL, cases=(1, 2, 3), **simulate_kw) -> dict:
    """Headline numbers against phase-1 travel.

    Returns ``{"travel": array, key: array (len(travels), len(cases)), ...}``
    for every key of :data:`PAPER_RESULTS`; NaN where the separation stalls.
    """
    from ..runs.simulate import SeparationStalled

    travels = np.asarray(travels, dtype=float)
    out = {"travel": travels, "cases": np.asarray(cases)}
    for res in PAPER_RESULTS:
        out[res.key] = np.full((len(travels), len(cases)), np.nan)
    for i, tr in enumerate(travels):
        for j, case in enumerate(cases):
            try:
                s = simulate(scanner(case, phase1_travel=float(tr)), model=model,
                             free_flight_time=0.0, **simulate_kw).summary()
            except SeparationStalled:
                continue
            for res in PAPER_RESULTS[:3]:
                out[res.key][i, j] = s[res.key]
            out[PAPER_RESULTS[3].key][i, j] = s[PAPER_RESULTS[3].key]
    return out


def _misfit(scan: dict, keys) -> np.ndarray:
    """Sum over stated results (and cases) of ((model − paper) / tolerance)²."""
    total = np.zeros(len(scan["travel"]))
    for res in PAPER_RESULTS:
        if res.key in keys:
            total += np.nansum(((scan[res.key] - res.value) / res.tolerance) ** 2, axis=1)
    return total


def fit_phase1_travel(model: str = PAPER_MODEL, travels=None, keys=None) -> dict:
    """Phase-1 travel at which ``model`` best reproduces the paper's numbers.

    The misfit is Σ ((model − paper)/tolerance)² over cases 1-3 and the stated
    results ``keys`` (default: peak lateral rate, relative angle and velocity
    decrease; the roll angle does not depend on the travel).  A parabola
    through the best grid point and its neighbours refines the minimum.

    Returns ``{"travel": best travel (ft), "misfit": value, "scan": travel_scan(...)}``.
    """
    if travels is None:
        travels = np.arange(3.0, 7.01, 0.25)
    keys = keys or tuple(r.key for r in PAPER_RESULTS[:3])
    scan = travel_scan(travels, model=model)
    misfit = _misfit(scan, keys)
    i = int(np.nanargmin(misfit))
    best = float(scan["travel"][i])
    if 0 < i < len(misfit) - 1:
        x, y = scan["travel"][i - 1:i + 2], misfit[i - 1:i + 2]
        a, b, _ = np.polyfit(x, y, 2)
        if a > 0:
            best = float(np.clip(-b / (2 * a), x[0], x[-1]))
    return {"travel": best, "misfit": float(misfit[i]), "scan": scan, "misfit_curve": misfit}
