"""The ``exact`` model's free flight and geometry kernels (split from :mod:`.exact`).

Free flight: each stage a rigid body (Eqs. 1-2), torque-free or, with a separation system
(issue 16), carrying its springs' and thrust's forces and moments; the aft end's station and
excursion (clearance); the vehicle's and the upper stage's angular momenta at t = 0
(pointing); the free-flight window's event (aft-end exit or recontact).  Units slug, ft, s,
lb, rad.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from .params import (AFT_END, AFT_RADIUS, DX0, EY1, EY2, EZ1, EZ2, FORWARD_END, IXX1, IXX2,
                     IXY1, IXY2, IXZ1, IXZ2, IYY1, IYY2, IYZ1, IYZ2, IZZ1, IZZ2, L1, L30,
                     LOWER_THRUST0, M1, M2, N_SPRINGS, P0, Q0, R0, SEP_ON, SPACING, THRUST,
                     THRUST_F, THRUST_T, TRAVEL, UPPER_THRUST0, HORIZON)
from .headline import WATCH_AFT_END, WATCH_CLEAN, WATCH_HORIZON, WATCH_RAILS  # noqa: F401
from .separation_forces import (free_forces, spring_end, spring_extension, springs_work,
                                thrust_direction, thrust_magnitude)

__all__ = ["cross3", "rotate", "rotate_t", "torque_free_rates", "inertia_solve", "free_forces",
           "free_deriv", "free_rhs", "initial_momentum", "upper_initial_momentum",
           "circle_max_distance", "aft_end_free",
           "aft_end_exit", "free_axial_speed", "point_axial_speed", "rear_gap", "forces_end",
           "closing_ahead", "springs_done", "watch_parts", "watch_end", "watch_outcome", "gap_and_speed",
           "spring_work_free", "WATCH_CLEAN", "WATCH_RAILS", "WATCH_AFT_END", "WATCH_HORIZON"]

#: Free-flight state: q1(4), v1(3), ω1(3), q2(4), v2(3), ω2(3), R1 − R2 (3), roll, work.
FREE_SIZE = 25
# How the recontact watch ended (watch_outcome): headline.WATCH_* (a clean separation, the
# gap closed at the rails, at the aft end, the horizon reached while the gap can still close)


@njit
def cross3(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit
def torque_free_rates(ixx, iyy, izz, ixy, ixz, iyz, p, q, r):
    """ω̇ = I⁻¹ (−ω × I ω) of a torque-free body, Eq. (2) with the full tensor
    I = [[ixx, −ixy, −ixz], [−ixy, iyy, −iyz], [−ixz, −iyz, izz]] (Cramer's rule)."""
    a, b, c = ixx, -ixy, -ixz
    d, e, f = iyy, -iyz, izz
    hx, hy, hz = a * p + b * q + c * r, b * p + d * q + e * r, c * p + e * q + f * r
    bx, by, bz = cross3(hx, hy, hz, p, q, r)          # −ω × Iω = (Iω) × ω
    # symmetric [[a, b, c], [b, d, e], [c, e, f]]: adjugate / determinant
    A00, A01, A02 = d * f - e * e, c * e - b * f, b * e - c * d
    A11, A12, A22 = a * f - c * c, b * c - a * e, a * d - b * b
    det = a * A00 + b * A01 + c * A02
    return ((A00 * bx + A01 * by + A02 * bz) / det, (A01 * bx + A11 * by + A12 * bz) / det,
            (A02 * bx + A12 * by + A22 * bz) / det)


@njit
def rotate(q, o, x, y, z):
    """C(q) (x, y, z), C the body-to-inertial matrix of the quaternion q[o:o+4] (normalized)."""
    w, a, b, c = q[o], q[o + 1], q[o + 2], q[o + 3]
    nrm = math.sqrt(w * w + a * a + b * b + c * c)
    w, a, b, c = w / nrm, a / nrm, b / nrm, c / nrm
    return ((1 - 2 * (b * b + c * c)) * x + 2 * (a * b - w * c) * y + 2 * (a * c + w * b) * z,
            2 * (a * b + w * c) * x + (1 - 2 * (a * a + c * c)) * y + 2 * (b * c - w * a) * z,
            2 * (a * c - w * b) * x + 2 * (b * c + w * a) * y + (1 - 2 * (a * a + b * b)) * z)


@njit
def rotate_t(q, o, x, y, z):
    """C(q)ᵀ (x, y, z): inertial components into body axes."""
    w, a, b, c = q[o], q[o + 1], q[o + 2], q[o + 3]
    nrm = math.sqrt(w * w + a * a + b * b + c * c)
    w, a, b, c = w / nrm, a / nrm, b / nrm, c / nrm
    return ((1 - 2 * (b * b + c * c)) * x + 2 * (a * b + w * c) * y + 2 * (a * c - w * b) * z,
            2 * (a * b - w * c) * x + (1 - 2 * (a * a + c * c)) * y + 2 * (b * c + w * a) * z,
            2 * (a * c + w * b) * x + 2 * (b * c - w * a) * y + (1 - 2 * (a * a + b * b)) * z)


@njit
def inertia_solve(ixx, iyy, izz, ixy, ixz, iyz, mx, my, mz):
    """I⁻¹ M for the tensor of :func:`torque_free_rates` (Cramer's rule)."""
    a, b, c = ixx, -ixy, -ixz
    d, e, f = iyy, -iyz, izz
    A00, A01, A02 = d * f - e * e, c * e - b * f, b * e - c * d
    A11, A12, A22 = a * f - c * c, b * c - a * e, a * d - b * b
    det = a * A00 + b * A01 + c * A02
    return ((A00 * mx + A01 * my + A02 * mz) / det, (A01 * mx + A11 * my + A12 * mz) / det,
            (A02 * mx + A12 * my + A22 * mz) / det)


@njit
def free_deriv(t, z, P, dz):
    """Free flight, torque-free rigid bodies (Eqs. 1-2 applied to each stage): fills ``dz``.
    With a separation system (issue 16) each stage carries its forces and moments
    (:func:`free_forces`): v̇ = −ω × v + F/m, I ω̇ = −ω × I ω + M."""
    if P[SEP_ON] != 0.0:
        fo = np.empty(20)
        free_forces(t, z, P, fo)
        _free_deriv_plain(z, P, dz)
        for k in range(2):
            o, f, m = 10 * k, 6 * k, (P[M1] if k == 0 else P[M2])
            dz[o + 4] += fo[f] / m
            dz[o + 5] += fo[f + 1] / m
            dz[o + 6] += fo[f + 2] / m
            if k == 0:
                w = inertia_solve(P[IXX1], P[IYY1], P[IZZ1], P[IXY1], P[IXZ1], P[IYZ1],
                                   fo[f + 3], fo[f + 4], fo[f + 5])
            else:
                w = inertia_solve(P[IXX2], P[IYY2], P[IZZ2], P[IXY2], P[IXZ2], P[IYZ2],
                                   fo[f + 3], fo[f + 4], fo[f + 5])
            dz[o + 7] += w[0]
            dz[o + 8] += w[1]
            dz[o + 9] += w[2]
        return
    _free_deriv_plain(z, P, dz)


@njit
def _free_deriv_plain(z, P, dz):
    """Torque-free part of :func:`free_deriv`."""
    for k in range(2):
        o = 10 * k
        x, yy, zz = z[o + 7], z[o + 8], z[o + 9]
        a, b, c, d = z[o], z[o + 1], z[o + 2], z[o + 3]
        dz[o] = 0.5 * (-b * x - c * yy - d * zz)        # q̇ = ½ q ⊗ (0, ω)
        dz[o + 1] = 0.5 * (a * x + c * zz - d * yy)
        dz[o + 2] = 0.5 * (a * yy - b * zz + d * x)
        dz[o + 3] = 0.5 * (a * zz + b * yy - c * x)
        vx, vy, vz = cross3(x, yy, zz, z[o + 4], z[o + 5], z[o + 6])
        dz[o + 4], dz[o + 5], dz[o + 6] = -vx, -vy, -vz   # Eq. (1), no force
        if k == 0:
            w = torque_free_rates(P[IXX1], P[IYY1], P[IZZ1], P[IXY1], P[IXZ1], P[IYZ1], x, yy, zz)
        else:
            w = torque_free_rates(P[IXX2], P[IYY2], P[IZZ2], P[IXY2], P[IXZ2], P[IYZ2], x, yy, zz)
        dz[o + 7], dz[o + 8], dz[o + 9] = w[0], w[1], w[2]
    u = rotate(z, 0, z[4], z[5], z[6])
    v = rotate(z, 10, z[14], z[15], z[16])
    dz[20], dz[21], dz[22] = u[0] - v[0], u[1] - v[1], u[2] - v[2]
    dz[23] = z[7]
    dz[24] = 0.0


@njit
def free_rhs(z, prm, t=0.0):
    """Free flight: derivatives of the free-flight state (new array)."""
    dz = np.empty(FREE_SIZE)
    free_deriv(t, z, prm, dz)
    return dz


@njit
def initial_momentum(P):
    """Angular momentum of the whole vehicle about the system c.g. at t = 0, inertial axes
    (= the lower-stage axes at t = 0), slug ft²/s: (I1 + I2) ω0 + m12 ρ0 × (ω0 × ρ0 + Δẋ0 x̂)."""
    p, q, r = P[P0], P[Q0], P[R0]
    rx, ry, rz = P[L30] + P[L1], P[EY1] - P[EY2], P[EZ1] - P[EZ2]
    m12 = P[M1] * P[M2] / (P[M1] + P[M2])
    wr = cross3(p, q, r, rx, ry, rz)
    hr = cross3(rx, ry, rz, wr[0] + P[DX0], wr[1], wr[2])
    ixx, iyy, izz = P[IXX1] + P[IXX2], P[IYY1] + P[IYY2], P[IZZ1] + P[IZZ2]
    ixy, ixz, iyz = P[IXY1] + P[IXY2], P[IXZ1] + P[IXZ2], P[IYZ1] + P[IYZ2]
    return (ixx * p - ixy * q - ixz * r + m12 * hr[0], -ixy * p + iyy * q - iyz * r + m12 * hr[1],
            -ixz * p - iyz * q + izz * r + m12 * hr[2])


@njit
def upper_initial_momentum(P):
    """The upper stage's angular momentum about its own c.g. at t = 0, inertial axes (= both
    stages' axes at t = 0), slug ft²/s: I1 ω0 with the full tensor (Eq. 2 convention).

    Released at t = 0 with no guidance the upper stage is a free rigid body, so this is its
    H1 ever after (torque-free: constant in inertial axes): the pointing it inherits.
    """
    p, q, r = P[P0], P[Q0], P[R0]
    return (P[IXX1] * p - P[IXY1] * q - P[IXZ1] * r, -P[IXY1] * p + P[IYY1] * q - P[IYZ1] * r,
            -P[IXZ1] * p - P[IYZ1] * q + P[IZZ1] * r)


@njit
def circle_max_distance(cy, cz, yy, yz, zy, zz, a):
    """Largest distance from the lower stage's geometric axis of the circle c + a (cos φ y1
    + sin φ z1), ft: c the aft-end centre from that axis, y1, z1 the upper stage's y, z axes
    (their lateral components in lower axes).  f(φ) = |·|² is a trigonometric polynomial
    of degree 2: the best of 8 samples, then Newton's method on f'(φ) = 0."""
    A, B = cy * yy + cz * yz, cy * zy + cz * zz
    YY, ZZ, YZ = yy * yy + yz * yz, zy * zy + zz * zz, yy * zy + yz * zz
    cc = cy * cy + cz * cz
    best, phi = -1.0, 0.0
    for k in range(8):
        ph = 0.25 * math.pi * k
        cs, sn = math.cos(ph), math.sin(ph)
        f = cc + 2.0 * a * (A * cs + B * sn) + a * a * (YY * cs * cs + ZZ * sn * sn + 2.0 * YZ * cs * sn)
        if f > best:
            best, phi = f, ph
    for _ in range(8):
        cs, sn = math.cos(phi), math.sin(phi)
        d1 = 2.0 * a * (B * cs - A * sn) + a * a * (2.0 * (ZZ - YY) * sn * cs + 2.0 * YZ * (cs * cs - sn * sn))
        d2 = (-2.0 * a * (A * cs + B * sn)
              + a * a * (2.0 * (ZZ - YY) * (cs * cs - sn * sn) - 8.0 * YZ * sn * cs))
        if not d2 < 0.0:
            break
        phi -= d1 / d2
        cs, sn = math.cos(phi), math.sin(phi)
        f = cc + 2.0 * a * (A * cs + B * sn) + a * a * (YY * cs * cs + ZZ * sn * sn + 2.0 * YZ * cs * sn)
        if f > best:
            best = f
        if abs(d1 / d2) < 1e-13:
            break
    return math.sqrt(max(best, 0.0))


@njit
def aft_end_free(z, P):
    """(axial station, radial excursion, circle's largest distance) of the aft end in free
    flight, from the free-flight state; ft, relative to the lower stage's geometric axis."""
    ae = P[AFT_END]
    u = rotate(z, 0, -ae, -P[EY1], -P[EZ1])          # aft-end centre from the upper c.g.
    d = rotate_t(z, 10, z[20] + u[0], z[21] + u[1], z[22] + u[2])
    cy, cz = d[1] + P[EY2], d[2] + P[EZ2]             # from the lower geometric axis
    y1 = rotate(z, 0, 0.0, 1.0, 0.0)
    z1 = rotate(z, 0, 0.0, 0.0, 1.0)
    y1 = rotate_t(z, 10, y1[0], y1[1], y1[2])
    z1 = rotate_t(z, 10, z1[0], z1[1], z1[2])
    far = circle_max_distance(cy, cz, y1[1], y1[2], z1[1], z1[2], P[AFT_RADIUS])
    return d[0], math.sqrt(cy * cy + cz * cz), far


@njit
def aft_end_exit(t, z, P):
    """Free-flight event: the aft-end centre passes the lower stage's forward end (rising);
    +1 (already there: the phase is empty) when no clearance geometry is given."""
    if not P[FORWARD_END] == P[FORWARD_END]:
        return 1.0
    return aft_end_free(z, P)[0] - P[FORWARD_END]


@njit
def point_axial_speed(z, P, ax, ay, az):
    """Speed along x̂2, relative to the lower stage, of the upper-stage point −(ax, ay, az)
    from the upper c.g. (upper axes) in free flight, ft/s."""
    arm = rotate(z, 0, ax, ay, az)
    w1 = rotate(z, 0, z[7], z[8], z[9])
    v1 = rotate(z, 0, z[4], z[5], z[6])
    v2 = rotate(z, 10, z[14], z[15], z[16])
    c = cross3(w1[0], w1[1], w1[2], arm[0], arm[1], arm[2])
    dv = rotate_t(z, 10, v1[0] - c[0] - v2[0], v1[1] - c[1] - v2[1], v1[2] - c[2] - v2[2])
    d = rotate_t(z, 10, z[20] - arm[0], z[21] - arm[1], z[22] - arm[2])
    return dv[0] - (z[18] * d[2] - z[19] * d[1])         # − (ω2 × d)_x, lower axes


@njit
def free_axial_speed(z, P):
    """Rear-shoe point's speed along x̂2 relative to the lower stage in free flight, ft/s
    (ṡ's continuation: negative = the stages close again)."""
    return point_axial_speed(z, P, P[L1], P[EY1], P[EZ1])


@njit
def rear_gap(z, P):
    """The rear shoe's station along x̂2 from the lower c.g. less the rail end's (l30 +
    phase-1 travel + shoe spacing): 0 at rear release, back to 0 when the stages close, ft."""
    arm = rotate(z, 0, P[L1], P[EY1], P[EZ1])
    d = rotate_t(z, 10, z[20] - arm[0], z[21] - arm[1], z[22] - arm[2])
    return d[0] - (P[L30] + P[TRAVEL] + P[SPACING])


@njit
def forces_end(t, z, P):
    """≥ 0 once every separation force that can close the gap has ended (springs past
    their stroke, thrust tables past their last point; an upper-stage table with no
    negative force only opens it), rising; +1 if none is given."""
    g = math.inf
    fo = np.empty(20)
    if P[N_SPRINGS] > 0.0:
        free_forces(t, z, P, fo)
        for k in range(int(P[N_SPRINGS])):
            g = min(g, spring_extension(P, k, fo[12 + k]) - spring_end(P, k))
    for base in (LOWER_THRUST0, UPPER_THRUST0):
        n = int(P[base + THRUST.n])
        pushes = base == UPPER_THRUST0 and P[base + THRUST.level] >= 0.0
        for j in range(n):            # an upper stage's forward thrust only opens the gap
            pushes = pushes and P[base + THRUST_F + j] >= 0.0
        if n > 0 and not pushes:
            g = min(g, t - P[base + THRUST.time_shift] - P[base + THRUST_T + n - 1])
    return 1.0 if g == math.inf else g


@njit
def _thrust_closing(P, t):
    """The tables' closing relative acceleration at t: the lower stage's axial thrust per
    unit mass less the upper stage's, ft/s² (> 0 pushes the stages together)."""
    lo = thrust_magnitude(P, LOWER_THRUST0, t) * thrust_direction(P, LOWER_THRUST0)[0]
    up = thrust_magnitude(P, UPPER_THRUST0, t) * thrust_direction(P, UPPER_THRUST0)[0]
    return lo / P[M2] - up / P[M1]


@njit
def closing_ahead(t, P):
    """The largest closing relative acceleration the thrust tables give from t on, ft/s²:
    at t and at each later knot (linear between knots, 0 after the last); ≤ 0 when nothing
    left pushes the stages together."""
    worst = _thrust_closing(P, t)
    for base in (LOWER_THRUST0, UPPER_THRUST0):
        for j in range(int(P[base + THRUST.n])):
            tk = P[base + THRUST_T + j] + P[base + THRUST.time_shift]
            if tk > t:
                worst = max(worst, _thrust_closing(P, tk))
    return worst


@njit
def springs_done(t, z, P):
    """min over springs of (extension − end of stroke): ≥ 0 once every spring has ended
    (+1 without springs), ft."""
    g = 1.0
    if P[N_SPRINGS] > 0.0:
        fo = np.empty(20)
        free_forces(t, z, P, fo)
        g = math.inf
        for k in range(int(P[N_SPRINGS])):
            g = min(g, spring_extension(P, k, fo[12 + k]) - spring_end(P, k))
    return g


@njit
def watch_parts(t, z, P, exited):
    """The recontact watch's end conditions (each ≥ 0 when it holds): the gap closed at the
    rails (the rear shoe back at the rail end, closing), at the aft end (back inside the
    lower stage's forward end after it left it: ``exited``), a clean separation (every
    spring ended, the stages opening, no thrust left that pushes them together; with the
    clearance geometry also the aft end out), the horizon (``watch_horizon`` from t = 0)."""
    v = free_axial_speed(z, P)
    rails = min(-rear_gap(z, P), -v)
    aft = -math.inf
    clean = min(springs_done(t, z, P), v, -closing_ahead(t, P))
    if P[FORWARD_END] == P[FORWARD_END]:
        gap = aft_end_free(z, P)[0] - P[FORWARD_END]
        clean = min(clean, gap)
        if exited:
            aft = min(-gap, -point_axial_speed(z, P, P[AFT_END], P[EY1], P[EZ1]))
    return rails, aft, clean, t - P[HORIZON]


@njit
def watch_end(t, z, P, exited, stop_at_exit):
    """Free-flight event (rising).  Without a separation system: the aft-end exit
    (:func:`aft_end_exit`, as before).  With one: the recontact watch's end
    (:func:`watch_parts`); ``stop_at_exit`` also ends it at the aft-end exit (the one-case
    path's first leg: it goes on with ``exited``)."""
    if P[SEP_ON] == 0.0:
        return aft_end_exit(t, z, P)
    rails, aft, clean, horizon = watch_parts(t, z, P, exited)
    g = max(max(rails, aft), max(clean, horizon))
    if stop_at_exit and not exited and P[FORWARD_END] == P[FORWARD_END]:
        g = max(g, aft_end_free(z, P)[0] - P[FORWARD_END])
    return g


@njit
def watch_outcome(t, z, P, exited):
    """How the watch ended at (t, z): :data:`WATCH_RAILS`, :data:`WATCH_AFT_END`,
    :data:`WATCH_CLEAN` or :data:`WATCH_HORIZON` (the condition that holds best)."""
    rails, aft, clean, horizon = watch_parts(t, z, P, exited)
    best, code = rails, WATCH_RAILS
    if aft > best:
        best, code = aft, WATCH_AFT_END
    if clean > best:
        best, code = clean, WATCH_CLEAN
    if horizon > best:
        code = WATCH_HORIZON
    return code


@njit
def gap_and_speed(z, P):
    """The gap (rail end to rear shoe; with the clearance geometry the aft end to the lower
    stage's forward end), ft, and its rate (the point's axial speed), ft/s."""
    if P[FORWARD_END] == P[FORWARD_END]:
        return (aft_end_free(z, P)[0] - P[FORWARD_END],
                point_axial_speed(z, P, P[AFT_END], P[EY1], P[EZ1]))
    return rear_gap(z, P), free_axial_speed(z, P)


@njit
def spring_work_free(t, z, P):
    """Work the springs have done, from the free-flight state, ft lb."""
    if P[N_SPRINGS] == 0.0:
        return 0.0
    fo = np.empty(20)
    free_forces(t, z, P, fo)
    return springs_work(P, fo[12:])
