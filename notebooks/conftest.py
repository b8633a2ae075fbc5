"""nbval: the notebooks' findings compared to round-off, their text to the character.

The findings (``application/vnd.stagesep.findings+json``, the numbers the report's summary
is written from) carry full floats.  The one-case path's last digits depend on which
OpenBLAS kernels the machine runs (Haswell or AVX-512's SkylakeX: 12.863667068511 against
12.863667071710 deg for Scanner's nominal pointing), so those numbers are compared with a
relative tolerance; every other output of a ``# NBVAL_CHECK_OUTPUT`` cell, and every string,
boolean and count inside the findings, is compared exactly, as nbval does.
"""

from __future__ import annotations

import copy
import math

from nbval.plugin import IPyNbCell

FINDINGS_MIME = "application/vnd.stagesep.findings+json"
#: Far above the kernels' round-off (1e-10 measured), far below any change of the physics.
FINDINGS_RTOL = 1e-8


def _close(test, ref) -> bool:
    """``test`` equals ``ref`` with every float within :data:`FINDINGS_RTOL`."""
    if isinstance(ref, dict) and isinstance(test, dict):
        return test.keys() == ref.keys() and all(_close(test[k], ref[k]) for k in ref)
    if isinstance(ref, list) and isinstance(test, list):
        return len(test) == len(ref) and all(_close(a, b) for a, b in zip(test, ref))
    if isinstance(ref, float) and isinstance(test, (int, float)) and not isinstance(test, bool):
        if math.isnan(ref) or math.isnan(test):
            return math.isnan(ref) and math.isnan(test)
        return abs(test - ref) <= FINDINGS_RTOL * max(abs(ref), abs(test))
    return type(test) is type(ref) and test == ref


_compare_outputs = IPyNbCell.compare_outputs


def compare_outputs(self, test, ref, skip_compare=None):
    """nbval's comparison, after taking findings that agree to round-off as equal."""
    refs = [o for o in ref if FINDINGS_MIME in o.get("data", {})]
    tests = [o for o in test if FINDINGS_MIME in o.get("data", {})]
    if len(refs) == len(tests) and refs:
        test = copy.deepcopy(test)
        tests = [o for o in test if FINDINGS_MIME in o.get("data", {})]
        for t, r in zip(tests, refs):
            if _close(t["data"][FINDINGS_MIME], r["data"][FINDINGS_MIME]):
                t["data"][FINDINGS_MIME] = r["data"][FINDINGS_MIME]
    return _compare_outputs(self, test, ref, skip_compare)


IPyNbCell.compare_outputs = compare_outputs
