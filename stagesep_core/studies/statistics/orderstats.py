"""Distribution-free one-sided tolerance bounds from order statistics.

The question a verdict asks of N Monte Carlo samples of an output X is: "with
confidence c, does the fraction p of all separations stay below (or above) the
limit?"  For any continuous distribution the answer needs no model of the
distribution, only the binomial law of how many samples fall below its
p-quantile x_p (NASA/TP-2010-216447, Hanson and Beard, "Applying Monte Carlo
Simulation to Launch Vehicle Design and Requirements Analysis", sec. on
order statistics; Wilks 1941).

Upper bound
    Sort the samples, X_(1) <= ... <= X_(N).  X_(r) >= x_p exactly when at most
    r - 1 samples lie below x_p, and the number below x_p is Binomial(N, p):

        P(X_(r) >= x_p) = P(Binom(N, p) <= r - 1) = binom.cdf(r - 1, N, p).

    X_(r) is an upper c-confidence bound on x_p for the smallest r with
    ``binom.cdf(r - 1, N, p) >= c`` (:func:`upper_bound_rank`).  No r <= N
    qualifies when ``binom.cdf(N - 1, N, p) = 1 - p**N < c``: N is too small.
    The smallest N that supports the bound uses r = N (the sample maximum):
    ``1 - p**N >= c``, i.e. ``N >= ln(1 - c) / ln p`` (:func:`min_samples`;
    1705 for p = 0.99865, c = 0.90).

Lower bound (the mirror image)
    X_(s) is a lower c-confidence bound on the (1 - p)-quantile, i.e. at least
    the fraction p of the population lies above it with confidence c, for
    ``s = N + 1 - r`` with r the upper-bound rank (:func:`lower_bound_rank`).

In both cases ``p`` is the *coverage* (the fraction of the population on the
safe side of the bound), so one pair (p, c) serves max- and min-limits alike.

For a distribution with ties (atoms) the bounds are conservative: fewer than
the binomial number of samples fall strictly below x_p.

Duality with the exceedance probability: with k samples strictly above a
limit L, ``X_(r) <= L`` holds exactly when the one-sided Clopper-Pearson upper
c-bound on P(X > L) is <= 1 - p (:func:`exceedance_upper_bound`; tested).
"""

from __future__ import annotations

import math

import numpy as np

from ...inputs.parameters import InputError
from .binomial import check_count as _count, check_level as _level, lower_bound, upper_bound

__all__ = [
    "DEFAULT_PROBABILITY",
    "DEFAULT_CONFIDENCE",
    "upper_bound_rank",
    "lower_bound_rank",
    "min_samples",
    "bound",
    "exceedance_upper_bound",
    "exceedance_lower_bound",
    "decide",
    "samples_to_decide",
    "bound_scatter",
]

#: Default coverage: the 3-sigma one-sided normal probability, 99.865 %.
DEFAULT_PROBABILITY = 0.99865
#: Default confidence level of the bound.
DEFAULT_CONFIDENCE = 0.90


def upper_bound_rank(n: int, p: float, c: float) -> int | None:
    """Rank r (ascending, 1-based) of the order statistic that bounds the
    p-quantile from above at confidence c.

    Parameters
    ----------
    n : int
        Number of samples (>= 0).
    p : float
        Coverage probability in (0, 1) (e.g. 0.99865).
    c : float
        Confidence in (0, 1) (e.g. 0.90).

    Returns
    -------
    int or None
        The smallest r in 1..n with ``P(Binom(n, p) <= r - 1) >= c``; None when
        no r qualifies (n < :func:`min_samples`).
    """
    from scipy.stats import binom

    n, p, c = _count("n", n), _level("probability", p), _level("confidence", c)
    if n == 0:
        return None
    alpha = 1.0 - c
    # cdf(k) >= c  <=>  sf(k) <= 1 - c; sf keeps its precision where cdf is ~1.
    k = int(binom.ppf(c, n, p))
    k = min(max(k, 0), n)
    while k > 0 and binom.sf(k - 1, n, p) <= alpha:
        k -= 1
    while k < n and binom.sf(k, n, p) > alpha:
        k += 1
    r = k + 1
    return r if r <= n else None


def lower_bound_rank(n: int, p: float, c: float) -> int | None:
    """Rank s (ascending, 1-based) of the order statistic above which lies at
    least the fraction p of the population, at confidence c.

    ``s = n + 1 - upper_bound_rank(n, p, c)`` (the mirror image); None when n
    is too small.
    """
    r = upper_bound_rank(n, p, c)
    return None if r is None else n + 1 - r


def min_samples(p: float, c: float) -> int:
    """Smallest N for which a one-sided bound at (p, c) exists.

    With r = N (the sample extreme) the bound holds when ``1 - p**N >= c``:
    ``N = ceil(ln(1 - c) / ln p)``.
    """
    p, c = _level("probability", p), _level("confidence", c)
    n = max(1, math.ceil(math.log1p(-c) / math.log(p)))
    # guard the rounding of the closed form at an exact integer
    while n > 1 and 1.0 - p ** (n - 1) >= c:
        n -= 1
    while 1.0 - p ** n < c:
        n += 1
    return n


def bound(values, p: float, c: float, side: str = "upper") -> float | None:
    """One-sided distribution-free tolerance bound of ``values``.

    Parameters
    ----------
    values : array_like
        Samples, all finite (failed samples must be handled by the caller,
        e.g. ranked as the worst values: see :mod:`stagesep_core.studies.verdict`).
    p, c : float
        Coverage and confidence in (0, 1).
    side : {"upper", "lower"}
        ``upper``: with confidence c at least the fraction p of the population
        lies at or below the bound; ``lower``: at or above it.

    Returns
    -------
    float or None
        The order statistic, or None when there are too few samples.
    """
    x = np.asarray(values, dtype=float).ravel()
    if not np.all(np.isfinite(x)):
        raise InputError("values", f"{int(np.sum(~np.isfinite(x)))} non-finite of {x.size}",
                         "must all be finite (count failed samples explicitly)")
    if side == "upper":
        r = upper_bound_rank(x.size, p, c)
    elif side == "lower":
        r = lower_bound_rank(x.size, p, c)
    else:
        raise InputError("side", side, "must be 'upper' or 'lower'")
    if r is None:
        return None
    return float(np.partition(x, r - 1)[r - 1])


def exceedance_upper_bound(k: int, n: int, c: float) -> float:
    """One-sided Clopper-Pearson upper c-confidence bound on a probability
    observed as k successes in n trials (1 when k = n; NaN when n = 0)."""
    k, n, c = _count("k", k), _count("n", n), _level("confidence", c)
    if k > n:
        raise InputError("k", k, f"must be <= n = {n}")
    return upper_bound(k, n, c)


def exceedance_lower_bound(k: int, n: int, c: float) -> float:
    """One-sided Clopper-Pearson lower c-confidence bound on a probability
    observed as k successes in n trials (0 when k = 0; NaN when n = 0)."""
    k, n, c = _count("k", k), _count("n", n), _level("confidence", c)
    if k > n:
        raise InputError("k", k, f"must be <= n = {n}")
    return lower_bound(k, n, 1.0 - c)


def decide(k: int, n: int, p: float, c: float) -> str:
    """Outcome of "P(exceed) <= 1 - p" from k exceedances in n samples at confidence c.

    ``"pass"`` when the one-sided upper Clopper-Pearson bound is <= 1 - p
    (demonstrated; the same as the order-statistic bound within the limit),
    ``"fail"`` when the one-sided lower bound is > 1 - p (violated with
    confidence c), else ``"undetermined"`` (the data cannot decide).
    """
    p = _level("probability", p)
    if n and exceedance_upper_bound(k, n, c) <= 1.0 - p:
        return "pass"
    if n and exceedance_lower_bound(k, n, c) > 1.0 - p:
        return "fail"
    return "undetermined"


def samples_to_decide(k: int, n: int, p: float, c: float, cap: int = 10**9) -> int | None:
    """The N that would likely decide an undetermined requirement.

    The smallest N at which the expected count ``round(q N)``, with q the
    observed rate k/n, decides it (:func:`decide`); with k = 0 that is
    :func:`min_samples`.  None when already decided, when q = 1 - p exactly
    (no N decides), or beyond ``cap``.
    """
    p, c = _level("probability", p), _level("confidence", c)
    if decide(k, n, p, c) != "undetermined":
        return None
    q = k / n if n else 0.0
    if q == 1.0 - p:
        return None

    def decided(m: int) -> bool:
        return decide(min(m, int(round(q * m))), m, p, c) != "undetermined"

    hi = max(n, 1)
    while not decided(hi):
        hi *= 2
        if hi > cap:
            return None
    lo = max(n, 1)                      # undecided here (or n = 0)
    while hi - lo > max(1, lo // 1000):     # to 0.1 %: the count is rounded anyway
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if decided(mid) else (mid, hi)
    return int(hi)


def bound_scatter(sorted_values, rank: int, level: float = 0.90) -> tuple:
    """Range of the order-statistic bound over repeated Monte Carlos of the same N.

    The bound X_(r) of N samples is F^-1(U_(r)) with U_(r) ~ Beta(r, N + 1 - r);
    its central ``level`` range is F^-1 at that Beta's quantiles, estimated
    here by the samples' own order statistics at those levels.  An end whose
    level lies beyond the sample extremes cannot be estimated and is None
    (the upper end of a bound that is the sample maximum).

    Parameters
    ----------
    sorted_values : array_like
        All N samples sorted ascending (failed samples as +-inf).
    rank : int
        Rank r of the bound (1-based).
    level : float
        Central probability of the range.

    Returns
    -------
    (low, high) : tuple of float or None
    """
    from scipy.special import betaincinv

    x = np.asarray(sorted_values, dtype=float)
    n = x.size
    level = _level("level", level)
    out = []
    for tail in ((1.0 - level) / 2.0, (1.0 + level) / 2.0):
        u = float(betaincinv(rank, n + 1 - rank, tail))
        j = math.ceil(n * u)            # the empirical u-quantile is X_(ceil(N u))
        out.append(float(x[j - 1]) if 1 <= j <= n and u < 1.0 - 0.5 / n else None)
    return tuple(out)
