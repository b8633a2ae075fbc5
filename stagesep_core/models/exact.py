"""The ``exact`` model: two rigid bodies, Newton-Euler, constraints exact.

Derived from first principles, not from Longren's reduced equations:

* both stages are rigid bodies with full 3-D attitude (quaternion of the lower
  stage; the upper stage's attitude follows from the joint coordinates);
* the lower stage's c.g. velocity ``v2`` is carried in its own body axes, so the
  forward speed u1 really enters the arithmetic (Eq. 1's ω × v terms) and its
  cancellation is a computed result, not an assumption;
* the rails are enforced in minimal coordinates, so the constraints hold to
  round-off: phase 1 (all shoes on) leaves one relative freedom, the sliding
  travel ``s``; phase 2 (rear shoes only) adds a Cardan (universal) joint at
  the rear shoe, ``C_rel = R_y(β) R_z(γ)``, which lets the stages pitch and yaw
  relative to each other and locks their relative roll, as the rails do;
* equations of motion by Kane's method: Σ_i J_iᵀ (m_i a_i) + J_ωiᵀ (I_i α_i +
  ω_i × I_i ω_i) = Q with generalized speeds u = [v2, ω2, ṡ, β̇, γ̇];
* Coulomb friction μ(|f| + |g|) per shoe in contact (Eq. 26) acts along the rail,
  opposite to the sliding; its only generalized force is in the ṡ equation.
  The shoe forces depend on the accelerations and the accelerations on the
  friction: the resulting piecewise-linear scalar equation is solved exactly;
* free flight: each stage torque-free;
* general mass properties: each stage's c.g. may sit off its geometric axis
  (the shoes and rails are on the axes) and each stage has a full inertia tensor
  (Eq. 2 convention, −products off the diagonal); the upper stage's tensor is
  rotated into the lower-stage axes, C I1 Cᵀ.

Units slug, ft, s, lb, rad.  Axes: x forward, y, z right-handed body axes.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit

from .params import (  # the one parameter layout
    AFT_END, AFT_RADIUS, DX0, EY1, EY2, EZ1, EZ2, IXX1, IXX2, IXY1, IXY2, IXZ1,
    IXZ2, IYY1, IYY2, IYZ1, IYZ2, IZZ1, IZZ2, L1, L30, M1, M2, MU, N_SPRINGS, P0, Q0, R0,
    SEP_ON, SPACING, TRAVEL, U1,
)
from .separation_forces import rail_forces, spring_extension, springs_work
# free flight and geometry: split into .exact_free, one name space here
from .exact_free import (  # noqa: F401 (re-exported)
    FREE_SIZE, aft_end_exit, aft_end_free, circle_max_distance, forces_end, free_axial_speed,
    free_deriv, free_forces, free_rhs, initial_momentum, spring_work_free, watch_end,
    watch_outcome,
)
from .exact_free import cross3 as _cross3, rotate as _rotate, rotate_t as _rotate_t  # noqa: F401
from .exact_free import torque_free_rates as _torque_free_rates  # noqa: F401

# State layouts (indices).
Q2, V2, W2 = slice(0, 4), slice(4, 7), slice(7, 10)
S, DS = 10, 11
PHASE1_SIZE = 14          # q2(4), v2(3), ω2(3), s, ṡ, roll, work
BETA, GAMMA, DBETA, DGAMMA = 12, 13, 14, 15
PHASE2_SIZE = 18          # q2(4), v2(3), ω2(3), s, ṡ, β, γ, β̇, γ̇, roll, work
ROLL1, WORK1 = 12, 13
ROLL2, WORK2 = 16, 17




@njit
def quat_to_matrix(q):
    """Body-to-inertial rotation matrix of the quaternion ``[w, x, y, z]``."""
    nrm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / nrm, q[1] / nrm, q[2] / nrm, q[3] / nrm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])






# Scratch layout of :func:`kane` (one float array of :data:`KANE_WORK` slots).
W_UDOT = 0        # u̇ = [v̇2, ω̇2, s̈, β̈, γ̈] (9)
W_SHOE = 9        # shoe forces f1, f2, g1, g2 (4), lb
W_TAU = 13        # friction magnitude, Eq. (26), lb
W_C = 14          # C_rel row-major (9): upper-stage axes to lower-stage axes
W_RHO = 23        # ρ, lower c.g. to upper c.g. (3), lower axes
W_V1 = 26         # v1 (3), lower axes
W_W1 = 29         # ω1 (3), lower axes
W_I1 = 32         # I1 in lower axes, row-major (9)
_W_JV = 41        # reduced partial velocities of the upper c.g., 3 × 6 (column-major)
_W_JW = 59        # reduced partial angular velocities of the upper stage, 3 × 6
_W_M = 77         # reduced mass matrix, 6 × 6
_W_R = 113        # right-hand sides, 6 × 2 (forces; unit friction)
_W_G1 = 125       # I1 b_α1 + ω1 × I1 ω1 (3)
_W_BA = 128       # b_a1 (3)
W_SEP = 131       # separation forces (issue 16): rail_forces' output (15 + 8 springs)
KANE_WORK = 154




@njit
def _i1_times(wk, x, y, z):
    """I1 (lower axes, from the scratch) times (x, y, z)."""
    i = W_I1
    return (wk[i] * x + wk[i + 1] * y + wk[i + 2] * z,
            wk[i + 3] * x + wk[i + 4] * y + wk[i + 5] * z,
            wk[i + 6] * x + wk[i + 7] * y + wk[i + 8] * z)


@njit
def _cholesky_solve(wk, n):
    """Solve the n × n SPD system in wk[_W_M] for both columns of wk[_W_R], in place."""
    a, r = _W_M, _W_R
    for j in range(n):                       # A = L Lᵀ, L in the lower triangle
        d = wk[a + 6 * j + j]
        for k in range(j):
            d -= wk[a + 6 * j + k] * wk[a + 6 * j + k]
        d = math.sqrt(d)
        wk[a + 6 * j + j] = d
        for i in range(j + 1, n):
            v = wk[a + 6 * i + j]
            for k in range(j):
                v -= wk[a + 6 * i + k] * wk[a + 6 * j + k]
            wk[a + 6 * i + j] = v / d
    for c in range(2):
        o = r + 6 * c
        for i in range(n):                   # L z = b
            v = wk[o + i]
            for k in range(i):
                v -= wk[a + 6 * i + k] * wk[o + k]
            wk[o + i] = v / wk[a + 6 * i + i]
        for i in range(n - 1, -1, -1):       # Lᵀ x = z
            v = wk[o + i]
            for k in range(i + 1, n):
                v -= wk[a + 6 * k + i] * wk[o + k]
            wk[o + i] = v / wk[a + 6 * i + i]


@njit
def _upper_inertia(wk, P):
    """I1 in lower-stage axes, C I1 Cᵀ (C = C_rel from the scratch), into wk[W_I1].

    With x1, y1, z1 the columns of C (the upper stage's axes): C I1 Cᵀ = I_yy1 1
    + (I_xx1 − I_yy1) x1 x1ᵀ + (I_zz1 − I_yy1) z1 z1ᵀ − I_xy1 (x1 y1ᵀ + y1 x1ᵀ)
    − I_xz1 (x1 z1ᵀ + z1 x1ᵀ) − I_yz1 (y1 z1ᵀ + z1 y1ᵀ) (Eq. 2 convention); the
    axisymmetric terms come first, so that an axisymmetric stage without products
    gives the same bits as the axisymmetric formula.
    """
    c = W_C
    dxx, dzz = P[IXX1] - P[IYY1], P[IZZ1] - P[IYY1]
    ixy, ixz, iyz = P[IXY1], P[IXZ1], P[IYZ1]
    general = dzz != 0.0 or ixy != 0.0 or ixz != 0.0 or iyz != 0.0
    for i in range(3):
        xi, yi, zi = wk[c + 3 * i], wk[c + 3 * i + 1], wk[c + 3 * i + 2]
        for j in range(i, 3):
            xj, yj, zj = wk[c + 3 * j], wk[c + 3 * j + 1], wk[c + 3 * j + 2]
            v = dxx * xi * xj + (P[IYY1] if i == j else 0.0)
            if general:           # (skipped for the axisymmetric stage: speed only)
                v = v + dzz * zi * zj - ixy * (xi * yj + yi * xj) - ixz * (xi * zj + zi * xj) \
                    - iyz * (yi * zj + zi * yj)
            wk[W_I1 + 3 * i + j] = v
            wk[W_I1 + 3 * j + i] = v


@njit
def _friction(s0, sq, mu, ds):
    """Friction's generalized force Q_s = −μ sgn(ṡ) Σ|N_k| (Eq. 26) with the shoe forces
    N_k = s0_k + Q_s sq_k linear in it: fixed point (contraction μ Σ|sq| ≪ 1), then the
    exact solution for the sign pattern it lands on."""
    q_s = 0.0
    if mu > 0.0:
        sigma = 1.0 if ds >= 0.0 else -1.0
        for _ in range(3):
            acc = 0.0
            for k in range(4):
                acc += abs(s0[k] + q_s * sq[k])
            q_s = -mu * sigma * acc
        num, den = 0.0, 0.0
        for k in range(4):
            sgn = np.sign(s0[k] + q_s * sq[k])
            num += sgn * s0[k]
            den += sgn * sq[k]
        q_s = -mu * sigma * num / (1.0 + mu * sigma * den)
    return q_s


@njit
def _jacobians(wk, rx, ry, rz, hx, hy, hz, nx, nz):
    """Reduced partial velocities: columns ω2 (e_k × ρ), ṡ (x̂), β̇ (ŷ × h), γ̇ (n × h);
    partial angular velocities: ω2 (e_k), β̇ (ŷ), γ̇ (n)."""
    jv, jw = _W_JV, _W_JW
    for k in range(36):
        wk[jv + k] = 0.0
    wk[jv + 1], wk[jv + 2] = -rz, ry
    wk[jv + 3], wk[jv + 5] = rz, -rx
    wk[jv + 6], wk[jv + 7] = -ry, rx
    wk[jv + 9] = 1.0
    cbh = _cross3(0.0, 1.0, 0.0, hx, hy, hz)
    cnh = _cross3(nx, 0.0, nz, hx, hy, hz)
    wk[jv + 12], wk[jv + 13], wk[jv + 14] = cbh[0], cbh[1], cbh[2]
    wk[jv + 15], wk[jv + 16], wk[jv + 17] = cnh[0], cnh[1], cnh[2]
    wk[jw + 0], wk[jw + 4], wk[jw + 8] = 1.0, 1.0, 1.0
    wk[jw + 13] = 1.0
    wk[jw + 15], wk[jw + 17] = nx, nz


@njit
def _mass_matrix(wk, nr, m12, dbx, dby, dbz, g1x, g1y, g1z, g2, P):
    """Reduced mass matrix and right-hand sides (forces; unit friction) into the scratch.

    (m12 J_vᵀ J_v + J_ωᵀ I1 J_ω + I2) and −m12 J_vᵀ (b_a1 − b_a2) − J_ωᵀ G1 − G2, with
    the full lower-stage tensor I2 (Eq. 2 convention) in the ω2 block.
    """
    jv, jw = _W_JV, _W_JW
    for a in range(nr):
        oa = 3 * a
        ia = _i1_times(wk, wk[jw + oa], wk[jw + oa + 1], wk[jw + oa + 2])
        for b in range(a, nr):
            ob = 3 * b
            mab = (m12 * (wk[jv + oa] * wk[jv + ob] + wk[jv + oa + 1] * wk[jv + ob + 1]
                          + wk[jv + oa + 2] * wk[jv + ob + 2])
                   + ia[0] * wk[jw + ob] + ia[1] * wk[jw + ob + 1] + ia[2] * wk[jw + ob + 2])
            wk[_W_M + 6 * a + b] = mab
            wk[_W_M + 6 * b + a] = mab
        wk[_W_R + a] = -(m12 * (wk[jv + oa] * dbx + wk[jv + oa + 1] * dby + wk[jv + oa + 2] * dbz)
                         + wk[jw + oa] * g1x + wk[jw + oa + 1] * g1y + wk[jw + oa + 2] * g1z)
        wk[_W_R + 6 + a] = 1.0 if a == 3 else 0.0
    wk[_W_M + 0] += P[IXX2]
    wk[_W_M + 7] += P[IYY2]
    wk[_W_M + 14] += P[IZZ2]
    wk[_W_M + 1] -= P[IXY2]
    wk[_W_M + 6] -= P[IXY2]
    wk[_W_M + 2] -= P[IXZ2]
    wk[_W_M + 12] -= P[IXZ2]
    wk[_W_M + 8] -= P[IYZ2]
    wk[_W_M + 13] -= P[IYZ2]
    wk[_W_R + 0] -= g2[0]
    wk[_W_R + 1] -= g2[1]
    wk[_W_R + 2] -= g2[2]


@njit
def _shoe_forces(phase, fy0, fz0, fyq, fzq, my0, mz0, myq, mzq, P):
    """Rail-normal shoe forces (f1, f2, g1, g2) = s0 + Q_s sq from the upper stage's wrench.

    Phase 2: the rear shoe takes the whole lateral force.  Phase 1: split by the
    moments about the upper c.g. of forces at the shoes r_k = −l_k x̂ − e1 (e1 the
    c.g. offset, C_rel = 1): M_y = l1 f1 + l2 f2 − e_z1 Q_s, M_z = −l1 g1 − l2 g2 + e_y1 Q_s
    (Eqs. 9, 17, plus the friction force's moment about an offset c.g.).
    """
    if phase == 2:
        return (fz0, 0.0, fy0, 0.0), (fzq, 0.0, fyq, 0.0)
    l1, l2 = P[L1], P[L1] - P[SPACING]
    f10 = (my0 - l2 * fz0) / (l1 - l2)
    g10 = (-mz0 - l2 * fy0) / (l1 - l2)
    f1q = (myq - l2 * fzq + P[EZ1]) / (l1 - l2)
    g1q = (-mzq - l2 * fyq + P[EY1]) / (l1 - l2)
    return (f10, fz0 - f10, g10, fy0 - g10), (f1q, fzq - f1q, g1q, fyq - g1q)


@njit
def _relative_accelerations(wk, nr):
    """J_v ṙ, J_v w, J_ω ṙ, J_ω w (w: ṙ per unit Q_s) from the solved scratch: the upper
    c.g.'s and the upper stage's accelerations relative to the lower stage, 12 scalars."""
    jv, jw = _W_JV, _W_JW
    jr0, jr1, jr2, jq0, jq1, jq2 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    al0, al1, al2, aq0, aq1, aq2 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for a in range(nr):
        oa = 3 * a
        u0, uq = wk[_W_R + a], wk[_W_R + 6 + a]
        jr0 += wk[jv + oa] * u0
        jr1 += wk[jv + oa + 1] * u0
        jr2 += wk[jv + oa + 2] * u0
        jq0 += wk[jv + oa] * uq
        jq1 += wk[jv + oa + 1] * uq
        jq2 += wk[jv + oa + 2] * uq
        al0 += wk[jw + oa] * u0
        al1 += wk[jw + oa + 1] * u0
        al2 += wk[jw + oa + 2] * u0
        aq0 += wk[jw + oa] * uq
        aq1 += wk[jw + oa + 1] * uq
        aq2 += wk[jw + oa + 2] * uq
    return jr0, jr1, jr2, jq0, jq1, jq2, al0, al1, al2, aq0, aq1, aq2


@njit
def _applied(t, wk, nr, rx, ry, rz, hx, hy, hz, nx, nz, s, m1, mt, P):
    """Separation forces (issue 16) of :func:`kane` (:func:`.separation_forces.rail_forces`):
    their generalized forces join the right-hand sides in the scratch, their resultant moves
    the system c.g., and the shoes carry m1 a1 less what is applied to the upper stage.
    Returns −F_tot/m_t (3: subtracted, so that 0 leaves a −0.0 alone) and the force and
    moment applied to the upper stage (fy, fz, my, mz).  On the batch engine a spring's
    force follows the side of its end of stroke the step started on (engine.jumps)."""
    if P[SEP_ON] == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    rail_forces(t, wk, W_C, rx, ry, rz, hx, hy, hz, nx, nz, s, m1, mt, P, wk[W_SEP:])
    for a in range(nr):
        wk[_W_R + a] += wk[W_SEP + 3 + a]
    return (-(wk[W_SEP] / mt), -(wk[W_SEP + 1] / mt), -(wk[W_SEP + 2] / mt),
            wk[W_SEP + 10], wk[W_SEP + 11], wk[W_SEP + 13], wk[W_SEP + 14])


@njit
def kane(y, phase, P, wk, t=0.0):
    """Kane's equations at state ``y``; fills the scratch ``wk`` (layout ``W_*``).

    Σ_i J_viᵀ m_i a_i + J_ωiᵀ (I_i α_i + ω_i × I_i ω_i) = Q, generalized speeds
    u = [v2, ω2, ṡ, β̇, γ̇].  No external force acts, so the v2 rows are solved
    first (momentum); what is left is the reduced-mass system in the relative
    speeds r = [ω2, ṡ, β̇, γ̇]:  (m12 J_vᵀ J_v + J_ωᵀ I1 J_ω + I2) ṙ =
    −m12 J_vᵀ (b_a1 − b_a2) − J_ωᵀ G1 − G2 + Q, m12 = m1 m2 / (m1 + m2).
    Friction: Q_s = −μ sgn(ṡ) Σ(|f| + |g|) (Eq. 26), with the shoe forces
    linear in Q_s; the scalar equation is solved exactly for its sign pattern.
    Upper c.g. from the lower one: ρ = (l30 + s) x̂ − e2 + C_rel (l1 x̂ + e1), the
    shoes on the geometric axes, e1, e2 the c.g. offsets (0, e_y, e_z) in each stage's axes.
    """
    m1, m2 = P[M1], P[M2]
    mt = m1 + m2
    m12 = m1 * m2 / mt
    l1, ey1, ez1 = P[L1], P[EY1], P[EZ1]
    v2x, v2y, v2z = y[4], y[5], y[6]
    px, py, pz = y[7], y[8], y[9]          # ω2, lower-stage body rates
    s, ds = y[10], y[11]
    if phase == 1:
        nr = 4
        sb, cb, sg, cg, db, dg = 0.0, 1.0, 0.0, 1.0, 0.0, 0.0
    else:
        nr = 6
        sb, cb = math.sin(y[12]), math.cos(y[12])
        sg, cg = math.sin(y[13]), math.cos(y[13])
        db, dg = y[14], y[15]
    # Cardan joint C_rel = R_y(β) R_z(γ); n = R_y(β) ẑ.
    c = W_C
    wk[c + 0], wk[c + 1], wk[c + 2] = cb * cg, -cb * sg, sb
    wk[c + 3], wk[c + 4], wk[c + 5] = sg, cg, 0.0
    wk[c + 6], wk[c + 7], wk[c + 8] = -sb * cg, sb * sg, cb
    nx, nz = sb, cb
    # h = C_rel (l1, e_y1, e_z1): the upper c.g. from the rear shoe (joint).
    hx = l1 * wk[c + 0] + ey1 * wk[c + 1] + ez1 * wk[c + 2]
    hy = l1 * wk[c + 3] + ey1 * wk[c + 4] + ez1 * wk[c + 5]
    hz = l1 * wk[c + 6] + ey1 * wk[c + 7] + ez1 * wk[c + 8]
    rx, ry, rz = P[L30] + s + hx, hy - P[EY2], hz - P[EZ2]
    wrx, wry, wrz = dg * nx, db, dg * nz               # ω_rel = β̇ ŷ + γ̇ n
    hdx, hdy, hdz = _cross3(wrx, wry, wrz, hx, hy, hz)
    rdx, rdy, rdz = ds + hdx, hdy, hdz                 # ρ̇ relative to the lower stage
    ndx, ndz = db * cb, -db * sb                       # ṅ = β̇ ŷ × n
    t1 = _cross3(px, py, pz, rx, ry, rz)
    v1x, v1y, v1z = v2x + t1[0] + rdx, v2y + t1[1] + rdy, v2z + t1[2] + rdz
    w1x, w1y, w1z = px + wrx, py + wry, pz + wrz
    # Bias accelerations (a = J u̇ + b, absolute, in the rotating lower-stage axes).
    a1 = _cross3(px, py, pz, rdx, rdy, rdz)
    a2 = _cross3(0.0, 1.0, 0.0, hdx, hdy, hdz)
    a3 = _cross3(ndx, 0.0, ndz, hx, hy, hz)
    a4 = _cross3(nx, 0.0, nz, hdx, hdy, hdz)
    a5 = _cross3(px, py, pz, v1x, v1y, v1z)
    ba1x = a1[0] + db * a2[0] + dg * (a3[0] + a4[0]) + a5[0]
    ba1y = a1[1] + db * a2[1] + dg * (a3[1] + a4[1]) + a5[1]
    ba1z = a1[2] + db * a2[2] + dg * (a3[2] + a4[2]) + a5[2]
    bw = _cross3(px, py, pz, wrx, wry, wrz)
    bal1x, bal1y, bal1z = dg * ndx + bw[0], bw[1], dg * ndz + bw[2]
    ba2 = _cross3(px, py, pz, v2x, v2y, v2z)
    dbx, dby, dbz = ba1x - ba2[0], ba1y - ba2[1], ba1z - ba2[2]
    _upper_inertia(wk, P)
    i1w = _i1_times(wk, w1x, w1y, w1z)
    gyro = _cross3(w1x, w1y, w1z, i1w[0], i1w[1], i1w[2])
    i1b = _i1_times(wk, bal1x, bal1y, bal1z)
    # Lower stage, Eq. (2): I2 ω2 with the full tensor (−products off the diagonal).
    i2w = (P[IXX2] * px - P[IXY2] * py - P[IXZ2] * pz,
           -P[IXY2] * px + P[IYY2] * py - P[IYZ2] * pz,
           -P[IXZ2] * px - P[IYZ2] * py + P[IZZ2] * pz)
    g2 = _cross3(px, py, pz, i2w[0], i2w[1], i2w[2])
    _jacobians(wk, rx, ry, rz, hx, hy, hz, nx, nz)
    _mass_matrix(wk, nr, m12, dbx, dby, dbz, i1b[0] + gyro[0], i1b[1] + gyro[1],
                 i1b[2] + gyro[2], g2, P)
    ap = _applied(t, wk, nr, rx, ry, rz, hx, hy, hz, nx, nz, s, m1, mt, P)   # issue 16
    _cholesky_solve(wk, nr)
    # Upper-stage acceleration a1 = v̇2 + J_v ṙ + b_a1 with v̇2 from momentum:
    # m_t v̇2 = −(m1 b_a1 + m2 b_a2) − m1 J_v ṙ; per unit Q_s the upper c.g. moves (m2/m_t) J_v w.
    jr0, jr1, jr2, jq0, jq1, jq2, al0, al1, al2, aq0, aq1, aq2 = _relative_accelerations(wk, nr)
    vd0 = (-(m1 * ba1x + m2 * ba2[0]) - m1 * jr0) / mt - ap[0]    # ap[0:3]: −F_tot/m_t
    vd1 = (-(m1 * ba1y + m2 * ba2[1]) - m1 * jr1) / mt - ap[1]
    vd2 = (-(m1 * ba1z + m2 * ba2[2]) - m1 * jr2) / mt - ap[2]
    fq = m2 / mt
    # Upper-stage wrench: force m1 a1, moment I1 α1 + ω1 × I1 ω1 about its c.g.
    mo0 = _i1_times(wk, al0 + bal1x, al1 + bal1y, al2 + bal1z)
    moq = _i1_times(wk, aq0, aq1, aq2)
    s0, sq = _shoe_forces(phase, m1 * (vd1 + jr1 + ba1y) - ap[3],
                          m1 * (vd2 + jr2 + ba1z) - ap[4], m1 * fq * jq1, m1 * fq * jq2,
                          mo0[1] + gyro[1] - ap[5], mo0[2] + gyro[2] - ap[6], moq[1], moq[2], P)
    q_s = _friction(s0, sq, P[MU], ds)
    for k in range(4):
        wk[W_SHOE + k] = s0[k] + q_s * sq[k]
    wk[W_TAU] = abs(q_s)
    wk[W_UDOT + 0] = vd0 - q_s * (m1 / mt) * jq0
    wk[W_UDOT + 1] = vd1 - q_s * (m1 / mt) * jq1
    wk[W_UDOT + 2] = vd2 - q_s * (m1 / mt) * jq2
    for a in range(nr):
        wk[W_UDOT + 3 + a] = wk[_W_R + a] + q_s * wk[_W_R + 6 + a]
    for a in range(nr, 6):
        wk[W_UDOT + 3 + a] = 0.0
    wk[W_RHO], wk[W_RHO + 1], wk[W_RHO + 2] = rx, ry, rz
    wk[W_V1], wk[W_V1 + 1], wk[W_V1 + 2] = v1x, v1y, v1z
    wk[W_W1], wk[W_W1 + 1], wk[W_W1 + 2] = w1x, w1y, w1z


@njit
def _shared_derivatives(y, wk, dy):
    """Derivatives common to phases 1 and 2: attitude, [v2, ω2], s and ṡ."""
    a, b, c, d = y[0], y[1], y[2], y[3]
    x, yy, z = y[7], y[8], y[9]
    dy[0] = 0.5 * (-b * x - c * yy - d * z)           # q̇ = ½ q ⊗ (0, ω)
    dy[1] = 0.5 * (a * x + c * z - d * yy)
    dy[2] = 0.5 * (a * yy - b * z + d * x)
    dy[3] = 0.5 * (a * z + b * yy - c * x)
    for i in range(6):
        dy[4 + i] = wk[W_UDOT + i]
    dy[10] = y[11]
    dy[11] = wk[W_UDOT + 6]


@njit
def phase1_deriv(t, y, P, dy):
    """All shoes on the rails: fills ``dy`` with the derivatives of the phase-1 state."""
    wk = np.empty(KANE_WORK)
    kane(y, 1, P, wk, t)
    _shared_derivatives(y, wk, dy)
    dy[12] = y[7]                           # roll: ∫p dt
    dy[13] = wk[W_TAU] * abs(y[11])         # friction work


@njit
def phase2_deriv(t, y, P, dy):
    """Rear shoes only: fills ``dy`` with the derivatives of the phase-2 state."""
    wk = np.empty(KANE_WORK)
    kane(y, 2, P, wk, t)
    _shared_derivatives(y, wk, dy)
    dy[12], dy[13] = y[14], y[15]
    dy[14], dy[15] = wk[W_UDOT + 7], wk[W_UDOT + 8]
    c = W_C                                 # p1 = x1 · ω1
    dy[16] = wk[c] * wk[W_W1] + wk[c + 3] * wk[W_W1 + 1] + wk[c + 6] * wk[W_W1 + 2]
    dy[17] = wk[W_TAU] * abs(y[11])


@njit
def phase1_rhs(y, prm, t=0.0):
    """All shoes on the rails: derivatives of the phase-1 state (new array)."""
    dy = np.empty(PHASE1_SIZE)
    phase1_deriv(t, y, prm, dy)
    return dy


@njit
def phase2_rhs(y, prm, t=0.0):
    """Rear shoes only: derivatives of the phase-2 state (new array)."""
    dy = np.empty(PHASE2_SIZE)
    phase2_deriv(t, y, prm, dy)
    return dy


















@njit
def phase2_to_free_state(t, y, P, z):
    """Rear-shoe release: each stage keeps its position, attitude and velocity; fills the
    free-flight state ``z`` (upper attitude q1 = q2 ⊗ q_rel, q_rel of R_y(β) R_z(γ))."""
    wk = np.empty(KANE_WORK)
    kane(y, 2, P, wk)
    cb, sb = math.cos(0.5 * y[BETA]), math.sin(0.5 * y[BETA])
    cg, sg = math.cos(0.5 * y[GAMMA]), math.sin(0.5 * y[GAMMA])
    r0, r1, r2, r3 = cb * cg, sb * sg, sb * cg, cb * sg
    a, b, c, d = y[0], y[1], y[2], y[3]
    z[0] = a * r0 - b * r1 - c * r2 - d * r3
    z[1] = a * r1 + b * r0 + c * r3 - d * r2
    z[2] = a * r2 - b * r3 + c * r0 + d * r1
    z[3] = a * r3 + b * r2 - c * r1 + d * r0
    cc = W_C
    for i in range(3):                                  # v1, ω1 in upper axes: C_relᵀ (.)
        z[4 + i] = (wk[cc + i] * wk[W_V1] + wk[cc + 3 + i] * wk[W_V1 + 1]
                    + wk[cc + 6 + i] * wk[W_V1 + 2])
        z[7 + i] = (wk[cc + i] * wk[W_W1] + wk[cc + 3 + i] * wk[W_W1 + 1]
                    + wk[cc + 6 + i] * wk[W_W1 + 2])
    for i in range(10):
        z[10 + i] = y[i]
    rho = _rotate(y, 0, wk[W_RHO], wk[W_RHO + 1], wk[W_RHO + 2])
    z[20], z[21], z[22] = rho[0], rho[1], rho[2]
    z[23], z[24] = y[ROLL2], y[WORK2]


# ------------------------------------------------------- pointing and clearance




@njit
def aft_end_phase2(wk, s, P):
    """(axial station, radial excursion, circle's largest distance) of the upper stage's aft
    end with the rear shoe on the rail (phases 1-2), from a :func:`kane` scratch; ft.

    The aft-end centre and the rear shoe are on the upper stage's axis, the rail on the
    lower stage's: from the lower axis the centre is (l30 + s) x̂ + (l1 − aft_end) x1.
    """
    c, arm = W_C, P[L1] - P[AFT_END]
    axial = P[L30] + s + arm * wk[c]
    cy, cz = arm * wk[c + 3], arm * wk[c + 6]
    far = circle_max_distance(cy, cz, wk[c + 4], wk[c + 7], wk[c + 5], wk[c + 8], P[AFT_RADIUS])
    return axial, math.sqrt(cy * cy + cz * cz), far






# ---------------------------------------------- separation system in free flight (issue 16)








@njit
def spring_extensions(t, y, phase, P):
    """Each spring's extension from a state of phase 1, 2 or 3 (free flight), ft."""
    n = int(P[N_SPRINGS])
    out = np.zeros(max(n, 1))
    if phase == 3:
        fo = np.empty(20)
        free_forces(t, y, P, fo)
        for k in range(n):
            out[k] = spring_extension(P, k, fo[12 + k])
    else:
        wk = np.empty(KANE_WORK)
        kane(y, phase, P, wk, t)
        for k in range(n):
            out[k] = spring_extension(P, k, wk[W_SEP + 15 + k])
    return out




@njit
def spring_work_rails(wk, P):
    """Work the springs have done, from a :func:`kane` scratch (phases 1-2), ft lb."""
    if P[N_SPRINGS] == 0.0 or P[SEP_ON] == 0.0:
        return 0.0
    return springs_work(P, wk[W_SEP + 15:])






@njit
def initial_state(P, y):
    """t = 0 (phase-1 layout): one rigid body, axes aligned, body rates (p0, q0, r0).

    The geometric axes coincide, so the upper c.g. sits at ρ0 = (l30 + l1) x̂ + e1 − e2
    from the lower one; the stages turn together (v1 − v2 = ω0 × ρ0 + Δẋ0 x̂, the
    sliding along the rails).  By momentum the system c.g. moves at
    (u1 − (m2/m_t) Δẋ0) x̂, i.e. v2 = (u1 − Δẋ0) x̂ − (m1/m_t) ω0 × ρ0: the upper c.g.
    moves forward at u1 (plus its share of ω0 × ρ0), and the system c.g. has no
    lateral velocity.
    """
    share = P[M1] / (P[M1] + P[M2])
    rx, ry, rz = P[L1] + P[L30], P[EY1] - P[EY2], P[EZ1] - P[EZ2]
    for i in range(PHASE1_SIZE):
        y[i] = 0.0
    y[0] = 1.0
    # −(m1/m_t) ω × ρ0, written so that zero offsets give the on-axis formula's bits
    y[4] = P[U1] - P[DX0] - share * P[Q0] * rz + share * P[R0] * ry
    y[5] = -share * P[R0] * rx + share * P[P0] * rz
    y[6] = share * P[Q0] * rx - share * P[P0] * ry
    y[7], y[8], y[9] = P[P0], P[Q0], P[R0]
    y[DS] = P[DX0]


@njit
def phase1_to_phase2(t, y1, P, y2):
    """Front-shoe release: the joint opens with zero relative angle and rate."""
    for i in range(12):
        y2[i] = y1[i]
    for i in range(12, 16):
        y2[i] = 0.0
    y2[ROLL2], y2[WORK2] = y1[ROLL1], y1[WORK1]


@njit
def front_release(t, y, P):
    """Phase-1 event: front shoes reach the rail end, s − phase1_travel (rising)."""
    return y[S] - P[TRAVEL]


@njit
def rear_release(t, y, P):
    """Phase-2 event: rear shoes reach the rail end, s − (travel + spacing) (rising)."""
    return y[S] - (P[TRAVEL] + P[SPACING])


@njit
def stall(t, y, P):
    """Event: the sliding stops (binding), Δẋ = 0 (falling)."""
    return y[DS]

