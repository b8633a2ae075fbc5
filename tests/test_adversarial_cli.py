"""Adversarial inputs at the command line (``stagesep ...``): refused in one line, exit 2,
before any computation; results that cannot be trusted are not shown as values."""

from __future__ import annotations

import csv
import json
import os

import numpy as np
import pytest

from stagesep_core.cli import main

from adversarial_common import (  # noqa: F401 (fixtures: files, files2, files3)
    check_one_line, cli_subprocess, files, files2, files3, REQ, ROOT, RUN, SLOW, US)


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


#: Cases also run as a subprocess in the fast suite: one per command (run, sweep, montecarlo),
#: the console boundary; every case runs in-process above it, and CI runs them all.
QUICK = {9, 20, 24}


_IDS = [" ".join(a)[:60] for a, _ in SUBPROCESS_CASES]


@pytest.mark.parametrize("argv, fragment", SUBPROCESS_CASES, ids=_IDS)
def test_cli_refuses_bad_input_in_one_line(files, argv, fragment, capsys, monkeypatch):
    monkeypatch.chdir(files)
    rc = main(argv)
    out, err = capsys.readouterr()
    check_one_line(rc, err, fragment)
    assert out == "" and not (files / "m.csv").exists()


@pytest.mark.parametrize("argv, fragment", [
    pytest.param(a, f, marks=() if i in QUICK else SLOW) for i, (a, f) in enumerate(SUBPROCESS_CASES)],
    ids=_IDS)
def test_cli_subprocess_refuses_bad_input_in_one_line(files, argv, fragment):
    proc = cli_subprocess(argv, files)
    check_one_line(proc.returncode, proc.stderr, fragment)
    assert proc.stdout == "" and not (files / "m.csv").exists()


def test_unreadable_file_is_one_line(files):
    if os.geteuid() == 0:
        pytest.skip("root reads any file")
    proc = cli_subprocess(RUN + ["--vehicle", "unreadable.toml"], files)
    assert proc.returncode == 2 and "cannot be read" in proc.stderr


@pytest.mark.slow          # a subprocess: CI
def test_debug_shows_the_traceback(files):
    proc = cli_subprocess(RUN + ["--vehicle", "binary.toml", "--debug"], files)
    assert proc.returncode == 2 and "Traceback" in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith("stagesep: error: vehicle")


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


def test_vehicle_check_refuses_impossible_geometry(tmp_path, capsys):
    bad = tmp_path / "geom.toml"
    bad.write_text(US.replace("[lower]", "aft_end = 3.5\naft_radius = 0.8\n[lower]", 1)
                   .replace("[guide]", "forward_end = 18.0\nbore_radius = 0.6\n[guide]", 1))
    assert main(["vehicle", "--check", str(bad)]) == 2
    assert "upper.aft_radius = 0.8: must be < lower.bore_radius" in capsys.readouterr().err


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
                 "--tail-samples", "40", "--json", "--no-progress", "--workers", "1"]) == 1
    # 1: the fake Sobol design gives no output, and contributions never exits 0 with nothing
    mu = seen["mc"].column("mu")
    assert np.all((mu >= 0.45) & (mu <= 0.55)), mu          # sampled about the flag
    d = seen["sobol"]["conditions.mu"]
    assert (d.low, d.high) == pytest.approx((0.45, 0.55))   # the Sobol design too
    capsys.readouterr()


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


PROBE2_CLI_CASES = [
    # a unit of another quantity: the example is of the flag's own quantity (was "e.g. 0.3m")
    (["run", "--spin", "0.3m"], "--spin = '0.3m': unit 'm' not allowed; must be a number in the "
     "study's units (rad/s, US) or a number with one of the units rad/s, rev/s, rpm, deg/s (e.g. 4rev/s)"),
    (["run", "--dx0", "3m"], "(e.g. 20m/s)"),
    # silently run before: a tail of the worst 1 - 2 = -1
    (["contributions", "--probability", "2", "--samples", "8", "--tail-samples", "40"],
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
    check_one_line(rc, err, fragment)
    assert out == "" and (files3 / "ro.csv").read_text() == "kept\n"
    assert os.path.islink(files3 / "dangling.csv") and not (files3 / "nowhere").exists()


@pytest.mark.parametrize("argv, fragment", HARDENING_CLI_CASES, ids=[f[:40] for _, f in HARDENING_CLI_CASES])
def test_hardening_cli_refuses_in_one_line(files2, argv, fragment, capsys, monkeypatch):
    monkeypatch.chdir(files2)
    before = (files2 / "ok.toml").read_text()
    rc = main(argv)
    out, err = capsys.readouterr()
    check_one_line(rc, err, fragment)
    assert out == "" and not (files2 / "m.csv").exists() and (files2 / "ok.toml").read_text() == before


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


# ==========================================================================
# Issue 25 (hardening-3): the probe's cases at the command line, each failing before
# ==========================================================================
KESTREL_FILE = str(ROOT / "examples" / "kestrel.toml")


@pytest.mark.parametrize("flag, value, column, expected", [
    ("--dx0", "20ft/s", None, None),                    # "internal error: ValueError" before
    ("--u1", "7433ft/s", None, None),
    ("--q0", "0rad/s", None, None),
    ("--spin", "20rad/s:30rad/s:3", "spin_rad_s", [20.0, 25.0, 30.0]),   # "not a number" before
    ("--shoe-spacing", "1ft:2ft:3", "shoe_spacing_ft", [1.0, 1.5, 2.0]),
    ("--shoe-spacing", "2.5ft", "shoe_spacing_ft", [2.5]),
])
def test_sweep_flags_take_their_unit_in_every_form(tmp_path, capsys, flag, value, column, expected):
    out = tmp_path / "s.csv"
    rc = main(["sweep", flag, value, "--model", "corrected", "--out", str(out), "--no-progress",
               "--workers", "1"])
    err = capsys.readouterr().err
    assert rc == 0 and "error" not in err, err
    rows = list(csv.DictReader(out.open()))
    assert all(r["status"] == "ok" for r in rows)
    if column:
        assert [float(r[column]) for r in rows] == expected


def test_dx0_0_of_an_si_study_is_accepted_as_the_files_0(capsys):
    """Kestrel (SI, springs) has dx0 = 0 in its file; `--dx0 0` was refused as outside
    (0, 304.8] m/s while `--dx0 0ft/s` ran: the vehicle decides, for both."""
    assert main(["run", "--vehicle", KESTREL_FILE, "--dx0", "0", "--json"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert main(["run", "--vehicle", KESTREL_FILE, "--dx0", "0ft/s", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == plain
    assert main(["run", "--dx0", "0"]) == 2                 # Scanner: nothing else separates them
    assert "dx0 = 0.0: must be > 0 ft/s unless springs or thrust" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["contributions", "--samples", "8", "--tail-samples", "40"],    # exit 0, nothing printed
    ["sweep", "--spin", "20,30"],                                   # exit 0, every row invalid
    ["montecarlo", "--samples", "3", "--seed", "1", "--out", "m.csv"],
])
@pytest.mark.parametrize("model", ["longren", "corrected"])
def test_every_command_refuses_a_model_that_cannot_take_the_vehicle(tmp_path, capsys, monkeypatch,
                                                                     argv, model):
    monkeypatch.chdir(tmp_path)
    rc = main(argv + ["--vehicle", KESTREL_FILE, "--model", model, "--no-progress"])
    out, err = capsys.readouterr()
    check_one_line(rc, err, f"is modelled only by model='exact', not {model!r}")
    assert out == "" and not (tmp_path / "m.csv").exists()


def test_contributions_tail_is_never_the_whole_sample(capsys):
    """--tail-samples 19 printed "worst 19 of 19" with every shift 0."""
    rc = main(["contributions", "--samples", "8", "--tail-samples", "19", "--no-progress"])
    check_one_line(rc, capsys.readouterr().err, "--tail-samples = 19: must be a whole number >= 40")
