"""The models: equations of motion, each with the adaptor that plugs it into the batch engine.

* :mod:`.params` -- the kernel parameter vector (one layout for every model);
* :mod:`.reduced` -- Longren's reduced equations as printed (``longren``) and repaired
  (``corrected``): phase 1 (Eqs. 1-29), phase 2 (Eqs. 30-62), free flight;
* :mod:`.exact` -- two rigid bodies by Kane's method, rails enforced exactly;
* :mod:`.phases` -- the one-case contract (:class:`~.phases.Phase`, ``event``);
  :mod:`.reduced_case`, :mod:`.exact_case` -- each model's one-case adaptor;
* :mod:`.batch_reduced`, :mod:`.batch_exact` -- each model as an engine plug-in
  (:class:`stagesep_core.engine.BatchModel`);
* :mod:`.headline` -- the headline formulas; :mod:`.compiled` -- their numba copies;
* :mod:`.table` -- the model table: every model once (one-case adaptor, batch plug-in,
  tolerance, what it represents); it registers the plug-ins with the engine.

A fourth model goes here: its kernels, its one-case adaptor, optionally a ``batch_*``
plug-in, and one row of :data:`.table.MODEL_TABLE`.
"""
