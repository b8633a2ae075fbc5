"""Statistics of a verdict: pure functions of counts and sorted samples.

Contract
1. Inputs are numbers, counts and arrays (and, for :func:`joint.joint_exceedance`, any table
   with ``columns``, ``column(key)`` and ``status``); nothing here runs a model: this package
   imports nothing of ``runs/``, ``engine/`` or ``models/`` (tests/test_registries.py).
2. :mod:`.binomial` is the one definition of the Clopper-Pearson bounds and intervals;
   :mod:`.orderstats` the order-statistic tolerance bounds and the three outcomes
   (pass / fail / undetermined); :mod:`.sequential` the planned looks of a sequential
   verdict; :mod:`.joint` the all-requirements statement.
3. Bad arguments raise :class:`~stagesep_core.inputs.parameters.InputError` naming them.
"""
