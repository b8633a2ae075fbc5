"""The parameter registry: one table from which validation, TOML reading,
Monte Carlo rejection, CLI help and docs/parameters.md are derived."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest

from stagesep_core import parameters as reg
from stagesep_core import montecarlo as mc
from stagesep_core import scanner
from stagesep_core.inputs.vehicle import (DEFAULT_PHASE1_TRAVEL_FT, GuideGeometry, InputError,
                                   SeparationConditions, Stage)
from stagesep_core.inputs.vehicle_io import vehicle_from_dict

DOCS = Path(__file__).resolve().parents[1] / "docs" / "parameters.md"
V = scanner(1)


def _value(vehicle, p):
    return getattr(getattr(vehicle, p.group), p.field)


def test_registry_covers_every_dataclass_field_once():
    fields = {"guide": GuideGeometry, "conditions": SeparationConditions}
    for group, cls in fields.items():
        own = tuple(f.name for f in dataclasses.fields(cls) if f.name != "name")
        assert reg.GROUPS[group] == own
    # a Stage carries both stages' fields; each group has the shared ones and its own
    # clearance geometry (aft end: upper; bore: lower)
    stage = [f.name for f in dataclasses.fields(Stage) if f.name != "name"]
    assert set(reg.GROUPS["upper"]) | set(reg.GROUPS["lower"]) == set(stage)
    assert set(reg.GROUPS["upper"]) ^ set(reg.GROUPS["lower"]) == {
        "aft_end", "aft_radius", "forward_end", "bore_radius"}
    assert len(set(reg.names())) == len(reg.names()) == len(set(reg.names(flat=True)))


def test_defaults_are_scanner_case_1():
    for p in reg.PARAMETERS:
        assert _value(V, p) == p.default, p.name
    assert reg.get("guide.phase1_travel").default == DEFAULT_PHASE1_TRAVEL_FT


def test_docs_table_is_the_registry():
    text = DOCS.read_text()
    block = re.search(r"<!-- BEGIN GENERATED.*?-->\n(.*?)\n<!-- END GENERATED -->", text, re.S)
    assert block and block.group(1) == reg.reference_table()


@pytest.mark.parametrize("p", reg.PARAMETERS, ids=lambda p: p.name)
def test_every_flat_name_reaches_the_vehicle_and_its_range_is_enforced(p):
    if p.name in ("upper.aft_end", "upper.aft_radius", "lower.forward_end", "lower.bore_radius"):
        pytest.skip("clearance geometry: all four or none (tests/test_mass_properties.py)")
    inside = p.low if not p.low_open else (p.low + min(1.0, p.high)) / 2
    inside = min(inside, p.high)
    if p.name == "lower.ixz":
        inside = 0.0
    try:
        v = V.replace(**{p.flat: inside})
    except InputError as exc:        # a cross rule (inertia) may object at a bound
        assert exc.parameter != p.label or "inertia" in exc.allowed or "triangle" in exc.allowed
    else:
        assert _value(v, p) == inside
    step = max(abs(p.high), 1.0) * 1e-9
    for bad in (p.high + step, p.low - max(abs(p.low), 1.0) * 1e-9, math.nan, math.inf):
        with pytest.raises(InputError) as info:
            V.replace(**{p.flat: bad})
        msg = str(info.value)
        assert msg.startswith(f"{p.label} = "), msg
        assert f"allowed {p.range_text()}" in msg, msg
    if p.low_open:
        with pytest.raises(InputError, match=re.escape(f"must be > {p.low:g}")):
            V.replace(**{p.flat: p.low})


def test_check_and_booleans():
    assert reg.check("spin", np.float32(20.0)) == 20.0
    assert reg.check("conditions.mu", np.int64(1)) == 1.0
    for bad in (True, np.bool_(False), "1", None, [1.0], np.array([1.0, 2.0])):
        with pytest.raises(InputError, match="^spin = "):
            reg.check("spin", bad)
    with pytest.raises(KeyError):
        reg.get("wobble")


@pytest.mark.parametrize("rtol, atol, ok", [
    (1e-10, 1e-12, True), (1e-3, 1e-3, True), (1e-14, 1e-300, True), (None, None, True),
    (0.0, 1e-12, False), (2e-3, 1e-12, False), (1e-15, 1e-12, False), (math.nan, 1e-12, False),
    (1e-8, 0.0, False), (1e-8, math.inf, False), (1e-8, 1e-2, False), ("1e-8", 1e-12, False),
    (True, 1e-12, False),
])
def test_tolerance_rule(rtol, atol, ok):
    if ok:
        got = reg.check_tolerances(rtol, atol)
        assert got == (rtol, atol)
    else:
        with pytest.raises(InputError, match="^(rtol|atol) = "):
            reg.check_tolerances(rtol, atol)


def test_toml_si_reading_uses_the_registry_factors():
    doc = {"units": "SI", "name": "si"}
    for p in reg.PARAMETERS:
        if p.default is not None:          # optional "not given" entries stay out
            doc.setdefault(p.group, {})[p.field] = p.default * p.si_factor
    v = vehicle_from_dict(doc)
    for p in reg.PARAMETERS:
        if p.default is None:
            assert _value(v, p) is None, p.name
        else:
            assert math.isclose(_value(v, p), p.default, rel_tol=1e-12, abs_tol=1e-15), p.name
    doc["conditions"]["spinn"] = 1.0
    with pytest.raises(InputError, match="conditions.spinn = 1.0: unknown field"):
        vehicle_from_dict(doc)
    with pytest.raises(InputError, match="wobble = 1: unknown entry"):
        vehicle_from_dict({"units": "US", "wobble": 1})


def _random_columns(n, rng):
    """Scanner samples with one or two parameters moved, often beyond their range
    (or against an inertia rule)."""
    plain = [p for p in reg.PARAMETERS if not p.nullable]     # "not given" ones stay out
    cols = {p.name: np.full(n, p.default) for p in plain}
    for i in range(n):
        for p in rng.choice(plain, size=rng.integers(1, 3), replace=False):
            scale = max(abs(p.default), 1.0)
            x = p.default + scale * rng.normal() * rng.choice([0.5, 3.0, 1e3])
            if p.name == "upper.ixz":
                x = rng.choice([0.0, x])
            cols[p.name][i] = x
    return cols


def _vehicle_accepts(cols, i):
    kw = {reg.get(name).flat: float(x[i]) for name, x in cols.items()}
    try:
        V.replace(**kw)
    except InputError:
        return False
    return True


def test_vectorised_rejection_agrees_with_vehicle():
    rng = np.random.default_rng(5)
    cols = _random_columns(400, rng)
    ok, reasons = reg.check_arrays(cols)
    assert 20 < ok.sum() < 380                     # both kinds are exercised
    for i in range(len(ok)):
        assert ok[i] == _vehicle_accepts(cols, i), (i, reasons[i])
        assert (reasons[i] == "") == ok[i]
    bad = reasons[~ok]
    assert all(re.match(r"^[a-z]+\.[a-z0-9_]+ = ", r) for r in bad)


def test_monte_carlo_rejects_what_vehicle_rejects():
    d = {"lower.ixz": mc.Dispersion("lower.ixz", "normal", mean=3.4, sigma=200.0),
         "conditions.mu": mc.Dispersion("conditions.mu", "normal", mean=0.1, sigma=2.0)}
    X = mc.sample_inputs(3, 0, 200, d, V)
    status, reasons = mc.validity(X, V)
    assert 0 < (status == 90).sum() < 200
    for i in range(200):
        try:
            mc.sample_vehicle(X[i], V)
            accepted = True
        except InputError:
            accepted = False
        assert accepted == (status[i] == 0), reasons.get(i)
        if not accepted:
            assert re.match(r"invalid input: (lower\.ixz|conditions\.mu) = ", reasons[i]), reasons[i]


def test_help_text_states_unit_and_range():
    assert reg.help_text("spin").endswith("rad/s; allowed (0, 500] rad/s (Scanner 29.8)")
    assert "allowed [0, 2]" in reg.help_text("mu")
