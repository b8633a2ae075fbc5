"""The one slow-test rule (issue 21, item 8): tests/conftest.py's switch decides, no test
reads the variable itself, unset and 0 are the same fast suite."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import conftest

TESTS = Path(__file__).resolve().parent


def test_the_switch_reads_unset_and_0_alike():
    assert conftest.slow_tests_on({}) is False
    assert conftest.slow_tests_on({"STAGESEP_SLOW_TESTS": "0"}) is False
    assert conftest.slow_tests_on({"STAGESEP_SLOW_TESTS": ""}) is False
    assert conftest.slow_tests_on({"STAGESEP_SLOW_TESTS": "1"}) is True
    with pytest.raises(pytest.UsageError, match="STAGESEP_SLOW_TESTS='yes': must be 0"):
        conftest.slow_tests_on({"STAGESEP_SLOW_TESTS": "yes"})


def test_no_test_reads_the_variable_but_the_switch():
    reads = re.compile(r"environ(\.get\(|\[)\s*[\"']STAGESEP_SLOW_TESTS")
    found = [f"{p.name}:{i}" for p in sorted(TESTS.rglob("*.py")) if p.name != "conftest.py"
             for i, line in enumerate(p.read_text().splitlines(), 1) if reads.search(line)]
    assert found == [], f"use @pytest.mark.slow instead: {found}"
