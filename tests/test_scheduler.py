"""``--scheduler ADDRESS``: the CLI sends its chunks to a dask distributed cluster (here a
LocalCluster started by the test) and gets the same per-index samples and results."""

from __future__ import annotations

import json
import time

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


# --- issue 25 (hardening-3): malformed addresses, and peers that are not dask
@pytest.mark.parametrize("address, fragment", [
    ("nonsense", "needs a port in [1, 65535]"),                 # "internal error: ValueError" before
    ("http://127.0.0.1:8786", "scheme 'http' not supported"),
    ("inproc://x", "is not an in-process address"),
    ("ucx://127.0.0.1:8786", "scheme 'ucx' not supported"),
    ("tls://127.0.0.1:8786", "scheme 'tls' not supported"),
    ("tcp://127.0.0.1:99999", "needs a port in [1, 65535]"),
])
def test_a_malformed_scheduler_address_is_bad_input(capsys, tmp_path, address, fragment):
    rc = main(["sweep", "--model", "corrected", "--spin", "20,30", "--out", str(tmp_path / "s.csv"),
               "--scheduler", address, "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, err
    assert err[0].startswith(f"stagesep: error: --scheduler = '{address}': ") and fragment in err[0]
    assert not (tmp_path / "s.csv").exists()


@pytest.fixture
def not_dask(request):
    """A TCP listener on 127.0.0.1 that accepts and then says nothing ("silent") or answers
    bytes that are not dask's ("garbage"); it closes after 60 s at most (bounded)."""
    import socket
    import threading

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    srv.settimeout(0.2)
    stop, conns = threading.Event(), []

    def serve():
        deadline = time.monotonic() + 60.0
        while not stop.is_set() and time.monotonic() < deadline:
            try:
                c, _ = srv.accept()
            except OSError:
                continue
            conns.append(c)
            if request.param == "garbage":
                c.sendall(b"\xff" * 64 + b"HTTP/1.1 200 OK\r\n\r\n" * 8)

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    yield f"tcp://127.0.0.1:{srv.getsockname()[1]}", request.param
    stop.set()
    t.join(5)
    for c in conns:
        c.close()
    srv.close()


@pytest.mark.parametrize("not_dask", ["silent", "garbage"], indirect=True)
def test_a_peer_that_is_not_dask_fails_within_the_timeout(not_dask, capsys, tmp_path, monkeypatch):
    """A port that accepts but is not dask held the command > 120 s (the 10 s timeout did
    not cover the handshake); one answering garbage was "out of memory" or an internal error."""
    from stagesep_core.cli import common

    monkeypatch.setattr(common, "SCHEDULER_TIMEOUT_S", 2)
    address, kind = not_dask
    t0 = time.monotonic()
    rc = main(["sweep", "--model", "corrected", "--spin", "20,30", "--out", str(tmp_path / "s.csv"),
               "--scheduler", address, "--no-progress"])
    elapsed = time.monotonic() - t0
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and f"--scheduler = '{address}'" in err[0], err
    assert ("within 2 s" if kind == "silent" else "did not answer as a dask scheduler") in err[0]
    assert "memory" not in err[0] and elapsed < 30, (elapsed, err)    # a hang was > 120 s
    assert not (tmp_path / "s.csv").exists()
