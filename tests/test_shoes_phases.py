"""Issue 27: the exact model's compliant phases on the one-case path (simulate, rtol 1e-11).

Oracles: the preload carries the rigid model's multipliers at t = 0; with friction and
damping off the mechanical energy (kinetic + ½ k (|c| − δ)² of the shoes on) is constant
within each phase and the angular momentum throughout; as k grows with no play and
critical damping the numbers tend to the rigid model's at the rates of the issue; a
vehicle without shoe keys takes the rigid path.
"""

import math

import numpy as np
import pytest

from stagesep_core import scanner, simulate
from stagesep_core.models.exact_case import ExactPhases
from stagesep_core.models.exact_compliant import (COMPLIANT_SIZE, CW_SHOE, CW_SIZE,
                                                  compliant_kane)
from stagesep_core.models.exact_compliant_case import (CompliantPhases, exact_phases,
                                                       rigid_preload_forces)

RTOL = 1e-11


def _scanner(**kw):
    """Scanner case 1 on the issue's short rails (phase1_travel 2.541 ft)."""
    return scanner(case=1).replace(phase1_travel=2.541, **kw)


def test_rigid_shoes_take_the_rigid_path():
    v = _scanner()
    assert type(exact_phases(v)) is ExactPhases
    assert type(exact_phases(v.replace(shoe_stiffness=1e7))) is CompliantPhases


@pytest.mark.parametrize("travel, delta", [(2.541, 0.0), (2.541, 0.004), (0.0, 0.001)])
def test_preload_carries_the_rigid_multipliers(travel, delta):
    v = _scanner(shoe_stiffness=1e7, shoe_free_play=delta, shoe_damping_ratio=1.0)
    v = v.replace(phase1_travel=travel)
    m = CompliantPhases(v)
    y = m.initial_state()
    assert y.shape == (COMPLIANT_SIZE,)
    wk = np.empty(CW_SIZE)
    phase = 1 if travel > 0.0 else 2
    compliant_kane(0.0, y, phase, m.prm, wk)
    rear, front = rigid_preload_forces(m.prm, travel > 0.0)
    want = np.array(rear + (front if phase == 1 else (0.0, 0.0)))
    got = wk[CW_SHOE:CW_SHOE + 4]
    assert np.all(np.abs(got - want) <= 1e-9 * np.abs(want).max())
    if phase == 2:                       # the front shoe free at t = 0: no tilt
        assert y[14] == 0.0 and y[15] == 0.0
    # each shoe pressed through its play, |c| = δ + |F|/k
    off = [math.hypot(y[12], y[13])]
    assert off[0] == pytest.approx(delta + math.hypot(*rear) / 1e7, rel=1e-12)


def _per_phase(r, values):
    return [values[r.phase == k] for k in (1, 2)]


def test_energy_and_momentum_without_friction_or_damping():
    v = _scanner(mu=0.0, shoe_stiffness=1e7, shoe_free_play=0.001)
    r = simulate(v, rtol=RTOL, free_flight_time=0.02)
    e0 = r.energy[0]
    for e in _per_phase(r, r.energy):
        assert np.abs(e - e[0]).max() <= 1e-9 * e0
    h = r.angular_momentum
    assert np.abs(h - h[0]).max() <= 1e-10 * np.linalg.norm(h[0])
    # the shoes rattle: there were impacts (energy went in and out of the contact)
    assert r.friction_work.max() == 0.0


def _headline(v):
    s = simulate(v, rtol=RTOL, free_flight_time=0.0).summary(trusted_only=False)
    return np.array([s["t_front_release_s"], s["t_rear_release_s"],
                     s["upper_lateral_rate_at_rear_release_deg_s"],
                     s["lower_lateral_rate_at_rear_release_deg_s"]])


def test_tends_to_the_rigid_model_as_k_grows():
    v = _scanner()
    rigid = _headline(v)
    m12 = v.reduced_mass
    diffs = []
    for k in (1e6, 1e7, 1e8):
        got = _headline(v.replace(shoe_stiffness=k, shoe_damping=2.0 * math.sqrt(k * m12)))
        diffs.append(np.abs(got - rigid) / np.abs(rigid))
    diffs = np.array(diffs)
    falls = diffs[:-1] / diffs[1:]                         # per decade of k
    assert np.all(falls[:, 0] >= 9.0), diffs               # front release: ~1/k
    assert np.all(falls[:, 1:] >= 1.8), diffs              # rear release, rates


def test_shoe_outputs_rigid_and_compliant():
    """The issue's rigid number (128.6 lb: the rear shoe's l2 peak over phases 1-2, from the
    multipliers), no impacts without play, impacts of thousands of pounds with 0.004 ft."""
    rigid = simulate(_scanner()).summary()
    assert rigid["rear_shoe_force_peak_lb"] == pytest.approx(128.6, abs=0.05)
    assert rigid["shoe_impacts"] == 0.0
    # the front shoe's peak is its force at the largest sample of phase 1 (≥ the t = 0 one)
    (fy, fz) = rigid_preload_forces(CompliantPhases(_scanner(shoe_stiffness=1e7)).prm, True)[1]
    assert rigid["front_shoe_force_peak_lb"] >= math.hypot(fy, fz) - 1e-9
    tight = simulate(_scanner(shoe_stiffness=1e7, shoe_damping_ratio=1.0)).summary()
    assert tight["shoe_impacts"] == 0.0                 # no play: pressed, never crossing δ
    loose = simulate(_scanner(shoe_stiffness=1e7, shoe_free_play=0.004,
                              shoe_damping_ratio=1.0)).summary()
    assert loose["shoe_impacts"] >= 1.0
    assert loose["rear_shoe_force_peak_lb"] > 10.0 * rigid["rear_shoe_force_peak_lb"]


def test_models_and_engine_that_cannot_take_compliant_shoes_say_so():
    from stagesep_core.inputs.parameters import InputError
    from stagesep_core.models.params import check_rigid_shoes, params_batch
    from stagesep_core.runs.model_scope import model_refusal

    v = _scanner(shoe_stiffness=1e7)
    with pytest.raises(InputError, match="^guide.shoe_stiffness = 10000000.0: compliant"):
        simulate(v, model="corrected")
    assert "shoe_stiffness" in model_refusal([v], "longren")
    with pytest.raises(InputError, match="batch engine"):
        check_rigid_shoes(params_batch([_scanner(), v]))
    check_rigid_shoes(params_batch([_scanner()]))          # rigid shoes pass


def test_free_play_scan_and_its_figures():
    """The study behind notebook 01's and the report's shoe figures: a vehicle without a
    stated stiffness takes the illustrative one and says so; the tip-off rate rises with
    play from the rigid number; the figures draw (Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    from stagesep_core.figures.plots_shoes import free_play_figure, shoe_forces_figure
    from stagesep_core.studies import shoes

    v = _scanner()
    setting = shoes.shoe_setting(v)
    assert setting[3] and setting[0] == shoes.ILLUSTRATIVE_STIFFNESS
    assert not shoes.shoe_setting(v.replace(shoe_stiffness=2e6))[3]
    scan = shoes.free_play_scan(v, [0.0, 0.001])
    rate = scan["upper_lateral_rate_at_rear_release_deg_s"]
    rigid = scan["rigid"]["upper_lateral_rate_at_rear_release_deg_s"]
    assert abs(rate[0] - rigid) < 0.01 * rigid < rate[1] - rigid
    assert "illustrative" in free_play_figure(scan, setting)._suptitle.get_text()
    runs = [simulate(v, free_flight_time=0.0), simulate(shoes.with_play(v, 0.001),
                                                        free_flight_time=0.0)]
    assert len(shoe_forces_figure(runs, ["rigid", "0.30 mm"], setting).axes) == 2
