"""``drillcosim export-ssp``: writes the package, follows the output-path rules, refuses in one line."""

from __future__ import annotations

import zipfile

from cli_harness import in_process

from cosim.io.ssp import SSD_NAME
from scenario_helpers import small_data, write_scenario

SHORT = ("--set", "simulation.duration=0.5")


def test_export_ssp_writes_a_package_and_prints_its_path(tmp_path):
    code, out, err = in_process("export-ssp", "stick_slip", "-o", str(tmp_path / "s.ssp"), *SHORT)
    assert (code, err) == (0, "")  # stick_slip's inputs are piecewise constant: no warning
    assert out == f"{tmp_path / 's.ssp'}\n"
    with zipfile.ZipFile(tmp_path / "s.ssp") as package:
        assert SSD_NAME in package.namelist()


def test_an_existing_file_is_replaced_only_with_overwrite(tmp_path):
    target = tmp_path / "s.ssp"
    target.write_bytes(b"earlier")
    code, out, err = in_process("export-ssp", "stick_slip", "-o", str(target), *SHORT)
    assert (code, out) == (1, "") and err.strip().splitlines() == [
        f"drillcosim: error: {target}: exists; use --overwrite to replace it, or another name"
    ]
    assert target.read_bytes() == b"earlier"
    code, _, err = in_process("export-ssp", "stick_slip", "-o", str(target), "--overwrite", *SHORT)
    assert code == 0, err
    assert zipfile.is_zipfile(target)


def test_a_missing_directory_is_one_line(tmp_path):
    code, out, err = in_process("export-ssp", "stick_slip", "-o", str(tmp_path / "no" / "s.ssp"), *SHORT)
    assert (code, out) == (1, "") and len(err.strip().splitlines()) == 1
    assert "does not exist" in err


def test_a_scenario_with_sensors_is_refused_in_one_line_naming_the_key(tmp_path):
    scenario = write_scenario(tmp_path / "noisy.toml", small_data(0.5, 50))
    code, out, err = in_process("export-ssp", str(scenario), "-o", str(tmp_path / "s.ssp"))
    assert (code, out) == (1, "") and len(err.strip().splitlines()) == 1
    assert "[sensors]" in err
    assert not (tmp_path / "s.ssp").exists()


def test_a_scenario_that_interpolates_a_sloped_input_is_exported_with_one_warning_line(tmp_path):
    data = small_data(0.5, 50)  # a sine top force, interpolated by default
    data.pop("sensors")
    scenario = write_scenario(tmp_path / "sine.toml", data)
    code, out, err = in_process("export-ssp", str(scenario), "-o", str(tmp_path / "s.ssp"))
    assert (code, out) == (0, f"{tmp_path / 's.ssp'}\n")
    (warning,) = err.splitlines()
    assert warning.startswith("drillcosim: warning: ") and "[simulation] input_derivatives = false" in warning
    held = ("--set", "simulation.input_derivatives=false", "--overwrite")
    code, _, err = in_process("export-ssp", str(scenario), "-o", str(tmp_path / "s.ssp"), *held)
    assert (code, err) == (0, "")
