"""A model as the batch engine takes it: plain functions with fixed signatures.

A model never edits the engine: it is a :class:`BatchModel` whose functions fill
the slots of :mod:`stagesep_core.engine.plugin` when :mod:`.build` compiles an
engine for it (the way numbalsoda takes a compiled ``rhs(t, u, du, p)``).
The built-in models' adaptors live in :mod:`stagesep_core.models`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class BatchModel:
    """A two- or three-phase separation model as an engine plug-in (the slots of :mod:`.plugin`).

    All functions must be numba-compilable (plain functions are compiled with
    ``numba.njit``); states and parameters are 1-D float64 arrays.

    Parameters
    ----------
    name : str
        Identifier (used in cache file names: letters, digits, underscore).
    n_phase1, n_phase2 : int
        Number of states of phase 1 and phase 2.
    columns : tuple of str
        Names of the values ``headline`` writes, in order.
    init1 : callable
        ``init1(P, y)`` fills the phase-1 state at t = 0.
    rhs1, rhs2 : callable
        ``rhs(t, y, P, dy)`` fills the derivatives.
    event1, event2 : callable
        ``event(t, y, P) -> float``; a phase ends where it changes sign
        (front-, rear-shoe release).
    to2 : callable
        ``to2(t, y1, P, y2)`` fills the phase-2 state from phase 1's final one.
    stall1, stall2 : callable or None
        ``stall(t, y, P) -> float``; if it falls through zero before the
        phase's event, the case is flagged as stalled (status 3 or 13).
    switch1, switch2 : callable or None
        ``switch(t, y, P, out)`` fills ``n_switch`` functions whose sign
        changes are kinks of the right-hand side (the shoe forces inside
        Eq. 26's |f|); used to aim a rejected step at the kink.
    next_break : callable or None
        ``next_break(t, P) -> float``: the first time after t at which the right-hand
        side kinks at a time known in advance (a thrust table's knot; inf: none); every
        phase's steps land on it instead of crossing it (None: no such times).
    n_jump : int
        The last ``n_jump`` switch functions of every phase (the same ones in each)
        are jumps of the right-hand side, not kinks: the engine keeps the side each
        step started on in ``P[n_params + k]`` (the right-hand side follows that
        side's smooth branch) and restarts the step where one crosses
        (:mod:`stagesep_core.engine.jumps`).
    default_rtol : float or None
        Relative tolerance when the caller gives none (None: the engine's
        :data:`~stagesep_core.engine.DEFAULT_RTOL`); chosen per model so that
        its headline numbers agree with the one-case path to < 1e-4.
    first_step : float or None
        First step of each phase, s; None: solve_ivp's heuristic (Hairer's),
        which starts far too small when states begin at zero with a tiny
        ``atol`` (s, roll, work here) and then needs ~5 steps to grow.
    obs1, obs2 : callable or None
        ``obs(t, y, P, out)`` fills the ``n_obs`` observables whose maximum over
        the phase is wanted (friction, tip-off moment, ...).
    n_obs1, n_obs2 : int
        Number of observables of each phase.
    headline : callable
        ``headline(t1, y1_end, y2_start, t2, y2_end, t3, y3_end, peaks1, peaks2, peaks3,
        P, out)`` fills one output row (``len(columns)`` values); without phase 3,
        t3 = t2 and ``y3_end``, ``peaks3`` are unused.
    n_phase3 : int
        Number of states of the optional phase 3 (0: no phase 3, the default).
    to3, rhs3, event3, obs3, n_obs3, stall3, switch3, n_switch3 :
        Phase 3's hand-off ``to3(t, y2, P, y3)`` and the same slots as phases 1-2;
        the phase runs from phase 2's event to ``event3``'s rising sign change
        (an event already >= 0 at its start makes it empty).
    check_params : callable or None
        ``check_params(P)`` (plain Python) raises ``InputError`` for a parameter
        array the model cannot represent; called by :meth:`BatchEngine.solve`.
    trust : callable or None
        ``trust(out, status)`` (plain Python) marks, in place, the completed rows
        whose numbers leave the model's domain (their status becomes non-zero,
        their outputs NaN); called by :meth:`BatchEngine.solve` on every result.
    sources : tuple of str
        Files whose content the compiled engine depends on (fingerprinted).
    param_names : tuple of str
        Layout of the parameter vector (for error messages and documentation).
    """

    name: str
    n_phase1: int
    n_phase2: int
    columns: tuple
    init1: Callable
    rhs1: Callable
    event1: Callable
    to2: Callable
    rhs2: Callable
    event2: Callable
    headline: Callable
    obs1: Callable | None = None
    obs2: Callable | None = None
    n_obs1: int = 0
    n_obs2: int = 0
    stall1: Callable | None = None
    stall2: Callable | None = None
    switch1: Callable | None = None
    switch2: Callable | None = None
    n_switch1: int = 0
    n_switch2: int = 0
    first_step: float | None = None
    default_rtol: float | None = None
    sources: tuple = ()
    param_names: tuple = ()
    n_phase3: int = 0
    to3: Callable | None = None
    rhs3: Callable | None = None
    event3: Callable | None = None
    obs3: Callable | None = None
    n_obs3: int = 0
    stall3: Callable | None = None
    switch3: Callable | None = None
    n_switch3: int = 0
    n_jump: int = 0
    next_break: Callable | None = None
    check_params: Callable | None = None
    trust: Callable | None = None


def noop_obs(t, y, P, out):
    """Default of an unused ``obs``/``switch`` slot."""


def noop_handoff(t, y_from, P, y_to):
    """Default of an unused hand-off slot (``to3``)."""


def no_break(t, P):
    """Default of the ``next_break`` slot: no kink at a time known in advance."""
    return math.inf


def never_stall(t, y, P):
    """Default of an unused ``stall`` slot: positive, so no stall is ever found."""
    return 1.0
