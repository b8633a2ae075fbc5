"""Standardised regression on Monte Carlo samples (:func:`regression_contributions`).

An ordinary least-squares fit of each output on the dispersed inputs, standardised:
``(y - ȳ)/s_y = Σ_j SRC_j (x_j - x̄_j)/s_xj + ε``.  ``SRC_j`` (the standardised regression
coefficient) is the change of y, in standard deviations of y, per standard deviation of
x_j; for independent inputs ``Σ SRC_j² = R²``, and ``share_j = SRC_j² / Σ_k SRC_k²`` is input
j's share of the variance the linear fit explains.  R² says how much of the scatter a linear
model explains at all: a small R² means the ranking describes a minor part of it.  The
samples are the Monte Carlo's (its own sample step); this module is the analysis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...inputs.outputs import HEADLINE_KEYS
from ...inputs.vehicle import InputError
from .common import default_inputs, text_table

__all__ = ["InputContribution", "RegressionContributions", "regression_contributions", "analyze"]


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
        return text_table(head, ("input", "SRC", "share", "dy/dx"), body)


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
        A :class:`~stagesep_core.studies.montecarlo.MonteCarloResult` (or any table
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
    inputs = default_inputs(samples) if inputs is None else list(inputs)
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


#: SALib's name of the method's analysis.
analyze = regression_contributions
