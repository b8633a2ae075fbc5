"""The model's slots: what a plug-in (:class:`~stagesep_core.engine.model.BatchModel`) fills.

The engine functions call the model only through the names below.  They are
placeholders here; :mod:`stagesep_core.engine.build` compiles a copy of every
engine function whose globals bind these names to one model's functions and
sizes (nothing is assigned to this module at run time).  The dispatchers keep
the phase number a run-time integer, so each engine function is compiled once.

Signatures (all arrays 1-D float64; ``P`` is the case's parameter vector; k = 1, 2, 3):
``init1(P, y)``, ``rhsk(t, y, P, dy)``, ``eventk(t, y, P) -> float``,
``to2(t, y1, P, y2)``, ``to3(t, y2, P, y3)``, ``stallk(t, y, P) -> float``,
``switchk(t, y, P, out)``, ``obsk(t, y, P, out)``, ``next_break(t, P) -> float``,
``headline(t1, y1_end, y2_start, t2, y2_end, t3, y3_end, peaks1, peaks2, peaks3, P, out)``.
With ``N_JUMP > 0`` the engine's ``P`` has ``N_JUMP`` slots after the parameters: the side
(+1 / -1) of each jump on which the current step started (:mod:`.jumps`).
Phase 3 (free flight after rear release, until its event) runs only when
``N_PHASE3 > 0``; otherwise t3 = t2 and ``y3_end``, ``peaks3`` are unused.
"""

from __future__ import annotations


def _unbound(*args):
    raise RuntimeError("an engine function was called outside a built engine "
                       "(see stagesep_core.engine.build)")


init1 = rhs1 = event1 = to2 = rhs2 = event2 = to3 = rhs3 = event3 = headline = _unbound
obs1 = obs2 = obs3 = stall1 = stall2 = stall3 = switch1 = switch2 = switch3 = _unbound
next_break = _unbound
N_PHASE1 = N_PHASE2 = N_PHASE3 = N_OBS1 = N_OBS2 = N_OBS3 = 0
N_SWITCH1 = N_SWITCH2 = N_SWITCH3 = N_OUT = 0
N_JUMP = 0       # the last N_JUMP switch functions of every phase are jumps (.jumps)
FIRST_STEP = 0.0


def model_rhs(phase, t, y, P, dy):
    if phase == 1:
        rhs1(t, y, P, dy)
    elif phase == 2:
        rhs2(t, y, P, dy)
    else:
        rhs3(t, y, P, dy)


def model_event(phase, t, y, P):
    if phase == 1:
        return event1(t, y, P)
    if phase == 2:
        return event2(t, y, P)
    return event3(t, y, P)


def model_stall(phase, t, y, P):
    if phase == 1:
        return stall1(t, y, P)
    if phase == 2:
        return stall2(t, y, P)
    return stall3(t, y, P)


def model_switch(phase, t, y, P, out):
    if phase == 1:
        switch1(t, y, P, out)
    elif phase == 2:
        switch2(t, y, P, out)
    else:
        switch3(t, y, P, out)


def model_obs(phase, t, y, P, out):
    if phase == 1:
        obs1(t, y, P, out)
    elif phase == 2:
        obs2(t, y, P, out)
    else:
        obs3(t, y, P, out)


def model_sizes(phase):
    """(number of observables, number of switch functions) of a phase."""
    if phase == 1:
        return N_OBS1, N_SWITCH1
    if phase == 2:
        return N_OBS2, N_SWITCH2
    return N_OBS3, N_SWITCH3
