"""The studies as library code: called from Python with an executor and an output directory; the command line
alone parses arguments; no study runs a process pool of its own."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from repo_paths import ROOT

from cosim.batch.executor import Executor
from cosim.io.output_dir import OutputError
from cosim.studies.table3_rocks import FILES, run_table3

LIBRARY = [
    p
    for package in ("cosim", "estimators", "fmu_models")
    for p in (ROOT / package).rglob("*.py")
    if "cli" not in p.relative_to(ROOT).parts
]


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_no_library_module_parses_command_lines():
    assert len(LIBRARY) > 30
    assert [str(p.relative_to(ROOT)) for p in LIBRARY if "argparse" in _imports(p)] == []


def test_no_study_runs_a_pool_of_its_own():
    pools = {"concurrent.futures", "multiprocessing", "distributed"}
    studies = [p for p in LIBRARY if "studies" in p.parts]
    assert studies and [str(p.relative_to(ROOT)) for p in studies if _imports(p) & pools] == []


def test_table3_from_python(tmp_path):
    options = {"method": "backstepping", "kernel_cells": 100, "cutoff": None, "smoother": "wiener"}
    result = run_table3(tmp_path / "t3", runs=1, options=options, ml_runs=0, executor=Executor(1))
    assert [row["rock"] for row in result.table] == ["sand", "sandstone", "granite"]
    assert len(result.rows) == 3 and all(row["error"] == "" for row in result.rows)
    assert [p.name for p in result.files] == [name for name in FILES if name != "network.joblib"]
    assert (tmp_path / "t3" / "table3.md").read_text() == result.text
    assert "kernel_cells 100" in result.text
    with pytest.raises(OutputError, match="holds earlier results"):
        run_table3(tmp_path / "t3", runs=1, options=options, ml_runs=0, executor=Executor(1))


def test_the_mismatch_study_is_run_mismatch_of_its_own_package(tmp_path):
    import cosim.studies
    from cosim.studies.mismatch import PROTOCOLS, run_mismatch

    assert cosim.studies.run_mismatch is run_mismatch and "run_table4" not in cosim.studies.__all__
    with pytest.raises(ValueError, match=rf"protocols = \['table4'\]: allowed one or more of {', '.join(PROTOCOLS)}"):
        run_mismatch(tmp_path, runs=1, ml_runs=0, protocols=("table4",))
