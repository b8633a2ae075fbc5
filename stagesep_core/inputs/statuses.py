"""Per-case status codes, their texts, and the trust rule: the one table of them.

A case's status is 0 (numbers are trusted), a code of the batch engine's
phases (``10 * (phase - 1) + kind``: 1-9 phase 1, 11-19 phase 2, 21-29
phase 3), or a code of the case runners (90-99: the runner's own outcome, or
the trust rule's verdict on a completed case).  The ranges are disjoint, so a
code names one thing everywhere (CSV ``status`` columns, Monte Carlo failure
counts, verdict notes).

The trust rule (:func:`distrust`, :func:`untrusted_row`) says where a completed
case's numbers leave the models' domain; the batch engine applies it to every
row it returns, and the one-case path to every ``summary()``.

Adding a status = its constant and its :data:`TEXT` entry here (an engine phase's
code ``10 * (phase - 1) + kind``, a runner's in 90-99), and, if it means "untrusted",
its test in :func:`untrusted_row` and :func:`distrust`.

This module imports only the outputs registry: every layer may use it.
"""

from __future__ import annotations

import math

import numpy as np

from .outputs import EXACT_ONLY_KEYS, HEADLINE_KEYS

__all__ = ["OK", "RECONTACT", "WATCH_HORIZON", "STALLED", "SPIN_REVERSED", "NONFINITE", "INVALID", "INTEGRATION", "FAILED",
           "TEXT", "text", "untrusted_row", "distrust", "TRUST_RULE"]

OK = 0
#: The engine's phase 3 (free flight), kind 5: the gap between the stages closed again (the
#: recontact watch, issue 23: the rear shoe back at the rail end, or the aft end back inside
#: the lower stage).  The case keeps its numbers (``t_recontact_s`` says when,
#: ``recontact_at`` where); every requirement counts it as an exceedance.
RECONTACT = 25
#: Kind 6: the recontact watch reached its horizon (``recontact_horizon``) while the gap can
#: still close; numbers kept; counted as a recontact (conservative).
WATCH_HORIZON = 26
# The runners' codes (90-99).
INVALID = 90            # the case's input was refused
SPIN_REVERSED = 91      # trust rule: spin at rear release not positive
NONFINITE = 92          # trust rule: a required output is not finite
INTEGRATION = 98        # the one-case integration failed (solve_ivp, no release by t_max)
FAILED = 99             # any other error of one case

#: Meaning of every per-case status code.
TEXT = {
    OK: "ok",
    # engine: 10 * (phase - 1) + kind (kinds: 1 no event, 2 step underflow, 3 stalled, 4 step limit)
    1: "phase 1: no event before t_max",
    2: "phase 1: step size underflow",
    3: "phase 1: separation stalled (binding): sliding stopped before front release",
    4: "phase 1: step limit reached",
    11: "phase 2: no event before t_max",
    12: "phase 2: step size underflow",
    13: "phase 2: separation stalled (binding): sliding stopped before rear release",
    14: "phase 2: step limit reached",
    21: "phase 3: no event (aft-end exit) before t_max",
    22: "phase 3: step size underflow",
    24: "phase 3: step limit reached",
    RECONTACT: "recontact: the gap between the stages closed again (the rear shoe back at the "
               "rail end, or the aft end back inside the lower stage)",
    WATCH_HORIZON: "recontact watch: the horizon was reached while the gap can still close "
                   "(counted as a recontact)",
    # runners
    INVALID: "invalid input",
    SPIN_REVERSED: "no result: spin at rear release not positive (the coning angle of Eq. (60) "
                   "is undefined; outside the spin-stabilized models)",
    NONFINITE: "no result: an output is not finite",
    INTEGRATION: "no result: the integration failed",
    FAILED: "failed",
}
#: Codes that mean a binding separation (friction stopped the sliding).
STALLED = (3, 13)

#: The trust rule, as reports state it.
TRUST_RULE = ("a completed case is trusted unless its spin at rear release is not positive "
              "(Eq. (60)'s coning angle is then negative or undefined) or one of the outputs "
              "its model gives is not finite")

_CONING = HEADLINE_KEYS.index("coning_angle_at_rear_release_deg")
#: Columns every completed case must give as finite numbers (the exact-only and
#: clearance keys are NaN by design where a model or a vehicle does not give them).
_REQUIRED = np.array([k not in EXACT_ONLY_KEYS for k in HEADLINE_KEYS])


def text(code: int) -> str:
    """The text of a status code (``"status N"`` for an unknown one)."""
    return TEXT.get(int(code), f"status {int(code)}")


def untrusted_row(row) -> tuple:
    """``(0, "")``, or ``(code, reason)`` if a completed case's headline row
    (layout :data:`HEADLINE_KEYS`) cannot be trusted: the one trust rule.

    Eq. (60), atan[(I_yy1/I_xx1)(q1² + r1²)^½ / p1], is negative exactly when the
    spin p1 at rear release is (checked first); then a non-finite required output.
    """
    coning = float(row[_CONING])
    if coning < 0.0:
        return SPIN_REVERSED, (f"no result: spin at rear release not positive (coning angle of "
                               f"Eq. (60) = {coning:.4g} deg; outside the spin-stabilized models)")
    bad = [k for k, req, x in zip(HEADLINE_KEYS, _REQUIRED, row) if req and not math.isfinite(x)]
    if bad:
        return NONFINITE, f"no result: {', '.join(bad)} not finite"
    return OK, ""


def distrust(data: np.ndarray, status: np.ndarray) -> None:
    """Apply the trust rule to completed rows of a batch (in place): their status
    becomes :data:`NONFINITE` or :data:`SPIN_REVERSED` and their outputs NaN.

    ``data`` has the columns :data:`HEADLINE_KEYS` first; ``status`` one code per row.
    """
    done = status == OK
    with np.errstate(invalid="ignore"):
        reversed_ = done & (data[:, _CONING] < 0.0)
        nonfinite = done & ~reversed_ & ~np.all(
            np.isfinite(data[:, :len(HEADLINE_KEYS)][:, _REQUIRED]), axis=1)
    status[nonfinite] = NONFINITE
    status[reversed_] = SPIN_REVERSED
    data[nonfinite | reversed_] = np.nan
