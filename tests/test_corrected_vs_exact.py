"""The corrected reduced model against the exact two-body model.

Stated tolerance per headline number: |corrected − exact| ≤ rel·|exact| + floor.
The corrected model is exact in phase 1 and first-order in the relative angle θ
in phase 2, so its error grows like θ² (θ ≈ 0.9° nominal, up to ~2.5° below).
"""

import pytest

import math

from stagesep_core import HEADLINE_KEYS, scanner, simulate
from stagesep_core.models.headline import EXACT_ONLY_KEYS

FLOOR = {"_s": 1e-6, "_deg": 0.005, "_deg_s": 0.01, "_pct": 0.002, "_lb": 0.05, "_ft_lb": 0.05}


def floor(key):
    for suffix in ("_ft_lb", "_deg_s", "_deg", "_pct", "_lb", "_s"):
        if key.endswith(suffix):
            return FLOOR[suffix]
    raise KeyError(key)


def check(vehicle, rel):
    e = simulate(vehicle, model="exact").summary()
    c = simulate(vehicle, model="corrected").summary()
    for key in HEADLINE_KEYS:
        if key in EXACT_ONLY_KEYS:
            assert math.isnan(c[key]), f"the corrected model does not compute {key}"
            continue
        tol = rel * abs(e[key]) + floor(key)
        assert abs(c[key] - e[key]) <= tol, (
            f"{vehicle.name}: {key} corrected {c[key]:.6g} vs exact {e[key]:.6g} "
            f"(|diff| {abs(c[key] - e[key]):.3g} > tolerance {tol:.3g})")


@pytest.mark.parametrize("case", [1, 2, 3])
def test_paper_cases(case):
    check(scanner(case), rel=2e-3)


@pytest.mark.parametrize("changes", [
    dict(spin=20.0), dict(spin=40.0), dict(shoe_spacing=5.082), dict(phase1_travel=1.0),
    dict(phase1_travel=0.0), dict(mu=0.0), dict(mu=0.3), dict(dx0=10.0), dict(phase_deg=135.0),
], ids=lambda d: ",".join(f"{k}={v}" for k, v in d.items()))
def test_off_nominal(changes):
    changes = dict(changes)
    phase = changes.pop("phase_deg", None)
    v = scanner(None, phase_deg=phase, **changes) if phase is not None else scanner(2, **changes)
    check(v, rel=1e-2)


def test_printed_equations_are_not_within_tolerance():
    """The printed model differs from exact far beyond these tolerances."""
    e = simulate(scanner(1), model="exact").summary()
    p = simulate(scanner(1), model="longren").summary()
    key = "upper_lateral_rate_peak_deg_s"
    assert p[key] > 2.5 * e[key]
