"""pytest's collection of notebooks/ (``make test`` runs ``pytest --nbval-lax notebooks/``).

Notebook 07 (staging inside a RocketPy trajectory, issue 26) needs the optional extra
stagesep[trajectory]; it is an example document of its own, executed by ``make trajectory``
(and in CI by .ci/run), not by nbval: ``make test`` must not need RocketPy.
"""

collect_ignore = ["07_staging_in_trajectory.ipynb"]
