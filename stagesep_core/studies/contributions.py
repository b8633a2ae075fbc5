"""The sensitivity methods under their old name (``stagesep_core.studies.contributions``;
notebook 05, the CLI): :mod:`stagesep_core.studies.sensitivity` holds them, one module per
method."""

from .sensitivity import *  # noqa: F401,F403
from .sensitivity import __all__  # noqa: F401
