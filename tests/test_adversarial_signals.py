"""Signals: Ctrl-C, SIGTERM and SIGHUP end a command in one line, the old output kept."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest


from adversarial_common import (  # noqa: F401 (fixtures: warm_engine)
    ROOT, SLOW, warm_engine)


def test_ctrl_c_leaves_the_old_file_and_no_partial_one(tmp_path, warm_engine):
    out = tmp_path / "map.csv"
    out.write_text("the old table\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "stagesep_core", "sweep", "--spin", "20:40:400",
         "--shoe-spacing", "2:6:500", "--workers", "1", "--out", str(out)],
        stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    seen, t0 = "", time.monotonic()
    while "case" not in seen and time.monotonic() - t0 < 60:   # the progress bar is up
        seen += os.read(proc.stderr.fileno(), 4096).decode()
    elapsed = time.monotonic() - t0
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert "case" in seen and elapsed < 30, (seen, elapsed)   # progress within seconds
    assert proc.returncode == 130, err
    assert (seen + err).strip().splitlines()[-1].endswith("stagesep: interrupted; no output file was written")
    assert "Traceback" not in seen + err
    assert out.read_text() == "the old table\n"
    assert sorted(os.listdir(tmp_path)) == ["map.csv"]


def _sweep_then_signal(tmp_path, sig):
    out = tmp_path / "map.csv"
    out.write_text("the old table\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "stagesep_core", "sweep", "--spin", "20:40:400",
         "--shoe-spacing", "2:6:500", "--workers", "1", "--out", str(out)],
        stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    seen, t0 = "", time.monotonic()
    while "case" not in seen and time.monotonic() - t0 < 60:
        seen += os.read(proc.stderr.fileno(), 4096).decode()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, (seen + err), out


@pytest.mark.slow          # two subprocesses: CI (Ctrl-C above runs in the fast suite)
@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143),
                                       pytest.param(signal.SIGHUP, 129, marks=SLOW)])
def test_sigterm_and_sighup_are_handled_like_ctrl_c(tmp_path, warm_engine, sig, code):
    rc, text, out = _sweep_then_signal(tmp_path, sig)
    assert rc == code, text
    name = signal.Signals(sig).name
    assert text.strip().splitlines()[-1].endswith(f"stagesep: terminated ({name}); no output file was written")
    assert "Traceback" not in text
    assert out.read_text() == "the old table\n" and sorted(os.listdir(tmp_path)) == ["map.csv"]


def _children(pid: int) -> set:
    try:
        return {int(x) for x in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()}
    except OSError:
        return set()


@SLOW
@pytest.mark.slow          # a subprocess: CI
def test_sigterm_ends_process_executor_workers(tmp_path, warm_engine):
    if not Path(f"/proc/{os.getpid()}/task/{os.getpid()}/children").exists():
        pytest.skip("no /proc children list")
    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "stagesep_core", "montecarlo", "--samples", "200000", "--seed", "1",
         "--executor", "process", "--workers", "2", "--chunk-size", "2000",
         "--out", str(tmp_path / "m.csv")],
        stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    seen, t0 = "(no workers)", time.monotonic()
    while len(_children(proc.pid)) < 2 and time.monotonic() - t0 < 120:
        time.sleep(0.2)
    time.sleep(2.0)                                 # the workers are busy with chunks
    workers = _children(proc.pid)
    assert len(workers) >= 2, seen
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)          # the pipes close: no worker holds them
    assert proc.returncode == 143, err
    time.sleep(1.0)
    alive = [w for w in workers if Path(f"/proc/{w}").exists()
             and Path(f"/proc/{w}/stat").read_text().split()[2] != "Z"]
    assert not alive and not (tmp_path / "m.csv").exists()
