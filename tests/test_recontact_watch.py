"""The recontact watch (issue 23, item 1): the gap closing, a clean separation, the horizon.

Closed forms on Scanner with nothing that turns the stages (no rates, no product of inertia,
mu = 0): a constant thrust T on the lower stage decelerates the relative motion at a = T/m2
on the rails and in free flight alike, so the gap is a parabola symmetric about
t_v0 = dx0 / a: the rear shoe, at the rail end at rear release (t_rear), is back there at
2 t_v0 - t_rear; with the clearance geometry the aft end, out of the lower stage at t_exit,
is back in at 2 t_v0 - t_exit.  Both paths (one case, batch engine).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from stagesep_core import scanner, simulate
from stagesep_core.engine import simulate_batch
from stagesep_core.inputs.statuses import RECONTACT, WATCH_HORIZON
from stagesep_core.inputs.vehicle import SeparationSystem, ThrustTable
from stagesep_core.models.headline import WATCH_AFT_END, WATCH_HORIZON as AT_HORIZON, WATCH_RAILS

T_LOWER, DX0 = 15.0, 5.0


def _quiet(**changes):
    """Scanner with nothing that turns the stages: the relative motion is axial."""
    return scanner(1).replace(q0=0.0, r0=0.0, mu=0.0, dx0=DX0, lower_ixz=0.0, **changes)


def _catching(upper=None, horizon=30.0, **changes):
    low = ThrustTable(time=(0.0, 40.0), force=(T_LOWER, T_LOWER))
    return _quiet(**changes).replace(separation=SeparationSystem(
        lower_thrust=low, upper_thrust=upper, watch_horizon=horizon))


def _batch(v):
    out = simulate_batch([v], "exact")
    return dict(zip(out.columns, out.data[0])), int(out.status[0])


def test_constant_thrust_catching_the_upper_stage_closes_at_the_rails():
    v = _catching()
    t_v0 = DX0 / (T_LOWER / v.lower.mass)
    s = simulate(v).summary()
    row, status = _batch(v)
    for r in (s, row):
        closure = 2.0 * t_v0 - r["t_rear_release_s"]
        assert r["t_recontact_s"] == pytest.approx(closure, rel=1e-6)
        assert r["recontact_at"] == WATCH_RAILS
        # symmetric parabola: the gap closes as fast as it opened at rear release
        assert r["recontact_closing_velocity_ft_s"] == pytest.approx(
            r["separation_velocity_ft_s"], rel=1e-6)
        assert r["gap_min_after_release_ft"] == pytest.approx(0.0, abs=1e-9)
        assert r["t_separation_complete_s"] == r["t_rear_release_s"]      # no springs
    assert status == RECONTACT and s["status"] == "ok"


def test_with_clearance_geometry_the_aft_end_comes_back_first():
    geometry = dict(upper_aft_end=1.0, upper_aft_radius=0.5, lower_forward_end=20.0,
                    lower_bore_radius=0.6)
    v = _catching(**geometry)
    t_v0 = DX0 / (T_LOWER / v.lower.mass)
    s = simulate(v).summary()
    row, status = _batch(v)
    for r in (s, row):
        t_exit = r["t_aft_end_exit_s"]
        assert r["t_rear_release_s"] < t_exit < t_v0
        assert r["t_recontact_s"] == pytest.approx(2.0 * t_v0 - t_exit, rel=1e-6)
        assert r["recontact_at"] == WATCH_AFT_END
        assert math.isfinite(r["clearance_min_ft"])
    assert status == RECONTACT
    assert row["t_aft_end_exit_s"] == pytest.approx(s["t_aft_end_exit_s"], rel=1e-7)


def test_an_ignition_that_stops_the_closing_is_no_recontact():
    """The upper stage ignites after the gap's maximum: the gap shrinks, then opens for good
    (no net closing force left); the closest re-approach is the gap's minimum, the closed
    form of two parabolas."""
    f_up = 60.0
    t_ign = 9.5
    ignition = ThrustTable(time=(0.0, t_ign, t_ign + 1e-6, 40.0), force=(0.0, 0.0, f_up, f_up))
    v = _catching(upper=ignition)
    m1, m2 = v.upper.mass, v.lower.mass
    a = T_LOWER / m2
    s = simulate(v).summary()
    row, status = _batch(v)
    # relative motion from rear release: x(t) with x(t_rear) = 0; after ignition it decelerates
    # at a - f_up/m1 < 0 (opens)
    for r in (s, row):
        t_rear, v_rear = r["t_rear_release_s"], r["separation_velocity_ft_s"]
        x_ign = v_rear * (t_ign - t_rear) - 0.5 * a * (t_ign - t_rear) ** 2
        v_ign = v_rear - a * (t_ign - t_rear)
        b = f_up / m1 - a                       # opening acceleration after ignition
        gap_min = x_ign - 0.5 * v_ign ** 2 / b  # v_ign < 0: the gap shrinks until v = 0
        assert math.isnan(r["t_recontact_s"]) and math.isnan(r["recontact_at"])
        assert r["gap_min_after_release_ft"] == pytest.approx(gap_min, rel=1e-6)
    assert status == 0


def test_the_horizon_has_its_own_status():
    v = _catching(horizon=10.0)
    s = simulate(v).summary()
    row, status = _batch(v)
    assert status == WATCH_HORIZON
    for r in (s, row):
        assert math.isnan(r["t_recontact_s"]) and r["recontact_at"] == AT_HORIZON


def test_a_vehicle_without_a_separation_system_has_no_watch():
    v = scanner(1)
    s = simulate(v).summary()
    row, status = _batch(v)
    for r in (s, row):
        assert math.isnan(r["recontact_at"]) and math.isnan(r["gap_min_after_release_ft"])
        assert math.isnan(r["t_separation_complete_s"])      # no separation system
    assert status == 0


@pytest.mark.xfail(strict=True, reason="known (issue 23, left): the batch engine's "
                   "separation-complete instant from its phase-3 peak misses the last spring's "
                   "end of stroke by one step (0.8697 s against 0.8833 s) when free flight "
                   "ends at that jump")
def test_springs_done_in_free_flight_complete_the_separation():
    """Separation complete is the last spring's end of stroke when it comes after the rear
    release: both paths agree on it."""
    from stagesep_core.inputs.vehicle import Spring

    springs = tuple(Spring(station=-1.0, radius=0.5, azimuth=k * math.pi / 2, force=40.0,
                           stroke=9.0) for k in range(4))
    v = _quiet().replace(separation=SeparationSystem(springs=springs))
    s = simulate(v).summary()
    row, status = _batch(v)
    assert status == 0
    assert s["t_separation_complete_s"] > s["t_rear_release_s"]
    assert row["t_separation_complete_s"] == pytest.approx(s["t_separation_complete_s"],
                                                           rel=1e-7)
    assert np.isnan([s["t_recontact_s"], row["t_recontact_s"]]).all()
