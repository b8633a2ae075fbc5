"""stagesep_core: stage-separation dynamics of spin-stabilized rockets.

D. R. Longren, "Stage Separation Dynamics of Spin-Stabilized Rockets" (Honeywell;
AIAA).  Three models of the same event share one API:

* ``longren``   -- the paper's reduced equations as printed (OCR repairs named);
* ``exact``     -- two rigid bodies, Newton-Euler, shoe/rail constraints exact;
* ``corrected`` -- the reduced equations repaired to agree with ``exact``.

>>> from stagesep_core import scanner, simulate
>>> simulate(scanner(case=1), model="corrected").summary()["t_rear_release_s"]  # doctest: +SKIP
"""

from importlib import metadata as _metadata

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
from .runs.result import HEADLINE_KEYS, HEADLINE_UNITS, SeparationResult  # noqa: F401
from .runs.simulate import MODELS, simulate  # noqa: F401
from .inputs.vehicle_io import load_vehicle  # noqa: F401

try:            # the one version: the package metadata (pyproject.toml)
    __version__ = _metadata.version("stagesep")
except _metadata.PackageNotFoundError:  # pragma: no cover - run from a source tree not installed
    __version__ = "unknown"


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
    "simulate": ".runs.simulate",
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
    if name in _SUBMODULES:
        import importlib

        return importlib.import_module(_SUBMODULES[name], __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
