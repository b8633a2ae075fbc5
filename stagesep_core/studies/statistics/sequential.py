"""Sequential sampling of a verdict: draw samples in batches until every requirement is decided.

The rule (a group-sequential design with Bonferroni alpha spending)
    The looks are planned before any sample is drawn: sample counts
    ``N_1 < N_2 < ... < N_K = M`` (:func:`look_schedule`), N_1 the smallest
    multiple of 1000 at which zero exceedances already demonstrate the
    requirement, then doubling, the last look at the maximum M.  At each look
    every requirement is tested with the one-sided Clopper-Pearson bounds at
    the per-look confidence ``c_K = 1 - (1 - c) / K``
    (:func:`stagesep_core.studies.orderstats.decide`): *pass* when the upper bound on
    P(exceed) is <= 1 - p, *fail* when the lower bound is > 1 - p.  A decided
    requirement stays decided; sampling stops when all are decided or at M.

Why it is valid
    Let q be a requirement's true exceedance probability.  If q > 1 - p, a
    wrong *pass* needs the upper bound of some look to fall to <= 1 - p; at
    each look that has probability <= (1 - c) / K (the Clopper-Pearson bound
    is exact-conservative), so over the K looks, whatever their dependence,
    at most (1 - c) (Bonferroni).  The same holds for a wrong *fail* when
    q <= 1 - p.  Both error rates are therefore <= 1 - c, as for one fixed-N
    test at confidence c; the price is the smaller per-look confidence.
    ``tests/test_sequential.py`` measures both rates by simulation on a
    Bernoulli whose q is the limit itself (the worst case), and shows that
    re-testing at c at every look, without the spending, exceeds them.

Samples stay reproducible per index: look j runs samples N_(j-1)..N_j - 1
(``monte_carlo(..., first_sample=N_(j-1))``), so sample k is the same
whatever the schedule.
"""

from __future__ import annotations

import math

import numpy as np

from . import orderstats
from ...inputs.parameters import InputError

__all__ = ["DEFAULT_MAX_SAMPLES", "look_schedule", "decide_counts", "concatenate"]

#: Default largest sample count of ``check --samples auto``.
DEFAULT_MAX_SAMPLES = 100_000


def look_schedule(p: float, c: float, max_samples: int = DEFAULT_MAX_SAMPLES) -> tuple:
    """Planned looks and the per-look confidence of the sequential rule.

    Parameters
    ----------
    p, c : float
        Coverage and confidence of the requirements, in (0, 1).
    max_samples : int
        Largest sample count M (>= 1): the last look.

    Returns
    -------
    (looks, c_look) : (tuple of int, float)
        Increasing sample counts ending at M, and ``1 - (1 - c) / len(looks)``.
    """
    if isinstance(max_samples, bool) or int(max_samples) != max_samples or max_samples < 1:
        raise InputError("--max-samples", max_samples, "must be a whole number >= 1")
    m = int(max_samples)
    k = 1
    while True:                         # K fixes c_look, c_look fixes N_1, N_1 fixes K
        c_look = 1.0 - (1.0 - c) / k
        first = 1000 * math.ceil(orderstats.min_samples(p, c_look) / 1000)
        looks = []
        n = first
        while n < m:
            looks.append(n)
            n *= 2
        looks.append(m)
        if len(looks) <= k:            # K >= the looks taken: Bonferroni holds
            return tuple(looks), c_look
        k += 1


def decide_counts(counts, n: int, p: float, c_look: float) -> list:
    """``decide(k, n, p, c_look)`` for each exceedance count of ``counts``."""
    return [orderstats.decide(int(k), int(n), p, c_look) for k in counts]


def concatenate(parts):
    """One :class:`~stagesep_core.studies.montecarlo.MonteCarloResult` of consecutive runs."""
    import dataclasses

    first = parts[0]
    offset, reasons = 0, {}
    for t in parts:
        reasons.update({offset + r: why for r, why in t.reasons.items()})
        offset += len(t)
    return dataclasses.replace(first, data=np.concatenate([t.data for t in parts]),
                               status=np.concatenate([t.status for t in parts]),
                               reasons=reasons)
