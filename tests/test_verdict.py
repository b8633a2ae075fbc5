"""Verdicts: margins, the order-statistic bound, N too small, failed samples, exit
codes, JSON and text, and check() end to end on the batch engine."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from stagesep_core import orderstats, scanner, simulate
from stagesep_core import montecarlo as mc
from stagesep_core.studies.requirements import Limit, Requirements, parse_requirements
from stagesep_core.runs.result import HEADLINE_KEYS
from stagesep_core.studies.sweeps import Table
from stagesep_core.inputs.vehicle import InputError
from stagesep_core.studies.verdict import (EXIT_FAIL, EXIT_PASS, FAILED_SAMPLE_RULE, check, evaluate,
                                   label_and_unit)

RATE = "upper_lateral_rate_at_rear_release_deg_s"
ANGLE = "relative_angle_at_rear_release_deg"


def reqs(*limits, p=0.99865, c=0.90):
    return Requirements(limits=tuple(limits), probability=p, confidence=c, source="test.toml")


def table(values: dict, status=None):
    keys = list(values)
    data = np.stack([np.asarray(values[k], float) for k in keys], axis=1)
    n = data.shape[0]
    return Table(columns=tuple(keys), data=data,
                 status=np.zeros(n, np.int64) if status is None else np.asarray(status, np.int64))


# ---------------------------------------------------------------- nominal
def test_nominal_margins_signs_and_relative_margins():
    v = evaluate(reqs(Limit(RATE, max=10.0), Limit(ANGLE, min=0.5, max=2.0)),
                 {RATE: 7.5, ANGLE: 0.25, "vehicle": "V", "model": "m"})
    rate, amax, amin = v.rows
    assert (rate.side, rate.margin, rate.relative_margin, rate.nominal_passed) == ("max", 2.5, 0.25, True)
    assert (amax.side, amax.margin, amax.passed) == ("max", 1.75, True)
    assert (amin.side, amin.margin, amin.relative_margin) == ("min", -0.25, -0.5)
    assert amin.outcome == "fail" and not v.passed and v.exit_code() == EXIT_FAIL
    assert (v.vehicle, v.model) == ("V", "m")
    assert rate.statistics is None


def test_all_pass_exits_0_and_a_zero_limit_has_no_relative_margin():
    v = evaluate(reqs(Limit(RATE, max=10.0), Limit(ANGLE, min=0.0)), {RATE: 10.0, ANGLE: 0.3})
    assert v.passed and v.exit_code() == EXIT_PASS      # on the limit is a pass
    assert v.rows[0].margin == 0.0
    assert v.rows[1].relative_margin is None and v.rows[1].margin == pytest.approx(0.3)


def test_non_finite_nominal_fails_and_missing_key_is_bad_input():
    v = evaluate(reqs(Limit(RATE, max=10.0)), {RATE: float("nan")})
    assert v.rows[0].outcome == "fail" and "not finite" in v.rows[0].note
    with pytest.raises(InputError, match="test.toml: limits.clearance_min_ft.*not an output"):
        evaluate(reqs(Limit("clearance_min_ft", min=0.05)), {RATE: 1.0})
    with pytest.raises(InputError, match="not an output"):
        evaluate(reqs(Limit(RATE, max=1.0)), {RATE: 0.5}, table({ANGLE: [1.0, 2.0]}))


# ---------------------------------------------------------------- statistics
def test_bound_is_the_ranked_order_statistic():
    rng = np.random.default_rng(0)
    x = rng.permutation(np.arange(1.0, 3001.0))               # values 1..3000
    v = evaluate(reqs(Limit(RATE, max=2999.5), Limit(ANGLE, min=1.5)), {RATE: 1.0, ANGLE: 2.0},
                 table({RATE: x, ANGLE: x}))
    up, lo = v.rows[0].statistics, v.rows[1].statistics
    r = orderstats.upper_bound_rank(3000, 0.99865, 0.90)
    assert r == 2999                                            # one exceedance allowed
    assert (up.rank, up.value, up.n, up.n_failed) == (r, float(r), 3000, 0)
    assert up.margin == 0.5 and up.passed
    assert up.exceed == 1 and up.p_exceed == pytest.approx(1 / 3000)
    assert (lo.rank, lo.value) == (2, 2.0)                      # mirror image
    assert lo.margin == 0.5 and lo.passed
    assert up.value == orderstats.bound(x, 0.99865, 0.9, "upper")
    assert lo.value == orderstats.bound(x, 0.99865, 0.9, "lower")
    lo_ci, hi_ci = mc.binomial_interval(1, 3000, 0.9)
    assert (up.ci_low, up.ci_high) == (lo_ci, hi_ci)
    assert v.passed


def test_bound_pass_agrees_with_the_exceedance_upper_bound():
    rng = np.random.default_rng(5)
    x = rng.gamma(2.0, size=2500)
    for lim in np.quantile(x, [0.99, 0.998, 0.999, 0.9995, 1.0]):
        st = evaluate(reqs(Limit(RATE, max=float(lim))), {RATE: 0.0}, table({RATE: x})).rows[0].statistics
        assert st.passed == (st.p_exceed_upper <= 1 - 0.99865)


def test_too_few_samples_say_how_many_are_needed():
    x = np.linspace(0.0, 1.0, 200)
    v = evaluate(reqs(Limit(RATE, max=10.0)), {RATE: 0.5}, table({RATE: x}))
    row = v.rows[0]
    assert row.outcome == "undetermined" and not v.passed and v.exit_code() == EXIT_FAIL
    st = row.statistics
    assert st.rank is None and st.value is None and st.min_samples == 1705
    assert st.note == "N too small: need >= 1705 samples (have 200)"
    assert st.exceed == 0 and st.ci_high > 0
    text = v.format_table()
    assert "N too small: need >= 1705" in text and "undetermined" in text
    d = v.to_json()["rows"][0]
    assert d["bound"] is None and d["min_samples"] == 1705 and d["samples_to_decide"] == 1705
    assert d["outcome"] == "undetermined" and d["exceedances"] == 0 and d["samples"] == 200
    # lower levels: 200 samples are enough for 99 % at 50 %
    v2 = evaluate(reqs(Limit(RATE, max=10.0), p=0.99, c=0.5), {RATE: 0.5}, table({RATE: x}))
    assert v2.rows[0].statistics.rank == orderstats.upper_bound_rank(200, 0.99, 0.5) and v2.passed


def test_failed_samples_are_counted_and_ranked_worst():
    n = 3000
    x = np.linspace(0.0, 1.0, n)
    status = np.zeros(n, np.int64)
    status[[10, 20]] = 3                                        # stalled in phase 1
    x[30] = np.nan                                              # ok status, no number
    v = evaluate(reqs(Limit(RATE, max=2.0), Limit(ANGLE, min=-1.0)), {RATE: 0.5, ANGLE: 0.5},
                 table({RATE: x, ANGLE: x}, status))
    up, lo = v.rows[0].statistics, v.rows[1].statistics
    assert up.n == n and up.n_failed == 3 and up.exceed == 3   # all values < 2 pass; failures don't
    assert up.rank == 2999 and up.value == math.inf and not up.passed
    assert "falls on a failed sample (3 failed)" in up.note
    assert lo.value == -math.inf and lo.exceed == 3 and not lo.passed
    assert v.n_failed == 2 and v.n_samples == n
    assert list(v.status_counts.values()) == [2] and "stalled" in next(iter(v.status_counts))
    assert FAILED_SAMPLE_RULE in v.notes[0]
    assert v.exit_code() == EXIT_FAIL
    # with a level whose rank lies below the failures the bound is a real sample
    v9 = evaluate(reqs(Limit(RATE, max=2.0), p=0.99, c=0.9), {RATE: 0.5}, table({RATE: x}, status))
    st = v9.rows[0].statistics
    worst = np.where((status != 0) | ~np.isfinite(x), np.inf, x)
    assert st.value == np.sort(worst)[st.rank - 1] and math.isfinite(st.value) and st.passed
    assert st.exceed == 3


def test_json_is_strict_and_text_has_units():
    x = np.concatenate([np.linspace(0, 9, 1999), [np.nan]])
    v = evaluate(reqs(Limit(RATE, max=10.0, source="capture rate"), Limit(ANGLE, max=1.0)),
                 {RATE: 7.5, ANGLE: 0.8, "vehicle": "Scanner case 1", "model": "corrected"},
                 table({RATE: x, ANGLE: x}))
    d = v.to_json()
    json.dumps(d, allow_nan=False)
    # the angle row: 1000 samples beyond 1 of 2000 -> fail; the rate row: only the NaN
    # sample beyond 10, P(exceed) in [5e-5, 2e-3]: undetermined
    assert d["outcome"] == "fail" and d["exit_code"] == 4 and d["probability"] == 0.99865
    assert d["rows"][0]["source"] == "capture rate" and d["rows"][0]["unit"] == "deg/s"
    assert d["rows"][0]["bound_infinite"] is True and d["rows"][0]["bound"] is None
    assert d["rows"][0]["outcome"] == "undetermined" and d["rows"][0]["samples_to_decide"] > 2000
    assert d["rows"][1]["exceedances"] == sum(x[np.isfinite(x)] > 1.0) + 1
    assert d["rows"][1]["outcome"] == "fail" and d["rows"][1]["samples_to_decide"] is None
    lo, up = d["rows"][0]["p_exceed_lower"], d["rows"][0]["p_exceed_upper"]
    assert lo == orderstats.exceedance_lower_bound(1, 2000, 0.9) and lo < 1 - 0.99865 < up
    assert d["joint"]["exceedances"] == d["rows"][1]["exceedances"]
    assert d["joint"]["outcome"] == "fail" and d["joint"]["bonferroni_confidence"] == pytest.approx(0.8)
    text = v.format_table()
    lines = text.splitlines()
    assert lines[0].startswith("Separation verdict: Scanner case 1, model corrected")
    assert "upper lateral rate at rear release" in text and "deg/s" in text and "<= 10" in text
    assert lines[-1] == "verdict: FAIL (1 failed, 1 undetermined of 2 requirements)"
    assert lines[2].endswith("verdict") and lines[3].endswith("undetermined") and lines[4].endswith("FAIL")
    assert "joint: " in text
    assert label_and_unit("clearance_min_ft") == ("clearance min", "ft")
    assert label_and_unit("upper_momentum_pointing_deg") == ("upper momentum pointing", "deg")


# ---------------------------------------------------------------- check() end to end
def test_check_runs_nominal_and_samples_on_the_batch_engine(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text(f"[limits]\n{RATE} = {{ max = 15.0 }}\n{ANGLE} = {{ max = 2.0 }}\n"
                    "[statistics]\nprobability = 0.95\nconfidence = 0.9\n")
    v = check(scanner(1), path, samples=120, seed=3, model="corrected", progress=False)
    nominal = simulate(scanner(1), model="corrected").summary()
    assert v.rows[0].nominal == nominal[RATE]
    samples = mc.monte_carlo(120, 3, vehicle=scanner(1), model="corrected", progress=False)
    st = v.rows[0].statistics
    assert st.n == 120 and st.rank == orderstats.upper_bound_rank(120, 0.95, 0.9)
    assert st.value == orderstats.bound(samples.column(RATE), 0.95, 0.9)
    assert v.seed == 3 and v.model == "corrected" and v.vehicle == "Scanner case 1"
    only = check(scanner(1), path, model="corrected")
    assert only.passed and only.exit_code() == 0 and only.rows[0].statistics is None


def test_check_with_a_stalled_nominal_and_stalled_samples_fails():
    req = parse_requirements({"limits": {RATE: {"max": 100.0}}, "statistics": {"probability": 0.9}})
    v = check(scanner(1, mu=1.0, dx0=1.0), req, samples=60, seed=0, model="corrected",
              dispersions={"conditions.dx0": mc.Dispersion("conditions.dx0", "uniform", low=1.0, high=30.0)},
              progress=False)
    row = v.rows[0]
    assert math.isnan(row.nominal) and row.outcome == "fail"
    assert row.note.startswith("nominal run failed: separation stalled")
    assert 0 < v.n_failed < 60 and row.statistics.n_failed == v.n_failed
    assert row.statistics.exceed == v.n_failed                  # every finite rate is < 100
    assert v.exit_code() == EXIT_FAIL


def test_check_rejects_bad_options(tmp_path):
    req = parse_requirements({"limits": {RATE: {"max": 10.0}}})
    with pytest.raises(InputError, match="--samples"):
        check(scanner(1), req, samples=-3, model="corrected")
    with pytest.raises(InputError, match="--requirements"):
        check(scanner(1), tmp_path / "none.toml", model="corrected")
    with pytest.raises(InputError, match="--model"):
        check(scanner(1), req, model="nonsense")


def test_every_headline_key_can_be_required():
    # the exact model with the clearance geometry computes every headline key
    import dataclasses
    v = scanner(1)
    v = v.replace(upper=dataclasses.replace(v.upper, aft_end=4.0, aft_radius=0.4),
                  lower=dataclasses.replace(v.lower, forward_end=18.5, bore_radius=0.7))
    nominal = simulate(v, model="exact").summary()
    # (issue 16: spring_energy_ft_lb needs springs; t_recontact_s is NaN unless the stages
    # close again, and a recontact fails every row; issue 23: the watch's numbers need a
    # separation system)
    watch = ("spring_energy_ft_lb", "t_recontact_s", "recontact_at", "t_separation_complete_s",
             "recontact_closing_velocity_ft_s", "gap_min_after_release_ft")
    req = parse_requirements({"limits": {k: {"max": 1e9} for k in HEADLINE_KEYS
                                         if k not in watch}})
    assert evaluate(req, nominal).passed
