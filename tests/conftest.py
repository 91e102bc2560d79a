"""Shared fixtures: the built FMU (once per session) and an fmpy slave with a log capture."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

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
