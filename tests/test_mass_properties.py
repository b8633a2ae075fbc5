"""Mass-property generality of the exact model (c.g. offsets, full inertia tensors),
the pointing and coning outputs and the aft-end clearance (issue 10, items 1, 2, 6)."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from stagesep_core import HEADLINE_KEYS, engine, scanner, simulate
from stagesep_core.models import exact as X
from stagesep_core.models.headline import EXACT_ONLY_KEYS
from stagesep_core.models.params import DX0, P0, Q0, R0, params_from_vehicle
from stagesep_core.inputs.vehicle import InputError

TIGHT = dict(rtol=1e-12, atol=1e-12)
#: Clearance geometry used below: aft end 1.03 ft behind the rear shoe, bore 0.2 ft
#: larger than the aft-end circle, forward end 1 ft beyond the rail end (17.47 ft).
GEOMETRY = dict(aft_end=4.0, aft_radius=0.5, forward_end=18.5, bore_radius=0.7)


def with_stages(v, upper=None, lower=None):
    """A copy of ``v`` with fields of its stages changed."""
    return v.replace(upper=dataclasses.replace(v.upper, **(upper or {})),
                     lower=dataclasses.replace(v.lower, **(lower or {})))


def with_geometry(v, **kw):
    g = dict(GEOMETRY, **kw)
    return with_stages(v, dict(aft_end=g["aft_end"], aft_radius=g["aft_radius"]),
                       dict(forward_end=g["forward_end"], bore_radius=g["bore_radius"]))


#: A general vehicle: both c.g.s off their axes, full tensors (all products, I_zz != I_yy).
GENERAL_UPPER = dict(cg_offset_y=0.02, cg_offset_z=-0.015, izz=200.0, ixy=0.8, ixz=-1.2, iyz=0.5)
GENERAL_LOWER = dict(cg_offset_y=-0.01, cg_offset_z=0.03, izz=1330.0, ixy=1.1, iyz=-0.7)


def general(case=1, **changes):
    return with_stages(scanner(case, **changes), GENERAL_UPPER, GENERAL_LOWER)


def _rel(a, b, floor):
    if math.isnan(a) or math.isnan(b):
        return 0.0 if math.isnan(a) and math.isnan(b) else math.inf
    return abs(a - b) / max(abs(b), floor)


# ------------------------------------------------------------ numbers that must not move
#: How closely the one-case path (rtol 1e-10) reproduces the recorded numbers.  Not 1e-9:
#: the record was made where OpenBLAS ran its Haswell kernels; on AVX-512 (its SkylakeX
#: kernels) the solver's round-off differs and the numbers move by up to 2.5e-9 (rates) and
#: 1.4e-8 (the separation-velocity decrease, a 3-4 % difference of two speeds: 1.4e-8 of it
#: is 4e-10 of the speed ratio), measured with OPENBLAS_CORETYPE=Haswell and =SkylakeX.  A
#: physics change moves them by 1e-6 or more.
RECORD_RTOL = 1e-8
def test_default_mass_properties_reproduce_the_recorded_numbers():
    """With the new parameters at their defaults (no offsets, axisymmetric upper stage,
    lower stage with only I_xz2) every headline number is the one recorded before the
    mass-property generalisation (one-case path, rtol 1e-10)."""
    ref = json.loads((Path(__file__).parent / "data" / "exact_headline_reference.json").read_text())
    for row in ref["rows"]:
        c = row["inputs"]
        v = scanner(c["case"], **{k: val for k, val in c.items() if k != "case"})
        got = simulate(v, model="exact", free_flight_time=0.0, rtol=ref["rtol"]).summary()
        for key, val in row["values"].items():
            if key == "separation_velocity_decrease_pct":
                # 100 (1 - v/v_ideal): the speed ratio's error, in percentage points
                err, tol = abs(got[key] - val) / 100.0, RECORD_RTOL
            else:
                err, tol = _rel(got[key], val, 1e-300), RECORD_RTOL
            assert err <= tol, (f"{key} of {c} moved from the recorded {val!r} to {got[key]!r} "
                                f"({err:.1e} > {tol:.0e}): a physics change, not round-off")


# ------------------------------------------------------------------------ invariants
@pytest.fixture(scope="module")
def general_frictionless():
    return simulate(general(1, mu=0.0), model="exact", **TIGHT)


def test_general_vehicle_is_valid():
    v = general(1)
    for st in (v.upper, v.lower):
        lam = st.principal_moments()
        assert min(lam) > 0 and max(lam) <= sum(lam) - max(lam)
    assert v.upper.yaw_inertia == 200.0 and scanner(1).upper.yaw_inertia == scanner(1).upper.iyy


def test_energy_and_momentum_conserved_with_offsets_and_tensors(general_frictionless):
    r = general_frictionless
    assert set(np.unique(r.phase)) == {1, 2, 3}
    e, h = r.energy, r.angular_momentum
    assert np.abs(e - e[0]).max() / e[0] <= 1e-9
    assert np.linalg.norm(h - h[0], axis=1).max() / np.linalg.norm(h[0]) <= 1e-9


def test_energy_lost_equals_friction_work_with_offsets_and_tensors():
    r = simulate(general(2, mu=0.2), model="exact", **TIGHT)
    lost, work = r.energy[0] - r.energy, r.friction_work
    assert work[-1] > 10.0
    assert np.abs(lost - work).max() / work[-1] <= 1e-8
    h = r.angular_momentum            # friction is internal: H still conserved
    assert np.linalg.norm(h - h[0], axis=1).max() / np.linalg.norm(h[0]) <= 1e-9


def test_constraint_residuals_at_round_off_with_offsets(general_frictionless):
    r = general_frictionless
    assert r.constraint_residual[r.phase < 3].max() <= 1e-11


@pytest.mark.parametrize("u1", [0.0, 20000.0])
def test_galilean_invariance_with_offsets_and_tensors(u1):
    ref = simulate(general(3), model="exact", free_flight_time=0.0, **TIGHT).summary()
    got = simulate(general(3, u1=u1), model="exact", free_flight_time=0.0, **TIGHT).summary()
    for key in HEADLINE_KEYS:
        assert _rel(got[key], ref[key], 1e-9) <= 1e-7, (key, got[key], ref[key])


def test_initial_momentum_kernel_matches_the_state():
    """H of the vehicle at t = 0 from the parameters (used for the pointing angle in the
    batch engine) equals H computed from the initial state of the one-case path."""
    v = general(2)
    from stagesep_core.models.exact_free import upper_initial_momentum
    from stagesep_core.models.exact_model import ExactModel

    m = ExactModel(v)
    out = m.outputs(m.initial_state()[:, None], 1)
    h_state = out["angular_momentum"][0]
    np.testing.assert_allclose(X.initial_momentum(m.prm), h_state, rtol=1e-13, atol=1e-9)
    # and the upper stage's own (the inherited pointing's H1, issue 15)
    np.testing.assert_allclose(upper_initial_momentum(m.prm), out["upper_angular_momentum"][0],
                               rtol=1e-13, atol=1e-9)


# ------------------------------------------------------------- limits with closed forms
def test_offset_without_spin_or_rates_produces_no_motion():
    """Spin 0, q0 = r0 = 0, c.g.s off their axes: the stages slide apart along the rails
    (H = m12 ρ × Δẋ x̂ is constant without any rotation) and nothing else moves: no
    angular acceleration, no shoe force, no friction, constant Δẋ."""
    v = with_stages(scanner(1), GENERAL_UPPER, dict(GENERAL_LOWER, ixz=3.4))
    P = params_from_vehicle(v)
    P[P0] = P[Q0] = P[R0] = 0.0
    y0 = np.empty(X.PHASE1_SIZE)
    X.initial_state(P, y0)
    sol = solve_ivp(lambda t, y: X.phase1_rhs(y, P), (0.0, 0.25), y0, method="DOP853",
                    rtol=1e-10, atol=1e-12, dense_output=True)
    wk = np.empty(X.KANE_WORK)
    for t in np.linspace(0.0, 0.25, 6):
        y = sol.sol(t)
        assert np.abs(y[7:10]).max() <= 1e-13              # ω2 stays 0
        assert abs(y[X.DS] - P[DX0]) <= 1e-12                # Δẋ constant (friction 0)
        X.kane(y, 1, P, wk)
        assert np.abs(wk[X.W_SHOE:X.W_SHOE + 4]).max() <= 1e-9
    # phase 2, joint straight: still nothing
    y2 = np.empty(X.PHASE2_SIZE)
    X.phase1_to_phase2(0.0, sol.sol(0.25), P, y2)
    dy = X.phase2_rhs(y2, P)
    assert dy[X.S] == P[DX0]                                 # ṡ = Δẋ0: the sliding
    assert np.abs(np.r_[dy[4:10], dy[11:16]]).max() <= 1e-11


@pytest.mark.parametrize("mu", [0.0, 0.2])
def test_offset_centripetal_shoe_load(mu):
    """Steady spin about the x axis (transverse inertias so large that the rotation stays
    about x and the angular accelerations vanish): the upper c.g. circles the system c.g.
    at the radius (m2/m_t)|e1 − e2| (lateral), so the rails carry its centripetal force
    m1 (m2/m_t) p² (e2 − e1) = m12 p² (e2 − e1), towards the axis: f (pitch plane, z) and g
    (yaw plane, y).  With no moment about the upper c.g. the front and rear shoes share it
    by l1 f1 + l2 f2 = e_z1 τ and l1 g1 + l2 g2 = e_y1 τ, τ the friction force on the upper
    stage (its moment about an offset c.g.)."""
    e1, e2 = (0.004, -0.003), (-0.006, 0.007)
    v = scanner(1, q0=0.0, r0=0.0, mu=mu)
    v = with_stages(v, dict(iyy=1e3, cg_offset_y=e1[0], cg_offset_z=e1[1]),
                    dict(iyy=1e10, ixz=0.0, cg_offset_y=e2[0], cg_offset_z=e2[1]))
    r = simulate(v, model="exact", free_flight_time=0.0)
    ph = r.phase == 1
    m12, p = v.reduced_mass, r.p1[ph]
    f_sum, g_sum = r.f1[ph] + r.f2[ph], r.g1[ph] + r.g2[ph]
    np.testing.assert_allclose(f_sum, m12 * p ** 2 * (e2[1] - e1[1]), rtol=1e-5)
    np.testing.assert_allclose(g_sum, m12 * p ** 2 * (e2[0] - e1[0]), rtol=1e-5)
    assert 115.0 < m12 * 29.8 ** 2 * 0.01 < 125.0      # the "about 120 lb per 0.01 ft"
    l1, l2 = v.guide.l1, v.guide.l2
    sign = 1.0 if mu == 0.0 else -1.0                  # friction on the upper stage: aft
    tau = sign * r.friction[ph]
    scale = l1 * np.abs(f_sum).max()
    np.testing.assert_allclose(l1 * r.f1[ph] + l2 * r.f2[ph], e1[1] * tau, atol=1e-5 * scale)
    np.testing.assert_allclose(l1 * r.g1[ph] + l2 * r.g2[ph], e1[0] * tau, atol=1e-5 * scale)
    if mu > 0.0:       # the friction moment is resolved: well above the tolerance
        assert np.abs(e1[1] * tau).min() > 10 * 1e-5 * scale


# ---------------------------------------------------------------- pointing and coning
def test_pointing_and_coning_zero_without_imbalance_or_rates():
    v = with_geometry(with_stages(scanner(1, q0=0.0, r0=0.0), None, dict(ixz=0.0)))
    s = simulate(v, model="exact", free_flight_time=0.0).summary()
    b = engine.simulate_batch([v])
    for key in ("upper_momentum_pointing_deg", "upper_coning_half_angle_deg"):
        assert abs(s[key]) <= 1e-9, (key, s[key])
        assert abs(b.column(key)[0]) <= 1e-9, key
    # perfectly aligned and balanced: the aft end never leaves the axis
    for res in (s, {k: b.column(k)[0] for k in HEADLINE_KEYS}):
        assert res["aft_end_radial_excursion_max_ft"] <= 1e-9
        assert res["clearance_min_ft"] == pytest.approx(0.7 - 0.5, abs=1e-12)


@pytest.mark.parametrize("case", [1, 2, 3])
def test_coning_half_angle_is_eq60_for_a_symmetric_upper_stage(case):
    """Symmetric upper stage without products: H1 = (I_xx p, I_yy q, I_yy r) and the angle
    between its axis and H1 is Eq. (60), also with the lower stage's offsets and products."""
    for v in (scanner(case), with_stages(scanner(case), None, GENERAL_LOWER)):
        s = simulate(v, model="exact", free_flight_time=0.0).summary()
        assert s["upper_coning_half_angle_deg"] == pytest.approx(
            s["coning_angle_at_rear_release_deg"], rel=1e-12)
    s = simulate(scanner(case), model="corrected").summary()
    assert s["upper_coning_half_angle_deg"] == pytest.approx(s["coning_angle_at_rear_release_deg"],
                                                             rel=1e-12)


def test_coning_half_angle_differs_from_eq60_with_upper_products():
    """With products of inertia (or I_zz != I_yy) H1 is not (I_xx p, I_yy q, I_yy r): Eq. (60)
    misses the products' contribution, which here dominates at the small lateral rates."""
    v = general(1)
    r = simulate(v, model="exact", free_flight_time=0.05)
    s = r.summary()
    assert abs(s["upper_coning_half_angle_deg"] - s["coning_angle_at_rear_release_deg"]) > 0.05
    # the half-angle is the angle between the upper axis and H1 (independent: from H1 and
    # the body rates at rear release, H1 = I1 ω1 in upper axes)
    last2 = np.flatnonzero(r.phase == 2)[-1]
    w = np.array([r.p1[last2], r.q1[last2], r.r1[last2]])
    h = v.upper.inertia_tensor() @ w
    assert s["upper_coning_half_angle_deg"] == pytest.approx(
        math.degrees(math.atan2(math.hypot(h[1], h[2]), h[0])), rel=1e-12)
    # H1 is constant in free flight (torque-free) and points where the pointing angle says
    h1 = r.upper_angular_momentum[r.phase == 3]
    assert np.linalg.norm(h1 - h1[0], axis=1).max() / np.linalg.norm(h1[0]) <= 1e-9


# --------------------------------------------------------------------------- clearance
def test_circle_max_distance_against_brute_force():
    rng = np.random.default_rng(5)
    phi = np.linspace(0.0, 2 * math.pi, 200001)
    for _ in range(40):
        c = rng.normal(0.0, 0.3, 2) * rng.choice([0.0, 1.0])
        # the upper axes tilted from the lower ones by up to 0.3 rad
        ang = rng.normal(0.0, 0.15, 3)
        k = np.array([[0, -ang[2], ang[1]], [ang[2], 0, -ang[0]], [-ang[1], ang[0], 0]])
        C = expm(k)
        a = rng.uniform(0.0, 1.0)
        pts = c[:, None] + a * (np.outer(C[1:, 1], np.cos(phi)) + np.outer(C[1:, 2], np.sin(phi)))
        brute = np.sqrt((pts ** 2).sum(axis=0)).max()
        got = X.circle_max_distance(c[0], c[1], C[1, 1], C[2, 1], C[1, 2], C[2, 2], a)
        assert got == pytest.approx(brute, rel=1e-9, abs=1e-12)
        assert got >= brute - 1e-12


def test_clearance_outputs_and_exit_event():
    v = with_geometry(scanner(1))
    r = simulate(v, model="exact")
    s = r.summary()
    te = s["t_aft_end_exit_s"]
    assert r.t_rear_release < te < r.t_rear_release + 0.2 and te == r.t_aft_end_exit
    # at the exit the aft-end centre is at the forward end; before it inside
    at = np.flatnonzero((r.phase == 3) & (r.t == te))
    assert r.aft_axial[at[0]] == pytest.approx(GEOMETRY["forward_end"], abs=1e-9)
    assert np.all(r.aft_axial[r.t < te] < GEOMETRY["forward_end"] + 1e-12)
    # free flight continued after the exit (free_flight_time 0.2 s), exit sample once
    assert r.t[-1] == pytest.approx(r.t_rear_release + 0.2) and np.all(np.diff(r.t[r.phase == 3]) > 0)
    # the window maxima are those of the histories over [0, t_exit]
    win = r.t <= te
    assert s["aft_end_radial_excursion_max_ft"] == pytest.approx(r.aft_excursion[win].max(), rel=1e-6)
    assert s["clearance_min_ft"] == pytest.approx(0.7 - r.aft_circle_max[win].max(), abs=1e-8)
    assert s["aft_end_radial_excursion_max_ft"] > 0.05      # the hinge angle shows
    # circle at least as far as its centre plus the radius times cos(tilt)
    assert np.all(r.aft_circle_max[win] >= r.aft_excursion[win] + 0.5 * np.cos(r.relative_angle[win])
                  - 1e-12)
    # no geometry: NaN, and the free flight ends at free_flight_time as before
    s0 = simulate(scanner(1), model="exact").summary()
    for key in ("aft_end_radial_excursion_max_ft", "clearance_min_ft", "t_aft_end_exit_s"):
        assert math.isnan(s0[key])


def test_clearance_geometry_validation():
    v = scanner(1)
    with pytest.raises(InputError, match="lower.forward_end"):
        with_stages(v, dict(aft_end=4.0, aft_radius=0.5))
    with pytest.raises(InputError, match="lower.forward_end.*rail end"):
        with_geometry(v, forward_end=15.0)
    with pytest.raises(InputError, match="upper.forward_end.*lower"):
        with_stages(v, dict(forward_end=1.0))
    with pytest.raises(InputError, match="lower.bore_radius"):
        with_geometry(v, bore_radius=0.0)


# ------------------------------------------------------ batch engine and reduced models
BATCH_CASES = [
    (with_geometry(scanner(1)), "scanner 1 + geometry"),
    (with_geometry(scanner(2, mu=0.25)), "scanner 2, mu 0.25"),
    (with_geometry(general(3)), "general 3"),
    (with_geometry(general(1, spin=40.0, shoe_spacing=4.0), forward_end=21.0), "general 1, spin 40"),
    (general(2, phase1_travel=1.0), "general 2, no geometry"),
]


def test_batch_agrees_with_one_case_path_on_new_outputs_and_general_mass_properties():
    vehicles = [v for v, _ in BATCH_CASES]
    out = engine.simulate_batch(vehicles)
    assert np.all(out.status == 0), out.status
    for i, (v, label) in enumerate(BATCH_CASES):
        ref = simulate(v, model="exact", free_flight_time=0.0).summary()
        for j, key in enumerate(out.columns):
            floor = 1e-5 if key.endswith("_ft") else 1e-6
            err = _rel(out.data[i, j], ref[key], floor)
            assert err <= 1e-4, f"{label}: {key} batch {out.data[i, j]!r} vs {ref[key]!r}"
    assert np.isnan(out.column("clearance_min_ft")[-1])
    # (t_recontact_s: NaN unless the stages close again; spring_energy_ft_lb: NaN without a
    # separation system, issue 16; the recontact watch's numbers without one, issue 23)
    by_design = [out.columns.index(k) for k in ("t_recontact_s", "spring_energy_ft_lb",
                                                "recontact_at", "recontact_closing_velocity_ft_s",
                                                "t_separation_complete_s",
                                                "gap_min_after_release_ft")]
    assert np.all(np.isfinite(np.delete(out.data[:-1], by_design, 1)))


@pytest.mark.parametrize("stage, field, value", [
    ("upper", "cg_offset_y", 0.01), ("upper", "cg_offset_z", -0.01), ("lower", "cg_offset_y", 0.01),
    ("lower", "cg_offset_z", 0.02), ("upper", "izz", 190.0), ("lower", "izz", 1340.0),
    ("upper", "ixy", 0.5), ("upper", "ixz", 0.5), ("upper", "iyz", 0.5), ("lower", "ixy", 0.5),
    ("lower", "iyz", 0.5),
])
def test_reduced_models_refuse_what_they_cannot_represent(stage, field, value):
    v = with_stages(scanner(1), **{stage: {field: value}})
    for model in ("corrected", "longren"):
        with pytest.raises(InputError, match=rf"{stage}\.{field} = .*{model}"):
            simulate(v, model=model)
    with pytest.raises(InputError, match=rf"{stage}\.{field} = .*corrected"):
        engine.simulate_batch([v], model="corrected")


def test_reduced_models_leave_exact_only_outputs_nan():
    s = simulate(with_geometry(scanner(1)), model="corrected").summary()
    assert all(math.isnan(s[k]) for k in EXACT_ONLY_KEYS)
    b = engine.simulate_batch([with_geometry(scanner(1))], model="corrected")
    assert all(math.isnan(b.column(k)[0]) for k in EXACT_ONLY_KEYS)


def test_toml_keys_us_and_si(tmp_path):
    """The new [upper]/[lower] keys, in US units and in SI (m, kg m^2) give the same vehicle."""
    from stagesep_core.inputs.vehicle_io import FT_M, SLUG_KG, load_vehicle

    base = (Path(__file__).parent / "data" / "scanner_us.toml").read_text()
    base = base.replace("ixz = 0.0", "ixz = -0.2", 1)           # the upper stage's
    extra_up = dict(cg_offset_y=0.01, cg_offset_z=-0.02, izz=190.0, ixy=0.3, iyz=0.1,
                    aft_end=4.0, aft_radius=0.5)
    extra_lo = dict(cg_offset_y=-0.01, izz=1340.0, ixy=0.4, iyz=-0.3, forward_end=18.5,
                    bore_radius=0.7)
    us = base.replace("[lower]", "\n".join(f"{k} = {v}" for k, v in extra_up.items()) + "\n[lower]", 1)
    us = us.replace("[guide]", "\n".join(f"{k} = {v}" for k, v in extra_lo.items()) + "\n[guide]", 1)
    (tmp_path / "us.toml").write_text(us)
    v = load_vehicle(tmp_path / "us.toml")
    for k, val in extra_up.items():
        assert getattr(v.upper, k) == val, k
    for k, val in extra_lo.items():
        assert getattr(v.lower, k) == val, k
    si = us.replace('units = "US"', 'units = "SI"')
    ft, i = FT_M, SLUG_KG * FT_M ** 2
    factor = dict(mass=SLUG_KG, ixx=i, iyy=i, izz=i, ixy=i, ixz=i, iyz=i, cg_offset_y=ft,
                  cg_offset_z=ft, aft_end=ft, aft_radius=ft, forward_end=ft, bore_radius=ft,
                  l1=ft, shoe_spacing=ft, l30=ft, phase1_travel=ft, dx0=ft, u1=ft)
    lines = []
    for line in si.splitlines():
        key = line.split("=")[0].strip()
        if "=" in line and key in factor:
            value = float(line.split("=")[1].split("#")[0])
            line = f"{key} = {value * factor[key]!r}"
        lines.append(line)
    (tmp_path / "si.toml").write_text("\n".join(lines))
    w = load_vehicle(tmp_path / "si.toml")
    assert v.upper.ixz == -0.2
    for k in list(extra_up) + ["mass", "ixx", "iyy", "ixz"]:
        assert getattr(w.upper, k) == pytest.approx(getattr(v.upper, k), rel=1e-12), k
    for k in extra_lo:
        assert getattr(w.lower, k) == pytest.approx(getattr(v.lower, k), rel=1e-12), k
    with pytest.raises(InputError, match="upper.bore_radius"):
        (tmp_path / "bad.toml").write_text(base.replace("[lower]", "bore_radius = 1.0\n[lower]", 1))
        load_vehicle(tmp_path / "bad.toml")
