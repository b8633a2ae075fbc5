"""The engine's plug-ins by name, and the engines built for them.

The engine imports no model: models register here, the way scipy's ``solve_ivp``
takes any ``OdeSolver``.  The model table (:mod:`stagesep_core.models.table`)
registers the built-in ones when it is imported; a lookup that finds no plug-in first
loads the package's entry points of :data:`ENTRY_POINT_GROUP` (pyproject.toml), so
``from stagesep_core import engine; engine.simulate_batch(...)`` works in a fresh
process although ``import stagesep_core`` loads no model.  Everything else asks for
engines by name.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Callable

import numpy as np

from ..inputs.parameters import InputError
from ..inputs.vehicle import Vehicle
from .build import BatchEngine, BatchOutput
from .model import BatchModel

__all__ = ["register", "batch_models", "default_model", "get_engine", "simulate_batch",
           "params_for"]

#: name -> (factory of its BatchModel, packer of vehicles into its parameter array)
_PLUGINS: dict = {}
_DEFAULT: list = []
_ENGINES: dict = {}
_LOCK = threading.Lock()
#: The entry-point group whose modules register batch models when imported.
ENTRY_POINT_GROUP = "stagesep.batch_models"
_DISCOVERED: list = []


def _discover() -> None:
    """Import the modules of :data:`ENTRY_POINT_GROUP` once (they call :func:`register`)."""
    if _DISCOVERED:
        return
    _DISCOVERED.append(True)
    from importlib.metadata import entry_points   # only on a lookup that found nothing

    for ep in entry_points(group=ENTRY_POINT_GROUP):
        ep.load()


def register(name: str, factory: Callable, pack: Callable | None = None,
             default: bool = False) -> None:
    """Register a batch model.

    Parameters
    ----------
    name : str
        Its name (``simulate_batch(..., model=name)``).
    factory : callable
        ``factory()`` -> :class:`BatchModel` (called once, when first used).
    pack : callable or None
        ``pack(vehicles)`` -> parameter array (n_params, n_cases); None: the
        model takes parameter arrays only.
    default : bool
        Make it the model of :func:`simulate_batch` when none is named.
    """
    with _LOCK:
        _PLUGINS[name] = (factory, pack)
        _ENGINES.pop(name, None)
        if default:
            _DEFAULT[:] = [name]


def batch_models() -> tuple:
    """Names of the registered batch models."""
    _discover()
    return tuple(_PLUGINS)


def default_model() -> str:
    """The model :func:`simulate_batch` uses when none is named."""
    if not _DEFAULT:
        _discover()
    if not _DEFAULT:
        raise InputError("model", None, "no batch model is registered")
    return _DEFAULT[0]


def _plugin(name):
    if isinstance(name, str) and name not in _PLUGINS:
        _discover()
    if not isinstance(name, str) or name not in _PLUGINS:
        raise InputError("model", name, f"the batch engine has: {', '.join(_PLUGINS)}")
    return _PLUGINS[name]


def get_engine(model: BatchModel | str | None = None) -> BatchEngine:
    """The (process-wide, lazily built) engine of a model.

    Parameters
    ----------
    model : BatchModel or str or None
        A model, or the name of a registered one (:func:`batch_models`);
        None: :func:`default_model`.
    """
    if model is None:
        model = default_model()
    if isinstance(model, str):
        factory, _ = _plugin(model)
        with _LOCK:
            eng = _ENGINES.get(model)
            if eng is None:
                eng = _ENGINES[model] = BatchEngine(factory())
            return eng
    if not isinstance(model, BatchModel):
        raise InputError("model", type(model).__name__, "must be a model name or a BatchModel")
    with _LOCK:
        eng = _ENGINES.get(model.name)
        if eng is None or (eng.model is not model and eng.model != model):
            eng = _ENGINES[model.name] = BatchEngine(model)
        return eng


def params_for(vehicles, model: str | None = None) -> np.ndarray:
    """Parameter array (n_params, n_cases) of vehicles for a registered model."""
    _, pack = _plugin(default_model() if model is None else model)
    if pack is None:
        raise InputError("model", model, "takes parameter arrays only")
    return pack(vehicles)


def simulate_batch(vehicles_or_params, model: str | None = None, **options) -> BatchOutput:
    """Headline numbers of many cases with the batch engine.

    Parameters
    ----------
    vehicles_or_params : sequence of Vehicle, or ndarray (n_params, n_cases)
        The cases.
    model : str or None
        A registered model (``"exact"``, the default, or ``"corrected"``).
    **options
        ``rtol``, ``atol``, ``t_max``, ``refine_peaks`` of :meth:`BatchEngine.solve`.

    Returns
    -------
    BatchOutput
        Columns of the model (the outputs registry's headline keys); a case whose
        numbers the trust rule refuses has a non-zero status and NaN outputs.
    """
    name = default_model() if model is None else model
    cases = vehicles_or_params
    if isinstance(cases, np.ndarray):
        if cases.ndim != 2 or cases.dtype.kind not in "fiu":
            raise InputError("vehicles_or_params", f"array of shape {cases.shape}, dtype "
                             f"{cases.dtype}", "must be a float array of shape (n_params, "
                             "n_cases) (models.params.params_batch)")
        P = cases
    elif isinstance(cases, (str, bytes, Vehicle)) or not isinstance(cases, Sequence) \
            or not all(isinstance(v, Vehicle) for v in cases):
        raise InputError("vehicles_or_params", cases if isinstance(cases, (str, bytes)) else
                         type(cases).__name__, "must be a sequence of Vehicle or a parameter "
                         "array (models.params.params_batch)")
    else:
        P = params_for(list(cases), name)
    return get_engine(name).solve(P, **options)
