"""The dispersion-slot table (issue 13 item 5) and a vehicle file's own [dispersions]
(issue 15 item 4)."""

import csv
import operator
from pathlib import Path

import numpy as np
import pytest

from stagesep_core import contributions, parameters, plots_margins
from stagesep_core import dispersions as disp
from stagesep_core import montecarlo as mc
from stagesep_core.cli import main
from stagesep_core.models.params import PARAM_NAMES, params_from_vehicle
from stagesep_core.inputs.vehicle import InputError, scanner
from stagesep_core.inputs.vehicle_io import check_file, load_vehicle, template

#: The slot order that fixes every sample's draws (append-only: a new slot goes last).
FROZEN_SLOTS = (
    "upper.mass", "upper.ixx", "upper.iyy",
    "lower.mass", "lower.ixx", "lower.iyy", "lower.ixz", "lower.ixz_direction_deg",
    "guide.l1", "guide.shoe_spacing", "guide.l30", "guide.phase1_travel",
    "conditions.spin", "conditions.dx0", "conditions.mu", "conditions.u1",
    "rates.phase_deg", "rates.radius", "rates.center_q", "rates.center_r",
    "upper.cg_offset_y", "upper.cg_offset_z", "lower.cg_offset_y", "lower.cg_offset_z",
    "upper.ixy", "upper.ixz", "upper.iyz", "lower.ixy_body", "lower.ixz_body",
)


# --------------------------------------------------------------------------
# One table, everything derived
# --------------------------------------------------------------------------
def test_slot_order_is_append_only():
    variates = sorted(r.variate for r in disp.SLOT_TABLE if r.slot)
    assert variates == list(range(len(variates)))          # one variate per slot, no gap
    assert all((r.slot is None) == (r.variate is None) for r in disp.SLOT_TABLE)
    assert disp.SLOTS[:len(FROZEN_SLOTS)] == FROZEN_SLOTS


def test_derived_lists_agree_with_the_table():
    table = disp.SLOT_TABLE
    columns = [r.column for r in table]
    assert len(set(columns)) == len(columns)
    assert mc.INPUT_COLUMNS == ("sample", *columns)
    assert mc.SLOTS is disp.SLOTS
    assert set(disp.SLOTS) == {r.slot for r in table if r.slot}
    assert disp.VECTOR_SLOTS == ("lower.ixy_body", "lower.ixz_body")
    assert disp.EXACT_ONLY_SLOTS == tuple(s for s in disp.SLOTS if disp.slot_row(s).exact_only)
    assert set(disp.EXACT_ONLY_SLOTS) == {"upper.cg_offset_y", "upper.cg_offset_z",
                                          "lower.cg_offset_y", "lower.cg_offset_z",
                                          "upper.ixy", "upper.ixz", "upper.iyz"}
    assert plots_margins.INPUT_LABELS == {r.column: r.label for r in table}
    assert contributions.DERIVED_INPUT_COLUMNS == (
        "sample", *(r.column for r in table if not r.regressor))
    from stagesep_core.studies.sampling.validity import COLUMN_PARAM

    assert COLUMN_PARAM == {r.column: r.check for r in table if r.check}


def test_rows_name_real_things():
    v = scanner(1)
    registry = set(parameters.names())
    for r in disp.SLOT_TABLE:
        assert r.models in ("all", "exact", "reduced"), r
        assert r.kernel is None or r.kernel in PARAM_NAMES, r
        assert r.check is None or r.check in registry, r
        if r.slot and r.nominal:                  # its nominal is that vehicle attribute
            assert r.slot in registry, r
            operator.attrgetter(r.slot)(v)
    for model in ("exact", "corrected"):         # each kernel parameter read from one column
        kernels = [r.kernel for r in disp.SLOT_TABLE if r.kernel and r.models in (
            "all", "exact" if model == "exact" else "reduced")]
        assert len(kernels) == len(set(kernels)) == len(mc.kernel_columns(model))


@pytest.mark.parametrize("model", ["exact", "corrected"])
def test_sample_vehicle_is_the_packed_parameters(model):
    """The two paths out of a sample row (the kernel array for the batch engine, the
    vehicle for the case-by-case path) agree slot by slot."""
    template_v = scanner(1)
    if model == "exact":                         # a given I_zz scales with the sampled I_yy
        template_v = template_v.replace(upper_izz=196.0, lower_izz=1350.0)
    d = mc.default_dispersions(model, template_v)
    X = mc.sample_inputs(5, 0, 12, d, template_v)
    status, _ = mc.validity(X, template_v)
    P = mc.kernel_params(X, template_v, model)
    checked = 0
    for i in np.flatnonzero(status == 0):
        v = mc.sample_vehicle(X[i], template_v, model)
        np.testing.assert_array_equal(params_from_vehicle(v), P[:, i])
        checked += 1
    assert checked >= 10


# --------------------------------------------------------------------------
# A vehicle file's own [dispersions]
# --------------------------------------------------------------------------
def _vehicle_file(tmp_path, extra="", units="US", stem="v"):
    path = tmp_path / f"{stem}.toml"
    path.write_text(template(units) + "\n" + extra, encoding="utf-8")
    return path


OWN = """
[dispersions.conditions]
spin = { dist = "fixed", value = 31.0 }
mu = { dist = "uniform", low = 0.0, high = 0.2 }
"""


def test_vehicle_file_may_carry_dispersions(tmp_path):
    path = _vehicle_file(tmp_path, OWN)
    assert load_vehicle(path) == load_vehicle(_vehicle_file(tmp_path, stem="plain"))
    assert check_file(path) == []
    d = disp.vehicle_dispersions(None, path)
    assert d == {"conditions.spin": disp.Dispersion("conditions.spin", "fixed", value=31.0),
                 "conditions.mu": disp.Dispersion("conditions.mu", "uniform", low=0.0, high=0.2)}


def test_precedence(tmp_path):
    path = _vehicle_file(tmp_path, OWN)
    beside = tmp_path / "v-dispersions.toml"
    beside.write_text('[conditions]\nspin = { dist = "fixed", value = 28.0 }\n')
    given = tmp_path / "given.toml"
    given.write_text('[conditions]\nspin = { dist = "fixed", value = 25.0 }\n')
    value = (lambda d: d["conditions.spin"].value)
    assert value(disp.vehicle_dispersions(given, path)) == 25.0       # --dispersions first
    assert value(disp.vehicle_dispersions(None, path)) == 31.0        # then the file's own
    plain = _vehicle_file(tmp_path, stem="w")
    (tmp_path / "w-dispersions.toml").write_text(beside.read_text())
    assert value(disp.vehicle_dispersions(None, plain)) == 28.0       # then the file beside
    assert disp.vehicle_dispersions(None, _vehicle_file(tmp_path, stem="x")) is None
    assert disp.vehicle_dispersions(None, None) is None                # the defaults


def test_si_vehicle_file_dispersions_are_in_si(tmp_path):
    path = _vehicle_file(tmp_path, units="SI", extra="""
[dispersions.upper]
mass = { dist = "normal", mean = 400.0, sigma = 4.0, low = 380.0 }
ixx = { dist = "normal", sigma_pct = 3.0 }
[dispersions.guide]
l1 = { dist = "fixed", value = 0.9144 }
[dispersions.rates]
phase_deg = { dist = "uniform", low = 0.0, high = 360.0 }
""")
    d = disp.vehicle_dispersions(None, path)
    kg = parameters.SLUG_KG
    assert d["upper.mass"] == disp.Dispersion("upper.mass", "normal", mean=400.0 / kg,
                                              sigma=4.0 / kg, low=380.0 / kg)
    assert d["upper.ixx"].sigma_pct == 3.0                              # a percentage: as is
    assert d["guide.l1"].value == pytest.approx(3.0, rel=1e-15)         # 0.9144 m = 3 ft
    assert (d["rates.phase_deg"].low, d["rates.phase_deg"].high) == (0.0, 360.0)


@pytest.mark.parametrize("extra, bad", [
    ("[dispersions.conditions]\nspinn = { dist = \"fixed\", value = 1.0 }\n", "spinn"),
    ("[dispersions.engine]\nspin = { dist = \"fixed\", value = 1.0 }\n", "engine"),
    ("dispersions = 3\n", "[dispersions]"),
])
def test_bad_dispersions_table_is_named(tmp_path, extra, bad):
    text = template("US")
    path = tmp_path / "bad.toml"
    # a top-level key must come before the first table
    path.write_text(extra + text if extra.startswith("dispersions =") else text + extra)
    with pytest.raises(InputError) as exc:
        disp.vehicle_dispersions(None, path)
    assert bad in str(exc.value) and "[dispersions]" in str(exc.value)


def test_montecarlo_cli_uses_the_vehicle_files_dispersions(tmp_path):
    path = _vehicle_file(tmp_path, OWN)
    out = tmp_path / "mc.csv"
    assert main(["montecarlo", "--vehicle", str(path), "--samples", "3", "--seed", "1",
                 "--model", "corrected", "--out", str(out), "--no-progress"]) == 0
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(row for row in fh if not row.startswith("#")))
    assert [float(r["spin_rad_s"]) for r in rows] == [31.0] * 3
    assert all(0.0 <= float(r["mu"]) <= 0.2 for r in rows)
    # only the file's two dispersions: the masses stay at the nominal
    assert {float(r["upper_mass_slug"]) for r in rows} == {load_vehicle(path).upper.mass}



@pytest.mark.parametrize("command", [
    ["check", "--requirements", str(Path(__file__).resolve().parent.parent / "examples"
                                    / "scanner-requirements.toml"), "--samples", "20"],
    ["montecarlo", "--samples", "2", "--seed", "0", "--out", "OUT"],
    ["contributions", "--samples", "8", "--tail-samples", "20"],
])
def test_every_command_reads_the_vehicle_files_dispersions(tmp_path, capsys, command):
    """check, montecarlo and contributions all read [dispersions] (a wrong key in it is
    refused, naming it, before any computation)."""
    path = _vehicle_file(tmp_path, "[dispersions.conditions]\nspinn = { dist = \"fixed\", "
                                   "value = 1.0 }\n")
    argv = [str(tmp_path / "o.csv") if a == "OUT" else a for a in command]
    assert main(argv + ["--vehicle", str(path), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "[dispersions]" in err and "spinn" in err
