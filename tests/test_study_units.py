"""One unit system per study at every entry point (issue 17, item 1).

The same SI study (Kestrel, shoe spacing 0.3 m) through ``stagesep run``, ``sweep``,
``montecarlo``, ``check``, the API (:func:`stagesep_core.studies.workbook.study.load_study`) and a notebook
gives the same numbers; a flag's plain number is read in the study's units, a number with a
unit in that unit, and nothing is reinterpreted silently.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from stagesep_core import simulate
from stagesep_core.cli import main
from stagesep_core.studies.workbook.study import load_study

ROOT = Path(__file__).resolve().parent.parent
KESTREL = str(ROOT / "examples" / "kestrel.toml")
KEYS = ("t_rear_release_s", "upper_lateral_rate_at_rear_release_deg_s",
        "roll_between_releases_deg")
FT = 0.3048


def _run_json(capsys, *flags):
    assert main(["run", "--vehicle", KESTREL, "--json", *flags]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def api():
    """The API's numbers: the study's override in its units (m for Kestrel)."""
    study = load_study(KESTREL, shoe_spacing=0.3)
    assert study.units == "SI"
    assert study.base.guide.shoe_spacing == pytest.approx(0.3 / FT, rel=1e-15)
    return simulate(study.base).summary()


def test_run_reads_flags_in_the_study_units(capsys, api):
    plain = _run_json(capsys, "--shoe-spacing", "0.3")
    for key in KEYS:
        assert plain[key] == pytest.approx(api[key], rel=1e-12)
    # the same spacing with its unit, in m, cm and ft, and an US study given in ft
    for flags in (["--shoe-spacing", "0.3m"], ["--shoe-spacing", "30cm"],
                  ["--shoe-spacing", f"{0.3 / FT!r}ft"],
                  ["--units", "us", "--shoe-spacing", f"{0.3 / FT!r}"]):
        got = _run_json(capsys, *flags)
        for key in KEYS:
            assert got[key] == pytest.approx(api[key], rel=1e-9), flags
    # 0.3 read as ft (the old bug) is another separation
    ft = _run_json(capsys, "--units", "us", "--shoe-spacing", "0.3")
    assert abs(ft["t_rear_release_s"] - api["t_rear_release_s"]) > 0.03


def test_run_table_says_how_flags_were_read(capsys):
    assert main(["run", "--vehicle", KESTREL, "--shoe-spacing", "0.3", "--spin", "4rev/s"]) == 0
    out = capsys.readouterr().out
    assert "SI units" in out.splitlines()[0]
    assert "--shoe-spacing 0.3 = 0.3 m" in out and "--spin 4rev/s = 25.1327 rad/s" in out


@pytest.mark.parametrize("flags, fragment", [
    (["--shoe-spacing", "0.0001"], "must lie in [0.0003048, 30.48] m"),
    (["--shoe-spacing", "3kg"], "unit 'kg' not allowed"),
    (["--mu", "0.1m"], "must be a plain number"),
    (["--dx0", "3km/h"], "unit 'km/h' not allowed"),
])
def test_bad_unit_or_range_names_the_flag(capsys, flags, fragment):
    assert main(["run", "--vehicle", KESTREL, *flags]) == 2
    err = capsys.readouterr().err
    assert f"{flags[0]} = '{flags[1]}'" in err and fragment in err, err


def test_sweep_montecarlo_check_agree(capsys, tmp_path, api):
    # sweep: a range in the study's units; the CSV in m shows the round values given
    out = tmp_path / "sweep.csv"
    assert main(["sweep", "--vehicle", KESTREL, "--shoe-spacing", "0.2:0.4:3", "--out", str(out),
                 "--no-progress", "--workers", "1"]) == 0
    assert "(SI units); flags (SI units): --shoe-spacing 0.2:0.4:3 (plain numbers in m)" in (
        capsys.readouterr().err)
    rows = list(csv.DictReader(out.open()))
    assert [float(r["shoe_spacing_m"]) for r in rows] == pytest.approx([0.2, 0.3, 0.4], abs=1e-12)
    for key in KEYS:   # the batch engine (rtol 1e-8) against the one-case path (1e-10)
        assert float(rows[1][key]) == pytest.approx(api[key], rel=1e-6), key
    # the same grid with explicit units
    out2 = tmp_path / "sweep2.csv"
    assert main(["sweep", "--vehicle", KESTREL, "--shoe-spacing", "20cm:0.4m:3", "--out",
                 str(out2), "--no-progress", "--workers", "1"]) == 0
    assert out2.read_text() == out.read_text()
    # montecarlo with nothing dispersed: every sample is the nominal separation
    disp = tmp_path / "none.toml"
    disp.write_text('[conditions]\nmu = { dist = "fixed" }\n')
    mc = tmp_path / "mc.csv"
    assert main(["montecarlo", "--vehicle", KESTREL, "--shoe-spacing", "0.3", "--samples", "2",
                 "--seed", "1", "--dispersions", str(disp), "--out", str(mc), "--no-progress",
                 "--workers", "1"]) == 0
    capsys.readouterr()
    for row in csv.DictReader(mc.open()):
        for key in KEYS:
            assert float(row[key]) == pytest.approx(api[key], rel=1e-6), key
    # check: the nominal values of its verdict
    rc = main(["check", "--vehicle", KESTREL, "--shoe-spacing", "0.3", "--requirements",
               str(ROOT / "examples" / "kestrel-requirements.toml"), "--json"])
    assert rc in (0, 4)
    verdict = json.loads(capsys.readouterr().out)
    rate = next(r for r in verdict["rows"] if r["key"] == KEYS[1])
    assert rate["nominal"] == pytest.approx(api[KEYS[1]], rel=1e-6)


@pytest.mark.slow          # a notebook kernel (about 8 s): CI
def test_notebook_reads_the_same_override(tmp_path, api):
    """Notebook 02 with the README's root-relative vehicle path and the same 0.3 (m)."""
    out = tmp_path / "02.ipynb"
    proc = subprocess.run([sys.executable, "reports/run_notebook.py",
                           "notebooks/02_phase2_hinging.ipynb", str(out), "-p", "vehicle",
                           "examples/kestrel.toml", "-p", "shoe_spacing", "0.3", "-p",
                           "models", '["exact"]'], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    nb = json.loads(out.read_text())
    found = [o["data"]["application/vnd.stagesep.findings+json"] for c in nb["cells"]
             for o in c.get("outputs", []) if "application/vnd.stagesep.findings+json"
             in o.get("data", {})]
    head = next(d["data"]["headline"]["exact"] for d in found if d["section"] == "phase2")
    summary = next(iter(head.values()))
    for key in KEYS:
        assert summary[key] == pytest.approx(api[key], rel=1e-9), key
