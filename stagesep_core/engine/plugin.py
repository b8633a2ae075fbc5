"""The model's slots: what a plug-in (:class:`~stagesep_core.engine.model.BatchModel`) fills.

The engine functions call the model only through the names below.  They are
placeholders here; :mod:`stagesep_core.engine.build` compiles a copy of every
engine function whose globals bind these names to one model's functions and
sizes (nothing is assigned to this module at run time).  The dispatchers keep
the phase number a run-time integer, so each engine function is compiled once.

Signatures (all arrays 1-D float64; ``P`` is the case's parameter vector):
``init1(P, y)``, ``rhs1/rhs2(t, y, P, dy)``, ``event1/event2(t, y, P) -> float``,
``to2(t, y1, P, y2)``, ``stall1/stall2(t, y, P) -> float``, ``switch1/switch2(t, y, P, out)``,
``obs1/obs2(t, y, P, out)``, ``headline(t1, y1_end, y2_start, t2, y2_end, peaks1, peaks2, P, out)``.
"""

from __future__ import annotations


def _unbound(*args):
    raise RuntimeError("an engine function was called outside a built engine "
                       "(see stagesep_core.engine.build)")


init1 = rhs1 = event1 = to2 = rhs2 = event2 = headline = _unbound
obs1 = obs2 = stall1 = stall2 = switch1 = switch2 = _unbound
N_PHASE1 = N_PHASE2 = N_OBS1 = N_OBS2 = N_SWITCH1 = N_SWITCH2 = N_OUT = 0
FIRST_STEP = 0.0


def model_rhs(phase, t, y, P, dy):
    if phase == 1:
        rhs1(t, y, P, dy)
    else:
        rhs2(t, y, P, dy)


def model_event(phase, t, y, P):
    if phase == 1:
        return event1(t, y, P)
    return event2(t, y, P)


def model_stall(phase, t, y, P):
    if phase == 1:
        return stall1(t, y, P)
    return stall2(t, y, P)


def model_switch(phase, t, y, P, out):
    if phase == 1:
        switch1(t, y, P, out)
    else:
        switch2(t, y, P, out)


def model_obs(phase, t, y, P, out):
    if phase == 1:
        obs1(t, y, P, out)
    else:
        obs2(t, y, P, out)
