"""Which dispersion drives each output: regression on samples, ±1σ sensitivities.

Two complementary answers (definitions and limits in ``docs/verdicts.md``):

* :func:`regression_contributions` -- from Monte Carlo samples, an ordinary
  least-squares fit of each output on the dispersed inputs, standardised:
  ``(y - ȳ)/s_y = Σ_j SRC_j (x_j - x̄_j)/s_xj + ε``.  ``SRC_j`` (the standardised
  regression coefficient) is the change of y, in standard deviations of y,
  per standard deviation of x_j; for independent inputs ``Σ SRC_j² = R²``, and
  ``share_j = SRC_j² / Σ_k SRC_k²`` is input j's share of the variance the
  linear fit explains.  R² says how much of the scatter a linear model
  explains at all: a small R² means the ranking describes a minor part of it.
* :func:`one_at_a_time` -- around the nominal vehicle, each dispersion moved
  by -1σ and +1σ (σ of its definition in :mod:`stagesep_core.montecarlo`) with
  all others nominal, run through :func:`stagesep_core.sweeps.sweep_cases`.
  Local and free of sampling noise, but blind to interactions.

Both return data only (plotting is elsewhere), ranked by size of effect.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import montecarlo as _mc
from .models.headline import EXACT_ONLY_KEYS
from .models.params import params_batch
from .result import HEADLINE_KEYS
from .sweeps import sweep_cases
from .vehicle import InputError, Vehicle, scanner

__all__ = [
    "DERIVED_INPUT_COLUMNS",
    "InputContribution",
    "RegressionContributions",
    "regression_contributions",
    "one_sigma_values",
    "Sensitivity",
    "OneAtATime",
    "one_at_a_time",
]

#: Monte Carlo input columns left out of the default regression: the sample
#: index, and columns that enter the model only through others (the rates'
#: phase and radius and the product of inertia's azimuth ψ act through the
#: integrated rates ``q0_model_rad_s, r0_model_rad_s``; the body-axis rates
#: are those rotated back).  Regressing on what the model integrates keeps the
#: regressors functionally distinct.
DERIVED_INPUT_COLUMNS = ("sample", "lower_ixz_direction_deg", "rate_phase_deg",
                         "rate_radius_rad_s", "q0_rad_s", "r0_rad_s",
                         "upper_izz_slug_ft2", "lower_izz_slug_ft2",      # scale with iyy
                         "rate_center_q_rad_s", "rate_center_r_rad_s")    # act through the rates


# ==========================================================================
# (a) Standardised regression on Monte Carlo samples
# ==========================================================================
@dataclass
class InputContribution:
    """One input's part in one output (a row of :class:`RegressionContributions`).

    Attributes
    ----------
    input : str
        Input column.
    coefficient : float
        Regression coefficient dy/dx, output units per input unit.
    src : float
        Standardised regression coefficient β s_x / s_y.
    share : float
        SRC² / Σ SRC²: share of the explained variance (sums to 1 over inputs).
    """

    input: str
    coefficient: float
    src: float
    share: float


@dataclass
class RegressionContributions:
    """Ranked contributions of the inputs to one output.

    Attributes
    ----------
    output : str
    n : int
        Samples used.
    n_excluded : int
        Samples left out (did not complete, or non-finite output) -- reported,
        since a fit cannot use them.
    r2 : float
        Coefficient of determination of the linear fit.
    rows : list of InputContribution
        Ranked by |SRC|, largest first.
    """

    output: str
    n: int
    n_excluded: int
    r2: float
    rows: list

    def to_json(self) -> dict:
        """Plain dict."""
        return {"output": self.output, "n": self.n, "n_excluded": self.n_excluded,
                "r2": self.r2, "rows": [vars(r).copy() for r in self.rows]}

    def format_table(self) -> str:
        """Aligned text, one line per input."""
        head = f"{self.output}: R^2 = {self.r2:.3f}, {self.n} samples ({self.n_excluded} excluded)"
        body = [(r.input, f"{r.src:+.3f}", f"{100 * r.share:.1f} %", f"{r.coefficient:.4g}")
                for r in self.rows]
        return _text_table(head, ("input", "SRC", "share", "dy/dx"), body)


def _text_table(title: str, head: tuple, body: list) -> str:
    rows = [head] + body
    w = [max(len(r[j]) for r in rows) for j in range(len(head))]
    lines = [title] + ["  ".join(c.ljust(w[0]) if j == 0 else c.rjust(w[j])
                                 for j, c in enumerate(r)) for r in rows]
    return "\n".join(lines)


def _default_inputs(samples) -> list:
    n_in = getattr(samples, "n_inputs", 0) or len(_mc.INPUT_COLUMNS)
    return [c for c in samples.columns[:n_in] if c not in DERIVED_INPUT_COLUMNS]


def _fit(X: np.ndarray, y: np.ndarray):
    """Standardised least squares -> (src, coefficient, r2)."""
    sx, sy = X.std(axis=0, ddof=1), y.std(ddof=1)
    Z = (X - X.mean(axis=0)) / sx
    if sy == 0.0:
        zeros = np.zeros(X.shape[1])
        return zeros, zeros, float("nan")
    zy = (y - y.mean()) / sy
    src, *_ = np.linalg.lstsq(Z, zy, rcond=None)
    resid = zy - Z @ src
    r2 = 1.0 - float(resid @ resid) / float(zy @ zy)
    return src, src * sy / sx, r2


def regression_contributions(samples, outputs=None, inputs=None) -> dict:
    """Standardised regression of each output on the dispersed inputs.

    Parameters
    ----------
    samples : Table
        A :class:`~stagesep_core.montecarlo.MonteCarloResult` (or any table
        with ``columns``, ``column(key)`` and ``status``).
    outputs : sequence of str, optional
        Output columns (default: the headline keys present).
    inputs : sequence of str, optional
        Input columns (default: the Monte Carlo inputs except
        :data:`DERIVED_INPUT_COLUMNS`); only those that vary over the samples
        used are kept.

    Returns
    -------
    dict
        ``{output: RegressionContributions}``.

    Raises
    ------
    InputError
        Unknown columns, or fewer usable samples than inputs + 2.
    """
    if outputs is None:       # every headline output the samples hold numbers for
        ok = np.asarray(samples.status) == 0
        outputs = [k for k in HEADLINE_KEYS if k in samples.columns
                   and np.isfinite(samples.column(k)[ok]).any()]
    outputs = list(outputs)
    inputs = _default_inputs(samples) if inputs is None else list(inputs)
    for name in list(outputs) + list(inputs):
        if name not in samples.columns:
            raise InputError("column", name, "not in the table; columns: " + ", ".join(samples.columns))
    ok = np.asarray(samples.status) == 0
    X_all = np.stack([np.asarray(samples.column(c), dtype=float) for c in inputs], axis=1)
    ok &= np.all(np.isfinite(X_all), axis=1)
    out = {}
    for key in outputs:
        y_all = np.asarray(samples.column(key), dtype=float)
        use = ok & np.isfinite(y_all)
        X, y = X_all[use], y_all[use]
        vary = [j for j in range(X.shape[1]) if X.shape[0] > 1 and np.ptp(X[:, j]) > 0]
        if X.shape[0] < len(vary) + 2 or not vary:
            raise InputError(f"samples for {key}", int(X.shape[0]),
                             f"need at least {len(vary) + 2} usable samples and one varying input")
        src, coef, r2 = _fit(X[:, vary], y)
        total = float(np.sum(src ** 2))
        rows = [InputContribution(inputs[j], float(coef[i]), float(src[i]),
                                  float(src[i] ** 2 / total) if total > 0 else 0.0)
                for i, j in enumerate(vary)]
        rows.sort(key=lambda r: -abs(r.src))
        out[key] = RegressionContributions(key, int(use.sum()), int(len(y_all) - use.sum()),
                                           float(r2), rows)
    return out


# ==========================================================================
# (b) One-at-a-time ±1σ sensitivities
# ==========================================================================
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
        return _text_table(head, ("dispersion", "1 sigma", "at -1 sigma", "at +1 sigma"), body)


def _oat_cases(vehicle: Vehicle, dispersions: dict, model: str = "exact"):
    """Nominal + (-σ, +σ) vehicles per dispersion -> (slots, specs, vehicles, valid)."""
    nominals = _mc._nominals(vehicle)
    slots, specs, skipped = [], [], []
    for slot in _mc.SLOTS:
        d = dispersions.get(slot)
        if d is None:
            continue
        v = one_sigma_values(d, nominals[slot])
        if v is None:
            skipped.append(slot)
            continue
        slots.append(slot)
        specs.append(v)
    cases = [{}] + [{s: _mc.Dispersion(s, "fixed", value=x)} for s, v in zip(slots, specs)
                    for x in v[1:]]
    vehicles, valid = [], []
    for disp in cases:
        row = _mc.sample_inputs(0, 0, 1, disp, vehicle)
        good = int(_mc._validity(row, vehicle)[0][0]) == 0
        valid.append(good)
        if good:
            vehicles.append(_mc.sample_vehicle(row[0], vehicle, model))
    return slots, specs, skipped, vehicles, np.array(valid)


def one_at_a_time(vehicle: Vehicle | None = None, dispersions=None, outputs=None, *,
                  model: str = "exact", executor=None, progress=None) -> dict:
    """±1σ one-at-a-time sensitivities around the nominal vehicle.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Nominal vehicle (default Scanner case 1).
    dispersions : dict, path or None
        As in :func:`stagesep_core.montecarlo.monte_carlo` (None: defaults).
    outputs : sequence of str, optional
        Headline keys (default all).
    model : str
        Model of the runs (the nominal is run the same way).
    executor, progress
        As in :func:`stagesep_core.sweeps.sweep_cases`.

    Returns
    -------
    dict
        ``{output: OneAtATime}``.
    """
    vehicle = scanner(1) if vehicle is None else vehicle
    if dispersions is None:
        dispersions = _mc.default_dispersions(model, vehicle)
    elif not isinstance(dispersions, dict):
        dispersions = _mc.load_dispersions(dispersions)
    default_outputs = outputs is None
    outputs = list(HEADLINE_KEYS) if outputs is None else list(outputs)
    for key in outputs:
        if key not in HEADLINE_KEYS:
            raise InputError("output", key, "must be a headline key: " + ", ".join(HEADLINE_KEYS))
    slots, specs, skipped, vehicles, valid = _oat_cases(vehicle, dispersions, model)
    if not valid[0]:
        raise InputError("vehicle", vehicle.name, "nominal vehicle is not a valid case")
    params = params_batch(vehicles)
    data_ok, status, _ = sweep_cases(params, vehicles, model, executor=executor, progress=progress)
    data = np.full((valid.size, len(HEADLINE_KEYS)), np.nan)
    data[valid] = np.where((status == 0)[:, None], data_ok, np.nan)
    required = [j for j, k in enumerate(HEADLINE_KEYS) if k not in EXACT_ONLY_KEYS]
    if not np.all(np.isfinite(data[0, required])):
        raise InputError("vehicle", vehicle.name, f"nominal case did not complete with {model}")
    if default_outputs:      # the outputs this model and vehicle give numbers for
        outputs = [k for k in outputs if np.isfinite(data[0, HEADLINE_KEYS.index(k)])]
    out = {}
    for key in outputs:
        y = data[:, HEADLINE_KEYS.index(key)]
        rows = []
        for i, (slot, (sigma, lo, hi)) in enumerate(zip(slots, specs)):
            dm, dp = y[1 + 2 * i] - y[0], y[2 + 2 * i] - y[0]
            swing = max(abs(dm), abs(dp)) if np.isfinite(dm) and np.isfinite(dp) else math.inf
            rows.append(Sensitivity(slot, float(sigma), float(lo), float(hi), float(y[1 + 2 * i]),
                                    float(y[2 + 2 * i]), float(dm), float(dp), float(swing)))
        rows.sort(key=lambda r: -r.swing)
        out[key] = OneAtATime(key, float(y[0]), rows, list(skipped))
    return out
