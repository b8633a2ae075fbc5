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
* free flight: each stage torque-free.

Units slug, ft, s, lb, rad.  Axes: x forward, y, z right-handed body axes.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit

__all__ = ["ExactModel"]

from .params import (  # the one parameter layout
    DX0, IXX1, IXX2, IXZ2, IYY1, IYY2, L1, L30, M1, M2, MU, P0, Q0, R0, SPACING, TRAVEL, U1,
    params_from_vehicle,
)

# State layouts (indices).
Q2, V2, W2 = slice(0, 4), slice(4, 7), slice(7, 10)
S, DS = 10, 11
PHASE1_SIZE = 14          # q2(4), v2(3), ω2(3), s, ṡ, roll, work
BETA, GAMMA, DBETA, DGAMMA = 12, 13, 14, 15
PHASE2_SIZE = 18          # q2(4), v2(3), ω2(3), s, ṡ, β, γ, β̇, γ̇, roll, work
ROLL1, WORK1 = 12, 13
ROLL2, WORK2 = 16, 17
FREE_SIZE = 25            # q1(4), v1(3), ω1(3), q2(4), v2(3), ω2(3), R1 − R2 (3), roll, work
#: Output columns of :func:`_outputs`.
OUT_NAMES = ("p1", "q1", "r1", "p2", "q2", "r2", "f1", "f2", "g1", "g2", "friction",
             "dx", "l3", "relative_angle", "roll", "energy", "friction_work",
             "hx", "hy", "hz", "constraint_residual")


@njit
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


@njit
def quat_to_matrix(q):
    """Body-to-inertial rotation matrix of the quaternion ``[w, x, y, z]``."""
    nrm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / nrm, q[1] / nrm, q[2] / nrm, q[3] / nrm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def matrix_to_quat(c):
    """Unit quaternion ``[w, x, y, z]`` of a rotation matrix (Shepperd's method)."""
    tr = np.trace(c)
    k = int(np.argmax([tr, c[0, 0], c[1, 1], c[2, 2]]))
    if k == 0:
        w = 0.5 * math.sqrt(1 + tr)
        q = [w, (c[2, 1] - c[1, 2]) / (4 * w), (c[0, 2] - c[2, 0]) / (4 * w), (c[1, 0] - c[0, 1]) / (4 * w)]
    elif k == 1:
        x = 0.5 * math.sqrt(1 + 2 * c[0, 0] - tr)
        q = [(c[2, 1] - c[1, 2]) / (4 * x), x, (c[0, 1] + c[1, 0]) / (4 * x), (c[0, 2] + c[2, 0]) / (4 * x)]
    elif k == 2:
        y = 0.5 * math.sqrt(1 + 2 * c[1, 1] - tr)
        q = [(c[0, 2] - c[2, 0]) / (4 * y), (c[0, 1] + c[1, 0]) / (4 * y), y, (c[1, 2] + c[2, 1]) / (4 * y)]
    else:
        z = 0.5 * math.sqrt(1 + 2 * c[2, 2] - tr)
        q = [(c[1, 0] - c[0, 1]) / (4 * z), (c[0, 2] + c[2, 0]) / (4 * z), (c[1, 2] + c[2, 1]) / (4 * z), z]
    q = np.array(q)
    return q / math.sqrt(q @ q)


@njit
def quat_rate(q, w):
    """q̇ = ½ q ⊗ (0, ω), ω in body axes."""
    a, b, c, d = q[0], q[1], q[2], q[3]
    x, y, z = w[0], w[1], w[2]
    return 0.5 * np.array([-b * x - c * y - d * z, a * x + c * z - d * y,
                           a * y - b * z + d * x, a * z + b * y - c * x])


@njit
def cardan(beta, gamma):
    """C_rel = R_y(β) R_z(γ) (upper-stage axes to lower-stage axes) and n = R_y(β) ẑ."""
    cb, sb, cg, sg = math.cos(beta), math.sin(beta), math.cos(gamma), math.sin(gamma)
    c = np.array([[cb * cg, -cb * sg, sb], [sg, cg, 0.0], [-sb * cg, sb * sg, cb]])
    return c, np.array([sb, 0.0, cb])


@njit
def _inertia2(prm):
    """Lower-stage inertia matrix, Eq. (2) convention (−I_xz off the diagonal)."""
    return np.array([[prm[IXX2], 0.0, -prm[IXZ2]], [0.0, prm[IYY2], 0.0],
                     [-prm[IXZ2], 0.0, prm[IYY2]]])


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
KANE_WORK = 131


@njit
def _cross3(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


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
def kane(y, phase, P, wk):
    """Kane's equations at state ``y``; fills the scratch ``wk`` (layout ``W_*``).

    Σ_i J_viᵀ m_i a_i + J_ωiᵀ (I_i α_i + ω_i × I_i ω_i) = Q, generalized speeds
    u = [v2, ω2, ṡ, β̇, γ̇].  No external force acts, so the v2 rows are solved
    first (momentum); what is left is the reduced-mass system in the relative
    speeds r = [ω2, ṡ, β̇, γ̇]:  (m12 J_vᵀ J_v + J_ωᵀ I1 J_ω + I2) ṙ =
    −m12 J_vᵀ (b_a1 − b_a2) − J_ωᵀ G1 − G2 + Q, m12 = m1 m2 / (m1 + m2).
    Friction: Q_s = −μ sgn(ṡ) Σ(|f| + |g|) (Eq. 26), with the shoe forces
    linear in Q_s; the scalar equation is solved exactly for its sign pattern.
    """
    m1, m2 = P[M1], P[M2]
    mt = m1 + m2
    m12 = m1 * m2 / mt
    l1, l2 = P[L1], P[L1] - P[SPACING]
    ixx1, iyy1 = P[IXX1], P[IYY1]
    ixx2, iyy2, ixz2 = P[IXX2], P[IYY2], P[IXZ2]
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
    x1x, x1y, x1z = cb * cg, sg, -sb * cg
    # Upper c.g. ρ = (l30 + s) x̂ + h, h = l1 x1; ω_rel = β̇ ŷ + γ̇ n.
    hx, hy, hz = l1 * x1x, l1 * x1y, l1 * x1z
    rx, ry, rz = P[L30] + s + hx, hy, hz
    wrx, wry, wrz = dg * nx, db, dg * nz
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
    # I1 in lower axes: axisymmetric upper stage, I_yy1 1 + (I_xx1 − I_yy1) x1 x1ᵀ.
    x1 = (x1x, x1y, x1z)
    for i in range(3):
        for j in range(3):
            wk[W_I1 + 3 * i + j] = (ixx1 - iyy1) * x1[i] * x1[j] + (iyy1 if i == j else 0.0)
    i1w = _i1_times(wk, w1x, w1y, w1z)
    gyro = _cross3(w1x, w1y, w1z, i1w[0], i1w[1], i1w[2])
    i1b = _i1_times(wk, bal1x, bal1y, bal1z)
    g1x, g1y, g1z = i1b[0] + gyro[0], i1b[1] + gyro[1], i1b[2] + gyro[2]
    # Lower stage, Eq. (2) convention: I2 = [[Ixx, 0, −Ixz], [0, Iyy, 0], [−Ixz, 0, Iyy]].
    i2w = (ixx2 * px - ixz2 * pz, iyy2 * py, -ixz2 * px + iyy2 * pz)
    g2 = _cross3(px, py, pz, i2w[0], i2w[1], i2w[2])
    # Reduced partial velocities: columns ω2 (e_k × ρ), ṡ (x̂), β̇ (ŷ × h), γ̇ (n × h).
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
    # Reduced mass matrix and right-hand sides.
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
    wk[_W_M + 0] += ixx2
    wk[_W_M + 2] -= ixz2
    wk[_W_M + 7] += iyy2
    wk[_W_M + 12] -= ixz2
    wk[_W_M + 14] += iyy2
    wk[_W_R + 0] -= g2[0]
    wk[_W_R + 1] -= g2[1]
    wk[_W_R + 2] -= g2[2]
    _cholesky_solve(wk, nr)
    # Upper-stage acceleration a1 = v̇2 + J_v ṙ + b_a1 with v̇2 from momentum:
    # m_t v̇2 = −(m1 b_a1 + m2 b_a2) − m1 J_v ṙ; per unit Q_s the upper c.g. moves (m2/m_t) J_v w.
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
    vd0 = (-(m1 * ba1x + m2 * ba2[0]) - m1 * jr0) / mt
    vd1 = (-(m1 * ba1y + m2 * ba2[1]) - m1 * jr1) / mt
    vd2 = (-(m1 * ba1z + m2 * ba2[2]) - m1 * jr2) / mt
    fq = m2 / mt
    # Upper-stage wrench: force m1 a1, moment I1 α1 + ω1 × I1 ω1 about its c.g.
    fy0, fz0 = m1 * (vd1 + jr1 + ba1y), m1 * (vd2 + jr2 + ba1z)
    fyq, fzq = m1 * fq * jq1, m1 * fq * jq2
    mo0 = _i1_times(wk, al0 + bal1x, al1 + bal1y, al2 + bal1z)
    moq = _i1_times(wk, aq0, aq1, aq2)
    my0, mz0 = mo0[1] + gyro[1], mo0[2] + gyro[2]
    myq, mzq = moq[1], moq[2]
    sh = W_SHOE
    if phase == 2:
        s0 = (fz0, 0.0, fy0, 0.0)
        sq = (fzq, 0.0, fyq, 0.0)
    else:
        # Eq. (9): M = f1 l1 + f2 l2; Eq. (17): N = −g1 l1 − g2 l2.
        f10 = (my0 - l2 * fz0) / (l1 - l2)
        g10 = (-mz0 - l2 * fy0) / (l1 - l2)
        f1q = (myq - l2 * fzq) / (l1 - l2)
        g1q = (-mzq - l2 * fyq) / (l1 - l2)
        s0 = (f10, fz0 - f10, g10, fy0 - g10)
        sq = (f1q, fzq - f1q, g1q, fyq - g1q)
    q_s = 0.0
    mu = P[MU]
    if mu > 0.0:
        sigma = 1.0 if ds >= 0.0 else -1.0
        # Fixed point (contraction μ Σ|dN| ≪ 1), then the exact solution
        # for the sign pattern it lands on.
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
    for k in range(4):
        wk[sh + k] = s0[k] + q_s * sq[k]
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
def _solve(y, phase, prm):
    """Kane's equations at ``y`` as arrays: u̇, shoe forces, friction, C_rel, ρ, v1, ω1, I1
    (lower-stage axes); for outputs, not for the integration (see :func:`kane`)."""
    wk = np.empty(KANE_WORK)
    kane(y, phase, prm, wk)
    return (wk[W_UDOT:W_UDOT + 9].copy(), wk[W_SHOE:W_SHOE + 4].copy(), wk[W_TAU],
            wk[W_C:W_C + 9].copy().reshape((3, 3)), wk[W_RHO:W_RHO + 3].copy(),
            wk[W_V1:W_V1 + 3].copy(), wk[W_W1:W_W1 + 3].copy(),
            wk[W_I1:W_I1 + 9].copy().reshape((3, 3)))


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
    kane(y, 1, P, wk)
    _shared_derivatives(y, wk, dy)
    dy[12] = y[7]                           # roll: ∫p dt
    dy[13] = wk[W_TAU] * abs(y[11])         # friction work


@njit
def phase2_deriv(t, y, P, dy):
    """Rear shoes only: fills ``dy`` with the derivatives of the phase-2 state."""
    wk = np.empty(KANE_WORK)
    kane(y, 2, P, wk)
    _shared_derivatives(y, wk, dy)
    dy[12], dy[13] = y[14], y[15]
    dy[14], dy[15] = wk[W_UDOT + 7], wk[W_UDOT + 8]
    c = W_C                                 # p1 = x1 · ω1
    dy[16] = wk[c] * wk[W_W1] + wk[c + 3] * wk[W_W1 + 1] + wk[c + 6] * wk[W_W1 + 2]
    dy[17] = wk[W_TAU] * abs(y[11])


@njit
def phase1_rhs(y, prm):
    """All shoes on the rails: derivatives of the phase-1 state (new array)."""
    dy = np.empty(PHASE1_SIZE)
    phase1_deriv(0.0, y, prm, dy)
    return dy


@njit
def phase2_rhs(y, prm):
    """Rear shoes only: derivatives of the phase-2 state (new array)."""
    dy = np.empty(PHASE2_SIZE)
    phase2_deriv(0.0, y, prm, dy)
    return dy


@njit
def _torque_free_rates(w, ixx, iyy, ixz):
    """ω̇ of a torque-free body with I = [[ixx, 0, −ixz], [0, iyy, 0], [−ixz, 0, iyy]] (Eq. 2)."""
    p, q, r = w[0], w[1], w[2]
    rx = ixz * p * q                                  # −(ω × I ω), x
    ry = (iyy - ixx) * p * r - ixz * (p * p - r * r)  # y
    rz = (ixx - iyy) * p * q - ixz * q * r            # z
    det = ixx * iyy - ixz * ixz
    return np.array([(iyy * rx + ixz * rz) / det, ry / iyy, (ixz * rx + ixx * rz) / det])


@njit
def free_rhs(z, prm):
    """Torque-free rigid bodies (Eqs. 1-2 applied to each stage)."""
    dz = np.zeros(FREE_SIZE)
    for k in range(2):
        o = 10 * k
        w = z[o + 7:o + 10].copy()
        dz[o:o + 4] = quat_rate(z[o:o + 4], w)
        dz[o + 4:o + 7] = -_cross(w, z[o + 4:o + 7].copy())      # Eq. (1), no force
        if k == 0:
            dz[7:10] = _torque_free_rates(w, prm[IXX1], prm[IYY1], 0.0)
        else:
            dz[17:20] = _torque_free_rates(w, prm[IXX2], prm[IYY2], prm[IXZ2])
    dz[20:23] = quat_to_matrix(z[0:4]) @ z[4:7] - quat_to_matrix(z[10:14]) @ z[14:17]
    dz[23] = z[7]
    return dz


@njit
def _energy_h(v1, w1, i1, v2, w2, i2, rho, m1, m2):
    """Kinetic energy about the system c.g. and angular momentum about it."""
    mt = m1 + m2
    vcm = (m1 * v1 + m2 * v2) / mt
    t = 0.5 * (m1 * v1 @ v1 + m2 * v2 @ v2 + w1 @ (i1 @ w1) + w2 @ (i2 @ w2))
    h = i1 @ w1 + i2 @ w2 + (m1 * m2 / mt) * _cross(rho, v1 - v2)
    return t - 0.5 * mt * vcm @ vcm, h


@njit
def _outputs(Y, phase, prm):
    """Output columns :data:`OUT_NAMES` for each sample (column) of ``Y``."""
    n = Y.shape[1]
    out = np.zeros((len(OUT_NAMES), n))
    ex = np.array([1.0, 0.0, 0.0])
    i2 = _inertia2(prm)
    m1, m2 = prm[M1], prm[M2]
    for j in range(n):
        y = Y[:, j].copy()
        if phase == 3:
            c1, c2 = quat_to_matrix(y[0:4]), quat_to_matrix(y[10:14])
            w1b, w2b = y[7:10], y[17:20]
            v1i, v2i = c1 @ y[4:7], c2 @ y[14:17]
            w1i, w2i = c1 @ w1b, c2 @ w2b
            i1i = c1 @ np.diag(np.array([prm[IXX1], prm[IYY1], prm[IYY1]])) @ c1.T
            e, h = _energy_h(v1i, w1i, i1i, v2i, w2i, c2 @ i2 @ c2.T, y[20:23].copy(), m1, m2)
            # Rear-shoe station along, and speed relative to, the lower stage's axis.
            arm = c1 @ (prm[L1] * ex)
            d = c2.T @ (y[20:23] - arm)
            dv = c2.T @ (v1i + _cross(w1i, -arm) - v2i) - _cross(w2b.copy(), d)
            cosang = min(1.0, max(-1.0, c1[0, 0] * c2[0, 0] + c1[1, 0] * c2[1, 0] + c1[2, 0] * c2[2, 0]))
            out[0:3, j] = w1b
            out[3:6, j] = w2b
            out[11, j], out[12, j] = dv[0], d[0]
            out[13, j] = math.acos(cosang)
            out[14, j], out[15, j], out[16, j] = y[23], e, y[24]
            out[17:20, j] = h
            continue
        udot, shoe, tau, c, rho, v1, w1, i1 = _solve(y, phase, prm)
        v2, w2, s, ds = y[4:7].copy(), y[7:10].copy(), y[10], y[11]
        c2 = quat_to_matrix(y[0:4])
        w1b = c.T @ w1
        e, h = _energy_h(v1, w1, i1, v2, w2, i2, rho, m1, m2)
        # Residual: lateral velocity of each shoe in contact relative to its rail
        # point, from the bodies' own velocities.
        rail_v = v2 + _cross(w2, (prm[L30] + s) * ex) + ds * ex
        shoe_v = v1 + _cross(w1, -prm[L1] * c[:, 0].copy())
        resid = max(abs(shoe_v[1] - rail_v[1]), abs(shoe_v[2] - rail_v[2]))
        if phase == 1:
            rail_v = v2 + _cross(w2, (prm[L30] + prm[SPACING] + s) * ex) + ds * ex
            shoe_v = v1 + _cross(w1, -(prm[L1] - prm[SPACING]) * c[:, 0].copy())
            resid = max(resid, max(abs(shoe_v[1] - rail_v[1]), abs(shoe_v[2] - rail_v[2])))
            rel, roll, work = 0.0, y[12], y[13]
        else:
            rel, roll, work = math.acos(min(1.0, c[0, 0])), y[16], y[17]
        out[0:3, j] = w1b
        out[3:6, j] = w2
        out[6:10, j] = shoe
        out[10, j], out[11, j], out[12, j] = tau, ds, prm[L30] + s
        out[13, j], out[14, j], out[15, j], out[16, j] = rel, roll, e, work
        out[17:20, j] = c2 @ h
        out[20, j] = resid
    return out


@njit
def initial_state(P, y):
    """t = 0 (phase-1 layout): one rigid body, axes aligned, body rates (p0, q0, r0).

    Δẋ0 is split between the stages by momentum conservation: the upper
    stage's c.g. moves forward at u1, the lower one's at u1 − Δẋ0, and the
    system c.g. has no lateral velocity (ω × ρ is purely lateral).
    """
    lever = P[L1] + P[L30]
    share = P[M1] / (P[M1] + P[M2])
    for i in range(PHASE1_SIZE):
        y[i] = 0.0
    y[0] = 1.0
    y[4] = P[U1] - P[DX0]
    y[5] = -share * P[R0] * lever           # −(m1/m_t) (ω × ρ)_y
    y[6] = share * P[Q0] * lever            # −(m1/m_t) (ω × ρ)_z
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


class ExactModel:
    """Right-hand sides, hand-offs, events and outputs of the exact model for one vehicle."""

    def __init__(self, vehicle):
        self.vehicle = vehicle
        self.prm = params_from_vehicle(vehicle)

    def initial_state(self):
        """t = 0: see :func:`initial_state`."""
        y = np.empty(PHASE1_SIZE)
        initial_state(self.prm, y)
        return y

    def phase1_rhs(self, t, y):
        """All shoes on the rails: generalized speeds [v2, ω2, ṡ]."""
        return phase1_rhs(y, self.prm)

    def phase2_rhs(self, t, y):
        """Rear shoes only: generalized speeds [v2, ω2, ṡ, β̇, γ̇]."""
        return phase2_rhs(y, self.prm)

    def free_rhs(self, t, z):
        """Free flight: each stage torque-free."""
        return free_rhs(z, self.prm)

    # ------------------------------------------------------------ hand-offs
    def phase1_to_phase2(self, y):
        """Front-shoe release: see :func:`phase1_to_phase2`."""
        z = np.empty(PHASE2_SIZE)
        phase1_to_phase2(0.0, y, self.prm, z)
        return z

    def phase2_to_free(self, y):
        """Rear-shoe release: each stage keeps its position, attitude and velocity."""
        c, rho, v1, w1 = _solve(np.ascontiguousarray(y, dtype=float), 2, self.prm)[3:7]
        c2 = quat_to_matrix(y[Q2])
        z = np.zeros(FREE_SIZE)
        z[0:4] = matrix_to_quat(c2 @ c)
        z[4:7] = c.T @ v1
        z[7:10] = c.T @ w1
        z[10:20] = y[0:10]
        z[20:23] = c2 @ rho
        z[23], z[24] = y[ROLL2], y[WORK2]
        return z

    # ----------------------------------------------------------------- events
    def front_release(self, t, y):
        """Phase-1 event: front shoes reach the rail end, s − phase1_travel (rising)."""
        return front_release(t, y, self.prm)

    def rear_release(self, t, y):
        """Phase-2 event: rear shoes reach the rail end, s − (travel + spacing) (rising)."""
        return rear_release(t, y, self.prm)

    def stall(self, t, y):
        """Event: the sliding stops (binding), Δẋ = 0 (falling)."""
        return stall(t, y, self.prm)

    # ---------------------------------------------------------------- outputs
    def outputs(self, Y, phase):
        """Histories at the samples (columns) of ``Y``: dict of arrays.

        ``angular_momentum`` is about the system c.g. in inertial axes, shape (n, 3).
        """
        out = _outputs(np.ascontiguousarray(Y, dtype=float), phase, self.prm)
        d = {name: out[i] for i, name in enumerate(OUT_NAMES)}
        d["angular_momentum"] = np.stack([d.pop("hx"), d.pop("hy"), d.pop("hz")], axis=1)
        return d
