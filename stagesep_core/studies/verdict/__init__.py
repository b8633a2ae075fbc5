"""Verdicts: outputs against requirements, nominal and statistical.

Contract
1. :mod:`.types`: the result types (:class:`StatisticalCheck`, :class:`VerdictRow`,
   :class:`Verdict`), their outcomes (pass / fail / undetermined), the exit codes (0 pass,
   4 fail or undetermined, 2 bad input) and the JSON.
2. :mod:`.evaluate`: :func:`evaluate`, requirements against a nominal summary and samples;
   pure (no model run), its statistics from :mod:`..statistics`.
3. :mod:`.run`: :func:`check`, which runs the nominal separation and the Monte Carlo (a fixed
   N, or the sequential looks) and evaluates them.
4. :mod:`.units`: labels and units of keys, a verdict in US or SI; :mod:`.text` its table.
Definitions: ``docs/verdicts.md``.
"""

from .evaluate import evaluate
from .run import check
from .types import (EXIT_BAD_INPUT, EXIT_FAIL, EXIT_PASS, FAILED_SAMPLE_RULE, StatisticalCheck,
                    Verdict, VerdictRow)
from .units import label_and_unit

__all__ = ["EXIT_PASS", "EXIT_FAIL", "EXIT_BAD_INPUT", "FAILED_SAMPLE_RULE", "StatisticalCheck",
           "VerdictRow", "Verdict", "evaluate", "check", "label_and_unit"]
