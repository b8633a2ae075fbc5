"""Step-size control: one accepted step, with a rejected step re-aimed at a kink.

``solve_ivp``'s controller (scipy ``RungeKutta._step_impl``) plus one addition:
the friction of Eq. (26), μ(|f1| + |f2| + |g1| + |g2|), has a kink wherever a
shoe force changes sign; a step rejected across one is re-aimed at the kink
(root of a parabola through the switch values) instead of being shrunk
blindly -- a step that ends at a kink is smooth, so it passes, and the one
after it starts past the kink.  That saves about a third of the steps.  A kink
at a time known in advance (a thrust table's knot: the model's ``next_break``)
is not aimed at but landed on: a step never crosses it.
"""

from __future__ import annotations

import numpy as np

from .events import kink_root
from .plugin import model_switch, next_break
from .step import error_norm, rk_step
from .tableau import ERR_EXP, KINK_AIMS, KINK_MIN, KINK_OVERSHOOT, MAX_FACTOR, MIN_FACTOR, SAFETY


def accepted_step(phase, t, y, f, h_abs, t_max, P, rtol, atol, K, ytmp, y_new, f_new,
                  yv, fv, nsw, sw, swn, swa, ta, have_a):
    """Take one accepted step from (t, y) with derivative f.

    Fills y_new, f_new (and the stages K).  Returns (t_new, h_abs for the next
    step, status): status 0, or 2 when the step size underflows.  ``nsw``: the
    number of kink switches (the first ones; the jumps after them, :mod:`.jumps`,
    are not aimed at: the right-hand side is smooth across them within a step).
    """
    min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
    if h_abs < min_step:
        h_abs = min_step
    t_break = next_break(t, P)          # a kink at a fixed time: the step lands on it
    if t_break - t <= min_step:
        t_break = np.inf
    rejected = False
    kink_try = False
    n_aims = 0
    h_resume = 0.0
    t_new = t
    while True:
        if h_abs < min_step:
            return t_new, h_abs, 2
        h = h_abs
        t_new = t + h
        if t_new > t_max:
            t_new = t_max
            h = t_new - t
            h_abs = abs(h)
        if t_new > t_break:
            # land on it; the step after it resumes with the step size wanted before
            t_new = t_break
            h = t_new - t
            if h_resume == 0.0:
                h_resume = h_abs
            h_abs = abs(h)
            kink_try = True
        rk_step(phase, t, y, f, h, P, K, ytmp, y_new, f_new)
        en = error_norm(K, h, y, y_new, rtol, atol, yv, fv)
        if en < 1.0:
            if en == 0.0:
                factor = MAX_FACTOR
            else:
                factor = min(MAX_FACTOR, SAFETY * en ** ERR_EXP)
            if rejected:
                factor = min(1.0, factor)
            h_abs *= factor
            if kink_try:
                # stepped onto a kink: resume with the step size wanted before it
                h_abs = max(h_abs, h_resume)
            return t_new, h_abs, 0
        h_abs *= max(MIN_FACTOR, SAFETY * en ** ERR_EXP)
        kink_try = False
        if nsw > 0 and n_aims < KINK_AIMS:
            # Kink time: root of the parabola through the switch values at the
            # previous and current points and the rejected end.
            n_aims += 1
            model_switch(phase, t_new, y_new, P, swn)
            th_k = 2.0
            for k in range(nsw):
                if (sw[k] > 0.0 and swn[k] <= 0.0) or (sw[k] < 0.0 and swn[k] >= 0.0):
                    th = kink_root(ta, swa[k], t, sw[k], t_new, swn[k], have_a)
                    if th < th_k:
                        th_k = th
            if KINK_MIN < th_k < 1.0:
                if h_resume == 0.0:
                    h_resume = h
                h_abs = th_k * h * (1.0 + KINK_OVERSHOOT)
                kink_try = True
        rejected = True
