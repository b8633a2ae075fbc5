"""Separation forces (issue 16): springs, residual and upper-stage thrust.

Independent oracles: (a) conservation (spring work = kinetic-energy gain, momentum and
angular momentum constant, friction off); (b) on-axis springs: no lateral motion and
½ μ12 (v² − Δẋ0²) = spring work; (c) a constant residual thrust: the travel is
x(t) = Δẋ0 t − ½ (T/m2) t², closed-form release and recontact times, binding as a status;
(d) one offset spring on a slowly spinning vehicle against a second formulation (two
Newton-Euler bodies with Lagrange multipliers for the rails, written here in numpy).
The batch engine at the springs' ends of stroke (jumps): the restart is where the
one-case path's event function is 0, four springs alike restart once, the steps fell.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from stagesep_core import scanner, simulate
from stagesep_core.engine import get_engine, simulate_batch
from stagesep_core.engine.build import namespace
from stagesep_core.inputs.statuses import RECONTACT as STATUS_RECONTACT
from stagesep_core.models.headline import HEADLINE_KEYS
from stagesep_core.runs.simulate import SeparationStalled
from stagesep_core.inputs.vehicle import InputError, SeparationSystem, Spring, ThrustTable
from stagesep_core.inputs.vehicle_io import load_vehicle, vehicle_from_dict
from stagesep_core.models.exact_model import ExactModel
from stagesep_core.models.params import PARAM_NAMES, params_batch

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
RING = np.radians([0.0, 90.0, 180.0, 270.0])


def _ring(force=300.0, rate=500.0, stroke=0.4, radius=0.8, station=-3.0, scale=(1, 1, 1, 1)):
    return tuple(Spring(station=station, radius=radius, azimuth=a, force=force * k, rate=rate,
                        stroke=stroke) for a, k in zip(RING, scale))


def _quiet(**kw):
    """Scanner without imbalance or initial lateral rate, friction off."""
    kw = {"q0": 0.0, "r0": 0.0, "lower_ixz": 0.0, "mu": 0.0, **kw}
    return scanner(1, **kw)


def _batch_row(v):
    out = simulate_batch([v])
    return dict(zip(out.columns, out.data[0])), int(out.status[0])


# ------------------------------------------------------------------ (a) conservation
def test_a_spring_work_is_the_kinetic_energy_gain_and_momenta_are_constant():
    # mismatched, offset springs on the spinning, unbalanced Scanner: lateral motion,
    # phases 1, 2 and free flight; friction off
    v = scanner(1, mu=0.0, dx0=5.0).replace(
        separation=SeparationSystem(springs=_ring(stroke=6.0, rate=20.0,
                                                  scale=(1.0, 1.1, 0.9, 1.05))))
    r = simulate(v, free_flight_time=0.3)
    assert r.spring_work[-1] > 100.0 and np.ptp(r.upper_lateral_rate) > 0.01
    assert (r.phase == 3).any()                          # the springs still push in free flight
    gain = r.energy - r.energy[0]
    np.testing.assert_allclose(gain, r.spring_work, rtol=0, atol=1e-7 * r.spring_work[-1])
    h = r.angular_momentum
    assert np.max(np.abs(h - h[0])) < 1e-8 * np.linalg.norm(h[0])


def test_a_linear_momentum_constant_on_the_rails():
    from stagesep_core.models import exact as X
    from stagesep_core.models.exact_model import ExactModel

    v = scanner(1, mu=0.0, dx0=5.0).replace(
        separation=SeparationSystem(springs=_ring(scale=(1.0, 1.2, 0.8, 1.0))))
    m = ExactModel(v)
    sol = solve_ivp(m.phase1_rhs, (0.0, 0.3), m.initial_state(), method="DOP853", rtol=1e-11,
                    atol=1e-12, dense_output=True)
    P = m.prm
    m1, m2 = P[X.M1], P[X.M2]
    mom = []
    for t in np.linspace(0.0, 0.3, 7):
        y = sol.sol(t)
        wk = np.empty(X.KANE_WORK)
        X.kane(y, 1, P, wk, t)
        p = m1 * wk[X.W_V1:X.W_V1 + 3] + m2 * y[4:7]          # lower axes
        mom.append(X.quat_to_matrix(y[0:4]) @ p)
    mom = np.array(mom)
    assert np.max(np.abs(mom - mom[0])) < 1e-9 * np.linalg.norm(mom[0])


# ------------------------------------------------------------------ (b) on-axis springs
@pytest.mark.parametrize("radius", [0.0, 0.8])
def test_b_on_axis_springs_give_the_energy_closed_form(radius):
    springs = _ring(radius=radius, stroke=0.4)           # done inside phase 1 (travel 5.3 ft)
    v = _quiet(dx0=5.0).replace(separation=SeparationSystem(springs=springs))
    mu12 = v.reduced_mass
    work = sum(s.work() for s in springs)                # ∫ max(0, F0 − k e) de, by hand
    assert work == pytest.approx(4 * (300.0 * 0.4 - 0.5 * 500.0 * 0.16))
    # rtol 1e-12: the state carries the forward speed u1 (7433 ft/s), which sets the error
    # scale of the velocities at rtol 1e-10 (about 3e-9 relative on ṡ)
    s = simulate(v, rtol=1e-12, atol=1e-14).summary()
    vel = s["separation_velocity_ft_s"]
    assert 0.5 * mu12 * (vel ** 2 - 25.0) == pytest.approx(work, rel=1e-9)
    assert s["spring_energy_ft_lb"] == pytest.approx(work, rel=1e-12)
    assert s["upper_lateral_rate_at_rear_release_deg_s"] < 1e-9
    assert s["lower_lateral_rate_at_rear_release_deg_s"] < 1e-9
    row, st = _batch_row(v)
    assert st == 0
    # the engine's default rtol (1e-8) on states that carry u1: agreement to ~2e-7
    assert row["separation_velocity_ft_s"] == pytest.approx(vel, rel=1e-6)
    assert row["spring_energy_ft_lb"] == pytest.approx(work, rel=1e-9)
    # release from rest: the springs alone
    v0 = v.replace(dx0=0.0)
    s0 = simulate(v0, rtol=1e-12, atol=1e-14).summary()
    assert 0.5 * mu12 * s0["separation_velocity_ft_s"] ** 2 == pytest.approx(work, rel=1e-9)
    assert s0["separation_velocity_decrease_pct"] == pytest.approx(0.0, abs=1e-6)


# ------------------------------------------------------------------ (c) residual thrust
def _thrust(T, t_end=20.0):
    return ThrustTable(time=(0.0, t_end), force=(T, T))


def _release_time(dx0, a, x):
    return (dx0 - math.sqrt(dx0 * dx0 - 2.0 * a * x)) / a     # x = dx0 t − ½ a t²


def test_c_constant_residual_thrust_closed_form_release_times():
    T, dx0 = 40.0, 20.0
    v = _quiet(dx0=dx0).replace(separation=SeparationSystem(lower_thrust=_thrust(T, 40.0)))
    a = T / v.lower.mass
    g = v.guide
    t1 = _release_time(dx0, a, g.front_release_travel)
    t2 = _release_time(dx0, a, g.rear_release_travel)
    s = simulate(v).summary()
    assert s["t_front_release_s"] == pytest.approx(t1, rel=1e-9)
    assert s["t_rear_release_s"] == pytest.approx(t2, rel=1e-9)
    assert s["separation_velocity_ft_s"] == pytest.approx(dx0 - a * t2, rel=1e-9)
    # the recontact watch (issue 23): the thrust lasts past the closure, the gap is a parabola
    # symmetric about dx0 / a (its maximum): the rear shoe is back at the rail end at
    # 2 dx0 / a - t_rear
    closure = 2.0 * dx0 / a - t2
    assert s["t_recontact_s"] == pytest.approx(closure, rel=1e-6)
    row, st = _batch_row(v)
    assert st == STATUS_RECONTACT
    assert row["t_rear_release_s"] == pytest.approx(t2, rel=1e-8)
    assert row["t_recontact_s"] == pytest.approx(closure, rel=1e-6)


def test_c_thrust_that_ends_in_time_no_recontact():
    v = _quiet(dx0=20.0).replace(separation=SeparationSystem(lower_thrust=_thrust(40.0, 1.0)))
    s = simulate(v).summary()
    assert math.isnan(s["t_recontact_s"])
    row, st = _batch_row(v)
    assert st == 0 and math.isnan(row["t_recontact_s"])


def test_c_large_thrust_binds_with_a_clear_status():
    v = _quiet(dx0=5.0).replace(separation=SeparationSystem(lower_thrust=_thrust(200.0)))
    with pytest.raises(SeparationStalled, match="thrust stopped the sliding"):   # mu = 0
        simulate(v)
    with pytest.raises(SeparationStalled, match="friction and thrust stopped the sliding"):
        simulate(v.replace(mu=0.1))
    row, st = _batch_row(v)
    assert st in (3, 13) and math.isnan(row["t_rear_release_s"])


# ------------------------------------------- (d) one offset spring: a second formulation
def _skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _quat_matrix(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _qdot(q, w):                      # body rates w
    a, b, c, d = q
    return 0.5 * np.array([-b * w[0] - c * w[1] - d * w[2], a * w[0] + c * w[2] - d * w[1],
                           a * w[1] - b * w[2] + d * w[0], a * w[2] + b * w[1] - c * w[0]])


def _newton_euler_phase1(v, t_end):
    """Phase 1 as two free Newton-Euler bodies plus 5 rail constraints (relative rotation
    locked, the upper c.g.'s lateral position in lower axes fixed) by Lagrange multipliers;
    inertial velocities, body rates; no friction.  Returns the solution."""
    u, lo, g, c = v.upper, v.lower, v.guide, v.conditions
    (sp,) = v.separation.springs
    m1, m2 = u.mass, lo.mass
    I1b, I2b = u.inertia_tensor(), lo.inertia_tensor()
    e1 = np.array([0.0, u.cg_offset_y, u.cg_offset_z])
    e2 = np.array([0.0, lo.cg_offset_y, lo.cg_offset_z])
    p = np.array([sp.station, sp.radius * math.cos(sp.azimuth) - e1[1],
                  sp.radius * math.sin(sp.azimuth) - e1[2]])
    x_p0 = g.l30 + g.l1 + sp.station

    def rhs(t, y):
        q1, q2 = y[0:4], y[4:8]
        v1, v2, w1b, w2b, D = y[8:11], y[11:14], y[14:17], y[17:20], y[20:23]
        C1, C2 = _quat_matrix(q1), _quat_matrix(q2)
        w1, w2 = C1 @ w1b, C2 @ w2b
        I1, I2 = C1 @ I1b @ C1.T, C2 @ I2b @ C2.T
        cx, cy, cz = C2[:, 0], C2[:, 1], C2[:, 2]
        rp = D + C1 @ p                                 # the spring's point from the lower c.g.
        e = cx @ rp - x_p0
        f = max(0.0, sp.force - sp.rate * e) if e < sp.stroke else 0.0
        F1, F2 = f * cx, -f * cx
        M1, M2 = np.cross(C1 @ p, F1), np.cross(rp, F2)
        # unknowns [v̇1, v̇2, ω̇1, ω̇2, λ(5)], inertial
        G = np.zeros((5, 12))
        G[0:3, 6:9], G[0:3, 9:12] = np.eye(3), -np.eye(3)
        gdot_u = np.zeros(5)
        for j, cj in enumerate((cy, cz)):
            G[3 + j, 0:3], G[3 + j, 3:6], G[3 + j, 9:12] = cj, -cj, np.cross(cj, D)
            dcj = np.cross(w2, cj)
            gdot_u[3 + j] = dcj @ (v1 - v2) + (np.cross(dcj, D) + np.cross(cj, v1 - v2)) @ w2
        M = np.zeros((12, 12))
        M[0:3, 0:3], M[3:6, 3:6] = m1 * np.eye(3), m2 * np.eye(3)
        M[6:9, 6:9], M[9:12, 9:12] = I1, I2
        rhs_f = np.concatenate([F1, F2, M1 - np.cross(w1, I1 @ w1), M2 - np.cross(w2, I2 @ w2)])
        K = np.block([[M, -G.T], [G, np.zeros((5, 5))]])
        sol = np.linalg.solve(K, np.concatenate([rhs_f, -gdot_u]))
        a1, a2, al1, al2 = sol[0:3], sol[3:6], sol[6:9], sol[9:12]
        dw1b = C1.T @ al1                               # ω̇ body = Cᵀ α (ω × ω = 0)
        dw2b = C2.T @ al2
        return np.concatenate([_qdot(q1, w1b), _qdot(q2, w2b), a1, a2, dw1b, dw2b, v1 - v2])

    w0 = np.array([c.spin, c.q0, c.r0])
    rho0 = np.array([g.l30 + g.l1, 0.0, 0.0]) + e1 - e2
    v2 = np.array([c.u1 - c.dx0, 0.0, 0.0]) - m1 / (m1 + m2) * np.cross(w0, rho0)
    v1 = v2 + np.cross(w0, rho0) + np.array([c.dx0, 0.0, 0.0])
    q = np.array([1.0, 0.0, 0.0, 0.0])
    y0 = np.concatenate([q, q, v1, v2, w0, w0, rho0])
    return solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=1e-12, atol=1e-13,
                     dense_output=True)


def test_d_one_offset_spring_against_newton_euler_with_multipliers():
    spring = Spring(station=-2.0, radius=0.7, azimuth=math.radians(30.0), force=400.0,
                    rate=400.0, stroke=1.0)             # force 0 at the end of the stroke
    v = scanner(1, spin=2.0, mu=0.0, q0=0.0, r0=0.0, dx0=4.0).replace(
        separation=SeparationSystem(springs=(spring,)))
    r = simulate(v)
    t1 = r.t_front_release
    ne = _newton_euler_phase1(v, t1)
    y = ne.sol(t1)
    C1 = _quat_matrix(y[0:4])
    C2 = _quat_matrix(y[4:8])
    s_ne = (C2.T @ y[20:23])[0] - (v.guide.l30 + v.guide.l1)
    assert s_ne == pytest.approx(v.guide.phase1_travel, rel=1e-8)     # the same release
    w1b = y[14:17]
    i = np.flatnonzero(r.phase == 1)[-1]
    # the spring's moment tilts the spinning vehicle: a clear lateral rate
    assert math.hypot(w1b[1], w1b[2]) > 1e-3
    np.testing.assert_allclose([r.q1[i], r.r1[i]], w1b[1:], rtol=1e-7, atol=1e-10)
    np.testing.assert_allclose(r.p1[i], w1b[0], rtol=1e-9)
    # the sliding speed: the relative velocity along the lower axis
    np.testing.assert_allclose(r.dx[i], (C2.T @ (y[8:11] - y[11:14]))[0]
                               - np.cross(y[17:20], C2.T @ y[20:23])[0], rtol=1e-8)
    assert np.allclose(C1, C2, atol=1e-9)                               # rails: no relative turn


# ------------------------------------------------------------------ input and models
def test_vehicle_file_separation_system_us_and_si():
    base = {"upper": {"mass": 28.53, "ixx": 9.22, "iyy": 193.8},
            "lower": {"mass": 26.05, "ixx": 22.73, "iyy": 1344.0, "ixz": 3.4},
            "guide": {"l1": 2.966, "shoe_spacing": 2.541, "l30": 9.63, "phase1_travel": 5.3},
            "conditions": {"spin": 29.8, "q0": 0.0, "r0": 0.078, "dx0": 0.0, "u1": 7433.0,
                           "mu": 0.1}}
    us = dict(base, units="US",
              springs=[{"station": -0.5, "radius": 0.3, "azimuth_deg": 90.0, "force": 200.0,
                        "rate": 400.0, "stroke": 0.3}])
    us["lower"] = dict(base["lower"], thrust={"time": [0.0, 0.2, 0.5], "force": [60.0, 20.0, 0.0],
                                              "misalignment_y_deg": 1.0})
    v = vehicle_from_dict(us)
    (sp,) = v.separation.springs
    assert sp.azimuth == pytest.approx(math.pi / 2) and sp.force == 200.0
    assert v.separation.lower_thrust.misalignment_y == pytest.approx(math.radians(1.0))
    ft, lbf = 0.3048, 4.4482216152605
    si = {"units": "SI", "springs": [{"station": -0.5 * ft, "radius": 0.3 * ft, "azimuth_deg": 90.0,
                                      "force": 200.0 * lbf, "rate": 400.0 * lbf / ft,
                                      "stroke": 0.3 * ft}]}
    vs = vehicle_from_dict({**us, **si})
    (s2,) = vs.separation.springs
    for f in ("station", "radius", "force", "rate", "stroke"):
        assert getattr(s2, f) == pytest.approx(getattr(sp, f), rel=1e-12)
    with pytest.raises(InputError, match=r"springs\[0\]\.stroke"):
        vehicle_from_dict({**us, "springs": [dict(us["springs"][0], stroke=-1.0)]})
    with pytest.raises(InputError, match=r"springs\[0\]\.colour"):
        vehicle_from_dict({**us, "springs": [dict(us["springs"][0], colour=1)]})
    with pytest.raises(InputError, match="strictly increasing"):
        vehicle_from_dict({**us, "lower": dict(base["lower"],
                                              thrust={"time": [0.0, 0.0], "force": [1.0, 0.0]})})
    # dx0 = 0 with nothing driving the stages apart: a clear error naming dx0
    with pytest.raises(InputError, match="dx0"):
        vehicle_from_dict(dict(base, units="US"))


@pytest.mark.parametrize("model", ["longren", "corrected"])
def test_reduced_models_refuse_the_separation_system(model):
    v = scanner(1).replace(separation=SeparationSystem(springs=_ring()))
    with pytest.raises(InputError, match=r"\[\[springs\]\]"):
        simulate(v, model=model)
    if model == "corrected":
        with pytest.raises(InputError, match=r"\[\[springs\]\]"):
            simulate_batch([v], "corrected")


def test_new_keys_are_headline_columns_and_zero_without_a_system():
    s = simulate(scanner(1)).summary()
    assert math.isnan(s["spring_energy_ft_lb"]) and math.isnan(s["t_recontact_s"])  # no system
    assert s["separation_velocity_ft_s"] == pytest.approx(20.0 * (1 - s[
        "separation_velocity_decrease_pct"] / 100.0), rel=1e-12)
    assert {"separation_velocity_ft_s", "spring_energy_ft_lb", "t_recontact_s"} <= set(HEADLINE_KEYS)


def _scanner_springs_and_tail_off():
    sep = SeparationSystem(springs=_ring(scale=(1.0, 1.1, 0.9, 1.0)),
                           lower_thrust=ThrustTable(time=(0.0, 0.2, 0.5), force=(60.0, 20.0, 0.0),
                                                    offset_y=0.05, misalignment_z=0.01),
                           upper_thrust=ThrustTable(time=(0.3, 0.35, 2.0),
                                                    force=(0.0, 30.0, 30.0)))
    # dx0 8 ft/s: slow separations (dx0 = 6 ft/s without springs) already differ by ~6e-5
    # at the engine's default rtol
    return scanner(2, dx0=8.0).replace(separation=sep)


def _kestrel_springs():
    return load_vehicle(EXAMPLES / "kestrel.toml")


def _long_stroke(stroke=0.35, rate=1000.0):
    """The Kestrel springs with a stroke (m) past the front-shoe release (0.25 m travel;
    the rear shoes leave at 0.55 m) and a softer rate (N/m), so that each still pushes at
    its end: a jump in phase 2 (the stages turned: the four end one after another)."""
    v = _kestrel_springs()
    springs = tuple(Spring(station=s.station, radius=s.radius, azimuth=s.azimuth, force=s.force,
                           rate=rate * 0.3048 / 4.4482216152605, stroke=stroke / 0.3048)
                    for s in v.separation.springs)
    return v.replace(separation=SeparationSystem(springs=springs,
                                                 lower_thrust=v.separation.lower_thrust))


#: Peaks of a few microseconds (in phase 2 the springs end one after another, and while
#: some still push their moment loads the shoes): the one-case path samples each side of
#: each restart (before: uniform samples only, which missed them: 0.380 lb against 0.436);
#: the batch engine takes the value just before each jump at its located end of stroke,
#: which agrees to 1e-5 at rtol 1e-10 (1e-9 at the default): these columns to 1e-4.
_SPIKES = ("friction_peak_phase2_lb", "tipoff_moment_peak_ft_lb")


@pytest.mark.parametrize("make, spikes", [
    (_scanner_springs_and_tail_off, ()),
    (_long_stroke, _SPIKES),                               # the springs end in phase 2
    (lambda: _long_stroke(0.7, 500.0), ())])               # ... in free flight
def test_batch_agrees_with_one_case_path_with_springs_and_tail_off(make, spikes):
    v = make()
    s = simulate(v, rtol=1e-12, atol=1e-14).summary()
    # the engine at its default rtol (the documented < 1e-4), and tighter (same physics)
    for rtol, atol, rel in ((None, 1e-12, 1e-4), (1e-10, 1e-14, 5e-7)):
        out = simulate_batch([v], rtol=rtol, atol=atol)
        row, st = dict(zip(out.columns, out.data[0])), int(out.status[0])
        assert st == 0
        for k in HEADLINE_KEYS:
            if math.isnan(s[k]):
                assert math.isnan(row[k]), k
            elif k in spikes:
                assert row[k] == pytest.approx(s[k], rel=1e-4), (k, rtol)
            else:
                assert row[k] == pytest.approx(s[k], rel=rel, abs=1e-9), (k, rtol)


# ------------------------------------------------------------------ dispersions (item 4)
def test_dispersions_of_the_separation_system():
    from stagesep_core import montecarlo as mc
    from pathlib import Path
    from stagesep_core.inputs.vehicle_io import load_vehicle

    k = load_vehicle(Path(__file__).resolve().parents[1] / "examples" / "kestrel.toml")
    d = mc.default_dispersions("exact", k)
    for name in ("separation.spring3_force", "separation.spring0_azimuth",
                 "separation.lower_thrust_level", "separation.lower_thrust_time_shift"):
        assert name in d
    assert "separation.spring4_force" not in d and "separation.upper_thrust_level" not in d
    assert not mc.separation_dispersions(scanner(1))
    X = mc.sample_inputs(7, 0, 400, d, k)
    f = X[:, [mc.INPUT_COLUMNS.index(f"spring{j}_force_lb") for j in range(4)]]
    nominal = k.separation.springs[0].force
    assert np.std(f, axis=0) == pytest.approx(np.full(4, 0.03 * nominal), rel=0.15)
    assert abs(np.corrcoef(f.T)[0, 1]) < 0.15                   # independent per spring
    # the sample the engine integrates is the sample's vehicle
    v = mc.sample_vehicle(X[3], k)
    assert v.separation.springs[2].force == X[3, mc.INPUT_COLUMNS.index("spring2_force_lb")]
    P = mc.kernel_params(X[3:4], k)
    from stagesep_core.models.params import params_from_vehicle
    np.testing.assert_array_equal(P[:, 0], params_from_vehicle(v))


def test_check_counts_a_nominal_recontact_as_an_exceedance():
    from stagesep_core.studies.requirements import parse_requirements
    from stagesep_core.studies.verdict import evaluate

    v = _quiet(dx0=20.0).replace(separation=SeparationSystem(lower_thrust=_thrust(40.0)))
    nominal = simulate(v).summary()
    assert math.isfinite(nominal["t_recontact_s"])
    req = parse_requirements({"limits": {"upper_lateral_rate_at_rear_release_deg_s": {"max": 8.0}}})
    verdict = evaluate(req, nominal)
    assert not verdict.passed and "recontact" in verdict.rows[0].note
    assert verdict.rows[0].margin > 0.0          # the limit itself is met: the recontact fails it


# ------------------------------------------------------------------ the engine at the jumps
# A spring's end of stroke with its force still above 0 is a jump of the right-hand side:
# the engine integrates each step on one side's smooth branch, locates the crossing on the
# step's dense output and restarts there (stagesep_core.engine.jumps).
def _restarts(v):
    """Run one case on the plain-Python engine, recording every restart at a jump:
    (phase, t, y, the sides before, the sides after); and the accepted steps' ends."""
    g, _ = namespace(get_engine("exact").model, compiled=False)
    inner = g["restart_at_jump"]
    seen = []
    ends = []
    step = g["accepted_step"]

    def spy_step(*args):
        res = step(*args)
        ends.append(res[0])
        return res

    def spy(phase, t, y, f, gv, t_new, y_new, f_new, P, *rest):
        before = P[len(PARAM_NAMES):].copy()
        t_end, jumped = inner(phase, t, y, f, gv, t_new, y_new, f_new, P, *rest)
        if jumped:
            seen.append((phase, t_end, y_new.copy(), before, P[len(PARAM_NAMES):].copy()))
        return t_end, jumped

    g["restart_at_jump"] = spy
    g["accepted_step"] = spy_step
    P = params_batch([v])
    out = np.empty((1, len(HEADLINE_KEYS)))
    status = np.zeros(1, np.int64)
    steps = np.zeros(1, np.int64)
    g["solve_cases"](P, 1e-8, 1e-12, 60.0, True, out, status, steps)
    assert status[0] == 0
    return seen, np.array(ends), out[0, HEADLINE_KEYS.index("t_rear_release_s")]


# the plain-Python engine warns where numba does not: -inf observables (no clearance
# geometry) in the peak parabola
@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
@pytest.mark.parametrize("make, phase, n_restarts", [
    (_kestrel_springs, 1, 1),                           # on the rails: the four end together
    (_long_stroke, 2, 4)])  # stages turned: each its own end
def test_the_restart_is_at_the_end_of_stroke(make, phase, n_restarts):
    v = make()
    seen, ends, t_rear = _restarts(v)
    n = len(v.separation.springs)
    assert len(seen) == n_restarts, [(s[0], s[1]) for s in seen]
    assert np.all(seen[0][3][:n] == 1.0) and np.all(seen[-1][4][:n] == -1.0)
    events = ExactModel(v).kink_functions(phase)[:n]      # the one-case path's (e* - e, ft)
    for ph, t_e, y_e, before, after in seen:
        assert ph == phase
        flipped = np.flatnonzero(before[:n] != after[:n])
        assert flipped.size == n // n_restarts
        for k in flipped:
            # scipy-style: each flipped spring's event function is 0 at the restart
            assert abs(events[k](t_e, y_e)) < 1e-10, (k, events[k](t_e, y_e))
    # ... and the springs still pushed there: their ends are jumps
    s0 = v.separation.springs[0]
    assert s0.force - s0.rate * s0.stroke > 0.0
    # the tail-off's knots (0.1 s, 0.3 s: kinks at known times) are landed on exactly
    knots = np.array(v.separation.lower_thrust.time[1:])
    assert t_rear > knots[0]
    for tk in knots[knots < t_rear]:
        assert np.any(ends == tk), (tk, ends[np.argmin(np.abs(ends - tk))])


def test_the_steps_a_case_takes_fell():
    # Kestrel's four springs + tail-off took 44 accepted steps a case when every step
    # across the end of stroke was rejected and shrunk (before the jump restart); the
    # same vehicle without a separation system takes 14
    v = _kestrel_springs()
    spins = v.conditions.spin * np.linspace(0.8, 1.2, 8)
    out = get_engine("exact").solve(params_batch([v.replace(spin=float(s)) for s in spins]))
    assert np.all(out.status == 0)
    assert np.max(out.n_steps) <= 30, out.n_steps
