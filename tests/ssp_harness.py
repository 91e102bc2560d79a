"""SSP packages in tests: run one in libcosim (the Open Simulation Platform's co-simulation library,
through ``libcosimpy``), as a user of another FMI master would (:func:`run_ssp`); check an SSD or a
parameter set against the SSP 1.0 schemas of ``tests/data/ssp1.0`` (:func:`schema_errors`)."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from repo_paths import ROOT

SCHEMAS = ROOT / "tests" / "data" / "ssp1.0"


@dataclass(frozen=True)
class SspRun:
    """The values read after each of the communication steps: ``values[component][variable]`` (steps 1 ..
    n), and the seconds libcosim took: loading the package (unzipping it, loading and instantiating the
    FMUs), then initializing and stepping."""

    values: dict[str, dict[str, np.ndarray]]
    load_seconds: float
    run_seconds: float

    @property
    def seconds(self) -> float:
        return self.load_seconds + self.run_seconds

    def __getitem__(self, component: str) -> dict[str, np.ndarray]:
        return self.values[component]


def run_ssp(path: str | Path, read: Mapping[str, Sequence[str]], steps: int) -> SspRun:
    """Load the package at ``path`` with libcosimpy's CosimExecution.from_ssp_file (its step and start from the
    default experiment) and step it ``steps`` times, reading the Real variables ``read[component]`` of each
    component after every step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    began = time.perf_counter()
    execution = CosimExecution.from_ssp_file(str(path))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    wanted = {}
    for component, names in read.items():
        index = execution.slave_index_from_instance_name(component)
        references = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        wanted[component] = (index, [references[name] for name in names])
    loaded = time.perf_counter()
    rows: dict[str, list] = {component: [] for component in read}
    for _ in range(steps):
        assert execution.step(1), "libcosim failed a step"
        for component, (index, references) in wanted.items():
            rows[component].append(observer.last_real_values(index, references))
    ran = time.perf_counter()
    values = {
        component: dict(zip(read[component], np.array(rows[component]).reshape(steps, -1).T)) for component in read
    }
    return SspRun(values, loaded - began, ran - loaded)


def time_ssp(path: str | Path, steps: int) -> tuple[float, float]:
    """(s loading, s initializing and running) of the package at ``path`` in libcosim for ``steps`` steps in
    one call, reading nothing: libcosim's own speed, without a Python call per step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)
    began = time.perf_counter()
    execution = CosimExecution.from_ssp_file(str(path))
    loaded = time.perf_counter()
    assert execution.step(steps), "libcosim failed a step"
    return loaded - began, time.perf_counter() - loaded


def schema_errors(schema: str, text: str) -> str:
    """What the SSP 1.0 schema ``schema`` (SystemStructureDescription or SystemStructureParameterValues)
    finds wrong in the XML ``text``: "" when it is valid. Skips the test without lxml."""
    etree = pytest.importorskip("lxml.etree")
    checker = etree.XMLSchema(etree.parse(str(SCHEMAS / f"{schema}.xsd")))
    return "" if checker.validate(etree.fromstring(text.encode())) else str(checker.error_log)
