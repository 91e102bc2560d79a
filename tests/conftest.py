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


@pytest.fixture(scope="session")
def small_ml_model(tmp_path_factory, fmu_path) -> dict[str, Path]:
    """The one network the tests share, trained once per test process by ``drillcosim train-ml``: 16 runs of
    the small scenario (8 s, 200 cells), the "quick" grid, 2 folds, written with ``--force`` (its CV R^2 is
    below the command's floor: it checks plumbing, not accuracy). Keys: scenario, model (its training
    sweep beside it, ``small.joblib.training``)."""
    import warnings

    from sklearn.exceptions import ConvergenceWarning

    from cosim.cli import main
    from scenario_helpers import SMALL_TRAINING, small_data, write_scenario

    folder = tmp_path_factory.mktemp("small-ml-model")
    scenario = write_scenario(folder / "small.toml", small_data(8.0, 200))
    model = folder / "models" / "small.joblib"
    model.parent.mkdir()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        code = main(["train-ml", str(scenario), "-o", str(model), *SMALL_TRAINING, "--force"])
    assert code == 0, "train-ml of the shared model failed"
    return {"scenario": scenario, "model": model}
