"""stagesep_core: stage-separation dynamics of spin-stabilized rockets.

D. R. Longren, "Stage Separation Dynamics of Spin-Stabilized Rockets" (Honeywell;
AIAA).  Three models of the same event share one API:

* ``longren``   -- the paper's reduced equations as printed (OCR repairs named);
* ``exact``     -- two rigid bodies, Newton-Euler, shoe/rail constraints exact;
* ``corrected`` -- the reduced equations repaired to agree with ``exact``.

>>> from stagesep_core import scanner, simulate
>>> simulate(scanner(case=1), model="corrected").summary()["t_rear_release_s"]  # doctest: +SKIP
"""

import importlib as _importlib

from .inputs.vehicle import (  # noqa: F401
    DEFAULT_PHASE1_TRAVEL_FT,
    SCANNER_CASES,
    GuideGeometry,
    InputError,
    SeparationConditions,
    Stage,
    Vehicle,
    eq63_rates,
    scanner,
)
from .inputs.vehicle_io import load_vehicle  # noqa: F401


def _version() -> str:
    """The one version: the package metadata (pyproject.toml); read on first use
    (importlib.metadata costs about 0.1-0.2 s)."""
    from importlib import metadata

    try:
        return metadata.version("stagesep")
    except metadata.PackageNotFoundError:  # pragma: no cover - a source tree not installed
        return "unknown"


#: Names of the package top that need the models (numba, scipy.integrate: about 1.5 s):
#: imported on first use, so that ``import stagesep_core`` (the CLI's --help, a vehicle
#: file's check) loads neither.  name -> (module, attribute).
_LAZY = {
    "simulate": (".runs.simulate", "simulate"),
    "MODELS": (".models.table", "MODELS"),
    "SeparationResult": (".runs.result", "SeparationResult"),
    "HEADLINE_KEYS": (".models.headline", "HEADLINE_KEYS"),
    "HEADLINE_UNITS": (".models.headline", "HEADLINE_UNITS"),
}

__all__ = ["DEFAULT_PHASE1_TRAVEL_FT", "SCANNER_CASES", "GuideGeometry", "InputError",
           "SeparationConditions", "Stage", "Vehicle", "eq63_rates", "scanner", "load_vehicle",
           *_LAZY]

#: Modules that keep their old name at the package top (``from stagesep_core import plots``),
#: imported on first use so that ``import stagesep_core`` stays light.
_SUBMODULES = {
    "parameters": ".inputs.parameters",
    "outputs": ".inputs.outputs",
    "statuses": ".inputs.statuses",
    "units": ".inputs.units",
    "tomlio": ".inputs.tomlio",
    "textsafe": ".inputs.textsafe",
    "vehicle": ".inputs.vehicle",
    "vehicle_io": ".inputs.vehicle_io",
    "plausibility": ".inputs.plausibility",
    "result": ".runs.result",
    "model_scope": ".runs.model_scope",
    "sweeps": ".studies.sweeps",
    "montecarlo": ".studies.montecarlo",
    "dispersions": ".studies.dispersions",
    "requirements": ".studies.requirements",
    "orderstats": ".studies.statistics.orderstats",
    "verdict": ".studies.verdict",
    "verdict_text": ".studies.verdict.text",
    "joint": ".studies.statistics.joint",
    "sequential": ".studies.statistics.sequential",
    "contributions": ".studies.contributions",
    "design": ".studies.design",
    "paper": ".studies.paper",
    "study": ".studies.study",
    "sampling": ".studies.sampling",
    "statistics": ".studies.statistics",
    "sensitivity": ".studies.sensitivity",
    "binomial": ".studies.statistics.binomial",
    "coning": ".models.coning",
    "plots": ".figures.plots",
    "plots_base": ".figures.plots_base",
    "plots_scans": ".figures.plots_scans",
    "plots_margins": ".figures.plots_margins",
    "plots_notes": ".figures.plots_notes",
    "plots_separation": ".figures.plots_separation",
}


def __getattr__(name):
    if name == "__version__":
        globals()[name] = value = _version()
        return value
    if name in _LAZY:
        module, attribute = _LAZY[name]
        value = getattr(_importlib.import_module(module, __name__), attribute)
        globals()[name] = value           # once: later look-ups do not come here
        return value
    if name in _SUBMODULES:
        return _importlib.import_module(_SUBMODULES[name], __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | set(_SUBMODULES))
