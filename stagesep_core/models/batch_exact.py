"""The ``exact`` model as a batch-engine plug-in.

The right-hand sides, events and hand-off are the very kernels the one-case
path integrates (:mod:`.exact`: ``phase1_deriv``, ``phase2_deriv``,
``front_release``, ``rear_release``, ``stall``, ``phase1_to_phase2``); the
adaptor adds what the engine watches (shoe forces as kink switches; friction,
upper lateral rate and tip-off moment as peak observables) and the event
values of :func:`~stagesep_core.models.headline.headline_row`.  Phase 3 is the
free flight until the aft end leaves the lower stage's bore (``free_deriv``,
``aft_end_exit``; empty when the vehicle gives no clearance geometry), with the
aft end's radial excursion and the aft-end circle's largest distance from the
lower stage's axis as peak observables (as in phase 2; in phase 1 the axes
coincide exactly, so they are 0 and ``aft_radius``).
"""

from __future__ import annotations

import inspect
import math
import sys

import numpy as np

from . import exact as _exact_module
from . import exact_free as _exact_free_module
from . import headline as _hl_module
from . import params as _params_module
from . import separation_forces as _sep_module
from .exact import (DS, FREE_SIZE, KANE_WORK, PHASE1_SIZE, PHASE2_SIZE, ROLL2, W_C, W_I1, W_SEP,
                    W_SHOE, W_TAU, W_W1, aft_end_free, aft_end_phase2, free_deriv, free_forces,
                    front_release, initial_momentum, initial_state, kane, phase1_deriv, phase1_to_phase2, phase2_deriv, phase2_to_free_state,
                    rear_release, spring_work_free, spring_work_rails, stall)
from .exact_free import rotate as _rotate
from .exact_free import (WATCH_AFT_END, WATCH_HORIZON, WATCH_RAILS, gap_and_speed,
                         springs_done, upper_initial_momentum, watch_end, watch_outcome)
from .separation_forces import SPRING_SIDE0, next_knot, spring_end, spring_extension
from ..inputs import outputs as _outputs_module
from ..inputs.layout import layout
from .headline import (EV, HEADLINE_KEYS, REAPPROACH_SLOPE, event_values, headline_row, lateral_rate, peak_slots,
                       take_peaks, tipoff_moment, vector_angle)
from .params import (AFT_END, AFT_RADIUS, FORWARD_END, LOWER_THRUST0, N_SPRINGS, PARAM_NAMES,
                     SEP_ON, TRAVEL, UPPER_THRUST0, check_rigid_shoes)

__all__ = ["exact_model"]

#: First step of each phase, s (solve_ivp's heuristic starts far too small here).
FIRST_STEP = 2e-3
#: Default relative tolerance: at 1e-8 every headline number agrees with the
#: one-case path (rtol 1e-10) to < 2e-5 over spacing 0.5-3x, spin 15-45 rad/s,
#: travel 0.5-8 ft, mu 0-0.3 (1e-7 leaves 1.3e-4 on the lower-stage rate).
DEFAULT_RTOL = 1e-8


def _upper_body_rates(wk):
    """(p1, q1, r1) in upper-stage axes, C_relᵀ ω1, from a :func:`kane` scratch."""
    c, w = W_C, W_W1
    p1 = wk[c] * wk[w] + wk[c + 3] * wk[w + 1] + wk[c + 6] * wk[w + 2]
    q1 = wk[c + 1] * wk[w] + wk[c + 4] * wk[w + 1] + wk[c + 7] * wk[w + 2]
    r1 = wk[c + 2] * wk[w] + wk[c + 5] * wk[w + 1] + wk[c + 8] * wk[w + 2]
    return p1, q1, r1


#: Switch functions of the separation system (issue 16), after the shoe forces' own: one
#: per spring (its end of stroke, e* − e: a jump when the force is still above 0 there),
#: the engine's jumps (:mod:`stagesep_core.engine.jumps`).  The thrust tables' knots are
#: kinks at known times: :func:`next_break`.
N_SPRING_JUMP = 8
#: The last jump: the aft end leaving the lower stage's forward end (issue 23; fwd − aft, so
#: its side is +1 inside, −1 once out): the recontact watch and the clearance window read it.
EXIT_JUMP = N_SPRING_JUMP
N_SEP_SWITCH = N_SPRING_JUMP + 1


#: Each phase's peak observables (the engine keeps their maxima: ``pk1``, ``pk2``, ``pk3``); one
#: named like an event value (:data:`~stagesep_core.models.headline.EVENT_VALUES`) is that
#: event value (:func:`~stagesep_core.models.headline.take_peaks`).  Without the clearance
#: geometry the aft end's are -inf: never a peak candidate, so nothing is refined for them.
OBS1 = layout("ExactObs1", ("friction_peak1",                           # Eq. (26)
                            "rear_shoe_phase1", "front_shoe_phase1"))   # issue 27, l2
OBS2 = layout("ExactObs2", ("lateral_rate_peak", "friction_peak2",     # upper axes; Eq. (26)
                            "tipoff_peak",                              # Eq. (61)
                            "excursion_phase2", "aft_circle_phase2",    # aft end, circle
                            "rear_shoe_phase2"))                        # issue 27, l2
#: Phase 3 (the recontact watch, issue 23) also keeps: the last time inside the lower stage
#: (the aft-end exit) and with a spring still pushing (separation complete: t, less
#: REAPPROACH_SLOPE times the extension past the end of stroke), the closest
#: re-approach (−gap while the gap closes, far below elsewhere) and the closing speed.
OBS3 = layout("ExactObs3", ("excursion_free", "aft_circle_free", "exit_time", "springs_time",
                            "reapproach", "closing_speed"))

PEAKS1, PEAKS2 = peak_slots(OBS1), peak_slots(OBS2)


def init1(P, y):
    initial_state(P, y)


def _sep_switches(t, P, axials, out, o):
    # spring k stops pushing at e = e*; +1 (never a sign change) for what is not given
    for k in range(N_SEP_SWITCH):
        out[o + k] = 1.0
    if P[SEP_ON] == 0.0:
        return
    for k in range(int(P[N_SPRINGS])):
        out[o + k] = spring_end(P, k) - spring_extension(P, k, axials[k])


def next_break(t, P):
    # the thrust tables' knots (kinks, or the end): the engine's steps land on them
    if P[SEP_ON] == 0.0:
        return np.inf
    return min(next_knot(P, LOWER_THRUST0, t), next_knot(P, UPPER_THRUST0, t))


def switch1(t, y, P, out):
    # the four shoe forces: kinks of μ(|f1| + |f2| + |g1| + |g2|), Eq. (26)
    wk = np.empty(KANE_WORK)
    kane(y, 1, P, wk, t)
    for k in range(4):
        out[k] = wk[W_SHOE + k]
    _sep_switches(t, P, wk[W_SEP + 15:], out, 4)


def switch2(t, y, P, out):
    wk = np.empty(KANE_WORK)
    kane(y, 2, P, wk, t)
    out[0] = wk[W_SHOE]          # f1
    out[1] = wk[W_SHOE + 2]      # g1
    _sep_switches(t, P, wk[W_SEP + 15:], out, 2)


def switch3(t, y, P, out):
    fo = np.empty(20)
    if P[SEP_ON] != 0.0:
        free_forces(t, y, P, fo)
    _sep_switches(t, P, fo[12:], out, 0)
    if P[SEP_ON] != 0.0 and P[AFT_END] == P[AFT_END]:
        out[EXIT_JUMP] = P[FORWARD_END] - aft_end_free(y, P)[0]


def _exited(P):
    # the aft end is out of the lower stage (the exit jump's side)
    return P[SPRING_SIDE0 + EXIT_JUMP] < 0.0


def event3(t, y, P):
    return watch_end(t, y, P, _exited(P), False)


def obs1(t, y, P, out):
    # friction force of phase 1, Eq. (26)
    wk = np.empty(KANE_WORK)
    kane(y, 1, P, wk, t)
    out[OBS1.friction_peak1] = wk[W_TAU]
    # issue 27: the shoes' contact forces, l2 magnitude (rigid shoes: the multipliers)
    out[OBS1.rear_shoe_phase1] = math.sqrt(wk[W_SHOE] * wk[W_SHOE] + wk[W_SHOE + 2] * wk[W_SHOE + 2])
    out[OBS1.front_shoe_phase1] = math.sqrt(wk[W_SHOE + 1] * wk[W_SHOE + 1]
                                            + wk[W_SHOE + 3] * wk[W_SHOE + 3])


def obs2(t, y, P, out):
    wk = np.empty(KANE_WORK)
    kane(y, 2, P, wk, t)
    p1, q1, r1 = _upper_body_rates(wk)
    out[OBS2.lateral_rate_peak] = lateral_rate(q1, r1)
    out[OBS2.friction_peak2] = wk[W_TAU]
    out[OBS2.tipoff_peak] = tipoff_moment(wk[W_SHOE], wk[W_SHOE + 2], P)
    out[OBS2.excursion_phase2] = -np.inf
    out[OBS2.aft_circle_phase2] = -np.inf
    if P[AFT_END] == P[AFT_END]:
        axial, excursion, far = aft_end_phase2(wk, y[10], P)
        out[OBS2.excursion_phase2] = excursion
        out[OBS2.aft_circle_phase2] = far
    out[OBS2.rear_shoe_phase2] = math.sqrt(wk[W_SHOE] * wk[W_SHOE] + wk[W_SHOE + 2] * wk[W_SHOE + 2])


def to3(t, y2, P, y3):
    phase2_to_free_state(t, y2, P, y3)


def obs3(t, y, P, out):
    out[OBS3.excursion_free] = -np.inf
    out[OBS3.aft_circle_free] = -np.inf
    out[OBS3.exit_time] = -np.inf
    out[OBS3.springs_time] = -np.inf
    out[OBS3.reapproach] = -np.inf
    out[OBS3.closing_speed] = -np.inf
    exited = P[SEP_ON] != 0.0 and _exited(P)
    if P[AFT_END] == P[AFT_END] and not exited:      # the clearance window: until the exit
        axial, excursion, far = aft_end_free(y, P)
        out[OBS3.excursion_free] = excursion
        out[OBS3.aft_circle_free] = far
        out[OBS3.exit_time] = t
    if P[SEP_ON] == 0.0:
        return
    if P[N_SPRINGS] > 0.0:
        # t while a spring pushes, falling steeply past its end of stroke (continuous, so that
        # the peak's refinement finds the last end of stroke, whatever side a step is on)
        fo = np.empty(20)
        free_forces(t, y, P, fo)
        for k in range(int(P[N_SPRINGS])):
            past = spring_extension(P, k, fo[12 + k]) - spring_end(P, k)
            out[OBS3.springs_time] = max(out[OBS3.springs_time],
                                         t - REAPPROACH_SLOPE * max(0.0, past))
    gap, speed = gap_and_speed(y, P)
    out[OBS3.reapproach] = -gap if speed <= 0.0 else -gap - REAPPROACH_SLOPE * speed
    out[OBS3.closing_speed] = -speed


def _pointing(wk, y2e, P, ev):
    """The pointing angles (:data:`EVENT_VALUES`), from the upper stage's angular momentum
    about its c.g. at rear release (inertial axes: C2 I1 ω1), the whole vehicle's about the
    system c.g. at t = 0 and the upper stage's for a release at t = 0 (constant: free)."""
    i, w = W_I1, W_W1
    hx = wk[i] * wk[w] + wk[i + 1] * wk[w + 1] + wk[i + 2] * wk[w + 2]
    hy = wk[i + 3] * wk[w] + wk[i + 4] * wk[w + 1] + wk[i + 5] * wk[w + 2]
    hz = wk[i + 6] * wk[w] + wk[i + 7] * wk[w + 1] + wk[i + 8] * wk[w + 2]
    h1 = _rotate(y2e, 0, hx, hy, hz)
    h0 = initial_momentum(P)
    hi = upper_initial_momentum(P)
    ev[EV.pointing] = vector_angle(h1[0], h1[1], h1[2], h0[0], h0[1], h0[2])
    ev[EV.pointing_inherited] = vector_angle(hi[0], hi[1], hi[2], h0[0], h0[1], h0[2])
    ev[EV.pointing_separation] = vector_angle(h1[0], h1[1], h1[2], hi[0], hi[1], hi[2])


def _watch(t2, t3, y3e, pk3, P, ev):
    """The recontact watch's event values (issue 23) from its end (t3, y3e) and its peaks."""
    if t3 > t2:
        ev[EV.spring_work] = spring_work_free(t3, y3e, P)
    if pk3[OBS3.springs_time] > t2:
        ev[EV.t_sep_complete] = pk3[OBS3.springs_time]
    if t3 > t2 and P[N_SPRINGS] > 0.0 and abs(springs_done(t3, y3e, P)) < 1e-9:
        # the watch ended as the last spring did (a clean end): that is the instant (the
        # peak above can miss it by a step when the phase ends at that jump)
        ev[EV.t_sep_complete] = t3
    outcome = watch_outcome(t3, y3e, P, _exited(P))
    if outcome == WATCH_RAILS or outcome == WATCH_AFT_END:
        ev[EV.t_recontact] = t3
        ev[EV.recontact_closing_velocity] = -gap_and_speed(y3e, P)[1]
        ev[EV.recontact_at] = outcome
    elif outcome == WATCH_HORIZON:
        ev[EV.recontact_at] = outcome
    if pk3[OBS3.closing_speed] >= 0.0:               # the gap closed for a while: its minimum
        ev[EV.gap_min_after_release] = -pk3[OBS3.reapproach]


def headline(t1, y1e, y2s, t2, y2e, t3, y3e, pk1, pk2, pk3, P, out):
    wk = np.empty(KANE_WORK)
    ev = event_values()
    kane(y2s, 2, P, wk, t1)
    p1, q1, r1 = _upper_body_rates(wk)
    ev[EV.q1_front] = q1
    ev[EV.r1_front] = r1
    kane(y2e, 2, P, wk, t2)
    p1, q1, r1 = _upper_body_rates(wk)
    ev[EV.p1_rear] = p1
    ev[EV.q1_rear] = q1
    ev[EV.r1_rear] = r1
    ev[EV.t_front] = t1
    ev[EV.t_rear] = t2
    ev[EV.roll_front] = y2s[ROLL2]
    ev[EV.roll_rear] = y2e[ROLL2]
    ev[EV.q2_rear] = y2e[8]
    ev[EV.r2_rear] = y2e[9]
    ev[EV.relative_angle_rear] = np.arccos(min(1.0, wk[W_C]))      # angle between the x axes
    ev[EV.dx_rear] = y2e[DS]
    take_peaks(pk1, PEAKS1, ev)
    take_peaks(pk2, PEAKS2, ev)
    ev[EV.rear_shoe_peak] = max(pk1[OBS1.rear_shoe_phase1], pk2[OBS2.rear_shoe_phase2])
    ev[EV.front_shoe_peak] = pk1[OBS1.front_shoe_phase1] if P[TRAVEL] > 0.0 else 0.0  # free at t = 0
    ev[EV.shoe_impacts] = 0.0                        # rigid shoes (issue 27): no impacts
    _pointing(wk, y2e, P, ev)
    exited = P[AFT_END] == P[AFT_END]                 # without a separation system: at t3
    if P[SEP_ON] != 0.0:
        ev[EV.t_sep_complete] = t2
        ev[EV.spring_work] = spring_work_rails(wk, P)    # issue 16: at the end of the watch
        _watch(t2, t3, y3e, pk3, P, ev)
        # out of the lower stage: past the exit jump, or ending at it (a clean end there)
        exited = _exited(P) or (P[AFT_END] == P[AFT_END] and t3 > t2
                                and aft_end_free(y3e, P)[0] - P[FORWARD_END] >= -1e-9)
    if exited:
        # phase 1: the geometric axes coincide, excursion 0, the circle at aft_radius
        ev[EV.excursion_max] = max(0.0, pk2[OBS2.excursion_phase2], pk3[OBS3.excursion_free])
        ev[EV.aft_circle_max] = max(P[AFT_RADIUS], pk2[OBS2.aft_circle_phase2],
                                    pk3[OBS3.aft_circle_free])
        ev[EV.t_exit] = t3 if P[SEP_ON] == 0.0 else pk3[OBS3.exit_time]
    headline_row(ev, P, out)


_ADAPTORS = ("_upper_body_rates", "_pointing", "_sep_switches", "_exited", "_watch", "init1",
             "switch1", "switch2", "switch3", "event3", "obs1", "obs2", "to3", "obs3", "headline",
             "next_break")


def exact_model():
    """The ``exact`` model as a :class:`~stagesep_core.engine.BatchModel`.

    Output columns are :data:`~stagesep_core.models.headline.HEADLINE_KEYS`.
    """
    from .._jit import bind_module
    from ..engine.model import BatchModel
    from .compiled import kernel

    kernels = {k: kernel(k) for k in ("headline_row", "event_values", "lateral_rate",
                                      "tipoff_moment", "vector_angle", "take_peaks")}
    fn = bind_module(sys.modules[__name__], kernels, _ADAPTORS)
    fn.pop("_upper_body_rates")
    fn.pop("_pointing")
    fn.pop("_sep_switches")
    fn.pop("_exited")
    fn.pop("_watch")
    return BatchModel(
        name="exact", n_phase1=PHASE1_SIZE, n_phase2=PHASE2_SIZE, columns=tuple(HEADLINE_KEYS),
        rhs1=phase1_deriv, rhs2=phase2_deriv, event1=front_release, event2=rear_release,
        to2=phase1_to_phase2, stall1=stall, stall2=stall,
        n_obs1=len(OBS1), n_obs2=len(OBS2), n_switch1=4 + N_SEP_SWITCH, n_switch2=2 + N_SEP_SWITCH,
        n_switch3=N_SEP_SWITCH, n_jump=N_SEP_SWITCH,
        n_phase3=FREE_SIZE, rhs3=free_deriv, n_obs3=len(OBS3),
        first_step=FIRST_STEP, default_rtol=DEFAULT_RTOL, param_names=tuple(PARAM_NAMES),
        check_params=check_rigid_shoes,
        sources=tuple(inspect.getfile(m) for m in (sys.modules[__name__], _exact_module,
                                                   _exact_free_module, _hl_module, _outputs_module,
                                                   _params_module, _sep_module)
                      + _sep_module.SOURCES),
        **fn)
