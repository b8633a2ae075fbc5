"""The notebook harness's old path: ``stagesep_core.studies.study`` *is*
:mod:`stagesep_core.studies.workbook.study` (one module, not a copy), for callers written
before the harness moved to :mod:`stagesep_core.studies.workbook`."""

import sys

from .workbook import study as _study

sys.modules[__name__] = _study
