"""The one-case contract: a flight phase as ``solve_ivp`` takes it.

A model's one-case adaptor builds its phases from these (the way a batch
plug-in fills :class:`stagesep_core.engine.BatchModel`); the driver
(:func:`stagesep_core.runs.simulate`) integrates them and knows no model.  Events
are small callables with ``terminal`` and ``direction`` attributes, as
``scipy.integrate.solve_ivp`` expects.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

__all__ = ["Phase", "event"]


def event(fun: Callable, terminal: bool = True, direction: float = 0.0) -> Callable:
    """Mark ``fun(t, y)`` as a solve_ivp event (bound methods are wrapped)."""
    if not hasattr(fun, "__dict__") or hasattr(fun, "__self__"):
        method = fun

        def fun(t, y):
            return method(t, y)
        fun.__doc__ = method.__doc__
    fun.terminal = terminal
    fun.direction = direction
    return fun


@dataclass
class Phase:
    """One flight phase: ``rhs(t, y)``, its events, and ``outputs(t, Y) -> dict``.

    ``release`` is the event that ends the phase normally; ``stall`` (optional)
    ends it with :class:`stagesep_core.runs.simulate.SeparationStalled`.
    """

    number: int
    name: str
    rhs: Callable
    outputs: Callable
    release: Callable | None = None
    stall: Callable | None = None
    #: events where the right-hand side jumps or kinks (a spring's end of stroke, a thrust
    #: table's knots): the integration restarts there, each at most once
    kinks: tuple = ()
    #: events (falling) where a contact switches (issue 27: a compliant shoe's mode): the
    #: integration restarts there every time, from ``switch(t, y, fired)`` (the indices of
    #: the switches that fired), which flips the modes
    switches: tuple = ()
    switch: Callable | None = None
    #: largest spacing of the stored samples in this phase, s (None: the driver's)
    sample_step: float | None = None
    #: largest integration step, s (None: unbounded): a contact's switching function may
    #: leave 0 and come back within a short excursion, which a longer step would not see
    max_step: float | None = None
