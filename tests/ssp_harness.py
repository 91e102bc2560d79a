"""SSP packages in tests: run one in libcosim (the Open Simulation Platform's co-simulation library,
through ``libcosimpy``), as a user of another FMI master would (:func:`run_ssp`); check an SSD or a
parameter set against the SSP 1.0 schemas of ``tests/data/ssp1.0`` (:func:`schema_errors`)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from repo_paths import ROOT

SCHEMAS = ROOT / "tests" / "data" / "ssp1.0"


@dataclass(frozen=True)
class SspRun:
    """The values of ``variables`` of one component after each of the ``steps`` communication steps
    (rows: steps 1 .. steps; columns: the variables in order) and the seconds libcosim took: loading the
    package (unzipping it, loading and instantiating the FMUs), then initializing and stepping."""

    variables: tuple[str, ...]
    values: np.ndarray
    load_seconds: float
    run_seconds: float

    @property
    def seconds(self) -> float:
        return self.load_seconds + self.run_seconds

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[:, self.variables.index(name)]


def run_ssp(path: str | Path, component: str, variables: Sequence[str], steps: int) -> SspRun:
    """Load the package at ``path`` with ``CosimExecution.from_ssp_file`` (its step and start from the
    default experiment) and step it ``steps`` times, reading the Real ``variables`` of ``component``."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    began = time.perf_counter()
    execution = CosimExecution.from_ssp_file(str(path))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = execution.slave_index_from_instance_name(component)
    references = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    wanted = [references[name] for name in variables]
    loaded = time.perf_counter()
    rows = []
    for _ in range(steps):
        assert execution.step(1), "libcosim failed a step"
        rows.append(observer.last_real_values(index, wanted))
    return SspRun(tuple(variables), np.array(rows), loaded - began, time.perf_counter() - loaded)


def schema_errors(schema: str, text: str) -> str:
    """What the SSP 1.0 schema ``schema`` (``SystemStructureDescription``, ``SystemStructureParameterValues``)
    finds wrong in the XML ``text``: "" when it is valid. Skips the test without lxml."""
    etree = pytest.importorskip("lxml.etree")
    checker = etree.XMLSchema(etree.parse(str(SCHEMAS / f"{schema}.xsd")))
    return "" if checker.validate(etree.fromstring(text.encode())) else str(checker.error_log)
