"""Output paths of the commands: nothing replaced without --overwrite, no directory made up for a file,
an overwritten run directory holding only the new run's files."""

from __future__ import annotations

import pytest
from cli_harness import in_process

from cosim.io.output_dir import OutputError, output_file
from cosim.run.report import RUN_FILES
from scenario_helpers import small_data, write_scenario


def test_fmu_build_refuses_an_existing_file_without_overwrite(tmp_path):
    target = tmp_path / "D.fmu"
    target.write_bytes(b"someone's FMU")
    code, _, err = in_process("fmu", "build", "-o", str(target))
    assert code == 1 and f"{target}: exists; use --overwrite" in err
    assert target.read_bytes() == b"someone's FMU"
    code, out, err = in_process("fmu", "build", "-o", str(target), "--overwrite")
    assert code == 0, err
    assert out.strip() == str(target) and target.read_bytes()[:2] == b"PK"


def test_fmu_build_into_a_directory_takes_the_fmu_name(tmp_path):
    code, out, err = in_process("fmu", "build", "-o", str(tmp_path), "--fmi-version", "3")
    assert code == 0, err
    assert out.strip() == str(tmp_path / "DrillString-fmi3.fmu")


def test_fmu_build_refuses_a_missing_directory_and_names_it(tmp_path):
    missing = tmp_path / "no" / "such"
    code, _, err = in_process("fmu", "build", "-o", str(missing / "x.fmu"))
    assert code == 1 and len(err.strip().splitlines()) == 1
    assert f"the directory {missing} does not exist" in err
    assert not (tmp_path / "no").exists()


def test_an_output_file_needs_its_directory(tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        output_file(tmp_path / "no" / "m.csv")
    assert output_file(tmp_path / "m.csv") == tmp_path / "m.csv"


def test_run_overwrite_leaves_only_the_new_runs_files(tmp_path):
    """An earlier run's rock.png (the new run has no online estimator) goes; a file the run does not own stays."""
    scenario = write_scenario(tmp_path / "s.toml", small_data(duration=0.2, cells=50))
    out = tmp_path / "run"
    out.mkdir()
    (out / "rock.png").write_bytes(b"an earlier run's plot")
    (out / "notes.txt").write_text("mine")
    code, _, err = in_process("run", str(scenario), "-o", str(out))
    assert code == 1 and "holds earlier results (rock.png)" in err
    code, _, err = in_process("run", str(scenario), "-o", str(out), "--overwrite")
    assert code == 0, err
    assert sorted(p.name for p in out.iterdir()) == sorted([*RUN_FILES, "notes.txt"])
