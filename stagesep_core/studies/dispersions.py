"""The dispersions of the Monte Carlo under their old name (``from stagesep_core import
dispersions``; notebook 05): :mod:`stagesep_core.studies.sampling` holds them (the slots,
their distributions, the defaults, the files)."""

from .sampling import *  # noqa: F401,F403
from .sampling import __all__  # noqa: F401
