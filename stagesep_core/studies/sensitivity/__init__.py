"""Sensitivity: which dispersion drives each output, one module per method.

Contract
1. A method that runs the model has ``sample(...)`` -> rows of inputs (the Monte Carlo's
   :mod:`..sampling` rows: the same slots, distributions and packing) and ``analyze(...)`` ->
   its result; the model runs between them through :func:`..sampling.run_design` (SALib's
   ``sample(problem, N)`` / ``analyze(problem, X, Y)``, the model outside).
2. :mod:`.regression` (standardised regression on Monte Carlo samples) and :mod:`.tails`
   (tail drivers) analyse samples the Monte Carlo drew; :mod:`.one_at_a_time` (±1σ) and
   :mod:`.sobol` (SALib's Sobol indices) draw their own designs.
3. Every result is data (a dataclass with ``to_json`` and ``format_table``), ranked by size of
   effect; plotting is :mod:`stagesep_core.figures`'.  Definitions: ``docs/verdicts.md``.
"""

from .common import DERIVED_INPUT_COLUMNS
from .one_at_a_time import OneAtATime, Sensitivity, one_at_a_time, one_sigma_values
from .regression import InputContribution, RegressionContributions, regression_contributions
from .sobol import SobolIndices, sobol_indices
from .tails import AZIMUTH_COLUMNS, TailDriver, tail_drivers

__all__ = ["DERIVED_INPUT_COLUMNS", "InputContribution", "RegressionContributions",
           "regression_contributions", "one_sigma_values", "Sensitivity", "OneAtATime",
           "one_at_a_time", "SobolIndices", "sobol_indices", "TailDriver", "tail_drivers",
           "AZIMUTH_COLUMNS"]
