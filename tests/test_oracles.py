"""Independent oracles: closed forms, sympy, and a second formulation."""

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from stagesep_core import scanner, simulate
from stagesep_core.models import exact as X
from stagesep_core.models.exact_model import ExactModel
from stagesep_core.models import reduced as K


def test_free_upper_stage_nutation_closed_form():
    """Torque-free symmetric body: tan θ = I_t ω_t / (I_s p), constant (Eq. 60),
    θ the angle between the body axis and the (inertially fixed) angular momentum."""
    v = scanner(1)
    r = simulate(v, model="exact", free_flight_time=0.3)
    free = r.phase == 3
    theta_eq60 = r.coning_angle[free]
    assert np.ptp(theta_eq60) < 1e-9, "Eq. (60) angle should be constant in free flight"
    # Same angle from the attitude: integrate the exact free-flight state directly.
    m = ExactModel(v)
    z0 = np.zeros(X.FREE_SIZE)
    z0[0] = z0[10] = 1.0
    z0[7:10] = [r.p1[free][0], r.q1[free][0], r.r1[free][0]]
    z0[17:20] = [r.p2[free][0], r.q2[free][0], r.r2[free][0]]
    sol = solve_ivp(m.free_rhs, (0, 0.3), z0, method="DOP853", rtol=1e-12, atol=1e-12,
                    t_eval=np.linspace(0, 0.3, 7))
    i1 = np.diag([v.upper.ixx, v.upper.iyy, v.upper.iyy])
    for z in sol.y.T:
        c1 = X.quat_to_matrix(z[0:4])
        h = c1 @ (i1 @ z[7:10])
        ang = np.arccos(c1[:, 0] @ h / np.linalg.norm(h))
        assert abs(ang - theta_eq60[0]) < 1e-9


def test_combined_body_closed_form_without_imbalance():
    """With I_xz = 0 and no sliding the combined vehicle is a symmetric top: the
    transverse rate keeps its magnitude and turns at λ = (1 − I_xx/I_yy) p."""
    P = K.params_from_vehicle(scanner(1))
    P[K.IXZ2] = 0.0
    p, q, r = 29.8, 0.03, 0.04
    pd, qd, rd, iyyt = K.combined_body_rates(p, q, r, 0.0, 0.0, P)
    lam = (1 - (P[K.IXX1] + P[K.IXX2]) / iyyt) * p
    assert pd == 0.0
    assert np.isclose(qd, lam * r) and np.isclose(rd, -lam * q)


def test_phase1_relative_acceleration_by_sympy():
    """The corrected Eqs. (15), (23): m12 × lateral acceleration of the upper c.g.
    relative to the lower one, d = (l1 + l3) x̂ in axes rotating at ω — derived here
    symbolically from the transport theorem, then compared numerically."""
    t = sp.symbols("t")
    p, q, r, L = (sp.Function(n)(t) for n in ("p", "q", "r", "L"))
    w = sp.Matrix([p, q, r])
    d = sp.Matrix([L, 0, 0])
    vel = d.diff(t) + w.cross(d)                  # inertial velocity in rotating axes
    acc = vel.diff(t) + w.cross(vel)              # inertial acceleration in rotating axes
    vals = {p: 29.8, q: 0.03, r: 0.07, L: 14.0}
    ders = {p.diff(t): 0.01, q.diff(t): -0.6, r.diff(t): 0.9, L.diff(t): 19.5, L.diff(t, 2): -0.2}
    a = [float(acc[i].subs(ders).subs(vals)) for i in range(3)]
    P = K.params_from_vehicle(scanner(1))
    m12 = P[K.M1] * P[K.M2] / (P[K.M1] + P[K.M2])
    s = 14.0 - P[K.L1] - P[K.L30]
    f1, f2, g1, g2 = K.corrected_phase1_forces(29.8, 0.03, 0.07, s, 19.5, 0.01, -0.6, 0.9, P)
    assert np.isclose(f1 + f2, m12 * a[2], rtol=1e-12)
    assert np.isclose(g1 + g2, m12 * a[1], rtol=1e-12)


def test_phase1_forces_match_exact_model():
    """Corrected phase-1 shoe forces equal the exact model's constraint forces."""
    v = scanner(1, mu=0.0)
    m = ExactModel(v)
    y = m.initial_state()
    y[X.S] = 1.3
    y[X.W2] = [29.8, 0.041, -0.033]
    out = m.outputs(y[:, None], 1)
    P = K.params_from_vehicle(v)
    p, q, r = y[X.W2]
    pd, qd, rd, _ = K.combined_body_rates(p, q, r, 1.3, y[X.DS], P)
    got = K.corrected_phase1_forces(p, q, r, 1.3, y[X.DS], pd, qd, rd, P)
    want = [out[k][0] for k in ("f1", "f2", "g1", "g2")]
    assert np.allclose(got, want, rtol=1e-9, atol=1e-8), (got, want)


@pytest.mark.parametrize("printed", [True, False])
def test_phase2_k_coefficients_solve_eqs_39_to_47(printed):
    """Eqs. (48)-(54) are the solution of the linear system (39)-(47): solve that
    system numerically (7 unknowns) and compare with the closed form."""
    P = K.params_from_vehicle(scanner(1))
    p, q1, r1, q2, r2, s, dx = 29.8, 0.11, -0.07, 0.02, 0.05, 5.6, 19.4
    m12 = P[K.M1] * P[K.M2] / (P[K.M1] + P[K.M2])
    l1, l3, u1 = P[K.L1], P[K.L30] + s, P[K.U1] if printed else 0.0
    i11, iy1, i12, iy2, ixz = P[K.IXX1], P[K.IYY1], P[K.IXX2], P[K.IYY2], P[K.IXZ2]
    ixxt = i11 + i12
    r2sq = 0.0 if printed else 1.0
    # unknowns x = [q̇1, q̇2, ṙ1, ṙ2, ṗ, f1, g1]
    A = np.zeros((7, 7))
    b = np.zeros(7)
    # (39): f1 = m12[u1(q2 − q1) + l1(p r1 − q̇1) + l3(p r2 − q̇2) − 2 q2 Δẋ]
    A[0] = [m12 * l1, m12 * l3, 0, 0, 0, 1, 0]
    b[0] = m12 * (u1 * (q2 - q1) + l1 * p * r1 + l3 * p * r2 - 2 * q2 * dx)
    # (40): g1 = m12[u1(r1 − r2) + l1(ṙ1 + p q1) + l3(ṙ2 + p q2) + 2 r2 Δẋ]
    A[1] = [0, 0, -m12 * l1, -m12 * l3, 0, 0, 1]
    b[1] = m12 * (u1 * (r1 - r2) + l1 * p * q1 + l3 * p * q2 + 2 * r2 * dx)
    A[2] = [iy1, 0, 0, 0, 0, -l1, 0]; b[2] = p * r1 * (iy1 - i11)                 # (41)
    A[3] = [0, iy2, 0, 0, 0, -l3, 0]; b[3] = p * r2 * (iy2 - i12) + ixz * (r2sq * r2 ** 2 - p * p)  # (42)
    A[4] = [0, 0, iy1, 0, 0, 0, l1]; b[4] = p * q1 * (i11 - iy1)                  # (43)
    A[5] = [0, 0, 0, iy2, -ixz, 0, l3]; b[5] = p * q2 * (i12 - iy2) - ixz * q2 * r2  # (44)
    A[6] = [0, 0, 0, -ixz / ixxt, 1, 0, 0]; b[6] = ixz / ixxt * p * q2            # (47)
    x = np.linalg.solve(A, b)
    pd, qd1, rd1, qd2, rd2, f1, g1 = K._hinge(p, q1, r1, q2, r2, s, dx, P,
                                             1.0 if printed else 0.0, r2sq)
    assert np.allclose([qd1, qd2, rd1, rd2, pd, f1, g1], x, rtol=1e-10, atol=1e-10)


# The reduced model holds p1 = p2; the exact Cardan joint gives ṗ1 − ṗ2 =
# −r2 β̇ + γ̇ β̇ (products of relative and lateral rates, second order), which
# moves the forces by ~1e-5 relative here.
@pytest.mark.parametrize("dbeta, dgamma, rtol", [(0.08, 0.0, 1e-4), (0.08, -0.05, 1e-4)])
def test_phase2_corrected_forces_match_exact_at_zero_tilt(dbeta, dgamma, rtol):
    """At the start of phase 2 (no tilt yet) the corrected rear-shoe forces
    equal the exact model's, whatever the rates."""
    v = scanner(2, mu=0.0)
    m = ExactModel(v)
    y = m.phase1_to_phase2(m.initial_state())
    y[X.S] = v.guide.phase1_travel
    y[X.W2] = [29.8, 0.05, 0.02]
    y[X.DBETA], y[X.DGAMMA] = dbeta, dgamma   # q1 − q2, r1 − r2 at zero tilt
    out = m.outputs(y[:, None], 2)
    P = K.params_from_vehicle(v)
    yk = (29.8, 0.05 + dbeta, 0.02 + dgamma, 0.05, 0.02, y[X.S], y[X.DS])
    f1, g1 = K.corrected_phase2_forces(yk, P)
    assert np.isclose(f1, out["f1"][0], rtol=rtol), (f1, out["f1"][0])
    assert np.isclose(g1, out["g1"][0], rtol=rtol), (g1, out["g1"][0])
    f1p, _ = K.longren_phase2_forces(yk, P)
    assert abs(f1p - f1) > 1000.0, "the printed u1 term should add thousands of lb here"


def test_combined_body_angular_momentum_magnitude_conserved():
    """Phase 1 of the reduced models: |I_T ω| is constant (Eq. 2, no moments)."""
    r = simulate(scanner(1, mu=0.0), model="corrected")
    v = r.vehicle
    ph = r.phase == 1
    m12 = v.reduced_mass
    iyyt = v.upper.iyy + v.lower.iyy + m12 * (v.guide.l1 + r.l3[ph]) ** 2
    ixxt = v.upper.ixx + v.lower.ixx
    ixz = v.lower.ixz
    p, q, rr = r.p1[ph], r.q1[ph], r.r1[ph]
    h = np.sqrt((ixxt * p - ixz * rr) ** 2 + (iyyt * q) ** 2 + (iyyt * rr - ixz * p) ** 2)
    assert np.ptp(h) / h[0] < 1e-9
