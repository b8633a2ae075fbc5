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
import sys

import numpy as np

from . import exact as _exact_module
from . import exact_free as _exact_free_module
from . import headline as _hl_module
from . import params as _params_module
from . import separation_forces as _sep_module
from .exact import (DS, FREE_SIZE, KANE_WORK, PHASE1_SIZE, PHASE2_SIZE, ROLL2, W_C, W_I1, W_SEP,
                    W_SHOE, W_TAU, W_W1, aft_end_free, aft_end_phase2, free_deriv, free_forces,
                    free_window, front_release, initial_momentum, initial_state, is_recontact,
                    kane, phase1_deriv, phase1_to_phase2, phase2_deriv, phase2_to_free_state,
                    rear_release, spring_work_free, spring_work_rails, stall)
from .exact_free import rotate as _rotate
from .exact_free import upper_initial_momentum
from .separation_forces import next_knot, spring_end, spring_extension
from ..inputs import outputs as _outputs_module
from ..inputs.layout import layout
from .headline import (EV, HEADLINE_KEYS, event_values, headline_row, lateral_rate, peak_slots,
                       take_peaks, tipoff_moment, vector_angle)
from .params import AFT_END, AFT_RADIUS, LOWER_THRUST0, N_SPRINGS, PARAM_NAMES, SEP_ON, UPPER_THRUST0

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
N_SEP_SWITCH = N_SPRING_JUMP


#: Each phase's peak observables (the engine keeps their maxima: ``pk1``, ``pk2``, ``pk3``); one
#: named like an event value (:data:`~stagesep_core.models.headline.EVENT_VALUES`) is that
#: event value (:func:`~stagesep_core.models.headline.take_peaks`).  Without the clearance
#: geometry the aft end's are -inf: never a peak candidate, so nothing is refined for them.
OBS1 = layout("ExactObs1", ("friction_peak1",))                          # Eq. (26)
OBS2 = layout("ExactObs2", ("lateral_rate_peak", "friction_peak2",     # upper axes; Eq. (26)
                            "tipoff_peak",                              # Eq. (61)
                            "excursion_phase2", "aft_circle_phase2"))   # aft end, circle
OBS3 = layout("ExactObs3", ("excursion_free", "aft_circle_free"))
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


def obs1(t, y, P, out):
    # friction force of phase 1, Eq. (26)
    wk = np.empty(KANE_WORK)
    kane(y, 1, P, wk, t)
    out[OBS1.friction_peak1] = wk[W_TAU]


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


def to3(t, y2, P, y3):
    phase2_to_free_state(t, y2, P, y3)


def obs3(t, y, P, out):
    out[OBS3.excursion_free] = -np.inf
    out[OBS3.aft_circle_free] = -np.inf
    if P[AFT_END] == P[AFT_END]:
        axial, excursion, far = aft_end_free(y, P)
        out[OBS3.excursion_free] = excursion
        out[OBS3.aft_circle_free] = far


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
    _pointing(wk, y2e, P, ev)
    recontact = False
    if P[SEP_ON] != 0.0:
        # issue 16: spring work at the end of the window; the window ended by a recontact?
        ev[EV.spring_work] = spring_work_rails(wk, P)
        if t3 > t2:
            ev[EV.spring_work] = spring_work_free(t3, y3e, P)
            recontact = is_recontact(t3, y3e, P)
        if recontact:
            ev[EV.t_recontact] = t3
    if P[AFT_END] == P[AFT_END] and not recontact:
        # phase 1: the geometric axes coincide, excursion 0, the circle at aft_radius
        ev[EV.excursion_max] = max(0.0, pk2[OBS2.excursion_phase2], pk3[OBS3.excursion_free])
        ev[EV.aft_circle_max] = max(P[AFT_RADIUS], pk2[OBS2.aft_circle_phase2],
                                    pk3[OBS3.aft_circle_free])
        ev[EV.t_exit] = t3
    headline_row(ev, P, out)


_ADAPTORS = ("_upper_body_rates", "_pointing", "_sep_switches", "init1", "switch1", "switch2",
             "switch3", "obs1", "obs2", "to3", "obs3", "headline", "next_break")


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
    return BatchModel(
        name="exact", n_phase1=PHASE1_SIZE, n_phase2=PHASE2_SIZE, columns=tuple(HEADLINE_KEYS),
        rhs1=phase1_deriv, rhs2=phase2_deriv, event1=front_release, event2=rear_release,
        to2=phase1_to_phase2, stall1=stall, stall2=stall,
        n_obs1=len(OBS1), n_obs2=len(OBS2), n_switch1=4 + N_SEP_SWITCH, n_switch2=2 + N_SEP_SWITCH,
        n_switch3=N_SEP_SWITCH, n_jump=N_SPRING_JUMP,
        n_phase3=FREE_SIZE, rhs3=free_deriv, event3=free_window, n_obs3=len(OBS3),
        first_step=FIRST_STEP, default_rtol=DEFAULT_RTOL, param_names=tuple(PARAM_NAMES),
        sources=tuple(inspect.getfile(m) for m in (sys.modules[__name__], _exact_module,
                                                   _exact_free_module, _hl_module, _outputs_module,
                                                   _params_module, _sep_module)
                      + _sep_module.SOURCES),
        **fn)
