"""The verdict's types: a row's statistics, a row, the verdict; its exit code and JSON.

For each limit of a :class:`~stagesep_core.studies.requirements.Requirements` set the
verdict gives the nominal value, its margin and pass/fail, and, with Monte
Carlo samples, a distribution-free tolerance bound (order statistics,
:mod:`stagesep_core.studies.statistics.orderstats`: by default the 99.865 % coverage bound at
90 % confidence), its margin, and the probability of exceedance with its
Clopper-Pearson interval.  Definitions in ``docs/verdicts.md``.

Margins are positive on the safe side: ``limit - value`` for a max-limit,
``value - limit`` for a min-limit; the relative margin divides by ``|limit|``
(None for a zero limit).

Failed samples (rule)
    A sample that did not complete (status != 0) or whose value of the key is
    not finite is counted, never dropped: ranked as the worst possible value
    (+-inf) and counted as an exceedance, in every command.

Outcome and exit code (for ``stagesep check``)
    Each row is ``pass`` (the one-sided Clopper-Pearson upper bound on its
    exceedance probability is <= 1 - p: demonstrated; the same as the
    order-statistic bound within the limit), ``fail`` (the nominal is beyond
    the limit, or the lower bound is > 1 - p: violated with that confidence)
    or ``undetermined`` (neither; the row says how many samples would likely
    decide it).  The verdict is ``pass`` (exit 0) when every row passes,
    ``fail`` when any fails, else ``undetermined``; both exit 4 (a requirement
    not demonstrated is not met).  Bad input raises
    :class:`~stagesep_core.inputs.vehicle.InputError` (exit 2).  With
    ``samples="auto"`` the samples come in the planned looks of
    :mod:`stagesep_core.studies.statistics.sequential`.  Details: ``docs/verdicts.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ...atomicio import json_safe
from ...exitcodes import EXIT_INPUT as EXIT_BAD_INPUT
from ...exitcodes import EXIT_OK as EXIT_PASS
from ...exitcodes import EXIT_REQUIREMENT as EXIT_FAIL
from ..requirements import Requirements
from .text import format_verdict
from .units import in_units, label_unit

__all__ = ["EXIT_PASS", "EXIT_FAIL", "EXIT_BAD_INPUT", "FAILED_SAMPLE_RULE", "StatisticalCheck",
           "VerdictRow", "Verdict", "json_float"]

#: The conservative treatment of failed samples, as stated in reports.
FAILED_SAMPLE_RULE = ("failed or non-finite samples are ranked as the worst value (+inf against "
                      "a max-limit, -inf against a min-limit) and counted as exceedances")

@dataclass
class StatisticalCheck:
    """The Monte Carlo part of one requirement row.

    Attributes
    ----------
    n : int
        Samples (all of them, failed ones included).
    n_failed : int
        Samples that failed or gave a non-finite value of the key.
    rank : int or None
        Ascending rank (1-based, among all n) of the order statistic used;
        None when n is too small.
    value : float or None
        The bound (+-inf if its rank falls on a failed sample; None when n is
        too small).
    min_samples : int
        Smallest n that supports the bound.
    margin, relative_margin : float or None
        Of the bound against the limit.
    passed : bool or None
        None when n is too small.
    exceed : int
        Samples beyond the limit, failed ones included.
    p_exceed, ci_low, ci_high : float
        exceed / n and its two-sided Clopper-Pearson interval at the
        requirements' confidence.
    p_exceed_upper, p_exceed_lower : float
        One-sided Clopper-Pearson upper and lower bounds at the deciding
        confidence (the bound is within the limit exactly when the upper one
        is <= 1 - probability).
    outcome : str
        ``"pass"`` (upper bound <= 1 - p), ``"fail"`` (lower bound > 1 - p)
        or ``"undetermined"`` (:func:`stagesep_core.studies.orderstats.decide`).
    samples_to_decide : int or None
        For an undetermined row, the N at which the observed exceedance rate
        would decide it (:func:`~stagesep_core.studies.orderstats.samples_to_decide`).
    scatter : tuple
        (low, high) 90 % range of the bound over repeated Monte Carlos of n
        samples (:func:`~stagesep_core.studies.orderstats.bound_scatter`; None ends
        lie beyond the samples).
    confidence : float
        Confidence the outcome and the one-sided bounds use (the requirements'
        own, or the per-look confidence of a sequential run).
    note : str
    """

    n: int
    n_failed: int
    rank: int | None
    value: float | None
    min_samples: int
    margin: float | None
    relative_margin: float | None
    passed: bool | None
    exceed: int
    p_exceed: float
    ci_low: float
    ci_high: float
    p_exceed_upper: float
    p_exceed_lower: float = math.nan
    outcome: str = "undetermined"
    samples_to_decide: int | None = None
    scatter: tuple = (None, None)
    confidence: float = math.nan
    note: str = ""


@dataclass
class VerdictRow:
    """One side (max or min) of one limit.

    Attributes
    ----------
    key, side, limit, source
        The requirement (``side`` is ``"max"`` or ``"min"``).
    nominal : float
        Nominal value (NaN if the nominal run failed or gave no number).
    margin, relative_margin : float or None
        Nominal margin (None when the nominal is not finite).
    nominal_passed : bool
    statistics : StatisticalCheck or None
        None without samples.
    note : str
    """

    key: str
    side: str
    limit: float
    source: str
    nominal: float
    margin: float | None
    relative_margin: float | None
    nominal_passed: bool
    statistics: StatisticalCheck | None = None
    note: str = ""
    written: str = ""               # the key as written in the requirements file

    @property
    def outcome(self) -> str:
        """``"pass"``, ``"fail"`` or ``"undetermined"``: a nominal value beyond the
        limit fails; with samples, the statistics decide (:class:`StatisticalCheck`)."""
        if not self.nominal_passed:
            return "fail"
        st = self.statistics
        return "pass" if st is None else st.outcome

    @property
    def passed(self) -> bool:
        return self.outcome == "pass"


def json_float(x):
    """A number as JSON has it (NaN and inf as null: :func:`~stagesep_core.atomicio.json_safe`)."""
    return None if x is None else json_safe(float(x))


@dataclass
class Verdict:
    """Requirements checked against a nominal run and, optionally, samples.

    Attributes
    ----------
    rows : list of VerdictRow
        One per limit side, in the requirements' order.
    requirements : Requirements
    vehicle, model : str
        Names (for the report).
    n_samples, n_failed : int
        Monte Carlo samples and those that did not complete (0, 0 without).
    status_counts : dict
        ``{status text: count}`` of the samples that did not complete.
    seed : int or None
    notes : list of str
    joint : dict or None
        With samples: the all-requirements statement (:func:`joint.joint_exceedance`).
    sequential : dict or None
        With ``samples="auto"``: the looks, the per-look confidence, where it stopped.
    """

    rows: list
    requirements: Requirements
    vehicle: str = ""
    model: str = ""
    n_samples: int = 0
    n_failed: int = 0
    status_counts: dict = field(default_factory=dict)
    seed: int | None = None
    notes: list = field(default_factory=list)
    joint: dict | None = None
    sequential: dict | None = None
    units: str = "US"               # of the numbers shown (the core works in US units)
    #: the Monte Carlo the statistics came from (``check``; not in the JSON)
    samples: object = field(default=None, repr=False)

    @property
    def outcome(self) -> str:
        """``"pass"`` when every row passes, ``"fail"`` when any fails, else
        ``"undetermined"`` (not demonstrated: more samples could decide)."""
        outcomes = {r.outcome for r in self.rows}
        if outcomes <= {"pass"}:
            return "pass"
        return "fail" if "fail" in outcomes else "undetermined"

    @property
    def passed(self) -> bool:
        return self.outcome == "pass"

    def exit_code(self) -> int:
        """0 when every requirement passes, 4 otherwise (fail or undetermined)."""
        return EXIT_PASS if self.passed else EXIT_FAIL

    def in_units(self, system: str) -> "Verdict":
        """A copy whose values are in ``system`` ("US" or "SI"; :mod:`stagesep_core.inputs.units`)."""
        return in_units(self, system)

    def to_json(self, units: str | None = None) -> dict:
        """A plain, JSON-able dict (inf/NaN -> None), values in ``units`` (default the
        verdict's own: US, the units of the core keys' names); ``key`` is the key as
        written in the requirements file, ``core_key`` the core's.

        Per row: ``outcome``, ``bound`` (the order statistic), ``bound_scatter``,
        ``limit``, ``margin`` (of the bound with samples, else of the nominal;
        ``nominal_margin`` always), ``exceedances``, ``samples``,
        ``p_exceed_estimate``, ``p_exceed_upper``, ``p_exceed_lower`` (one-sided,
        at ``confidence``), ``samples_to_decide`` (null when decided).
        """
        if units is not None and units.upper() != self.units:
            return self.in_units(units).to_json()
        req = self.requirements
        rows = []
        for r in self.rows:
            label, unit = label_unit(r.key, self.units)
            d = {"key": r.written or r.key, "core_key": r.key, "label": label, "unit": unit,
                 "side": r.side, "limit": r.limit,
                 "source": r.source, "nominal": json_float(r.nominal),
                 "margin": json_float(r.margin), "nominal_margin": json_float(r.margin),
                 "relative_margin": json_float(r.relative_margin),
                 "nominal_passed": r.nominal_passed, "outcome": r.outcome, "passed": r.passed,
                 "note": r.note}
            st = r.statistics
            if st is not None:
                d.update({
                    "bound": json_float(st.value), "bound_rank": st.rank,
                    "bound_infinite": st.value is not None and not math.isfinite(st.value),
                    "bound_scatter": [json_float(x) for x in st.scatter],
                    "bound_within_limit": st.passed, "min_samples": st.min_samples,
                    "margin": json_float(st.margin),
                    "relative_margin": json_float(st.relative_margin),
                    "exceedances": st.exceed, "samples": st.n, "failed_samples": st.n_failed,
                    "p_exceed_estimate": json_float(st.p_exceed),
                    "p_exceed_upper": json_float(st.p_exceed_upper),
                    "p_exceed_lower": json_float(st.p_exceed_lower),
                    "confidence": st.confidence, "samples_to_decide": st.samples_to_decide,
                    "statistics_outcome": st.outcome, "statistics_note": st.note,
                    "p_exceed_two_sided": [json_float(st.ci_low), json_float(st.ci_high)]})
            rows.append(d)
        joint = None if self.joint is None else {k: (json_float(v) if isinstance(v, float) else v)
                                                 for k, v in self.joint.items()}
        return {"requirements": req.source, "vehicle": self.vehicle, "model": self.model,
                "units": self.units, "probability": req.probability, "confidence": req.confidence,
                "samples": self.n_samples, "seed": self.seed, "failed_samples": self.n_failed,
                "status_counts": dict(self.status_counts),
                "failed_sample_rule": FAILED_SAMPLE_RULE, "outcome": self.outcome,
                "passed": self.passed, "exit_code": self.exit_code(), "joint": joint,
                "sequential": self.sequential, "rows": rows, "notes": list(self.notes)}

    def format_table(self, units: str | None = None) -> str:
        """Aligned text: one line per requirement, then the overall verdict (values in
        ``units``, default the verdict's own)."""
        if units is not None and units.upper() != self.units:
            return self.in_units(units).format_table()
        return format_verdict(self, label_unit)
