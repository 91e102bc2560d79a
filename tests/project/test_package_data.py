"""A wheel carries every FMU model's C sources: each model package's files are in pyproject's package data."""

from __future__ import annotations

import fnmatch
import tomllib
from pathlib import Path

import pytest

from fmu_models.drillstring.spec import SPEC as DRILLSTRING
from fmu_models.observer.spec import SPEC as OBSERVER
from fmu_models.signal_table.spec import SPEC as SIGNAL_TABLE

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("spec", [DRILLSTRING, OBSERVER, SIGNAL_TABLE], ids=lambda s: s.identifier)
def test_every_c_file_of_a_model_is_package_data(spec):
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    package = ".".join(spec.directory.relative_to(ROOT).parts)
    patterns = data.get(package, [])
    missing = [name for name in spec.model_files if not any(fnmatch.fnmatch(name, p) for p in patterns)]
    assert not missing, f"pyproject.toml [tool.setuptools.package-data] {package!r} does not ship {missing}"
