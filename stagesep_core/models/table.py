"""The model table: every model once, with what each path needs of it.

One :class:`ModelEntry` per model: its name, the one-case adaptor that builds
its solve_ivp phases (:func:`stagesep_core.runs.simulate`), the factory of its
batch-engine plug-in (None: the model runs case by case), its default
tolerance on the one-case path, and what it represents (which decides the
outputs it gives: :func:`available_outputs`, from the outputs registry).
Importing this module registers the batch plug-ins with the engine, which
itself imports no model.

Adding a model = its kernels (``models/<name>.py``), its one-case adaptor
(``models/<name>_case.py``), optionally its batch plug-in
(``models/batch_<name>.py``), and one row here.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import partial
from typing import Callable

from ..engine.registry import register
from ..inputs.outputs import ATTITUDES, HEADLINE_KEYS, check_available, unavailable
from ..inputs.parameters import InputError
from ..inputs.statuses import distrust
from .batch_exact import exact_model
from .batch_reduced import corrected_model
from .exact_compliant_case import exact_phases
from .params import params_batch
from .reduced_case import ReducedPhases

__all__ = ["ModelEntry", "MODEL_TABLE", "MODELS", "BATCH_MODELS", "DEFAULT_MODEL", "PAPER_MODEL",
           "model_entry",
           "check_model", "available_outputs", "unavailable_outputs", "check_outputs"]


@dataclass(frozen=True)
class ModelEntry:
    """One model.

    Attributes
    ----------
    name : str
        Its name (``--model``, ``model=``).
    description : str
        One line.
    one_case : callable
        ``one_case(vehicle)`` -> an object whose ``initial_state()``, ``phase1()``,
        ``phase2()``, ``free()``, ``phase1_to_phase2(y)``, ``phase2_to_free(y)``
        give the phases (:mod:`.phases`).
    batch : callable or None
        Factory of its :class:`~stagesep_core.engine.BatchModel`; None: case by case.
    rtol : float
        Default relative tolerance of the one-case path (DOP853).
    represents : frozenset of str
        What it tracks beyond the headline basics (:data:`~stagesep_core.inputs.outputs.ATTITUDES`).
    separation_system : bool
        It carries a separation system (springs, thrust tables).
    printed : bool
        It is the paper's equations as printed (the paper's own studies run it).

    The capabilities the studies read instead of a model's name: :attr:`attitudes` (it
    integrates both stages' attitudes, so body-axis products of inertia, c.g. offsets and
    the clearance geometry), :attr:`dispersion_slots` (which Monte Carlo slots apply:
    ``"attitudes"`` or Longren's ``"pitch_plane"``, the product in the pitch plane and the
    rates rotated by its azimuth).
    """

    name: str
    description: str
    one_case: Callable
    batch: Callable | None
    rtol: float = 1e-10
    represents: frozenset = frozenset()
    separation_system: bool = False
    printed: bool = False

    @property
    def attitudes(self) -> bool:
        """It tracks both stages' attitudes (:data:`~stagesep_core.inputs.outputs.ATTITUDES`)."""
        return ATTITUDES in self.represents

    @property
    def dispersion_slots(self) -> str:
        """The Monte Carlo slots that apply: ``"attitudes"`` or ``"pitch_plane"``."""
        return "attitudes" if self.attitudes else "pitch_plane"


#: Every model, in the order the CLI lists them.
MODEL_TABLE = (
    ModelEntry("exact", "two rigid bodies by Kane's method, rails enforced exactly",
               exact_phases, exact_model, represents=frozenset({ATTITUDES}), separation_system=True),
    ModelEntry("longren", "Longren's reduced equations as printed", partial(ReducedPhases, printed=True),
               None, printed=True),
    ModelEntry("corrected", "the reduced equations repaired to agree with exact",
               partial(ReducedPhases, printed=False), corrected_model),
)
_BY_NAME = {m.name: m for m in MODEL_TABLE}
#: Model names.
MODELS = tuple(_BY_NAME)
#: Models the batch engine integrates (the others run case by case).
BATCH_MODELS = tuple(m.name for m in MODEL_TABLE if m.batch is not None)
#: The model every path uses unless told otherwise.
DEFAULT_MODEL = "exact"
#: The paper's equations as printed (the paper's own studies: ``studies/paper.py``).
PAPER_MODEL = next(m.name for m in MODEL_TABLE if m.printed)


def model_entry(model, what: str = "model") -> ModelEntry:
    """The entry of ``model``; ``InputError`` naming ``what`` and the models otherwise."""
    if isinstance(model, str) and model in _BY_NAME:
        return _BY_NAME[model]
    raise InputError(what, model, f"must be one of {', '.join(MODELS)}")


def check_model(model, what: str = "model") -> str:
    """``model`` if it names a model, else ``InputError`` naming ``what``."""
    return model_entry(model, what).name


def unavailable_outputs(model: str, vehicle) -> dict:
    """``{key: why}`` of the outputs ``model`` cannot give for ``vehicle``."""
    entry = model_entry(model)
    geometry = bool(vehicle.has_clearance_geometry)
    separation = bool(getattr(vehicle, "has_separation_system", False))
    out = {}
    for key in HEADLINE_KEYS:
        why = unavailable(key, entry.represents, geometry, separation)
        if why:
            out[key] = why
    return out


def available_outputs(model: str, vehicle) -> tuple:
    """Keys ``model`` gives for ``vehicle``, known before any run (the availability rule)."""
    missing = unavailable_outputs(model, vehicle)
    return tuple(k for k in HEADLINE_KEYS if k not in missing)


def check_outputs(keys, model: str, vehicle, what: str = "output") -> None:
    """``InputError`` for the first of ``keys`` that ``model`` cannot give for ``vehicle``."""
    check_available(keys, model, model_entry(model).represents,
                    bool(vehicle.has_clearance_geometry), what,
                    bool(getattr(vehicle, "has_separation_system", False)))


def _trusting(factory):
    """The plug-in of ``factory`` with the trust rule attached (applied by the engine)."""
    return lambda: dataclasses.replace(factory(), trust=distrust)


for _m in MODEL_TABLE:
    if _m.batch is not None:
        register(_m.name, _trusting(_m.batch), pack=params_batch, default=_m.name == DEFAULT_MODEL)
