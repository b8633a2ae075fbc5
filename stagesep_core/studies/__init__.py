"""Studies: many runs of the models and what they say, by concern.

* :mod:`.sampling` -- the one owner of rows of inputs -> kernel parameters -> results
  (slots, dispersions and their defaults, validity, packing, running blocks of rows);
* :mod:`.statistics` -- pure functions: binomial bounds, order statistics, sequential
  looks, the joint statement (nothing of runs/, engine/, models/);
* :mod:`.verdict` -- types and exit codes, evaluation, running a verdict, its units;
* :mod:`.sensitivity` -- one module per method (sample, analyze; the model run through
  sampling);
* the studies built on them: :mod:`.montecarlo`, :mod:`.sweeps`, :mod:`.design`,
  :mod:`.separation_system`, :mod:`.paper`, :mod:`.requirements`; :mod:`.study` is the
  notebooks' harness.  :mod:`.dispersions` and :mod:`.contributions` keep the old names of
  :mod:`.sampling` and :mod:`.sensitivity` for notebooks.
"""
