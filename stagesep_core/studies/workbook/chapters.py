"""The computations the workbook's chapters report, out of the notebooks (issue 21).

Each is a plain function of the core's results; the notebooks call them and print, the
tests check them.  No figures and no text here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...inputs.vehicle import Vehicle, eq63_rates
from ...models.table import DEFAULT_MODEL
from ...runs.simulate import simulate
from ..sweeps import sweep

__all__ = ["Phase1Metrics", "phase1_metrics", "Eq63Circle", "eq63_circle",
           "PAPER_RELEASE_INTERVAL_S", "release_interval", "without_separation_system",
           "by_value"]

RATE = "upper_lateral_rate_at_rear_release_deg_s"
CONE = "coning_angle_at_rear_release_deg"


# ---------------------------------------------------------------------------
# chapter 01: phase 1
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Phase1Metrics:
    """What notebook 01's table reports of one run's phase 1 (core units)."""

    t_front_release: float      #: s
    friction_peak: float        #: lb, largest sliding-friction force
    bound_peak: float           #: lb, largest Eq. (28) bound
    bound_ratio: float          #: 1, largest friction / bound (<= 1 if Eq. (28) holds)
    rss_spread_pct: float       #: %, (max - min) / mean of the root-sum-square shoe force
    dx_loss_pct: float          #: %, separation velocity lost; NaN: released from rest


def phase1_metrics(result) -> Phase1Metrics:
    """The phase-1 metrics of a :class:`SeparationResult` (its phase-1 samples)."""
    r1 = result.select(1)
    rss, bound = r1.shoe_force_rss, r1.friction_bound                # Eq. (28)
    # released from rest (dx0 = 0, springs): no initial velocity to lose a share of
    loss = 100 * (1 - r1.dx[-1] / r1.dx[0]) if r1.dx[0] else float("nan")
    return Phase1Metrics(t_front_release=result.t_front_release,
                         friction_peak=float(r1.friction.max()), bound_peak=float(bound.max()),
                         bound_ratio=float((r1.friction / bound).max()),
                         rss_spread_pct=float(100 * (rss.max() - rss.min()) / rss.mean()),
                         dx_loss_pct=float(loss))


# ---------------------------------------------------------------------------
# chapter 03: the Eq. (63) circle of initial rates (the paper's Scanner)
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Eq63Circle:
    """Scanner's outcome around the Eq. (63) circle, for a few shoe spacings."""

    phase_deg: np.ndarray       #: deg, (n,) phases on the circle
    q0: np.ndarray              #: rad/s, (n,) initial pitch rate, Eq. (63)
    r0: np.ndarray              #: rad/s, (n,) initial yaw rate, Eq. (63)
    rate: np.ndarray            #: deg/s, (n, spacings) upper lateral rate at rear release
    cone: np.ndarray            #: deg, (n, spacings) Eq. (60) coning angle at rear release


def eq63_circle(n: int, shoe_spacings, *, spin: float, mu: float, phase1_travel: float,
                model: str) -> Eq63Circle:
    """Scanner (the paper's data) at ``n`` equally spaced phases of the Eq. (63) circle,
    each at every spacing of ``shoe_spacings`` (ft); spin rad/s, travel ft."""
    phases = np.arange(n) * 360.0 / n
    runs = [sweep(phase_deg=ph, spin=spin, mu=mu, shoe_spacing=list(shoe_spacings),
                  phase1_travel=phase1_travel, model=model, progress=False) for ph in phases]
    q0r0 = np.array([eq63_rates(ph) for ph in phases])
    return Eq63Circle(phase_deg=phases, q0=q0r0[:, 0], r0=q0r0[:, 1],
                      rate=np.array([r.grid(RATE) for r in runs]),
                      cone=np.array([r.grid(CONE) for r in runs]))


# ---------------------------------------------------------------------------
# chapter 04: the paper's stated release interval
# ---------------------------------------------------------------------------
#: The paper: "the rear shoes come free in only 0.13 sec" after the front ones;
#: stated to two decimals, so +- 0.005 s (value, tolerance).
PAPER_RELEASE_INTERVAL_S = (0.13, 0.005)


def release_interval(summary: dict) -> tuple[float, bool]:
    """(s from front- to rear-shoe release, within the paper's 0.13 +- 0.005 s) of a
    headline summary."""
    value, tol = PAPER_RELEASE_INTERVAL_S
    dt = summary["t_rear_release_s"] - summary["t_front_release_s"]
    return dt, bool(abs(dt - value) <= tol)


# ---------------------------------------------------------------------------
# chapters 04 and 06: the vehicle without its separation system
# ---------------------------------------------------------------------------
def without_separation_system(vehicle: Vehicle, separation_velocity: float | None = None,
                              ) -> Vehicle:
    """``vehicle`` with no springs or thrust tables, released at the separation velocity
    (ft/s) they give it: ``separation_velocity``, else that of the default model's run (the
    model that carries a separation system).

    The comparison the chapters draw (a separation system against a plain release at the
    same speed) and the vehicle on which energy and momentum are conserved."""
    if not vehicle.has_separation_system:
        raise ValueError(f"{vehicle.name} has no separation system to leave out")
    if separation_velocity is None:
        run = simulate(vehicle, model=DEFAULT_MODEL)
        separation_velocity = run.summary()["separation_velocity_ft_s"]
    if not math.isfinite(separation_velocity):
        raise ValueError(f"separation velocity {separation_velocity}: the run gives none")
    return vehicle.replace(separation=None, dx0=separation_velocity)


def by_value(table: dict, key: str, column: str) -> dict:
    """``{table[key][i]: table[column][i]}``: a scan's column by its swept value, so that a
    chapter reads "the rate at a 10 % mismatch", not the fourth entry."""
    return {float(k): v for k, v in zip(table[key], table[column])}
