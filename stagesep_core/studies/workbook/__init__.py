"""The notebook harness: what a workbook notebook calls besides the models and the figures.

Its contract:

* :mod:`.study` -- ``study.setup(globals())``: the notebook's parameters checked (one
  :class:`~.study.ParameterError` naming the parameter, its value and what is allowed), the
  study's vehicle loaded and overridden (``from stagesep_core import study``);
* :mod:`.chapters` -- the computations a chapter reports (phase-1 metrics, the Eq. (63)
  circle, the paper's release interval, the vehicle without its separation system), plain
  functions with tests, so that a notebook holds narrative and calls only;
* :mod:`.findings` -- one typed record per chapter (fields with units) that the notebook
  fills and the report's summary reads by attribute: a missing, misspelled or mistyped
  finding fails where it is written or read, naming it.

It imports the layers below (inputs, runs, models through runs) and the other studies; the
figures and reports import it, never the other way.
"""
