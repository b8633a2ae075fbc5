"""Issue 27: the compliant shoes' contact law (stagesep_core.models.shoes) on its own.

Two point masses meet through the force element (the shoe law between them, c the offset
of b from a): the closed forms of an undamped linear contact, exit speed = entry speed and
contact time π (m_eff/k)^½, m_eff = m_a m_b/(m_a + m_b); with damping the clip keeps the
force from ever pulling.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from stagesep_core.models.shoes import (CLIPPED, OFF, ON, contact_force, contact_switch,
                                        elastic_energy, penetration)


def _collide(ma, mb, k, delta, c_d, v_in, direction, rtol=1e-12):
    """Integrate b moving out of the dead band towards its edge (radially along
    ``direction``) and back, stopping at each switch and flipping the mode, as the
    compliant phases do.  Returns (switch times, relative velocity after, max force pull)."""
    u = np.asarray(direction, float) / np.linalg.norm(direction)

    def rhs(t, y):
        c, dc = y[2:4] - y[0:2], y[6:8] - y[4:6]
        fy, fz = contact_force(c[0], c[1], dc[0], dc[1], delta, k, c_d, y[8])
        return np.concatenate([y[4:8], [-fy / ma, -fz / ma, fy / mb, fz / mb], [0.0]])

    def switch(t, y):
        c, dc = y[2:4] - y[0:2], y[6:8] - y[4:6]
        return y[8] * contact_switch(c[0], c[1], dc[0], dc[1], delta, k, c_d)
    switch.terminal, switch.direction = True, -1.0
    # start inside the play, half way to its edge; b moves out, a back (momentum 0)
    y = np.concatenate([[0.0, 0.0], 0.5 * delta * u, -mb / (ma + mb) * v_in * u,
                        ma / (ma + mb) * v_in * u, [OFF]])
    t, times, pulls = 0.0, [], 0.0
    for _ in range(3):
        sol = solve_ivp(rhs, (t, t + 10.0), y, method="DOP853", rtol=rtol, atol=1e-15,
                        events=switch, dense_output=True)
        if y[8] == ON:                       # the law as clipped, on the dense output
            for tt in np.linspace(t, sol.t[-1], 200):
                z = sol.sol(tt)
                c, dc = z[2:4] - z[0:2], z[6:8] - z[4:6]
                f = contact_force(c[0], c[1], dc[0], dc[1], delta, k, c_d, CLIPPED)
                # a pull is a force along +c on b
                pulls = max(pulls, float(np.dot(f, c)))
        if sol.status != 1:
            break
        t, y = sol.t[-1], sol.y[:, -1].copy()
        times.append(t)
        y[8] = ON if y[8] == OFF else OFF
        if len(times) == 2:
            break
    return np.array(times), y[6:8] - y[4:6], pulls


@pytest.mark.parametrize("delta, direction", [(1e-3, (1.0, 0.0)), (4e-3, (0.6, -0.8)),
                                              (1e-6, (-1.0, 2.0))])
def test_undamped_contact_between_point_masses(delta, direction):
    ma, mb, k, v_in = 26.05, 28.53, 1e7, 0.3
    times, dv, _ = _collide(ma, mb, k, delta, 0.0, v_in, direction)
    m_eff = ma * mb / (ma + mb)
    assert len(times) == 2
    assert abs(times[1] - times[0] - math.pi * math.sqrt(m_eff / k)) <= 1e-9 * math.pi * math.sqrt(m_eff / k)
    assert abs(np.linalg.norm(dv) - v_in) <= 1e-9 * v_in
    u = np.asarray(direction, float) / np.linalg.norm(direction)
    assert np.allclose(dv / np.linalg.norm(dv), -u, atol=1e-9)      # straight back


def test_damped_contact_loses_speed_and_never_pulls():
    ma, mb, k, v_in = 26.05, 28.53, 1e7, 0.3
    m_eff = ma * mb / (ma + mb)
    for zeta in (0.2, 1.0, 3.0):
        c_d = 2.0 * zeta * math.sqrt(k * m_eff)
        times, dv, pulls = _collide(ma, mb, k, 1e-3, c_d, v_in, (0.0, 1.0))
        assert len(times) == 2                       # it ends at the clip's zero
        assert 0.0 < np.linalg.norm(dv) < v_in
        assert pulls <= 1e-9 * k * 1e-6              # never pulls (to round-off)
        # the clip ends the contact before the band's edge: still pressed in
        assert times[1] - times[0] < math.pi * math.sqrt(m_eff / k)


def test_law_pieces():
    k, d, c_d = 2e6, 1e-3, 50.0
    assert contact_force(0.5e-3, 0.0, 1.0, 0.0, d, k, c_d, CLIPPED) == (0.0, 0.0)   # in the play
    fy, fz = contact_force(0.0, 2e-3, 0.0, 0.0, d, k, 0.0, CLIPPED)
    assert (fy, fz) == (0.0, -k * 1e-3)                                             # pushes back
    # moving back in fast: the unclipped law pulls, the clipped one does not
    assert contact_force(0.0, 2e-3, 0.0, -100.0, d, k, c_d, CLIPPED) == (0.0, 0.0)
    assert contact_force(0.0, 2e-3, 0.0, -100.0, d, k, c_d, ON)[1] > 0.0
    assert contact_force(0.0, 2e-3, 0.0, 0.0, d, k, c_d, OFF) == (0.0, 0.0)
    assert contact_switch(0.0, 2e-3, 0.0, -100.0, d, k, c_d) < 0.0
    assert penetration(3e-3, 4e-3, d) == pytest.approx(4e-3)
    assert elastic_energy(3e-3, 4e-3, d, k) == pytest.approx(0.5 * k * 16e-6)
    assert elastic_energy(0.0, 0.5e-3, d, k) == 0.0


def test_shoe_keys_and_their_errors(tmp_path):
    """The [guide] keys: free play or damping without stiffness, or both dampings, are
    input errors naming the key; an SI file converts N/m and m; the units table names the
    stiffness and damping columns in either system."""
    from stagesep_core import scanner
    from stagesep_core.inputs.parameters import InputError
    from stagesep_core.inputs.units import column
    from stagesep_core.inputs.vehicle_io import load_vehicle

    v = scanner(case=1)
    for kw, key in ((dict(shoe_free_play=1e-3), "guide.shoe_free_play"),
                    (dict(shoe_damping=10.0), "guide.shoe_damping"),
                    (dict(shoe_damping_ratio=0.5), "guide.shoe_damping_ratio"),
                    (dict(shoe_stiffness=1e7, shoe_damping=1.0, shoe_damping_ratio=0.5),
                     "guide.shoe_damping_ratio"),
                    (dict(shoe_stiffness=-1.0), "shoe_stiffness")):
        with pytest.raises(InputError, match=f"^{key} = "):
            v.replace(**kw)
    assert v.guide.shoe_stiffness is None and not v.guide.compliant
    text = open("examples/kestrel.toml").read().replace(
        "[guide]", "[guide]\nshoe_stiffness = 1.459e8\nshoe_free_play = 0.0003\n"
        "shoe_damping = 3.4e5", 1)
    path = tmp_path / "k.toml"
    path.write_text(text)
    g = load_vehicle(path).guide
    assert g.shoe_stiffness == pytest.approx(1.459e8 * 0.3048 / 4.4482216152605, rel=1e-12)
    assert g.shoe_free_play == pytest.approx(0.0003 / 0.3048, rel=1e-12)
    assert g.shoe_damping == pytest.approx(3.4e5 * 0.3048 / 4.4482216152605, rel=1e-12)
    assert column("shoe_stiffness_lb_per_ft", "SI") == pytest.approx(
        ("shoe_stiffness_N_per_m", 4.4482216152605 / 0.3048))
    assert column("shoe_damping_lb_s_per_ft", "SI")[0] == "shoe_damping_N_s_per_m"
