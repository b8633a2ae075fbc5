"""Order-statistic tolerance bounds: ranks against exact binomial sums, the
minimum sample size, coverage on a known distribution, the exceedance duality."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.stats import norm

from stagesep_core import orderstats as os_
from stagesep_core.inputs.vehicle import InputError


def exact_rank(n: int, p: float, c: float):
    """Smallest r with P(Binom(n, p) <= r - 1) >= c, i.e. P(Binom(n, p) >= r) <= 1 - c,
    in exact integer arithmetic (p and c taken as the decimals they are written as),
    summing the pmf C(n, k) p^k (1 - p)^(n - k) (math.comb) from k = n down; also the
    exact cdf at the answer and one rank below (for near-tie diagnostics)."""
    fp, fc = Fraction(str(p)), Fraction(str(c))
    a, d = fp.numerator, fp.denominator
    b = d - a
    dn = d ** n
    limit = (fc.denominator - fc.numerator) * dn        # (1 - c) D^n, times c's denominator
    best = cdf_at = cdf_below = None
    tail = 0
    for r in range(n, 0, -1):
        tail += math.comb(n, r) * a ** r * b ** (n - r)  # D^n P(Binom = r)
        if tail * fc.denominator <= limit:
            best, cdf_at = r, 1 - Fraction(tail, dn)
        else:
            cdf_below = 1 - Fraction(tail, dn)
            break
    return best, cdf_at, cdf_below


GRID = [(n, p, c) for n in (1, 2, 5, 10, 22, 50, 100, 299, 1000, 1704, 1705, 2000, 3000)
        for p in (0.5, 0.9, 0.95, 0.99, 0.99865) for c in (0.5, 0.9, 0.95, 0.99)]


def test_upper_rank_matches_a_direct_binomial_sum():
    mismatches = []
    for n, p, c in GRID:
        got = os_.upper_bound_rank(n, p, c)
        want, cdf_at, cdf_below = exact_rank(n, p, c)
        if got != want:
            # only a floating-point near-tie could excuse a difference
            near = [abs(float(x) - c) for x in (cdf_at, cdf_below) if x is not None]
            mismatches.append((n, p, c, got, want, min(near) if near else None))
    assert not mismatches, mismatches


def test_rank_is_the_smallest_that_reaches_the_confidence():
    from scipy.stats import binom

    for n, p, c in GRID:
        r = os_.upper_bound_rank(n, p, c)
        if r is None:
            assert binom.cdf(n - 1, n, p) < c
            continue
        assert binom.cdf(r - 1, n, p) >= c - 1e-12
        if r > 1:
            assert binom.cdf(r - 2, n, p) < c


def test_min_samples_closed_form():
    assert os_.min_samples(0.99865, 0.90) == 1705
    assert os_.min_samples(0.9, 0.9) == 22
    assert os_.min_samples(0.99, 0.95) == 299
    for p in (0.5, 0.9, 0.95, 0.99, 0.99865, 0.9999):
        for c in (0.5, 0.9, 0.95, 0.99):
            n = os_.min_samples(p, c)
            fp, fc = Fraction(p), Fraction(c)
            assert 1 - fp ** n >= fc                       # the sample maximum bounds it
            assert n == 1 or 1 - fp ** (n - 1) < fc        # one fewer does not
            assert n == math.ceil(math.log(1 - c) / math.log(p)) or n == 1
            assert os_.upper_bound_rank(n, p, c) == n
            if n > 1:
                assert os_.upper_bound_rank(n - 1, p, c) is None
                assert os_.lower_bound_rank(n - 1, p, c) is None
            assert os_.lower_bound_rank(n, p, c) == 1


def test_lower_bound_mirrors_the_upper():
    rng = np.random.default_rng(4)
    for n in (22, 100, 1705, 3000):
        x = rng.standard_normal(n)
        for p, c in ((0.9, 0.9), (0.99865, 0.9), (0.95, 0.5)):
            r = os_.upper_bound_rank(n, p, c)
            s = os_.lower_bound_rank(n, p, c)
            assert (r is None) == (s is None)
            if r is None:
                assert os_.bound(x, p, c, "lower") is None
                continue
            assert s == n + 1 - r
            assert os_.bound(x, p, c, "lower") == -os_.bound(-x, p, c, "upper")
            assert os_.bound(x, p, c, "upper") == np.sort(x)[r - 1]


def _coverage(side, rank, n, p, reps, seed):
    """Fraction of repetitions where the rank-th order statistic of n standard normals
    lies on the safe side of the true quantile."""
    x = np.sort(np.random.default_rng(seed).standard_normal((reps, n)), axis=1)[:, rank - 1]
    return float(np.mean(x >= norm.ppf(p))) if side == "upper" else float(np.mean(x <= norm.ppf(1 - p)))


@pytest.mark.parametrize("side", ["upper", "lower"])
def test_coverage_on_standard_normal_samples(side):
    from scipy.stats import binom

    n, p, c, reps = 60, 0.9, 0.9, 4000
    r = os_.upper_bound_rank(n, p, c)
    rank = r if side == "upper" else os_.lower_bound_rank(n, p, c)
    expected = binom.cdf(r - 1, n, p)           # >= c by construction
    assert expected >= c
    cov = _coverage(side, rank, n, p, reps, seed=11)
    se = math.sqrt(expected * (1 - expected) / reps)
    assert abs(cov - expected) < 4 * se
    # one rank closer to the centre no longer reaches the confidence
    closer = rank - 1 if side == "upper" else rank + 1
    below = binom.cdf(r - 2, n, p)
    assert below < c
    cov_closer = _coverage(side, closer, n, p, reps, seed=11)
    assert abs(cov_closer - below) < 4 * math.sqrt(below * (1 - below) / reps)
    assert cov_closer < c


def test_exceedance_duality_with_the_order_statistic():
    """X_(r) <= L  <=>  one-sided Clopper-Pearson upper bound on P(X > L) <= 1 - p."""
    rng = np.random.default_rng(2)
    checked = 0
    for n in (1705, 2000, 3000, 6000):
        x = np.round(rng.standard_normal(n), 2)        # rounded: ties included
        for p, c in ((0.99865, 0.9), (0.99, 0.95), (0.9, 0.9)):
            b = os_.bound(x, p, c, "upper")
            for lim in np.quantile(x, [0.9, 0.99, 0.995, 0.999, 1.0]) + np.array([0, 0, 0, 0, 0.01]):
                k = int(np.sum(x > lim))
                assert (b <= lim) == (os_.exceedance_upper_bound(k, n, c) <= 1 - p), (n, p, c, lim)
                checked += 1
    assert checked == 60


def test_exceedance_upper_bound_values():
    from scipy.stats import binom

    for k, n, c in ((0, 10, 0.9), (3, 50, 0.95), (7, 2000, 0.9)):
        u = os_.exceedance_upper_bound(k, n, c)
        assert binom.cdf(k, n, u) == pytest.approx(1 - c, rel=1e-9)
    assert os_.exceedance_upper_bound(0, 10, 0.9) == pytest.approx(1 - 0.1 ** 0.1)
    assert os_.exceedance_upper_bound(5, 5, 0.9) == 1.0
    assert math.isnan(os_.exceedance_upper_bound(0, 0, 0.9))


@pytest.mark.parametrize("p,c", [(1.0, 0.9), (0.0, 0.9), (0.9, 1.0), (0.9, -0.1), (float("nan"), 0.9),
                                 (True, 0.9), ("0.9", 0.9)])
def test_levels_outside_0_1_are_rejected(p, c):
    with pytest.raises(InputError, match="probability|confidence"):
        os_.upper_bound_rank(100, p, c)
    with pytest.raises(InputError):
        os_.min_samples(p, c)


def test_bad_counts_values_and_side():
    with pytest.raises(InputError, match="n = -1"):
        os_.upper_bound_rank(-1, 0.9, 0.9)
    with pytest.raises(InputError, match="n = 2.5"):
        os_.upper_bound_rank(2.5, 0.9, 0.9)
    assert os_.upper_bound_rank(0, 0.9, 0.9) is None
    with pytest.raises(InputError, match="non-finite"):
        os_.bound([1.0, float("nan"), 2.0], 0.5, 0.5)
    with pytest.raises(InputError, match="side"):
        os_.bound([1.0, 2.0], 0.5, 0.5, side="both")
    with pytest.raises(InputError, match="k = 3"):
        os_.exceedance_upper_bound(3, 2, 0.9)


def _brute_samples_to_decide(k, n, p, c, limit=60_000):
    """The definition read literally: the first N >= max(n, 1) at which round(q N) decides."""
    if os_.decide(k, n, p, c) != "undetermined":
        return None
    q = k / n if n else 0.0
    for m in range(max(n, 1), limit):
        if os_.decide(min(m, int(round(q * m))), m, p, c) != "undetermined":
            return m
    return "beyond"


def test_samples_to_decide_is_the_minimum_of_its_definition():
    """Issue 22: 1/2,000 at 90 % (p = 0.99865) gave 3,942; the first N that decides is 2,880
    (the rule is not monotone in N, the old bisection assumed it was)."""
    assert os_.samples_to_decide(1, 2000, 0.99865, 0.90) == 2880
    rng = np.random.default_rng(22)
    checked = 0
    for _ in range(60):
        p = float(rng.choice([0.99, 0.995, 0.999, 0.99865]))
        c = float(rng.choice([0.90, 0.95, 0.9833]))
        n = int(rng.integers(0, 3000))
        k = int(rng.integers(0, 6)) if n else 0
        want = _brute_samples_to_decide(k, n, p, c)
        if want == "beyond":
            continue
        assert os_.samples_to_decide(k, n, p, c) == want, (k, n, p, c)
        checked += 1
    assert checked >= 40
