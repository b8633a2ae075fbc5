"""Requirements TOML: the shipped Scanner file, defaults, and clear errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from stagesep_core.studies.requirements import (KNOWN_OUTPUT_KEYS, Limit,
                                        load_requirements, parse_requirements)
from stagesep_core.runs.result import HEADLINE_KEYS
from stagesep_core.inputs.vehicle import InputError

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "scanner-requirements.toml"


def write(tmp_path, text, name="req.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_scanner_example_uses_todays_keys_and_states_each_source():
    req = load_requirements(EXAMPLE, known_keys=HEADLINE_KEYS)   # no future keys in it
    assert req.probability == 0.99865 and req.confidence == 0.90
    assert len(req.limits) >= 5
    for lim in req.limits:
        assert lim.key in HEADLINE_KEYS
        assert "illustrative" in lim.source.lower()              # honest about its origin
        assert lim.max is not None or lim.min is not None
    assert req.source == str(EXAMPLE)


def test_defaults_and_both_sides(tmp_path):
    path = write(tmp_path, """
[limits]
relative_angle_at_rear_release_deg = { min = 0.1, max = 2.0, source = "range" }
coning_angle_at_rear_release_deg = { max = 10 }
""")
    req = load_requirements(path)
    assert (req.probability, req.confidence) == (0.99865, 0.90)
    assert req.limits[0] == Limit("relative_angle_at_rear_release_deg", 2.0, 0.1, "range")
    assert req.limits[0].sides == ("max", "min")
    assert req.limits[1].sides == ("max",) and isinstance(req.limits[1].max, float)
    assert req.keys == ("relative_angle_at_rear_release_deg", "coning_angle_at_rear_release_deg")


def test_statistics_levels_are_read(tmp_path):
    path = write(tmp_path, """
[limits]
clearance_min_ft = { min = 0.05 }
[statistics]
probability = 0.99
confidence = 0.95
""")
    req = load_requirements(path)
    assert (req.probability, req.confidence) == (0.99, 0.95)


def test_every_registry_key_is_known_but_can_be_restricted():
    assert KNOWN_OUTPUT_KEYS == HEADLINE_KEYS          # from the outputs registry
    for key in HEADLINE_KEYS[13:]:
        req = parse_requirements({"limits": {key: {"max": 1.0}}})
        assert req.keys == (key,)
        with pytest.raises(InputError, match=f"limits.{key}.*unknown output key"):
            parse_requirements({"limits": {key: {"max": 1.0}}}, known_keys=HEADLINE_KEYS[:13])


BAD = [
    ("[limits]\nrate_deg_s = { max = 1.0 }", "limits.rate_deg_s = 'rate_deg_s': unknown output key"),
    ("[limits]\nconing_angle_at_rear_release_deg = { max = 1.0, maxx = 2.0 }",
     "limits.coning_angle_at_rear_release_deg.maxx = 2.0: unknown field; allowed: max, min, source"),
    ("[limits]\nconing_angle_at_rear_release_deg = { min = 2.0, max = 2.0 }",
     r"coning_angle_at_rear_release_deg.max = 2.0: must be > min = 2"),
    ("[limits]\nconing_angle_at_rear_release_deg = { min = 3.0, max = 2.0 }", "must be > min = 3"),
    ("[limits]\nconing_angle_at_rear_release_deg = { max = inf }",
     "coning_angle_at_rear_release_deg.max = inf: must be a finite number"),
    ("[limits]\nconing_angle_at_rear_release_deg = { min = nan }", "min = nan: must be a finite number"),
    ("[limits]\nconing_angle_at_rear_release_deg = { source = \"x\" }", "needs max, min or both"),
    ("[limits]\nconing_angle_at_rear_release_deg = { max = \"10\" }", "max = '10': must be a number"),
    ("[limits]\nconing_angle_at_rear_release_deg = { max = true }", "max = True: must be a number"),
    ("[limits]\nconing_angle_at_rear_release_deg = 10.0", "must be an inline table"),
    ("[limits]\nconing_angle_at_rear_release_deg = { max = 1.0, source = 3 }",
     "source = 3: must be a string"),
    ("[limits]\nconing_angle_at_rear_release_deg = { max = 1.0 }\n[statistics]\nprobability = 1.0",
     "statistics.probability = 1.0: must lie strictly between 0 and 1"),
    ("[limits]\nconing_angle_at_rear_release_deg = { max = 1.0 }\n[statistics]\nconfidence = 0",
     "statistics.confidence = 0: must lie strictly between 0 and 1"),
    ("[limits]\nconing_angle_at_rear_release_deg = { max = 1.0 }\n[statistics]\nconfidence = 90",
     "statistics.confidence = 90"),
    ("[limits]\nconing_angle_at_rear_release_deg = { max = 1.0 }\n[statistics]\nlevel = 0.5",
     "statistics.level = 0.5: unknown field; allowed: probability, confidence"),
    ("[limits]\nconing_angle_at_rear_release_deg = { max = 1.0 }\n[limit]\nx = 1",
     r"\[limit\] = 'limit': unknown table"),
    ("[statistics]\nconfidence = 0.9", r"\[limits\] = None: must be a table with at least one limit"),
    ("[limits]\n", r"\[limits\] = \{\}: must be a table with at least one limit"),
]


@pytest.mark.parametrize("text,message", BAD)
def test_bad_input_names_file_key_value_and_what_is_allowed(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(InputError, match=message) as err:
        load_requirements(path)
    assert str(err.value).startswith(str(path) + ": ")


def test_unknown_key_lists_the_allowed_keys(tmp_path):
    path = write(tmp_path, "[limits]\nconing_deg = { max = 1.0 }")
    with pytest.raises(InputError) as err:
        load_requirements(path)
    for key in KNOWN_OUTPUT_KEYS:
        assert key in err.value.allowed


def test_unreadable_and_invalid_files(tmp_path):
    with pytest.raises(InputError, match="--requirements = .*file not found"):   # the one reader
        load_requirements(tmp_path / "missing.toml")
    with pytest.raises(InputError, match="--requirements = .*is not valid TOML"):
        load_requirements(write(tmp_path, "[limits\nx = "))


def test_the_limits_are_plain_floats(tmp_path):
    req = load_requirements(write(tmp_path, "[limits]\nt_rear_release_s = { max = 1 }"))
    assert type(req.limits[0].max) is float and math.isfinite(req.limits[0].max)


def test_si_limits_equal_us_limits_converted():
    """A limit written with an SI key (the CSV column of --units si) is the US limit
    converted; the key as written is kept; the verdict shows either system."""
    from stagesep_core.inputs.units import LBF_N
    from stagesep_core.studies.verdict import evaluate

    us = parse_requirements({"limits": {"tipoff_moment_peak_ft_lb": {"max": 800.0},
                                        "friction_peak_phase1_lb": {"max": 100.0}}})
    si = parse_requirements({"limits": {"tipoff_moment_peak_N_m": {"max": 800.0 * 0.3048 * LBF_N},
                                        "friction_peak_phase1_N": {"max": 100.0 * LBF_N}}})
    for a, b in zip(us.limits, si.limits):
        assert a.key == b.key and b.max == pytest.approx(a.max, rel=1e-14)
    assert si.limits[0].written == "tipoff_moment_peak_N_m" and us.limits[0].written == ""
    nominal = {"tipoff_moment_peak_ft_lb": 349.9, "friction_peak_phase1_lb": 31.99}
    v = evaluate(si, nominal)
    d = v.to_json("SI")
    assert d["units"] == "SI" and d["rows"][0]["key"] == "tipoff_moment_peak_N_m"
    assert d["rows"][0]["core_key"] == "tipoff_moment_peak_ft_lb" and d["rows"][0]["unit"] == "N m"
    assert d["rows"][0]["limit"] == pytest.approx(800.0 * 0.3048 * LBF_N, rel=1e-12)
    assert d["rows"][0]["nominal"] == pytest.approx(349.9 * 0.3048 * LBF_N, rel=1e-12)
    assert d["rows"][1]["margin"] == pytest.approx((100.0 - 31.99) * LBF_N, rel=1e-12)
    assert evaluate(us, nominal).to_json()["rows"][0]["limit"] == pytest.approx(800.0)
    text = v.format_table("SI")
    assert "N m" in text and "474.4" in text and "ft lb" not in text
    with pytest.raises(InputError, match="or in SI: .*clearance_min_m"):
        parse_requirements({"limits": {"tipoff_moment_peak_kN_m": {"max": 1.0}}})
