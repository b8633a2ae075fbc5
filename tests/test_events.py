"""Phase events: located to solver precision, right order, right hand-off."""

import numpy as np
import pytest

from stagesep_core import scanner, simulate
from stagesep_core.models import reduced as K
from stagesep_core.runs.simulate import SeparationStalled, build_phases


@pytest.mark.parametrize("model", ["exact", "longren", "corrected"])
def test_release_events_are_zeros_of_their_functions(model):
    v = scanner(2)
    m = build_phases(v, model)
    p1 = m.phase1()
    from scipy.integrate import solve_ivp
    sol = solve_ivp(p1.rhs, (0, 5), m.initial_state(), method="DOP853", rtol=1e-10, atol=1e-12,
                    events=[p1.release, p1.stall])
    t_e, y_e = sol.t_events[0][0], sol.y_events[0][0]
    assert abs(p1.release(t_e, y_e)) < 1e-9
    assert p1.release.terminal and p1.release.direction == 1.0
    assert p1.stall.direction == -1.0
    p2 = m.phase2()
    y2 = m.phase1_to_phase2(y_e)
    sol2 = solve_ivp(p2.rhs, (t_e, t_e + 5), y2, method="DOP853", rtol=1e-10, atol=1e-12,
                     events=[p2.release, p2.stall])
    assert abs(p2.release(sol2.t_events[0][0], sol2.y_events[0][0])) < 1e-9


@pytest.mark.parametrize("model", ["exact", "longren", "corrected"])
def test_phase_order_and_release_times(model, sim):
    r = sim(model, 1)
    assert np.all(np.diff(r.phase) >= 0) and set(np.unique(r.phase)) == {1, 2, 3}
    assert np.all(np.diff(r.t) >= 0)
    v = r.vehicle
    assert r.t[r.phase == 1][-1] == r.t_front_release == r.t[r.phase == 2][0]
    # Front shoes free after the phase-1 travel, rear after one more spacing.
    assert abs(r.l3[r.phase == 2][0] - (v.guide.l30 + v.guide.phase1_travel)) < 1e-9
    assert abs(r.l3[r.phase == 2][-1] - (v.guide.l30 + v.guide.rear_release_travel)) < 1e-9
    # Phase 2 lasts about spacing / Δẋ (the paper's "only 0.13 sec").
    dt2 = r.t_rear_release - r.t_front_release
    assert 0.12 < dt2 < 0.14


def test_rates_continuous_at_handoffs(sim):
    r = sim("exact", 3)
    for k in (1, 2):
        i = np.flatnonzero(r.phase == k)[-1]
        for name in ("q1", "r1", "q2", "r2", "p1"):
            a = getattr(r, name)
            assert abs(a[i + 1] - a[i]) < 1e-9, f"{name} jumps at the end of phase {k}"


def test_zero_phase1_travel_starts_hinged():
    r = simulate(scanner(1, phase1_travel=0.0), model="corrected")
    assert r.t_front_release == 0.0 and (r.phase == 1).sum() == 1


def test_binding_is_reported():
    with pytest.raises(SeparationStalled, match="stalled"):
        simulate(scanner(1, mu=1.5, dx0=0.5, phase1_travel=20.0), model="corrected")


def test_kernel_events_sign_convention():
    P = K.params_from_vehicle(scanner(1))
    y = list(K.phase1_initial(P))
    assert K.front_release(0.0, y, P) == -P[K.TRAVEL]
    y[3] = P[K.TRAVEL] + 0.1
    assert K.front_release(0.0, y, P) > 0


def test_refined_peak_of_a_sampled_sinusoid():
    from stagesep_core.runs.result import refined_peak
    t = np.linspace(0.0, 0.2, 201)
    y = 3.0 + np.cos(29.8 * (t - 0.0537))
    assert abs(refined_peak(y) - 4.0) < 1e-6 < abs(y.max() - 4.0)
    assert refined_peak(np.array([1.0, 2.0, 3.0])) == 3.0


def test_summary_peaks_do_not_depend_on_sampling():
    fine = simulate(scanner(1), model="corrected", max_output_step=2.5e-4).summary()
    coarse = simulate(scanner(1), model="corrected", max_output_step=1e-3).summary()
    for key in ("upper_lateral_rate_peak_deg_s", "friction_peak_phase2_lb", "tipoff_moment_peak_ft_lb"):
        assert abs(fine[key] - coarse[key]) <= 1e-4 * abs(fine[key]), key


@pytest.mark.parametrize("model", ["exact", "longren"])
def test_friction_never_exceeds_the_eq28_eq62_bound(model, sim):
    r = sim(model, 2)
    contact = r.phase < 3
    assert np.all(r.friction[contact] <= r.friction_bound[contact] * (1 + 1e-12))
    # Eq. (28)'s bound is attained only when |f1| = |f2| = |g1| = |g2| (Eq. 29).
    assert (r.friction / np.where(r.friction_bound > 0, r.friction_bound, 1))[r.phase == 1].max() < 1.0


def test_pitch_inertia_rate_is_its_derivative(sim):
    r = sim("corrected", 1).select(1)
    assert np.allclose(np.gradient(r.pitch_inertia_total, r.t)[2:-2], r.pitch_inertia_rate[2:-2], rtol=1e-4)
    assert r.select(1).phase.max() == 1
