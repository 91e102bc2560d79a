"""``drillcosim fmu build-observer``: writes the scenario's Observer FMU, with the output rules of ``fmu build``;
refuses a well with side friction in one line; ``--rock-tracker`` puts the online rock tracker in; a
scenario without ``[estimators.streaming]`` gets its defaults."""

from __future__ import annotations

import zipfile

import pytest
from cli_harness import in_process


@pytest.mark.parametrize("fmi_version", ("2", "3"))
def test_it_writes_the_observer_fmu(fmi_version, tmp_path):
    target = tmp_path / "Observer.fmu"
    code, out, err = in_process("fmu", "build-observer", "default", "-o", str(target), "--fmi-version", fmi_version)
    assert (code, out, err) == (0, f"{target}\n", "")
    with zipfile.ZipFile(target) as fmu:
        assert f'fmiVersion="{fmi_version}.0"' in fmu.read("modelDescription.xml").decode()
        assert "resources/observer.bin" in fmu.namelist()


def test_an_existing_file_needs_overwrite(tmp_path):
    target = tmp_path / "Observer.fmu"
    target.write_bytes(b"")
    code, out, err = in_process("fmu", "build-observer", "default", "-o", str(target))
    assert code != 0 and "exists; use --overwrite" in err and target.read_bytes() == b""


def test_a_missing_directory_is_refused(tmp_path):
    code, out, err = in_process("fmu", "build-observer", "default", "-o", str(tmp_path / "no" / "O.fmu"))
    assert code != 0 and "does not exist" in err


def test_a_well_with_side_friction_is_refused(tmp_path):
    code, out, err = in_process(
        "fmu", "build-observer", "default", "-o", str(tmp_path / "O.fmu"), "--set", "friction.static=0.45",
        "--set", "friction.kinetic=0.28", "--set", "friction.velocity=0.25",
    )  # fmt: skip
    assert code != 0 and "well.friction.static = 0.45 is out of range for the streaming reconstruction" in err
    assert not (tmp_path / "O.fmu").exists()


def test_the_rock_tracker_goes_into_the_fmu(tmp_path):
    target = tmp_path / "O.fmu"
    code, out, err = in_process("fmu", "build-observer", "default", "-o", str(target), "--rock-tracker")
    assert (code, err) == (0, "")
    with zipfile.ZipFile(target) as fmu:
        description = fmu.read("modelDescription.xml").decode()
    start = description.split('name="rock_tracker"', 1)[1].split("</ScalarVariable>", 1)[0]
    assert 'start="true"' in start


def test_a_scenario_without_streaming_gets_the_default_settings():
    from cosim.run.observer import default_streaming, observer_reconstructor
    from cosim.scenarios.loader import load_scenario

    without = load_scenario("stick_slip").with_overrides({"friction.static": 0.0, "friction.kinetic": 0.0})
    assert without.estimators.streaming is None
    assert default_streaming() == load_scenario().estimators.streaming  # the default scenario's table is empty
    reconstructor = observer_reconstructor(without)
    assert (reconstructor.cutoff, reconstructor.kernel_cells) == ("auto", 500)
