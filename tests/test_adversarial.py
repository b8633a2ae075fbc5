"""Adversarial inputs (issue 8): every failure is one line naming what was wrong,
with the right exit code; nothing half-written, nothing silently wrong, no hang.

Classes: data loss, hangs (bounded work), tracebacks, silent bad results,
unclear errors.  CLI cases run as a subprocess (the real console boundary) when
they fail before any computation; cases that compute run through ``main()`` in
this process (the compiled engine is then loaded once).
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import hashlib
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from stagesep_core import montecarlo as mc
from stagesep_core import scanner, simulate
from stagesep_core.atomicio import OutputError, atomic_open
from stagesep_core.cli import main
from stagesep_core.studies.sweeps import sweep
from stagesep_core.inputs.vehicle import InputError, Stage, Vehicle
from stagesep_core.inputs.vehicle_io import load_vehicle, vehicle_from_dict

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).resolve().parents[1]
US = (DATA / "scanner_us.toml").read_text()


def _cli(argv, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "stagesep_core", *argv], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=120)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Bad vehicle and dispersion files."""
    d = tmp_path_factory.mktemp("adv")
    (d / "binary.toml").write_bytes(b"\x00\x01\xff\xfe\x00 binary")
    (d / "latin1.toml").write_bytes('units = "US"\nname = "Sch\xe4fer"\n'.encode("latin-1"))
    (d / "adir.toml").mkdir()
    (d / "deep.toml").write_text("a = " + "[" * 100_000 + "]" * 100_000 + "\n")
    (d / "guide5.toml").write_text(US.replace("[guide]", "guide = 5\n[notguide]"))
    (d / "guide5b.toml").write_text(US.split("[guide]")[0].replace('name =', 'guide = 5\nname ='))
    (d / "boolspin.toml").write_text(US.replace("spin = 29.8", "spin = true"))
    (d / "strspin.toml").write_text(US.replace("spin = 29.8", 'spin = "29.8"'))
    (d / "wobble.toml").write_text(US.replace("spin = 29.8", "spin = 29.8\nwobble = 1.0"))
    (d / "negmass.toml").write_text(US.replace("mass = 26.05", "mass = -26.05"))
    (d / "ok.toml").write_text(US)
    (d / "unreadable.toml").write_text(US)
    os.chmod(d / "unreadable.toml", 0)
    (d / "disp_negmass.toml").write_text('[upper]\nmass = { dist = "normal", mean = -5.0, sigma = 1.0 }\n')
    (d / "disp_mu5.toml").write_text('[conditions]\nmu = { dist = "uniform", low = 4.0, high = 6.0 }\n')
    (d / "disp_slot.toml").write_text('[conditions]\nq0 = { dist = "fixed", value = 0.0 }\n')
    (d / "disp_nan.toml").write_text('[conditions]\nspin = { dist = "fixed", value = nan }\n')
    return d


# ==========================================================================
# 1. CLI, as a subprocess: bad input refused before any computation, one line
# ==========================================================================
RUN = ["run", "--model", "corrected"]
SUBPROCESS_CASES = [
    # tracebacks before: huge or tiny numbers
    (RUN + ["--q0", "1e300"], "q0 = 1e+300: must be <= 10 rad/s"),
    (RUN + ["--spin", "1e300"], "spin = 1e+300: must be <= 500 rad/s"),
    (RUN + ["--shoe-spacing", "1e-300"], "shoe_spacing = 1e-300: must be >= 0.001 ft"),
    (RUN + ["--shoe-spacing", "1e300"], "shoe_spacing = 1e+300: must be <= 100 ft"),
    (RUN + ["--phase1-travel", "1000"], "phase1_travel = 1000.0: must be <= 100 ft"),
    (RUN + ["--dx0", "1e300"], "dx0 = 1e+300: must be <= 1000 ft/s"),
    (RUN + ["--spin", "nan"], "spin = nan: must be a finite number"),
    (RUN + ["--mu", "inf"], "mu = inf: must be a finite number"),
    (["run", "--u1", "1e12"], "u1 = 1000000000000.0: must be <= 100000 ft/s"),   # hang before
    # bad files: one line naming the file
    (RUN + ["--vehicle", "binary.toml"], "vehicle = 'binary.toml': is not UTF-8"),
    (RUN + ["--vehicle", "latin1.toml"], "vehicle = 'latin1.toml': is not UTF-8"),
    (RUN + ["--vehicle", "adir.toml"], "vehicle = 'adir.toml': is a directory"),
    (RUN + ["--vehicle", "deep.toml"], "vehicle = 'deep.toml': is nested too deeply"),
    (RUN + ["--vehicle", "missing.toml"], "vehicle = 'missing.toml': file not found"),
    (RUN + ["--vehicle", "guide5b.toml"], "guide = 5: must be a table [guide]"),
    (RUN + ["--vehicle", "boolspin.toml"], "conditions.spin = True: must be a number, not a boolean"),
    (RUN + ["--vehicle", "strspin.toml"], "conditions.spin = '29.8': must be a real number"),
    (RUN + ["--vehicle", "wobble.toml"], "conditions.wobble = 1.0: unknown field"),
    # empty and conflicting flags, the same in every command
    (RUN + ["--vehicle", ""], "--vehicle = '': must be a file name"),
    (["sweep", "--vehicle", ""], "--vehicle = '': must be a file name"),
    (RUN + ["--case", "2", "--phase-deg", "90"], "--case = 2: cannot be combined with --phase-deg"),
    (RUN + ["--vehicle", "ok.toml", "--phase-deg", "9"], "--phase-deg = 9.0: cannot be combined with --vehicle"),
    (["sweep", "--vehicle", "ok.toml", "--phase-deg", "9"], "--phase-deg = '9': cannot be combined with --vehicle"),
    (["montecarlo", "--samples", "5", "--seed", "1", "--out", "m.csv", "--case", "2",
      "--phase-deg", "9"], "--case = 2: cannot be combined with --phase-deg"),
    # output paths checked before any computation
    (["sweep", "--spin", "20,30", "--out", ""], "--out = '': must be a file name"),
    (["sweep", "--spin", "20,30", "--out", "nodir/x.csv"], "directory 'nodir' does not exist"),
    (["sweep", "--spin", "20,30", "--out", "adir.toml"], "--out = 'adir.toml': is a directory"),
    (["montecarlo", "--samples", "5", "--seed", "1", "--out", "m.csv", "--summary", "nodir/s.json"],
     "--summary = 'nodir/s.json': directory 'nodir' does not exist"),
    # limits, tolerances, sizes
    (["montecarlo", "--samples", "5", "--seed", "1", "--out", "m.csv", "--coning-limit", "-5"],
     "--coning-limit = -5.0: must be in (0, 90) deg"),
    (["sweep", "--spin", "20,30", "--rtol", "10"], "--rtol = 10.0: must be a finite number in [1e-14, 0.001]"),
    (["sweep", "--spin", "20:40:10000000", "--shoe-spacing", "1:5:10000000"],
     "the result table would need about"),
    (["montecarlo", "--samples", "1000000000000", "--seed", "1", "--out", "m.csv"],
     "the result table would need about"),
    (["sweep", "--spin", "20:40:100000000"], "at most 10,000,000 per axis"),
    (["sweep", "--workers", "100000"], "--workers = 100000: must be a whole number in [1, 64]"),
    (["sweep", "--chunk-size", "0"], "--chunk-size = 0: must be a whole number"),
    # dispersion files naming the parameter
    (["montecarlo", "--samples", "5", "--seed", "1", "--out", "m.csv", "--dispersions",
      "disp_negmass.toml"], "upper.mass.mean = -5.0: must be > 0 slug"),
    (["montecarlo", "--samples", "5", "--seed", "1", "--out", "m.csv", "--dispersions",
      "disp_mu5.toml"], "conditions.mu.low = 4.0: must be <= 2"),
    (["montecarlo", "--samples", "5", "--seed", "1", "--out", "m.csv", "--dispersions",
      "disp_slot.toml"], "conditions.q0 = 'q0': unknown parameter"),
    (["montecarlo", "--samples", "5", "--seed", "1", "--out", "m.csv", "--dispersions",
      "binary.toml"], "--dispersions = 'binary.toml': is not UTF-8"),
]


SLOW = pytest.mark.slow   # ~1 s of interpreter start each (the one rule: tests/conftest.py)
#: Cases also run as a subprocess in the fast suite: one per command (run, sweep, montecarlo),
#: the console boundary; every case runs in-process above it, and CI runs them all.
QUICK = {9, 20, 24}
_IDS = [" ".join(a)[:60] for a, _ in SUBPROCESS_CASES]


def _check_one_line(rc, stderr, fragment):
    assert rc == 2, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("stagesep: error: "), stderr
    assert fragment in lines[0], lines[0]
    assert "Traceback" not in stderr and "array(" not in stderr


@pytest.mark.parametrize("argv, fragment", SUBPROCESS_CASES, ids=_IDS)
def test_cli_refuses_bad_input_in_one_line(files, argv, fragment, capsys, monkeypatch):
    monkeypatch.chdir(files)
    rc = main(argv)
    out, err = capsys.readouterr()
    _check_one_line(rc, err, fragment)
    assert out == "" and not (files / "m.csv").exists()


@pytest.mark.parametrize("argv, fragment", [
    pytest.param(a, f, marks=() if i in QUICK else SLOW) for i, (a, f) in enumerate(SUBPROCESS_CASES)],
    ids=_IDS)
def test_cli_subprocess_refuses_bad_input_in_one_line(files, argv, fragment):
    proc = _cli(argv, files)
    _check_one_line(proc.returncode, proc.stderr, fragment)
    assert proc.stdout == "" and not (files / "m.csv").exists()


def test_unreadable_file_is_one_line(files):
    if os.geteuid() == 0:
        pytest.skip("root reads any file")
    proc = _cli(RUN + ["--vehicle", "unreadable.toml"], files)
    assert proc.returncode == 2 and "cannot be read" in proc.stderr


@pytest.mark.slow          # a subprocess: CI
def test_debug_shows_the_traceback(files):
    proc = _cli(RUN + ["--vehicle", "binary.toml", "--debug"], files)
    assert proc.returncode == 2 and "Traceback" in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith("stagesep: error: vehicle")


@pytest.mark.slow          # a subprocess: CI
def test_full_disk_is_one_line_and_no_file(files, warm_engine):
    # warm_engine: in a fresh checkout the subprocess would otherwise compile the batch engine
    # (a minute or more beside a busy xdist worker) inside this test's 120 s
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    proc = _cli(["sweep", "--spin", "20,30", "--out", "/dev/full", "--no-progress"], files)
    assert proc.returncode == 1 and proc.stderr.strip() == \
        "stagesep: error: cannot write /dev/full: No space left on device"


# ==========================================================================
# 2. CLI in-process: results that cannot be trusted are not shown as values
# ==========================================================================
def test_run_near_zero_spin_gives_no_numbers(capsys):
    rc = main(RUN + ["--spin", "1e-6", "--json"])
    out, err = capsys.readouterr()
    assert rc == 1 and out == ""
    assert "spin at rear release" in err and "not positive" in err and err.count("\n") == 1


def test_sweep_rows_without_numbers_say_why(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["sweep", "--spin", "0.001,29.8", "--mu", "0.1,2", "--out", str(out),
                 "--no-progress", "--workers", "1"]) == 0
    rows = list(csv.DictReader(out.open()))
    status = [r["status"] for r in rows]
    # C order over (spin, mu): (0.001, 0.1), (0.001, 2), (29.8, 0.1), (29.8, 2)
    assert status[0].startswith("no result: spin at rear release not positive")
    assert status[2] == "ok" and "stalled" in status[3]
    assert rows[0]["coning_angle_at_rear_release_deg"] == ""      # no number shown
    assert "without numbers" in capsys.readouterr().err


def test_montecarlo_rejects_invalid_samples_with_the_parameter(tmp_path, capsys):
    disp = tmp_path / "wide.toml"
    disp.write_text('[upper]\nmass = { dist = "normal", sigma_pct = 150.0 }\n')
    out, summ = tmp_path / "m.csv", tmp_path / "s.json"
    assert main(["montecarlo", "--samples", "30", "--seed", "1", "--dispersions", str(disp),
                 "--out", str(out), "--summary", str(summ), "--no-progress", "--workers", "1"]) == 0
    rows = list(csv.DictReader(out.open()))
    bad = [r for r in rows if r["status"] != "ok"]
    assert bad and all(r["status"].startswith("invalid input: upper.mass = ") for r in bad)
    assert all(float(r["upper_mass_slug"]) < 0.001 for r in bad)
    assert all(r["t_rear_release_s"] == "" for r in bad)
    json.loads(summ.read_text())                                  # valid JSON (no NaN)
    assert "without numbers: " in capsys.readouterr().out


def test_summary_json_has_no_nan(tmp_path, capsys):
    out, summ, disp = tmp_path / "m.csv", tmp_path / "s.json", tmp_path / "d.toml"
    disp.write_text('[conditions]\nmu = { dist = "fixed", value = 2.0 }\n')
    assert main(["montecarlo", "--samples", "2", "--seed", "1", "--dispersions", str(disp),
                 "--out", str(out), "--summary", str(summ), "--no-progress", "--workers", "1"]) == 0
    data = json.loads(summ.read_text())                           # every sample stalled
    # every sample stalled: all count as exceedances (the verdict's rule), no NaN anywhere
    assert data["completed"] == 0 and data["coning_exceedance"]["p"] == 1.0
    assert data["coning_exceedance"]["n_failed"] == 2


# ==========================================================================
# 3. Data loss: atomic output; Ctrl-C
# ==========================================================================
def test_failed_write_keeps_the_old_file(tmp_path):
    f = tmp_path / "out.csv"
    f.write_text("old\n")
    with pytest.raises(KeyboardInterrupt):
        with atomic_open(f) as fh:
            fh.write("half a row")
            raise KeyboardInterrupt
    with pytest.raises(ZeroDivisionError):
        with atomic_open(f) as fh:
            fh.write("x" * 100_000)
            1 / 0
    assert f.read_text() == "old\n" and sorted(os.listdir(tmp_path)) == ["out.csv"]
    with atomic_open(f) as fh:
        fh.write("new\n")
    assert f.read_text() == "new\n" and sorted(os.listdir(tmp_path)) == ["out.csv"]


def test_output_error_names_the_file(tmp_path):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    with pytest.raises(OutputError, match="/dev/full"):
        with atomic_open("/dev/full") as fh:
            fh.write("x" * 100_000)


@pytest.fixture(scope="module")
def warm_engine():
    """Compile (or load) the batch engine here, so the subprocess only loads its cache."""
    sweep(spin=[20.0], progress=False)


def test_ctrl_c_leaves_the_old_file_and_no_partial_one(tmp_path, warm_engine):
    out = tmp_path / "map.csv"
    out.write_text("the old table\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "stagesep_core", "sweep", "--spin", "20:40:400",
         "--shoe-spacing", "2:6:500", "--workers", "1", "--out", str(out)],
        stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    seen, t0 = "", time.monotonic()
    while "case" not in seen and time.monotonic() - t0 < 60:   # the progress bar is up
        seen += os.read(proc.stderr.fileno(), 4096).decode()
    elapsed = time.monotonic() - t0
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert "case" in seen and elapsed < 30, (seen, elapsed)   # progress within seconds
    assert proc.returncode == 130, err
    assert (seen + err).strip().splitlines()[-1].endswith("stagesep: interrupted; no output file was written")
    assert "Traceback" not in seen + err
    assert out.read_text() == "the old table\n"
    assert sorted(os.listdir(tmp_path)) == ["map.csv"]


# ==========================================================================
# 4. The Python API: the same InputError, naming the parameter
# ==========================================================================
V = scanner(1)
API_CASES = [
    (lambda: V.replace(upper=5), "upper = 5: must be a Stage"),
    (lambda: V.replace(guide="x"), "guide = 'x': must be a GuideGeometry"),
    (lambda: V.replace(name=3), "name = 3: must be a string"),
    (lambda: vehicle_from_dict(None), "vehicle = None: must be a dict"),
    (lambda: vehicle_from_dict({"units": "US", "guide": 5}), "guide = 5: must be a table"),
    (lambda: scanner(1, spin=True), "spin = True: must be a number, not a boolean"),
    (lambda: scanner(True), "case = True: must be 1, 2 or 3"),
    (lambda: scanner(1, spin="29.8"), "spin = '29.8': must be a real number"),
    (lambda: scanner(1, mu=np.bool_(True)), "mu = True: must be a number, not a boolean"),
    (lambda: scanner(1, shoe_spacing=np.array([2.0, 3.0])), "shoe_spacing = [2.0, 3.0]: must be a real"),
    (lambda: scanner(1, q0=1e300), "q0 = 1e+300: must be <= 10 rad/s"),
    (lambda: scanner(1, upper_mass=-1.0), "upper.mass = -1.0: must be > 0 slug"),
    (lambda: Stage(mass=1.0, ixx=1.0, iyy=1.0, ixz=float("nan")), "stage.ixz = nan: must be a finite"),
    (lambda: simulate(V, rtol="1e-8"), "rtol = '1e-8': must be a real number"),
    (lambda: simulate(V, atol=float("nan")), "atol = nan: must be a finite number in (0, 0.001]"),
    (lambda: simulate(V, rtol=10.0), "rtol = 10.0: must be a finite number in [1e-14, 0.001]"),
    (lambda: simulate(V, atol=0.0), "atol = 0.0"),
    (lambda: simulate(V, rtol=True), "rtol = True: must be a number, not a boolean"),
    (lambda: simulate(V, t_max=1e300), "t_max = 1e+300: must be a finite number in"),
    (lambda: simulate(V, max_output_step=1e-6, t_max=1e3), "max_output_step = 1e-06: must be >="),
    (lambda: simulate(V, model=None), "model = None: must be one of"),
    (lambda: simulate("scanner"), "vehicle = 'str': must be a stagesep_core.Vehicle"),
    (lambda: sweep(spin=[20.0, -1.0]), "--spin = -1.0: must be > 0 rad/s"),
    (lambda: sweep(spin="20,30", rtol=float("inf")), "rtol = inf"),
    (lambda: sweep(case=[2], phase_deg=90.0), "--case = [2]: cannot be combined with --phase-deg"),
    (lambda: sweep(V, phase_deg=9.0), "--phase-deg = 9.0: cannot be combined with --vehicle"),
    (lambda: sweep(spin="20,30", chunk_size=True), "chunk_size = True: must be a number, not a boolean"),
    (lambda: sweep(spin="20,30", model=["corrected"]), "--model = ['corrected']: must be one of"),
    (lambda: mc.monte_carlo(True, 1), "--samples = True: must be a number, not a boolean"),
    (lambda: mc.monte_carlo("5", 1), "--samples = '5': must be a real number"),
    (lambda: mc.monte_carlo(5, 1.5), "--seed = 1.5: must be a whole number >= 0"),
    (lambda: mc.monte_carlo(5, 1, dispersions={"conditions.wobble": None}),
     "dispersions = 'conditions.wobble': unknown slot"),
    (lambda: mc.monte_carlo(5, 1, dispersions={"conditions.mu": mc.Dispersion(
        "conditions.mu", "fixed", value=5.0)}), "conditions.mu.value = 5.0: must be <= 2"),
    (lambda: mc.monte_carlo(5, 1, dispersions={"conditions.spin": mc.Dispersion(
        "conditions.mu", "fixed")}), "is the Dispersion of another slot"),
    (lambda: mc.binomial_interval(1, 10, confidence=1.5), "confidence = 1.5: must be in (0, 1)"),
    (lambda: mc.binomial_interval(1, 10, method="bayes"), "method = 'bayes'"),
    (lambda: mc.check_limit(float("nan")), "--coning-limit = nan: must be a finite number"),
    (lambda: mc.check_limit(95.0), "--coning-limit = 95.0: must be in (0, 90) deg"),
]


@pytest.mark.parametrize("call, fragment", API_CASES, ids=[f for _, f in API_CASES])
def test_api_raises_input_error_naming_the_parameter(call, fragment):
    with pytest.raises(InputError) as info:
        call()
    assert fragment in str(info.value), str(info.value)
    assert "array(" not in str(info.value) and "np." not in str(info.value)


@pytest.mark.parametrize("name", ["binary.toml", "latin1.toml", "adir.toml", "deep.toml",
                                  "guide5.toml", "negmass.toml", "missing.toml"])
def test_api_bad_vehicle_files_raise_one_input_error(files, name):
    with pytest.raises(InputError) as info:
        load_vehicle(files / name)
    assert len(str(info.value).splitlines()) == 1


def test_exceedance_of_nan_is_refused():
    res = mc.monte_carlo(4, 1, progress=False)
    with pytest.raises(InputError, match="limit_deg = nan"):
        res.exceedance(float("nan"))
    with pytest.raises(InputError, match="confidence"):
        res.exceedance(10.0, confidence=0.0)


def test_numpy_scalars_are_accepted():
    v = scanner(1, spin=np.float32(25.0), mu=np.int64(0), shoe_spacing=np.float64(3.0))
    assert (v.conditions.spin, v.conditions.mu, v.guide.shoe_spacing) == (25.0, 0.0, 3.0)
    assert type(v.conditions.spin) is float


def test_api_dispersions_dict_with_valid_entries_runs():
    d = {"conditions.spin": mc.Dispersion("conditions.spin", "fixed", value=25.0)}
    res = mc.monte_carlo(3, 1, dispersions=d, progress=False)
    assert np.all(res.column("spin_rad_s") == 25.0) and np.all(res.ok)


def test_upper_stage_product_of_inertia_refused_by_the_reduced_models():
    # issue "design": the exact model takes full inertia tensors; Longren's reduced
    # equations assume none on the upper stage (assumption 2) and say so, naming it
    from stagesep_core import simulate

    v = Vehicle(dataclasses.replace(V.upper, ixz=1.0), V.lower, V.guide, V.conditions)
    for model in ("corrected", "longren"):
        with pytest.raises(InputError, match="upper.ixz"):
            simulate(v, model=model)


# ==========================================================================
# 5. Issue 14 (hardening-2): geometry, files, flags, outputs, reports, API
# ==========================================================================
from stagesep_core.atomicio import check_distinct  # noqa: E402
from stagesep_core.inputs.plausibility import PlausibilityWarning, plausibility_problems  # noqa: E402
from stagesep_core.inputs.textsafe import html_text, latex_text, markdown_text, terminal_text  # noqa: E402

KESTREL = (ROOT / "examples" / "kestrel.toml").read_text()
#: Kestrel without its separation system: its [lower] table is the last before [guide].
KESTREL_DX0 = (ROOT / "tests" / "data" / "kestrel_dx0.toml").read_text()
REQ = ROOT / "examples" / "scanner-requirements.toml"
#: A valid clearance geometry for Scanner: rail end 17.47 ft, aft end 3.5 ft behind the c.g.
GEOM = dict(upper_aft_end=3.5, upper_aft_radius=0.5, lower_forward_end=18.0, lower_bore_radius=0.6)
sys.path.insert(0, str(ROOT / "reports"))


@pytest.fixture(scope="module")
def files2(tmp_path_factory):
    """Files of the hardening-2 cases."""
    d = tmp_path_factory.mktemp("adv2")
    (d / "ok.toml").write_text(US)
    (d / "binary.toml").write_bytes(b"\x00\x01\xff\xfe\x00 binary")
    (d / "kestrel_as_us.toml").write_text(KESTREL.replace('units = "SI"', 'units = "US"'))
    (d / "scanner_as_si.toml").write_text(US.replace('units = "US"', 'units = "SI"'))
    (d / "evil.toml").write_text(US.replace('name = "', 'name = "<script>alert(1)</script>\\u001b[2J\\n', 1))
    (d / "disp_mu_abs.toml").write_text('[conditions]\nmu = { dist = "uniform", low = 0.05, high = 0.15 }\n')
    (d / "disp_mu_rel.toml").write_text('[conditions]\nmu = { dist = "normal", sigma_pct = 1.0 }\n')
    (d / "disp_far.toml").write_text('[conditions]\ndx0 = { dist = "normal", mean = 20.0, sigma = 1.0, low = 80.0 }\n')
    return d


def test_geometry_aft_radius_must_be_inside_the_bore():
    assert V.replace(**GEOM).has_clearance_geometry
    with pytest.raises(InputError, match=r"upper.aft_radius = 0.6: must be < lower.bore_radius = 0.6 ft"):
        V.replace(**{**GEOM, "upper_aft_radius": 0.6})
    with pytest.raises(InputError, match="upper.aft_radius = 0.9: must be < lower.bore_radius"):
        V.replace(**{**GEOM, "upper_aft_radius": 0.9})


def test_geometry_aft_end_inside_the_bore_and_forward_end_beyond_it():
    # the aft end 1 ft behind the upper c.g.: at t = 0 it is 11.6 ft ahead of the lower
    # c.g., at rear release 19.4 ft; a forward end at 12 ft is beyond it only at t = 0
    with pytest.raises(InputError, match=r"lower.forward_end = 12.0: must be >= rail end"):
        V.replace(**{**GEOM, "upper_aft_end": 1.0, "lower_forward_end": 12.0})
    with pytest.raises(InputError, match=r"lower.forward_end = 5.0: must be >= rail end"):
        V.replace(**{**GEOM, "lower_forward_end": 5.0})


def test_vehicle_check_refuses_impossible_geometry(tmp_path, capsys):
    bad = tmp_path / "geom.toml"
    bad.write_text(US.replace("[lower]", "aft_end = 3.5\naft_radius = 0.8\n[lower]", 1)
                   .replace("[guide]", "forward_end = 18.0\nbore_radius = 0.6\n[guide]", 1))
    assert main(["vehicle", "--check", str(bad)]) == 2
    assert "upper.aft_radius = 0.8: must be < lower.bore_radius" in capsys.readouterr().err


@pytest.mark.parametrize("kw, fragment", [
    (dict(izz=1.0), "upper.izz = 1.0: breaks the triangle inequality of the moments: iyy <= ixx + izz"),
    (dict(izz=500.0), "upper.izz = 500.0: breaks the triangle inequality of the moments: izz <= ixx + iyy"),
    (dict(ixx=500.0), "upper.ixx = 500.0: breaks the triangle inequality of the moments: ixx <= 2*iyy"),
    (dict(ixy=60.0), "upper.ixy = 60.0: must keep the inertia tensor positive-definite"),
    (dict(iyz=200.0), "upper.iyz = 200.0: must keep the inertia tensor positive-definite"),
    (dict(ixz=50.0), "upper.ixz = 50.0: must keep the inertia tensor positive-definite"),
], ids=lambda x: str(x)[:30])
def test_inertia_errors_blame_the_key_that_breaks_the_rule(kw, fragment):
    with pytest.raises(InputError) as info:
        Stage(name="upper", **{**dict(mass=28.53, ixx=9.22, iyy=193.8), **kw})
    assert fragment in str(info.value), str(info.value)


def test_monte_carlo_rejection_names_the_key_too():
    from stagesep_core.inputs.parameters import check_arrays

    ok, why = check_arrays({"upper.ixx": np.array([9.22, 9.22]), "upper.iyy": np.array([193.8] * 2),
                            "upper.izz": np.array([np.nan, 1.0])})
    assert list(ok) == [True, False] and why[1].startswith("upper.izz = 1: breaks the triangle")


def test_monte_carlo_rejections_of_an_si_study_are_in_si(tmp_path):
    """Rejected samples' reasons in an SI CSV were in slug, slug ft^2 (and their ranges);
    now in the study's units, worded as a vehicle file in SI is answered."""
    k = load_vehicle(ROOT / "tests" / "data" / "kestrel_dx0.toml")   # corrected: no springs
    d = {"upper.iyy": mc.Dispersion("upper.iyy", "uniform", low=0.05, high=0.2),   # slug ft^2
         "upper.mass": mc.Dispersion("upper.mass", "normal", sigma_pct=150.0)}
    res = mc.monte_carlo(12, 3, dispersions=d, vehicle=k, model="corrected", progress=False)
    for units, unit, other in (("SI", "kg m^2", "slug"), ("US", "slug ft^2", "kg")):
        res.to_csv(tmp_path / "m.csv", units=units)
        why = [r["status"] for r in csv.DictReader((tmp_path / "m.csv").open()) if r["status"] != "ok"]
        tri = [w for w in why if "triangle" in w]
        mass = [w for w in why if w.startswith("invalid input: upper.mass")]
        assert tri and mass and all(unit in w and other not in w for w in tri), why
        assert all(other not in w for w in mass), mass
    assert tri[0].startswith("invalid input: upper.ixx = 0.309776:")             # US: slug ft^2
    res.to_csv(tmp_path / "m.csv", units="SI")
    rows = [r for r in csv.DictReader((tmp_path / "m.csv").open()) if "triangle" in r["status"]]
    iyy = float(rows[0]["upper_iyy_kg_m2"])
    assert rows[0]["status"].startswith("invalid input: upper.ixx = 0.42: breaks the triangle")
    assert f"(0.42 kg m^2 > {2 * iyy:.4g}" in rows[0]["status"], rows[0]["status"]
    assert "allowed [0.0145939, 1.45939e+07] kg" in [r["status"] for r in csv.DictReader(
        (tmp_path / "m.csv").open()) if "upper.mass" in r["status"]][0]
    assert str(res.reasons[min(res.reasons)]) == res.status_text(min(res.reasons))   # API: core


@pytest.mark.parametrize("old, new, fragment", [
    ("mass = 28.53", "mass = -1.0", "upper.mass = -1.0: must be > 0 kg (allowed [0.0145939, 1.45939e+07] kg)"),
    ("l1 = 2.966", "l1 = 500.0", "guide.l1 = 500.0: must be <= 304.8 m (allowed [0.0003048, 304.8] m)"),
])
def test_si_range_errors_are_in_the_files_units(old, new, fragment):
    text = (DATA / "scanner_si.toml").read_text()
    key = old.split(" = ")[0]
    import re

    text = re.sub(rf"(?m)^({key} = )[^\n#]*", rf"\g<1>{new.split(' = ')[1]} ", text, count=1)
    import tomllib

    with pytest.raises(InputError) as info:
        vehicle_from_dict(tomllib.loads(text))
    assert fragment in str(info.value), str(info.value)


def test_numbers_of_the_other_unit_system_are_warned_about(files2, capsys):
    assert plausibility_problems(V) == [] and plausibility_problems(load_vehicle(ROOT / "examples/kestrel.toml"), "SI") == []
    with pytest.warns(PlausibilityWarning) as rec:
        load_vehicle(files2 / "kestrel_as_us.toml")
    said = [str(r.message) for r in rec]
    assert said[0].startswith("upper.mass = 38: ") and said[1].startswith("lower.mass = 52: ")
    assert all("are the numbers in SI (kg, kg m^2, m)" in x for x in said)
    with pytest.warns(PlausibilityWarning, match=r"are the numbers in US"):
        load_vehicle(files2 / "scanner_as_si.toml")
    assert main(["vehicle", "--check", str(files2 / "kestrel_as_us.toml")]) == 0
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert out.endswith(": ok\n") and len(lines) == 2
    assert all(x.startswith("stagesep: warning: ") and "kg/m^3" in x for x in lines), err


def test_names_are_safe_on_the_terminal_and_in_html_and_latex(files2, capsys):
    v = load_vehicle(files2 / "evil.toml")
    assert "\x1b" not in v.name and "\n" not in v.name and v.name.startswith("<script>")
    assert terminal_text("a\x1b[31mred\x1b[0m\r\nb\x1b]0;title\x07c\u202e") == "ared bc"
    assert html_text("<script>alert(1)</script>") == "&lt;script&gt;alert(1)&lt;/script&gt;"
    assert latex_text(r"R&D_1 $x$ #\ ") == r"R\&D\_1 \$x\$ \#\textbackslash{}"
    assert markdown_text("<b>_x_</b>") == r"&lt;b&gt;\_x\_&lt;/b&gt;"
    assert main(RUN + ["--vehicle", str(files2 / "evil.toml")]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and out.splitlines()[0].startswith("stagesep: <script>")


def test_report_escapes_the_vehicle_name():
    import nbformat
    from report_safety import escape_name

    name = "<script>alert(1)</script> $x$"
    cells = [nbformat.v4.new_markdown_cell(f"# The {name} vehicle"),
             nbformat.v4.new_code_cell("")]
    cells[1].outputs = [nbformat.v4.new_output("display_data", data={
        "text/markdown": f"**Table 1.** {name}", "text/html": f"<p>{name}</p>"})]
    escape_name(cells, name)
    assert "<script>" not in cells[0].source and r"&lt;script&gt;" in cells[0].source
    assert r"\$x\$" in cells[0].source
    assert "<script>" not in cells[1].outputs[0]["data"]["text/html"]
    assert "<script>" not in cells[1].outputs[0]["data"]["text/markdown"]


def test_check_rtol_is_honoured(capsys):
    nominal = ["check", "--requirements", str(REQ), "--model", "corrected", "--json", "--samples", "0"]
    assert main(nominal) in (0, 4)
    fine = json.loads(capsys.readouterr().out)
    assert main(nominal + ["--rtol", "1e-3"]) in (0, 4)
    coarse = json.loads(capsys.readouterr().out)
    assert json.dumps(fine) != json.dumps(coarse)      # the flag changes the nominal numbers


def test_flag_moves_the_default_dispersion_of_its_parameter(tmp_path, capsys):
    out = tmp_path / "m.csv"
    assert main(["montecarlo", "--samples", "4", "--seed", "1", "--mu", "0.5", "--model", "corrected",
                 "--out", str(out), "--no-progress", "--workers", "1"]) == 0
    mu = [float(r["mu"]) for r in csv.DictReader(out.open())]
    assert all(0.45 <= x <= 0.55 for x in mu), mu       # before: 0.05-0.15, the flag ignored


def test_flag_and_relative_dispersion_centre_on_the_flag(files2, tmp_path):
    out = tmp_path / "m.csv"
    assert main(["montecarlo", "--samples", "3", "--seed", "1", "--mu", "0.5", "--model", "corrected",
                 "--dispersions", str(files2 / "disp_mu_rel.toml"), "--out", str(out),
                 "--no-progress", "--workers", "1"]) == 0
    assert all(abs(float(r["mu"]) - 0.5) < 0.05 for r in csv.DictReader(out.open()))


def test_contributions_centres_the_dispersions_on_the_flags(tmp_path, capsys, monkeypatch):
    """contributions reads the dispersions as check and montecarlo do, flags included:
    before, ``--mu 0.5`` ran the tail-driver Monte Carlo and the Sobol design on the
    default mu of 0.05-0.15."""
    from stagesep_core.cli import contributions as cmd

    seen = {}

    def spy(name, real):
        def call(*a, **kw):
            seen[name] = out = real(*a, **kw)
            return out
        return call

    monkeypatch.setattr(cmd, "monte_carlo", spy("mc", cmd.monte_carlo))
    monkeypatch.setattr(cmd, "sobol_indices", lambda v, d, **kw: seen.setdefault("sobol", d) and {})
    assert main(["contributions", "--model", "corrected", "--mu", "0.5", "--samples", "8",
                 "--tail-samples", "20", "--json", "--no-progress", "--workers", "1"]) == 0
    mu = seen["mc"].column("mu")
    assert np.all((mu >= 0.45) & (mu <= 0.55)), mu          # sampled about the flag
    d = seen["sobol"]["conditions.mu"]
    assert (d.low, d.high) == pytest.approx((0.45, 0.55))   # the Sobol design too
    capsys.readouterr()


def test_dispersions_file_of_an_si_study_says_its_units(tmp_path, capsys):
    """A --dispersions file was read in US units whatever the study's: for Kestrel (SI)
    dx0 uniform 2.5-3.5 meant ft/s (0.76-1.07 m/s), silently.  Now the file says its
    units, or an SI study refuses the numbers that have one."""
    kestrel = str(ROOT / "tests" / "data" / "kestrel_dx0.toml")        # corrected: no springs
    out = tmp_path / "m.csv"
    mc3 = ["montecarlo", "--vehicle", kestrel, "--samples", "3", "--seed", "1", "--out", str(out),
           "--model", "corrected", "--no-progress", "--workers", "1", "--dispersions"]
    f = tmp_path / "d.toml"
    f.write_text('[conditions]\ndx0 = { dist = "uniform", low = 2.5, high = 3.5 }\n')
    assert main(mc3 + [str(f)]) == 2
    _check_one_line(2, capsys.readouterr().err, f"--dispersions = '{f}': gives conditions.dx0.low "
                    'with a unit but no units = "US" or "SI"; the study is in SI')
    assert not out.exists()
    f.write_text('units = "SI"\n' + f.read_text())
    assert main(mc3 + [str(f)]) == 0
    dx0 = [float(r["dx0_m_s"]) for r in csv.DictReader(out.open())]
    assert all(2.5 <= x <= 3.5 for x in dx0), dx0               # m/s, as written
    f.write_text('units = "US"\n[conditions]\ndx0 = { dist = "uniform", low = 2.5, high = 3.5 }\n')
    assert main(mc3 + [str(f)]) == 0
    assert all(0.76 <= float(r["dx0_m_s"]) <= 1.07 for r in csv.DictReader(out.open()))
    f.write_text('[conditions]\nmu = { dist = "uniform", low = 0.1, high = 0.2 }\n')
    assert main(mc3 + [str(f)]) == 0                            # no unit: nothing to misread
    f.write_text('units = "si"\n')
    assert main(mc3 + [str(f)]) == 2
    assert "units = 'si': must be \"US\" (slug, ft, lb) or \"SI\"" in capsys.readouterr().err


HARDENING_CLI_CASES = [
    (["montecarlo", "--samples", "5", "--seed", "1", "--mu", "1.5", "--dispersions",
      "disp_mu_abs.toml", "--out", "m.csv"], "--mu = 1.5: conflicts with the dispersion conditions.mu"),
    (["check", "--requirements", str(REQ), "--mu", "0.5", "--samples", "5", "--dispersions",
      "disp_mu_abs.toml"], "--mu = 0.5: conflicts with the dispersion conditions.mu"),
    (["contributions", "--mu", "0.5", "--samples", "8", "--dispersions", "disp_mu_abs.toml"],
     "--mu = 0.5: conflicts with the dispersion conditions.mu"),
    (["montecarlo", "--samples", "5", "--seed", "1", "--out", "m.csv", "--summary", "m.csv"],
     "--summary = 'm.csv': is the same file as --out"),
    (["montecarlo", "--samples", "5", "--seed", "1", "--out", "ok.toml", "--vehicle", "ok.toml"],
     "--out = 'ok.toml': is the same file as --vehicle (an input)"),
    (["sweep", "--spin", "20,30", "--vehicle", "ok.toml", "--out", "./ok.toml"],
     "--out = './ok.toml': is the same file as --vehicle"),
    (["montecarlo", "--samples", "1" * 400, "--seed", "1", "--out", "m.csv"],
     "--samples = '111111111111...(400 digits)': must be a whole number in [0, 2^63 - 1]"),
    (["check", "--requirements", str(REQ), "--samples", "3", "--seed", "9" * 400],
     "--seed = '999999999999...(400 digits)': must be a whole number"),
    (["check", "--requirements", "binary.toml"], "--requirements = 'binary.toml': is not UTF-8"),
    (["vehicle", "--template", "--out", ""], "--out = '': must be a file name"),
    (["vehicle", "--check", "ok.toml", "--out", "x.toml"], "--out = 'x.toml': is for --template"),
    (["vehicle", "--check", "ok.toml", "--units", "si"], "--units = 'si': is for --template"),
]


@pytest.fixture(scope="module")
def files3(tmp_path_factory):
    """Files of the probe re-run (helper E2)."""
    d = tmp_path_factory.mktemp("adv3")
    (d / "ro.csv").write_text("kept\n")
    os.chmod(d / "ro.csv", 0o444)
    os.symlink("nowhere/x.csv", d / "dangling.csv")
    (d / "r_both.toml").write_text("[limits]\ntipoff_moment_peak_N_m = { max = 1000 }\n"
                                   "tipoff_moment_peak_ft_lb = { max = 700 }\n")
    (d / "req.toml").write_text(REQ.read_text())
    return d


PROBE2_CLI_CASES = [
    # a unit of another quantity: the example is of the flag's own quantity (was "e.g. 0.3m")
    (["run", "--spin", "0.3m"], "--spin = '0.3m': unit 'm' not allowed; must be a number in the "
     "study's units (rad/s, US) or a number with one of the units rad/s, rev/s, rpm, deg/s (e.g. 4rev/s)"),
    (["run", "--dx0", "3m"], "(e.g. 20m/s)"),
    # silently run before: a tail of the worst 1 - 2 = -1
    (["contributions", "--probability", "2", "--samples", "8", "--tail-samples", "20"],
     "--probability = 2.0: must be in (0, 1)"),
    (["contributions", "--probability", "nan", "--samples", "8"], "--probability = nan: must be in (0, 1)"),
    # silently ran locally before
    (["sweep", "--spin", "20,30", "--scheduler", ""], "--scheduler = '': must be an address"),
    # computed, then "cannot write .../nowhere/x.csv", exit 1
    (["sweep", "--spin", "20,30", "--out", "dangling.csv"],
     "--out = 'dangling.csv': is a symlink to"),
    # replaced a read-only file when run as root (rename ignores the mode)
    (["sweep", "--spin", "20,30", "--out", "ro.csv"], "--out = 'ro.csv': exists and is"),
    (["vehicle", "--template", "--out", "ro.csv"], "--out = 'ro.csv': exists and is"),
    # ran before: the phase of 1e300 deg keeps no digit
    (["run", "--phase-deg", "1e300"], "phase_deg = 1e+300: must be in [-3600, 3600] deg"),
    # two limits on one output in two unit systems: both were checked, the table showed it twice
    (["check", "--requirements", "r_both.toml", "--samples", "0"],
     "limits.tipoff_moment_peak_ft_lb = 700.0: is the output of limits.tipoff_moment_peak_N_m"),
]


@pytest.mark.parametrize("argv, fragment", PROBE2_CLI_CASES, ids=[" ".join(a)[:50] for a, _ in PROBE2_CLI_CASES])
def test_probe2_cli_refuses_in_one_line(files3, argv, fragment, capsys, monkeypatch):
    monkeypatch.chdir(files3)
    rc = main(argv + ["--no-progress"] if argv[0] in ("sweep", "contributions", "check") else argv)
    out, err = capsys.readouterr()
    _check_one_line(rc, err, fragment)
    assert out == "" and (files3 / "ro.csv").read_text() == "kept\n"
    assert os.path.islink(files3 / "dangling.csv") and not (files3 / "nowhere").exists()


def test_tail_drivers_refuse_a_probability_outside_0_1():
    res = mc.monte_carlo(30, 1, model="corrected", progress=False)
    from stagesep_core.studies.contributions import tail_drivers

    with pytest.raises(InputError, match=r"probability = nan: must be in \(0, 1\)"):
        tail_drivers(res, "coning_angle_at_rear_release_deg", probability=float("nan"))


@pytest.mark.parametrize("argv, fragment", HARDENING_CLI_CASES, ids=[f[:40] for _, f in HARDENING_CLI_CASES])
def test_hardening_cli_refuses_in_one_line(files2, argv, fragment, capsys, monkeypatch):
    monkeypatch.chdir(files2)
    before = (files2 / "ok.toml").read_text()
    rc = main(argv)
    out, err = capsys.readouterr()
    _check_one_line(rc, err, fragment)
    assert out == "" and not (files2 / "m.csv").exists() and (files2 / "ok.toml").read_text() == before


def test_dispersion_truncated_outside_its_mass_is_refused(files2):
    with pytest.raises(InputError, match=r"conditions.dx0.low = 80.0: keeps 0 of the normal's"):
        mc.monte_carlo(3, 1, dispersions=mc.load_dispersions(files2 / "disp_far.toml"),
                       model="corrected", progress=False)


@pytest.mark.slow          # a subprocess: CI
def test_full_stdout_is_one_line():
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "stagesep_core", "vehicle", "--template"],
                              stdout=full, stderr=subprocess.PIPE, text=True, env=env, timeout=60)
    assert proc.returncode == 1 and proc.stderr.strip() == \
        "stagesep: error: cannot write to standard output: No space left on device"


def test_writing_through_a_symlink_keeps_the_link(tmp_path):
    target, link = tmp_path / "real.csv", tmp_path / "link.csv"
    target.write_text("old\n")
    link.symlink_to(target)
    with atomic_open(link) as fh:
        fh.write("new\n")
    assert link.is_symlink() and target.read_text() == "new\n"
    assert sorted(os.listdir(tmp_path)) == ["link.csv", "real.csv"]


def test_distinct_outputs_compare_resolved_files(tmp_path):
    (tmp_path / "a").write_text("x")
    (tmp_path / "l").symlink_to(tmp_path / "a")
    with pytest.raises(InputError, match="--summary = .*is the same file as --out"):
        check_distinct({"--out": tmp_path / "a", "--summary": tmp_path / "l"})
    check_distinct({"--out": tmp_path / "a", "--summary": tmp_path / "b", "--x": "/dev/null",
                    "--y": "/dev/null"})


def _sweep_then_signal(tmp_path, sig):
    out = tmp_path / "map.csv"
    out.write_text("the old table\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "stagesep_core", "sweep", "--spin", "20:40:400",
         "--shoe-spacing", "2:6:500", "--workers", "1", "--out", str(out)],
        stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    seen, t0 = "", time.monotonic()
    while "case" not in seen and time.monotonic() - t0 < 60:
        seen += os.read(proc.stderr.fileno(), 4096).decode()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, (seen + err), out


@pytest.mark.slow          # two subprocesses: CI (Ctrl-C above runs in the fast suite)
@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143),
                                       pytest.param(signal.SIGHUP, 129, marks=SLOW)])
def test_sigterm_and_sighup_are_handled_like_ctrl_c(tmp_path, warm_engine, sig, code):
    rc, text, out = _sweep_then_signal(tmp_path, sig)
    assert rc == code, text
    name = signal.Signals(sig).name
    assert text.strip().splitlines()[-1].endswith(f"stagesep: terminated ({name}); no output file was written")
    assert "Traceback" not in text
    assert out.read_text() == "the old table\n" and sorted(os.listdir(tmp_path)) == ["map.csv"]


def _children(pid: int) -> set:
    try:
        return {int(x) for x in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()}
    except OSError:
        return set()


@SLOW
@pytest.mark.slow          # a subprocess: CI
def test_sigterm_ends_process_executor_workers(tmp_path, warm_engine):
    if not Path(f"/proc/{os.getpid()}/task/{os.getpid()}/children").exists():
        pytest.skip("no /proc children list")
    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "stagesep_core", "montecarlo", "--samples", "200000", "--seed", "1",
         "--executor", "process", "--workers", "2", "--chunk-size", "2000",
         "--out", str(tmp_path / "m.csv")],
        stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    seen, t0 = "(no workers)", time.monotonic()
    while len(_children(proc.pid)) < 2 and time.monotonic() - t0 < 120:
        time.sleep(0.2)
    time.sleep(2.0)                                 # the workers are busy with chunks
    workers = _children(proc.pid)
    assert len(workers) >= 2, seen
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)          # the pipes close: no worker holds them
    assert proc.returncode == 143, err
    time.sleep(1.0)
    alive = [w for w in workers if Path(f"/proc/{w}").exists()
             and Path(f"/proc/{w}/stat").read_text().split()[2] != "Z"]
    assert not alive and not (tmp_path / "m.csv").exists()


# --- notebooks and the report builder
def test_notebook_values_are_read_as_yaml_1_2():
    from run_notebook import yaml_value

    assert yaml_value("1e6") == 1e6 and yaml_value("-2.5E-3") == -2.5e-3
    assert yaml_value('"1e6"') == "1e6" and yaml_value("[2]") == [2] and yaml_value("null") is None
    with pytest.raises(ValueError, match="is empty"):
        yaml_value("")


@pytest.mark.parametrize("argv, fragment", [
    (["NB", "NB"], "is the input notebook"),
    (["NB", "out.ipynb", "-p", "vehicle", ""], "error: vehicle = '': is empty"),
    (["NB", "out.ipynb", "-p", "spin", "["], "error: spin = '[': is not valid YAML"),
    (["missing.ipynb", "out.ipynb"], "error: notebook = 'missing.ipynb': file not found"),
    (["NB", "nodir/out.ipynb"], "error: output = 'nodir/out.ipynb': its directory does not exist"),
])
def test_run_notebook_refuses_in_one_line(tmp_path, argv, fragment, capsys, monkeypatch):
    import run_notebook

    monkeypatch.chdir(tmp_path)
    nb = tmp_path / "nb.ipynb"
    src = (ROOT / "notebooks" / "02_phase2_hinging.ipynb").read_bytes()
    nb.write_bytes(src)
    argv = [str(nb) if a == "NB" else a for a in argv]
    assert run_notebook.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0], err
    assert nb.read_bytes() == src and sorted(os.listdir(tmp_path)) == ["nb.ipynb"]


def test_report_cache_entry_corrupt_is_discarded(tmp_path):
    from report_safety import read_cached

    bad = tmp_path / "01-abc.ipynb"
    bad.write_text('{"cells": [{"cell_type": "code", "sou')      # a truncated copy
    assert read_cached(bad) is None and not bad.exists()


def test_report_reuse_needs_a_build_of_the_same_vehicle(tmp_path):
    from report_safety import reusable, vehicle_identity

    nbs = ["a.ipynb"]
    assert "no complete earlier build" in reusable(tmp_path / "build-info.json", tmp_path, None, nbs)
    v1, v2 = tmp_path / "one" / "k.toml", tmp_path / "two" / "k.toml"     # the same stem
    for v, text in ((v1, US), (v2, KESTREL)):
        v.parent.mkdir()
        v.write_text(text)
    (tmp_path / "executed").mkdir()
    (tmp_path / "executed" / "a.ipynb").write_text("{}")
    (tmp_path / "build-info.json").write_text(json.dumps(
        {"epoch": 1, "commit": "x", "vehicle": vehicle_identity(v1)}))
    assert reusable(tmp_path / "build-info.json", tmp_path, vehicle_identity(v1), nbs) == ""
    assert "another vehicle" in reusable(tmp_path / "build-info.json", tmp_path,
                                         vehicle_identity(v2), nbs)


def test_report_files_replaced_together_or_not_at_all(tmp_path):
    from report_safety import replace_together

    html, pdf = tmp_path / "r.html", tmp_path / "r.pdf"
    html.write_text("old html")
    pdf.write_text("old pdf")
    (tmp_path / "blocker").write_text("a file where a folder should be")
    with pytest.raises(OSError):
        replace_together({html: b"new html", tmp_path / "blocker" / "r.pdf": b"new pdf"})
    assert html.read_text() == "old html"
    replace_together({html: b"new html", pdf: b"new pdf"})
    assert (html.read_text(), pdf.read_text()) == ("new html", "new pdf")
    assert sorted(os.listdir(tmp_path)) == ["blocker", "r.html", "r.pdf"]


def test_models_and_scans_say_what_a_vehicle_admits():
    from stagesep_core.runs.model_scope import admitted_values, model_refusal

    exact_only = V.replace(upper_ixz=1.0)
    assert model_refusal([V], "longren") == "" and model_refusal([exact_only], "exact") == ""
    assert "upper.ixz" in model_refusal([exact_only], "longren")
    kept, why = admitted_values(V.replace(**GEOM), "shoe_spacing", [1.0, 2.541, 5.0])
    assert kept == [1.0, 2.541] and why.startswith("shoe_spacing = 5: lower.forward_end")


# --- the Python API: the CLI's InputError, not AttributeError/TypeError deep inside
def _req():
    from stagesep_core.studies.requirements import parse_requirements

    return parse_requirements({"limits": {"coning_angle_at_rear_release_deg": {"max": 10.0}}})


def _api2():
    from stagesep_core import engine
    from stagesep_core.studies.requirements import Limit, Requirements, parse_requirements
    from stagesep_core.studies.verdict import evaluate

    return [
        (lambda: parse_requirements([]), "requirements = 'list': must be a dict"),
        (lambda: evaluate(_req(), [1, 2]), "nominal = 'list': must be a dict"),
        (lambda: evaluate(_req(), {}, samples=[1]), "samples = 'list': must be a MonteCarloResult"),
        (lambda: engine.simulate_batch("x"), "vehicles_or_params = 'x': must be a sequence of Vehicle"),
        (lambda: engine.simulate_batch(np.zeros((3, 2))), "P = (3, 2): must have"),
        (lambda: mc.binomial_interval(10, 5), "k = 10: must be <= n = 5"),
        (lambda: mc.binomial_interval(1.5, 5), "k = 1.5: must be a whole number"),
        (lambda: Limit("coning_angle_at_rear_release_deg"), "needs max, min or both"),
        (lambda: Limit("x", max=1.0, min=2.0), "limits.x.max = 1.0: must be > min = 2"),
        (lambda: Limit("x", max="1"), "limits.x.max = '1': must be a number"),
        (lambda: Requirements(()), "Requirements.limits = []: must be a non-empty tuple of Limit"),
        (lambda: Requirements((Limit("x", max=1.0),), probability=1.5), "statistics.probability = 1.5"),
    ]


@pytest.mark.parametrize("i", range(12))
def test_api_edges_raise_input_error(i):
    call, fragment = _api2()[i]
    with pytest.raises(InputError) as info:
        call()
    assert fragment in str(info.value), str(info.value)


@pytest.mark.parametrize("old, new, fragment", [
    ("aft_radius = 0.2", "aft_radius = 0.3", "upper.aft_radius = 0.3: must be < lower.bore_radius = 0.25 m"),
    ("forward_end = 3.0", "forward_end = 1.5",
     "lower.forward_end = 1.5: must be >= rail end + max(0, l1 - upper.aft_end) = 1.65 m"),
    ("iyy = 9.6", "iyy = 9.6\nizz = 0.1", "upper.izz = 0.1: breaks the triangle inequality of the "
     "moments: iyy <= ixx + izz (9.6 kg m^2 > 0.52 kg m^2)"),
])
def test_si_rule_errors_are_in_the_files_units(old, new, fragment):
    import tomllib

    geo = (KESTREL_DX0.replace("[lower]", "aft_end = 1.0\naft_radius = 0.2\n[lower]", 1)
           .replace("[guide]", "forward_end = 3.0\nbore_radius = 0.25\n[guide]", 1))
    assert vehicle_from_dict(tomllib.loads(geo)).has_clearance_geometry
    with pytest.raises(InputError) as info:
        vehicle_from_dict(tomllib.loads(geo.replace(old, new, 1)))
    assert fragment in str(info.value), str(info.value)


@SLOW
@pytest.mark.parametrize("nb", ["01_phase1_forces", "02_phase2_hinging", "04_paper_vs_physics"])
def test_notebooks_take_exact_only_vehicles_and_say_what_is_left_out(tmp_path, nb):
    """A vehicle with the exact model's mass properties (upper.ixy) and clearance geometry:
    the reduced-model comparisons are left out with the reason, not a dying notebook."""
    v = tmp_path / "exact_only.toml"
    v.write_text(US.replace("iyy = 193.8", "iyy = 193.8\nixy = 0.5", 1)
                 .replace("[lower]", "aft_end = 3.5\naft_radius = 0.5\n[lower]", 1)
                 .replace("[guide]", "forward_end = 18.0\nbore_radius = 0.6\n[guide]", 1))
    out = tmp_path / "out.ipynb"
    env = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, str(ROOT / "reports" / "run_notebook.py"),
                           str(ROOT / "notebooks" / f"{nb}.ipynb"), str(out), "-p", "vehicle", str(v)],
                          capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr
    text = out.read_text()
    assert "left out" in text and "upper.ixy = 0.5: must be 0 for model" in text


def test_report_name_is_unique_per_vehicle_path(tmp_path):
    """Issue 14 item 6: other/kestrel.toml was reports/kestrel-study.* like
    examples/kestrel.toml; the examples keep their names (CI and README use them)."""
    from build_report import report_name

    assert report_name() == "scanner-study"
    assert report_name(ROOT / "examples" / "kestrel.toml") == "kestrel-study"
    assert report_name("examples/../examples/kestrel-springs.toml") == "kestrel-springs-study"
    one, two = tmp_path / "one" / "Kestrel.toml", tmp_path / "two" / "kestrel.toml"
    for f in (one, two):
        f.parent.mkdir()
        f.write_text(KESTREL)                                  # same stem, same content
    names = {report_name(one), report_name(two), report_name(ROOT / "examples" / "kestrel.toml")}
    assert len(names) == 3 and all(re.fullmatch(r"kestrel-[0-9a-f]{8}-study", n)
                                   for n in names - {"kestrel-study"}), names
    assert report_name(str(one)) == report_name(tmp_path / "two" / ".." / "one" / "Kestrel.toml")
    # a file in the checkout is named by its path in it: the same in any clone
    assert report_name(DATA / "scanner_us.toml") == "scanner-us-" + hashlib.sha256(
        b"tests/data/scanner_us.toml").hexdigest()[:8] + "-study"
    assert report_name(tmp_path / "scanner.toml").startswith("scanner-")   # not Scanner's own


def test_make_and_the_builder_name_a_report_alike(tmp_path):
    """The Makefile takes the name from build_report.py --print-slug, run by the system
    Python in isolated mode (standard library only: before the venv exists)."""
    from build_report import report_slug

    v = tmp_path / "a dir" / "kestrel.toml"
    v.parent.mkdir()
    v.write_text(KESTREL)
    proc = subprocess.run(["make", "-s", "--no-print-directory", "-f", "Makefile", "-f", "-",
                           "print-slug", f"VEHICLE={v}"], input="print-slug:\n\t@echo $(REPORT_SLUG)\n",
                          capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == report_slug(v), proc.stderr
    iso = subprocess.run([sys.executable, "-I", "-S", str(ROOT / "reports" / "build_report.py"),
                          "--print-slug", "examples/kestrel.toml"], capture_output=True, text=True,
                         cwd=ROOT, timeout=60)
    assert (iso.returncode, iso.stdout) == (0, "kestrel\n"), iso.stderr


def _api3():
    from stagesep_core.studies.contributions import tail_drivers

    res = mc.monte_carlo(30, 1, model="corrected", progress=False)
    return [      # each was a TypeError, KeyError or numpy's ValueError before (the probe re-run)
        (lambda: mc.monte_carlo(3, 1, dispersions=5, progress=False),
         "dispersions = 'int': must be a dict {slot: Dispersion}, a TOML file name or None"),
        (lambda: load_vehicle(5), "vehicle = 5: must be a file name"),
        (lambda: tail_drivers(res, "nosuch"), "key = 'nosuch': is not an output of the samples"),
        (lambda: res.percentiles(q=(101,)), "q = 101: each percentile must be in [0, 100]"),
        (lambda: res.percentiles(q=(float("nan"),)), "q = nan: each percentile must be in [0, 100]"),
    ]


def test_api_edges_of_the_probe_rerun_raise_input_error():
    for call, fragment in _api3():
        with pytest.raises(InputError) as info:
            call()
        assert fragment in str(info.value), str(info.value)


@pytest.mark.parametrize("argv, fragment", [
    (["NB"], "error: the following arguments are required: output"),      # was argparse's usage dump
    (["BIN", "out.ipynb"], "error: notebook = 'bin.ipynb': is not a Jupyter notebook"),   # was a decode error
])
def test_run_notebook_errors_are_one_line(tmp_path, argv, fragment, capsys, monkeypatch):
    import run_notebook

    monkeypatch.chdir(tmp_path)
    (tmp_path / "bin.ipynb").write_bytes(b"\xff\xfe\x00binary")
    (tmp_path / "nb.ipynb").write_text("{}")
    argv = [{"NB": "nb.ipynb", "BIN": "bin.ipynb"}.get(a, a) for a in argv]
    with pytest.raises(SystemExit) if len(argv) == 1 else contextlib.nullcontext() as info:
        rc = run_notebook.main(argv)
    rc = info.value.code if len(argv) == 1 else rc
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith(fragment), err
    assert not (tmp_path / "out.ipynb").exists()


@pytest.mark.parametrize("argv, env, fragment", [
    (["--jobs", "0"], None, "error: --jobs = 0: must be a whole number in [1, 64]"),   # ran before
    (["--jobs", "-1"], None, "error: --jobs = -1: must be a whole number in [1, 64]"),
    ([], "0", "error: --jobs = 0: must be a whole number in [1, 64]"),
    ([], "x", "error: argument --jobs: invalid int value: 'x'"),          # a traceback before
    (["--units", "metric"], None, "error: argument --units: invalid choice: 'metric'"),  # usage dump
])
def test_report_builder_options_are_refused_in_one_line(argv, env, fragment, capsys, monkeypatch):
    import build_report

    if env is not None:
        monkeypatch.setenv("REPORT_JOBS", env)
    with pytest.raises(SystemExit) as info:
        build_report.main(argv + ["--no-pdf"])
    err = capsys.readouterr().err.strip().splitlines()
    assert info.value.code == 2 and len(err) == 1 and err[0].startswith(fragment), err


def test_a_scan_without_any_number_says_why():
    """Notebook 03 at spin 1e-3 died with "no finite point in the scan"; it now says why."""
    from stagesep_core.studies.study import best_in_scan

    t = sweep(V.replace(spin=1e-3), shoe_spacing=[2.0, 3.0], model="corrected", progress=False)
    with pytest.raises(ValueError, match="no finite point in the scan: no result: spin at rear "
                                         "release not positive"):
        best_in_scan(t["shoe_spacing_ft"], t["upper_lateral_rate_at_rear_release_deg_s"], table=t)


def test_report_builder_refuses_an_empty_vehicle(capsys):
    import build_report

    with pytest.raises(SystemExit) as info:
        build_report.main(["--vehicle", "", "--no-pdf"])
    err = capsys.readouterr().err.strip().splitlines()
    assert info.value.code == 2 and err == ["error: --vehicle = '': must be a file name (got an empty string)"]


def test_robust_tuning_with_too_few_samples_is_refused():
    from stagesep_core.studies.design import robust_spacing

    t = robust_spacing(V, [2.0, 3.0], samples=5, model="corrected", progress=False)
    with pytest.raises(InputError, match=r"samples = 5: gives no bound at any spacing: must be "
                                         r">= 1705 for 99.865 % at 90 % confidence"):
        t.best_spacing


def test_a_limit_on_an_output_never_computed_is_bad_input(tmp_path, capsys):
    """Issue 14: a limit on clearance without geometry, or on pointing with a reduced model,
    was a FAIL (exit 4) of a number never computed; it is bad input naming the key and why."""
    req = tmp_path / "r.toml"
    req.write_text('[limits]\nclearance_min_ft = { min = 0.01 }\n')
    assert main(["check", "--requirements", str(req), "--samples", "0"]) == 2
    err = capsys.readouterr().err
    assert "clearance_min_ft" in err and "clearance geometry" in err
    req.write_text('[limits]\nupper_momentum_pointing_deg = { max = 20 }\n')
    assert main(["check", "--requirements", str(req), "--samples", "0",
                 "--model", "corrected"]) == 2
    err = capsys.readouterr().err
    assert "upper_momentum_pointing_deg" in err and "exact" in err
