"""Force element: the stages' thrust tables (issue 16).

A thrust table acts on its own stage only, along d = (1, tan α_y, tan α_z)/|·| (body axes;
α the misalignments) through the point (station, offset_y − e_y, offset_z − e_z) from that
stage's c.g. (station: where the line of action crosses the stage's axis, e.g. the nozzle
throat, along the axis from the c.g., negative = aft; 0 = the c.g. station): T(t) = level ·
table(t − time_shift), linear between the points, 0 before the first time and after the last
(issue 23: a table that starts later, or a time shift, delays the force).  The element is written once (:func:`act`) and applied in
every phase's frame (:mod:`.force_frames`).  Units slug, ft, s, lb, rad.
"""

from __future__ import annotations

import math

from .._jit import njit
from .force_frames import LOWER, UPPER, apply_body_force
from .params import EY1, EY2, EZ1, EZ2, LOWER_THRUST0, THRUST, THRUST_F, THRUST_T, UPPER_THRUST0

__all__ = ["act", "thrust_magnitude", "thrust_direction", "thrust_point", "next_knot"]


@njit
def act(t, P, kin, acc):
    """Both stages' thrust (the upper stage's table first) in the frame ``kin``, into ``acc``."""
    for g in range(2):
        base = UPPER_THRUST0 if g == 0 else LOWER_THRUST0
        T = thrust_magnitude(P, base, t)
        if T == 0.0:
            continue
        dx, dy, dz = thrust_direction(P, base)
        if g == 0:
            bx, by, bz = thrust_point(P, base, P[EY1], P[EZ1])
            apply_body_force(kin, acc, UPPER, T, dx, dy, dz, bx, by, bz)
        else:
            bx, by, bz = thrust_point(P, base, P[EY2], P[EZ2])
            apply_body_force(kin, acc, LOWER, T, dx, dy, dz, bx, by, bz)


@njit
def thrust_magnitude(P, base, t):
    """T(t) of the table at slot ``base`` (0 without a table), lb."""
    n = int(P[base + THRUST.n])
    if n == 0:
        return 0.0
    u = t - P[base + THRUST.time_shift]
    T, F = base + THRUST_T, base + THRUST_F
    if u < P[T]:
        return 0.0                              # before the table's first time
    if u == P[T]:
        return P[base + THRUST.level] * P[F]
    if u > P[T + n - 1]:
        return 0.0
    for j in range(1, n):
        if u <= P[T + j]:
            w = (u - P[T + j - 1]) / (P[T + j] - P[T + j - 1])
            return P[base + THRUST.level] * (P[F + j - 1] + w * (P[F + j] - P[F + j - 1]))
    return 0.0


@njit
def thrust_direction(P, base):
    """Unit line of action d = (1, tan α_y, tan α_z) / |·| in the stage's body axes."""
    ty, tz = math.tan(P[base + THRUST.misalignment_y]), math.tan(P[base + THRUST.misalignment_z])
    nrm = math.sqrt(1.0 + ty * ty + tz * tz)
    return 1.0 / nrm, ty / nrm, tz / nrm


@njit
def thrust_point(P, base, ey, ez):
    """Point where the line of action crosses the station plane, from the stage's c.g. (c.g.
    offset ey, ez), body axes, ft."""
    return P[base + THRUST.station], P[base + THRUST.offset_y] - ey, P[base + THRUST.offset_z] - ez


@njit
def next_knot(P, base, t):
    """The first knot of the table at slot ``base`` after time t (its time shift
    included: where the thrust kinks or ends), s; inf without a table or past its last."""
    for j in range(int(P[base + THRUST.n])):
        tk = P[base + THRUST_T + j] + P[base + THRUST.time_shift]
        if tk > t:
            return tk
    return math.inf
