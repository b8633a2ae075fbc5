"""Adversarial inputs (issue 8): every failure is one line naming what was wrong,
with the right exit code; nothing half-written, nothing silently wrong, no hang.

Classes: data loss, hangs (bounded work), tracebacks, silent bad results,
unclear errors.  CLI cases run as a subprocess (the real console boundary) when
they fail before any computation; cases that compute run through ``main()`` in
this process (the compiled engine is then loaded once).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import os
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
from stagesep_core.sweeps import sweep
from stagesep_core.vehicle import InputError, Stage, Vehicle
from stagesep_core.vehicle_io import load_vehicle, vehicle_from_dict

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


SLOW = pytest.mark.skipif(not os.environ.get("STAGESEP_SLOW_TESTS"),
                          reason="~1 s of interpreter start each; set STAGESEP_SLOW_TESTS=1")
#: Cases also run as a subprocess by default (one of each kind); CI runs them all.
QUICK = {0, 9, 12, 18, 20, 24, 28, 31, 36}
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


def test_debug_shows_the_traceback(files):
    proc = _cli(RUN + ["--vehicle", "binary.toml", "--debug"], files)
    assert proc.returncode == 2 and "Traceback" in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith("stagesep: error: vehicle")


def test_full_disk_is_one_line_and_no_file(files):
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
