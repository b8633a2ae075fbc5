"""Event location on the dense output, and aiming a rejected step at a kink.

Events: a sign change of ``event(t, y)`` (or of a jump's switch function,
:mod:`.jumps`) over an accepted step is located on the step's dense output
(Illinois regula falsi to 4 eps in the step fraction), as ``solve_ivp`` does
with brentq.  Kinks: Eq. (26)'s |f| has a kink where a
shoe force changes sign; the root of a parabola through the switch values
aims the next attempt at it.
"""

from __future__ import annotations

import math

from .dense import dense_eval
from .plugin import model_event, model_switch
from .tableau import EVENT_XTOL


def locate_event(phase, which, t, y, h, g0, g1, P, F, y_out, buf):
    """Event time in (t, t+h] on the dense output F of the step; leaves
    y(t_e) (interpolated, as solve_ivp does) in y_out.

    ``which`` < 0: the phase's event; else the root of switch function ``which``
    (``buf``: scratch for the switch values)."""
    a = 0.0
    ga = g0
    b = 1.0
    gb = g1
    side = 0
    th = 1.0
    th_prev = -1.0
    for _ in range(200):
        th = (a * gb - b * ga) / (gb - ga)
        if not (a < th < b):
            th = 0.5 * (a + b)
        dense_eval(F, y, th, y_out)
        if which < 0:
            gt = model_event(phase, t + th * h, y_out, P)
        else:
            model_switch(phase, t + th * h, y_out, P, buf)
            gt = buf[which]
        if gt == 0.0 or abs(th - th_prev) <= EVENT_XTOL or (b - a) <= EVENT_XTOL:
            break
        th_prev = th
        if (gt > 0.0) == (gb > 0.0):
            b = th
            gb = gt
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            a = th
            ga = gt
            if side == 1:
                gb *= 0.5
            side = 1
    return t + th * h


def kink_root(ta, sa, tb, sb, tc, sc, have_a):
    """Step fraction in (0, 1] of (tb, tc] where a switch function crosses zero:
    root of the parabola through (ta, sa), (tb, sb), (tc, sc) (sb, sc of
    opposite signs), or of the chord without a previous point."""
    h = tc - tb
    lin = sb / (sb - sc)
    if not have_a or ta >= tb:
        return lin
    # s(x) = sb + b1 x + a2 x (x - 1) on x = (t - tb) / h, through the three points
    b1 = sc - sb
    xa = (ta - tb) / h
    den = xa * (xa - 1.0)
    if den == 0.0:
        return lin
    a2 = (sa - sb - b1 * xa) / den
    if a2 == 0.0:
        return lin
    # a2 x^2 + (b1 - a2) x + sb = 0, root in (0, 1)
    bq = b1 - a2
    disc = bq * bq - 4.0 * a2 * sb
    if disc < 0.0:
        return lin
    sq = math.sqrt(disc)
    q = -0.5 * (bq + (sq if bq >= 0.0 else -sq))
    best = 2.0
    if q != 0.0:
        r1 = q / a2
        r2 = sb / q
        if 0.0 < r1 <= 1.0 and r1 < best:
            best = r1
        if 0.0 < r2 <= 1.0 and r2 < best:
            best = r2
    return best if best <= 1.0 else lin
