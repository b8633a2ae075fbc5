"""Figures and tables for the notebooks and the report (no physics): the one name the
notebooks use, ``plots.<figure>``.

The figures live in two modules below this one: :mod:`.plots_base` (the session's style and
numbering, tables, histories, Fig. 2) and :mod:`.plots_scans` (scans, heat maps, the
JupyterLab explorer, conservation drifts); this module re-exports both, so neither imports
the other's façade (no import circle).
"""

from .plots_base import *  # noqa: F401,F403
from .plots_base import (HEADLINE_FORMATS, HEADLINE_LABELS, MODEL_STYLE,  # noqa: F401
                         __all__ as _base_all, decade_bound, fmt, table_markdown)
from .plots_scans import *  # noqa: F401,F403
from .plots_scans import __all__ as _scans_all

__all__ = [*_base_all, *_scans_all, "HEADLINE_FORMATS", "HEADLINE_LABELS", "MODEL_STYLE",
           "decade_bound", "fmt", "table_markdown"]
