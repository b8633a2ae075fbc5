"""stagesep_core.studies.workbook.study (checked notebook parameters, the study's vehicle) and
stagesep_core.inputs.units; the vehicle-file reference docs/vehicle-file.md."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from stagesep_core import scanner, study, units
from stagesep_core.inputs.vehicle_io import FT_M, load_vehicle

ROOT = Path(__file__).resolve().parent.parent
KESTREL = ROOT / "examples" / "kestrel.toml"


def _ns(injected: str = "", **values):
    """A notebook namespace: the parameters cell's annotations and values, papermill's
    injected cell in the input history."""
    ann = {"vehicle": str, "spin": float, "cases": list, "model": str, "n_spin": int}
    ns = {"__annotations__": ann, "vehicle": None, "spin": None, "cases": None,
          "model": "exact", "n_spin": 41, "In": ["", "# Parameters (defaults)\n...",
                                                  f"# Parameters\n{injected}\n"]}
    ns.update(values)
    return ns


def test_defaults_pass_and_give_scanner_cases():
    s = study.setup(_ns())
    assert s.is_scanner and s.is_paper and s.units == "US"
    assert s.labels == ["case 1", "case 2", "case 3"]
    assert s.base.conditions.r0 == scanner(1).conditions.r0


@pytest.mark.parametrize("injected, values, name, words", [
    ("foo = 1", {"foo": 1}, "foo", "unknown parameter"),
    ("cases = [7]", {"cases": [7]}, "cases", "Scanner cases 1, 2, 3"),
    ("cases = '[2]'", {"cases": "[2]"}, "cases", "must be a list"),
    ("spin = -5", {"spin": -5}, "spin", "> 0"),
    ("spin = 'abc'", {"spin": "abc"}, "spin", "must be a number"),
    ("spin = True", {"spin": True}, "spin", "must be a number"),
    ("model = 'fast'", {"model": "fast"}, "model", '"exact"'),
    ("n_spin = 2.5", {"n_spin": 2.5}, "n_spin", "whole number"),
    ("n_spin = 1", {"n_spin": 1}, "n_spin", "from 3 to 400"),
    ("vehicle = 'nothere.toml'", {"vehicle": "nothere.toml"}, "vehicle", "file not found"),
])
def test_bad_parameter_names_it_value_and_allowed(injected, values, name, words):
    with pytest.raises(study.ParameterError) as err:
        study.setup(_ns(injected, **values))
    msg = str(err.value)
    assert msg.startswith(f"{name} = "), msg
    assert words in msg, msg
    assert len(msg.splitlines()) == 1
    # in a notebook the error prints as this one line, no traceback
    assert err.value._render_traceback_() == [f"ParameterError: {msg}"]


def test_vehicle_file_study_in_its_units_with_overrides():
    s = study.setup(_ns(vehicle=str(KESTREL), spin=30.0))
    assert not s.is_scanner and not s.is_paper and s.units == "SI"
    assert s.name == "Kestrel" and s.source == "examples/kestrel.toml"
    assert s.base.conditions.spin == 30.0
    ref = load_vehicle(KESTREL)
    assert s.base.guide.l1 == pytest.approx(ref.guide.l1)
    # a length override is in the study's units (m for an SI file)
    s2 = study.load_study(KESTREL, shoe_spacing=0.5)
    assert s2.base.guide.shoe_spacing == pytest.approx(0.5 / FT_M)
    with pytest.raises(study.ParameterError, match="^cases = "):
        study.load_study(KESTREL, cases=[1])


def test_scanner_with_changed_data_is_not_the_paper():
    assert study.load_study(None, phase1_travel=4.0).is_paper
    s = study.load_study(None, mu=0.2)
    assert not s.is_paper and s.base.conditions.mu == 0.2
    s = study.load_study(None, q0=0.01)
    assert s.labels == ["given rates"] and s.base.conditions.q0 == 0.01


def test_best_in_scan_flags_the_edge():
    x = [1.0, 2.0, 3.0, 4.0]
    assert study.best_in_scan(x, [3.0, 1.0, 2.0, 4.0]) == dict(index=1, x=2.0, y=1.0, boundary=False)
    assert study.best_in_scan(x, [4.0, 3.0, 2.0, 1.0])["boundary"]
    # the edge of the allowed part counts as an edge
    assert study.best_in_scan(x, [0.0, 3.0, 2.0, 2.5], where=[False, True, True, True])["boundary"] is False
    assert study.best_in_scan(x, [0.0, 1.0, 2.0, 2.5], where=[False, True, True, True])["boundary"]


def test_units_factors_and_headline_units():
    assert units.to_display(1.0, "force", "SI") == pytest.approx(4.4482216152605)
    assert units.to_display(1.0, "moment", "SI") == pytest.approx(1.3558179483314)
    assert units.to_display(2.0, "length", "US") == 2.0
    assert units.from_display(units.to_display(3.7, "inertia", "SI"), "inertia", "SI") == pytest.approx(3.7)
    assert units.headline_unit("friction_peak_phase1_lb", "SI") == "N"
    assert units.headline_unit("friction_peak_phase1_lb", "US") == "lb"
    from stagesep_core import HEADLINE_KEYS, HEADLINE_UNITS
    assert set(units.HEADLINE_QUANTITY) == set(HEADLINE_KEYS)
    for k in HEADLINE_KEYS:  # the US unit is the core's unit of the key
        assert units.headline_unit(k, "US") == HEADLINE_UNITS[k][1]
    with pytest.raises(ValueError, match="units"):
        units.unit("force", "metric")


def test_vehicle_doc_is_generated_from_the_registry_and_its_defaults_are_scanner(tmp_path):
    """docs/vehicle-file.md lists every key (it listed 20 of 34 by hand before)."""
    from stagesep_core import parameters as reg

    text = (ROOT / "docs" / "vehicle-file.md").read_text(encoding="utf-8")
    block = re.search(r"<!-- BEGIN GENERATED.*?-->\n(.*?)\n<!-- END GENERATED -->", text, re.S)
    assert block and block.group(1) == reg.reference_table()
    keys = re.findall(r"^\| `([a-z0-9_.]+)` \|", text, re.M)
    assert keys == ["units", "name"] + [p.name for p in reg.PARAMETERS]
    # a file written from the doc's default column loads and equals the preset
    rows = dict(re.findall(r"^\| `([a-z0-9_]+\.[a-z0-9_]+)` \|[^|]*\|[^|]*\|[^|]*\| ([^|]+) \|",
                           text, re.M))
    lines, section = ['units = "US"'], None
    for key, value in rows.items():
        if value.strip() == "--":            # optional, no default
            continue
        sec, field = key.split(".")
        if sec != section:
            lines.append(f"[{sec}]")
            section = sec
        lines.append(f"{field} = {value.strip()}")
    path = tmp_path / "doc.toml"
    path.write_text("\n".join(lines) + "\n")
    v = load_vehicle(path)
    assert v.upper == scanner(1).upper and v.lower == scanner(1).lower
    assert v.guide == scanner(1).guide and v.conditions == scanner(1).conditions
