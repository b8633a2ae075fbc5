"""The ``exact`` model with compliant guide shoes (issue 27): phases 1-2 by Kane's method.

While a shoe is on its rail the upper stage has five freedoms relative to the lower
stage: the rear shoe point's station ``s`` and lateral offset ``c = (cy, cz)`` from the
rail line (the lower stage's geometric axis, lower axes), and the Cardan pitch and yaw
``C_rel = R_y(β) R_z(γ)`` about it; relative roll stays locked, as the rails lock it.
These are the rigid phase 2's coordinates (:mod:`.exact`) with the rear joint let loose
laterally, so the rigid model is the limit c → 0 of the same equations.  The shoes are
applied forces (:mod:`.shoes`, the contact law): each pair (F on the upper stage at the
shoe point, −F on the lower stage at the same point) enters only through the relative
partial velocities of that point, so it has no ω2 component and conserves the system's
momentum and angular momentum.  Generalized speeds u = [v2, ω2, ṡ, ċy, ċz, β̇, γ̇]; the v2
rows are solved first (momentum), leaving the 8 × 8 reduced-mass system in
r = [ω2, ṡ, ċy, ċz, β̇, γ̇] (m12 = m1 m2/(m1 + m2)):

    (m12 J_vᵀ J_v + J_ωᵀ I1 J_ω + I2) ṙ = −m12 J_vᵀ (b_a1 − b_a2) − J_ωᵀ G1 − G2 + Q.

The contact forces depend on the state only (no algebraic loop), and so does friction:
μN, N = |F_y| + |F_z| (Eq. 26), along x̂2 against the shoe point's slip.  Phase 1 has
both shoes, phase 2 the rear one; the same state serves both.  Units slug, ft, s, lb, rad.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from .exact_free import cross3, rotate
from .params import (EY1, EY2, EZ1, EZ2, IXX1, IXX2, IXY1, IXY2, IXZ1, IXZ2, IYY1, IYY2, IYZ1,
                     IYZ2, IZZ1, IZZ2, L1, L30, M1, M2, MU, SEP_ON, SHOE_CD, SHOE_DELTA,
                     SHOE_K, SHOE_ZETA, SPACING, TRAVEL, U1, DX0, P0, Q0, R0)
from .separation_forces import rail_forces
from .shoes import OFF, ON, contact_force, contact_switch, critical_damping, penetration

__all__ = ["COMPLIANT_SIZE", "compliant_deriv", "compliant_rhs", "compliant_kane",
           "shoe_damping", "preload_state", "front_station_gap", "rear_station_gap",
           "compliant_to_free", "switch_value", "is_impact", "CW_SIZE"]

# State layout (phases 1 and 2 alike).
S, DS, CY, CZ, BETA, GAMMA = 10, 11, 12, 13, 14, 15
DCY, DCZ, DBETA, DGAMMA, ROLL, WORK = 16, 17, 18, 19, 20, 21
MODE_REAR, MODE_FRONT, IMPACTS = 22, 23, 24
#: q2(4), v2(3), ω2(3), s, ṡ, cy, cz, β, γ, ċy, ċz, β̇, γ̇, roll, work, two shoe modes
#: (:data:`.shoes.ON`/``OFF``), the impacts so far
COMPLIANT_SIZE = 25


# Slots of the scratch :func:`compliant_kane` fills (CW_SIZE floats).
CW_UDOT = 0        # [v̇2 (3), ω̇2 (3), s̈, c̈y, c̈z, β̈, γ̈] (11)
CW_SHOE = 11       # contact forces on the upper stage: rear (Fy, Fz), front (Fy, Fz), lb
CW_FRICTION = 15   # μ Σ N, lb
CW_POWER = 16      # friction power μ Σ N |slip|, ft lb/s
CW_C = 17          # C_rel row-major (9)
CW_RHO = 26        # upper c.g. from the lower one (3), lower axes
CW_V1 = 29         # upper c.g. velocity (3), lower axes
CW_W1 = 32         # upper angular velocity (3), lower axes
CW_I1 = 35         # I1 in lower axes, row-major (9)
CW_PEN = 44        # |c| − δ of rear, front (2), ft
CW_ELASTIC = 46    # ½ k (|c| − δ)² summed over the shoes that are on, ft lb
CW_SEP = 47        # rail_forces' output (15 + 8 springs)
CW_SIZE = 70


@njit
def shoe_damping(P):
    """c_d of each shoe, lb s/ft: shoe_damping, or 2 ζ √(k m12) from shoe_damping_ratio."""
    m12 = P[M1] * P[M2] / (P[M1] + P[M2])
    return P[SHOE_CD] + P[SHOE_ZETA] * critical_damping(P[SHOE_K], m12)


@njit
def _rotation(beta, gamma, wk):
    """C_rel = R_y(β) R_z(γ) row-major into wk[CW_C]."""
    sb, cb, sg, cg = math.sin(beta), math.cos(beta), math.sin(gamma), math.cos(gamma)
    c = CW_C
    wk[c + 0], wk[c + 1], wk[c + 2] = cb * cg, -cb * sg, sb
    wk[c + 3], wk[c + 4], wk[c + 5] = sg, cg, 0.0
    wk[c + 6], wk[c + 7], wk[c + 8] = -sb * cg, sb * sg, cb


@njit
def _upper_inertia(wk, P):
    """C I1 Cᵀ (Eq. 2 convention) into wk[CW_I1], from C_rel in wk[CW_C]."""
    i1 = np.array([[P[IXX1], -P[IXY1], -P[IXZ1]], [-P[IXY1], P[IYY1], -P[IYZ1]],
                   [-P[IXZ1], -P[IYZ1], P[IZZ1]]])
    c = wk[CW_C:CW_C + 9].copy().reshape((3, 3))
    m = c @ i1 @ c.T
    for i in range(3):
        for j in range(3):
            wk[CW_I1 + 3 * i + j] = m[i, j]


@njit
def _add_point_force(Q, dx, dy, dz, fx, fy, fz, nx, nz):
    """Generalized forces of the pair F (upper stage) / −F (lower stage) at the shoe point
    P = J + d (J the rear shoe point): relative partial velocities 0 (ω2), x̂, ŷ, ẑ, ŷ × d,
    n × d."""
    Q[3] += fx
    Q[4] += fy
    Q[5] += fz
    m = cross3(dx, dy, dz, fx, fy, fz)
    Q[6] += m[1]
    Q[7] += nx * m[0] + nz * m[2]


@njit
def _cholesky_solve(A, b):
    """Solve the SPD system A x = b (small, dense) by Cholesky; A and b are left alone."""
    n = b.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        d = math.sqrt(d)
        L[j, j] = d
        for i in range(j + 1, n):
            v = A[i, j]
            for k in range(j):
                v -= L[i, k] * L[j, k]
            L[i, j] = v / d
    x = b.copy()
    for i in range(n):
        v = x[i]
        for k in range(i):
            v -= L[i, k] * x[k]
        x[i] = v / L[i, i]
    for i in range(n - 1, -1, -1):
        v = x[i]
        for k in range(i + 1, n):
            v -= L[k, i] * x[k]
        x[i] = v / L[i, i]
    return x


@njit
def _shoes(y, phase, P, wk, Q, nx, nz, wrx, wry, wrz):
    """Contact and friction forces of the shoes that are on, their generalized forces into
    Q; the forces, friction, its power, the penetrations and the stored energy into wk."""
    k, delta, c_d, mu = P[SHOE_K], P[SHOE_DELTA], shoe_damping(P), P[MU]
    sp, c = P[SPACING], CW_C
    for i in range(4):
        wk[CW_SHOE + i] = 0.0
    wk[CW_FRICTION], wk[CW_POWER], wk[CW_ELASTIC] = 0.0, 0.0, 0.0
    for shoe in range(2 if phase == 1 else 1):
        if shoe == 0:                         # the rear shoe: the joint J itself
            dx, dy, dz = 0.0, 0.0, 0.0
            vx, vy, vz = y[DS], y[DCY], y[DCZ]
            mode = y[MODE_REAR]
        else:                                 # the front shoe: J + spacing x1
            dx, dy, dz = sp * wk[c], sp * wk[c + 3], sp * wk[c + 6]
            w = cross3(wrx, wry, wrz, dx, dy, dz)
            vx, vy, vz = y[DS] + w[0], y[DCY] + w[1], y[DCZ] + w[2]
            mode = y[MODE_FRONT]
        cy, cz = y[CY] + dy, y[CZ] + dz
        pen = penetration(cy, cz, delta)
        wk[CW_PEN + shoe] = pen
        fy, fz = contact_force(cy, cz, vy, vz, delta, k, c_d, mode)
        if mode == ON:
            wk[CW_ELASTIC] += 0.5 * k * pen * pen
        n = abs(fy) + abs(fz)                             # Eq. (26)
        fx = -mu * n * np.sign(vx)                       # against the slip along x̂2
        wk[CW_SHOE + 2 * shoe], wk[CW_SHOE + 2 * shoe + 1] = fy, fz
        wk[CW_FRICTION] += mu * n
        wk[CW_POWER] += mu * n * abs(vx)
        _add_point_force(Q, dx, dy, dz, fx, fy, fz, nx, nz)


@njit
def compliant_kane(t, y, phase, P, wk):
    """Kane's equations of the compliant phases at state ``y``; fills the scratch ``wk``
    (slots :class:`CW`): u̇, the shoe forces, friction, C_rel, ρ, v1, ω1, I1."""
    m1, m2 = P[M1], P[M2]
    mt = m1 + m2
    m12 = m1 * m2 / mt
    share = m1 / mt
    v2 = np.array([y[4], y[5], y[6]])
    w2 = np.array([y[7], y[8], y[9]])
    beta, gamma, db, dg = y[BETA], y[GAMMA], y[DBETA], y[DGAMMA]
    _rotation(beta, gamma, wk)
    c = wk[CW_C:CW_C + 9].copy().reshape((3, 3))
    sb, cb = math.sin(beta), math.cos(beta)
    n = np.array([sb, 0.0, cb])                            # γ axis, R_y(β) ẑ
    h = c @ np.array([P[L1], P[EY1], P[EZ1]])              # upper c.g. from J
    rho = np.array([P[L30] + y[S] + h[0], y[CY] + h[1] - P[EY2], y[CZ] + h[2] - P[EZ2]])
    wrel = np.array([dg * n[0], db, dg * n[2]])
    hd = np.cross(wrel, h)
    rd = np.array([y[DS], y[DCY], y[DCZ]]) + hd             # ρ̇ relative to the lower stage
    v1 = v2 + np.cross(w2, rho) + rd
    w1 = w2 + wrel
    ndot = db * np.cross(np.array([0.0, 1.0, 0.0]), n)
    ba1 = np.cross(w2, rd) + dg * np.cross(ndot, h) + np.cross(wrel, hd) + np.cross(w2, v1)
    bal1 = dg * ndot + np.cross(w2, wrel)
    ba2 = np.cross(w2, v2)
    _upper_inertia(wk, P)
    i1 = wk[CW_I1:CW_I1 + 9].copy().reshape((3, 3))
    i2 = np.array([[P[IXX2], -P[IXY2], -P[IXZ2]], [-P[IXY2], P[IYY2], -P[IYZ2]],
                   [-P[IXZ2], -P[IYZ2], P[IZZ2]]])
    g1 = i1 @ bal1 + np.cross(w1, i1 @ w1)
    g2 = np.cross(w2, i2 @ w2)
    jv = np.zeros((3, 8))
    jw = np.zeros((3, 8))
    for a in range(3):
        e = np.zeros(3)
        e[a] = 1.0
        jv[:, a] = np.cross(e, rho)
        jw[a, a] = 1.0
        jv[a, 3 + a] = 1.0
    jv[:, 6] = np.cross(np.array([0.0, 1.0, 0.0]), h)
    jv[:, 7] = np.cross(n, h)
    jw[1, 6] = 1.0
    jw[:, 7] = n
    M = m12 * (jv.T @ jv) + jw.T @ i1 @ jw
    M[0:3, 0:3] += i2
    R = -m12 * (jv.T @ (ba1 - ba2)) - jw.T @ g1
    R[0:3] -= g2
    Q = np.zeros(8)
    _shoes(y, phase, P, wk, Q, n[0], n[2], wrel[0], wrel[1], wrel[2])
    ftot = np.zeros(3)
    if P[SEP_ON] != 0.0:                                  # issue 16: springs and thrust
        rail_forces(t, wk, CW_C, rho[0], rho[1], rho[2], h[0], h[1], h[2], n[0], n[2],
                    y[S], m1, mt, P, wk[CW_SEP:])
        o = CW_SEP
        for a in range(4):                                # ω2, ṡ (momentum eliminated)
            Q[a] += wk[o + 3 + a]
        Q[4] += wk[o + 10] - share * wk[o + 1]            # ċy, ċz: ŷ, ẑ on the upper stage
        Q[5] += wk[o + 11] - share * wk[o + 2]
        Q[6] += wk[o + 7]
        Q[7] += wk[o + 8]
        ftot[0], ftot[1], ftot[2] = wk[o], wk[o + 1], wk[o + 2]
    rdot = _cholesky_solve(M, R + Q)
    v2dot = (-(m1 * ba1 + m2 * ba2) - m1 * (jv @ rdot) + ftot) / mt
    for i in range(3):
        wk[CW_UDOT + i] = v2dot[i]
        wk[CW_RHO + i], wk[CW_V1 + i], wk[CW_W1 + i] = rho[i], v1[i], w1[i]
    for a in range(8):
        wk[CW_UDOT + 3 + a] = rdot[a]


@njit
def compliant_deriv(t, y, phase, P, dy):
    """Fills ``dy`` with the derivatives of the compliant state (phase 1 or 2)."""
    wk = np.empty(CW_SIZE)
    compliant_kane(t, y, phase, P, wk)
    a, b, c, d = y[0], y[1], y[2], y[3]
    x, yy, z = y[7], y[8], y[9]
    dy[0] = 0.5 * (-b * x - c * yy - d * z)           # q̇ = ½ q ⊗ (0, ω)
    dy[1] = 0.5 * (a * x + c * z - d * yy)
    dy[2] = 0.5 * (a * yy - b * z + d * x)
    dy[3] = 0.5 * (a * z + b * yy - c * x)
    for i in range(6):
        dy[4 + i] = wk[CW_UDOT + i]
    dy[S], dy[DS] = y[DS], wk[CW_UDOT + 6]
    dy[CY], dy[CZ], dy[BETA], dy[GAMMA] = y[DCY], y[DCZ], y[DBETA], y[DGAMMA]
    for i in range(4):
        dy[DCY + i] = wk[CW_UDOT + 7 + i]
    cc = CW_C                                          # p1 = x1 · ω1
    dy[ROLL] = wk[cc] * wk[CW_W1] + wk[cc + 3] * wk[CW_W1 + 1] + wk[cc + 6] * wk[CW_W1 + 2]
    dy[WORK] = wk[CW_POWER]
    dy[MODE_REAR], dy[MODE_FRONT], dy[IMPACTS] = 0.0, 0.0, 0.0


@njit
def compliant_rhs(y, phase, P, t=0.0):
    """Derivatives of the compliant state (new array)."""
    dy = np.empty(COMPLIANT_SIZE)
    compliant_deriv(t, y, phase, P, dy)
    return dy


@njit
def _shoe_offset(y, shoe, P):
    """(c, ċ) of a shoe, lower axes: the rear shoe point J, or J + spacing x1."""
    if shoe == 0:
        return y[CY], y[CZ], y[DCY], y[DCZ]
    sb, cb, sg, cg = math.sin(y[BETA]), math.cos(y[BETA]), math.sin(y[GAMMA]), math.cos(y[GAMMA])
    sp = P[SPACING]
    dx, dy, dz = sp * cb * cg, sp * sg, -sp * sb * cg
    db, dg = y[DBETA], y[DGAMMA]
    w = cross3(dg * sb, db, dg * cb, dx, dy, dz)
    return y[CY] + dy, y[CZ] + dz, y[DCY] + w[1], y[DCZ] + w[2]


@njit
def switch_value(t, y, shoe, P):
    """A shoe's switching function, signed by its mode: > 0 while the mode holds (on:
    the clipped law pushes; off: it does not), falling through 0 where the mode flips."""
    cy, cz, dcy, dcz = _shoe_offset(y, shoe, P)
    g = contact_switch(cy, cz, dcy, dcz, P[SHOE_DELTA], P[SHOE_K], shoe_damping(P))
    return y[MODE_REAR if shoe == 0 else MODE_FRONT] * g


@njit
def is_impact(t, y, shoe, P):
    """At a shoe's switch from off to on: whether it is an upward crossing of |c| = δ (an
    impact), not the clip's zero of a shoe still pressed beyond its play."""
    cy, cz, dcy, dcz = _shoe_offset(y, shoe, P)
    k, delta, c_d = P[SHOE_K], P[SHOE_DELTA], shoe_damping(P)
    pen = penetration(cy, cz, delta)
    f = k * pen + c_d * ((cy * dcy + cz * dcz) / (pen + delta) if pen + delta > 0.0 else 0.0)
    return abs(k * pen) <= abs(f)


@njit
def front_station_gap(t, y, P):
    """Front shoe's station (P − O2)·x̂2 less the rail end l40 + phase1_travel, ft (rising)."""
    sp = P[SPACING]
    return y[S] + sp * math.cos(y[BETA]) * math.cos(y[GAMMA]) - sp - P[TRAVEL]


@njit
def rear_station_gap(t, y, P):
    """Rear shoe's station less the rail end l40 + phase1_travel, ft (rising)."""
    return y[S] - (P[TRAVEL] + P[SPACING])


@njit
def preload_state(P, y, fr_y, fr_z, ff_y, ff_z, front_on):
    """t = 0 of the compliant phases: each shoe pressed through its play, carrying the
    rigid model's force F at t = 0, c = −(F/|F|)(δ + |F|/k) (a shoe with F = 0 centred).

    The upper stage is tilted (β, γ: pitch and yaw, no roll; none without the front shoe)
    so that both shoe points sit at their offsets, exactly, and moved in the lower stage's
    y-z plane so that its c.g. keeps its station (s = l1 − h_x); it co-rotates with the
    lower stage (ω_rel = 0, ċ = 0, ṡ = Δẋ0) and the system c.g. moves as in the rigid
    model's :func:`.exact.initial_state`.
    """
    k, delta, sp = P[SHOE_K], P[SHOE_DELTA], P[SPACING]
    cr = _preload_offset(fr_y, fr_z, k, delta)
    cf = _preload_offset(ff_y, ff_z, k, delta) if front_on else cr
    for i in range(COMPLIANT_SIZE):
        y[i] = 0.0
    y[0] = 1.0
    gamma = math.asin((cf[0] - cr[0]) / sp)             # x1 = (cβ cγ, sγ, −sβ cγ)
    beta = math.asin(-(cf[1] - cr[1]) / (sp * math.cos(gamma)))
    y[CY], y[CZ], y[BETA], y[GAMMA] = cr[0], cr[1], beta, gamma
    sb, cb, sg, cg = math.sin(beta), math.cos(beta), math.sin(gamma), math.cos(gamma)
    hx = P[L1] * cb * cg - P[EY1] * cb * sg + P[EZ1] * sb
    hy = P[L1] * sg + P[EY1] * cg
    hz = -P[L1] * sb * cg + P[EY1] * sb * sg + P[EZ1] * cb
    y[S] = P[L1] - hx
    rx, ry, rz = P[L30] + y[S] + hx, cr[0] + hy - P[EY2], cr[1] + hz - P[EZ2]
    share = P[M1] / (P[M1] + P[M2])
    p, q, r = P[P0], P[Q0], P[R0]
    y[4] = P[U1] - P[DX0] - share * (q * rz - r * ry)
    y[5] = -share * (r * rx - p * rz)
    y[6] = -share * (p * ry - q * rx)
    y[7], y[8], y[9] = p, q, r
    y[DS] = P[DX0]
    y[MODE_REAR] = ON if fr_y != 0.0 or fr_z != 0.0 else OFF
    y[MODE_FRONT] = ON if front_on and (ff_y != 0.0 or ff_z != 0.0) else OFF


@njit
def _preload_offset(fy, fz, k, delta):
    f = math.sqrt(fy * fy + fz * fz)
    if f == 0.0:
        return 0.0, 0.0
    d = delta + f / k
    return -fy / f * d, -fz / f * d


@njit
def compliant_to_free(t, y, P, z):
    """Rear-shoe release: each stage keeps its position, attitude and velocity; fills the
    free-flight state ``z`` (:data:`.exact_free.FREE_SIZE`), as the rigid hand-off."""
    wk = np.empty(CW_SIZE)
    compliant_kane(t, y, 2, P, wk)
    cb, sb = math.cos(0.5 * y[BETA]), math.sin(0.5 * y[BETA])
    cg, sg = math.cos(0.5 * y[GAMMA]), math.sin(0.5 * y[GAMMA])
    r0, r1, r2, r3 = cb * cg, sb * sg, sb * cg, cb * sg
    a, b, c, d = y[0], y[1], y[2], y[3]
    z[0] = a * r0 - b * r1 - c * r2 - d * r3
    z[1] = a * r1 + b * r0 + c * r3 - d * r2
    z[2] = a * r2 - b * r3 + c * r0 + d * r1
    z[3] = a * r3 + b * r2 - c * r1 + d * r0
    cc = CW_C
    for i in range(3):                                  # v1, ω1 in upper axes: C_relᵀ (.)
        z[4 + i] = (wk[cc + i] * wk[CW_V1] + wk[cc + 3 + i] * wk[CW_V1 + 1]
                    + wk[cc + 6 + i] * wk[CW_V1 + 2])
        z[7 + i] = (wk[cc + i] * wk[CW_W1] + wk[cc + 3 + i] * wk[CW_W1 + 1]
                    + wk[cc + 6 + i] * wk[CW_W1 + 2])
    for i in range(10):
        z[10 + i] = y[i]
    rho = rotate(y, 0, wk[CW_RHO], wk[CW_RHO + 1], wk[CW_RHO + 2])
    z[20], z[21], z[22] = rho[0], rho[1], rho[2]
    z[23], z[24] = y[ROLL], y[WORK]
