"""Jumps of the right-hand side: each step integrates one smooth branch, and restarts at a jump.

A spring's end of stroke with its force still above 0 is a jump of the right-hand side.
A step across a jump fails the error test again and again: the controller shrinks it
to ~1e-7 s and regrows it, about 50 Runge-Kutta steps a jump.  Instead (discontinuity
locking; Hairer, Nørsett & Wanner, *Solving ODEs I*, Sec. II.6, "discontinuous
equations"), a model marks its last ``N_JUMP`` switch functions of every phase as jumps,
the same ones in each phase.  The engine keeps, for each, the side (+1 or -1) on which
the current step started, in the slots after the parameters (``P[n_params + k]``; 0 until
a case's first phase sets it), and the model's right-hand side follows that side's smooth
branch for the whole step (a spring keeps pushing past its stroke on the + side).  After
an accepted step whose end lies on the other side, the crossing is located on the step's
dense output (as an event), the step is cut there and the side flipped: the next step
starts on the new branch with the step size the controller chose, as at a phase hand-off.
Jumps that cross at the same point (four springs with the same stroke) flip together.
"""

from __future__ import annotations

from .dense import dense_eval, dense_stages
from .events import locate_event
from .plugin import N_JUMP, model_event, model_obs, model_rhs, model_switch


def init_sides(P, nsw, sw):
    """Sides not yet set (0: a new case) take the sign of their switch function (``sw``,
    the phase's switch values at its start): + when positive, else -."""
    s0 = P.shape[0] - N_JUMP
    j0 = nsw - N_JUMP
    for k in range(N_JUMP):
        if P[s0 + k] == 0.0:
            P[s0 + k] = 1.0 if sw[j0 + k] > 0.0 else -1.0


def start_sides(phase, t, y, P, nsw, sw, sda, sdb):
    """At a phase start: a new case's jumps take the side their switch functions are on
    (``sw``: filled here); ``sda``, ``sdb`` get the sides."""
    model_switch(phase, t, y, P, sw)
    init_sides(P, nsw, sw)
    copy_sides(P, sda)
    copy_sides(P, sdb)


def copy_sides(P, out):
    """The jumps' current sides (the slots after the parameters) into ``out``."""
    s0 = P.shape[0] - N_JUMP
    for k in range(N_JUMP):
        out[k] = P[s0 + k]


def set_sides(P, sides):
    """Set the jumps' sides from ``sides`` (to re-take a step on its own branch)."""
    s0 = P.shape[0] - N_JUMP
    for k in range(N_JUMP):
        P[s0 + k] = sides[k]


def crossed(side, g):
    """Whether the switch value ``g`` lies on the other side of its jump than ``side``."""
    return (g > 0.0) != (side > 0.0)


def restart_at_jump(phase, t, y, f, g, t_new, y_new, f_new, P, nsw, sw, swn, K, ytmp, F,
                    yv, buf, obs_jump):
    """Cut the accepted step (t, y) -> (t_new, y_new) at the first jump it crosses.

    ``sw``, ``swn``: the switch values at the step's start and end (K: its stages).
    A step whose phase event (value ``g`` at its start) comes before the jump is left
    whole: the phase ends first.  Otherwise y_new becomes the state at the jump
    (interpolated), the sides of the jumps crossed there flip, and f_new and swn are
    evaluated there on the new branch; ``obs_jump`` gets the observables there on the
    step's own branch (their limit from before the jump).  Returns (end of the (cut)
    step, whether it was cut).
    """
    s0 = P.shape[0] - N_JUMP
    j0 = nsw - N_JUMP
    first = -1
    for k in range(N_JUMP):
        if crossed(P[s0 + k], swn[j0 + k]):
            first = k
            break
    if first < 0:
        return t_new, False
    h = t_new - t
    dense_stages(phase, t, y, f, y_new, f_new, h, P, K, ytmp, F)
    best = -1
    t_best = t_new
    t_last = t_new
    for k in range(first, N_JUMP):
        g1 = swn[j0 + k]
        if not crossed(P[s0 + k], g1):
            continue
        if k > first and g1 == swn[j0 + first] and sw[j0 + k] == sw[j0 + first]:
            continue                      # the same function as the first (springs alike)
        # a start on the wrong side: the step began on this jump's root (just restarted)
        g0 = 0.0 if crossed(P[s0 + k], sw[j0 + k]) else sw[j0 + k]
        t_last = locate_event(phase, j0 + k, t, y, h, g0, g1, P, F, yv, buf)
        if best < 0 or t_last < t_best:
            best = k
            t_best = t_last
    if t_last != t_best:                   # yv holds a later root: locate the first again
        g0 = 0.0 if crossed(P[s0 + best], sw[j0 + best]) else sw[j0 + best]
        t_best = locate_event(phase, j0 + best, t, y, h, g0, swn[j0 + best], P, F, yv, buf)
    if g < 0.0 and model_event(phase, t_best, yv, P) >= 0.0:
        return t_new, False                # the phase's event comes first
    for i in range(y.shape[0]):
        y_new[i] = yv[i]
    model_obs(phase, t_best, y_new, P, obs_jump)
    model_switch(phase, t_best, y_new, P, buf)
    # flip every jump crossed in this step that is no farther from its root than the first
    reach = max(P[s0 + best] * buf[j0 + best], 0.0)
    for k in range(N_JUMP):
        side = P[s0 + k]
        if crossed(side, swn[j0 + k]) and side * buf[j0 + k] <= reach:
            P[s0 + k] = -side
    model_rhs(phase, t_best, y_new, P, f_new)
    model_switch(phase, t_best, y_new, P, swn)
    return t_best, True
