"""Force element: the springs (pushers) between the stages (issue 16).

A spring k pushes along the lower stage's x axis x̂2 through the point P_k fixed in the upper
stage at p_k = (station, radius cos az − e_y1, radius sin az − e_z1) from the upper c.g.
(upper body axes; the radius is measured from the geometric axis): +F x̂2 on the upper stage
at P_k, −F x̂2 on the lower stage at the same point, so the pair conserves the system's
momentum and angular momentum.  Its extension e is P_k's travel along x̂2 relative to the
lower stage since t = 0; F = max(0, force − rate e) for e < stroke, 0 beyond (a frictionless
bulkhead).  The element is written once (:func:`act`) and applied in every phase's frame
(:mod:`.force_frames`).  Units slug, ft, s, lb, rad.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from .force_frames import LOC_SIZE, apply_pair, locate, record_station
from .params import EY1, EZ1, L1, N_SPRINGS, PARAM_NAMES, SPRING, SPRING0, SPRING_STRIDE

__all__ = ["act", "spring_force", "spring_point", "spring_end", "spring_potential",
           "spring_extension", "springs_work", "full_stroke_work", "SPRING_SIDE0"]

#: On the batch engine, P carries after the parameters the side of each spring's end of
#: stroke on which the current step started (+1 before it, -1 past it; the engine's jumps,
#: :mod:`stagesep_core.engine.jumps`); a plain parameter vector has no such slots.
SPRING_SIDE0 = len(PARAM_NAMES)


@njit
def act(t, P, kin, acc):
    """Every spring's force in the frame ``kin`` (:mod:`.force_frames`), into ``acc``; each
    spring's bearing-point station is recorded too (its extension, its work)."""
    loc = np.empty(LOC_SIZE)
    for k in range(int(P[N_SPRINGS])):
        px, py, pz = spring_point(P, k)
        locate(kin, P, px, py, pz, loc)
        record_station(kin, acc, k, loc[0])
        f = spring_force(P, k, spring_extension(P, k, loc[0]))   # on the batch engine: its side
        apply_pair(kin, acc, f, px, py, pz, loc)


@njit
def spring_point(P, k):
    """p_k: spring k's bearing point from the upper c.g., upper body axes, ft."""
    b = SPRING0 + SPRING_STRIDE * k
    r, az = P[b + SPRING.radius], P[b + SPRING.azimuth]
    return P[b + SPRING.station], r * math.cos(az) - P[EY1], r * math.sin(az) - P[EZ1]


@njit
def spring_end(P, k):
    """Extension e* at which spring k stops pushing: min(stroke, force / rate), ft."""
    b = SPRING0 + SPRING_STRIDE * k
    f0, rate, stroke = P[b + SPRING.force], P[b + SPRING.rate], P[b + SPRING.stroke]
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
            return P[b + SPRING.force] - P[b + SPRING.rate] * e
        if P[SPRING_SIDE0 + k] < 0.0:
            return 0.0
    if e >= P[b + SPRING.stroke]:
        return 0.0
    return max(0.0, P[b + SPRING.force] - P[b + SPRING.rate] * e)


@njit
def spring_potential(P, k, e):
    """Work spring k has done when extended by e from t = 0 (its force depends on e only):
    ∫_0^min(e, e*) (force − rate x) dx, ft lb."""
    b = SPRING0 + SPRING_STRIDE * k
    x = min(e, spring_end(P, k))
    return P[b + SPRING.force] * x - 0.5 * P[b + SPRING.rate] * x * x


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
    return axial - (P[L1] + P[b + SPRING.station])


@njit
def springs_work(P, axials):
    """Total spring work at the bearing points' stations (minus l30) ``axials[k]``, ft lb."""
    w = 0.0
    for k in range(int(P[N_SPRINGS])):
        w += spring_potential(P, k, spring_extension(P, k, axials[k]))
    return w
