"""Adversarial files: vehicle, dispersion and output files (atomic writes, full disks,
symlinks, the study's units in every message about a file)."""

from __future__ import annotations

import csv
import os
import re
import subprocess
import sys

import pytest

from stagesep_core import montecarlo as mc
from stagesep_core.atomicio import OutputError, atomic_open, check_distinct
from stagesep_core.cli import main
from stagesep_core.inputs.vehicle import InputError
from stagesep_core.inputs.vehicle_io import load_vehicle, vehicle_from_dict
from stagesep_core.inputs.plausibility import PlausibilityWarning, plausibility_problems
from stagesep_core.inputs.textsafe import html_text, latex_text, markdown_text, terminal_text

from adversarial_common import (  # noqa: F401 (fixtures: files, files2, warm_engine)
    check_one_line, cli_subprocess, DATA, files, files2, KESTREL_DX0, ROOT, RUN, V,
    warm_engine)


@pytest.mark.slow          # a subprocess: CI
def test_full_disk_is_one_line_and_no_file(files, warm_engine):
    # warm_engine: in a fresh checkout the subprocess would otherwise compile the batch engine
    # (a minute or more beside a busy xdist worker) inside this test's 120 s
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    proc = cli_subprocess(["sweep", "--spin", "20,30", "--out", "/dev/full", "--no-progress"], files)
    assert proc.returncode == 1 and proc.stderr.strip() == \
        "stagesep: error: cannot write /dev/full: No space left on device"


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


@pytest.mark.parametrize("name", ["binary.toml", "latin1.toml", "adir.toml", "deep.toml",
                                  "guide5.toml", "negmass.toml", "missing.toml"])
def test_api_bad_vehicle_files_raise_one_input_error(files, name):
    with pytest.raises(InputError) as info:
        load_vehicle(files / name)
    assert len(str(info.value).splitlines()) == 1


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
    check_one_line(2, capsys.readouterr().err, f"--dispersions = '{f}': gives conditions.dx0.low "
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
