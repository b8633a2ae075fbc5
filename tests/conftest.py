"""Shared fixtures (simulations cached per session) and the fast/slow split of the suite.

``make test`` runs the fast suite (warm machine: under 2.5 min with the notebooks).  Tests
that build a report (papermill + the PDF toolchain), execute notebooks beside nbval, or
compile extra numba engines are marked ``slow`` (or listed in :data:`SLOW_MODULES`) and run
only when ``STAGESEP_SLOW_TESTS=1``, which ``.ci/run`` sets: CI keeps running everything.
"""

from __future__ import annotations

import functools
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import pytest  # noqa: E402

#: Run the slow tests too (``.ci/run`` sets it).
SLOW = os.environ.get("STAGESEP_SLOW_TESTS") == "1"
#: Modules every test of which builds a report (papermill, xelatex: 1-3 min each).
SLOW_MODULES = ("test_report.py", "test_example_vehicle.py", "test_report_reading.py")

from stagesep_core import scanner, simulate  # noqa: E402


@functools.lru_cache(maxsize=None)
def run(model: str, case=1, **changes):
    """Cached ``simulate(scanner(case, **changes), model)``."""
    return simulate(scanner(case, **dict(changes)), model=model)


@pytest.fixture(scope="session")
def sim():
    return run


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: runs only with STAGESEP_SLOW_TESTS=1 (CI)")
    config.addinivalue_line("markers", "xdist_group(name): tests one xdist worker runs together")


#: Modules that build the reports (reports/*-study.*, .build/report/): one xdist worker runs
#: them one after another, so two builds never write the same files at once.
REPORT_MODULES = SLOW_MODULES


def pytest_collection_modifyitems(config, items):
    # ``make test`` runs on two xdist workers with ``--dist loadgroup``: a module's tests stay
    # together (its module fixtures are built once), the report builders share one group.
    for item in items:
        group = "reports" if item.path.name in REPORT_MODULES else item.path.name
        item.add_marker(pytest.mark.xdist_group(group))
    if SLOW:
        return
    skip = pytest.mark.skip(reason="slow (a report build, a notebook run or a numba compile); "
                                   "set STAGESEP_SLOW_TESTS=1 (.ci/run does)")
    for item in items:
        if item.path.name in SLOW_MODULES or item.get_closest_marker("slow"):
            item.add_marker(skip)
