"""Shared fixtures (simulations cached per session) and the fast/slow split of the suite.

The one slow-test rule: a test that builds a report (papermill + the PDF toolchain), executes
a notebook beside nbval, starts a subprocess or a browser, or compiles an extra numba engine is
marked ``slow`` (or its module is listed in :data:`SLOW_MODULES`), and :func:`slow_tests_on`
is the one switch: ``STAGESEP_SLOW_TESTS`` unset or ``0`` skips every slow test, ``1`` runs
them (``.ci/run`` sets it); any other value is an error, not a third set.  No test reads the
variable itself.
"""

from __future__ import annotations

import functools
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import pytest  # noqa: E402

SLOW_SWITCH = "STAGESEP_SLOW_TESTS"


def slow_tests_on(environ=os.environ) -> bool:
    """The switch: unset or ``"0"`` -> False, ``"1"`` -> True; else a usage error."""
    value = environ.get(SLOW_SWITCH, "0").strip() or "0"
    if value not in ("0", "1"):
        raise pytest.UsageError(f"{SLOW_SWITCH}={value!r}: must be 0 (or unset: the fast suite) "
                                "or 1 (every test)")
    return value == "1"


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
        if item.path.name in SLOW_MODULES:
            item.add_marker(pytest.mark.slow)      # so that ``-m slow`` selects them too
    if slow_tests_on():
        return
    skip = pytest.mark.skip(reason="slow (a report build, a notebook run or a numba compile); "
                                   "set STAGESEP_SLOW_TESTS=1 (.ci/run does)")
    for item in items:
        if item.get_closest_marker("slow"):
            item.add_marker(skip)
