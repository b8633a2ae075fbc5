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

from .vehicle import (  # noqa: F401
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
from .result import HEADLINE_KEYS, HEADLINE_UNITS, SeparationResult  # noqa: F401
from .simulate import MODELS, simulate  # noqa: F401
from .vehicle_io import load_vehicle  # noqa: F401

try:            # the one version: the package metadata (pyproject.toml)
    __version__ = _metadata.version("stagesep")
except _metadata.PackageNotFoundError:  # pragma: no cover - run from a source tree not installed
    __version__ = "unknown"
