"""What the sensitivity methods share: the inputs they rank, the outputs they take, a text table."""

from __future__ import annotations

import numpy as np

from ...inputs.outputs import HEADLINE_KEYS
from ...inputs.vehicle import InputError
from ..sampling import INPUT_COLUMNS, SLOT_TABLE

__all__ = ["DERIVED_INPUT_COLUMNS", "text_table", "default_inputs", "outputs_given"]

#: Monte Carlo input columns left out of the default regression: the sample
#: index, and columns that enter the model only through others (the rates'
#: phase and radius and the product of inertia's azimuth ψ act through the
#: integrated rates ``q0_model_rad_s, r0_model_rad_s``; the body-axis rates
#: are those rotated back).  Regressing on what the model integrates keeps the
#: regressors functionally distinct.
DERIVED_INPUT_COLUMNS = ("sample",) + tuple(r.column for r in SLOT_TABLE if not r.regressor)



def text_table(title: str, head: tuple, body: list) -> str:
    rows = [head] + body
    w = [max(len(r[j]) for r in rows) for j in range(len(head))]
    lines = [title] + ["  ".join(c.ljust(w[0]) if j == 0 else c.rjust(w[j])
                                 for j, c in enumerate(r)) for r in rows]
    return "\n".join(lines)


def default_inputs(samples) -> list:
    n_in = getattr(samples, "n_inputs", 0) or len(INPUT_COLUMNS)
    return [c for c in samples.columns[:n_in] if c not in DERIVED_INPUT_COLUMNS]


def outputs_given(data, ok, outputs) -> list:
    if outputs is None:
        return [k for j, k in enumerate(HEADLINE_KEYS) if np.any(np.isfinite(data[ok, j]))]
    for key in outputs:
        if key not in HEADLINE_KEYS:
            raise InputError("output", key, "must be a headline key: " + ", ".join(HEADLINE_KEYS))
    return list(outputs)
