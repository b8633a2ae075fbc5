"""Robust tuning: the shoe spacing that minimises a statistical bound, not a nominal value.

The paper tunes the shoe spacing to the nominal spin (its Fig. 2 and the text
after Eq. 63): a spacing that makes the rate at rear release small for one spin
can be poor for the next.  Here each candidate spacing gets a Monte Carlo of the
scatter the designer cannot control (by default spin and Δẋ0, as issue "design"
asks), and its figure of merit is the order-statistic upper bound
(:func:`stagesep_core.studies.orderstats.bound`) of the rate at rear release at the
study's probability and confidence.  The relative angle at rear release, which
the same spacing changes, is reported beside it as the price paid.

>>> from stagesep_core import scanner
>>> from stagesep_core.studies.design import robust_spacing
>>> t = robust_spacing(scanner(1), [1.5, 2.541, 4.0], samples=2000)   # doctest: +SKIP
>>> t.best_spacing, t.at_boundary                                     # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..inputs.outputs import HEADLINE_KEYS
from ..inputs.vehicle import InputError, Vehicle
from .montecarlo import monte_carlo
from .sampling import default_dispersions, run_vehicles
from .statistics import orderstats

__all__ = ["RobustTuning", "robust_spacing", "DEFAULT_SCATTER"]

#: Dispersions used by default: what the designer cannot tune (slots of montecarlo.SLOTS).
DEFAULT_SCATTER = ("conditions.spin", "conditions.dx0")

RATE_KEY = "upper_lateral_rate_at_rear_release_deg_s"
ANGLE_KEY = "relative_angle_at_rear_release_deg"


@dataclass
class RobustTuning:
    """Statistical bounds over candidate shoe spacings.

    Attributes
    ----------
    spacing : ndarray
        Candidate shoe spacings, ft.
    rate_bound, rate_median : ndarray
        Upper order-statistic bound (probability, confidence) and median of the
        upper-stage lateral rate at rear release, deg/s (NaN where N is too small
        or samples failed).
    angle_bound, angle_median : ndarray
        The same for the relative angle at rear release, deg.
    failed : ndarray of int
        Samples per spacing without numbers (stalled, failed): counted as the
        worst values, so a spacing with failures has an infinite bound.
    samples, probability, confidence : int, float, float
    scatter : tuple of str
        The dispersed slots.
    """

    spacing: np.ndarray
    rate_bound: np.ndarray
    rate_median: np.ndarray
    angle_bound: np.ndarray
    angle_median: np.ndarray
    failed: np.ndarray
    samples: int
    probability: float
    confidence: float
    scatter: tuple

    @property
    def best(self) -> int:
        """Index of the spacing with the smallest rate bound."""
        if np.all(np.isnan(self.rate_bound)):        # not "All-NaN slice encountered"
            need = orderstats.min_samples(self.probability, self.confidence)
            raise InputError("samples", self.samples, f"gives no bound at any spacing: must be "
                             f">= {need} for {100 * self.probability:g} % at "
                             f"{100 * self.confidence:g} % confidence")
        return int(np.nanargmin(self.rate_bound))

    @property
    def best_spacing(self) -> float:
        """Spacing of the smallest rate bound, ft."""
        return float(self.spacing[self.best])

    @property
    def at_boundary(self) -> bool:
        """True when the smallest bound lies at an end of the scanned range: then it is
        a boundary result, not an optimum (scan further)."""
        return self.best in (0, len(self.spacing) - 1)


def _upper_bound(values, failed, p, c):
    if failed:
        return np.inf
    b = orderstats.bound(values, p, c, "upper")
    return np.nan if b is None else b


def robust_spacing(vehicle: Vehicle, spacings, *, samples: int = 2000, seed: int = 1,
                   scatter=DEFAULT_SCATTER, dispersions=None,
                   probability: float = orderstats.DEFAULT_PROBABILITY,
                   confidence: float = orderstats.DEFAULT_CONFIDENCE,
                   model: str = "exact", executor=None, progress=None) -> RobustTuning:
    """Order-statistic bounds of the rate at rear release over candidate shoe spacings.

    Parameters
    ----------
    vehicle : Vehicle
        Nominal vehicle; each candidate is ``vehicle.replace(shoe_spacing=s)``.
    spacings : sequence of float
        Candidate shoe spacings, ft (> 0).
    samples, seed : int
        Monte Carlo size and seed (the same samples k for every spacing: common
        random numbers, so differences between spacings are not sampling noise).
    scatter : sequence of str
        Slots of :data:`stagesep_core.studies.montecarlo.SLOTS` to disperse (their default
        dispersions, or those of ``dispersions``).
    dispersions : dict, optional
        ``{slot: Dispersion}`` to take the scatter from (default: the defaults).
    probability, confidence : float
        Coverage and confidence of the bound.
    model, executor, progress
        As in :func:`stagesep_core.studies.montecarlo.monte_carlo`.

    Returns
    -------
    RobustTuning
    """
    spacing = np.asarray([float(s) for s in spacings], dtype=float)
    if spacing.size < 2:
        raise InputError("spacings", list(spacing), "must hold at least 2 candidate spacings")
    source = default_dispersions() if dispersions is None else dispersions
    unknown = [s for s in scatter if s not in source]
    if unknown:
        raise InputError("scatter", unknown, f"must be slots with a dispersion: {sorted(source)}")
    chosen = {s: source[s] for s in scatter}
    n = len(spacing)
    out = {k: np.full(n, np.nan) for k in ("rb", "rm", "ab", "am")}
    failed = np.zeros(n, dtype=int)
    for i, s in enumerate(spacing):
        res = monte_carlo(samples, seed, dispersions=chosen, vehicle=vehicle.replace(shoe_spacing=s),
                          model=model, executor=executor, progress=progress)
        ok = res.status == 0
        failed[i] = int(np.sum(~ok))
        rate, angle = res.column(RATE_KEY)[ok], res.column(ANGLE_KEY)[ok]
        out["rb"][i] = _upper_bound(rate, failed[i], probability, confidence)
        out["ab"][i] = _upper_bound(angle, failed[i], probability, confidence)
        if ok.any():
            out["rm"][i], out["am"][i] = np.median(rate), np.median(angle)
    return RobustTuning(spacing=spacing, rate_bound=out["rb"], rate_median=out["rm"],
                        angle_bound=out["ab"], angle_median=out["am"], failed=failed,
                        samples=int(samples), probability=float(probability),
                        confidence=float(confidence), scatter=tuple(scatter))


@dataclass
class ExcursionChart:
    """Largest radial excursion of the upper stage's aft-end centre from the lower stage's
    axis, from t = 0 until the aft end leaves the bore, over the aft end's overhang and the
    depth of the bore beyond the rails.

    The excursion does not depend on the radii; the bore must leave at least
    ``aft_radius + excursion`` (plus a margin) around the axis: a design chart for a
    vehicle whose aft-end and bore geometry is not fixed yet (Scanner's is not in the paper).

    Attributes
    ----------
    overhang : ndarray
        ``upper.aft_end``: aft end behind the upper c.g., ft.
    depth : ndarray
        Bore depth beyond the aft end's position at rear-shoe release, ft
        (``lower.forward_end`` minus its smallest allowed value).
    excursion : ndarray, shape (len(depth), len(overhang))
        ``aft_end_radial_excursion_max_ft``, ft (NaN where the case failed).
    t_exit : ndarray, same shape
        ``t_aft_end_exit_s``, s.
    """

    overhang: np.ndarray
    depth: np.ndarray
    excursion: np.ndarray
    t_exit: np.ndarray


def excursion_chart(vehicle: Vehicle, overhangs, depths, *, model: str = "exact",
                    executor=None) -> ExcursionChart:
    """:class:`ExcursionChart` of ``vehicle`` on the batch engine (exact model).

    Parameters
    ----------
    vehicle : Vehicle
        Nominal vehicle (its own clearance geometry, if any, is replaced).
    overhangs : sequence of float
        Aft-end positions behind the upper c.g., ft (>= 0).
    depths : sequence of float
        Bore depths beyond the aft end's position at rear-shoe release, ft (>= 0).
    """
    if model != "exact":
        raise InputError("model", model, "must be exact (the reduced models do not track the "
                         "stages' attitudes, so they give no excursion)")
    overhang = np.asarray([float(x) for x in overhangs])
    depth = np.asarray([float(x) for x in depths])
    g = vehicle.guide
    cases = []
    for d in depth:
        for a in overhang:
            up = dataclasses.replace(vehicle.upper, aft_end=a, aft_radius=0.0)
            need = g.rail_end + max(0.0, g.l1 - a)          # aft end inside at rear release
            lo = dataclasses.replace(vehicle.lower, forward_end=need + d, bore_radius=10.0)
            cases.append(vehicle.replace(upper=up, lower=lo))
    data, status = run_vehicles(cases, model, executor=executor)
    ok = status == 0
    shape = (depth.size, overhang.size)
    exc = np.where(ok, data[:, HEADLINE_KEYS.index("aft_end_radial_excursion_max_ft")], np.nan)
    tex = np.where(ok, data[:, HEADLINE_KEYS.index("t_aft_end_exit_s")], np.nan)
    return ExcursionChart(overhang, depth, exc.reshape(shape), tex.reshape(shape))
