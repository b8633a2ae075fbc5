"""Shared fixtures: simulations are cached per session so tests stay fast."""

from __future__ import annotations

import functools
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import pytest  # noqa: E402

from stagesep_core import scanner, simulate  # noqa: E402


@functools.lru_cache(maxsize=None)
def run(model: str, case=1, **changes):
    """Cached ``simulate(scanner(case, **changes), model)``."""
    return simulate(scanner(case, **dict(changes)), model=model)


@pytest.fixture(scope="session")
def sim():
    return run
