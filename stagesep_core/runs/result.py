"""Time histories of one separation and their headline numbers."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..models import headline as _hl
from ..models.headline import HEADLINE_KEYS, HEADLINE_UNITS
from ..inputs.units import DEG
from ..models.params import params_from_vehicle
from ..inputs.statuses import untrusted_row
from ..inputs.vehicle import Vehicle

__all__ = ["SeparationResult", "HEADLINE_KEYS", "HEADLINE_UNITS", "refined_peak"]

def refined_peak(values: np.ndarray, t: np.ndarray | None = None) -> float:
    """Maximum of uniformly sampled ``values``, refined by a parabola through the
    largest sample and its neighbours (the sampling error of a sinusoid's peak
    drops from O(h²) to O(h⁴)); an end sample is returned as it is, and so is a
    sample whose neighbours are not evenly spaced in the times ``t`` (if given: the
    samples each side of a restart, where a force may jump)."""
    values = np.asarray(values, dtype=float)
    i = int(np.argmax(values))
    if t is not None and 0 < i < len(values) - 1:
        h0, h1 = t[i] - t[i - 1], t[i + 1] - t[i]
        if abs(h0 - h1) > 1e-6 * max(h0, h1):
            return float(values[i])
    if 0 < i < len(values) - 1:
        y0, y1, y2 = values[i - 1], values[i], values[i + 1]
        curv = y0 - 2.0 * y1 + y2
        if curv < 0.0:
            delta = 0.5 * (y0 - y2) / curv
            if abs(delta) <= 1.0:
                return float(y1 - 0.25 * (y0 - y2) * delta)
    return float(values[i])


@dataclass
class SeparationResult:
    """Time histories of one separation, in core units (slug, ft, s, lb, rad).

    Arrays share the time base ``t``; ``phase`` is 1 (all shoes on), 2 (rear
    shoes only) or 3 (free flight).  At a release time the sample appears twice,
    once as the end of the old phase and once as the start of the new one, so
    that forces that jump show the jump.

    Attributes
    ----------
    p1, q1, r1, p2, q2, r2 : ndarray
        Body rates of the upper (1) and lower (2) stage in their own axes, rad/s.
    f1, f2, g1, g2 : ndarray
        Pitch-plane (f) and yaw-plane (g) forces on the upper stage's rear (1)
        and front (2) shoes, lb.  Zero once the shoe is free.
    friction : ndarray
        Friction force magnitude μ Σ(|f| + |g|), Eq. (26), lb.
    dx : ndarray
        Separation velocity Δẋ, the rear shoe's sliding speed along the rail, ft/s.
    l3 : ndarray
        Rail station of the rear shoe, forward of the lower-stage c.g., ft.
    relative_angle : ndarray
        Angle between the stages' centerlines, rad.
    coning_angle : ndarray
        Eq. (60) coning angle of the upper stage, rad.
    tipoff_moment : ndarray
        l1 (f1² + g1²)^½, Eq. (61), ft lb.
    roll : ndarray
        ∫ p1 dt from t = 0, rad.
    energy, friction_work : ndarray or None
        Kinetic energy about the system c.g. and accumulated friction work,
        ft lb (models that track them).
    angular_momentum : ndarray or None
        System angular momentum about its c.g., inertial axes, shape (n, 3),
        slug ft²/s (models that track it).
    upper_angular_momentum : ndarray or None
        The upper stage's angular momentum about its own c.g., inertial axes,
        shape (n, 3), slug ft²/s (``exact``).
    aft_axial, aft_excursion, aft_circle_max : ndarray or None
        The upper stage's aft end: its centre's station forward of the lower c.g.
        along the lower stage's geometric axis, its distance from that axis, and
        the aft-end circle's largest distance from it, ft (``exact``; NaN without
        the clearance geometry).
    t_aft_end_exit : float
        When the aft-end centre passes the lower stage's forward end, s (NaN
        without the geometry or for the reduced models).
    spring_work : ndarray or None
        Work the springs have done, ft lb (``exact``; issue 16).
    t_recontact : float
        When the stages close again before the window ends, s (NaN: no recontact).
    t_window_end : float
        End of the free-flight window (the recontact watch's end with a separation system,
        else the aft-end exit), s; the rear release when there is none.
    watch_gap, watch_gap_speed : ndarray or None
        The recontact watch's gap (rail end to rear shoe; with the clearance geometry the
        aft end to the lower stage's forward end), ft, and its rate, ft/s (free flight;
        NaN before it).
    t_separation_complete : float
        Both shoes off the rails and every spring at the end of its stroke, s.
    watch_outcome : int
        How the recontact watch ended (``models.exact_free.WATCH_*``; -1: no watch).
    closing_velocity : float
        The gap's closing speed at a recontact, ft/s (NaN: none).
    """

    model: str
    vehicle: Vehicle
    t: np.ndarray
    phase: np.ndarray
    p1: np.ndarray
    q1: np.ndarray
    r1: np.ndarray
    p2: np.ndarray
    q2: np.ndarray
    r2: np.ndarray
    f1: np.ndarray
    f2: np.ndarray
    g1: np.ndarray
    g2: np.ndarray
    friction: np.ndarray
    dx: np.ndarray
    l3: np.ndarray
    relative_angle: np.ndarray
    roll: np.ndarray
    t_front_release: float
    t_rear_release: float
    energy: np.ndarray | None = None
    friction_work: np.ndarray | None = None
    angular_momentum: np.ndarray | None = None
    constraint_residual: np.ndarray | None = None
    notes: list = field(default_factory=list)
    upper_angular_momentum: np.ndarray | None = None
    aft_axial: np.ndarray | None = None
    aft_excursion: np.ndarray | None = None
    aft_circle_max: np.ndarray | None = None
    t_aft_end_exit: float = math.nan
    spring_work: np.ndarray | None = None
    t_recontact: float = math.nan
    t_window_end: float = math.nan
    #: compliant shoes (issue 27): upward crossings of |c| = δ so far, both shoes (phases
    #: 1-2; NaN in free flight); None for rigid shoes
    shoe_impacts: np.ndarray | None = None
    watch_gap: np.ndarray | None = None
    watch_gap_speed: np.ndarray | None = None
    t_separation_complete: float = math.nan
    watch_outcome: int = -1
    closing_velocity: float = math.nan

    # --- derived histories -------------------------------------------------
    @property
    def _params(self) -> np.ndarray:
        return params_from_vehicle(self.vehicle)

    @property
    def upper_lateral_rate(self) -> np.ndarray:
        """(q1² + r1²)^½ in upper-stage axes, rad/s."""
        return np.hypot(self.q1, self.r1)

    @property
    def lower_lateral_rate(self) -> np.ndarray:
        """(q2² + r2²)^½ in lower-stage axes, rad/s."""
        return np.hypot(self.q2, self.r2)

    @property
    def coning_angle(self) -> np.ndarray:
        """Eq. (60): atan[(I_yy1 / I_xx1) (q1² + r1²)^½ / p1], rad."""
        return _hl.coning_angle(self.p1, self.q1, self.r1, self._params)  # Eq. (60)

    @property
    def tipoff_moment(self) -> np.ndarray:
        """Eq. (61): l1 (f1² + g1²)^½, ft lb."""
        return _hl.tipoff_moment(self.f1, self.g1, self._params)  # Eq. (61)

    @property
    def shoe_force_rss(self) -> np.ndarray:
        """(f1² + f2² + g1² + g2²)^½, lb: constant while (q² + r²)^½ is (text before Eq. 28)."""
        return np.sqrt(self.f1 ** 2 + self.f2 ** 2 + self.g1 ** 2 + self.g2 ** 2)

    @property
    def friction_bound(self) -> np.ndarray:
        """Largest friction the shoe forces allow, lb: Eq. (28) with all shoes on,
        τ_max = 2 μ (f1² + f2² + g1² + g2²)^½, and Eq. (62) with the rear shoes only,
        τ_max = 1.414 μ (f1² + g1²)^½ (Cauchy-Schwarz: Σ|x_k| ≤ √n |x|); 0 in free flight."""
        shoes = np.select([self.phase == 1, self.phase == 2], [4.0, 2.0], 0.0)
        return np.sqrt(shoes) * self.vehicle.conditions.mu * self.shoe_force_rss  # Eqs. (28), (62)

    @property
    def pitch_inertia_total(self) -> np.ndarray:
        """Eq. (5): I_yyT = I_yy1 + I_yy2 + m12 (l1 + l3)², slug ft² (the combined
        vehicle's pitch inertia; meaningful while all shoes are on)."""
        v = self.vehicle
        return v.upper.iyy + v.lower.iyy + v.reduced_mass * (v.guide.l1 + self.l3) ** 2  # Eq. (5)

    @property
    def pitch_inertia_rate(self) -> np.ndarray:
        """Eq. (6): İ_yyT = 2 m12 (l1 + l3) Δẋ, slug ft²/s."""
        v = self.vehicle
        return 2.0 * v.reduced_mass * (v.guide.l1 + self.l3) * self.dx  # Eq. (6)

    def select(self, *phases: int) -> "SeparationResult":
        """A copy holding only the samples of the given phase numbers."""
        import dataclasses

        mask = np.isin(self.phase, phases)
        n = len(self.t)
        changes = {f.name: getattr(self, f.name)[mask] for f in dataclasses.fields(self)
                   if isinstance(getattr(self, f.name), np.ndarray)
                   and getattr(self, f.name).ndim >= 1 and getattr(self, f.name).shape[0] == n}
        return dataclasses.replace(self, **changes)

    def in_phase(self, k: int) -> np.ndarray:
        """Boolean mask of the samples of phase ``k``."""
        return self.phase == k

    def at(self, name: str, time: float, phase: int) -> float:
        """Value of history ``name`` at ``time`` (a sample of ``phase``)."""
        mask = self.in_phase(phase)
        values = np.asarray(getattr(self, name))[mask]
        return float(np.interp(time, self.t[mask], values))

    # --- headline numbers --------------------------------------------------
    def trust(self) -> tuple:
        """``(0, "")`` if the headline numbers are trusted, else ``(status code, reason)``:
        the one trust rule (:func:`stagesep_core.inputs.statuses.untrusted_row`)."""
        return untrusted_row(self._headline_row())

    def summary(self, trusted_only: bool = True) -> dict:
        """Headline numbers in report units (s, deg, deg/s, %, lb, ft lb).

        Keys are :data:`HEADLINE_KEYS`, then ``model``, ``vehicle`` and ``status``
        (``"ok"``, or why the numbers are not trusted: :meth:`trust`).  An untrusted
        result's numbers are NaN unless ``trusted_only=False``.
        """
        row = self._headline_row()
        code, why = untrusted_row(row)
        if code and trusted_only:
            row[:] = np.nan
        out = {k: float(v) for k, v in zip(HEADLINE_KEYS, row)}
        out["model"] = self.model
        out["vehicle"] = self.vehicle.name
        out["status"] = why or "ok"
        return out

    def _watch_values(self, ev) -> None:
        """The recontact watch's event values (issue 23): where and how fast the gap closed,
        or the horizon; the closest re-approach (the gap's smallest value after its first
        maximum: over the samples where it closes, refined as the batch engine's peak)."""
        EV = _hl.EV
        if self.watch_outcome in (_hl.WATCH_RAILS, _hl.WATCH_AFT_END, _hl.WATCH_HORIZON):
            ev[EV.recontact_at] = self.watch_outcome
        if math.isfinite(self.t_recontact):
            ev[EV.recontact_closing_velocity] = self.closing_velocity
        if self.watch_gap is None:
            return
        w = (self.phase == 3) & (self.t <= self.t_window_end)
        gap, speed = self.watch_gap[w], self.watch_gap_speed[w]
        if gap.size and np.max(-speed) >= 0.0:
            f = np.where(speed <= 0.0, -gap, -gap - _hl.REAPPROACH_SLOPE * speed)
            ev[EV.gap_min_after_release] = -refined_peak(f, self.t[w])

    def _headline_row(self) -> np.ndarray:
        """The headline row (layout :data:`HEADLINE_KEYS`) from the stored histories."""
        p1m, p2m = self.in_phase(1), self.in_phase(2)
        last2 = np.flatnonzero(p2m)[-1]
        first2 = np.flatnonzero(p2m)[0]
        ev, EV = _hl.event_values(), _hl.EV
        ev[EV.t_front], ev[EV.t_rear] = self.t_front_release, self.t_rear_release
        ev[EV.roll_front], ev[EV.roll_rear] = self.roll[first2], self.roll[last2]
        ev[EV.q1_front], ev[EV.r1_front] = self.q1[first2], self.r1[first2]
        t1, t2 = self.t[p1m], self.t[p2m]
        ev[EV.lateral_rate_peak] = refined_peak(self.upper_lateral_rate[p2m], t2)
        ev[EV.p1_rear], ev[EV.q1_rear] = self.p1[last2], self.q1[last2]
        ev[EV.r1_rear] = self.r1[last2]
        ev[EV.q2_rear], ev[EV.r2_rear] = self.q2[last2], self.r2[last2]
        ev[EV.relative_angle_rear] = self.relative_angle[last2]
        ev[EV.dx_rear] = self.dx[last2]
        ev[EV.friction_peak1] = refined_peak(self.friction[p1m], t1)
        ev[EV.friction_peak2] = refined_peak(self.friction[p2m], t2)
        ev[EV.tipoff_peak] = refined_peak(self.tipoff_moment[p2m], t2)
        if self.upper_angular_momentum is not None:
            h1, h0 = self.upper_angular_momentum[last2], self.angular_momentum[0]
            # a release at t = 0 with no guidance: the upper stage is then free, its H1
            # that at t = 0 ever after
            hi = self.upper_angular_momentum[0]
            ev[EV.pointing] = _hl.vector_angle(*h1, *h0)
            ev[EV.pointing_inherited] = _hl.vector_angle(*hi, *h0)
            ev[EV.pointing_separation] = _hl.vector_angle(*h1, *hi)
        if self.aft_excursion is not None and math.isfinite(self.t_aft_end_exit):
            # over [0, t_exit], phase by phase (the release samples appear twice)
            window = [self.in_phase(k) & (self.t <= self.t_aft_end_exit) for k in (1, 2, 3)]
            window = [w for w in window if w.any()]
            ev[EV.excursion_max] = max(refined_peak(self.aft_excursion[w], self.t[w]) for w in window)
            ev[EV.aft_circle_max] = max(refined_peak(self.aft_circle_max[w], self.t[w])
                                        for w in window)
            ev[EV.t_exit] = self.t_aft_end_exit
        if self.spring_work is not None and self.vehicle.has_separation_system:
            # issue 16: the springs' work at the end of the window (the last sample there)
            at = np.flatnonzero(self.t <= self.t_window_end)
            ev[EV.spring_work] = self.spring_work[at[-1]] if at.size else 0.0
            ev[EV.t_recontact] = self.t_recontact
            self._watch_values(ev)
            ev[EV.t_sep_complete] = (self.t_separation_complete
                                     if math.isfinite(self.t_separation_complete)
                                     else self.t_rear_release)
        if self.upper_angular_momentum is not None:   # the exact model (issue 27)
            ev[EV.rear_shoe_peak] = max(refined_peak(np.hypot(self.f1, self.g1)[m], self.t[m])
                                        for m in (p1m, p2m) if m.any())
            ev[EV.front_shoe_peak] = (refined_peak(np.hypot(self.f2, self.g2)[p1m], t1)
                                      if self.vehicle.guide.phase1_travel > 0.0 else 0.0)
            ev[EV.shoe_impacts] = (0.0 if self.shoe_impacts is None
                                   else self.shoe_impacts[last2])
        row = np.full(len(HEADLINE_KEYS), np.nan)     # a key headline_row does not fill: NaN
        _hl.headline_row(ev, self._params, row)
        return row
