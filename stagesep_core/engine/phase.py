"""The phase loop: integrate one flight phase from its start to its event.

Each accepted step is checked for the phase's event (rising sign change,
located on the dense output: the phase ends at the interpolated state, as
``solve_ivp`` does), for a jump of the right-hand side (the step is cut
there, :mod:`.jumps`) and for a stall (falling sign change of the stall
function before the event: the sliding stopped, the separation binds);
the observables' peak brackets are updated and refined at the end.
"""

from __future__ import annotations

import numpy as np

from .control import accepted_step
from .dense import dense_stages
from .events import locate_event
from .jumps import copy_sides, restart_at_jump, start_sides
from .peaks import close_brackets, new_brackets, refine_peaks, track_peaks
from .plugin import FIRST_STEP, N_JUMP, model_event, model_obs, model_rhs, model_sizes, \
    model_stall, model_switch
from .step import initial_step
from .tableau import MAX_STEPS, N_STAGES

#: Status codes of a phase (the case loop adds 10 for phase 2, 20 for phase 3).
PHASE_OK, PHASE_NO_EVENT, PHASE_STEP_UNDERFLOW, PHASE_STALLED, PHASE_STEP_LIMIT = 0, 1, 2, 3, 4


def end_at_event(phase, t, y, f, g, g_new, t_new, y_new, f_new, P, K, ytmp, F_ev, yv, swv):
    """The phase's event in the step (t, y) -> (t_new, y_new) (values g, g_new): located
    on the step's dense output (left in F_ev); y_new and f_new become the state there.
    Returns the event time."""
    h_step = t_new - t
    dense_stages(phase, t, y, f, y_new, f_new, h_step, P, K, ytmp, F_ev)
    t_e = locate_event(phase, -1, t, y, h_step, g, g_new, P, F_ev, yv, swv)
    for i in range(y.shape[0]):
        y_new[i] = yv[i]
    model_rhs(phase, t_e, y_new, P, f_new)
    return t_e


def shift_samples(n, nobs, ya, fa, y, f, y_new, f_new, oa, ob, oc, sda, sdb, P):
    """After an accepted step, shift the samples a <- b <- c (states, derivatives,
    observables, and the jumps' sides each step started on)."""
    for i in range(n):
        ya[i] = y[i]
        fa[i] = f[i]
        y[i] = y_new[i]
        f[i] = f_new[i]
    for j in range(nobs):
        oa[j] = ob[j]
        ob[j] = oc[j]
    for k in range(N_JUMP):
        sda[k] = sdb[k]
    copy_sides(P, sdb)


def run_phase(phase, t0, y0, P, rtol, atol, t_max, refine, peaks, y_end):
    """Integrate one phase from (t0, y0) to its event; fill ``peaks`` and ``y_end``.

    Returns (t_event, n_steps, status), status one of ``PHASE_*``.
    """
    n = y0.shape[0]
    nobs, nsw = model_sizes(phase)
    sw, swn, swa, swv = np.empty((4, max(nsw, 1)))   # switch values: b, c, a, probe
    K = np.empty((N_STAGES + 4, n))    # 13 stages + 3 of the dense output
    F_ev = np.empty((7, n))            # dense output of the step holding the event
    ev_t0 = np.nan
    ev_t1 = np.nan
    y = y0.copy()
    # states and derivatives: work, current (b), new (c), probe, previous sample (a)
    ytmp, f, y_new, f_new, yv, fv, ya, fa = np.empty((8, n))
    ov, oa, ob, oc, oj = np.empty((5, max(nobs, 1)))     # observables: probe, a, b, c, jump
    sda, sdb = np.empty((2, max(N_JUMP, 1)))     # sides of the steps from a and from b
    t = t0
    if N_JUMP > 0:
        start_sides(phase, t, y, P, nsw, sw, sda, sdb)
    model_rhs(phase, t, y, P, f)
    model_obs(phase, t, y, P, ob)
    brt, bry, brs = new_brackets(nobs, n, ob)
    g = model_event(phase, t, y, P)
    gs = model_stall(phase, t, y, P)
    if g >= 0.0:
        # Already at the event (e.g. zero phase-1 travel): the phase is empty.
        for j in range(nobs):
            peaks[j] = ob[j]
        for i in range(n):
            y_end[i] = y[i]
        return t, 0, PHASE_OK
    if FIRST_STEP > 0.0:
        h_abs = min(FIRST_STEP, t_max - t)
    else:
        h_abs = initial_step(phase, t, y, f, P, t_max - t, rtol, atol, y_new, f_new)
    model_switch(phase, t, y, P, sw)
    ta = t
    have_a = False
    n_steps = 0
    status = PHASE_OK
    while True:
        t_new, h_abs, status = accepted_step(phase, t, y, f, h_abs, t_max, P, rtol, atol, K,
                                             ytmp, y_new, f_new, yv, fv, nsw - N_JUMP, sw, swn,
                                             swa, ta, have_a)
        if status != PHASE_OK:
            break
        n_steps += 1
        jumped = False
        if N_JUMP > 0:
            model_switch(phase, t_new, y_new, P, swn)
            t_new, jumped = restart_at_jump(phase, t, y, f, g, t_new, y_new, f_new, P, nsw, sw,
                                            swn, K, ytmp, F_ev, yv, swv, oj)
        g_new = model_event(phase, t_new, y_new, P)
        gs_new = model_stall(phase, t_new, y_new, P)
        crossed = g < 0.0 and g_new >= 0.0        # rising, as solve_ivp's direction=+1
        if crossed:
            ev_t0 = t
            ev_t1 = t + (t_new - t)
            t_new = end_at_event(phase, t, y, f, g, g_new, t_new, y_new, f_new, P, K, ytmp,
                                 F_ev, yv, swv)
            gs_new = model_stall(phase, t_new, y_new, P)
        if gs > 0.0 and gs_new <= 0.0:
            # falling stall event before (or at) the release: the sliding stopped
            status = PHASE_STALLED
            break
        model_obs(phase, t_new, y_new, P, oc)
        # at a jump the observables' sample is the limit from the step's own side
        track_peaks(nobs, have_a, ta, ya, fa, oa, t, y, f, ob, t_new, oj if jumped else oc,
                    brt, bry, sda, sdb, brs)
        ta = t
        shift_samples(n, nobs, ya, fa, y, f, y_new, f_new, oa, ob, oc, sda, sdb, P)
        have_a = True
        t = t_new
        g = g_new
        gs = gs_new
        if nsw > 0:
            for k in range(nsw):
                swa[k] = sw[k]
            if N_JUMP > 0 and not crossed:
                for k in range(nsw):     # already evaluated at this point
                    sw[k] = swn[k]
            else:
                model_switch(phase, t, y, P, sw)
        if crossed:
            break
        if t >= t_max:
            status = PHASE_NO_EVENT
            break
        if n_steps >= MAX_STEPS:
            status = PHASE_STEP_LIMIT
            break
    close_brackets(nobs, have_a, ta, ya, fa, t, y, f, ob, brt, bry, sda, brs)
    refine_peaks(phase, nobs, refine and status == PHASE_OK, brt, bry, brs, ev_t0, ev_t1, t,
                 ya, F_ev, P, K, ytmp, yv, fv, ov, peaks)
    for i in range(n):
        y_end[i] = y[i]
    return t, n_steps, status
