"""The ``corrected`` reduced model as a batch-engine plug-in.

Phase 1 = all shoes on the rails (event: front-shoe release), phase 2 = rear
shoes only (event: rear-shoe release); states :data:`.reduced.PHASE1_STATES`,
:data:`.reduced.PHASE2_STATES`.  The adaptor functions below only move numbers
between the engine's arrays and the kernels of :mod:`.reduced`;
:func:`corrected_model` ties them to the compiled kernels.
"""

from __future__ import annotations

import inspect
import sys

from .._jit import bind_module
from ..engine.model import BatchModel
from . import headline as _hl_module
from . import params as _params_module
from . import reduced as _reduced_module
from ..inputs import outputs as _outputs_module
from ..inputs.layout import layout
from .headline import (EV, HEADLINE_KEYS, event_values, friction_force, headline_row,
                       lateral_rate, peak_slots, relative_angle, take_peaks, tipoff_moment)
from .compiled import kernel
from .params import DX0, MU, P0, PARAM_NAMES, Q0, R0, check_reduced
from .reduced import (PHASE1_STATES, PHASE2_STATES, combined_body_rates, corrected_phase1_forces,
                      corrected_phase1_rhs, corrected_phase2_forces, corrected_phase2_rhs,
                      front_release, phase1_to_phase2, rear_release)

__all__ = ["corrected_model"]

#: First step of each phase, s (the steps settle near 0.01-0.02 s at rtol 1e-8;
#: a too large first step is merely rejected).
FIRST_STEP = 2e-3


#: Each phase's peak observables, named like the event values they are (headline.take_peaks).
OBS1 = layout("CorrectedObs1", ("friction_peak1",))                              # Eq. (26)
OBS2 = layout("CorrectedObs2", ("lateral_rate_peak", "friction_peak2", "tipoff_peak"))
PEAKS1, PEAKS2 = peak_slots(OBS1), peak_slots(OBS2)


def init1(P, y):
    y[0] = P[P0]
    y[1] = P[Q0]
    y[2] = P[R0]
    y[3] = 0.0
    y[4] = P[DX0]
    y[5] = 0.0
    y[6] = 0.0


def rhs1(t, y, P, dy):
    d = corrected_phase1_rhs(t, y, P)
    for i in range(7):
        dy[i] = d[i]


def event1(t, y, P):
    return front_release(t, y, P)


def to2(t, y1, P, y2):
    z = phase1_to_phase2(y1)
    for i in range(13):
        y2[i] = z[i]


def rhs2(t, y, P, dy):
    d = corrected_phase2_rhs(t, y, P)
    for i in range(13):
        dy[i] = d[i]


def event2(t, y, P):
    return rear_release(t, y, P)


def stall1(t, y, P):
    return y[4]          # Δẋ: sliding stops (simulate's phase-1 stall event)


def stall2(t, y, P):
    return y[6]          # Δẋ in phase 2


def switch1(t, y, P, out):
    # the four shoe forces: kinks of μ(|f1| + |f2| + |g1| + |g2|), Eq. (26)
    p, q, r, s, dx = y[0], y[1], y[2], y[3], y[4]
    pdot, qdot, rdot, _ = combined_body_rates(p, q, r, s, dx, P)
    f1, f2, g1, g2 = corrected_phase1_forces(p, q, r, s, dx, pdot, qdot, rdot, P)
    out[0] = f1
    out[1] = f2
    out[2] = g1
    out[3] = g2


def switch2(t, y, P, out):
    f1, g1 = corrected_phase2_forces(y, P)
    out[0] = f1
    out[1] = g1


def obs1(t, y, P, out):
    # friction force of phase 1, Eq. (26)
    p, q, r, s, dx = y[0], y[1], y[2], y[3], y[4]
    pdot, qdot, rdot, _ = combined_body_rates(p, q, r, s, dx, P)
    f1, f2, g1, g2 = corrected_phase1_forces(p, q, r, s, dx, pdot, qdot, rdot, P)
    out[OBS1.friction_peak1] = friction_force(P[MU], f1, f2, g1, g2)      # Eq. (26)


def obs2(t, y, P, out):
    # upper lateral rate, friction, tip-off moment of phase 2
    f1, g1 = corrected_phase2_forces(y, P)
    out[OBS2.lateral_rate_peak] = lateral_rate(y[1], y[2])
    out[OBS2.friction_peak2] = friction_force(P[MU], f1, 0.0, g1, 0.0)    # Eq. (26), f2 = g2 = 0
    out[OBS2.tipoff_peak] = tipoff_moment(f1, g1, P)                      # Eq. (61)


def headline(t1, y1e, y2s, t2, y2e, t3, y3e, pk1, pk2, pk3, P, out):
    ev = event_values()
    ev[EV.t_front] = t1
    ev[EV.t_rear] = t2
    ev[EV.roll_front] = y2s[7]
    ev[EV.roll_rear] = y2e[7]
    ev[EV.q1_front] = y2s[1]
    ev[EV.r1_front] = y2s[2]
    ev[EV.p1_rear] = y2e[0]
    ev[EV.q1_rear] = y2e[1]
    ev[EV.r1_rear] = y2e[2]
    ev[EV.q2_rear] = y2e[3]
    ev[EV.r2_rear] = y2e[4]
    ev[EV.relative_angle_rear] = relative_angle(y2e[8], y2e[9])
    ev[EV.dx_rear] = y2e[6]
    take_peaks(pk1, PEAKS1, ev)
    take_peaks(pk2, PEAKS2, ev)
    headline_row(ev, P, out)


_ADAPTORS = ("init1", "rhs1", "event1", "to2", "rhs2", "event2", "stall1", "stall2",
             "switch1", "switch2", "obs1", "obs2", "headline")
_KERNELS = ("corrected_phase1_rhs", "corrected_phase2_rhs", "front_release", "rear_release",
            "phase1_to_phase2", "combined_body_rates", "corrected_phase1_forces",
            "corrected_phase2_forces", "friction_force", "lateral_rate", "tipoff_moment",
            "relative_angle", "headline_row", "event_values", "take_peaks")


def _check_corrected(P):
    check_reduced(P, "corrected")


def corrected_model():
    """The ``corrected`` reduced model as a :class:`~stagesep_core.engine.BatchModel`.

    Output columns are :data:`~stagesep_core.models.headline.HEADLINE_KEYS`.
    """
    if len(PHASE1_STATES) != 7 or len(PHASE2_STATES) != 13:
        raise RuntimeError("stagesep_core.models.reduced state layout changed; update batch_reduced.py")
    fn = bind_module(sys.modules[__name__], {k: kernel(k) for k in _KERNELS}, _ADAPTORS)
    return BatchModel(
        name="corrected", n_phase1=len(PHASE1_STATES), n_phase2=len(PHASE2_STATES),
        columns=tuple(HEADLINE_KEYS), n_obs1=len(OBS1), n_obs2=len(OBS2), n_switch1=4, n_switch2=2,
        first_step=FIRST_STEP, param_names=tuple(PARAM_NAMES), check_params=_check_corrected,
        sources=tuple(inspect.getfile(m) for m in (sys.modules[__name__], _reduced_module,
                                                   _hl_module, _outputs_module, _params_module)),
        **fn)
