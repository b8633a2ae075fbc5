"""Separation verdicts: outputs against requirements, nominal and statistical.

For each limit of a :class:`~stagesep_core.studies.requirements.Requirements` set the
verdict gives the nominal value, its margin and pass/fail, and, with Monte
Carlo samples, a distribution-free tolerance bound (order statistics,
:mod:`stagesep_core.studies.orderstats`: by default the 99.865 % coverage bound at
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
    :mod:`stagesep_core.studies.sequential`.  Details: ``docs/verdicts.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import orderstats
from ..inputs import statuses, units
from .joint import joint_exceedance
from .verdict_text import format_verdict
from .montecarlo import binomial_interval
from .requirements import Limit, Requirements, load_requirements
from ..runs.runner import check_model
from ..runs.result import HEADLINE_UNITS
from ..inputs.vehicle import InputError, Vehicle

__all__ = [
    "EXIT_PASS",
    "EXIT_FAIL",
    "EXIT_BAD_INPUT",
    "FAILED_SAMPLE_RULE",
    "StatisticalCheck",
    "VerdictRow",
    "Verdict",
    "evaluate",
    "check",
    "label_and_unit",
]

from ..exitcodes import EXIT_INPUT as EXIT_BAD_INPUT  # noqa: E402
from ..exitcodes import EXIT_OK as EXIT_PASS  # noqa: E402
from ..exitcodes import EXIT_REQUIREMENT as EXIT_FAIL  # noqa: E402

#: The conservative treatment of failed samples, as stated in reports.
FAILED_SAMPLE_RULE = ("failed or non-finite samples are ranked as the worst value (+inf against "
                      "a max-limit, -inf against a min-limit) and counted as exceedances")

def label_and_unit(key: str) -> tuple:
    """(label, unit) of an output key: :data:`HEADLINE_UNITS`, else from the
    key's name (``clearance_min_ft`` -> ``("clearance min", "ft")``)."""
    if key in HEADLINE_UNITS:
        return HEADLINE_UNITS[key]
    suffix, quantity = units.unit_suffix(key)      # the one table of unit suffixes
    if quantity is None:
        return key.replace("_", " "), ""
    return key[: -len(suffix)].replace("_", " "), units.unit(quantity, "US")


def _margin(side: str, limit: float, value: float) -> float:
    return limit - value if side == "max" else value - limit


def _relative(margin: float, limit: float):
    return None if limit == 0.0 else margin / abs(limit)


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


def _json_float(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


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
        return _in_units(self, system)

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
            label, unit = _label_unit(r.key, self.units)
            d = {"key": r.written or r.key, "core_key": r.key, "label": label, "unit": unit,
                 "side": r.side, "limit": r.limit,
                 "source": r.source, "nominal": _json_float(r.nominal),
                 "margin": _json_float(r.margin), "nominal_margin": _json_float(r.margin),
                 "relative_margin": _json_float(r.relative_margin),
                 "nominal_passed": r.nominal_passed, "outcome": r.outcome, "passed": r.passed,
                 "note": r.note}
            st = r.statistics
            if st is not None:
                d.update({
                    "bound": _json_float(st.value), "bound_rank": st.rank,
                    "bound_infinite": st.value is not None and not math.isfinite(st.value),
                    "bound_scatter": [_json_float(x) for x in st.scatter],
                    "bound_within_limit": st.passed, "min_samples": st.min_samples,
                    "margin": _json_float(st.margin),
                    "relative_margin": _json_float(st.relative_margin),
                    "exceedances": st.exceed, "samples": st.n, "failed_samples": st.n_failed,
                    "p_exceed_estimate": _json_float(st.p_exceed),
                    "p_exceed_upper": _json_float(st.p_exceed_upper),
                    "p_exceed_lower": _json_float(st.p_exceed_lower),
                    "confidence": st.confidence, "samples_to_decide": st.samples_to_decide,
                    "statistics_outcome": st.outcome, "statistics_note": st.note,
                    "p_exceed_two_sided": [_json_float(st.ci_low), _json_float(st.ci_high)]})
            rows.append(d)
        joint = None if self.joint is None else {k: (_json_float(v) if isinstance(v, float) else v)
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
        return format_verdict(self, _label_unit)


# ==========================================================================
# Evaluation
# ==========================================================================
def _statistics(side: str, limit: float, values: np.ndarray, failed: np.ndarray,
                p: float, c: float, c_decide: float | None = None) -> StatisticalCheck:
    """Order-statistic bound, exceedance and outcome of one requirement side
    (``c_decide``: the confidence of the outcome and one-sided bounds, default c)."""
    c_decide = c if c_decide is None else c_decide
    n = int(values.size)
    f = int(failed.sum())
    worst = math.inf if side == "max" else -math.inf
    x = np.where(failed, worst, values)
    n_min = orderstats.min_samples(p, c_decide)
    beyond = (x > limit) if side == "max" else (x < limit)
    k = int(beyond.sum())                       # failed samples are beyond by construction
    lo, hi = binomial_interval(k, n, c) if n else (math.nan, math.nan)
    up = orderstats.exceedance_upper_bound(k, n, c_decide) if n else math.nan
    down = orderstats.exceedance_lower_bound(k, n, c_decide) if n else math.nan
    outcome = orderstats.decide(k, n, p, c_decide)
    to_decide = orderstats.samples_to_decide(k, n, p, c_decide)
    common = dict(p_exceed_lower=down, outcome=outcome, samples_to_decide=to_decide,
                  confidence=c_decide)
    rank = (orderstats.upper_bound_rank if side == "max" else orderstats.lower_bound_rank)(
        n, p, c_decide)
    if rank is None:
        return StatisticalCheck(n, f, None, None, n_min, None, None, None, k,
                                k / n if n else math.nan, lo, hi, up,
                                note=f"N too small: need >= {n_min} samples (have {n})", **common)
    xs = np.sort(x)
    value = float(xs[rank - 1])
    scatter = orderstats.bound_scatter(xs, rank)
    if side == "min":                           # the mirror image: scatter of -X at rank n+1-s
        hi_lo = orderstats.bound_scatter(-xs[::-1], n + 1 - rank)
        scatter = tuple(None if v is None else -v for v in hi_lo[::-1])
    margin = _margin(side, limit, value)
    note = ""
    if not math.isfinite(value):
        note = f"the bound's rank {rank} of {n} falls on a failed sample ({f} failed)"
    passed = bool(margin >= 0.0)
    return StatisticalCheck(n, f, rank, value, n_min, margin, _relative(margin, limit), passed,
                            k, k / n, lo, hi, up, scatter=scatter, note=note, **common)


def _available(nominal, samples) -> set:
    keys = set()
    if nominal:
        keys |= {k for k, v in nominal.items() if isinstance(v, (int, float))}
    if samples is not None:
        keys |= set(samples.columns)
    return keys


def _status_counts(status: np.ndarray) -> dict:
    codes, counts = np.unique(status[status != 0], return_counts=True)
    return {statuses.text(int(c)): int(n) for c, n in zip(codes, counts)}


def _row(lim: Limit, side: str, nominal, nominal_note: str, samples, req,
         c_decide=None, recontact: str = "") -> VerdictRow:
    limit = float(getattr(lim, side))
    value = math.nan if not nominal or nominal.get(lim.key) is None else float(nominal[lim.key])
    note = nominal_note
    if math.isfinite(value):
        margin = _margin(side, limit, value)
        rel, ok = _relative(margin, limit), bool(margin >= 0.0)
    else:
        margin = rel = None
        ok = False
        note = note or "nominal value is not finite"
    if recontact:                 # issue 16: a recontact exceeds every requirement
        ok, note = False, recontact
    st = None
    if samples is not None:
        vals = np.asarray(samples.column(lim.key), dtype=float)
        failed = (np.asarray(samples.status) != 0) | ~np.isfinite(vals)
        st = _statistics(side, limit, vals, failed, req.probability, req.confidence, c_decide)
    return VerdictRow(lim.key, side, limit, lim.source, value, margin, rel, ok, st, note,
                      written=lim.written or lim.key)


def evaluate(requirements: Requirements, nominal: dict | None, samples=None, *,
             vehicle: str = "", model: str = "", seed: int | None = None,
             nominal_error: str = "", confidence: float | None = None,
             sequential: dict | None = None) -> Verdict:
    """Check requirements against a nominal summary and optional samples.

    Parameters
    ----------
    requirements : Requirements
    nominal : dict or None
        Headline key -> value (e.g. ``SeparationResult.summary()``); None or
        {} when the nominal run failed (every row then fails nominally).
    samples : Table, optional
        A :class:`~stagesep_core.studies.montecarlo.MonteCarloResult` (or any table
        with ``columns``, ``column(key)`` and ``status``).
    vehicle, model : str
        Names for the report (default: from ``nominal``/``samples``).
    seed : int, optional
        Monte Carlo seed, for the report (default ``samples.seed``).
    nominal_error : str
        Why the nominal run has no numbers (shown in each row's note).
    confidence : float, optional
        Confidence of the outcomes and one-sided bounds (default the
        requirements'; a sequential run passes its per-look confidence).
    sequential : dict, optional
        How a sequential run stopped (kept in :attr:`Verdict.sequential`).

    Returns
    -------
    Verdict

    Raises
    ------
    InputError
        A required key is not an output of the nominal summary or the samples.
    """
    if not isinstance(requirements, Requirements):
        raise InputError("requirements", type(requirements).__name__, "must be a Requirements")
    if nominal is not None and not isinstance(nominal, dict):
        raise InputError("nominal", type(nominal).__name__, "must be a dict of headline key -> "
                         "value (SeparationResult.summary()) or None")
    if samples is not None and not all(hasattr(samples, a) for a in ("columns", "column", "status")):
        raise InputError("samples", type(samples).__name__, "must be a MonteCarloResult (a table "
                         "with columns, column(key) and status) or None")
    avail = _available(nominal, samples)
    for lim in requirements.limits:
        if (nominal and lim.key not in nominal) or (samples is not None
                                                      and lim.key not in samples.columns):
            raise InputError(f"{requirements.source}: limits.{lim.key}", lim.key,
                             "is not an output of this model and version; available: "
                             + ", ".join(sorted(avail)))
    note = f"nominal run failed: {nominal_error}" if not nominal else ""
    c_decide = requirements.confidence if confidence is None else confidence
    t_rc = float((nominal or {}).get("t_recontact_s", math.nan))
    recontact = (f"nominal recontact at t = {t_rc:.4g} s (the stages close again): an "
                 "exceedance of every requirement") if math.isfinite(t_rc) else ""
    rows = [_row(lim, side, nominal, note, samples, requirements, c_decide, recontact)
            for lim in requirements.limits for side in lim.sides]
    v = Verdict(rows=rows, requirements=requirements,
                vehicle=vehicle or str((nominal or {}).get("vehicle", "")),
                model=model or str((nominal or {}).get("model", getattr(samples, "model", ""))),
                seed=seed if seed is not None else getattr(samples, "seed", None))
    if samples is not None:
        status = np.asarray(samples.status)
        v.n_samples, v.n_failed = int(status.size), int(np.sum(status != 0))
        v.status_counts = _status_counts(status)
        v.joint = joint_exceedance(requirements, samples, c_decide)
        v.sequential = sequential
        if v.n_failed:
            v.notes.append(f"{v.n_failed} of {v.n_samples} samples failed "
                           f"({', '.join(f'{t}: {n}' for t, n in v.status_counts.items())}); "
                           + FAILED_SAMPLE_RULE)
    return v


def check(vehicle, requirements, samples=0, seed: int = 0, dispersions=None,
          model: str = "exact", executor=None, progress=None, rtol=None,
          max_samples: int | None = None, chunk_size=None) -> Verdict:
    """Run the nominal separation (and a Monte Carlo) and check requirements.

    Parameters
    ----------
    vehicle : Vehicle or path
        Nominal vehicle (a TOML path is read with ``load_vehicle``).
    requirements : Requirements or path
        Limits (a TOML path is read with :func:`load_requirements`).
    samples : int or "auto"
        Monte Carlo samples (0: nominal only); ``"auto"``: sequential, in the
        planned looks of :mod:`stagesep_core.studies.sequential` until every
        requirement is decided or ``max_samples`` is reached.
    seed : int
        Monte Carlo seed.
    dispersions : dict, path or None
        As in :func:`stagesep_core.studies.montecarlo.monte_carlo` (None: defaults).
    model : str
        Model of both the nominal run and the samples.
    executor, progress, chunk_size
        As in :func:`~stagesep_core.studies.montecarlo.monte_carlo`.
    rtol : float, optional
        Integrator relative tolerance of the nominal run and the samples (None: each
        path's default).
    max_samples : int, optional
        Largest N of ``samples="auto"`` (default
        :data:`~stagesep_core.studies.sequential.DEFAULT_MAX_SAMPLES`).

    Returns
    -------
    Verdict

    Raises
    ------
    InputError
        Bad vehicle, requirements, dispersions or options (exit code 2).
    """
    from ..runs.simulate import SeparationStalled, simulate
    check_model(model)
    if not isinstance(vehicle, Vehicle):
        from ..inputs.vehicle_io import load_vehicle

        vehicle = load_vehicle(vehicle)
    if not isinstance(requirements, Requirements):
        requirements = load_requirements(requirements)
    # the availability rule: a limit on an output this model or vehicle cannot give is bad
    # input (naming the key and why), never a FAIL of a number that was never computed
    from ..models.table import check_outputs

    check_outputs([lim.key for lim in requirements.limits], model, vehicle, what="requirement")
    auto = samples == "auto"
    if not auto and (isinstance(samples, bool) or not isinstance(samples, (int, np.integer))
                     or samples < 0):
        raise InputError("--samples", samples, "must be a whole number >= 0 or 'auto'")
    if max_samples is not None and not auto:
        raise InputError("--max-samples", max_samples, "only goes with --samples auto")
    try:
        nominal, error = simulate(vehicle, model=model, **({} if rtol is None else
                                                           {"rtol": rtol})).summary(), ""
    except SeparationStalled as exc:
        nominal, error = None, str(exc)
    run = dict(dispersions=dispersions, vehicle=vehicle, model=model, executor=executor,
               progress=progress, rtol=rtol, chunk_size=chunk_size)
    if auto:
        return _check_sequential(requirements, nominal, error, seed, run, max_samples)
    mc = None
    if samples:
        from .montecarlo import monte_carlo

        mc = monte_carlo(int(samples), seed, **run)
    v = evaluate(requirements, nominal, mc, vehicle=vehicle.name, model=model,
                 seed=seed if samples else None, nominal_error=error)
    v.samples = mc
    return v


def _look_row(r: VerdictRow) -> dict:
    """One row at one look (the sequential history, e.g. for a bound-against-N chart)."""
    st = r.statistics
    return {"key": r.key, "side": r.side, "outcome": r.outcome, "bound": _json_float(st.value),
            "exceedances": st.exceed, "p_exceed_lower": _json_float(st.p_exceed_lower),
            "p_exceed_upper": _json_float(st.p_exceed_upper)}


def _check_sequential(requirements, nominal, error, seed, run, max_samples) -> Verdict:
    """``check(samples="auto")``: the looks of :func:`sequential.look_schedule`."""
    from . import sequential
    from .montecarlo import monte_carlo

    looks, c_look = sequential.look_schedule(
        requirements.probability, requirements.confidence,
        sequential.DEFAULT_MAX_SAMPLES if max_samples is None else max_samples)
    parts, done, v = [], 0, None
    for n in looks:
        parts.append(monte_carlo(n - done, seed, first_sample=done, **run))
        done = n
        mc = sequential.concatenate(parts) if len(parts) > 1 else parts[0]
        info = {"looks": list(looks), "confidence_per_look": c_look, "stopped_at": n,
                "max_samples": looks[-1], "rule": "group-sequential, Bonferroni alpha spending",
                "history": [] if v is None else v.sequential["history"]}
        v = evaluate(requirements, nominal, mc, vehicle=run["vehicle"].name, model=run["model"],
                     seed=seed, nominal_error=error, confidence=c_look, sequential=info)
        v.samples = mc
        info["history"].append({"samples": n, "rows": [_look_row(r) for r in v.rows]})
        if all(r.outcome != "undetermined" for r in v.rows):
            info["reason"] = "every requirement decided"
            return v
    v.sequential["reason"] = "maximum samples reached"
    return v


# ==========================================================================
# Units of the numbers shown
# ==========================================================================
def _label_unit(key: str, system: str) -> tuple:
    """(label, unit) of a key in ``system``."""
    from ..inputs.units import HEADLINE_QUANTITY, headline_unit

    label, unit = label_and_unit(key)
    if system == "SI" and key in HEADLINE_QUANTITY:
        unit = headline_unit(key, "SI")
    return label, unit


def _in_units(v: Verdict, system: str) -> Verdict:
    """``v`` with each row's values (limit, nominal, margins, bound, scatter) in ``system``."""
    import dataclasses

    from ..inputs.units import HEADLINE_QUANTITY, check_system, factor

    system = check_system(system.upper())

    def scale(key):
        f = (factor(HEADLINE_QUANTITY[key], system) / factor(HEADLINE_QUANTITY[key], v.units)
             if key in HEADLINE_QUANTITY else 1.0)
        return lambda x: None if x is None else x * f

    rows = []
    for r in v.rows:
        f = scale(r.key)
        st = r.statistics
        if st is not None:
            st = dataclasses.replace(st, value=f(st.value), margin=f(st.margin),
                                     scatter=tuple(f(x) for x in st.scatter))
        rows.append(dataclasses.replace(r, limit=f(r.limit), nominal=f(r.nominal),
                                        margin=f(r.margin), statistics=st))
    return dataclasses.replace(v, rows=rows, units=system)
