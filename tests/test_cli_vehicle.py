"""``stagesep vehicle --template / --check``."""

import pytest

from stagesep_core import load_vehicle, scanner
from stagesep_core.cli import main
from stagesep_core.models.params import params_from_vehicle


@pytest.mark.parametrize("units", ["us", "si"])
def test_template_is_a_valid_scanner_file(units, tmp_path, capsys):
    out = tmp_path / f"t_{units}.toml"
    assert main(["vehicle", "--template", "--units", units, "--out", str(out)]) == 0
    text = out.read_text()
    assert text.count("#") > 20, "every key carries a comment"
    v = load_vehicle(out)
    ref = params_from_vehicle(scanner(1))
    assert params_from_vehicle(v) == pytest.approx(ref, rel=1e-9, nan_ok=True)
    assert main(["vehicle", "--check", str(out)]) == 0
    assert "ok" in capsys.readouterr().out


def test_check_lists_every_problem(tmp_path, capsys):
    good = tmp_path / "g.toml"
    main(["vehicle", "--template", "--units", "si", "--out", str(good)])
    bad = tmp_path / "b.toml"
    text = good.read_text()
    text = text.replace("mass = 416.3640508", "mass = -4", 1)
    text = text.replace("spin = 29.8 ", 'spin = "fast" ', 1)
    text = text.replace("l30 = ", "l31 = ", 1)
    bad.write_text(text)
    capsys.readouterr()
    assert main(["vehicle", "--check", str(bad)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert any("upper.mass = -4" in line and "kg" in line for line in err), err
    assert any("guide.l31" in line and "unknown field" in line for line in err), err
    assert any("guide.l30" in line and "required" in line for line in err), err
    assert any("conditions.spin = 'fast'" in line for line in err), err
    assert "4 problems" in err[-1]


def test_check_reports_cross_rules_and_unreadable_files(tmp_path, capsys):
    f = tmp_path / "x.toml"
    main(["vehicle", "--template", "--out", str(f)])
    f.write_text(f.read_text().replace("ixx = 9.22", "ixx = 500", 1))   # ixx > 2 iyy
    assert main(["vehicle", "--check", str(f)]) == 2
    assert "triangle" in capsys.readouterr().err
    assert main(["vehicle", "--check", str(tmp_path)]) == 2
    assert "directory" in capsys.readouterr().err


def test_units_follow_the_vehicle_file(tmp_path, capsys):
    """An SI vehicle file gets N, N m, m in the table and the CSV; --units us overrides."""
    import csv
    from pathlib import Path

    kestrel = Path(__file__).resolve().parent / "data" / "kestrel_dx0.toml"   # reduced models: no springs
    assert main(["run", "--vehicle", str(kestrel), "--model", "corrected"]) == 0
    si = capsys.readouterr().out
    assert "SI units" in si and " N m" in si and " lb" not in si
    assert main(["run", "--vehicle", str(kestrel), "--model", "corrected", "--units", "us"]) == 0
    us = capsys.readouterr().out
    assert "ft lb" in us

    def value(text, label):
        line = next(x for x in text.splitlines() if label in x)
        return float(next(w for w in reversed(line.split()) if w[0].isdigit()))

    ratio = value(si, "tip-off moment") / value(us, "tip-off moment")
    assert ratio == pytest.approx(4.4482216152605 * 0.3048, rel=1e-3)   # N m per ft lb
    out = tmp_path / "s.csv"
    assert main(["sweep", "--vehicle", str(kestrel), "--model", "corrected", "--spin", "20,25",
                 "--out", str(out), "--no-progress"]) == 0
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert "shoe_spacing_m" in rows[0] and "tipoff_moment_peak_N_m" in rows[0]
    assert float(rows[0]["shoe_spacing_m"]) == pytest.approx(0.30, rel=1e-12)
