"""One separation through phase 1, phase 2 and free flight: the solve_ivp driver.

Each flight phase is its own :class:`~stagesep_core.models.phases.Phase`
(right-hand side, terminal events, outputs), built by the model's one-case
adaptor from the model table (:mod:`stagesep_core.models.table`); phases are
joined by named hand-offs (``phase1_to_phase2``, ``phase2_to_free``), never by
``if t > t_sep`` inside one right-hand side.  Events are located by solve_ivp's
root finder on the dense output (to solver precision).  This module knows no model.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..models.phases import Phase
from ..models.table import DEFAULT_MODEL, MODELS, model_entry
from ..inputs.parameters import InputError, as_number, check_tolerances
from .result import SeparationResult
from ..inputs.vehicle import Vehicle

__all__ = ["simulate", "MODELS", "SeparationStalled", "Phase", "build_phases"]

HISTORY_FIELDS = ("p1", "q1", "r1", "p2", "q2", "r2", "f1", "f2", "g1", "g2",
                  "friction", "dx", "l3", "relative_angle", "roll")


class SeparationStalled(RuntimeError):
    """The stages stopped sliding before the rear shoes came free (binding).

    Attributes
    ----------
    phase : int
        The phase that stalled: 1 (all shoes on) or 2 (rear shoes only).
    """

    def __init__(self, message: str, phase: int | None = None):
        super().__init__(message)
        self.phase = phase


def build_phases(vehicle: Vehicle, model: str):
    """The model's one-case adaptor (from the model table), whose ``phase1()``,
    ``phase2()``, ``free()`` build the phases."""
    return model_entry(model).one_case(vehicle)


def _solve_with_kinks(phase: Phase, t0, y0, t_end, rtol, atol, events):
    """solve_ivp restarted at each kink of ``phase.kinks`` (each fires once): the
    pieces' dense outputs joined into one callable, the last piece's solution, and the
    restart times (the pieces' joints)."""
    kinks, switches = list(phase.kinks), list(phase.switches)
    bound = {} if phase.max_step is None else {"max_step": phase.max_step}
    pieces = []
    done = []           # times of the kinks that end the separation system's action
    while True:
        sol = solve_ivp(phase.rhs, (t0, t_end), y0, method="DOP853", rtol=rtol, atol=atol,
                        events=(events + kinks + switches) or None, dense_output=True,
                        **bound)
        pieces.append(sol)
        main = any(len(sol.t_events[i]) for i in range(len(events)))
        fired = [k for i, k in enumerate(kinks) if len(sol.t_events[len(events) + i])]
        flips = [i for i in range(len(switches))
                 if len(sol.t_events[len(events) + len(kinks) + i])]
        done += [sol.t[-1] for k in fired if getattr(k, "ends_separation", False)]
        if sol.status != 1 or main or not (fired or flips):
            break
        t0, y0 = sol.t[-1], sol.y[:, -1]
        if flips:                      # a contact switched: the model flips its mode
            y0 = phase.switch(t0, y0, flips)
        kinks = [k for k in kinks if k not in fired]
    if len(pieces) == 1:
        return sol, sol.sol, np.empty(0), done
    ends = np.array([p.t[-1] for p in pieces])
    fns = [p.sol for p in pieces]

    def dense(ts):
        ts = np.atleast_1d(ts)
        which = np.minimum(np.searchsorted(ends, ts), len(fns) - 1)
        out = np.empty((len(y0), len(ts)))
        for w in np.unique(which):     # each piece evaluates its own samples at once
            out[:, which == w] = fns[w](ts[which == w])
        return out
    return sol, dense, ends[:-1], done


def _integrate(phase: Phase, t0, y0, t_end, rtol, atol, max_output_step, stopper="friction"):
    events = [e for e in (phase.release, phase.stall) if e is not None]
    joints = np.empty(0)
    done = []
    if phase.kinks or phase.switches:
        sol, dense, joints, done = _solve_with_kinks(phase, t0, y0, t_end, rtol, atol, events)
        sol.sol = dense
        sol.t_events = (sol.t_events or [])[:len(events)]   # None: no event was left
    else:
        sol = solve_ivp(phase.rhs, (t0, t_end), y0, method="DOP853", rtol=rtol, atol=atol,
                        events=events or None, dense_output=True)
    if sol.status == -1:
        raise RuntimeError(f"integration failed in phase {phase.number}: {sol.message}")
    t1 = sol.t[-1]
    y1 = sol.y[:, -1]
    released = phase.release is not None and len(sol.t_events[0]) > 0
    if phase.stall is not None and len(sol.t_events[len(events) - 1]) > 0 and not released:
        raise SeparationStalled(
            f"separation stalled (binding) in phase {phase.number} at t = {t1:.4f} s: "
            f"{stopper} stopped the sliding before the shoes came free", phase=phase.number)
    if phase.release is not None and not released:
        raise RuntimeError(f"phase {phase.number} did not end by t = {t_end:g} s")
    if phase.sample_step is not None:
        max_output_step = min(max_output_step, phase.sample_step)
    n = max(2, int(np.ceil((t1 - t0) / max_output_step)) + 1)
    ts = np.linspace(t0, t1, n)
    joints = joints[(joints > t0) & (joints < t1)]
    if joints.size:     # a sample on each side of a restart: a force that jumps there (a
        # spring's end of stroke) shows both values, and a peak of a few microseconds
        # between two restarts is not stepped over by the uniform samples
        ts = np.union1d(ts, np.concatenate([np.nextafter(joints, -np.inf),
                                            np.nextafter(joints, np.inf)]))
    Y = sol.sol(ts)
    Y[:, 0], Y[:, -1] = y0, y1
    return ts, Y, t1, y1, max(done, default=float("nan"))


def simulate(vehicle: Vehicle, model: str = DEFAULT_MODEL, *, free_flight_time: float = 0.2,
             rtol: float | None = None, atol: float = 1e-12, max_output_step: float = 1e-3,
             t_max: float = 60.0) -> SeparationResult:
    """Simulate one separation: phase 1, phase 2, then free flight.

    Parameters
    ----------
    vehicle : Vehicle
        Stages, guides and initial conditions (e.g. ``scanner(case=1)``).
    model : {"exact", "longren", "corrected"}
        Which equations to integrate (see ``docs/models.md``).
    free_flight_time : float
        Time simulated after rear-shoe release, s (>= 0).  When the vehicle gives the
        clearance geometry (``exact`` model), free flight runs at least until the aft
        end leaves the lower stage's bore (``t_aft_end_exit`` of the result).
    rtol, atol : float
        Integrator tolerances (DOP853); ``rtol=None``: the model's (model table, 1e-10).
    max_output_step : float
        Largest spacing of the stored samples, s.
    t_max : float
        Give up if a phase has not ended by this time, s.

    Returns
    -------
    SeparationResult

    Raises
    ------
    InputError
        For an unknown model or a bad numeric option.
    SeparationStalled
        If friction stops the sliding before the rear shoes come free.
    """
    if not isinstance(vehicle, Vehicle):
        raise InputError("vehicle", type(vehicle).__name__, "must be a stagesep_core.Vehicle")
    entry = model_entry(model)
    rtol, atol = check_tolerances(entry.rtol if rtol is None else rtol, atol)
    # Bounds keep the work finite: at most 1e7 stored samples a phase.
    for name, value, lo, hi in (("free_flight_time", free_flight_time, 0.0, 1e3),
                                ("max_output_step", max_output_step, 1e-6, 1.0),
                                ("t_max", t_max, 1e-3, 1e4)):
        x = as_number(name, value)
        if not (np.isfinite(x) and lo <= x <= hi):
            raise InputError(name, value, f"must be a finite number in [{lo:g}, {hi:g}] s")
    if max(t_max, free_flight_time) > 1e7 * max_output_step:
        raise InputError("max_output_step", max_output_step,
                         f"must be >= max(t_max, free_flight_time) / 1e7 = "
                         f"{max(t_max, free_flight_time) / 1e7:g} s (stored samples)")
    m = entry.one_case(vehicle)
    sep = vehicle.separation
    thrust = sep is not None and (sep.lower_thrust is not None or sep.upper_thrust is not None)
    stopper = {(True, False): "friction", (False, True): "thrust",
               (True, True): "friction and thrust"}.get(
        (vehicle.conditions.mu > 0.0, thrust), "friction")   # what can stop the sliding
    pieces = []
    done = []               # when the kinks that end the separation system's action fired
    y = m.initial_state()
    t = 0.0
    # Phase 1 (skipped when the front shoes start at the rail end).
    p1 = m.phase1()
    if vehicle.guide.phase1_travel > 0.0:
        ts, Y, t, y, t_done = _integrate(p1, t, y, t_max, rtol, atol, max_output_step, stopper)
        done.append(t_done)
    else:
        ts, Y = np.array([0.0]), y[:, None]
    pieces.append((1, ts, p1.outputs(ts, Y)))
    t_front = t
    # Hand-off: front shoes free.
    y = m.phase1_to_phase2(y)
    p2 = m.phase2()
    ts, Y, t, y, t_done = _integrate(p2, t, y, t + t_max, rtol, atol, max_output_step, stopper)
    done.append(t_done)
    pieces.append((2, ts, p2.outputs(ts, Y)))
    t_rear = t
    # Hand-off: rear shoes free.
    y = m.phase2_to_free(y)
    p3 = m.free()
    t_exit = t_recontact = float("nan")
    t_window = t_rear
    watch = {}
    exited = False
    while p3.release is not None:
        # Free flight until the free-flight event (the aft-end exit: the clearance window;
        # with a separation system the recontact watch, issue 23, in legs: the adaptor says
        # what ended each and what comes next), then the rest of free_flight_time without
        # repeating the end sample (nothing jumps there).
        if p3.release(t, y) < 0.0:
            ts, Y, t, y, t_done = _integrate(p3, t, y, t + t_max, rtol, atol, max_output_step)
            keep = slice(1, None) if pieces[-1][0] == 3 else slice(None)
            pieces.append((3, ts[keep], p3.outputs(ts[keep], Y[:, keep])))
            done.append(t_done)
        end = m.free_end(t, y, exited) if hasattr(m, "free_end") else None
        if end is None:
            t_exit = t if vehicle.has_clearance_geometry else t_exit
        else:
            t_exit = end.t_exit if end.then is not None or not exited else t_exit
            t_recontact = end.t_recontact
            watch = {"watch_outcome": end.outcome, "closing_velocity": end.closing_velocity}
        exited = exited or (end is not None and end.then is not None)
        t_window = t
        p3.release = None if end is None else end.then
    if t_rear + free_flight_time > t:
        ts, Y, t, y, _ = _integrate(p3, t, y, t_rear + free_flight_time, rtol, atol,
                                    max_output_step)
        keep = slice(1, None) if pieces[-1][0] == 3 else slice(None)
        pieces.append((3, ts[keep], p3.outputs(ts[keep], Y[:, keep])))
    done = [x for x in done if x == x]
    watch["t_separation_complete"] = max([t_rear] + done)
    return _assemble(vehicle, model, pieces, t_front, t_rear, t_exit, t_recontact, t_window,
                     **watch)


def _assemble(vehicle, model, pieces, t_front, t_rear, t_exit=float("nan"),
              t_recontact=float("nan"), t_window=float("nan"), **watch):
    """Join the phases' outputs into one :class:`SeparationResult`."""
    optional = ("energy", "friction_work", "angular_momentum", "constraint_residual",
                "upper_angular_momentum", "aft_axial", "aft_excursion", "aft_circle_max",
                "spring_work", "shoe_impacts", "watch_gap", "watch_gap_speed")
    keys = list(HISTORY_FIELDS) + [k for k in optional if k in pieces[0][2]]
    cols = {key: np.concatenate([np.broadcast_to(np.asarray(out[key], dtype=float),
                                                 (len(ts),) + np.shape(out[key])[1:])
                                 for _, ts, out in pieces]) for key in keys}
    t = np.concatenate([ts for _, ts, _ in pieces])
    phase = np.concatenate([np.full(len(ts), k) for k, ts, _ in pieces])
    return SeparationResult(model=model, vehicle=vehicle, t=t, phase=phase,
                            t_front_release=float(t_front), t_rear_release=float(t_rear),
                            t_aft_end_exit=float(t_exit), t_recontact=float(t_recontact),
                            t_window_end=float(t_window), **watch, **cols)
