"""``drillcosim fmu build-observer``: writes the scenario's Observer FMU, with the output rules of ``fmu build``;
refuses a well with side friction, a scenario without streaming, and the rock tracker, each in one line."""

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


def test_the_rock_tracker_is_refused(tmp_path):
    code, out, err = in_process("fmu", "build-observer", "default", "-o", str(tmp_path / "O.fmu"), "--rock-tracker")
    assert code == 2 and "--rock-tracker: the online rock tracker (Algorithm 2) is not part" in err
