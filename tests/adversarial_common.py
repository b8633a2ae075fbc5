"""Shared files, fixtures and checks of the adversarial tests (tests/test_adversarial_*.py).

Issue 8 and its successors: every failure is one line naming what was wrong, with the right
exit code; nothing half-written, nothing silently wrong, no hang.  CLI cases run as a
subprocess (the real console boundary) when they fail before any computation; cases that
compute run through ``main()`` in this process (the compiled engine is then loaded once).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from stagesep_core import scanner
from stagesep_core.studies.sweeps import sweep

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "reports"))


DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).resolve().parents[1]
US = (DATA / "scanner_us.toml").read_text()


def cli_subprocess(argv, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "stagesep_core", *argv], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=120)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Bad vehicle and dispersion files."""
    d = tmp_path_factory.mktemp("adv")
    (d / "binary.toml").write_bytes(b"\x00\x01\xff\xfe\x00 binary")
    (d / "latin1.toml").write_bytes('units = "US"\nname = "Sch\xe4fer"\n'.encode("latin-1"))
    (d / "adir.toml").mkdir()
    (d / "deep.toml").write_text("a = " + "[" * 100_000 + "]" * 100_000 + "\n")
    (d / "guide5.toml").write_text(US.replace("[guide]", "guide = 5\n[notguide]"))
    (d / "guide5b.toml").write_text(US.split("[guide]")[0].replace('name =', 'guide = 5\nname ='))
    (d / "boolspin.toml").write_text(US.replace("spin = 29.8", "spin = true"))
    (d / "strspin.toml").write_text(US.replace("spin = 29.8", 'spin = "29.8"'))
    (d / "wobble.toml").write_text(US.replace("spin = 29.8", "spin = 29.8\nwobble = 1.0"))
    (d / "negmass.toml").write_text(US.replace("mass = 26.05", "mass = -26.05"))
    (d / "ok.toml").write_text(US)
    (d / "unreadable.toml").write_text(US)
    os.chmod(d / "unreadable.toml", 0)
    (d / "disp_negmass.toml").write_text('[upper]\nmass = { dist = "normal", mean = -5.0, sigma = 1.0 }\n')
    (d / "disp_mu5.toml").write_text('[conditions]\nmu = { dist = "uniform", low = 4.0, high = 6.0 }\n')
    (d / "disp_slot.toml").write_text('[conditions]\nq0 = { dist = "fixed", value = 0.0 }\n')
    (d / "disp_nan.toml").write_text('[conditions]\nspin = { dist = "fixed", value = nan }\n')
    return d


RUN = ["run", "--model", "corrected"]
SLOW = pytest.mark.skipif(not os.environ.get("STAGESEP_SLOW_TESTS"),
                          reason="~1 s of interpreter start each; set STAGESEP_SLOW_TESTS=1")


def check_one_line(rc, stderr, fragment):
    assert rc == 2, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("stagesep: error: "), stderr
    assert fragment in lines[0], lines[0]
    assert "Traceback" not in stderr and "array(" not in stderr


@pytest.fixture(scope="module")
def warm_engine():
    """Compile (or load) the batch engine here, so the subprocess only loads its cache."""
    sweep(spin=[20.0], progress=False)


V = scanner(1)
KESTREL = (ROOT / "examples" / "kestrel.toml").read_text()
#: Kestrel without its separation system: its [lower] table is the last before [guide].
KESTREL_DX0 = (ROOT / "tests" / "data" / "kestrel_dx0.toml").read_text()
REQ = ROOT / "examples" / "scanner-requirements.toml"
#: A valid clearance geometry for Scanner: rail end 17.47 ft, aft end 3.5 ft behind the c.g.
GEOM = dict(upper_aft_end=3.5, upper_aft_radius=0.5, lower_forward_end=18.0, lower_bore_radius=0.6)


@pytest.fixture(scope="module")
def files2(tmp_path_factory):
    """Files of the hardening-2 cases."""
    d = tmp_path_factory.mktemp("adv2")
    (d / "ok.toml").write_text(US)
    (d / "binary.toml").write_bytes(b"\x00\x01\xff\xfe\x00 binary")
    (d / "kestrel_as_us.toml").write_text(KESTREL.replace('units = "SI"', 'units = "US"'))
    (d / "scanner_as_si.toml").write_text(US.replace('units = "US"', 'units = "SI"'))
    (d / "evil.toml").write_text(US.replace('name = "', 'name = "<script>alert(1)</script>\\u001b[2J\\n', 1))
    (d / "disp_mu_abs.toml").write_text('[conditions]\nmu = { dist = "uniform", low = 0.05, high = 0.15 }\n')
    (d / "disp_mu_rel.toml").write_text('[conditions]\nmu = { dist = "normal", sigma_pct = 1.0 }\n')
    (d / "disp_far.toml").write_text('[conditions]\ndx0 = { dist = "normal", mean = 20.0, sigma = 1.0, low = 80.0 }\n')
    return d


@pytest.fixture(scope="module")
def files3(tmp_path_factory):
    """Files of the probe re-run (helper E2)."""
    d = tmp_path_factory.mktemp("adv3")
    (d / "ro.csv").write_text("kept\n")
    os.chmod(d / "ro.csv", 0o444)
    os.symlink("nowhere/x.csv", d / "dangling.csv")
    (d / "r_both.toml").write_text("[limits]\ntipoff_moment_peak_N_m = { max = 1000 }\n"
                                   "tipoff_moment_peak_ft_lb = { max = 700 }\n")
    (d / "req.toml").write_text(REQ.read_text())
    return d
