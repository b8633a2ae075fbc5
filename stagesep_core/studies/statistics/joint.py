"""The joint statement of a verdict: all requirements together.

A sample *exceeds jointly* when it is beyond at least one limit (a failed
sample always is).  The count over N samples gives the one-sided
Clopper-Pearson bounds on P(any requirement violated) and the same three
outcomes as one requirement (:func:`stagesep_core.studies.orderstats.decide`).  Beside
it, Bonferroni: if each of m requirement sides passes at confidence c, all
hold together with confidence at least 1 - m (1 - c).
"""

from __future__ import annotations

import math

import numpy as np

from . import orderstats

__all__ = ["joint_exceedance"]


def joint_exceedance(requirements, samples, c_decide: float) -> dict:
    """The all-requirements statement: samples beyond at least one limit (failed ones
    included), its one-sided bounds and outcome against 1 - p, and the Bonferroni
    confidence that every requirement holds when every row passes."""
    p, c = requirements.probability, requirements.confidence
    status = np.asarray(samples.status)
    any_beyond = np.zeros(status.size, bool)
    n_sides = 0
    for lim in requirements.limits:
        vals = np.asarray(samples.column(lim.key), dtype=float)
        failed = (status != 0) | ~np.isfinite(vals)
        for side in lim.sides:
            limit = float(getattr(lim, side))
            any_beyond |= failed | ((vals > limit) if side == "max" else (vals < limit))
            n_sides += 1
    n, k = int(status.size), int(any_beyond.sum())
    return {"exceedances": k, "samples": n,
            "p_exceed_estimate": k / n if n else math.nan,
            "p_exceed_upper": orderstats.exceedance_upper_bound(k, n, c_decide) if n else math.nan,
            "p_exceed_lower": orderstats.exceedance_lower_bound(k, n, c_decide) if n else math.nan,
            "outcome": orderstats.decide(k, n, p, c_decide), "confidence": c_decide,
            "requirements": n_sides,
            "bonferroni_confidence": max(0.0, 1.0 - n_sides * (1.0 - c))}
