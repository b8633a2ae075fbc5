"""The pointing split (issue 15, item 6): upper_momentum_pointing_deg (H1 after rear release
against the vehicle's H at t = 0), the part inherited from the coning before staging (a
release at t = 0 with no guidance) and the angle the rails and the separation add."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from stagesep_core import engine, scanner, simulate
from stagesep_core.models.params import (DX0, EY1, EY2, EZ1, EZ2, L1, L30, M1, M2, P0, Q0, R0,
                                         params_from_vehicle)

TOTAL, INHERITED, SEPARATION = ("upper_momentum_pointing_deg", "upper_pointing_inherited_deg",
                                "upper_pointing_from_separation_deg")
KEYS = (TOTAL, INHERITED, SEPARATION)


def _with_stages(v, upper=None, lower=None):
    return v.replace(upper=dataclasses.replace(v.upper, **(upper or {})),
                     lower=dataclasses.replace(v.lower, **(lower or {})))


def _general():
    """Both c.g.s off their axes, full tensors (all products, I_zz != I_yy)."""
    return _with_stages(scanner(1), dict(cg_offset_y=0.02, cg_offset_z=-0.015, izz=200.0,
                                         ixy=0.8, ixz=-1.2, iyz=0.5),
                        dict(cg_offset_y=-0.01, cg_offset_z=0.03, izz=1330.0, ixy=1.1, iyz=-0.7))


#: Scanner's cases 1-3, a general vehicle, and no imbalance with no initial lateral rate.
VEHICLES = {"case 1": scanner(1), "case 2": scanner(2), "case 3": scanner(3),
            "general": _general(),
            "balanced": _with_stages(scanner(1, q0=0.0, r0=0.0), None, dict(ixz=0.0))}


@pytest.fixture(scope="module")
def results():
    """{name: (one-case summary, batch row as a dict)}; the batch at the one-case path's
    tolerance (at its default 1e-8 the total agrees to ~2e-7: tests/test_batch.py)."""
    names = list(VEHICLES)
    b = engine.simulate_batch([VEHICLES[n] for n in names], rtol=1e-10)
    assert np.all(b.status == 0)
    return {n: (simulate(VEHICLES[n], model="exact", free_flight_time=0.0).summary(),
                {k: float(b.column(k)[i]) for k in KEYS}) for i, n in enumerate(names)}


def _angle_deg(a, b):
    return math.degrees(math.atan2(np.linalg.norm(np.cross(a, b)), float(np.dot(a, b))))


def _hand_momenta(v):
    """(H1 of a release at t = 0, H of the vehicle at t = 0), both in the axes of t = 0
    (inertial = both stages' body axes then), computed here from the vehicle alone.

    Released at t = 0 the upper stage is a free rigid body: its H1 about its c.g. is
    I1 ω(0), constant.  The vehicle's H about the system c.g.: (I1 + I2) ω(0) plus the
    relative motion's m12 ρ0 × (ω(0) × ρ0 + Δẋ0 x̂), ρ0 from the lower c.g. to the upper."""
    P = params_from_vehicle(v)
    w0 = np.array([P[P0], P[Q0], P[R0]])
    i1, i2 = v.upper.inertia_tensor(), v.lower.inertia_tensor()
    rho = np.array([P[L30] + P[L1], P[EY1] - P[EY2], P[EZ1] - P[EZ2]])
    m12 = P[M1] * P[M2] / (P[M1] + P[M2])
    h1 = i1 @ w0
    h0 = (i1 + i2) @ w0 + m12 * np.cross(rho, np.cross(w0, rho) + np.array([P[DX0], 0, 0]))
    return h1, h0


@pytest.mark.parametrize("name", ["case 1", "case 2", "case 3", "general"])
def test_inherited_pointing_is_the_free_body_closed_form(results, name):
    h1, h0 = _hand_momenta(VEHICLES[name])
    want = _angle_deg(h1, h0)
    s, b = results[name]
    assert s[INHERITED] == pytest.approx(want, rel=1e-10)
    assert b[INHERITED] == pytest.approx(want, rel=1e-10)
    # Scanner's vehicle already cones before staging: several degrees of the total
    if name != "general":
        assert 5.0 < want < 15.0


@pytest.mark.parametrize("name", ["case 1", "case 2", "case 3", "general"])
def test_the_three_angles_obey_the_triangle_inequality(results, name):
    """H0, the instantaneous release's H1 and the released H1 are three directions: the
    angles between them are the sides of a spherical triangle."""
    for res in results[name]:
        tot, inh, sep = res[TOTAL], res[INHERITED], res[SEPARATION]
        assert sep > 0.1 and inh > 0.1, name      # neither part is negligible here
        assert tot <= inh + sep + 1e-9
        assert inh <= tot + sep + 1e-9
        assert sep <= tot + inh + 1e-9


def test_the_rails_change_scanners_pointing_by_the_recorded_amounts(results):
    """Total − inherited for cases 1-3 (issue 15: +4.9, −3.5, −0.6 deg): the separation
    can add to or take from the inherited pointing, so neither part is the total."""
    got = [results[f"case {c}"][0][TOTAL] - results[f"case {c}"][0][INHERITED] for c in (1, 2, 3)]
    np.testing.assert_allclose(got, [4.9, -3.5, -0.6], atol=0.06)


def test_all_three_vanish_without_imbalance_or_initial_lateral_rate(results):
    for res in results["balanced"]:
        for key in KEYS:
            assert abs(res[key]) <= 1e-9, (key, res[key])


@pytest.mark.parametrize("name", list(VEHICLES))
def test_batch_equals_one_case(results, name):
    """The batch plug-in and the one-case path (both at rtol 1e-10) give the same angles:
    the inherited one to round-off (a function of the inputs), the others to ~1e-7."""
    s, b = results[name]
    assert b[INHERITED] == pytest.approx(s[INHERITED], rel=1e-12, abs=1e-12)
    for key in (TOTAL, SEPARATION):
        assert b[key] == pytest.approx(s[key], rel=1e-7, abs=1e-9), key


def test_the_report_summary_names_each_part():
    """reports/summary.py: the total at ignition, then each part by its name and number."""
    import dataclasses
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "reports"))
    import summary

    from stagesep_core.studies.workbook.findings import Margins

    m = Margins(verdict="pass", samples=2000, decisions=[], joint=None, failed=0,
                probability=0.99865, confidence=0.9, model="exact", requirements="r.toml",
                illustrative=True, pointing_nominal=12.8637, pointing_bound=20.04,
                pointing_inherited=7.974, pointing_from_separation=5.864, rows=[])
    text = summary.verdict_markdown(m)
    assert "Total pointing error at upper-stage ignition" in text
    assert "at staging): 12.9 deg (bound 20.0 deg); " in text
    assert "*pointing inherited* (a release at staging with no guidance) 8.0 deg" in text
    assert "*pointing from the separation* 5.9 deg" in text
    # without the parts (an older notebook 05 or a model without them): the sentence ends
    text = summary.verdict_markdown(dataclasses.replace(m, pointing_inherited=None))
    assert "12.9 deg (bound 20.0 deg)." in text and "inherited" not in text
