"""From a RocketPy flight to a separation and back: the state at staging, the upper stage's
initial state after the separation, and the two stages' mass properties for RocketPy.

Nothing here imports RocketPy: a ``Flight`` is read through its public callables
(``flight.x(t)``, ``flight.w3(t)``, ...), and what goes back is a plain list (RocketPy's
``initial_solution`` layout ``[t, x, y, z, vx, vy, vz, e0, e1, e2, e3, w1, w2, w3]``).
Units: SI on the RocketPy side, the core's (slug, ft, s, lb, rad) on the separation side.
"""

from __future__ import annotations

import math

import numpy as np

from ..inputs.parameters import FT_M, InputError, SLUG_KG
from ..inputs.units import LBF_N
from .frames import (attitude_history, matrix_to_quat, project_to_rocketpy, quat_to_matrix)
from .state import StagingState

__all__ = ["staging_states", "staging_state", "upper_stage_initial_solution", "separation_end_time",
           "upper_attitude", "rocketpy_mass_properties", "STANDARD_GRAVITY"]

#: m/s² (the system c.g.'s fall during the separation, unless an ``end_state`` is given)
STANDARD_GRAVITY = 9.80665


def staging_state(flight, t: float, roll_offset_deg: float = 0.0) -> StagingState:
    """The combined vehicle's state at time ``t`` of a RocketPy ``Flight`` (interpolated as
    the flight's own functions interpolate: cubic splines through its solution rows).

    RocketPy's state is at the centre of dry mass; the state returned is at the c.g.
    (``rocket.com_to_cdm_function``: zero once the motor has burnt out).  ``roll_offset_deg``:
    the angle from RocketPy's body x axis to this project's y axis (docs/trajectory.md).
    """
    t = float(t)
    t0, t1 = float(flight.solution[0][0]), float(flight.t_final)
    if not (math.isfinite(t) and t0 <= t <= t1):
        raise InputError("t", t, f"must be within the flight, [{t0:g}, {t1:g}] s")
    pos = np.array([flight.x(t), flight.y(t), flight.z(t)], dtype=float)
    vel = np.array([flight.vx(t), flight.vy(t), flight.vz(t)], dtype=float)
    quat = np.array([flight.e0(t), flight.e1(t), flight.e2(t), flight.e3(t)], dtype=float)
    w = np.array([flight.w1(t), flight.w2(t), flight.w3(t)], dtype=float)
    k = quat_to_matrix(quat)
    # com_to_cdm is the c.d.m. ahead of the c.g. along body z (RocketPy 1.13, rocket.py:
    # -(propellant c.g. - c.d.m.) m_p / m): the c.g. is that far behind the c.d.m.
    offset = flight.rocket.com_to_cdm_function
    r_cm = np.array([0.0, 0.0, -float(offset(t))])           # c.g. from the c.d.m., body axes
    r_cm_dot = np.array([0.0, 0.0, -float(offset.differentiate(t))])
    pos = pos + k @ r_cm
    vel = vel + k @ (np.cross(w, r_cm) + r_cm_dot)
    try:
        from importlib.metadata import version
        source = f"RocketPy {version('rocketpy')} Flight, t = {t:g} s"
    except Exception:  # noqa: BLE001 - a duck-typed flight without the package
        source = f"Flight, t = {t:g} s"
    return StagingState(time_s=t, position_m=tuple(pos), velocity_m_s=tuple(vel),
                        quaternion=tuple(quat), body_rates_rad_s=tuple(w),
                        roll_offset_deg=float(roll_offset_deg),
                        dynamic_pressure_pa=float(flight.dynamic_pressure(t)),
                        mach=float(flight.mach_number(t)), source=source)


def staging_states(flights, t, roll_offset_deg: float = 0.0) -> list:
    """:func:`staging_state` of each flight of a set (e.g. a trajectory Monte Carlo's) at the
    staging time ``t`` (one time for all, or one per flight, e.g. each one's burnout)."""
    flights = list(flights)
    times = np.broadcast_to(np.asarray(t, dtype=float), (len(flights),))
    return [staging_state(f, x, roll_offset_deg) for f, x in zip(flights, times)]


def separation_end_time(result) -> float:
    """When the separation is complete, s from the start of staging: for now the end of the
    separation run (``result.t[-1]``: the rear release plus ``free_flight_time``, or the
    clearance window's end if later)."""
    return float(result.t[-1])


def upper_attitude(result) -> np.ndarray:
    """The upper stage's attitude at :func:`separation_end_time`, as the rotation matrix from
    its body axes to the frame of the vehicle's body axes at t = 0 (project axes), from its
    body-rate histories (:func:`.frames.attitude_history`)."""
    from .frames import quat_to_matrix as k

    quats = attitude_history(result.t, result.p1, result.q1, result.r1)
    return k(quats[-1])


def _rotation(omega, dt: float) -> np.ndarray:
    """exp([ω×] dt): a rigid rotation at the constant body rate ω for dt (Rodrigues)."""
    w = np.asarray(omega, dtype=float)
    angle = float(np.linalg.norm(w)) * dt
    if angle == 0.0:
        return np.eye(3)
    a = w / np.linalg.norm(w)
    ax = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(angle) * ax + (1.0 - math.cos(angle)) * ax @ ax


def _thrust_impulse(vehicle, dt: float) -> tuple[float, float]:
    """(impulse, its moment ∫(dt − t) F dt) of the stages' thrust tables over [0, dt], along
    their axes, lb s and lb s²: the external forces that move the system c.g."""
    sep = vehicle.separation
    tables = [] if sep is None else [x for x in (sep.lower_thrust, sep.upper_thrust) if x is not None]
    if not tables or dt <= 0.0:
        return 0.0, 0.0
    ts = np.linspace(0.0, dt, 4001)
    for tab in tables:                     # the tables' corners, so the trapezoids are exact
        ts = np.union1d(ts, [c + tab.time_shift for c in tab.time if 0.0 < c + tab.time_shift < dt])
    force = np.array([sum(tab.at(x) for tab in tables) for x in ts])
    return float(np.trapezoid(force, ts)), float(np.trapezoid(force * (dt - ts), ts))


def upper_stage_initial_solution(result, state: StagingState, *, tipoff: bool = True,
                                 end_state: StagingState | None = None,
                                 gravity: float = STANDARD_GRAVITY) -> list:
    """RocketPy ``initial_solution`` of the upper stage when the separation is complete.

    Parameters
    ----------
    result : SeparationResult
        The separation of ``at_staging(vehicle, state)`` (the exact model: its histories).
    state : StagingState
        The combined vehicle at staging (:func:`staging_state`).
    tipoff : bool
        True: the upper stage's attitude and body rates from the separation (the tip-off).
        False: an ideal separation for comparison, the upper stage turning on at the combined
        vehicle's body rates of ``state`` (its attitude advanced rigidly at them); the
        translation is the same.
    end_state : StagingState, optional
        The combined vehicle's flight continued to the end of the separation (at
        ``state.time_s + separation_end_time(result)``): its c.g. position and velocity replace
        the ballistic fall of the system c.g. (which leaves out drag during the separation).
    gravity : float
        m/s², for the ballistic fall.

    Returns
    -------
    list of 14 floats
        ``[t, x, y, z, vx, vy, vz, e0, e1, e2, e3, w1, w2, w3]``: t = the staging time plus
        :func:`separation_end_time` (for now the end of the separation run); position the upper
        stage's own c.g. = the system c.g. + (m2/m_t) ρ, ρ = (l1 + l3) along the initial axis
        at the end (the upper c.g. from the lower's); velocity = the system c.g.'s + (m2/m_t)
        Δẋ (the springs are internal: the upper stage takes m2/m_t of the relative velocity;
        the thrust tables' impulse moves the system c.g., / m_t); attitude K0 B C B^T
        (K0 the combined vehicle's at staging, C the upper stage's turn during the separation,
        B the axis mapping); body rates B (p1, q1, r1) at the end.  Left out: the lateral
        relative velocity and offset of the c.g.s (of the order of the tip-off rate times
        l1 + l3, and the c.g. offsets).
    """
    v = result.vehicle
    p0 = float(state.body_rates_project[0])
    if not math.isclose(v.conditions.spin, p0, rel_tol=1e-9):
        raise InputError("state", f"spin {p0:g} rad/s",
                         f"must be the state the separation started from (its vehicle's spin is "
                         f"{v.conditions.spin:g} rad/s: simulate(at_staging(vehicle, state)))")
    dt = separation_end_time(result)
    m1, m2 = v.upper.mass, v.lower.mass
    share = m2 / (m1 + m2)
    b = project_to_rocketpy(state.roll_offset_deg)
    k0 = state.body_to_inertial
    axis = k0 @ b @ np.array([1.0, 0.0, 0.0])             # the vehicle's axis at staging, inertial
    impulse, moment = _thrust_impulse(v, dt)              # lb s, lb s²
    mass_kg = (m1 + m2) * SLUG_KG
    if end_state is None:
        g = np.array([0.0, 0.0, -float(gravity)])
        r_sys = np.asarray(state.position_m) + np.asarray(state.velocity_m_s) * dt + 0.5 * g * dt * dt
        v_sys = np.asarray(state.velocity_m_s) + g * dt
    else:
        if abs(end_state.time_s - (state.time_s + dt)) > 1e-6:
            raise InputError("end_state.time_s", end_state.time_s,
                             f"must be the separation's end, {state.time_s + dt:.6f} s")
        r_sys, v_sys = np.asarray(end_state.position_m), np.asarray(end_state.velocity_m_s)
    r_sys = r_sys + axis * moment * LBF_N / mass_kg
    v_sys = v_sys + axis * impulse * LBF_N / mass_kg
    rho = (v.guide.l1 + float(result.l3[-1])) * FT_M        # upper c.g. from the lower's, m
    position = r_sys + axis * share * rho
    velocity = v_sys + axis * share * float(result.dx[-1]) * FT_M
    if tipoff:
        turn = upper_attitude(result)
        rates = b @ np.array([result.p1[-1], result.q1[-1], result.r1[-1]])
    else:
        turn = _rotation(state.body_rates_project, dt)
        rates = np.asarray(state.body_rates_rad_s, dtype=float)
    quat = matrix_to_quat(k0 @ b @ turn @ b.T, near=state.quaternion)
    return [state.time_s + dt, *map(float, position), *map(float, velocity),
            *map(float, quat), *map(float, rates)]


def rocketpy_mass_properties(vehicle) -> dict:
    """The two stages' mass properties for RocketPy's ``Rocket`` (SI), from the vehicle:
    ``{"combined": {...}, "upper": {...}}``, each with ``mass_kg`` and ``inertia`` =
    (I11, I22, I33) about its own c.g. in RocketPy body axes (I33 the roll moment), and
    ``upper_cg_ahead_m``: the upper stage's c.g. forward of the combined c.g.  The combined
    pitch inertia is Eq. (5) at t = 0, I_yyT = I_yy1 + I_yy2 + m12 (l1 + l30)²; the stages
    taken axisymmetric (products of inertia are the separation model's, not the flight's)."""
    up, lo, g = vehicle.upper, vehicle.lower, vehicle.guide
    kgm2 = SLUG_KG * FT_M ** 2
    arm = g.l1 + g.l30                                      # the c.g.s' distance, ft
    i_t = up.iyy + lo.iyy + vehicle.reduced_mass * arm ** 2  # Eq. (5), l3 = l30
    i_t_yaw = up.yaw_inertia + lo.yaw_inertia + vehicle.reduced_mass * arm ** 2
    return {
        "combined": {"mass_kg": (up.mass + lo.mass) * SLUG_KG,
                     "inertia": (i_t * kgm2, i_t_yaw * kgm2, (up.ixx + lo.ixx) * kgm2)},
        "upper": {"mass_kg": up.mass * SLUG_KG,
                  "inertia": (up.iyy * kgm2, up.yaw_inertia * kgm2, up.ixx * kgm2)},
        "upper_cg_ahead_m": lo.mass / (up.mass + lo.mass) * arm * FT_M,
        "cg_distance_m": arm * FT_M,
    }
