"""The library behind ``drillcosim run`` and ``simulate`` (cosim.run.files): a scenario in, files and the run out."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cosim.io.output_dir import OutputError
from cosim.io.tables import read_csv_columns
from cosim.run.files import run_scenario, simulate_file
from scenario_helpers import small_data, write_scenario


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    return write_scenario(tmp_path_factory.mktemp("files") / "s.toml", small_data(duration=1.0, cells=100))


def test_simulate_file_writes_the_run_measurements(scenario, tmp_path):
    files = simulate_file(scenario, tmp_path / "m.csv")
    columns = files.result.measurements()
    written = read_csv_columns(files.measurements, list(columns))
    for name, values in columns.items():
        np.testing.assert_allclose(written[name], values, rtol=1e-9, err_msg=name)
    assert files.swd_record is None and files.warning is None


def test_simulate_file_never_replaces_its_scenario(scenario):
    with pytest.raises(OutputError, match="is an input of this command"):
        simulate_file(scenario, scenario, overwrite=True)


def test_run_scenario_writes_the_summary_of_its_result(scenario, tmp_path):
    files = run_scenario(scenario, tmp_path / "out")
    assert all(path.exists() for path in files.paths)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["rate_of_penetration"]["value"] == files.result.summary()["rate_of_penetration"][0]
    assert files.lines[0].startswith(f"{files.result.scenario.source}: 1 s simulated")
    with pytest.raises(OutputError, match="--overwrite"):
        run_scenario(scenario, tmp_path / "out")


def test_validate_fmu_finds_the_built_fmu_valid(fmu_path):
    from cosim.run.plant import validate_fmu

    assert validate_fmu(fmu_path) == (fmu_path, [])


def test_build_default_fmu_copies_into_a_directory_under_the_fmu_name(tmp_path):
    from cosim.run.plant import build_default_fmu
    from fmu_models.build import fmu_name

    assert build_default_fmu(tmp_path) == tmp_path / fmu_name(2) and (tmp_path / fmu_name(2)).is_file()
    with pytest.raises(OutputError, match="exists; use --overwrite"):
        build_default_fmu(tmp_path)
