"""Contributions: standardised regression recovers known coefficients, an input that
does not enter an output gets ~0 share; ±1σ one-at-a-time runs match direct sweeps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stagesep_core import montecarlo as mc
from stagesep_core import scanner
from stagesep_core.studies.contributions import (one_at_a_time, one_sigma_values,
                                         regression_contributions)
from stagesep_core.studies.sweeps import Table, sweep
from stagesep_core.inputs.vehicle import InputError


def synthetic(n=4000, seed=1, noise=0.5):
    """y = 3 x1 - 2 x2 + 0 x3 + noise; x1 ~ N(0, 1), x2 ~ U(0, 6) (σ = √3), x3 ~ N(5, 10),
    x4 constant; plus z = x3 only."""
    rng = np.random.default_rng(seed)
    x1, x2, x3 = rng.standard_normal(n), rng.uniform(0, 6, n), 5 + 10 * rng.standard_normal(n)
    y = 3 * x1 - 2 * x2 + noise * rng.standard_normal(n)
    data = np.stack([np.arange(n), x1, x2, x3, np.full(n, 2.0), y, 0.1 * x3], axis=1)
    return Table(columns=("sample", "x1", "x2", "x3", "x4", "y", "z"), data=data,
                 status=np.zeros(n, np.int64), n_inputs=5)


def test_regression_recovers_known_coefficients_and_shares():
    res = regression_contributions(synthetic(), outputs=["y", "z"])
    y = res["y"]
    assert [r.input for r in y.rows] == ["x2", "x1", "x3"]      # x4 is constant: dropped
    by = {r.input: r for r in y.rows}
    n = y.n
    assert n == 4000 and y.n_excluded == 0
    # OLS standard error of a coefficient ~ noise / (s_x sqrt(n))
    for name, beta, sx in (("x1", 3.0, 1.0), ("x2", -2.0, math.sqrt(3.0)), ("x3", 0.0, 10.0)):
        assert abs(by[name].coefficient - beta) < 5 * 0.5 / (sx * math.sqrt(n))
    var_y = 9 * 1 + 4 * 3 + 0.25
    assert y.r2 == pytest.approx(21 / var_y, abs=0.01)
    assert by["x1"].src == pytest.approx(3 / math.sqrt(var_y), abs=0.02)
    assert by["x2"].src == pytest.approx(-2 * math.sqrt(3) / math.sqrt(var_y), abs=0.02)
    assert by["x1"].share == pytest.approx(9 / 21, abs=0.02)
    assert by["x2"].share == pytest.approx(12 / 21, abs=0.02)
    assert by["x3"].share < 1e-3                                 # does not enter y
    assert sum(r.share for r in y.rows) == pytest.approx(1.0)
    z = {r.input: r for r in res["z"].rows}
    assert res["z"].r2 == pytest.approx(1.0) and z["x3"].share == pytest.approx(1.0)
    assert z["x3"].coefficient == pytest.approx(0.1)


def test_failed_rows_are_excluded_and_counted():
    t = synthetic(n=500)
    t.status[:7] = 13
    t.data[10, t.columns.index("y")] = np.nan
    res = regression_contributions(t, outputs=["y"])["y"]
    assert (res.n, res.n_excluded) == (492, 8)
    assert "R^2" in res.format_table() and "8 excluded" in res.format_table()
    with pytest.raises(InputError, match="column = 'nope'"):
        regression_contributions(t, outputs=["nope"])
    with pytest.raises(InputError, match="usable samples"):
        regression_contributions(synthetic(n=3), outputs=["y"])


def test_regression_on_monte_carlo_samples():
    """μ drives the phase-1 friction peak; u1 does not enter the corrected model
    (Galilean invariance), so its share is ~0."""
    disp = {"conditions.mu": mc.Dispersion("conditions.mu", "uniform", low=0.05, high=0.15),
            "conditions.spin": mc.Dispersion("conditions.spin", "normal", sigma_pct=3.0),
            "conditions.u1": mc.Dispersion("conditions.u1", "normal", sigma_pct=10.0),
            # an absolute rate centre: the spin then does not move the initial rates
            # (with the default, each sample's steady-coning centre, r0 is linear in spin)
            "rates.center_q": mc.Dispersion("rates.center_q", "fixed", value=0.0),
            "rates.center_r": mc.Dispersion("rates.center_r", "fixed", value=0.0285)}
    run = mc.monte_carlo(150, 4, dispersions=disp, model="corrected", progress=False)
    res = regression_contributions(run)
    fric = res["friction_peak_phase1_lb"]
    assert {r.input for r in fric.rows} == {"mu", "spin_rad_s", "u1_ft_s"}   # only what varies
    assert fric.rows[0].input == "mu" and fric.r2 > 0.99
    from stagesep_core.models.headline import EXACT_ONLY_KEYS, HEADLINE_KEYS

    assert set(res) == set(HEADLINE_KEYS) - set(EXACT_ONLY_KEYS)   # what corrected computes
    for key, r in res.items():
        u1 = next(x for x in r.rows if x.input == "u1_ft_s")
        assert r.r2 > 0.9 and u1.share < 0.01, key


def test_one_sigma_values():
    normal = mc.Dispersion("conditions.spin", "normal", sigma_pct=3.0)
    assert one_sigma_values(normal, 30.0) == pytest.approx((0.9, 29.1, 30.9))
    trunc = mc.Dispersion("lower.ixz", "normal", sigma_pct=30.0, low=0.0, mean=1.0)
    assert one_sigma_values(trunc, 0.2) == pytest.approx((0.3, 0.0, 0.5))
    uni = mc.Dispersion("conditions.mu", "uniform", low=0.05, high=0.15)
    s = 0.1 / math.sqrt(12)
    assert one_sigma_values(uni, 0.1) == pytest.approx((s, 0.1 - s, 0.1 + s))
    turn = mc.Dispersion("rates.phase_deg", "uniform", low=0.0, high=360.0)
    s = 360 / math.sqrt(12)
    assert one_sigma_values(turn, 10.0) == pytest.approx((s, 370.0 - s, 10.0 + s))
    assert one_sigma_values(mc.Dispersion("conditions.u1", "fixed", value=1.0), 2.0) is None
    assert one_sigma_values(mc.Dispersion("conditions.u1", "normal", sigma=0.0), 2.0) is None


def test_one_at_a_time_matches_direct_sweeps():
    disp = {"conditions.spin": mc.Dispersion("conditions.spin", "normal", sigma_pct=3.0),
            "conditions.mu": mc.Dispersion("conditions.mu", "uniform", low=0.05, high=0.15),
            "conditions.u1": mc.Dispersion("conditions.u1", "normal", sigma_pct=10.0),
            "conditions.dx0": mc.Dispersion("conditions.dx0", "fixed", value=20.0)}
    res = one_at_a_time(scanner(1), disp, model="corrected", progress=False)
    p0 = scanner(1).conditions.spin
    ref = sweep(spin=[p0 - 0.03 * p0, p0, p0 + 0.03 * p0], model="corrected", progress=False)
    # the spin also moves the steady-coning centre (0, 0.0285 p/p0): the rates follow it
    from stagesep_core.models.params import params_batch
    from stagesep_core.runs.result import HEADLINE_KEYS
    from stagesep_core.studies.sweeps import sweep_cases
    vs = [scanner(1, spin=p, r0=0.0285 * p / p0 + (0.078 - 0.0285))
          for p in (p0 - 0.03 * p0, p0 + 0.03 * p0)]
    data = sweep_cases(params_batch(vs), vs, "corrected", progress=False)[0]
    spun = [dict(zip(HEADLINE_KEYS, row)) for row in data]
    s_mu = 0.1 / math.sqrt(12)
    ref_mu = sweep(mu=[0.1 - s_mu, 0.1 + s_mu], model="corrected", progress=False)
    for key, r in res.items():
        by = {row.dispersion: row for row in r.rows}
        assert r.skipped == ["conditions.dx0"]
        assert r.nominal == pytest.approx(ref.column(key)[1], rel=1e-12, abs=1e-12)
        assert by["conditions.spin"].minus == pytest.approx(spun[0][key], rel=1e-12, abs=1e-12)
        assert by["conditions.spin"].plus == pytest.approx(spun[1][key], rel=1e-12, abs=1e-12)
        assert by["conditions.mu"].plus == pytest.approx(ref_mu.column(key)[1], rel=1e-12, abs=1e-12)
        u1 = by["conditions.u1"]
        assert u1.delta_minus == 0.0 and u1.delta_plus == 0.0      # u1 does not enter
        assert r.rows[-1].dispersion == "conditions.u1"              # ranked last
        assert r.rows[0].swing >= r.rows[1].swing >= r.rows[2].swing
    fric = res["friction_peak_phase1_lb"]
    assert fric.rows[0].dispersion == "conditions.mu" and fric.rows[0].delta_plus > 0
    assert "one at a time" in fric.format_table()
    assert fric.to_json()["skipped"] == ["conditions.dx0"]


# ---------------------------------------------------------------- Sobol (SALib) and tails
def test_sobol_indices_on_the_corrected_model():
    """mu alone drives the phase-1 friction (first order ~ total ~ its share); u1 does not
    enter the corrected model (Galilean invariance): both its indices ~ 0."""
    from stagesep_core.studies.contributions import sobol_indices

    disp = {"conditions.mu": mc.Dispersion("conditions.mu", "uniform", low=0.05, high=0.15),
            "conditions.u1": mc.Dispersion("conditions.u1", "normal", sigma_pct=10.0),
            "conditions.dx0": mc.Dispersion("conditions.dx0", "normal", sigma_pct=5.0)}
    res = sobol_indices(scanner(1), disp, samples=256, model="corrected", progress=False)
    fric = {r["input"]: r for r in res["friction_peak_phase1_lb"].rows}
    assert res["friction_peak_phase1_lb"].runs == 256 * 5
    assert fric["conditions.mu"]["total"] > 0.9 and fric["conditions.mu"]["first_order"] > 0.85
    for key, s in res.items():
        u1 = next(r for r in s.rows if r["input"] == "conditions.u1")
        assert abs(u1["total"]) < 1e-9 and abs(u1["first_order"]) < 1e-9, key
    with pytest.raises(InputError, match="power of 2"):
        sobol_indices(scanner(1), disp, samples=300, model="corrected")


def test_tail_drivers_find_the_input_of_the_tail():
    """y = x1 + 0.1 x2 with x1, x2 standard normal: the worst 1 % of y has x1 at about
    +2.6 sigma (the mean of the top 1 % of a normal), x2 at ~0.26; an azimuth enters
    as cos/sin."""
    from stagesep_core.studies.contributions import tail_drivers

    rng = np.random.default_rng(0)
    n = 20000
    x1, x2 = rng.standard_normal(n), rng.standard_normal(n)
    psi = rng.uniform(0, 360, n)
    y = x1 + 0.1 * x2 + 0.5 * np.cos(np.radians(psi))
    cols = {"sample": np.arange(n), "l1_ft": x1, "mu": x2, "lower_ixz_direction_deg": psi, "y": y}
    t = Table(columns=tuple(cols), data=np.stack(list(cols.values()), axis=1),
              status=np.zeros(n, np.int64), n_inputs=4)
    res = tail_drivers(t, "y", probability=0.99)
    d = {x.input: x for x in res["drivers"]}
    assert res["tail"] == 200 and res["drivers"][0].input == "l1_ft"
    assert d["l1_ft"].shift_sigma == pytest.approx(2.4, abs=0.25)
    assert d["lower_ixz_direction_deg:cos"].shift_sigma > 0.5 > abs(d["lower_ixz_direction_deg:sin"].shift_sigma)
    low = tail_drivers(t, "y", side="min", probability=0.99)
    assert {x.input: x for x in low["drivers"]}["l1_ft"].shift_sigma < -2.0


def test_cli_contributions_json(capsys):
    import json
    from stagesep_core.cli import main

    rc = main(["contributions", "--model", "corrected", "--samples", "64", "--tail-samples", "300",
               "--json", "--no-progress"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["model"] == "corrected"
    rate = doc["sobol"]["upper_lateral_rate_at_rear_release_deg_s"]
    assert rate["base_samples"] == 64 and rate["rows"][0]["total"] >= rate["rows"][-1]["total"]
    assert doc["tail_drivers"]["upper_lateral_rate_at_rear_release_deg_s"]["tail"] == 20
