"""``stagesep check``: exit codes, the N-too-small message, JSON."""

import json
from pathlib import Path

import pytest

from stagesep_core.cli import main

REQ = Path(__file__).resolve().parent.parent / "examples" / "scanner-requirements.toml"


def test_nominal_only_passes(capsys):
    assert main(["check", "--requirements", str(REQ), "--samples", "0"]) == 0
    out = capsys.readouterr().out
    assert "verdict: PASS" in out and "bound" not in out.splitlines()[1]


def test_too_few_samples_names_the_needed_number(capsys):
    rc = main(["check", "--requirements", str(REQ), "--samples", "50", "--no-progress"])
    out = capsys.readouterr().out
    assert rc == 4, "a bound that cannot be formed is not a pass"
    assert "1705" in out, out            # smallest N for 99.865 % at 90 % confidence


def test_failing_bound_exits_4_with_json(capsys, tmp_path):
    req = tmp_path / "r.toml"
    req.write_text("[limits]\nupper_lateral_rate_at_rear_release_deg_s = { max = 7.0 }\n"
                   "[statistics]\nprobability = 0.9\nconfidence = 0.9\n")
    rc = main(["check", "--requirements", str(req), "--samples", "40", "--json", "--no-progress"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 4                        # nominal 7.57 deg/s > 7
    assert doc["rows"][0]["key"] == "upper_lateral_rate_at_rear_release_deg_s"


@pytest.mark.parametrize("argv, flag", [
    (["--samples", "-3"], "--samples"),
    (["--samples", "many"], "--samples"),
    (["--requirements", "/nonexistent.toml"], "nonexistent"),
])
def test_bad_input_exits_2(argv, flag, capsys):
    base = ["check", "--requirements", str(REQ)]
    if argv[0] == "--requirements":
        base = ["check"]
    assert main(base + argv) == 2
    assert flag in capsys.readouterr().err
