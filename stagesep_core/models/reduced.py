"""Plain-number kernels of the reduced models (``longren`` and ``corrected``).

Every function here uses elementwise arithmetic only (``+ - * /``, ``np.abs``,
``np.sign``, ``np.sqrt``), so the same code runs on floats, on numpy arrays of
shape ``(n_cases,)`` (the batch engine) and inside ``numba.njit``.  States and
parameters are passed as sequences of such values; layouts are the ``*_STATES``
and :data:`PARAM_NAMES` tuples.  Units: slug, ft, s, lb, rad.

Equation numbers are Longren's.  OCR repairs and printed typos are named in a
one-line comment beside the equation; the physical corrections made by the
``corrected`` model are marked ``CORRECTED:`` and explained in docs/models.md.
"""

from __future__ import annotations

import numpy as np

# --- layouts ---------------------------------------------------------------
from .params import (  # noqa: E402,F401  (the one parameter layout)
    DX0, IXX1, IXX2, IXZ2, IYY1, IYY2, L1, L30, M1, M2, MU, P0, PARAM_NAMES, Q0, R0,
    SPACING, TRAVEL, U1, params_batch, params_from_vehicle,
)

#: Phase 1 (all shoes on): combined-body rates, sliding travel s and rate Δẋ,
#: roll ∫p dt, friction work ∫τ|Δẋ| dt.
PHASE1_STATES = ("p", "q", "r", "s", "dx", "roll", "work")
#: Phase 2 (rear shoes only): rates of both stages, s, Δẋ, roll; the relative
#: rotation (thy, thz) of the upper stage in lower-stage axes; the paper's
#: integrals ∫(q1 − q2) dt, ∫(r1 − r2) dt of Eqs. (55)-(58); friction work.
PHASE2_STATES = ("p", "q1", "r1", "q2", "r2", "s", "dx", "roll", "thy", "thz",
                 "int_dq", "int_dr", "work")
#: Free flight: each stage torque-free; relative rotation (thx, thy, thz).
FREE_STATES = ("p1", "q1", "r1", "p2", "q2", "r2", "s", "dx", "roll",
               "thx", "thy", "thz", "int_dq", "int_dr", "work")


def _reduced_mass(P):
    return P[M1] * P[M2] / (P[M1] + P[M2])  # m_{1,2}, Nomenclature


def phase1_initial(P):
    """State at t = 0 (layout :data:`PHASE1_STATES`)."""
    zero = P[P0] * 0.0
    return (P[P0] + zero, P[Q0] + zero, P[R0] + zero, zero, P[DX0] + zero, zero, zero)


def combined_body_rates(p, q, r, s, dx, P):
    """Eqs. (1)-(8): rate derivatives of the combined vehicle, all shoes on.

    The stages move as one body whose pitch/yaw inertia grows as they slide
    apart; I ω̇ = −İ ω − ω × (I ω) with no external moment (Eq. 2).

    Returns (ṗ, q̇, ṙ, I_yyT).
    """
    m12 = _reduced_mass(P)
    lever = P[L1] + P[L30] + s                       # l1 + l3, Eq. (8)
    iyyt = P[IYY1] + P[IYY2] + m12 * lever * lever   # Eq. (5)
    diyyt = 2.0 * m12 * lever * dx                   # Eq. (6)
    ixxt = P[IXX1] + P[IXX2]                         # Eq. (7): OCR "I_xxT +" read as "="
    ixz = P[IXZ2]                                    # Eq. (7): I_xzT = I_xz2
    # Eq. (2) with I = [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Iyy]] (matrix layout scrambled in the OCR).
    rx = ixz * p * q
    ry = -diyyt * q - (ixxt - iyyt) * p * r - ixz * (p * p - r * r)
    rz = -diyyt * r - (iyyt - ixxt) * p * q - ixz * q * r
    det = ixxt * iyyt - ixz * ixz
    pdot = (iyyt * rx + ixz * rz) / det
    rdot = (ixz * rx + ixxt * rz) / det
    qdot = ry / iyyt
    return pdot, qdot, rdot, iyyt


def _solve_shoe_pair(total, moment, l1, l2):
    """Split a lateral force ``total`` with moment ``moment = l1 F1 + l2 F2``."""
    f1 = (moment - l2 * total) / (l1 - l2)
    return f1, total - f1


# --- longren: phase 1 as printed ------------------------------------------
def longren_phase1_forces(p, q, r, s, dx, P):
    """Eqs. (15), (16), (23), (24) as printed: shoe forces f1, f2, g1, g2 (lb)."""
    m12 = _reduced_mass(P)
    l1 = P[L1]
    l2 = l1 - P[SPACING]
    l3 = P[L30] + s                      # Eq. (8)
    l4 = l3 + P[SPACING]                 # Eq. (25)
    ixx1, iyy1, ixx2, iyy2, ixz2 = P[IXX1], P[IYY1], P[IXX2], P[IYY2], P[IXZ2]
    # Pitch plane.
    fsum = -m12 * q * dx                 # Eq. (15): dot lost in the OCR ("q Δx"), read as q Δẋ
    a1 = l1 - iyy1 * l3 / iyy2           # Eq. (16), left side
    a2 = l2 - iyy1 * l4 / iyy2
    # Eq. (16) right side: garbled fraction read as pr (Ixx1 − Iyy1 Ixx2 / Iyy2);
    # "I_yy1 I_xx2 p²/I_yy2" read as I_yy1 I_xz2 p²/I_yy2 (the p² term is Eq. 12's I_xz(r² − p²)).
    rhs_f = p * r * (ixx1 - iyy1 * ixx2 / iyy2) - iyy1 * ixz2 * p * p / iyy2
    f1 = (rhs_f - a2 * fsum) / (a1 - a2)
    f2 = fsum - f1
    # Yaw plane.
    gsum = m12 * r * dx                  # Eq. (23): OCR "m_1 x Δẋ" read as m12 r Δẋ, mirror of (15)
    den = ixx2 * iyy2 - ixz2 * ixz2
    b1 = l1 - l3 * iyy1 * ixx2 / den     # Eq. (24), left side
    b2 = l2 - l4 * iyy1 * ixx2 / den
    # Eq. (24) right side: stray "I_xy2" dropped from the qr term (I_xy2 = 0 would
    # erase a term the derivation keeps); "I_xx2 I_yy2/I_yy2" read as I_xx2/I_yy2 and
    # "I_xz2 I_yy2/(I_xx2 I_yy2)" as I_xz2²/(I_xx2 I_yy2).
    rhs_g = (iyy1 * ixx2 * ixz2 * q * r / den
             + p * q * (ixx1 - iyy1 - iyy1 * ixx2 * iyy2 / den
                        * (ixx2 / iyy2 + ixz2 * ixz2 / (ixx2 * iyy2) - 1.0)))
    g1 = (rhs_g - b2 * gsum) / (b1 - b2)
    g2 = gsum - g1
    return f1, f2, g1, g2


# --- headline formulas: stagesep_core.models.headline (shared by summary() and the batch engine)
from .headline import (  # noqa: E402,F401
    coning_angle, friction_force, lateral_rate, printed_relative_angle, relative_angle,
    tipoff_moment,
)


def longren_phase1_rhs(t, y, P):
    """Phase-1 derivatives of the printed model (layout :data:`PHASE1_STATES`)."""
    p, q, r, s, dx = y[0], y[1], y[2], y[3], y[4]
    pdot, qdot, rdot, _ = combined_body_rates(p, q, r, s, dx, P)
    f1, f2, g1, g2 = longren_phase1_forces(p, q, r, s, dx, P)
    tau = friction_force(P[MU], f1, f2, g1, g2)
    # Eq. (27) printed Δẋ = Δẋ0 − ∫τ dt / m12 with τ < 0 (Eq. 26) would speed the
    # separation up; sign repaired so that friction slows it.
    dxdot = -np.sign(dx) * tau / _reduced_mass(P)
    return (pdot, qdot, rdot, dx, dxdot, p, tau * np.abs(dx))


# --- corrected: phase 1 ----------------------------------------------------
def corrected_phase1_forces(p, q, r, s, dx, pdot, qdot, rdot, P):
    """Shoe forces from the Newton-Euler equations of the upper stage.

    CORRECTED: Eqs. (15) and (23) equate the body-axis lateral velocities of
    the two c.g.s (Eq. 13), which differ by ω × (l1 + l3) x̂; the upper stage's
    c.g. accelerates relative to the lower one's by α × d + ω × (ω × d) + 2 ω × ḋ.
    The moments come from the upper stage's Euler equation (Eq. 12 with I_xz1 = 0)
    and the shoe lever arms of Eq. (9); Eqs. (16), (24) follow from it when the
    common rates obey Eq. (2).
    """
    m12 = _reduced_mass(P)
    l1 = P[L1]
    l2 = l1 - P[SPACING]
    lever = l1 + P[L30] + s
    fsum = m12 * (lever * (p * r - qdot) - 2.0 * q * dx)     # replaces Eq. (15)
    gsum = m12 * (lever * (rdot + p * q) + 2.0 * r * dx)     # replaces Eq. (23)
    iyy1, ixx1 = P[IYY1], P[IXX1]
    my = iyy1 * qdot - (iyy1 - ixx1) * p * r                 # Eq. (12), body 1, M = f1 l1 + f2 l2 (Eq. 9)
    mz = iyy1 * rdot - (ixx1 - iyy1) * p * q                 # Eq. (20), body 1, N = −g1 l1 − g2 l2 (Eq. 17)
    f1, f2 = _solve_shoe_pair(fsum, my, l1, l2)
    g1, g2 = _solve_shoe_pair(gsum, -mz, l1, l2)
    return f1, f2, g1, g2


def corrected_phase1_rhs(t, y, P):
    """Phase-1 derivatives of the corrected model (layout :data:`PHASE1_STATES`)."""
    p, q, r, s, dx = y[0], y[1], y[2], y[3], y[4]
    pdot, qdot, rdot, _ = combined_body_rates(p, q, r, s, dx, P)
    f1, f2, g1, g2 = corrected_phase1_forces(p, q, r, s, dx, pdot, qdot, rdot, P)
    tau = friction_force(P[MU], f1, f2, g1, g2)
    lever = P[L1] + P[L30] + s
    # Eq. (27) with the sign repaired; CORRECTED: plus the centrifugal
    # acceleration (q² + r²)(l1 + l3) of the upper c.g. along the rails.
    dxdot = -np.sign(dx) * tau / _reduced_mass(P) + lever * (q * q + r * r)
    return (pdot, qdot, rdot, dx, dxdot, p, tau * np.abs(dx))


def phase1_to_phase2(y):
    """Hand-off at front-shoe release: rates are continuous (text after Eq. 54)."""
    p, q, r, s, dx, roll, work = y
    zero = 0.0 * p
    return (p, q, r, q, r, s, dx, roll, zero, zero, zero, zero, work)


# --- phase 2: hinging about the rear shoes --------------------------------
def _hinge(p, q1, r1, q2, r2, s, dx, P, u1_terms, r2sq):
    """Eqs. (39)-(54): rates, rear-shoe forces.  ``u1_terms`` is 1 for the
    printed equations and 0 for the corrected ones; ``r2sq`` likewise keeps
    the I_xz2 r2² term the paper drops (p² ≫ r²)."""
    m12 = _reduced_mass(P)
    l1, l3 = P[L1], P[L30] + s                      # Eq. (8)
    ixx1, iyy1, ixx2, iyy2, ixz = P[IXX1], P[IYY1], P[IXX2], P[IYY2], P[IXZ2]
    ixxt = ixx1 + ixx2
    u1 = P[U1] * u1_terms
    big_u = u1 * (q2 - q1)                           # printed u1 terms of Eqs. (39), (48), (49)
    big_v = u1 * (r1 - r2)                           # printed u1 terms of Eqs. (40), (50), (51)
    k = l1 * l1 * m12 / iyy1
    k1 = p * ((1.0 - ixx1 / iyy1) + k) / (1.0 + k)   # Eq. (52)
    k2 = (l1 * m12 / iyy1) / (1.0 + k)               # Eq. (53)
    k3 = m12 / iyy2                                  # Eq. (54)
    k4 = 1.0 - ixx2 / iyy2                           # Eq. (54)
    a = 1.0 - k2 * l1
    # Eq. (49); printed "I_xz p²/I_yy" is I_xz2 (Eq. 42's "−I_xx2 p²" read as −I_xz2 p²).
    qdot2 = (p * r2 * (k4 + k3 * l3 * l3)
             + k3 * l3 * (big_u * a + l1 * r1 * (p - k1) - k2 * l1 * l3 * p * r2
                          + 2.0 * q2 * dx * (k2 * l1 - 1.0))
             + ixz * (r2sq * r2 * r2 - p * p) / iyy2) / (1.0 + k3 * l3 * l3 * a)
    # Eq. (51): I_xz and I_yy are stage 2's (subscripts dropped in the OCR).
    rdot2 = -(p * q2 * (k4 + k3 * l3 * l3)
              + k3 * l3 * (big_v * a + l1 * q1 * (p - k1) - k2 * l3 * l1 * p * q2
                           + 2.0 * r2 * dx * a)
              - ixz / iyy2 * q2 * (ixz / ixxt * p - r2)) / (
        1.0 + k3 * l3 * l3 * a - ixz * ixz / (iyy2 * ixxt))
    qdot1 = k1 * r1 + k2 * (big_u + l3 * (p * r2 - qdot2) - 2.0 * q2 * dx)   # Eq. (48)
    rdot1 = -k1 * q1 - k2 * (big_v + l3 * (p * q2 + rdot2) + 2.0 * r2 * dx)  # Eq. (50)
    pdot = ixz / ixxt * (p * q2 + rdot2)   # Eq. (47): printed [I_xx2/I_xxT] read as I_xz2/I_xxT (from Eqs. 45-46)
    # Eq. (39): "l1(pr_1 − q_1)" is l1(p r1 − q̇1), dots lost; "2 q2 Δx" is 2 q2 Δẋ.
    f1 = m12 * (big_u + l1 * (p * r1 - qdot1) + l3 * (p * r2 - qdot2) - 2.0 * q2 * dx)
    g1 = m12 * (big_v + l1 * (rdot1 + p * q1) + l3 * (rdot2 + p * q2) + 2.0 * r2 * dx)  # Eq. (40)
    return pdot, qdot1, rdot1, qdot2, rdot2, f1, g1


def longren_phase2_forces(y, P):
    """Rear-shoe forces f1, g1 (lb) of the printed phase-2 model, Eqs. (39), (40)."""
    out = _hinge(y[0], y[1], y[2], y[3], y[4], y[5], y[6], P, 1.0, 0.0)
    return out[5], out[6]


def corrected_phase2_forces(y, P):
    """Rear-shoe forces f1, g1 (lb) of the corrected phase-2 model."""
    out = _hinge(y[0], y[1], y[2], y[3], y[4], y[5], y[6], P, 0.0, 1.0)
    return out[5], out[6]


def longren_phase2_rhs(t, y, P):
    """Phase-2 derivatives of the printed model (layout :data:`PHASE2_STATES`)."""
    p, q1, r1, q2, r2, s, dx = y[0], y[1], y[2], y[3], y[4], y[5], y[6]
    thy, thz = y[8], y[9]
    pdot, qd1, rd1, qd2, rd2, f1, g1 = _hinge(p, q1, r1, q2, r2, s, dx, P, 1.0, 0.0)
    tau = P[MU] * (np.abs(f1) + np.abs(g1))          # Eq. (26) with f2 = g2 = 0
    dxdot = -np.sign(dx) * tau / _reduced_mass(P)    # Eq. (27), sign repaired as in phase 1
    # The true relative rotation is carried too (same as corrected) for reference.
    return (pdot, qd1, rd1, qd2, rd2, dx, dxdot, p,
            (q1 - q2) + p * thz, (r1 - r2) - p * thy,
            q1 - q2, r1 - r2,                        # Eqs. (56)-(57): W/l6, −V/l6
            tau * np.abs(dx))


def corrected_phase2_rhs(t, y, P):
    """Phase-2 derivatives of the corrected model (layout :data:`PHASE2_STATES`).

    CORRECTED: (i) no u1 terms: Eqs. (30)-(31) add body-axis lateral
    velocities of stages whose axes differ by the relative angle θ, so the
    forward speed u1 θ ≈ 7433 θ ft/s leaks into them; differentiated, it gives
    the spurious u1(q2 − q1), u1(r1 − r2) of Eqs. (39)-(40);
    (ii) the relative rotation θ obeys θ̇ = (ω1 − ω2) + θ × ω (body rates are
    in different axes), not θ̇ = ω1 − ω2 as Eqs. (55)-(58) integrate;
    (iii) Δẋ gains the centrifugal terms and the tilt projection of the
    upper stage's lateral acceleration; (iv) I_xz2 r2² is kept.
    """
    p, q1, r1, q2, r2, s, dx = y[0], y[1], y[2], y[3], y[4], y[5], y[6]
    thy, thz = y[8], y[9]
    pdot, qd1, rd1, qd2, rd2, f1, g1 = _hinge(p, q1, r1, q2, r2, s, dx, P, 0.0, 1.0)
    m12 = _reduced_mass(P)
    tau = P[MU] * (np.abs(f1) + np.abs(g1))          # Eq. (26) with f2 = g2 = 0
    l1, l3 = P[L1], P[L30] + s
    # Upper-stage rear-shoe acceleration terms l1[α1 × x1 + ω1 × (ω1 × x1)] (upper axes).
    bx = -l1 * (q1 * q1 + r1 * r1)
    by = l1 * (rd1 + p * q1)
    bz = l1 * (p * r1 - qd1)
    dxdot = (-np.sign(dx) * tau / m12 + l3 * (q2 * q2 + r2 * r2)
             - (bx + thy * bz - thz * by))
    return (pdot, qd1, rd1, qd2, rd2, dx, dxdot, p,
            (q1 - q2) + p * thz, (r1 - r2) - p * thy,
            q1 - q2, r1 - r2,
            tau * np.abs(dx))


def phase2_to_free(y):
    """Hand-off at rear-shoe release: each stage keeps its rates."""
    p, q1, r1, q2, r2, s, dx, roll, thy, thz, idq, idr, work = y
    return (p, q1, r1, p, q2, r2, s, dx, roll, 0.0 * p, thy, thz, idq, idr, work)


def free_flight_rhs(t, y, P):
    """Torque-free Euler equations of each stage (Eqs. 1-2 applied to each body).

    Relative rotation θ (lower-stage axes, small angle): θ̇ = ω1 − ω2 + θ × ω2.
    """
    p1, q1, r1, p2, q2, r2 = y[0], y[1], y[2], y[3], y[4], y[5]
    dx = y[7]
    thx, thy, thz = y[9], y[10], y[11]
    ixx1, iyy1, ixx2, iyy2, ixz = P[IXX1], P[IYY1], P[IXX2], P[IYY2], P[IXZ2]
    # Upper stage, symmetric, I_xz1 = 0 (Eqs. 12, 20, 21 with no moments).
    pd1 = 0.0 * p1
    qd1 = (iyy1 - ixx1) / iyy1 * p1 * r1
    rd1 = (ixx1 - iyy1) / iyy1 * p1 * q1
    # Lower stage with I_xz2: Eq. (2) with no moments.
    rx = ixz * p2 * q2
    ry = -(ixx2 - iyy2) * p2 * r2 - ixz * (p2 * p2 - r2 * r2)
    rz = -(iyy2 - ixx2) * p2 * q2 - ixz * q2 * r2
    det = ixx2 * iyy2 - ixz * ixz
    pd2 = (iyy2 * rx + ixz * rz) / det
    rd2 = (ixz * rx + ixx2 * rz) / det
    qd2 = ry / iyy2
    zero = 0.0 * p1
    return (pd1, qd1, rd1, pd2, qd2, rd2, dx, zero, p1,
            (p1 - p2) + thy * r2 - thz * q2,
            (q1 - q2) + thz * p2 - thx * r2,
            (r1 - r2) + thx * q2 - thy * p2,
            q1 - q2, r1 - r2, zero)


def front_release(t, y, P):
    """Phase-1 event: front shoes pass the rail end, s − phase1_travel (rising)."""
    return y[3] - P[TRAVEL]


def rear_release(t, y, P):
    """Phase-2 event: rear shoes pass the rail end, s − (phase1_travel + spacing) (rising)."""
    return y[5] - (P[TRAVEL] + P[SPACING])
