"""Binomial proportions: the one definition of the Clopper-Pearson bounds and intervals.

Every confidence statement on a count of k exceedances in n samples comes from here: the
one-sided bounds of a verdict (:func:`upper_bound`, :func:`lower_bound`, at the
quantile level given) and the two-sided interval of a Monte Carlo's exceedance
(:func:`binomial_interval`: Clopper-Pearson, each end at (1 - c)/2, or Wilson's score).
"""

from __future__ import annotations

import math

import numpy as np

from ...inputs.parameters import InputError, as_number

__all__ = ["upper_bound", "lower_bound", "binomial_interval", "check_confidence", "check_count",
           "check_level", "whole_number"]


def check_level(name: str, value) -> float:
    """A probability or confidence strictly inside (0, 1)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InputError(name, value, "must be a number in (0, 1)")
    x = float(value)
    if not (math.isfinite(x) and 0.0 < x < 1.0):
        raise InputError(name, value, "must lie strictly between 0 and 1")
    return x


def check_count(name: str, value) -> int:
    """A whole count >= 0 (an int, not a bool or a float)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise InputError(name, value, "must be a whole number >= 0")
    return int(value)


def whole_number(name, value, lo) -> int:
    """A whole number >= lo (booleans and strings refused; 3.0 accepted)."""
    x = as_number(name, value)
    if not (math.isfinite(x) and x == int(x) and x >= lo):
        raise InputError(name, value, f"must be a whole number >= {lo}")
    return int(value) if isinstance(value, (int, np.integer)) else int(x)


def check_confidence(confidence) -> float:
    """A two-sided confidence level in (0, 1)."""
    x = as_number("confidence", confidence)
    if not 0.0 < x < 1.0:
        raise InputError("confidence", confidence, "must be in (0, 1), e.g. 0.95")
    return x


def upper_bound(k: int, n: int, level: float) -> float:
    """Clopper-Pearson upper bound of k in n at quantile ``level`` of Beta(k + 1, n - k):
    P(Binom(n, bound) <= k) = 1 - level (1 when k = n; NaN when n = 0)."""
    from scipy.special import betaincinv

    if n == 0:
        return float("nan")
    return 1.0 if k == n else float(betaincinv(k + 1, n - k, level))


def lower_bound(k: int, n: int, level: float) -> float:
    """Clopper-Pearson lower bound of k in n at quantile ``level`` of Beta(k, n - k + 1)
    (0 when k = 0; NaN when n = 0)."""
    from scipy.special import betaincinv

    if n == 0:
        return float("nan")
    return 0.0 if k == 0 else float(betaincinv(k, n - k + 1, level))


def binomial_interval(k: int, n: int, confidence: float = 0.95, method: str = "clopper-pearson"):
    """Confidence interval of a binomial proportion k/n.

    Parameters
    ----------
    k, n : int
        Successes and trials (n >= 1).
    confidence : float
        Two-sided confidence level.
    method : {"clopper-pearson", "wilson"}
        Exact (conservative) Clopper-Pearson, or Wilson's score interval.

    Returns
    -------
    (low, high) : tuple of float
    """
    confidence = check_confidence(confidence)
    if method not in ("clopper-pearson", "wilson"):
        raise InputError("method", method, "must be clopper-pearson or wilson")
    k, n = whole_number("k", k, 0), whole_number("n", n, 0)
    if k > n:
        raise InputError("k", k, f"must be <= n = {n} (successes out of n trials)")
    if n == 0:
        return (float("nan"), float("nan"))          # no trials: no interval
    alpha = 1.0 - confidence
    if method == "wilson":
        from scipy.special import ndtri

        z = float(ndtri(1 - alpha / 2))
        p = k / n
        den = 1 + z * z / n
        mid = (p + z * z / (2 * n)) / den
        half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
        return (max(0.0, mid - half), min(1.0, mid + half))
    return (lower_bound(k, n, alpha / 2), upper_bound(k, n, 1 - alpha / 2))
