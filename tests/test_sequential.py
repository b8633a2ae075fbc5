"""The sequential rule of ``check --samples auto``: its error rates on a known Bernoulli,
the schedule, the three outcomes, and samples that do not depend on the batching."""

from __future__ import annotations

import numpy as np
import pytest

from stagesep_core import orderstats, scanner
from stagesep_core import montecarlo as mc
from stagesep_core import sequential
from stagesep_core.studies.requirements import parse_requirements
from stagesep_core.inputs.vehicle import InputError
from stagesep_core.studies.verdict import check

RATE = "upper_lateral_rate_at_rear_release_deg_s"


def _run_rule(q, p, c, max_samples, reps, rng, spend=True):
    """Outcomes of the sequential rule on Bernoulli(q) exceedances, ``reps`` times:
    counts at the looks drawn as binomial increments (exact for i.i.d. samples)."""
    looks, c_look = sequential.look_schedule(p, c, max_samples)
    if not spend:
        c_look = c                                  # the naive rule: re-test at c
    steps = np.diff((0,) + looks)
    k = np.cumsum(rng.binomial(steps, q, size=(reps, len(looks))), axis=1)
    out = []
    for row in k:
        decided = "undetermined"
        for n, kk in zip(looks, row):
            decided = orderstats.decide(int(kk), int(n), p, c_look)
            if decided != "undetermined":
                break
        out.append(decided)
    return np.array(out)


@pytest.mark.parametrize("p, c", [(0.99865, 0.90), (0.99, 0.95)])
def test_error_rates_at_the_limit_are_at_most_one_minus_c(p, c):
    # q = 1 - p exactly: the worst case of both errors (a pass says q <= 1-p is
    # demonstrated, which is false only for q > 1-p; at q = 1-p both outcomes are wrong
    # "in the limit"); each rate must stay <= 1 - c within 4 binomial standard errors
    rng = np.random.default_rng(7)
    reps = 4000
    for q in (1 - p, (1 - p) * 1.05, (1 - p) * 0.95):
        got = _run_rule(q, p, c, 100_000, reps, rng)
        se = np.sqrt((1 - c) * c / reps)
        if q >= 1 - p:
            assert np.mean(got == "pass") <= (1 - c) + 4 * se, (q, np.mean(got == "pass"))
        if q <= 1 - p:
            assert np.mean(got == "fail") <= (1 - c) + 4 * se, (q, np.mean(got == "fail"))


def test_without_alpha_spending_the_wrong_fail_rate_exceeds_one_minus_c():
    # the same looks re-tested at c each time: the spending is what keeps the rate
    rng = np.random.default_rng(3)
    p, c, reps = 0.99, 0.90, 4000
    naive = _run_rule(1 - p, p, c, 100_000, reps, rng, spend=False)
    spent = _run_rule(1 - p, p, c, 100_000, reps, rng)
    assert np.mean(naive == "fail") > (1 - c) + 4 * np.sqrt(0.09 / reps)
    assert np.mean(spent == "fail") <= 1 - c


def test_power_decides_clear_cases():
    rng = np.random.default_rng(11)
    p, c = 0.99865, 0.90
    good = _run_rule((1 - p) / 4, p, c, 100_000, 500, rng)
    bad = _run_rule((1 - p) * 4, p, c, 100_000, 500, rng)
    assert np.mean(good == "pass") > 0.95 and np.mean(bad == "fail") > 0.95


def test_schedule_is_planned_and_bonferroni():
    looks, c_look = sequential.look_schedule(0.99865, 0.90, 100_000)
    assert looks[-1] == 100_000 and list(looks) == sorted(set(looks))
    assert all(b == 2 * a for a, b in zip(looks[:-2], looks[1:-1]))
    assert c_look >= 1 - 0.10 / len(looks)
    assert looks[0] >= orderstats.min_samples(0.99865, c_look) and looks[0] % 1000 == 0
    assert sequential.look_schedule(0.99865, 0.9, 500) == ((500,), 0.9)
    with pytest.raises(InputError, match="--max-samples"):
        sequential.look_schedule(0.99865, 0.9, 0)


def test_decide_and_samples_to_decide():
    p, c = 0.99865, 0.90
    assert orderstats.decide(0, 1705, p, c) == "pass"
    assert orderstats.decide(0, 1704, p, c) == "undetermined"
    assert orderstats.decide(20, 2000, p, c) == "fail"
    assert orderstats.samples_to_decide(0, 200, p, c) == orderstats.min_samples(p, c)
    n = orderstats.samples_to_decide(1, 2000, p, c)            # q = 5e-4: pass at about 3900
    assert orderstats.decide(round(n * 5e-4), n, p, c) == "pass"
    assert orderstats.decide(round(0.9 * n * 5e-4), int(0.9 * n), p, c) != "pass"
    assert orderstats.samples_to_decide(20, 2000, p, c) is None  # decided
    lo, up = orderstats.exceedance_lower_bound(3, 1000, c), orderstats.exceedance_upper_bound(3, 1000, c)
    from scipy.stats import binom
    assert binom.sf(2, 1000, lo) == pytest.approx(1 - c, rel=1e-9)   # P(K >= 3 | lo) = 1 - c
    assert binom.cdf(3, 1000, up) == pytest.approx(1 - c, rel=1e-9)


def test_auto_samples_are_the_same_per_index_and_stop_when_decided():
    req = parse_requirements({"limits": {RATE: {"max": 30.0}},
                              "statistics": {"probability": 0.99, "confidence": 0.9}})
    v = check(scanner(1), req, samples="auto", max_samples=3000, seed=2, model="corrected",
              progress=False)
    looks = v.sequential["looks"]
    assert v.outcome == "pass" and v.sequential["stopped_at"] == looks[0] == v.n_samples
    assert v.sequential["reason"] == "every requirement decided"
    assert [h["samples"] for h in v.sequential["history"]] == [looks[0]]
    assert v.sequential["history"][0]["rows"][0]["outcome"] == "pass" and len(v.samples) == looks[0]
    # samples 0..N-1 of the looks equal one fixed run of N samples
    one = mc.monte_carlo(v.n_samples, 2, vehicle=scanner(1), model="corrected", progress=False)
    c_look = v.sequential["confidence_per_look"]
    assert v.rows[0].statistics.value == orderstats.bound(one.column(RATE), 0.99, c_look)
    assert v.rows[0].statistics.exceed == int(np.sum(one.column(RATE) > 30.0))
    with pytest.raises(InputError, match="--max-samples"):
        check(scanner(1), req, samples=100, max_samples=10, model="corrected")


def test_auto_stops_at_the_maximum_when_undecidable():
    # The limit at the 99th percentile of the very samples the verdict draws (sample k from
    # default_rng([seed, k]), whatever the batching): about 1 % exceed at every look, so the
    # interval of P(exceed) straddles 1 - p = 1 % at each of them and only the maximum stops
    # the run.  A rule that stopped early, or called it pass or fail, fails this test.
    n_max = 2000
    looks = sequential.look_schedule(0.99, 0.9, n_max)[0]
    assert len(looks) > 1 and looks[-1] == n_max          # a sequential run: more than one look
    drawn = mc.monte_carlo(n_max, 1, vehicle=scanner(1), model="corrected", progress=False)
    limit = float(np.quantile(drawn.column(RATE)[drawn.status == 0], 0.99))
    req = parse_requirements({"limits": {RATE: {"max": limit}},
                              "statistics": {"probability": 0.99, "confidence": 0.9}})
    v = check(scanner(1), req, samples="auto", max_samples=n_max, seed=1, model="corrected",
              progress=False)
    np.testing.assert_array_equal(v.samples.column(RATE), drawn.column(RATE))  # the premise
    assert v.outcome == "undetermined"
    assert [h["samples"] for h in v.sequential["history"]] == list(looks)   # every look taken
    assert v.sequential["stopped_at"] == n_max
    assert v.sequential["reason"] == "maximum samples reached"
    st = v.rows[0].statistics
    assert st.outcome == "undetermined"
    assert st.p_exceed_lower < 0.01 < st.p_exceed_upper
    assert st.samples_to_decide is None or st.samples_to_decide > n_max
