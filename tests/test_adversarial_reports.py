"""Adversarial inputs of the notebooks and the report builder (run_notebook.py,
build_report.py, report_safety.py)."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import subprocess
import sys

import pytest


from adversarial_common import DATA, KESTREL, ROOT, SLOW, US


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


def test_report_builder_refuses_an_empty_vehicle(capsys):
    import build_report

    with pytest.raises(SystemExit) as info:
        build_report.main(["--vehicle", "", "--no-pdf"])
    err = capsys.readouterr().err.strip().splitlines()
    assert info.value.code == 2 and err == ["error: --vehicle = '': must be a file name (got an empty string)"]
