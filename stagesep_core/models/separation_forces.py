"""Separation forces (issue 16): springs (pushers) and the stages' thrust tables.

Plain-number kernels (numba) the exact model calls in every phase; the layout of
their parameters is :mod:`.params` (``SPRING0``, ``LOWER_THRUST0``, ...).

* A spring k pushes along the lower stage's x axis x̂2 through the point P_k fixed in
  the upper stage at p_k = (station, radius cos az − e_y1, radius sin az − e_z1) from
  the upper c.g. (upper body axes; the radius is measured from the geometric axis):
  +F x̂2 on the upper stage at P_k, −F x̂2 on the lower stage at the same point, so the
  pair conserves the system's momentum and angular momentum.  Its extension e is
  P_k's travel along x̂2 relative to the lower stage since t = 0;
  F = max(0, force − rate e) for e < stroke, 0 beyond (a frictionless bulkhead).
* A thrust table acts on its own stage only, along d = (1, tan α_y, tan α_z)/|·|
  (body axes; α the misalignments) through the point (0, offset_y − e_y,
  offset_z − e_z) from that stage's c.g.: T(t) = level · table(t − time_shift),
  linear between the points, the first force before the first time, 0 after the last.

Units slug, ft, s, lb, rad.
"""

from __future__ import annotations

import math

from .._jit import njit
from .params import (EY1, EY2, EZ1, EZ2, L1, LOWER_THRUST0, N_SPRINGS, PARAM_NAMES, SPRING0,
                     SPRING_STRIDE, THRUST_F, THRUST_T, UPPER_THRUST0)

#: On the batch engine, P carries after the parameters the side of each spring's end of
#: stroke on which the current step started (+1 before it, -1 past it; the engine's jumps,
#: :mod:`stagesep_core.engine.jumps`); a plain parameter vector has no such slots.
SPRING_SIDE0 = len(PARAM_NAMES)

__all__ = ["spring_force", "spring_point", "spring_end", "spring_potential", "spring_extension",
           "thrust_magnitude", "thrust_direction", "thrust_point", "next_knot",
           "springs_work", "rail_forces", "full_stroke_work"]


@njit
def spring_point(P, k):
    """p_k: spring k's bearing point from the upper c.g., upper body axes, ft."""
    b = SPRING0 + SPRING_STRIDE * k
    r, az = P[b + 1], P[b + 2]
    return P[b], r * math.cos(az) - P[EY1], r * math.sin(az) - P[EZ1]


@njit
def spring_end(P, k):
    """Extension e* at which spring k stops pushing: min(stroke, force / rate), ft."""
    b = SPRING0 + SPRING_STRIDE * k
    f0, rate, stroke = P[b + 3], P[b + 4], P[b + 5]
    if rate > 0.0 and f0 / rate < stroke:
        return f0 / rate
    return stroke


@njit
def spring_force(P, k, e):
    """Force of spring k at extension e, lb: max(0, force − rate e) for e < stroke, else 0.

    With the batch engine's side slots (:data:`SPRING_SIDE0`) the side decides instead of
    e: before the end of stroke force − rate e (continued smoothly past it, so that a
    step is smooth up to where the engine restarts it), past it 0; the two agree with
    the formula above wherever e is on the side's own side of e*.
    """
    b = SPRING0 + SPRING_STRIDE * k
    if P.shape[0] > SPRING_SIDE0 + k:
        if P[SPRING_SIDE0 + k] > 0.0:
            return P[b + 3] - P[b + 4] * e
        if P[SPRING_SIDE0 + k] < 0.0:
            return 0.0
    if e >= P[b + 5]:
        return 0.0
    return max(0.0, P[b + 3] - P[b + 4] * e)


@njit
def spring_potential(P, k, e):
    """Work spring k has done when extended by e from t = 0 (its force depends on e only):
    ∫_0^min(e, e*) (force − rate x) dx, ft lb."""
    b = SPRING0 + SPRING_STRIDE * k
    x = min(e, spring_end(P, k))
    return P[b + 3] * x - 0.5 * P[b + 4] * x * x


@njit
def full_stroke_work(P):
    """Work of all springs over their full strokes, ft lb."""
    w = 0.0
    for k in range(int(P[N_SPRINGS])):
        w += spring_potential(P, k, spring_end(P, k))
    return w


@njit
def spring_extension(P, k, axial):
    """Extension of spring k from its bearing point's station ``axial`` along x̂2 from the
    lower c.g. (its value at t = 0 is l30 + l1 + station)."""
    b = SPRING0 + SPRING_STRIDE * k
    return axial - (P[L1] + P[b])


@njit
def springs_work(P, axials):
    """Total spring work at the bearing points' stations (minus l30) ``axials[k]``, ft lb."""
    w = 0.0
    for k in range(int(P[N_SPRINGS])):
        w += spring_potential(P, k, spring_extension(P, k, axials[k]))
    return w


@njit
def thrust_magnitude(P, base, t):
    """T(t) of the table at slot ``base`` (0 without a table), lb."""
    n = int(P[base])
    if n == 0:
        return 0.0
    u = t - P[base + 2]
    T, F = base + THRUST_T, base + THRUST_F
    if u <= P[T]:
        return P[base + 1] * P[F]
    if u > P[T + n - 1]:
        return 0.0
    for j in range(1, n):
        if u <= P[T + j]:
            w = (u - P[T + j - 1]) / (P[T + j] - P[T + j - 1])
            return P[base + 1] * (P[F + j - 1] + w * (P[F + j] - P[F + j - 1]))
    return 0.0


@njit
def thrust_direction(P, base):
    """Unit line of action d = (1, tan α_y, tan α_z) / |·| in the stage's body axes."""
    ty, tz = math.tan(P[base + 5]), math.tan(P[base + 6])
    nrm = math.sqrt(1.0 + ty * ty + tz * tz)
    return 1.0 / nrm, ty / nrm, tz / nrm


@njit
def thrust_point(P, base, ey, ez):
    """Point of application from the stage's c.g. (c.g. offset ey, ez), body axes, ft."""
    return 0.0, P[base + 3] - ey, P[base + 4] - ez


@njit
def next_knot(P, base, t):
    """The first knot of the table at slot ``base`` after time t (its time shift
    included: where the thrust kinks or ends), s; inf without a table or past its last."""
    for j in range(int(P[base])):
        tk = P[base + THRUST_T + j] + P[base + 2]
        if tk > t:
            return tk
    return math.inf


@njit
def _add_cross(o, i, ax, ay, az, bx, by, bz):
    o[i] += ay * bz - az * by
    o[i + 1] += az * bx - ax * bz
    o[i + 2] += ax * by - ay * bx


@njit
def rail_forces(t, wk, c, rx, ry, rz, hx, hy, hz, nx, nz, s, m1, mt, P, out):
    """Separation forces on the shoes-on-rails phases (C_rel row-major at wk[c:c+9]).

    Fills ``out`` (lower-stage axes): [0:3] the resultant external force F_tot;
    [3:9] the generalized forces of the relative speeds r = [ω2, ṡ, β̇, γ̇] after
    the momentum rows are eliminated, Q_r − (m1/m_t) J_vᵀ F_tot (J_v: the upper
    c.g.'s partial velocities); [9:12] the applied force on the upper stage and
    [12:15] its moment about the upper c.g. (the shoe forces carry the rest);
    [15:15+n_springs] each spring's bearing-point station along x̂2 minus l30.
    ρ = (rx, ry, rz) is the upper c.g. from the lower one, h = (hx, hy, hz) from the
    rear shoe (the joint), n = (nx, 0, nz) the γ axis.
    """
    for i in range(15):
        out[i] = 0.0
    for k in range(int(P[N_SPRINGS])):
        px, py, pz = spring_point(P, k)
        ax = wk[c] * px + wk[c + 1] * py + wk[c + 2] * pz          # A = C p_k
        ay = wk[c + 3] * px + wk[c + 4] * py + wk[c + 5] * pz
        az = wk[c + 6] * px + wk[c + 7] * py + wk[c + 8] * pz
        axial = s + hx + ax                                        # (ρ + A)_x − l30
        out[15 + k] = axial
        f = spring_force(P, k, spring_extension(P, k, axial))
        # internal pair along x̂2: no resultant, no moment on the ω2 rows
        out[6] += f                                                # ṡ: x̂ · x̂
        out[7] += (hz + az) * f                                    # β̇: ŷ · (h_P × F x̂)
        out[8] -= nz * (hy + ay) * f                               # γ̇: n · (h_P × F x̂)
        out[9] += f
        out[13] += az * f                                          # A × F x̂
        out[14] -= ay * f
    for g in range(2):
        base = UPPER_THRUST0 if g == 0 else LOWER_THRUST0
        T = thrust_magnitude(P, base, t)
        if T == 0.0:
            continue
        dx, dy, dz = thrust_direction(P, base)
        if g == 0:                               # upper stage: d and the point through C_rel
            bx, by, bz = thrust_point(P, base, P[EY1], P[EZ1])
            fx = T * (wk[c] * dx + wk[c + 1] * dy + wk[c + 2] * dz)
            fy = T * (wk[c + 3] * dx + wk[c + 4] * dy + wk[c + 5] * dz)
            fz = T * (wk[c + 6] * dx + wk[c + 7] * dy + wk[c + 8] * dz)
            ax = wk[c] * bx + wk[c + 1] * by + wk[c + 2] * bz
            ay = wk[c + 3] * bx + wk[c + 4] * by + wk[c + 5] * bz
            az = wk[c + 6] * bx + wk[c + 7] * by + wk[c + 8] * bz
            _add_cross(out, 3, rx + ax, ry + ay, rz + az, fx, fy, fz)   # ω2 rows: r_A × F
            out[6] += fx
            qx = (hy + ay) * fz - (hz + az) * fy
            qz = (hx + ax) * fy - (hy + ay) * fx
            out[7] += (hz + az) * fx - (hx + ax) * fz
            out[8] += nx * qx + nz * qz
            out[9] += fx
            out[10] += fy
            out[11] += fz
            _add_cross(out, 12, ax, ay, az, fx, fy, fz)
        else:                                    # lower stage: its own axes
            bx, by, bz = thrust_point(P, base, P[EY2], P[EZ2])
            fx, fy, fz = T * dx, T * dy, T * dz
            _add_cross(out, 3, bx, by, bz, fx, fy, fz)
        out[0] += fx
        out[1] += fy
        out[2] += fz
    # eliminate the momentum rows: − (m1/m_t) J_vᵀ F_tot
    share = m1 / mt
    fx, fy, fz = out[0], out[1], out[2]
    out[3] -= share * (ry * fz - rz * fy)
    out[4] -= share * (rz * fx - rx * fz)
    out[5] -= share * (rx * fy - ry * fx)
    out[6] -= share * fx
    out[7] -= share * (hz * fx - hx * fz)
    out[8] -= share * (nx * (hy * fz - hz * fy) + nz * (hx * fy - hy * fx))
