"""One-at-a-time ±1σ sensitivities around the nominal vehicle (:func:`one_at_a_time`).

Each dispersion moved by -1σ and +1σ (σ of its own definition) with all others nominal:
:func:`sample` gives those rows of inputs, :mod:`..sampling` runs them, :func:`analyze` ranks
the changes.  Local and free of sampling noise, but blind to interactions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...inputs.outputs import HEADLINE_KEYS
from ...inputs.vehicle import InputError, Vehicle, scanner
from ..sampling import (BASIC_COLUMNS, SLOTS, Dispersion, nominals, resolve_dispersions,
                        run_design, sample_inputs, validity)
from .common import text_table

__all__ = ["one_sigma_values", "Sensitivity", "OneAtATime", "OATDesign", "sample", "analyze",
           "one_at_a_time"]


def one_sigma_values(d, nominal: float):
    """(σ, value at -1σ, value at +1σ) of a dispersion around ``nominal``.

    σ is the dispersion's own: ``sigma`` (or ``sigma_pct`` of the mean) of a
    normal, ``(high - low)/√12`` of a uniform; None for ``fixed``.  Values are
    kept inside a normal's truncation or a uniform's range, except for a
    uniform over a full turn (an azimuth: 360° wide), which wraps.
    """
    if d.dist == "fixed":
        return None
    if d.dist == "uniform":
        sigma, lo, hi = (d.high - d.low) / math.sqrt(12.0), d.low, d.high
    else:
        mean = nominal if d.mean is None else d.mean
        sigma = d.sigma if d.sigma is not None else abs(mean) * d.sigma_pct / 100.0
        lo, hi = d.low, d.high
    if sigma == 0.0:
        return None
    vals = [nominal - sigma, nominal + sigma]
    if d.dist == "uniform" and abs((d.high - d.low) - 360.0) < 1e-9:
        return sigma, vals[0] % 360.0, vals[1] % 360.0
    if lo is not None:
        vals = [max(v, lo) for v in vals]
    if hi is not None:
        vals = [min(v, hi) for v in vals]
    return sigma, vals[0], vals[1]


@dataclass
class Sensitivity:
    """One dispersion's ±1σ effect on one output.

    Attributes
    ----------
    dispersion : str
        Slot (``"conditions.spin"``).
    sigma : float
        1σ of the dispersion, in the slot's units.
    low_value, high_value : float
        The input values run (nominal ∓ σ, clipped; see :func:`one_sigma_values`).
    minus, plus : float
        Output at -1σ and +1σ (NaN if that case failed).
    delta_minus, delta_plus : float
        Change from the nominal output.
    swing : float
        max(|delta_minus|, |delta_plus|); inf when a case failed (ranked first).
    """

    dispersion: str
    sigma: float
    low_value: float
    high_value: float
    minus: float
    plus: float
    delta_minus: float
    delta_plus: float
    swing: float


@dataclass
class OneAtATime:
    """Ranked ±1σ sensitivities of one output.

    Attributes
    ----------
    output : str
    nominal : float
    rows : list of Sensitivity
        Largest swing first.
    skipped : list of str
        Dispersions without spread (``fixed`` or σ = 0).
    """

    output: str
    nominal: float
    rows: list
    skipped: list

    def to_json(self) -> dict:
        """Plain dict (inf/NaN -> None)."""
        def clean(x):
            return x if isinstance(x, str) or math.isfinite(x) else None
        return {"output": self.output, "nominal": clean(self.nominal),
                "rows": [{k: clean(v) for k, v in vars(r).items()} for r in self.rows],
                "skipped": list(self.skipped)}

    def format_table(self) -> str:
        """Aligned text, one line per dispersion."""
        head = f"{self.output}: nominal {self.nominal:.5g}, one at a time ±1σ"
        body = [(r.dispersion, f"{r.sigma:.4g}", f"{r.delta_minus:+.4g}", f"{r.delta_plus:+.4g}")
                for r in self.rows]
        return text_table(head, ("dispersion", "1 sigma", "at -1 sigma", "at +1 sigma"), body)


@dataclass
class OATDesign:
    """The rows of a one-at-a-time study: the nominal, then -1σ and +1σ of each slot.

    Attributes
    ----------
    slots : list of str
        The slots moved, in :data:`SLOTS` order.
    specs : list of tuple
        (σ, value at -1σ, value at +1σ) of each (:func:`one_sigma_values`).
    skipped : list of str
        Dispersions without spread (``fixed`` or σ = 0).
    rows : ndarray (1 + 2 len(slots), len(INPUT_COLUMNS))
        The rows of inputs.
    """

    slots: list
    specs: list
    skipped: list
    rows: np.ndarray


def sample(vehicle: Vehicle, dispersions: dict) -> OATDesign:
    """The nominal row and each dispersion's -1σ and +1σ rows (all others nominal)."""
    nominal = nominals(vehicle)
    slots, specs, skipped = [], [], []
    for slot in SLOTS:
        d = dispersions.get(slot)
        if d is None:
            continue
        v = one_sigma_values(d, nominal[slot])
        if v is None:
            skipped.append(slot)
            continue
        slots.append(slot)
        specs.append(v)
    cases = [{}] + [{s: Dispersion(s, "fixed", value=x)} for s, v in zip(slots, specs)
                    for x in v[1:]]
    rows = np.concatenate([sample_inputs(0, 0, 1, disp, vehicle) for disp in cases])
    return OATDesign(slots, specs, skipped, rows)


def analyze(design: OATDesign, data: np.ndarray, outputs) -> dict:
    """``{output: OneAtATime}`` of the rows' headline numbers ``data`` (row order of
    ``design.rows``)."""
    out = {}
    for key in outputs:
        y = data[:, HEADLINE_KEYS.index(key)]
        rows = []
        for i, (slot, (sigma, lo, hi)) in enumerate(zip(design.slots, design.specs)):
            dm, dp = y[1 + 2 * i] - y[0], y[2 + 2 * i] - y[0]
            swing = max(abs(dm), abs(dp)) if np.isfinite(dm) and np.isfinite(dp) else math.inf
            rows.append(Sensitivity(slot, float(sigma), float(lo), float(hi), float(y[1 + 2 * i]),
                                    float(y[2 + 2 * i]), float(dm), float(dp), float(swing)))
        rows.sort(key=lambda r: -r.swing)
        out[key] = OneAtATime(key, float(y[0]), rows, list(design.skipped))
    return out


def one_at_a_time(vehicle: Vehicle | None = None, dispersions=None, outputs=None, *,
                  model: str = "exact", executor=None, progress=None) -> dict:
    """±1σ one-at-a-time sensitivities around the nominal vehicle.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Nominal vehicle (default Scanner case 1).
    dispersions : dict, path or None
        As in :func:`stagesep_core.studies.montecarlo.monte_carlo` (None: defaults).
    outputs : sequence of str, optional
        Headline keys (default all).
    model : str
        Model of the runs (the nominal is run the same way).
    executor, progress
        As in :func:`stagesep_core.studies.sweeps.sweep_cases`.

    Returns
    -------
    dict
        ``{output: OneAtATime}``.
    """
    vehicle = scanner(1) if vehicle is None else vehicle
    dispersions = resolve_dispersions(dispersions, model, vehicle)
    default_outputs = outputs is None
    outputs = list(HEADLINE_KEYS) if outputs is None else list(outputs)
    for key in outputs:
        if key not in HEADLINE_KEYS:
            raise InputError("output", key, "must be a headline key: " + ", ".join(HEADLINE_KEYS))
    design = sample(vehicle, dispersions)
    if int(validity(design.rows[:1], vehicle)[0][0]) != 0:
        raise InputError("vehicle", vehicle.name, "nominal vehicle is not a valid case")
    data, _ = run_design(design.rows, vehicle, model, executor=executor, progress=progress)
    if not np.all(np.isfinite(data[0, BASIC_COLUMNS])):
        raise InputError("vehicle", vehicle.name, f"nominal case did not complete with {model}")
    if default_outputs:      # the outputs this model and vehicle give numbers for
        outputs = [k for k in outputs if np.isfinite(data[0, HEADLINE_KEYS.index(k)])]
    return analyze(design, data, outputs)
