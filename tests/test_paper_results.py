"""The paper's stated results (READING-NOTES.md, last section) as oracles.

``longren`` (the printed equations) reproduces the paper's behaviour at the
default phase-1 travel, which is itself fitted; ``exact`` shows what the
physics gives instead.
"""

import numpy as np
import pytest

from stagesep_core import DEFAULT_PHASE1_TRAVEL_FT, scanner, simulate
from stagesep_core.studies.paper import PAPER_RESULTS, compare, fit_phase1_travel

BY_KEY = {r.key: r for r in PAPER_RESULTS}


@pytest.fixture(scope="module")
def longren_cases():
    return [simulate(scanner(c), model="longren").summary() for c in (1, 2, 3)]


def test_fitted_travel_is_the_default():
    fit = fit_phase1_travel(travels=np.arange(4.5, 6.26, 0.25))
    assert abs(fit["travel"] - DEFAULT_PHASE1_TRAVEL_FT) < 0.25, (
        f"best-fit phase-1 travel {fit['travel']:.2f} ft moved away from the documented default")


@pytest.mark.parametrize("key", ["upper_lateral_rate_peak_deg_s", "separation_velocity_decrease_pct"])
def test_printed_equations_reproduce(longren_cases, key):
    res = BY_KEY[key]
    for case, s in zip((1, 2, 3), longren_cases):
        assert abs(s[key] - res.value) <= res.tolerance, (
            f"case {case}: {key} = {s[key]:.3f} {res.unit}, paper: {res.quote} "
            f"({res.value} ± {res.tolerance})")


def test_relative_angle_not_reproduced_at_the_same_travel(longren_cases):
    """A finding, not a tuning: at the travel that matches the rates and the
    velocity loss, the printed equations give ~0.2 deg, not 0.26 deg; they reach
    0.26 deg only near 6.5 ft, where the peak rate is ~45 deg/s."""
    rel = [s["relative_angle_at_rear_release_deg"] for s in longren_cases]
    assert all(0.17 < a < 0.23 for a in rel), rel
    late = simulate(scanner(1, phase1_travel=6.5), model="longren").summary()
    assert abs(late["relative_angle_at_rear_release_deg"] - 0.26) < 0.02
    assert late["upper_lateral_rate_peak_deg_s"] > 40.0


@pytest.mark.parametrize("model", ["longren", "exact"])
def test_roll_between_releases_is_kinematic(model):
    """Roll between releases = p × spacing / Δẋ (closed form, to 1 %), whatever
    the model: Table 1 gives 29.8 × 2.541 / ~19.4 rad ≈ 225 deg, 25 % more than
    the paper's "about 180 deg", at the edge of what "about" can cover."""
    r = simulate(scanner(1), model=model)
    s = r.summary()
    v = r.vehicle
    dx2 = r.dx[r.phase == 2]
    mean_dx = 0.5 * (dx2[0] + dx2[-1])   # Δẋ falls almost linearly in phase 2
    closed = np.degrees(v.conditions.spin * v.guide.shoe_spacing / mean_dx)
    assert abs(s["roll_between_releases_deg"] - closed) < 0.01 * closed
    assert 215.0 < s["roll_between_releases_deg"] < 235.0


def test_cases_differ_little(longren_cases):
    # "The various combinations of initial pitch and yaw rates have some effect
    # on the final relative angle, but the differences are quite small."
    rel = [s["relative_angle_at_rear_release_deg"] for s in longren_cases]
    assert np.ptp(rel) < 0.1 * np.mean(rel)


def test_physics_does_not_give_30_deg_s():
    """The exact model's rates are about 3x lower and its relative angle about
    4x larger: the paper's 30 deg/s comes from the spurious u1 terms."""
    for case in (1, 2, 3):
        s = simulate(scanner(case), model="exact").summary()
        assert s["upper_lateral_rate_peak_deg_s"] < 15.0
        assert s["relative_angle_at_rear_release_deg"] > 0.6
        assert s["separation_velocity_decrease_pct"] < 4.0
    rows = compare(s)
    assert not all(r["within"] for r in rows)


def test_printed_u1_terms_make_results_depend_on_forward_speed():
    slow = simulate(scanner(1, u1=0.0), model="longren").summary()
    fast = simulate(scanner(1), model="longren").summary()
    exact = simulate(scanner(1), model="exact").summary()
    key = "upper_lateral_rate_peak_deg_s"
    assert abs(fast[key] - slow[key]) > 10.0
    # With u1 = 0 the printed phase 2 loses its spurious terms; what is left
    # differs from exact only by the relative-angle integration and Δẋ terms.
    assert abs(slow[key] - exact[key]) < 0.05 * exact[key]


def test_spin_period_tuning():
    """Rates at rear release fall when the spacing gives one full roll between
    releases (exact model); the paper's 'about twice the spacing'."""
    base = simulate(scanner(1), model="exact").summary()
    roll = base["roll_between_releases_deg"]
    tuned = simulate(scanner(1, shoe_spacing=2.541 * 360.0 / roll), model="exact").summary()
    assert abs(tuned["roll_between_releases_deg"] - 360.0) < 15.0
    assert tuned["upper_lateral_rate_at_rear_release_deg_s"] < 0.7 * base["upper_lateral_rate_at_rear_release_deg_s"]
