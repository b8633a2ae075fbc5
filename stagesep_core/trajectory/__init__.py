"""Staging inside a 6-DOF trajectory (issue 26): the state at staging from a RocketPy flight,
the vehicle with those conditions, and the upper stage's state handed back to RocketPy.

RocketPy is the optional extra ``stagesep[trajectory]``; nothing in this package imports it
at import time (a ``Flight`` is read through its public callables), so the CLI's
``--staging-state FILE.json`` works without it.  Frames and the axis mapping:
:mod:`.frames` and docs/trajectory.md.
"""

from .frames import (attitude_history, matrix_to_quat, project_to_rocketpy, quat_multiply,
                     quat_to_matrix, to_project_body, to_rocketpy_body)
from .handover import (STANDARD_GRAVITY, rocketpy_mass_properties, separation_end_time,
                       staging_state, staging_states, upper_attitude,
                       upper_stage_initial_solution)
from .state import (StagingState, at_staging, read_staging_state, read_staging_states,
                    write_staging_states)

__all__ = ["StagingState", "at_staging", "read_staging_state", "staging_state",
           "staging_states", "write_staging_states", "read_staging_states",
           "upper_stage_initial_solution", "separation_end_time", "upper_attitude",
           "rocketpy_mass_properties", "require_rocketpy", "EXTRA_HINT", "STANDARD_GRAVITY",
           "project_to_rocketpy", "to_project_body", "to_rocketpy_body", "quat_to_matrix",
           "matrix_to_quat", "quat_multiply", "attitude_history"]

#: the one line every entry point that needs RocketPy says without it
EXTRA_HINT = ("RocketPy is not installed: it comes with the extra, "
              "pip install 'stagesep[trajectory]' (or make trajectory)")


def require_rocketpy():
    """The ``rocketpy`` module; without it an ImportError of one line naming the extra."""
    try:
        import rocketpy
    except ImportError:
        raise ImportError(EXTRA_HINT) from None
    return rocketpy
