"""Thrust tables' lines of action and timing (issue 23, item 3).

A table's ``station`` is where its line of action crosses the stage's axis: a nozzle at
station s tilted by α is the same line as one through the c.g. station offset by −s tan α
(same force, same moment), so the two give the same separation.  No force before a table's
first time; ``time_shift`` delays the whole table.
"""

from __future__ import annotations

import math

import pytest

from stagesep_core import scanner, simulate
from stagesep_core.engine import simulate_batch
from stagesep_core.inputs.vehicle import SeparationSystem, ThrustTable

KEYS = ("t_rear_release_s", "upper_lateral_rate_at_rear_release_deg_s",
        "upper_coning_half_angle_deg", "separation_velocity_ft_s", "tipoff_moment_peak_ft_lb")


def _with(upper):
    return scanner(1).replace(separation=SeparationSystem(upper_thrust=upper))


def test_a_nozzle_station_is_its_line_of_action():
    s_station, alpha = -3.0, 0.02
    tilted = ThrustTable(time=(0.0, 2.0), force=(30.0, 30.0), station=s_station,
                         misalignment_y=alpha)
    same_line = ThrustTable(time=(0.0, 2.0), force=(30.0, 30.0),
                            offset_y=-s_station * math.tan(alpha), misalignment_y=alpha)
    through_cg = ThrustTable(time=(0.0, 2.0), force=(30.0, 30.0), misalignment_y=alpha)
    a, b, c = (simulate(_with(t)).summary() for t in (tilted, same_line, through_cg))
    for k in KEYS:
        assert a[k] == pytest.approx(b[k], rel=1e-8, abs=1e-10), k
    # and the station matters: through the c.g. the tilt has no lever arm
    assert abs(a["upper_lateral_rate_at_rear_release_deg_s"]
               - c["upper_lateral_rate_at_rear_release_deg_s"]) > 1e-3
    out = simulate_batch([_with(tilted), _with(same_line)], "exact")
    for k in KEYS:
        col = out.column(k)
        assert col[0] == pytest.approx(col[1], rel=1e-7, abs=1e-9), k
        assert col[0] == pytest.approx(a[k], rel=1e-5, abs=1e-8), k


def test_no_force_before_the_first_time_and_the_shift_delays_it():
    """An ignition after rear release changes nothing before it (given at 2 s, or at 0 s
    shifted by 2 s: the same table), and a shifted table is the table later."""
    late = ThrustTable(time=(2.0, 3.0), force=(10.0, 10.0))
    shifted = ThrustTable(time=(0.0, 1.0), force=(10.0, 10.0), time_shift=2.0)
    plain = simulate(scanner(1)).summary()
    a, b = (simulate(_with(t), free_flight_time=3.0).summary() for t in (late, shifted))
    assert plain["t_rear_release_s"] < 2.0
    for k in KEYS:
        assert a[k] == pytest.approx(plain[k], rel=1e-9, abs=1e-12), k
        assert b[k] == pytest.approx(plain[k], rel=1e-9, abs=1e-12), k
    assert late.at(1.99) == 0.0 == shifted.at(1.99) and late.at(2.5) == 10.0 == shifted.at(2.5)
