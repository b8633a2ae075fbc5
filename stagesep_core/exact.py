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

from ._jit import njit

__all__ = ["ExactModel"]

# Parameter vector of the jitted kernels.
(PM1, PM2, PIXX1, PIYY1, PIXX2, PIYY2, PIXZ2, PL1, PL2, PL30, PSPACING, PTRAVEL, PMU) = range(13)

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
    return np.array([[prm[PIXX2], 0.0, -prm[PIXZ2]], [0.0, prm[PIYY2], 0.0],
                     [-prm[PIXZ2], 0.0, prm[PIYY2]]])


@njit
def _kinematics(v2, w2, s, ds, beta, gamma, db, dg, prm):
    """Partial velocities (3×9), velocities and bias accelerations, lower-stage axes.

    Generalized speeds u = [v2, ω2, ṡ, β̇, γ̇].  Upper c.g. ρ = (l30 + s) x̂ + h,
    h = l1 C_rel x̂; v1 = v2 + ω2 × ρ + ṡ x̂ + ω_rel × h, ω_rel = β̇ ŷ + γ̇ n.
    Accelerations: a = J u̇ + b (absolute, in the rotating lower-stage axes).
    """
    ex = np.array([1.0, 0.0, 0.0])
    ey = np.array([0.0, 1.0, 0.0])
    c, n = cardan(beta, gamma)
    x1 = c[:, 0].copy()
    h = prm[PL1] * x1
    rho = (prm[PL30] + s) * ex + h
    w_rel = db * ey + dg * n
    jv1 = np.zeros((3, 9))
    jw1 = np.zeros((3, 9))
    for i in range(3):
        jv1[i, i] = 1.0
        jw1[i, 3 + i] = 1.0
    jv1[0, 4], jv1[0, 5] = rho[2], -rho[1]        # −[ρ×]
    jv1[1, 3], jv1[1, 5] = -rho[2], rho[0]
    jv1[2, 3], jv1[2, 4] = rho[1], -rho[0]
    jv1[:, 6] = ex
    jv1[:, 7] = _cross(ey, h)
    jv1[:, 8] = _cross(n, h)
    jw1[:, 7] = ey
    jw1[:, 8] = n
    hdot = _cross(w_rel, h)
    rhodot = ds * ex + hdot
    ndot = db * _cross(ey, n)
    v1 = v2 + _cross(w2, rho) + rhodot
    w1 = w2 + w_rel
    b_a1 = (_cross(w2, rhodot) + db * _cross(ey, hdot)
            + dg * (_cross(ndot, h) + _cross(n, hdot)) + _cross(w2, v1))
    b_al1 = dg * ndot + _cross(w2, w_rel)
    b_a2 = _cross(w2, v2)
    i1 = prm[PIYY1] * np.eye(3) + (prm[PIXX1] - prm[PIYY1]) * np.outer(x1, x1)
    return c, rho, v1, w1, jv1, jw1, b_a1, b_al1, b_a2, i1


@njit
def _shoe_forces(force, moment, phase, prm):
    """(f1, f2, g1, g2): z and y rail-normal forces on the rear/front shoes, lb."""
    if phase == 2:
        return np.array([force[2], 0.0, force[1], 0.0])
    l1, l2 = prm[PL1], prm[PL2]
    f1 = (moment[1] - l2 * force[2]) / (l1 - l2)     # Eq. (9): M = f1 l1 + f2 l2
    g1 = (-moment[2] - l2 * force[1]) / (l1 - l2)    # Eq. (17): N = −g1 l1 − g2 l2
    return np.array([f1, force[2] - f1, g1, force[1] - g1])


@njit
def _solve(y, phase, prm):
    """Kane's equations at state ``y``: u̇, shoe forces, friction and kinematics.

    Σ_i J_viᵀ m_i a_i + J_ωiᵀ (I_i α_i + ω_i × I_i ω_i) = Q, Q only in ṡ:
    Q_s = −μ sgn(ṡ) Σ(|f| + |g|) (Eq. 26), with the shoe forces themselves
    linear in u̇; the scalar equation is solved exactly for its sign pattern.
    """
    v2, w2, s, ds = y[4:7].copy(), y[7:10].copy(), y[10], y[11]
    if phase == 1:
        n = 7
        beta = gamma = db = dg = 0.0
    else:
        n = 9
        beta, gamma, db, dg = y[12], y[13], y[14], y[15]
    c, rho, v1, w1, jv1, jw1, b_a1, b_al1, b_a2, i1 = _kinematics(
        v2, w2, s, ds, beta, gamma, db, dg, prm)
    i2 = _inertia2(prm)
    m1, m2 = prm[PM1], prm[PM2]
    jv = jv1[:, :n].copy()
    jw = jw1[:, :n].copy()
    mm = m1 * (jv.T @ jv) + jw.T @ (i1 @ jw)
    for i in range(3):
        mm[i, i] += m2
        for j in range(3):
            mm[3 + i, 3 + j] += i2[i, j]
    g1 = i1 @ b_al1 + _cross(w1, i1 @ w1)
    g2 = _cross(w2, i2 @ w2)
    rhs = -(m1 * (jv.T @ b_a1) + jw.T @ g1)
    rhs[0:3] -= m2 * b_a2
    rhs[3:6] -= g2
    b = np.zeros((n, 2))
    b[:, 0] = rhs
    b[6, 1] = 1.0
    sol = np.linalg.solve(mm, b)
    udot0 = sol[:, 0].copy()
    w = sol[:, 1].copy()
    # Upper-stage wrench: force m1 a1, moment I1 α1 + ω1 × I1 ω1 about its c.g.
    a1 = jv @ udot0 + b_a1
    al1 = jw @ udot0 + b_al1
    shoe0 = _shoe_forces(m1 * a1, i1 @ al1 + _cross(w1, i1 @ w1), phase, prm)
    dshoe = _shoe_forces(m1 * (jv @ w), i1 @ (jw @ w), phase, prm)
    q_s = 0.0
    mu = prm[PMU]
    if mu > 0.0:
        sigma = 1.0 if ds >= 0.0 else -1.0
        # Fixed point (contraction μ Σ|dN| ≪ 1), then the exact solution
        # for the sign pattern it lands on.
        for _ in range(3):
            q_s = -mu * sigma * np.abs(shoe0 + q_s * dshoe).sum()
        sg = np.sign(shoe0 + q_s * dshoe)
        q_s = -mu * sigma * (sg @ shoe0) / (1.0 + mu * sigma * (sg @ dshoe))
    udot = udot0 + q_s * w
    shoe = shoe0 + q_s * dshoe
    return udot, shoe, abs(q_s), c, rho, v1, w1, i1


@njit
def _shared_derivatives(y, udot, size):
    """Derivatives common to phases 1 and 2: attitude, [v2, ω2], s and ṡ."""
    dy = np.empty(size)
    dy[0:4] = quat_rate(y[0:4], y[7:10])
    dy[4:10] = udot[0:6]
    dy[10] = y[11]
    dy[11] = udot[6]
    return dy


@njit
def phase1_rhs(y, prm):
    """All shoes on the rails: derivatives of the phase-1 state."""
    udot, shoe, tau, c, rho, v1, w1, i1 = _solve(y, 1, prm)
    dy = _shared_derivatives(y, udot, PHASE1_SIZE)
    dy[12] = y[7]                       # roll: ∫p dt
    dy[13] = tau * abs(y[11])           # friction work
    return dy


@njit
def phase2_rhs(y, prm):
    """Rear shoes only: derivatives of the phase-2 state."""
    udot, shoe, tau, c, rho, v1, w1, i1 = _solve(y, 2, prm)
    dy = _shared_derivatives(y, udot, PHASE2_SIZE)
    dy[12], dy[13] = y[14], y[15]
    dy[14], dy[15] = udot[7], udot[8]
    dy[16] = c[0, 0] * w1[0] + c[1, 0] * w1[1] + c[2, 0] * w1[2]   # p1 = x1 · ω1
    dy[17] = tau * abs(y[11])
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
            dz[7:10] = _torque_free_rates(w, prm[PIXX1], prm[PIYY1], 0.0)
        else:
            dz[17:20] = _torque_free_rates(w, prm[PIXX2], prm[PIYY2], prm[PIXZ2])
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
    m1, m2 = prm[PM1], prm[PM2]
    for j in range(n):
        y = Y[:, j].copy()
        if phase == 3:
            c1, c2 = quat_to_matrix(y[0:4]), quat_to_matrix(y[10:14])
            w1b, w2b = y[7:10], y[17:20]
            v1i, v2i = c1 @ y[4:7], c2 @ y[14:17]
            w1i, w2i = c1 @ w1b, c2 @ w2b
            i1i = c1 @ np.diag(np.array([prm[PIXX1], prm[PIYY1], prm[PIYY1]])) @ c1.T
            e, h = _energy_h(v1i, w1i, i1i, v2i, w2i, c2 @ i2 @ c2.T, y[20:23].copy(), m1, m2)
            # Rear-shoe station along, and speed relative to, the lower stage's axis.
            arm = c1 @ (prm[PL1] * ex)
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
        rail_v = v2 + _cross(w2, (prm[PL30] + s) * ex) + ds * ex
        shoe_v = v1 + _cross(w1, -prm[PL1] * c[:, 0].copy())
        resid = max(abs(shoe_v[1] - rail_v[1]), abs(shoe_v[2] - rail_v[2]))
        if phase == 1:
            rail_v = v2 + _cross(w2, (prm[PL30] + prm[PSPACING] + s) * ex) + ds * ex
            shoe_v = v1 + _cross(w1, -prm[PL2] * c[:, 0].copy())
            resid = max(resid, max(abs(shoe_v[1] - rail_v[1]), abs(shoe_v[2] - rail_v[2])))
            rel, roll, work = 0.0, y[12], y[13]
        else:
            rel, roll, work = math.acos(min(1.0, c[0, 0])), y[16], y[17]
        out[0:3, j] = w1b
        out[3:6, j] = w2
        out[6:10, j] = shoe
        out[10, j], out[11, j], out[12, j] = tau, ds, prm[PL30] + s
        out[13, j], out[14, j], out[15, j], out[16, j] = rel, roll, e, work
        out[17:20, j] = c2 @ h
        out[20, j] = resid
    return out


class ExactModel:
    """Right-hand sides, hand-offs, events and outputs of the exact model for one vehicle."""

    def __init__(self, vehicle):
        up, lo, g, c = vehicle.upper, vehicle.lower, vehicle.guide, vehicle.conditions
        self.vehicle = vehicle
        self.prm = np.array([up.mass, lo.mass, up.ixx, up.iyy, lo.ixx, lo.iyy, lo.ixz,
                             g.l1, g.l2, g.l30, g.shoe_spacing, g.phase1_travel, c.mu])
        self.m1, self.m2, self.mt = up.mass, lo.mass, up.mass + lo.mass
        self.travel, self.spacing = g.phase1_travel, g.shoe_spacing

    def initial_state(self):
        """t = 0: one rigid body, axes aligned, body rates (p0, q0, r0).

        Δẋ0 is split between the stages by momentum conservation: the upper
        stage's c.g. moves forward at u1, the lower one's at u1 − Δẋ0, and the
        system c.g. has no lateral velocity.
        """
        c, g = self.vehicle.conditions, self.vehicle.guide
        w2 = np.array([c.spin, c.q0, c.r0])
        spin_lateral = np.cross(w2, [g.l1 + g.l30, 0.0, 0.0])   # ω × ρ, purely lateral
        y = np.zeros(PHASE1_SIZE)
        y[Q2] = [1.0, 0.0, 0.0, 0.0]
        y[V2] = -(self.m1 / self.mt) * spin_lateral
        y[4] = c.u1 - c.dx0
        y[W2] = w2
        y[DS] = c.dx0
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
        """Front-shoe release: the joint opens with zero relative angle and rate."""
        z = np.zeros(PHASE2_SIZE)
        z[:12] = y[:12]
        z[ROLL2], z[WORK2] = y[ROLL1], y[WORK1]
        return z

    def phase2_to_free(self, y):
        """Rear-shoe release: each stage keeps its position, attitude and velocity."""
        c, rho, v1, w1 = _kinematics(y[V2], y[W2], y[S], y[DS], y[BETA], y[GAMMA],
                                     y[DBETA], y[DGAMMA], self.prm)[:4]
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
        return y[S] - self.travel

    def rear_release(self, t, y):
        """Phase-2 event: rear shoes reach the rail end, s − (travel + spacing) (rising)."""
        return y[S] - (self.travel + self.spacing)

    def stall(self, t, y):
        """Event: the sliding stops (binding), Δẋ = 0 (falling)."""
        return y[DS]

    # ---------------------------------------------------------------- outputs
    def outputs(self, Y, phase):
        """Histories at the samples (columns) of ``Y``: dict of arrays.

        ``angular_momentum`` is about the system c.g. in inertial axes, shape (n, 3).
        """
        out = _outputs(np.ascontiguousarray(Y, dtype=float), phase, self.prm)
        d = {name: out[i] for i, name in enumerate(OUT_NAMES)}
        d["angular_momentum"] = np.stack([d.pop("hx"), d.pop("hy"), d.pop("hz")], axis=1)
        return d
