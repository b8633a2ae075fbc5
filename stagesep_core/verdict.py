"""Separation verdicts: outputs against requirements, nominal and statistical.

For each limit of a :class:`~stagesep_core.requirements.Requirements` set the
verdict gives the nominal value, its margin and pass/fail, and, with Monte
Carlo samples, a distribution-free tolerance bound (order statistics,
:mod:`stagesep_core.orderstats`: by default the 99.865 % coverage bound at
90 % confidence), its margin, and the probability of exceedance with its
Clopper-Pearson interval.  Definitions in ``docs/verdicts.md``.

Margins are positive on the safe side: ``limit - value`` for a max-limit,
``value - limit`` for a min-limit; the relative margin divides by ``|limit|``
(None for a zero limit).

Failed samples (rule)
    A sample that did not complete (status != 0: a stalled/binding
    separation, an invalid drawn input, an integrator failure) or whose value
    of the key is not finite is *counted*, never dropped: it is ranked as the
    worst possible value (+inf against a max-limit, -inf against a
    min-limit) and counted as an exceedance.  Hence the bound is the order
    statistic of all N samples, and if its rank falls on a failed sample the
    bound is infinite and the requirement fails.  The verdict reports the
    failures by status.

Outcome and exit code (for ``stagesep check``)
    A row passes when its nominal value and (with samples) its bound are
    within the limit.  A row whose bound cannot be formed (N below
    :func:`~stagesep_core.orderstats.min_samples`) is *undetermined*.  The
    verdict is ``pass`` (exit 0) when every row passes, otherwise ``fail``
    (exit 4) -- an undetermined row is not a pass; bad input raises
    :class:`~stagesep_core.vehicle.InputError` (exit 2).

Example of :meth:`Verdict.format_table`: ``check(scanner(1),
"examples/scanner-requirements.toml", samples=2000, seed=1, model="corrected")``,
the output the future ``stagesep check --requirements examples/scanner-requirements.toml
--samples 2000 --seed 1 --model corrected`` prints (exit code 4)::

    Separation verdict: Scanner case 1, model corrected, requirements examples/scanner-requirements.toml
    Bound: 99.865 % coverage at 90 % confidence (order statistics); 2000 samples, seed 1, 0 failed
    requirement                             unit    limit  nominal       margin  bound       rank          margin        P(exceed)            90 % CI  verdict
    upper lateral rate at rear release      deg/s   <= 15    7.578  7.422 (49%)  16.87  2000/2000   -1.872 (-12%)  12/2000 = 0.006   [0.0035, 0.0097]  FAIL
    coning angle at rear release, Eq. (60)  deg     <= 10     5.33   4.67 (47%)  11.76  2000/2000   -1.762 (-18%)  22/2000 = 0.011    [0.0075, 0.016]  FAIL
    relative angle at rear release          deg      <= 2   0.8706  1.129 (56%)  2.084  2000/2000  -0.08444 (-4%)  1/2000 = 0.0005  [2.6e-05, 0.0024]  FAIL
    tip-off moment peak (phase 2)           ft lb  <= 800    349.9  450.1 (56%)  856.9  2000/2000    -56.86 (-7%)  1/2000 = 0.0005  [2.6e-05, 0.0024]  FAIL
    friction peak, phase 1                  lb     <= 100    31.99  68.01 (68%)  84.24  2000/2000     15.76 (16%)       0/2000 = 0        [0, 0.0015]  pass
    separation velocity decrease            %       <= 10    3.251  6.749 (67%)  9.159  2000/2000      0.841 (8%)       0/2000 = 0        [0, 0.0015]  pass
    verdict: FAIL (4 failed of 6 requirements)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import orderstats
from .montecarlo import binomial_interval
from .requirements import Limit, Requirements, load_requirements
from .result import HEADLINE_UNITS
from .vehicle import InputError, Vehicle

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

from .exitcodes import EXIT_INPUT as EXIT_BAD_INPUT  # noqa: E402
from .exitcodes import EXIT_OK as EXIT_PASS  # noqa: E402
from .exitcodes import EXIT_REQUIREMENT as EXIT_FAIL  # noqa: E402

#: The conservative treatment of failed samples, as stated in reports.
FAILED_SAMPLE_RULE = ("failed or non-finite samples are ranked as the worst value (+inf against "
                      "a max-limit, -inf against a min-limit) and counted as exceedances")

_UNIT_SUFFIXES = (("_deg_s", "deg/s"), ("_ft_lb", "ft lb"), ("_deg", "deg"), ("_pct", "%"),
                  ("_ft", "ft"), ("_lb", "lb"), ("_s", "s"))


def label_and_unit(key: str) -> tuple:
    """(label, unit) of an output key: :data:`HEADLINE_UNITS`, else from the
    key's name (``clearance_min_ft`` -> ``("clearance min", "ft")``)."""
    if key in HEADLINE_UNITS:
        return HEADLINE_UNITS[key]
    for suffix, unit in _UNIT_SUFFIXES:
        if key.endswith(suffix):
            return key[: -len(suffix)].replace("_", " "), unit
    return key.replace("_", " "), ""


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
    p_exceed_upper : float
        One-sided Clopper-Pearson upper bound at that confidence (the bound
        passes exactly when this is <= 1 - probability).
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

    @property
    def outcome(self) -> str:
        """``"pass"``, ``"fail"`` or ``"undetermined"`` (bound not formed)."""
        if not self.nominal_passed:
            return "fail"
        st = self.statistics
        if st is None:
            return "pass"
        if st.passed is None:
            return "undetermined"
        return "pass" if st.passed else "fail"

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

    @property
    def outcome(self) -> str:
        """``"pass"`` when every row passes, else ``"fail"``."""
        return "pass" if all(r.passed for r in self.rows) else "fail"

    @property
    def passed(self) -> bool:
        return self.outcome == "pass"

    def exit_code(self) -> int:
        """0 when every requirement passes, 4 otherwise (fail or undetermined)."""
        return EXIT_PASS if self.passed else EXIT_FAIL

    def to_json(self) -> dict:
        """A plain, JSON-able dict (units as in the key names; inf/NaN -> None)."""
        req = self.requirements
        rows = []
        for r in self.rows:
            label, unit = label_and_unit(r.key)
            d = {"key": r.key, "label": label, "unit": unit, "side": r.side, "limit": r.limit,
                 "source": r.source, "nominal": _json_float(r.nominal),
                 "margin": _json_float(r.margin),
                 "relative_margin": _json_float(r.relative_margin),
                 "nominal_passed": r.nominal_passed, "outcome": r.outcome, "passed": r.passed,
                 "note": r.note}
            st = r.statistics
            if st is not None:
                d["bound"] = {"value": _json_float(st.value), "rank": st.rank, "n": st.n,
                              "n_failed": st.n_failed, "min_samples": st.min_samples,
                              "margin": _json_float(st.margin),
                              "relative_margin": _json_float(st.relative_margin),
                              "passed": st.passed, "note": st.note,
                              "infinite": st.value is not None and not math.isfinite(st.value)}
                d["exceedance"] = {"count": st.exceed, "n": st.n, "p": _json_float(st.p_exceed),
                                   "ci_low": _json_float(st.ci_low),
                                   "ci_high": _json_float(st.ci_high),
                                   "ci_confidence": req.confidence,
                                   "ci_method": "clopper-pearson",
                                   "upper_one_sided": _json_float(st.p_exceed_upper)}
            rows.append(d)
        return {"requirements": req.source, "vehicle": self.vehicle, "model": self.model,
                "probability": req.probability, "confidence": req.confidence,
                "samples": self.n_samples, "seed": self.seed, "failed_samples": self.n_failed,
                "status_counts": dict(self.status_counts),
                "failed_sample_rule": FAILED_SAMPLE_RULE, "outcome": self.outcome,
                "passed": self.passed, "exit_code": self.exit_code(), "rows": rows,
                "notes": list(self.notes)}

    def format_table(self) -> str:
        """Aligned text: one line per requirement, then the overall verdict."""
        return _format_verdict(self)


# ==========================================================================
# Evaluation
# ==========================================================================
def _statistics(side: str, limit: float, values: np.ndarray, failed: np.ndarray,
                p: float, c: float) -> StatisticalCheck:
    """Order-statistic bound and exceedance of one requirement side."""
    n = int(values.size)
    f = int(failed.sum())
    worst = math.inf if side == "max" else -math.inf
    x = np.where(failed, worst, values)
    n_min = orderstats.min_samples(p, c)
    beyond = (x > limit) if side == "max" else (x < limit)
    k = int(beyond.sum())                       # failed samples are beyond by construction
    lo, hi = binomial_interval(k, n, c) if n else (math.nan, math.nan)
    up = orderstats.exceedance_upper_bound(k, n, c) if n else math.nan
    rank = (orderstats.upper_bound_rank if side == "max" else orderstats.lower_bound_rank)(n, p, c)
    if rank is None:
        return StatisticalCheck(n, f, None, None, n_min, None, None, None, k,
                                k / n if n else math.nan, lo, hi, up,
                                note=f"N too small: need >= {n_min} samples (have {n})")
    value = float(np.sort(x)[rank - 1])
    margin = _margin(side, limit, value)
    note = ""
    if not math.isfinite(value):
        note = f"the bound's rank {rank} of {n} falls on a failed sample ({f} failed)"
    passed = bool(margin >= 0.0)
    return StatisticalCheck(n, f, rank, value, n_min, margin, _relative(margin, limit), passed,
                            k, k / n, lo, hi, up, note=note)


def _available(nominal, samples) -> set:
    keys = set()
    if nominal:
        keys |= {k for k, v in nominal.items() if isinstance(v, (int, float))}
    if samples is not None:
        keys |= set(samples.columns)
    return keys


def _status_counts(status: np.ndarray) -> dict:
    from .sweeps import _status_text

    codes, counts = np.unique(status[status != 0], return_counts=True)
    return {_status_text(int(c)): int(n) for c, n in zip(codes, counts)}


def _row(lim: Limit, side: str, nominal, nominal_note: str, samples, req,
         recontact: str = "") -> VerdictRow:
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
        st = _statistics(side, limit, vals, failed, req.probability, req.confidence)
    return VerdictRow(lim.key, side, limit, lim.source, value, margin, rel, ok, st, note)


def evaluate(requirements: Requirements, nominal: dict | None, samples=None, *,
             vehicle: str = "", model: str = "", seed: int | None = None,
             nominal_error: str = "") -> Verdict:
    """Check requirements against a nominal summary and optional samples.

    Parameters
    ----------
    requirements : Requirements
    nominal : dict or None
        Headline key -> value (e.g. ``SeparationResult.summary()``); None or
        {} when the nominal run failed (every row then fails nominally).
    samples : Table, optional
        A :class:`~stagesep_core.montecarlo.MonteCarloResult` (or any table
        with ``columns``, ``column(key)`` and ``status``).
    vehicle, model : str
        Names for the report (default: from ``nominal``/``samples``).
    seed : int, optional
        Monte Carlo seed, for the report (default ``samples.seed``).
    nominal_error : str
        Why the nominal run has no numbers (shown in each row's note).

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
    avail = _available(nominal, samples)
    for lim in requirements.limits:
        if (nominal and lim.key not in nominal) or (samples is not None
                                                      and lim.key not in samples.columns):
            raise InputError(f"{requirements.source}: limits.{lim.key}", lim.key,
                             "is not an output of this model and version; available: "
                             + ", ".join(sorted(avail)))
    note = f"nominal run failed: {nominal_error}" if not nominal else ""
    t_rc = float((nominal or {}).get("t_recontact_s", math.nan))
    recontact = (f"nominal recontact at t = {t_rc:.4g} s (the stages close again): an "
                 "exceedance of every requirement") if math.isfinite(t_rc) else ""
    rows = [_row(lim, side, nominal, note, samples, requirements, recontact)
            for lim in requirements.limits for side in lim.sides]
    v = Verdict(rows=rows, requirements=requirements,
                vehicle=vehicle or str((nominal or {}).get("vehicle", "")),
                model=model or str((nominal or {}).get("model", getattr(samples, "model", ""))),
                seed=seed if seed is not None else getattr(samples, "seed", None))
    if samples is not None:
        status = np.asarray(samples.status)
        v.n_samples, v.n_failed = int(status.size), int(np.sum(status != 0))
        v.status_counts = _status_counts(status)
        if v.n_failed:
            v.notes.append(f"{v.n_failed} of {v.n_samples} samples failed "
                           f"({', '.join(f'{t}: {n}' for t, n in v.status_counts.items())}); "
                           + FAILED_SAMPLE_RULE)
    return v


def check(vehicle, requirements, samples: int = 0, seed: int = 0, dispersions=None,
          model: str = "exact", executor=None, progress=None) -> Verdict:
    """Run the nominal separation (and a Monte Carlo) and check requirements.

    Parameters
    ----------
    vehicle : Vehicle or path
        Nominal vehicle (a TOML path is read with ``load_vehicle``).
    requirements : Requirements or path
        Limits (a TOML path is read with :func:`load_requirements`).
    samples : int
        Monte Carlo samples (0: nominal only).
    seed : int
        Monte Carlo seed.
    dispersions : dict, path or None
        As in :func:`stagesep_core.montecarlo.monte_carlo` (None: defaults).
    model : str
        Model of both the nominal run and the samples.
    executor, progress
        As in :func:`~stagesep_core.montecarlo.monte_carlo`.

    Returns
    -------
    Verdict

    Raises
    ------
    InputError
        Bad vehicle, requirements, dispersions or options (exit code 2).
    """
    from .montecarlo import monte_carlo
    from .simulate import SeparationStalled, simulate
    from .sweeps import _check_model

    _check_model(model)
    if not isinstance(vehicle, Vehicle):
        from .vehicle_io import load_vehicle

        vehicle = load_vehicle(vehicle)
    if not isinstance(requirements, Requirements):
        requirements = load_requirements(requirements)
    if isinstance(samples, bool) or int(samples) != samples or samples < 0:
        raise InputError("--samples", samples, "must be a whole number >= 0")
    try:
        nominal, error = simulate(vehicle, model=model).summary(), ""
    except SeparationStalled as exc:
        nominal, error = None, str(exc)
    mc = None
    if samples:
        mc = monte_carlo(int(samples), seed, dispersions=dispersions, vehicle=vehicle,
                         model=model, executor=executor, progress=progress)
    return evaluate(requirements, nominal, mc, vehicle=vehicle.name, model=model,
                    seed=seed if samples else None, nominal_error=error)


# ==========================================================================
# Text table
# ==========================================================================
def _num(x) -> str:
    if x is None:
        return ""
    if not math.isfinite(x):
        return "inf" if x > 0 else ("-inf" if x < 0 else "nan")
    return f"{x:.4g}"


def _margin_text(m, rel) -> str:
    if m is None:
        return ""
    text = _num(m)
    if rel is not None and math.isfinite(rel):
        text += f" ({100.0 * rel:.0f}%)"
    return text


def _cells(r: VerdictRow, with_stats: bool) -> list:
    label, unit = label_and_unit(r.key)
    op = "<=" if r.side == "max" else ">="
    cells = [label, unit, f"{op} {r.limit:g}", _num(r.nominal) if math.isfinite(r.nominal) else
             "failed", _margin_text(r.margin, r.relative_margin)]
    st = r.statistics
    if with_stats:
        if st is None or st.rank is None:
            cells += [f"N too small: need >= {st.min_samples}" if st else "", "", ""]
        else:
            cells += [_num(st.value), f"{st.rank}/{st.n}", _margin_text(st.margin,
                                                                        st.relative_margin)]
        cells += [f"{st.exceed}/{st.n} = {st.p_exceed:.3g}", f"[{st.ci_low:.2g}, {st.ci_high:.2g}]"]
    cells.append({"pass": "pass", "fail": "FAIL", "undetermined": "undetermined"}[r.outcome])
    return cells


def _row_notes(rows) -> list:
    """Row notes, each text once, prefixed by the rows it concerns unless all."""
    groups = {}
    for r in rows:
        for n in (r.note, r.statistics.note if r.statistics else ""):
            if n:
                label = label_and_unit(r.key)[0]
                groups.setdefault(n, [])
                if label not in groups[n]:
                    groups[n].append(label)
    every = {label_and_unit(r.key)[0] for r in rows}
    return [n if set(labels) == every else f"{'; '.join(labels)}: {n}"
            for n, labels in groups.items()]


def _format_verdict(v: Verdict) -> str:
    req = v.requirements
    with_stats = any(r.statistics is not None for r in v.rows)
    head = ["requirement", "unit", "limit", "nominal", "margin"]
    if with_stats:
        head += ["bound", "rank", "margin", "P(exceed)", f"{100 * req.confidence:g} % CI"]
    head.append("verdict")
    table = [head] + [_cells(r, with_stats) for r in v.rows]
    widths = [max(len(row[j]) for row in table) for j in range(len(head))]
    left = {0, 1, len(head) - 1}
    lines = [f"Separation verdict: {v.vehicle}, model {v.model}, requirements {req.source}"]
    if with_stats:
        seed = "" if v.seed is None else f", seed {v.seed}"
        lines.append(f"Bound: {100 * req.probability:g} % coverage at {100 * req.confidence:g} % "
                     f"confidence (order statistics); {v.n_samples} samples{seed}, "
                     f"{v.n_failed} failed")
    for row in table:
        lines.append("  ".join(c.ljust(w) if j in left else c.rjust(w)
                               for j, (c, w) in enumerate(zip(row, widths))).rstrip())
    lines += [f"note: {n}" for n in v.notes] + [f"note: {n}" for n in _row_notes(v.rows)]
    counts = {o: sum(r.outcome == o for r in v.rows) for o in ("fail", "undetermined")}
    if v.passed:
        lines.append(f"verdict: PASS (all {len(v.rows)} requirements met)")
    else:
        why = ", ".join(f"{n} {'failed' if o == 'fail' else o}" for o, n in counts.items() if n)
        lines.append(f"verdict: FAIL ({why} of {len(v.rows)} requirements)")
    return "\n".join(lines)
