"""The study of a non-Scanner vehicle in SI: examples/kestrel.toml.

Builds reports/kestrel-study.{html,pdf} (``make report VEHICLE=examples/kestrel.toml``
logic; notebooks reused from the build cache when unchanged) and checks that
the headline table of the report holds the numbers ``stagesep run --vehicle
FILE --json`` prints for the same file, converted to SI by stagesep_core.inputs.units
and printed with the report's formats; that the report is in SI and names the
vehicle; and that the Scanner-only parts say why they are absent.
"""

from __future__ import annotations

import html as _html
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from stagesep_core import HEADLINE_KEYS, plots, units

ROOT = Path(__file__).resolve().parent.parent
FILE = ROOT / "examples" / "kestrel.toml"
HTML = ROOT / "reports" / "kestrel-study.html"
PDF = ROOT / "reports" / "kestrel-study.pdf"


@pytest.fixture(scope="module")
def report():
    proc = subprocess.run([sys.executable, "reports/build_report.py", "--vehicle",
                           "examples/kestrel.toml"], cwd=ROOT, capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr and "KeyboardInterrupt" not in proc.stderr, proc.stderr
    return HTML.read_text(encoding="utf-8")


def _headline_table(page: str) -> dict:
    """{row label: [cells]} of the report's headline table."""
    i = page.index("Headline numbers of Kestrel")
    table = page[i:page.index("</table>", i)]
    rows = {}
    for tr in re.findall(r"<tr>(.*?)</tr>", table, re.S):
        cells = [_html.unescape(re.sub(r"<[^>]+>", "", c)).strip()
                 for c in re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", tr, re.S)]
        rows[cells[0]] = cells[1:]
    return rows


def _cli(model: str) -> dict:
    out = subprocess.run([sys.executable, "-m", "stagesep_core", "run", "--vehicle", str(FILE),
                          "--model", model, "--json"], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout
    return json.loads(out)


def test_report_numbers_equal_the_cli(report):
    rows = _headline_table(report)
    header = rows.pop("quantity")
    models = [h.split(", ")[-1] for h in header[1:]]
    # Kestrel has springs and a tail-off: the reduced models cannot carry them, and the
    # report says so instead of showing their columns
    assert models == ["exact"], header
    assert "The comparison with model longren is left out: Kestrel has a separation system" in \
        re.sub(r"\s+", " ", re.sub(r"<[^>]+>", "", report)), "the left-out comparison is not explained"
    sums = {model: _cli(model) for model in models}
    for j, model in enumerate(models):
        s = sums[model]
        for key in HEADLINE_KEYS:
            if all(sums[m][key] is None for m in models):
                assert not any(plots.HEADLINE_LABELS[key] in k for k in rows), key
                continue       # no model gives it (clearance without geometry): no row
            label = re.sub(r"\$[^$]*\$", "", plots.HEADLINE_LABELS[key]).strip()
            row = next(v for k, v in rows.items() if label in k)
            assert row[0] == units.headline_unit(key, "SI"), (key, row)
            want = plots.fmt(units.headline_value(key, s[key], "SI"), plots.HEADLINE_FORMATS[key])
            # (JSON null -> "--", as the report shows a number a model does not compute)
            assert row[1 + j] == want, f"{key} ({model}): report {row[1 + j]}, CLI {want}"


def test_report_is_the_vehicles_in_si(report):
    assert "Stage-separation dynamics of the Kestrel rocket" in report
    assert "examples/kestrel.toml" in report
    assert re.search(r"friction peak \(N\)", report)
    assert "spacing (m)" in report and "(m/s)" in report
    assert " lb" not in re.sub(r"<script.*?</script>", "", report, flags=re.S).split("Appendix")[0]


def test_scanner_only_parts_say_why_absent(report):
    # issue 17: the paper-only sections are left out of another vehicle's report, headings
    # and all; the vehicle chapter says which and why, in one sentence
    assert "are left out: the paper gives them for Scanner only" in report
    assert "The circle of initial rates" not in report
    assert "Scanner case 1" not in report
