"""``--scheduler ADDRESS``: the CLI sends its chunks to a dask distributed cluster (here a
LocalCluster started by the test) and gets the same per-index samples and results."""

from __future__ import annotations

import json

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from stagesep_core.cli import main  # noqa: E402


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as c:
        yield c


def test_montecarlo_on_a_cluster_equals_local(cluster, tmp_path):
    base = ["montecarlo", "--model", "corrected", "--samples", "40", "--seed", "3",
            "--chunk-size", "7", "--no-progress"]
    assert main(base + ["--out", str(tmp_path / "a.csv"), "--scheduler",
                        cluster.scheduler_address]) == 0
    assert main(base + ["--out", str(tmp_path / "b.csv"), "--workers", "1"]) == 0
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()


def test_check_and_sweep_on_a_cluster(cluster, capsys, tmp_path):
    req = tmp_path / "r.toml"
    req.write_text("[limits]\nupper_lateral_rate_at_rear_release_deg_s = { max = 30.0 }\n"
                   "[statistics]\nprobability = 0.99\nconfidence = 0.9\n")
    args = ["check", "--requirements", str(req), "--model", "corrected", "--samples", "auto",
            "--max-samples", "2000", "--json", "--no-progress"]
    assert main(args + ["--scheduler", cluster.scheduler_address]) == 0
    remote = json.loads(capsys.readouterr().out)
    assert main(args + ["--workers", "1"]) == 0
    local = json.loads(capsys.readouterr().out)
    assert remote["rows"] == local["rows"] and remote["sequential"] == local["sequential"]
    sw = ["sweep", "--model", "corrected", "--spin", "25:35:5", "--no-progress"]
    assert main(sw + ["--out", str(tmp_path / "s1.csv"), "--scheduler", cluster.scheduler_address]) == 0
    assert main(sw + ["--out", str(tmp_path / "s2.csv"), "--workers", "1"]) == 0
    assert (tmp_path / "s1.csv").read_text() == (tmp_path / "s2.csv").read_text()


def test_no_scheduler_there_is_bad_input(capsys, tmp_path, monkeypatch):
    from stagesep_core.cli import common

    monkeypatch.setattr(common, "SCHEDULER_TIMEOUT_S", 1)     # nothing listens there: no need to wait 10 s
    rc = main(["montecarlo", "--model", "corrected", "--samples", "5", "--seed", "1", "--out",
               str(tmp_path / "x.csv"), "--scheduler", "tcp://127.0.0.1:9", "--no-progress"])
    assert rc == 2 and "--scheduler" in capsys.readouterr().err
