"""stagesep_core.studies.workbook.chapters: the computations the notebooks report, checked
against the core's own results (issue 21, item 7)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stagesep_core import eq63_rates, load_vehicle, scanner, simulate
from stagesep_core.studies.sweeps import sweep
from stagesep_core.studies.workbook import chapters

RATE = "upper_lateral_rate_at_rear_release_deg_s"
KESTREL = "examples/kestrel.toml"


@pytest.fixture(scope="module")
def kestrel():
    return load_vehicle(KESTREL)


def test_phase1_metrics_of_scanner(sim):
    r = sim("corrected", 1)
    m = chapters.phase1_metrics(r)
    assert m.t_front_release == r.t_front_release
    assert 0 < m.bound_ratio <= 1.0                      # Eq. (28) bounds the friction
    assert m.friction_peak <= m.bound_peak
    # friction acts in both phases: phase 1 loses part of the whole event's decrease
    assert 0 < m.dx_loss_pct < r.summary()["separation_velocity_decrease_pct"]
    r1 = r.select(1)
    assert m.dx_loss_pct == pytest.approx(100 * (r1.dx[0] - r1.dx[-1]) / r1.dx[0], rel=1e-12)


def test_phase1_loss_of_a_release_from_rest_is_nan(kestrel):
    m = chapters.phase1_metrics(simulate(kestrel))
    assert kestrel.conditions.dx0 == 0.0 and math.isnan(m.dx_loss_pct)
    assert 0 < m.bound_ratio <= 1.0


def test_eq63_circle_meets_the_paper_cases_on_it():
    s0 = scanner(1).guide.shoe_spacing
    base = scanner(1)
    c = chapters.eq63_circle(4, [s0, 1.5 * s0], spin=base.conditions.spin,
                             mu=base.conditions.mu, phase1_travel=base.guide.phase1_travel,
                             model="corrected")
    assert c.phase_deg.tolist() == [0.0, 90.0, 180.0, 270.0]
    assert c.rate.shape == c.cone.shape == (4, 2)
    for i, ph in enumerate(c.phase_deg):
        assert (c.q0[i], c.r0[i]) == eq63_rates(ph)
    # each point is the one-case run of Scanner at those initial rates (an independent path:
    # simulate, not the batch sweep); phase 0 is near the paper's case 1, which rounds r0
    for i in (1, 3):
        v = base.replace(q0=c.q0[i], r0=c.r0[i], shoe_spacing=1.5 * s0)
        one = simulate(v, model="corrected").summary()[RATE]
        assert c.rate[i, 1] == pytest.approx(one, rel=1e-6)
    assert c.r0[0] == pytest.approx(base.conditions.r0, abs=5e-5) and c.q0[0] == 0.0
    assert np.ptp(c.rate[:, 0]) > 0                    # the start on the circle matters


@pytest.mark.parametrize("dt, within", [(0.13, True), (0.1349, True), (0.136, False),
                                        (0.124, False)])
def test_release_interval_against_the_papers_013_s(dt, within):
    got, ok = chapters.release_interval({"t_front_release_s": 0.25,
                                         "t_rear_release_s": 0.25 + dt})
    assert got == pytest.approx(dt, abs=1e-15) and ok is within


def test_without_separation_system(kestrel):
    bare = chapters.without_separation_system(kestrel)
    v = simulate(kestrel, model="exact").summary()["separation_velocity_ft_s"]
    assert not bare.has_separation_system and bare.conditions.dx0 == v
    assert bare.name == kestrel.name and bare.guide == kestrel.guide
    given = chapters.without_separation_system(kestrel, 1.25)
    assert given.conditions.dx0 == 1.25
    with pytest.raises(ValueError, match="Scanner case 1 has no separation system"):
        chapters.without_separation_system(scanner(1))


def test_by_value_reads_a_scan_by_its_swept_value():
    table = {"mismatch_pct": np.array([0.0, 2.5, 10.0]), "rate_deg_s": np.array([1., 2., 3.])}
    assert chapters.by_value(table, "mismatch_pct", "rate_deg_s") == {0.0: 1.0, 2.5: 2.0,
                                                                      10.0: 3.0}
