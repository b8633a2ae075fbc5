"""stagesep_core.studies.workbook.findings: the typed records the notebooks fill and the
report reads; a missing, misspelled or mistyped finding fails naming it (issue 21, item 7)."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from stagesep_core.inputs.outputs import HEADLINE_KEYS
from stagesep_core.studies.workbook import findings as F


def headline(**changes):
    h = {k: 1.0 for k in HEADLINE_KEYS}
    h.update(model="exact", status="ok", vehicle="V")
    h.update(changes)
    return h


def records():
    """One record of every section (plain values, as a notebook fills them)."""
    spot = dict(spacing=1.0, roll=300.0, rate=7.5)
    return [
        F.Phase1(model="exact", compare_model="", first="case 1",
                 rows={"case 1|exact": F.Phase1Row(dx_loss_pct=float("nan"), bound_ratio=0.7,
                                                   t_front=0.27)}),
        F.Phase2(headline={"exact": {"case 1": headline()}}, first="case 1"),
        F.Sensitivity(model="exact", length_unit="ft", spin=30.0, nominal=F.Spot(**spot),
                      best=F.BestSpot(**spot, boundary=False),
                      worst=[F.WorstSpin(spin=25.0, rate=9.0), F.WorstSpin(spin=35.0, rate=8.0)],
                      spin_range=[20.0, 40.0], circle=None,
                      rail=F.RailScan(travel=[0.2, 3.0], rate_min=1.0, rate_max=9.0)),
        F.Physics(first="case 1", speed_unit="ft/s", headline={"exact": headline()}, paper=None,
                  u1={"exact": F.U1Scan(u1=[0.0, 100.0], rate=[7.0, 7.0], angle=[1.0, None])},
                  u1_nominal=100.0, drift=F.Drift(energy=1e-9, momentum=1e-10), fit={},
                  default_travel_ft=2.65),
        F.Robust(best_spacing=1.2, length_unit="m", boundary=True, rate_bound_best=1.0,
                 rate_bound_nominal=2.0, angle_bound_best=0.5, angle_bound_nominal=0.6,
                 scatter="spin and separation-velocity scatter"),
    ]


@pytest.mark.parametrize("record", records(), ids=lambda r: r.SECTION)
def test_round_trip_through_json(record):
    doc = json.loads(json.dumps(F.to_json(record), allow_nan=False))   # no NaN on the wire
    back = F.from_json(doc["section"], doc["data"])
    assert type(back) is type(record) and doc["section"] == record.SECTION
    if isinstance(record, F.Phase1):        # NaN (released from rest) travels as None
        assert back.rows["case 1|exact"].dx_loss_pct is None
        assert math.isnan(record.rows["case 1|exact"].dx_loss_pct)
        assert back.row("case 1", "exact").t_front == 0.27 and back.row("case 1", "x") is None
    else:
        assert back == record


def test_load_reads_by_attribute_and_needs_every_chapter():
    docs = {F.to_json(r)["section"]: F.to_json(r)["data"] for r in records()}
    f = F.load(docs)
    assert f.sensitivity.best.spacing == 1.0 and f.robust.boundary is True and f.margins is None
    with pytest.raises(F.FindingsError, match=r"missing from the notebooks: \['physics'\]"):
        F.load({k: v for k, v in docs.items() if k != "physics"})
    with pytest.raises(F.FindingsError, match="section 'trajectory': unknown"):
        F.load(dict(docs, trajectory={}))


def _sensitivity_doc():
    return F.to_json(records()[2])["data"]


def test_a_missing_finding_is_named():
    doc = _sensitivity_doc()
    del doc["best"]["boundary"]
    with pytest.raises(F.FindingsError, match=r"sensitivity\.best\.boundary: missing"):
        F.from_json("sensitivity", doc)


def test_a_misspelled_finding_is_named():
    doc = _sensitivity_doc()
    doc["rail"]["rate_mx"] = doc["rail"].pop("rate_max")
    with pytest.raises(F.FindingsError, match=r"sensitivity\.rail\.rate_mx: not a field"):
        F.from_json("sensitivity", doc)
    with pytest.raises(TypeError, match="spacng"):            # where a notebook writes it
        F.Spot(spacng=1.0, roll=0.0, rate=0.0)


def test_a_mistyped_finding_is_named():
    doc = _sensitivity_doc()
    doc["worst"][1]["rate"] = "8.0"
    with pytest.raises(F.FindingsError, match=r"sensitivity\.worst\[1\]\.rate: '8\.0' is not"):
        F.from_json("sensitivity", doc)
    doc = _sensitivity_doc()
    doc["best"]["boundary"] = 1.0                               # a number is not a yes/no
    with pytest.raises(F.FindingsError, match=r"best\.boundary"):
        F.from_json("sensitivity", doc)


def test_a_headline_without_a_key_is_named():
    doc = F.to_json(records()[1])["data"]
    key = HEADLINE_KEYS[3]
    del doc["headline"]["exact"]["case 1"][key]
    with pytest.raises(F.FindingsError, match=rf"headline\['exact'\]\['case 1'\]: missing "
                                              rf"headline key {key}"):
        F.from_json("phase2", doc)


def test_numpy_values_go_plain():
    np = pytest.importorskip("numpy")
    r = dataclasses.replace(records()[2], spin=np.float64(30.0),
                            best=F.BestSpot(spacing=1.0, roll=1.0, rate=np.float64(np.nan),
                                            boundary=np.bool_(True)))
    data = F.to_json(r)["data"]
    assert type(data["spin"]) is float and data["best"]["rate"] is None
    assert data["best"]["boundary"] is True


def test_only_records_are_written():
    with pytest.raises(F.FindingsError, match="not a findings record: dict"):
        F.to_json({"section": "phase1"})
