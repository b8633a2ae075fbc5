"""Evaluating a verdict: requirements against a nominal summary and samples (no model run).

Margins are positive on the safe side: ``limit - value`` for a max-limit, ``value - limit``
for a min-limit; the relative margin divides by ``|limit|`` (None for a zero limit).  The
statistics of each row are :mod:`..statistics`' (order statistics, Clopper-Pearson bounds,
the joint statement); a failed sample follows :data:`~.types.FAILED_SAMPLE_RULE`.
"""

from __future__ import annotations

import math

import numpy as np

from ...inputs import statuses
from ...inputs.vehicle import InputError
from ..requirements import Limit, Requirements
from ..statistics import orderstats
from ..statistics.binomial import binomial_interval
from ..statistics.joint import joint_exceedance
from .types import FAILED_SAMPLE_RULE, StatisticalCheck, Verdict, VerdictRow

__all__ = ["evaluate"]


def _margin(side: str, limit: float, value: float) -> float:
    return limit - value if side == "max" else value - limit


def _relative(margin: float, limit: float):
    return None if limit == 0.0 else margin / abs(limit)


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
