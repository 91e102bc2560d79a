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


class _StudyStopped(Exception):
    """Raised by a stand-in to end a study once what is tested has happened."""


@pytest.fixture
def network_handed_over(monkeypatch):
    """The networks' training stood in for by a stub model, and each rock study stopped where its runs would get
    the network: returns the list of (the scenario the network was trained on, the file the runs were given)."""
    import cosim.batch.network_training as training
    import cosim.studies.mismatch.paper as paper
    import cosim.studies.table3_rocks as table3

    trained, handed = [], []

    class Model:
        def save(self, path):
            Path(path).write_text("")

    def train_for_well(scenario, *args, **kwargs):
        trained.append(scenario)
        return Model()

    def rock_table(runs, snr, options, executor, seed, ml_model, progress):
        handed.append(ml_model)
        raise _StudyStopped

    def mismatch_table(*args, ml_model, **kwargs):
        handed.append(ml_model)
        raise _StudyStopped

    monkeypatch.setattr(training, "train_for_well", train_for_well)
    monkeypatch.setattr(table3, "rock_table", rock_table)
    monkeypatch.setattr(paper, "mismatch_table", mismatch_table)
    return trained, handed


def _run_until_the_network(study: str, out: str, snr: float) -> None:
    from cosim.studies.mismatch import run_mismatch

    with pytest.raises(_StudyStopped):
        if study == "rock-table":
            run_table3(out, runs=1, snr=snr, ml_runs=2, executor=Executor(1))
        else:
            run_mismatch(out, runs=1, snr=snr, ml_runs=2, executor=Executor(1), protocols=("paper",))


@pytest.mark.parametrize("study", ["rock-table", "mismatch"])
def test_the_runs_get_the_network_by_its_absolute_path(tmp_path, monkeypatch, network_handed_over, study):
    """The runs may go to workers in another directory (a Dask cluster's): the network's file they are given is
    absolute even when the output directory is relative."""
    monkeypatch.chdir(tmp_path)
    _run_until_the_network(study, "relative", 5.0)
    (given,) = network_handed_over[1]
    assert Path(given).is_absolute()
    assert Path(given) == (tmp_path / "relative" / "network.joblib").resolve() and Path(given).exists()


@pytest.mark.parametrize("study", ["rock-table", "mismatch"])
def test_the_network_is_trained_at_the_snr_of_the_records_it_reads(tmp_path, network_handed_over, study):
    """--snr 7: the network's training records are at SNR 7 on both top signals, as the study's records."""
    _run_until_the_network(study, str(tmp_path / "out"), 7.0)
    (scenario,) = network_handed_over[0]
    assert scenario.data["sensors"]["snr_top_force"] == scenario.data["sensors"]["snr_top_velocity"] == 7.0


def test_the_network_cache_tells_the_training_snr_apart():
    """Networks trained at other SNRs are other cache entries; at the default SNR 5 the entry is the one the paper's
    case (SNR 5 sensors) always had."""
    from cosim.batch.network_training import cache_key, default_ranges
    from cosim.scenarios.loader import paper_case
    from cosim.studies.noisy_trials import study_base

    ranges = default_ranges(paper_case())
    key = {snr: cache_key(study_base(snr), 40, 0, ranges, False) for snr in (5.0, 7.0)}
    assert key[5.0] == cache_key(paper_case(), 40, 0, ranges, False) != key[7.0]
