"""The built-in models of the batch engine, and the engines built for them.

A model is registered here once, by name, with the function that builds its
:class:`~stagesep_core.engine.model.BatchModel`; everything else (sweeps,
Monte Carlo, the CLI) asks for engines by that name.
"""

from __future__ import annotations

import threading
from typing import Sequence

import numpy as np

from ..models.batch_exact import exact_model
from ..models.batch_reduced import corrected_model
from ..models.params import params_batch
from .build import BatchEngine, BatchOutput
from .model import BatchModel

__all__ = ["BUILTIN", "BATCH_MODELS", "DEFAULT_MODEL", "STATUS_TEXT", "get_engine",
           "simulate_batch", "params_for"]

#: Built-in batch models: name -> factory of its BatchModel.
BUILTIN = {"exact": exact_model, "corrected": corrected_model}
#: Names of the models the batch engine integrates (``longren`` runs case by case).
BATCH_MODELS = tuple(BUILTIN)
#: The model every path uses unless told otherwise.
DEFAULT_MODEL = "exact"

#: Meaning of the per-case status codes returned by the engine.
STATUS_TEXT = {
    0: "ok",
    1: "phase 1: no event before t_max",
    2: "phase 1: step size underflow",
    3: "phase 1: separation stalled (binding): sliding stopped before front release",
    4: "phase 1: step limit reached",
    11: "phase 2: no event before t_max",
    12: "phase 2: step size underflow",
    13: "phase 2: separation stalled (binding): sliding stopped before rear release",
    14: "phase 2: step limit reached",
    21: "phase 3: no event (aft-end exit) before t_max",
    22: "phase 3: step size underflow",
    24: "phase 3: step limit reached",
    30: "recontact: the stages close again (relative axial velocity turned negative before "
        "the aft end cleared the lower stage)",          # issue 16, build.STATUS_RECONTACT
}
#: Status codes that mean a binding separation (friction stopped the sliding).
STALLED = (3, 13)

_ENGINES: dict = {}
_LOCK = threading.Lock()


def get_engine(model: BatchModel | str = DEFAULT_MODEL) -> BatchEngine:
    """The (process-wide, lazily built) engine of a model.

    Parameters
    ----------
    model : BatchModel or str
        A model, or the name of a built-in one (:data:`BATCH_MODELS`).
    """
    from ..vehicle import InputError

    with _LOCK:
        if isinstance(model, str):
            if model not in BUILTIN:
                raise InputError("model", model,
                                 f"the batch engine has: {', '.join(BATCH_MODELS)}")
            eng = _ENGINES.get(model)
            if eng is None:
                eng = _ENGINES[model] = BatchEngine(BUILTIN[model]())
            return eng
        eng = _ENGINES.get(model.name)
        if eng is None or (eng.model is not model and eng.model != model):
            eng = _ENGINES[model.name] = BatchEngine(model)
        return eng


def params_for(vehicles: Sequence) -> np.ndarray:
    """Parameter array (n_params, n_cases) of vehicles, layout :data:`~stagesep_core.models.params.PARAM_NAMES`."""
    return params_batch(vehicles)


def simulate_batch(vehicles_or_params, model: str = DEFAULT_MODEL, **options) -> BatchOutput:
    """Headline numbers of many cases with the batch engine.

    Parameters
    ----------
    vehicles_or_params : sequence of Vehicle, or ndarray (n_params, n_cases)
        The cases.
    model : {"exact", "corrected"}
        Model (default ``exact``).
    **options
        ``rtol``, ``atol``, ``t_max``, ``refine_peaks`` of :meth:`BatchEngine.solve`.

    Returns
    -------
    BatchOutput
        Columns :data:`~stagesep_core.models.headline.HEADLINE_KEYS`.
    """
    if isinstance(vehicles_or_params, np.ndarray):
        P = vehicles_or_params
    else:
        P = params_for(vehicles_or_params)
    return get_engine(model).solve(P, **options)
