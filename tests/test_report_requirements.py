"""Requirements through the report (issue 17, items 2-3): ``make report REQUIREMENTS=``,
``build_report.py --requirements``, and how the summary page explains a verdict."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "reports"))
import build_report  # noqa: E402
import summary  # noqa: E402


def test_make_report_passes_requirements():
    out = subprocess.run(["make", "-n", "report", "VEHICLE=examples/kestrel.toml",
                          "REQUIREMENTS=examples/kestrel-requirements.toml"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    # issue 25: the paths reach the builder as environment variables, double-quoted (data,
    # never shell words); their values, as one argument each: test_adversarial_reports.py
    assert ('build_report.py --vehicle "$STAGESEP_MAKE_VEHICLE" --requirements '
            '"$STAGESEP_MAKE_REQUIREMENTS"') in out


def test_missing_requirements_file_is_one_line(capsys):
    assert build_report.main(["--requirements", "nope.toml", "--no-pdf"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--requirements = 'nope.toml': file not found" in err[0]


MARGINS = {"verdict": "fail", "samples": 2000, "failed": 0, "probability": 0.99865,
           "confidence": 0.9, "model": "exact", "requirements": "r.toml", "illustrative": True,
           "pointing_nominal": None,
           "rows": [["rate", "≤ 15 deg/s", "7.57", "+7.43", "18.6", "-3.65", "FAIL"],
                    ["angle", "≤ 2 deg", "2.5", "-0.5", "3.1", "-1.1", "FAIL"],
                    ["moment", "≤ 800 ft lb", "350", "+450", "N too small (need ≥ 1705)", "--",
                     "UNDETERMINED"],
                    ["loss", "≤ 10 %", "3.25", "+6.75", "8.1", "+1.9", "PASS"]]}


def test_verdict_says_the_bound_decides_and_why_each_requirement_failed():
    text = summary.verdict_markdown({"margins": MARGINS})
    assert "the Monte Carlo of Section {sec:05}: exact model, 2000 samples" in text
    assert "passes only if its **bound**" in text and "99.865 %" in text
    tail = text.split("| loss |")[1]
    assert "Nominal inside the limit, bound outside it: *rate*." in tail     # the scatter
    assert "already misses: *angle* (2.5 against ≤ 2 deg)" in tail          # the nominal
    assert "Too few samples (2000) to show the bound: *moment*" in tail
    assert "*loss*" not in tail                                              # passed


def test_no_requirements_no_verdict_table():
    assert summary.verdict_markdown({}) == ""
