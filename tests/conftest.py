"""Shared fixtures: the built FMU (once per session) and an fmpy slave with a log capture."""

from __future__ import annotations

import contextlib
import fcntl
import os
import sys
from collections.abc import Iterator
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


@contextlib.contextmanager
def once_per_run(tmp_path_factory, name: str) -> Iterator[Path]:
    """The folder ``name`` that every test process of this pytest run shares (pytest-xdist's workers have their
    own base temporary folders, side by side under the run's), held under an exclusive lock: the first process
    fills it, the others wait and find it filled. In a run without workers, this process's own."""
    base = tmp_path_factory.getbasetemp()
    shared = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    folder = shared / name
    with (shared / f"{name}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            folder.mkdir(exist_ok=True)
            yield folder
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


@pytest.fixture(scope="session")
def small_ml_model(tmp_path_factory, fmu_path) -> dict[str, Path]:
    """The one network the tests share, trained once per pytest run (:func:`once_per_run`: the first test
    process that needs it trains it, the others read it) by ``drillcosim train-ml``: 16 runs of the small
    scenario (8 s, 200 cells), the "quick" grid, 2 folds, written with ``--force`` (its CV R^2 is below the
    command's floor: it checks plumbing, not accuracy). Keys: scenario, model (its training sweep beside it,
    ``small.joblib.training``). Read only: a test that writes copies it first."""
    import warnings

    from sklearn.exceptions import ConvergenceWarning

    from cosim.cli import main
    from scenario_helpers import SMALL_TRAINING, small_data, write_scenario

    with once_per_run(tmp_path_factory, "small-ml-model") as folder:
        scenario, model = folder / "small.toml", folder / "models" / "small.joblib"
        if not model.exists():
            write_scenario(scenario, small_data(8.0, 200))
            model.parent.mkdir(exist_ok=True)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                code = main(["train-ml", str(scenario), "-o", str(model), *SMALL_TRAINING, "--force"])
            assert code == 0, "train-ml of the shared model failed"
    return {"scenario": scenario, "model": model}
