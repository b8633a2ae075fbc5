"""The ``stagesep run`` command (in-process and as a console script)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from stagesep_core import HEADLINE_KEYS
from stagesep_core.cli import main

DATA = Path(__file__).parent / "data"


def test_table(capsys):
    assert main(["run", "--case", "1", "--model", "corrected"]) == 0
    out = capsys.readouterr().out
    assert "Scanner case 1, model corrected" in out
    assert "rear-shoe release time" in out and "deg/s" in out and "ft lb" in out


def test_json_has_exactly_the_headline_keys(capsys):
    assert main(["run", "--case", "2", "--model", "longren", "--json", "--spin", "25"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data)[:len(HEADLINE_KEYS)] == list(HEADLINE_KEYS)
    assert data["model"] == "longren"
    # numbers, or null where the model does not compute a key (pointing, clearance: exact
    # only; clearance needs the vehicle's geometry)
    from stagesep_core.models.headline import EXACT_ONLY_KEYS

    assert all(isinstance(data[k], float) for k in HEADLINE_KEYS if k not in EXACT_ONLY_KEYS)
    assert all(data[k] is None for k in EXACT_ONLY_KEYS)


def test_flags_reach_the_vehicle(capsys):
    main(["run", "--model", "corrected", "--json", "--shoe-spacing", "5.082", "--phase1-travel", "2"])
    a = json.loads(capsys.readouterr().out)
    main(["run", "--model", "corrected", "--json"])
    b = json.loads(capsys.readouterr().out)
    assert a["t_rear_release_s"] - a["t_front_release_s"] > 1.9 * (b["t_rear_release_s"] - b["t_front_release_s"])
    assert a["t_front_release_s"] < b["t_front_release_s"]


def test_vehicle_file(capsys):
    assert main(["run", "--vehicle", str(DATA / "scanner_si.toml"), "--model", "corrected", "--json"]) == 0
    si = json.loads(capsys.readouterr().out)
    main(["run", "--model", "corrected", "--json"])
    us = json.loads(capsys.readouterr().out)
    assert abs(si["upper_lateral_rate_peak_deg_s"] - us["upper_lateral_rate_peak_deg_s"]) < 1e-6


@pytest.mark.parametrize("argv, fragment", [
    (["--mu", "-0.5"], "mu = -0.5: must be >= 0"),
    pytest.param(["--spin", "0"], "spin = 0.0: must be > 0 rad/s", marks=pytest.mark.slow),
    pytest.param(["--case", "4"], "case = 4: must be 1, 2 or 3", marks=pytest.mark.slow),
    pytest.param(["--shoe-spacing", "-1"], "shoe_spacing = -1.0: must be > 0 ft", marks=pytest.mark.slow),
    pytest.param(["--vehicle", "nope.toml"], "vehicle = 'nope.toml': file not found",
                 marks=pytest.mark.slow),
    (["--model", "magic"], "invalid choice: 'magic'"),
])
def test_bad_input_one_line_no_traceback(argv, fragment):
    proc = subprocess.run([sys.executable, "-m", "stagesep_core", "run", *argv],
                          capture_output=True, text=True)
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_phase_deg_and_vehicle_conflict(capsys):
    assert main(["run", "--phase-deg", "0", "--model", "corrected", "--json"]) == 0
    at0 = json.loads(capsys.readouterr().out)
    assert at0["vehicle"].startswith("Scanner, Eq. 63 phase 0")
    rc = main(["run", "--vehicle", str(DATA / "scanner_us.toml"), "--case", "2"])
    assert rc == 2 and "cannot be combined with --vehicle" in capsys.readouterr().err
