"""Exact invariants of the exact model (and where they apply, the corrected one)."""

import numpy as np
import pytest

from stagesep_core import HEADLINE_KEYS, scanner, simulate

TIGHT = dict(rtol=1e-12, atol=1e-12)


@pytest.fixture(scope="module")
def frictionless():
    return simulate(scanner(1, mu=0.0), model="exact", **TIGHT)


def test_energy_conserved_without_friction(frictionless):
    r = frictionless
    e = r.energy
    drift = np.abs(e - e[0]).max() / e[0]
    assert drift <= 1e-9, f"kinetic energy about the system c.g. drifts by {drift:.2e} (relative) with mu = 0"


def test_angular_momentum_conserved_without_friction(frictionless):
    h = frictionless.angular_momentum
    drift = np.linalg.norm(h - h[0], axis=1).max() / np.linalg.norm(h[0])
    assert drift <= 1e-9, f"angular momentum about the system c.g. drifts by {drift:.2e} (relative)"


@pytest.mark.parametrize("case, mu", [(1, 0.1), (3, 0.3)])
def test_energy_lost_equals_friction_work(case, mu):
    r = simulate(scanner(case, mu=mu), model="exact", **TIGHT)
    lost = r.energy[0] - r.energy
    work = r.friction_work
    assert work[-1] > 10.0, "friction should do work on the Scanner separation"
    err = np.abs(lost - work).max() / work[-1]
    assert err <= 1e-8, f"energy lost differs from friction work by {err:.2e} (relative)"


def test_angular_momentum_conserved_with_friction():
    # Friction is internal (equal and opposite at the same point): H is still conserved.
    h = simulate(scanner(2), model="exact", **TIGHT).angular_momentum
    assert np.linalg.norm(h - h[0], axis=1).max() / np.linalg.norm(h[0]) <= 1e-9


@pytest.mark.parametrize("u1", [0.0, 20000.0])
def test_no_dependence_on_forward_speed(u1):
    ref = simulate(scanner(1), model="exact", **TIGHT).summary()
    got = simulate(scanner(1, u1=u1), model="exact", **TIGHT).summary()
    for key in HEADLINE_KEYS:
        if np.isnan(ref[key]):                 # clearance: no geometry given
            assert np.isnan(got[key]), key
            continue
        rel = abs(got[key] - ref[key]) / max(abs(ref[key]), 1e-9)
        assert rel <= 1e-7, f"{key} changes by {rel:.1e} (relative) when u1 goes 7433 -> {u1:g} ft/s"


def test_corrected_has_no_forward_speed():
    ref = simulate(scanner(1), model="corrected").summary()
    got = simulate(scanner(1, u1=0.0), model="corrected").summary()
    np.testing.assert_array_equal([got[k] for k in HEADLINE_KEYS], [ref[k] for k in HEADLINE_KEYS])


def test_constraint_residuals_at_round_off(frictionless):
    r = frictionless
    in_contact = r.phase < 3
    # Lateral velocity of each shoe in contact relative to its rail point, ft/s,
    # against velocities of order p·l ~ 30·12 ft/s.
    assert r.constraint_residual[in_contact].max() <= 1e-11


def test_friction_is_the_only_axial_shoe_force():
    # Kane's ṡ equation and the Newton equation of the upper stage agree: the
    # axial force on it equals −μ Σ(|f| + |g|) (checked through Δẋ's slope).
    r = simulate(scanner(1), model="exact")
    ph = r.phase == 2
    m12 = r.vehicle.reduced_mass
    t, dx, fr = r.t[ph], r.dx[ph], r.friction[ph]
    slope = np.gradient(dx, t)
    # Centrifugal terms are small; friction dominates the deceleration.
    assert np.allclose(slope[5:-5], -fr[5:-5] / m12, atol=1.5)


def _phase1_energy(r):
    """½ ωᵀ I_T ω + ½ m12 Δẋ² of the combined vehicle (Eqs. 5, 7), ft lb."""
    v = r.vehicle
    ph = r.phase == 1
    m12 = v.reduced_mass
    iyyt = v.upper.iyy + v.lower.iyy + m12 * (v.guide.l1 + r.l3[ph]) ** 2
    ixxt = v.upper.ixx + v.lower.ixx
    p, q, rr = r.p1[ph], r.q1[ph], r.r1[ph]
    rot = 0.5 * (ixxt * p ** 2 - 2 * v.lower.ixz * p * rr + iyyt * (q ** 2 + rr ** 2))
    return rot + 0.5 * m12 * r.dx[ph] ** 2, r.friction_work[ph]


def test_corrected_phase1_conserves_energy_and_balances_friction():
    """Phase 1 of the corrected model is exact: energy conserved with μ = 0 and
    lost to friction work with μ > 0.  The printed Eq. (27) lacks the centrifugal
    term (l1 + l3)(q² + r²) and so does not conserve it."""
    e, _ = _phase1_energy(simulate(scanner(1, mu=0.0), model="corrected", **TIGHT))
    assert np.ptp(e) / e[0] < 1e-9
    e, w = _phase1_energy(simulate(scanner(1), model="corrected", **TIGHT))
    assert np.abs(e[0] - e - w).max() / w[-1] < 1e-8
    e, _ = _phase1_energy(simulate(scanner(1, mu=0.0), model="longren", **TIGHT))
    assert np.ptp(e) / e[0] > 1e-6
