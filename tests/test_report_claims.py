"""Claims of the report that depend on the vehicle (issue 24, item 1): each sentence rendered
from a findings record where its claim holds and from one where it does not; no report build.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "reports"))
import summary  # noqa: E402

from stagesep_core.figures.claims import pointing_origin  # noqa: E402
from stagesep_core.studies.workbook import findings as F  # noqa: E402
from test_study_findings import records  # noqa: E402


def study_findings(**changes) -> F.Findings:
    """A whole study's findings (the records of test_study_findings), some replaced."""
    f = F.Findings(**{r.SECTION: r for r in records()})
    return dataclasses.replace(f, **changes)


def test_design_model_warns_of_the_printed_equations_only_where_they_ran():
    assert "never with the printed Eqs. (39)-(51)" in summary.claim_design_model(True)
    alone = summary.claim_design_model(False)
    assert "printed" not in alone and "one model of this study" in alone


def test_corrected_reproduces_exact_only_where_it_agrees():
    assert summary.claim_corrected(0.012).startswith("**`corrected` reproduces `exact`**")
    off = summary.claim_corrected(12.0)
    assert "reproduces" not in off and "departs from `exact`" in off and "12 %" in off


@pytest.mark.parametrize("roll, whole", [(358.8, True), (376.5, True), (250.0, False),
                                         (470.0, False)])
def test_a_whole_turn_is_best_only_where_the_best_spacing_rolls_one(roll, whole):
    best = F.BestSpot(spacing=4.129, roll=roll, rate=1.56, boundary=False)
    text = summary.claim_best_spacing(best, "ft")
    assert ("about a whole turn" in text) is whole
    assert "4.129 ft" in text and (whole or f"{roll:.0f} deg" in text)


def test_fix_the_rail_length_only_where_the_data_lack_it():
    assert summary.claim_rail_length(True) == "Fix the rail length in the design data."
    assert summary.claim_rail_length(False) == ""


def _advice(f):
    return " ".join(summary.advice(summary.facts(f), f, short=True))


def test_advice_of_a_vehicle_file_with_one_model():
    # the records' physics chapter ran exact only and is not the paper's Scanner
    text = _advice(study_findings())
    assert "printed Eqs." not in text and "rail length" not in text
    assert "Under spin and separation-velocity scatter (the tuning Monte Carlo" in text


def test_advice_of_the_papers_scanner():
    f = study_findings()
    hl = f.physics.headline["exact"]
    physics = dataclasses.replace(
        f.physics, headline={"longren": hl, "exact": hl},
        paper={"exact": [F.PaperCheck(key="k", model=1.0, within=False)]})
    robust = dataclasses.replace(f.robust, scatter="scatter of spin, spring forces")
    text = _advice(dataclasses.replace(f, physics=physics, robust=robust))
    assert "never with the printed Eqs. (39)-(51)" in text
    assert "Fix the rail length in the design data." in text
    assert "Under scatter of spin, spring forces (the tuning" in text


def test_pointing_origin_says_which_part_is_larger():
    assert pointing_origin([7.97, 6.0], [5.86, 5.9]) == "Much of it is inherited"
    assert pointing_origin([1.2], [2.9]).startswith("Most of it comes from the separation")
    assert pointing_origin([7.0, 1.0], [5.0, 2.0]) == "Part of it is inherited"


def test_the_appendix_shows_what_a_none_resolved_to():
    import report_merge

    from stagesep_core.studies.workbook.study import load_study

    scanner = load_study(None)
    kestrel = load_study("examples/kestrel.toml")
    show = report_merge.shown_value
    assert show("vehicle", "None", scanner) == "`None` (Scanner)"
    assert show("units", "None", kestrel) == "`None` (SI)"
    assert show("spin", "None", kestrel) == "`None` (25 rad/s)"
    assert show("shoe_spacing", "None", kestrel) == "`None` (0.3 m)"
    assert show("mu", "None", kestrel) == "`None` (0.15)"               # a ratio: no unit
    assert show("q0", "None", scanner) == "`None` (each case's own)"    # Eq. (63)'s three
    assert show("requirements", "None", kestrel) == "`None` (kestrel-requirements.toml)"
    assert show("spin", "25.0", scanner) == "`25.0`"                    # given: as given
