"""The models: equations of motion, each with the adaptor that plugs it into the batch engine.

* :mod:`.params` -- the kernel parameter vector (one layout for every model);
* :mod:`.reduced` -- Longren's reduced equations as printed (``longren``) and repaired
  (``corrected``): phase 1 (Eqs. 1-29), phase 2 (Eqs. 30-62), free flight;
* :mod:`.exact` -- two rigid bodies by Kane's method, rails enforced exactly;
* :mod:`.batch_reduced`, :mod:`.batch_exact` -- each model as an engine plug-in
  (:class:`stagesep_core.engine.BatchModel`).

A fourth model goes here: its kernels in a module of its own and a ``batch_*`` adaptor
registered in :data:`stagesep_core.engine.registry.BUILTIN`.
"""
