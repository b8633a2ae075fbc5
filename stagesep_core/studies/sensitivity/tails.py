"""Tail drivers: what the worst 1 - p of the samples have in common (:func:`tail_drivers`).

Each input's mean in that tail minus its mean over all, in standard deviations.  Variance
shares rank the spread; this ranks the tail the verdict is about.  Azimuths enter as their
Cartesian components (cos, sin).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...inputs import parameters as _reg
from ...inputs.outputs import HEADLINE_KEYS
from ...inputs.vehicle import InputError
from .common import default_inputs

__all__ = ["TailDriver", "AZIMUTH_COLUMNS", "tail_drivers", "analyze"]


@dataclass
class TailDriver:
    """One input's conditional shift in the worst tail of one output.

    Attributes
    ----------
    input : str
        Input column (an azimuth as ``<column>:cos`` / ``<column>:sin``).
    shift_sigma : float
        (mean in the tail - mean over all) / standard deviation over all.
    tail_mean, mean, std : float
    """

    input: str
    shift_sigma: float
    tail_mean: float
    mean: float
    std: float


#: Azimuth columns, entered as their Cartesian components.
AZIMUTH_COLUMNS = ("lower_ixz_direction_deg", "rate_phase_deg")


def tail_drivers(samples, key: str, side: str = "max", probability: float = 0.99865,
                 min_tail: int = 20) -> dict:
    """Which inputs the worst samples of ``key`` share.

    The tail is the worst fraction 1 - ``probability`` of the completed samples
    (at least ``min_tail`` of them): the largest values for ``side="max"``,
    the smallest for ``"min"``.  For each varying input (the Monte Carlo inputs
    except the sample index and derived columns; azimuths as cos and sin) the
    shift of its tail mean from its overall mean, in its standard deviations.

    Returns
    -------
    dict
        ``{"key", "side", "tail", "completed", "failed", "drivers": [TailDriver ...]}``,
        drivers ranked by |shift|.
    """
    if side not in ("max", "min"):
        raise InputError("side", side, "must be 'max' or 'min'")
    if not 0.0 < _reg.as_number("probability", probability) < 1.0:   # NaN too
        raise InputError("probability", probability, "must be in (0, 1): the tail is the worst 1 - p")
    if key not in getattr(samples, "columns", ()):
        raise InputError("key", key, "is not an output of the samples; outputs: "
                         + ", ".join(HEADLINE_KEYS))
    y = np.asarray(samples.column(key), dtype=float)
    ok = (np.asarray(samples.status) == 0) & np.isfinite(y)
    n_ok = int(ok.sum())
    m = min(n_ok, max(int(min_tail), int(math.ceil((1.0 - probability) * n_ok - 1e-9))))
    if m < 2:
        raise InputError("samples", n_ok, "too few completed samples for a tail")
    cols = {}
    for c in default_inputs(samples) + [c for c in AZIMUTH_COLUMNS if c in samples.columns]:
        x = np.asarray(samples.column(c), dtype=float)[ok]
        if c in AZIMUTH_COLUMNS:
            cols[c + ":cos"], cols[c + ":sin"] = np.cos(np.radians(x)), np.sin(np.radians(x))
        else:
            cols[c] = x
    order = np.argsort(y[ok])
    tail = order[-m:] if side == "max" else order[:m]
    drivers = []
    for c, x in cols.items():
        sd = float(np.std(x))
        if sd == 0.0:
            continue
        drivers.append(TailDriver(c, float((x[tail].mean() - x.mean()) / sd),
                                  float(x[tail].mean()), float(x.mean()), sd))
    drivers.sort(key=lambda d: -abs(d.shift_sigma))
    return {"key": key, "side": side, "tail": m, "completed": n_ok,
            "failed": int(y.size - n_ok), "drivers": drivers}


#: SALib's name of the method's analysis (the samples are the Monte Carlo's).
analyze = tail_drivers
