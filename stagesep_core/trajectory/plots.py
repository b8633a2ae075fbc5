"""Notebook 07's figures and numbers: the flights before and after staging, the rates through
the separation, the upper stage's apogee and pointing with the tip-off against an ideal
separation.  Flights are read through their public callables (no RocketPy import); figures are
matplotlib ``Figure`` objects (shown with ``stagesep_core.figures.plots.show``)."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from ..inputs.units import DEG
from .frames import project_to_rocketpy, quat_to_matrix

__all__ = ["transverse_rate_deg_s", "flight_axis", "pointing_error_deg", "axis_separation_deg", "flight_numbers",
           "trajectory_figure", "rates_figure", "pointing_figure"]


def _samples(flight, t0=None, t1=None, n=400):
    a = float(flight.solution[0][0]) if t0 is None else t0
    b = float(flight.t_final) if t1 is None else t1
    return np.linspace(a, b, n)


def transverse_rate_deg_s(row) -> float:
    """(w1² + w2²)^½ of a RocketPy state row (``initial_solution`` layout), deg/s."""
    return float(math.hypot(row[11], row[12]) * DEG)


def flight_axis(flight, t) -> np.ndarray:
    """The longitudinal (body z) axis of a flight at times ``t``, inertial, shape (n, 3)."""
    ez = project_to_rocketpy(0.0) @ [1.0, 0.0, 0.0]
    return np.array([quat_to_matrix([flight.e0(x), flight.e1(x), flight.e2(x), flight.e3(x)]) @ ez
                     for x in np.atleast_1d(t)])


def pointing_error_deg(flight, t) -> np.ndarray:
    """Angle between the body axis and the velocity (no wind: the total angle of attack), deg."""
    axis = flight_axis(flight, t)
    v = np.array([[flight.vx(x), flight.vy(x), flight.vz(x)] for x in np.atleast_1d(t)])
    cos = np.sum(axis * v, axis=1) / np.linalg.norm(v, axis=1)
    return np.arccos(np.clip(cos, -1.0, 1.0)) * DEG


def axis_separation_deg(flight_a, flight_b, t) -> np.ndarray:
    """Angle between two flights' body axes at the same times, deg."""
    cos = np.sum(flight_axis(flight_a, t) * flight_axis(flight_b, t), axis=1)
    return np.arccos(np.clip(cos, -1.0, 1.0)) * DEG


def flight_numbers(flight) -> dict:
    """Apogee (m, altitude above the launch site's sea level), its time (s), the flight's end
    (s), whether it reached apogee (RocketPy's ``apogee`` reads 0 when it stopped before), and
    the downrange distance at apogee (m)."""
    t_end = float(flight.t_final)
    reached = float(getattr(flight, "apogee_time", 0.0) or 0.0) > 0.0
    t_ap = float(flight.apogee_time) if reached else math.nan
    return {"apogee_m": float(flight.apogee) if reached else math.nan, "apogee_time_s": t_ap,
            "t_final_s": t_end, "reached_apogee": reached,
            "downrange_at_apogee_m": float(math.hypot(flight.x(t_ap), flight.y(t_ap)))
            if reached else math.nan}


def _downrange(flight, t):
    return np.hypot([flight.x(x) for x in t], [flight.y(x) for x in t])


def trajectory_figure(combined, t_staging, upper, ideal=None) -> Figure:
    """Altitude against downrange: the combined vehicle to staging (its c.g. dotted through the
    separation, when its flight goes on that long), the upper stage after it (with the tip-off,
    and an ideal separation if given)."""
    fig = Figure(figsize=(6.4, 3.6))
    ax = fig.subplots()
    t = _samples(combined, t1=t_staging)
    ax.plot(_downrange(combined, t), [combined.z(x) for x in t], color="0.3", lw=2.0,
            label="combined vehicle (to staging)")
    t0 = float(upper.solution[0][0])
    if float(combined.t_final) >= t0 > t_staging:      # the system c.g. during the separation
        ts = np.linspace(t_staging, t0, 20)
        ax.plot(_downrange(combined, ts), [combined.z(x) for x in ts], color="0.3", ls=":",
                label="combined vehicle's c.g. during the separation")
    tu = _samples(upper)
    ax.plot(_downrange(upper, tu), [upper.z(x) for x in tu], color="#1f77b4",
            label="upper stage, with the tip-off")
    if ideal is not None:
        ti = _samples(ideal)
        ax.plot(_downrange(ideal, ti), [ideal.z(x) for x in ti], color="#d62728", ls="--",
                label="upper stage, ideal separation")
    ax.plot([_downrange(combined, [t_staging])[0]], [combined.z(t_staging)], "ko", ms=4)
    ax.annotate("staging", (_downrange(combined, [t_staging])[0], combined.z(t_staging)),
                textcoords="offset points", xytext=(6, -10))
    ax.set_xlabel("downrange (m)")
    ax.set_ylabel("altitude (m)")
    ax.legend(loc="lower right")
    return fig


def rates_figure(combined, t_staging, result, upper, span=1.0) -> Figure:
    """Transverse body rate (w1² + w2²)^½ and spin w3 on the flight's clock through staging:
    the combined vehicle before, the separation (the upper stage's lateral rate and spin),
    the upper stage's flight after; ``span`` s each side."""
    fig = Figure(figsize=(6.4, 4.6))
    top, bottom = fig.subplots(2, 1, sharex=True)
    tb = np.linspace(max(float(combined.solution[0][0]), t_staging - span), t_staging, 200)
    t_sep = t_staging + result.t
    t0 = float(upper.solution[0][0])
    ta = np.linspace(t0, min(float(upper.t_final), t0 + span), 200)
    parts = [(tb, np.hypot([combined.w1(x) for x in tb], [combined.w2(x) for x in tb]),
              [combined.w3(x) for x in tb], "0.3", "combined vehicle (RocketPy)"),
             (t_sep, result.upper_lateral_rate, result.p1, "#ff7f0e", "separation (stagesep, exact)"),
             (ta, np.hypot([upper.w1(x) for x in ta], [upper.w2(x) for x in ta]),
              [upper.w3(x) for x in ta], "#1f77b4", "upper stage (RocketPy)")]
    for t, lateral, spin, color, label in parts:
        top.plot(t, np.asarray(lateral) * DEG, color=color, label=label)
        bottom.plot(t, spin, color=color)
    for ax in (top, bottom):
        ax.axvline(t_staging, color="0.5", lw=0.8, ls=":")
        ax.axvline(t0, color="0.5", lw=0.8, ls=":")
    top.set_ylabel("transverse rate (deg/s)")
    bottom.set_ylabel("spin w3 (rad/s)")
    bottom.set_xlabel("flight time (s)")
    top.legend(loc="upper left", fontsize=7)
    return fig


def pointing_figure(upper, ideal) -> Figure:
    """The upper stage's angle of attack with the tip-off and with an ideal separation, and the
    angle between their axes, against time after the hand-over."""
    t0 = float(upper.solution[0][0])
    t1 = min(float(upper.t_final), float(ideal.t_final))
    t = np.linspace(t0, t1, 600)
    fig = Figure(figsize=(6.4, 4.4))
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(t, pointing_error_deg(upper, t), color="#1f77b4", label="with the tip-off")
    top.plot(t, pointing_error_deg(ideal, t), color="#d62728", ls="--", label="ideal separation")
    top.set_ylabel("axis to velocity (deg)")
    top.legend(loc="upper right")
    bottom.plot(t, axis_separation_deg(upper, ideal, t), color="k")
    bottom.set_ylabel("between the two axes (deg)")
    bottom.set_xlabel("flight time (s)")
    return fig
