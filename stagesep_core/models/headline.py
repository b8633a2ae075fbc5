"""The headline numbers: their keys, units and the one function that computes them.

The keys, labels and units come from the outputs registry
(:mod:`stagesep_core.inputs.outputs`); this module holds the formulas.  Every path
reports the same numbers through :func:`headline_row`: the one-case
path (:meth:`stagesep_core.SeparationResult.summary`, from the stored histories)
and the batch engine (each model's adaptor, from the event states and the
refined peaks).  Both first collect the *event values* :data:`EVENT_VALUES`
(core units: s, rad, rad/s, ft/s, lb, ft lb), then call :func:`headline_row`.

The formula kernels (Eqs. 26, 58-61) are plain-number functions: they run on
floats, on numpy arrays and inside numba.
"""

from __future__ import annotations

import numpy as np

from ..inputs.layout import layout, pairs
from ..inputs.outputs import COLUMNS, EXACT_ONLY_KEYS, HEADLINE_KEYS, OUTPUTS
from ..inputs.units import DEG, unit
from .params import BORE_RADIUS, DX0, IXX1, IXY1, IXZ1, IYY1, IYZ1, IZZ1, L1, M1, M2, SEP_ON
from .separation_forces import full_stroke_work

__all__ = ["HEADLINE_KEYS", "HEADLINE_UNITS", "EXACT_ONLY_KEYS", "EVENT_VALUES", "EV", "H", "DIRECT",
           "peak_slots", "take_peaks", "headline_row", "event_values",
           "friction_force", "lateral_rate", "coning_angle", "coning_half_angle", "vector_angle",
           "tipoff_moment",
           "relative_angle", "printed_relative_angle"]

#: Human-readable label and unit (the core's) of each headline key.
HEADLINE_UNITS = {o.key: (o.label, unit(o.quantity, "US")) for o in OUTPUTS}

#: How the recontact watch ended (issue 23; the ``recontact_at`` column: 1, 2, 3; NaN clean).
WATCH_CLEAN, WATCH_RAILS, WATCH_AFT_END, WATCH_HORIZON = 0, 1, 2, 3
#: The closest re-approach is the peak of −gap where the gap closes and of −gap − this times
#: its opening speed where it opens (far below: never the peak), s.
REAPPROACH_SLOPE = 1000.0

#: The columns' layout (``H.<key>``: the column of headline key ``key``).
H = COLUMNS

#: What :func:`headline_row` needs, in core units, in this order: the inputs of its formulas
#: and each column's own event value (the registry's ``Output.event``), then the event values
#: of outputs added to the registry since (appended from it, NaN unless measured).
_EVENT_VALUES = (
    "t_front", "t_rear",                 # release times, s
    "roll_front", "roll_rear",           # ∫p1 dt at the releases, rad
    "q1_front", "r1_front",              # upper-stage body rates at front release, rad/s
    "lateral_rate_peak",                 # peak of (q1² + r1²)^½ over phase 2, rad/s
    "p1_rear", "q1_rear", "r1_rear",     # upper-stage body rates at rear release, rad/s
    "q2_rear", "r2_rear",                # lower-stage body rates at rear release, rad/s
    "relative_angle_rear",               # angle between the centerlines, rad
    "dx_rear",                           # separation velocity at rear release, ft/s
    "friction_peak1", "friction_peak2",  # peaks of Eq. (26), lb
    "tipoff_peak",                       # peak of Eq. (61) over phase 2, ft lb
    # NaN unless the model computes them (the reduced models do not):
    "pointing",                          # angle(H1 after rear release, H of the vehicle at t = 0), rad
    "pointing_inherited",                # angle(H1 of a release at t = 0, H at t = 0), rad
    "pointing_separation",               # angle(H1 after rear release, that H1), rad
    "excursion_max",                     # aft-end centre from the lower axis, max over [0, t_exit], ft
    "aft_circle_max",                    # aft-end circle's largest distance from it, same window, ft
    "t_exit",                            # aft-end centre passes the lower stage's forward end, s
    "spring_work",                       # work the springs did (issue 16), ft lb
    "t_recontact",                       # the stages close again before the window ends, s
    "rear_shoe_peak", "front_shoe_peak",  # issue 27: peaks of the shoe forces' l2 magnitude, lb
    "shoe_impacts",                      # upward crossings of |c| = δ, both shoes
)
EVENT_VALUES = _EVENT_VALUES + tuple(dict.fromkeys(
    o.event for o in OUTPUTS if o.event is not None and o.event not in _EVENT_VALUES))
#: The event values' layout (``EV.<name>``: the slot of event value ``name``).
EV = layout("EventValue", EVENT_VALUES)
#: (column, event value) of every column that is its event value as measured.
DIRECT = tuple((getattr(H, o.key), getattr(EV, o.event)) for o in OUTPUTS if o.event is not None)


def peak_slots(observables) -> tuple:
    """``((observable slot, event value slot), ...)`` for each observable of a plug-in's
    layout (:func:`~stagesep_core.inputs.layout.layout`) named like an event value: its
    peak over the phase is that event value (:func:`take_peaks`)."""
    return pairs(observables, EV)


def take_peaks(peaks, slots, ev):
    """``ev[e] = peaks[o]`` for each pair (o, e) of ``slots`` (:func:`peak_slots`)."""
    for k in range(len(slots)):
        ev[slots[k][1]] = peaks[slots[k][0]]

def friction_force(mu, f1, f2, g1, g2):
    """Eq. (26): friction magnitude μ(|f1| + |f2| + |g1| + |g2|), lb."""
    return mu * (np.abs(f1) + np.abs(f2) + np.abs(g1) + np.abs(g2))  # Eq. (26), magnitude

def lateral_rate(q, r):
    """(q² + r²)^½, rad/s."""
    return np.sqrt(q * q + r * r)

def coning_angle(p, q1, r1, P):
    """Eq. (60): atan[(I_yy1/I_xx1)(q1² + r1²)^½ / p], rad."""
    return np.arctan(P[IYY1] / P[IXX1] * lateral_rate(q1, r1) / p)  # Eq. (60)

def coning_half_angle(p, q, r, P):
    """Angle between the upper stage's x axis and its angular momentum about its c.g., rad.

    H1 = I1 ω1 in upper-stage axes with the full tensor (Eq. 2 convention); the angle is
    atan2((H_y² + H_z²)^½, H_x).  For I_zz1 = I_yy1 and no products H1 = (I_xx p, I_yy q,
    I_yy r) and this is Eq. (60).
    """
    hx = P[IXX1] * p - P[IXY1] * q - P[IXZ1] * r
    hy = -P[IXY1] * p + P[IYY1] * q - P[IYZ1] * r
    hz = -P[IXZ1] * p - P[IYZ1] * q + P[IZZ1] * r
    return np.arctan2(np.sqrt(hy * hy + hz * hz), hx)

def vector_angle(ax, ay, az, bx, by, bz):
    """Angle between two vectors, rad: atan2(|a × b|, a · b) (accurate near 0 and π)."""
    cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    return np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz)

def tipoff_moment(f1, g1, P):
    """Eq. (61): l1 (f1² + g1²)^½, ft lb."""
    return P[L1] * np.sqrt(f1 * f1 + g1 * g1)  # Eq. (61)

def relative_angle(thy, thz):
    """Angle between the centerlines from the small relative rotation (θy, θz), rad."""
    return np.sqrt(thy * thy + thz * thz)

def printed_relative_angle(int_dq, int_dr):
    """Eqs. (58)-(59): asin(R/l6), R/l6 = {[∫(r2 − r1)]² + [∫(q1 − q2)]²}^½, rad."""
    return np.arcsin(np.minimum(1.0, np.sqrt(int_dq * int_dq + int_dr * int_dr)))

def headline_row(ev, P, out):
    """Fill ``out`` (layout :data:`HEADLINE_KEYS`, report units) from the event values ``ev``."""
    for k in range(len(DIRECT)):          # the columns that are their event value as measured
        out[DIRECT[k][0]] = ev[DIRECT[k][1]]
    out[H.roll_between_releases_deg] = (ev[EV.roll_rear] - ev[EV.roll_front]) * DEG
    out[H.upper_lateral_rate_at_front_release_deg_s] = lateral_rate(ev[EV.q1_front],
                                                                    ev[EV.r1_front]) * DEG
    out[H.upper_lateral_rate_peak_deg_s] = ev[EV.lateral_rate_peak] * DEG
    out[H.upper_lateral_rate_at_rear_release_deg_s] = lateral_rate(ev[EV.q1_rear],
                                                                   ev[EV.r1_rear]) * DEG
    out[H.lower_lateral_rate_at_rear_release_deg_s] = lateral_rate(ev[EV.q2_rear],
                                                                   ev[EV.r2_rear]) * DEG
    out[H.relative_angle_at_rear_release_deg] = ev[EV.relative_angle_rear] * DEG
    dx0 = P[DX0]
    if P[SEP_ON] != 0.0:
        # against the ideal separation velocity: dx0 plus the springs' full-stroke work as
        # relative kinetic energy, (dx0² + 2 W / m12)^½ (m12 the reduced mass)
        ideal = np.sqrt(dx0 * dx0 + 2.0 * full_stroke_work(P) * (P[M1] + P[M2]) / (P[M1] * P[M2]))
        out[H.separation_velocity_decrease_pct] = 100.0 * (ideal - ev[EV.dx_rear]) / ideal
    else:
        out[H.separation_velocity_decrease_pct] = 100.0 * (dx0 - ev[EV.dx_rear]) / dx0
    out[H.coning_angle_at_rear_release_deg] = coning_angle(
        ev[EV.p1_rear], ev[EV.q1_rear], ev[EV.r1_rear], P) * DEG  # Eq. (60)
    out[H.upper_momentum_pointing_deg] = ev[EV.pointing] * DEG
    out[H.upper_pointing_inherited_deg] = ev[EV.pointing_inherited] * DEG
    out[H.upper_pointing_from_separation_deg] = ev[EV.pointing_separation] * DEG
    out[H.upper_coning_half_angle_deg] = coning_half_angle(
        ev[EV.p1_rear], ev[EV.q1_rear], ev[EV.r1_rear], P) * DEG
    out[H.clearance_min_ft] = P[BORE_RADIUS] - ev[EV.aft_circle_max]
    out[H.spring_energy_ft_lb] = ev[EV.spring_work] if P[SEP_ON] != 0.0 else np.nan


def event_values():
    """An empty event-value vector (layout :data:`EVENT_VALUES`): zeros, and NaN for the
    values a model need not compute (pointing and clearance)."""
    ev = np.zeros(len(EVENT_VALUES))
    for k in range(EV.pointing, len(EVENT_VALUES)):
        ev[k] = np.nan
    return ev
