"""Helpers for the tests of cosim (like numpy.testing): small scenarios, scenario files."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from cosim.scenarios.loader import Scenario, apply_overrides, load_scenario, paper_case, parse_scenario
from cosim.scenarios.toml_writer import dumps
from estimators.well import Well


def small_data(duration: float = 2.0, cells: int = 100, overrides: Mapping[str, object] | None = None) -> dict:
    """The paper's case (:func:`cosim.scenarios.loader.paper_case`) drilling sandstone, shortened (s) and
    coarsened (cells), with dotted-path overrides."""
    changes = {
        "rock": {"name": "sandstone"},
        "simulation.duration": duration,
        "simulation.cells": cells,
        **(overrides or {}),
    }
    return apply_overrides(paper_case().data, changes)


def small_scenario(duration: float = 2.0, cells: int = 100, overrides: Mapping[str, object] | None = None) -> Scenario:
    return parse_scenario(small_data(duration, cells, overrides), "small scenario")


def write_scenario(path: str | Path, data: Mapping) -> Path:
    path = Path(path)
    path.write_text(dumps(data))
    return path


def paper_well() -> Well:
    """The paper's well (Table 2), as the embedded default scenario defines it."""
    return load_scenario().well


#: ``drillcosim train-ml`` options of the tests' small network (16 runs, the "quick" grid, 2 folds, in this
#: process): the shared model's training, which the ML command tests repeat to reach its training sweep.
SMALL_TRAINING = ("-n", "16", "--workers", "1", "--grid", "quick", "--cv", "2")
