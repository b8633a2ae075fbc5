"""The phase loop: integrate one flight phase from its start to its event.

Each accepted step is checked for the phase's event (rising sign change,
located on the dense output: the phase ends at the interpolated state, as
``solve_ivp`` does) and for a stall (falling sign change of the stall
function before the event: the sliding stopped, the separation binds);
the observables' peak brackets are updated and refined at the end.
"""

from __future__ import annotations

import numpy as np

from .control import accepted_step
from .dense import dense_stages
from .events import locate_event
from .peaks import close_brackets, new_brackets, refine_peaks, track_peaks
from .plugin import FIRST_STEP, model_event, model_obs, model_rhs, model_sizes, model_stall, \
    model_switch
from .step import initial_step
from .tableau import MAX_STEPS, N_STAGES

#: Status codes of a phase (the case loop adds 10 for phase 2, 20 for phase 3).
PHASE_OK, PHASE_NO_EVENT, PHASE_STEP_UNDERFLOW, PHASE_STALLED, PHASE_STEP_LIMIT = 0, 1, 2, 3, 4


def run_phase(phase, t0, y0, P, rtol, atol, t_max, refine, peaks, y_end):
    """Integrate one phase from (t0, y0) to its event; fill ``peaks`` and ``y_end``.

    Returns (t_event, n_steps, status), status one of ``PHASE_*``.
    """
    n = y0.shape[0]
    nobs, nsw = model_sizes(phase)
    sw, swn, swa = np.empty((3, max(nsw, 1)))        # switch values: b, c, a
    K = np.empty((N_STAGES + 4, n))    # 13 stages + 3 of the dense output
    F_ev = np.empty((7, n))            # dense output of the step holding the event
    ev_t0 = np.nan
    ev_t1 = np.nan
    y = y0.copy()
    # states and derivatives: work, current (b), new (c), probe, previous sample (a)
    ytmp, f, y_new, f_new, yv, fv, ya, fa = np.empty((8, n))
    ov, oa, ob, oc = np.empty((4, max(nobs, 1)))     # observables: probe, a, b, c
    t = t0
    model_rhs(phase, t, y, P, f)
    model_obs(phase, t, y, P, ob)
    brt, bry = new_brackets(nobs, n, ob)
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
                                             ytmp, y_new, f_new, yv, fv, nsw, sw, swn, swa,
                                             ta, have_a)
        if status != PHASE_OK:
            break
        n_steps += 1
        g_new = model_event(phase, t_new, y_new, P)
        gs_new = model_stall(phase, t_new, y_new, P)
        crossed = g < 0.0 and g_new >= 0.0        # rising, as solve_ivp's direction=+1
        if crossed:
            h_step = t_new - t
            dense_stages(phase, t, y, f, y_new, f_new, h_step, P, K, ytmp, F_ev)
            ev_t0 = t
            ev_t1 = t + h_step
            t_new = locate_event(phase, t, y, h_step, g, g_new, P, F_ev, yv)
            for i in range(n):
                y_new[i] = yv[i]
            model_rhs(phase, t_new, y_new, P, f_new)
            gs_new = model_stall(phase, t_new, y_new, P)
        if gs > 0.0 and gs_new <= 0.0:
            # falling stall event before (or at) the release: the sliding stopped
            status = PHASE_STALLED
            break
        model_obs(phase, t_new, y_new, P, oc)
        track_peaks(nobs, have_a, ta, ya, fa, oa, t, y, f, ob, t_new, oc, brt, bry)
        # shift a <- b <- c
        ta = t
        for i in range(n):
            ya[i] = y[i]
            fa[i] = f[i]
            y[i] = y_new[i]
            f[i] = f_new[i]
        for j in range(nobs):
            oa[j] = ob[j]
            ob[j] = oc[j]
        have_a = True
        t = t_new
        g = g_new
        gs = gs_new
        if nsw > 0:
            for k in range(nsw):
                swa[k] = sw[k]
            model_switch(phase, t, y, P, sw)
        if crossed:
            break
        if t >= t_max:
            status = PHASE_NO_EVENT
            break
        if n_steps >= MAX_STEPS:
            status = PHASE_STEP_LIMIT
            break
    close_brackets(nobs, have_a, ta, ya, fa, t, y, f, ob, brt, bry)
    refine_peaks(phase, nobs, refine and status == PHASE_OK, brt, bry, ev_t0, ev_t1, t, ya,
                 F_ev, P, K, ytmp, yv, fv, ov, peaks)
    for i in range(n):
        y_end[i] = y[i]
    return t, n_steps, status
