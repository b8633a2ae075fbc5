"""Sweeps: list/range parsing, grid shape and order, executors, CSV, CLI."""

from __future__ import annotations

import csv
import io
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

from stagesep_core import engine as batch, scanner, simulate
from stagesep_core.runs import runner as runs
from stagesep_core.cli import main
from stagesep_core.runs.result import HEADLINE_KEYS
from stagesep_core.studies.sweeps import INPUT_COLUMNS, parse_values, sweep
from stagesep_core.inputs.vehicle import InputError


# --------------------------------------------------------------- parsing
def test_parse_lists_and_ranges():
    np.testing.assert_array_equal(parse_values("--spin", "29.8"), [29.8])
    np.testing.assert_array_equal(parse_values("--shoe-spacing", "2.541,5.082"), [2.541, 5.082])
    np.testing.assert_allclose(parse_values("--spin", "20:40:5"), [20, 25, 30, 35, 40])
    np.testing.assert_allclose(parse_values("--mu", "0.2:0:3"), [0.2, 0.1, 0.0])  # descending
    np.testing.assert_array_equal(parse_values("--case", "1:3:3", whole=True), [1, 2, 3])
    np.testing.assert_array_equal(parse_values("--case", "3,1", whole=True), [3, 1])
    np.testing.assert_array_equal(parse_values("--spin", [20, 30.5]), [20.0, 30.5])
    assert parse_values("--spin", " 20 : 40 : 3 ").tolist() == [20.0, 30.0, 40.0]


@pytest.mark.parametrize("flag, text, whole, words", [
    ("--spin", "20:40:1", False, ["N", ">= 2"]),
    ("--spin", "20:40:2.5", False, ["N", "whole"]),
    ("--spin", "20:40", False, ["START:STOP:N"]),
    ("--spin", "20:40:3:4", False, ["START:STOP:N"]),
    ("--spin", "20:20:3", False, ["differ"]),
    ("--spin", "a,b", False, ["comma list", "START:STOP:N"]),
    ("--spin", "1,,2", False, ["empty"]),
    ("--spin", "1,2:3:4", False, ["mixes"]),
    ("--spin", "", False, ["START:STOP:N"]),
    ("--mu", "nan", False, ["finite"]),
    ("--case", "1.5", True, ["whole"]),
    ("--case", "1:2:3", True, ["whole"]),
])
def test_bad_values_name_flag_value_and_allowed(flag, text, whole, words):
    with pytest.raises(InputError) as info:
        parse_values(flag, text, whole=whole)
    msg = str(info.value)
    assert msg.startswith(f"{flag} = {text!r}"), msg
    for w in words:
        assert w in msg, msg


def test_bad_grid_value_names_the_flag():
    with pytest.raises(InputError, match=r"^--spin = -1\.0: must be > 0"):
        sweep(spin=[20.0, -1.0])
    with pytest.raises(InputError, match=r"^--case = 4"):
        sweep(case="1,4")
    with pytest.raises(InputError, match="--mu"):
        sweep(mu="0:3:4")                    # mu > 2 not allowed
    with pytest.raises(InputError, match="--model"):
        sweep(model="nonesuch")


# --------------------------------------------------------------- grid
@pytest.fixture(scope="module")
def small_sweep():
    return sweep(case="1,3", spin="20:40:3", shoe_spacing=[2.541, 5.082], progress=False)


def test_grid_shape_and_order(small_sweep):
    res = small_sweep
    assert res.shape == (2, 3, 2, 1, 1)
    assert res.dims == ("case", "spin", "shoe_spacing")
    assert len(res) == 12
    assert res.columns[:5] == INPUT_COLUMNS and res.columns[5:] == tuple(HEADLINE_KEYS)
    # C order: the last swept axis varies fastest
    case, spin, spacing = (res.column(k) for k in ("case", "spin_rad_s", "shoe_spacing_ft"))
    assert case.tolist() == [1] * 6 + [3] * 6
    assert spin.tolist() == [20, 20, 30, 30, 40, 40] * 2
    assert spacing.tolist() == [2.541, 5.082] * 6
    assert np.all(res.column("phase1_travel_ft") == scanner(1).guide.phase1_travel)
    g = res.grid("t_rear_release_s")
    assert g.shape == (2, 3, 2)
    assert res.grid("t_rear_release_s", squeeze=False).shape == (2, 3, 2, 1, 1)
    assert res.grid("spin_rad_s")[1, 2, 0] == 40.0
    # each grid point is the batch result of its own vehicle
    i = 1 * 6 + 2 * 2 + 1
    own = batch.simulate_batch([scanner(3, spin=40.0, shoe_spacing=5.082)]).data[0]
    np.testing.assert_array_equal(res.data[i, 5:], own)
    assert g[1, 2, 1] == own[HEADLINE_KEYS.index("t_rear_release_s")]


def test_sweep_agrees_with_one_case_path(small_sweep):
    res = small_sweep
    for i in (0, 5, 11):
        c, spin, spacing = res.data[i, 0], res.data[i, 1], res.data[i, 2]
        ref = simulate(scanner(int(c), spin=spin, shoe_spacing=spacing), model="exact").summary()
        for j, key in enumerate(HEADLINE_KEYS):
            assert res.data[i, 5 + j] == pytest.approx(ref[key], rel=1e-3, nan_ok=True), key


def test_fixed_overrides_and_phase_deg():
    a = sweep(spin=[25.0], q0=0.01, r0=0.05, dx0=15.0, progress=False)
    ref = batch.simulate_batch([scanner(1, spin=25.0, q0=0.01, r0=0.05, dx0=15.0)]).data[0]
    np.testing.assert_array_equal(a.data[0, 5:], ref)
    b = sweep(phase_deg=90.0, mu="0.05,0.1", progress=False)
    assert np.isnan(b.column("case")).all()
    ref = batch.simulate_batch([scanner(None, phase_deg=90.0, mu=0.1)]).data[0]
    np.testing.assert_array_equal(b.data[1, 5:], ref)
    with pytest.raises(InputError, match="--case"):
        sweep(case=2, phase_deg=90.0)


def test_other_models_go_case_by_case():
    res = sweep(model="longren", spin="25,30", progress=False)
    assert res.model == "longren"
    for i, s in enumerate((25.0, 30.0)):
        ref = simulate(scanner(1, spin=s), model="longren", free_flight_time=0.0).summary()
        np.testing.assert_allclose(res.data[i, 5:], [ref[k] for k in HEADLINE_KEYS], rtol=0)


def test_stalled_cases_have_a_status():
    res = sweep(mu="0.1,2.0", progress=False)
    assert res.status.tolist() == [0, 3]
    assert np.isnan(res.data[1, 5:]).all() and not np.isnan(res.data[1, :5]).any()
    text = io.StringIO()
    res.to_csv(text)
    rows = list(csv.DictReader(io.StringIO(text.getvalue())))
    assert rows[0]["status"] == "ok" and "stalled" in rows[1]["status"]
    assert rows[1]["t_rear_release_s"] == ""


# --------------------------------------------------------------- executors
def _grid(**kw):
    kw.setdefault("progress", False)
    return sweep(spin="20:40:7", shoe_spacing="2:6:3", **kw)


@pytest.fixture(scope="module")
def serial_grid():
    return _grid()


def test_thread_pool_executor(serial_grid):
    with ThreadPoolExecutor(2) as ex:
        res = _grid(executor=ex, chunk_size=4)
    np.testing.assert_array_equal(res.data, serial_grid.data)
    np.testing.assert_array_equal(res.status, serial_grid.status)


def test_process_pool_executor(serial_grid):
    with ProcessPoolExecutor(2) as ex:
        res = _grid(executor=ex, chunk_size=5)
    np.testing.assert_array_equal(res.data, serial_grid.data)


def test_chunk_size_does_not_matter(serial_grid):
    for size in (1, 3, 1000):
        np.testing.assert_array_equal(_grid(chunk_size=size).data, serial_grid.data)
    with pytest.raises(InputError, match="chunk_size"):
        _grid(chunk_size=0)


def test_dask_local_cluster(serial_grid):
    distributed = pytest.importorskip("distributed")
    # Two workers as threads of this process (processes=False): the
    # scheduler/submit/gather path of any cluster; worker processes cost ~5 s
    # of start-up more (benchmarks/bench_sweeps.py runs those).
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        res = _grid(executor=client.get_executor(), chunk_size=6)
        np.testing.assert_array_equal(res.data, serial_grid.data)
        res2 = _grid(executor=client, chunk_size=11)       # a Client is accepted too
        np.testing.assert_array_equal(res2.data, serial_grid.data)
        assert len(client.scheduler_info()["workers"]) == 2


def test_progress_bar_only_for_long_runs(capsys, monkeypatch):
    _grid(progress=True)
    assert capsys.readouterr().err == ""           # fast: no bar at all
    monkeypatch.setattr(runs, "PROGRESS_DELAY_S", 0.0)     # runs: executors, chunks, progress
    _grid(progress=True, chunk_size=7)
    assert "case" in capsys.readouterr().err       # a bar, on stderr
    _grid(progress=False)
    assert capsys.readouterr().err == ""


# --------------------------------------------------------------- CSV and CLI
def test_to_csv_columns_and_rows(tmp_path, small_sweep):
    path = tmp_path / "map.csv"
    small_sweep.to_csv(path)
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[:6] == ["case", "spin_rad_s", "shoe_spacing_ft", "phase1_travel_ft", "mu", "model"]
    assert header[6:-1] == list(HEADLINE_KEYS) and header[-1] == "status"
    assert len(rows) == 1 + len(small_sweep)
    assert rows[1][0] == "1" and rows[1][5] == "exact"
    assert float(rows[-1][6 + HEADLINE_KEYS.index("t_rear_release_s")]) == pytest.approx(
        small_sweep.column("t_rear_release_s")[-1], rel=1e-11)


def test_cli_sweep(tmp_path, capsys):
    out = tmp_path / "s.csv"
    rc = main(["sweep", "--spin", "20,30", "--shoe-spacing", "2.541:5.082:3", "--mu", "0.1",
               "--out", str(out), "--no-progress", "--workers", "1"])
    assert rc == 0
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 6
    assert [r["spin_rad_s"] for r in rows] == ["20", "20", "20", "30", "30", "30"]
    assert rows[0]["model"] == "exact"              # the sweep's default model
    assert "6 cases" in capsys.readouterr().err
    # stdout when no --out; threads by default give the same numbers
    rc = main(["sweep", "--spin", "20,30", "--shoe-spacing", "2.541:5.082:3", "--no-progress"])
    text = capsys.readouterr().out
    assert rc == 0 and list(csv.DictReader(io.StringIO(text))) == rows


@pytest.mark.parametrize("argv, words", [
    (["sweep", "--spin", "20:40:1"], ["--spin", "'20:40:1'", ">= 2"]),
    (["sweep", "--q0", "0.1,0.2"], ["--q0", "one number"]),
    (["sweep", "--case", "0,1"], ["--case", "1, 2 or 3"]),
    (["sweep", "--shoe-spacing", "1:x:3"], ["--shoe-spacing", "1:x:3"]),
    (["sweep", "--model", "nonesuch"], ["--model", "nonesuch"]),
])
def test_cli_sweep_errors(argv, words, capsys):
    assert main(argv + ["--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("stagesep: error:") and err.count("\n") == 1
    for w in words:
        assert w in err, err
