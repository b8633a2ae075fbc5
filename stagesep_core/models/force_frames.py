"""The frames a force element is applied in: the shoes on the rails (phases 1-2) and free flight.

A force element (:mod:`.separation_forces` lists them) says *what* acts: a force of a given
magnitude along a line through a point of a stage.  The frame says what that force does in
its phase's equations.  An element sees the frame only through the primitives below, which
take the frame's kinematics ``kin`` (layout :data:`KIN`, filled by :func:`rails_frame` or
:func:`free_frame`) and add to the frame's accumulator ``acc``:

* :func:`locate` -- a point fixed in the upper stage (upper body axes, from its c.g.): its
  station along the lower stage's axis x̂2 from the lower c.g., minus l30 (the springs'
  extension is measured by it), and what :func:`apply_pair` needs of it;
* :func:`apply_pair` -- +f x̂2 on the upper stage at that point, −f x̂2 on the lower stage at the
  same point (an internal pair: momentum and angular momentum kept);
* :func:`apply_body_force` -- a force T d on one stage through a point of it (d and the point
  in that stage's body axes, from its c.g.).

Accumulators.  Rails (:data:`RAIL_OUT` slots, lower-stage axes): the resultant external force,
the generalized forces of the relative speeds [ω2, ṡ, β̇, γ̇], the force on the upper stage and
its moment about the upper c.g.; free flight (:data:`FREE_OUT`): each stage's force and moment
about its c.g. in its own axes.  Both then hold each spring's station (:func:`record_station`).

Units slug, ft, s, lb, rad.  Plain-number kernels (numba).
"""

from __future__ import annotations

import math

from .._jit import njit
from ..inputs.layout import layout
from .params import L30

__all__ = ["KIN", "RAIL_OUT", "FREE_OUT", "RAILS", "FREE", "rails_frame", "free_frame",
           "locate", "apply_pair", "apply_body_force", "record_station", "UPPER", "LOWER"]

#: The frame's kind (``kin[KIN.frame]``).
RAILS, FREE = 0.0, 1.0
#: The stages (:func:`apply_body_force`).
UPPER, LOWER = 0, 1
#: Kinematics of a frame.  Rails: C_rel (c0-c8, row-major, upper axes to lower axes), ρ the
#: upper c.g. from the lower one (r*), h the upper c.g. from the rear shoe (h*), n = (nx, 0, nz)
#: the γ axis, s the travel (all lower axes).  Free flight: C1 (c0-c8) and C2 (k0-k8) body to
#: inertial, R = R1 − R2 (r*, inertial), x̂2 in upper axes (u*).
KIN = layout("Kinematics", ("frame", "c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8",
                            "k0", "k1", "k2", "k3", "k4", "k5", "k6", "k7", "k8",
                            "rx", "ry", "rz", "hx", "hy", "hz", "nx", "nz", "s",
                            "ux", "uy", "uz"))
#: Rails accumulator: first slot of each block (F_tot 3, generalized forces 6, force on the
#: upper stage 3, its moment 3, then one station per spring).
RAIL_OUT = layout("RailOut", ("force_total", "generalized", "upper_force", "upper_moment",
                              "stations"))._make((0, 3, 9, 12, 15))
#: Free-flight accumulator: the upper stage's force, moment (3 each), the lower stage's, stations.
FREE_OUT = layout("FreeOut", ("upper", "lower", "stations"))._make((0, 6, 12))
#: Slots of a located point (:func:`locate`): its station, then the frame's own three numbers.
LOC_SIZE = 4


@njit
def _quat_matrix(z, o, kin, m):
    """The body-to-inertial matrix of the quaternion z[o:o+4] (normalized) into kin[m:m+9],
    each entry written as :func:`.exact_free.rotate` writes it (same bits)."""
    w, a, b, c = z[o], z[o + 1], z[o + 2], z[o + 3]
    nrm = math.sqrt(w * w + a * a + b * b + c * c)
    w, a, b, c = w / nrm, a / nrm, b / nrm, c / nrm
    kin[m], kin[m + 1], kin[m + 2] = 1 - 2 * (b * b + c * c), 2 * (a * b - w * c), 2 * (a * c + w * b)
    kin[m + 3], kin[m + 4], kin[m + 5] = 2 * (a * b + w * c), 1 - 2 * (a * a + c * c), 2 * (b * c - w * a)
    kin[m + 6], kin[m + 7], kin[m + 8] = 2 * (a * c - w * b), 2 * (b * c + w * a), 1 - 2 * (a * a + b * b)


@njit
def _mv(kin, m, x, y, z):
    """M (x, y, z), M = kin[m:m+9] row-major."""
    return (kin[m] * x + kin[m + 1] * y + kin[m + 2] * z,
            kin[m + 3] * x + kin[m + 4] * y + kin[m + 5] * z,
            kin[m + 6] * x + kin[m + 7] * y + kin[m + 8] * z)


@njit
def _mtv(kin, m, x, y, z):
    """Mᵀ (x, y, z)."""
    return (kin[m] * x + kin[m + 3] * y + kin[m + 6] * z,
            kin[m + 1] * x + kin[m + 4] * y + kin[m + 7] * z,
            kin[m + 2] * x + kin[m + 5] * y + kin[m + 8] * z)


@njit
def _add_cross(o, i, ax, ay, az, bx, by, bz):
    o[i] += ay * bz - az * by
    o[i + 1] += az * bx - ax * bz
    o[i + 2] += ax * by - ay * bx


@njit
def rails_frame(wk, c, rx, ry, rz, hx, hy, hz, nx, nz, s, kin):
    """The rails' kinematics into ``kin``: C_rel from wk[c:c+9], ρ, h, n, s (lower axes)."""
    kin[KIN.frame] = RAILS
    for i in range(9):
        kin[KIN.c0 + i] = wk[c + i]
    kin[KIN.rx], kin[KIN.ry], kin[KIN.rz] = rx, ry, rz
    kin[KIN.hx], kin[KIN.hy], kin[KIN.hz] = hx, hy, hz
    kin[KIN.nx], kin[KIN.nz], kin[KIN.s] = nx, nz, s


@njit
def free_frame(z, kin):
    """Free flight's kinematics into ``kin``, from the free-flight state ``z``."""
    kin[KIN.frame] = FREE
    _quat_matrix(z, 0, kin, KIN.c0)
    _quat_matrix(z, 10, kin, KIN.k0)
    kin[KIN.rx], kin[KIN.ry], kin[KIN.rz] = z[20], z[21], z[22]
    x2 = _mv(kin, KIN.k0, 1.0, 0.0, 0.0)
    kin[KIN.ux], kin[KIN.uy], kin[KIN.uz] = _mtv(kin, KIN.c0, x2[0], x2[1], x2[2])


@njit
def locate(kin, P, px, py, pz, loc):
    """The upper-stage point p (upper axes, from the upper c.g.): ``loc[0]`` its station along
    x̂2 from the lower c.g. minus l30; loc[1:4] the frame's own (rails: C_rel p; free flight:
    the point from the lower c.g. in lower axes)."""
    if kin[KIN.frame] == RAILS:
        ax, ay, az = _mv(kin, KIN.c0, px, py, pz)                  # A = C p
        loc[0] = kin[KIN.s] + kin[KIN.hx] + ax                     # (ρ + A)_x − l30
        loc[1], loc[2], loc[3] = ax, ay, az
    else:
        a = _mv(kin, KIN.c0, px, py, pz)
        d = _mtv(kin, KIN.k0, kin[KIN.rx] + a[0], kin[KIN.ry] + a[1], kin[KIN.rz] + a[2])
        loc[0] = d[0] - P[L30]
        loc[1], loc[2], loc[3] = d[0], d[1], d[2]


@njit
def record_station(kin, acc, k, station):
    """Spring k's bearing-point station (:func:`locate`'s ``loc[0]``) into the accumulator."""
    if kin[KIN.frame] == RAILS:
        acc[RAIL_OUT.stations + k] = station
    else:
        acc[FREE_OUT.stations + k] = station


@njit
def apply_pair(kin, acc, f, px, py, pz, loc):
    """+f x̂2 on the upper stage at its point p (located: ``loc``), −f x̂2 on the lower stage
    at the same point."""
    if kin[KIN.frame] == RAILS:
        # internal pair along x̂2: no resultant, no moment on the ω2 rows
        ay, az = loc[2], loc[3]
        g = RAIL_OUT.generalized
        acc[g + 3] += f                                            # ṡ: x̂ · x̂
        acc[g + 4] += (kin[KIN.hz] + az) * f                       # β̇: ŷ · (h_P × F x̂)
        acc[g + 5] -= kin[KIN.nz] * (kin[KIN.hy] + ay) * f         # γ̇: n · (h_P × F x̂)
        acc[RAIL_OUT.upper_force] += f
        acc[RAIL_OUT.upper_moment + 1] += az * f                   # A × F x̂
        acc[RAIL_OUT.upper_moment + 2] -= ay * f
    else:
        fx, fy, fz = f * kin[KIN.ux], f * kin[KIN.uy], f * kin[KIN.uz]
        u, lo = FREE_OUT.upper, FREE_OUT.lower
        acc[u] += fx
        acc[u + 1] += fy
        acc[u + 2] += fz
        acc[u + 3] += py * fz - pz * fy                            # p × F, upper axes
        acc[u + 4] += pz * fx - px * fz
        acc[u + 5] += px * fy - py * fx
        acc[lo] -= f                                               # −F x̂2 at the same point
        acc[lo + 4] -= loc[3] * f
        acc[lo + 5] += loc[2] * f


@njit
def apply_body_force(kin, acc, stage, T, dx, dy, dz, bx, by, bz):
    """A force T d on ``stage`` (:data:`UPPER` or :data:`LOWER`) through its point b; d and b
    in that stage's body axes, b from its c.g."""
    if kin[KIN.frame] == RAILS:
        if stage == UPPER:                       # d and the point through C_rel
            c = KIN.c0
            fx = T * (kin[c] * dx + kin[c + 1] * dy + kin[c + 2] * dz)
            fy = T * (kin[c + 3] * dx + kin[c + 4] * dy + kin[c + 5] * dz)
            fz = T * (kin[c + 6] * dx + kin[c + 7] * dy + kin[c + 8] * dz)
            ax, ay, az = _mv(kin, c, bx, by, bz)
            hx, hy, hz = kin[KIN.hx], kin[KIN.hy], kin[KIN.hz]
            g = RAIL_OUT.generalized
            _add_cross(acc, g, kin[KIN.rx] + ax, kin[KIN.ry] + ay, kin[KIN.rz] + az,
                       fx, fy, fz)                                 # ω2 rows: r_A × F
            acc[g + 3] += fx
            qx = (hy + ay) * fz - (hz + az) * fy
            qz = (hx + ax) * fy - (hy + ay) * fx
            acc[g + 4] += (hz + az) * fx - (hx + ax) * fz
            acc[g + 5] += kin[KIN.nx] * qx + kin[KIN.nz] * qz
            acc[RAIL_OUT.upper_force] += fx
            acc[RAIL_OUT.upper_force + 1] += fy
            acc[RAIL_OUT.upper_force + 2] += fz
            _add_cross(acc, RAIL_OUT.upper_moment, ax, ay, az, fx, fy, fz)
        else:                                    # lower stage: its own axes
            fx, fy, fz = T * dx, T * dy, T * dz
            _add_cross(acc, RAIL_OUT.generalized, bx, by, bz, fx, fy, fz)
        acc[RAIL_OUT.force_total] += fx
        acc[RAIL_OUT.force_total + 1] += fy
        acc[RAIL_OUT.force_total + 2] += fz
    else:
        fx, fy, fz = T * dx, T * dy, T * dz
        o = FREE_OUT.upper if stage == UPPER else FREE_OUT.lower
        acc[o] += fx
        acc[o + 1] += fy
        acc[o + 2] += fz
        acc[o + 3] += by * fz - bz * fy                            # b × F
        acc[o + 4] += bz * fx - bx * fz
        acc[o + 5] += bx * fy - by * fx
