"""Shared fixtures: the built FMU (once per session) and an fmpy slave with a log capture."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import figures  # noqa: E402

from fmu_harness import build_cached_fmu  # noqa: E402


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    return build_cached_fmu()


@pytest.fixture(scope="session")
def fmu_dir(fmu_path, tmp_path_factory) -> Path:
    """The FMU extracted once for tests that drive FMU2Slave directly."""
    from fmpy import extract

    return Path(extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("fmu"))))


def pytest_report_header(config):
    return f"drillcosim cache: {os.environ.get('DRILLCOSIM_CACHE', '~/.cache/drillcosim')}"


def pytest_terminal_summary(terminalreporter, config):
    """The figures the tests reported (:mod:`figures`), with output capture off (``pytest -s``)."""
    if config.getoption("capture") != "no" or not figures.LINES:
        return
    terminalreporter.section("figures")
    for test, line in figures.LINES:
        terminalreporter.write_line(f"{test}: {line}")
