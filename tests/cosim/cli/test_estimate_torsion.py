"""``drillcosim estimate direct`` on both bit balances and ``drillcosim estimate friction``, with bad inputs.

In process (``cosim.cli.main``); the runs are short and coarse (100-250 cells)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_harness import in_process as drillcosim
from figures import report

from cosim.io.measurements import read_measurements
from cosim.io.tables import write_csv
from scenario_helpers import small_data, write_scenario


def _fails(*args: str, match: str) -> None:
    result = drillcosim(*args)
    assert result.returncode == 1, result.stdout
    assert result.stderr.count("\n") == 1 and match in result.stderr, result.stderr


@pytest.fixture(scope="module")
def torsion_files(tmp_path_factory):
    """8 s of the paper's case in sandstone with torsion and the paper's friction at 10 rad/s, noise-free."""
    out = tmp_path_factory.mktemp("torsion")
    data = small_data(
        8.0,
        250,
        {
            "torsion": {"enabled": True},
            "top_drive": {"speed": 10.0},
            "friction": {"static": 0.45, "kinetic": 0.28, "velocity": 0.25},
        },
    )
    del data["sensors"]
    scenario = write_scenario(out / "scenario.toml", data)
    result = drillcosim("simulate", str(scenario), "-o", str(out / "m.csv"))
    assert result.returncode == 0, result.stderr
    return scenario, out / "m.csv"


def _estimate(*args: str) -> dict:
    result = drillcosim("estimate", "direct", *args, "--json")
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def test_recorded_bit_signals_use_both_balances(torsion_files):
    scenario, measurements = torsion_files
    joint = _estimate(str(scenario), str(measurements), "--bit-signals", "recorded")
    axial = _estimate(str(scenario), str(measurements), "--bit-signals", "recorded", "--balances", "axial")
    report(joint, axial)
    # noise-free at 250 cells (tests/estimators/test_joint_direct.py): the joint fit no further off than the axial one
    assert abs(joint["intrinsic_energy_mpa"] / 57.0 - 1) <= abs(axial["intrinsic_energy_mpa"] / 57.0 - 1) + 1e-3
    assert joint["intrinsic_energy_mpa"] == pytest.approx(57.0, rel=0.03)
    assert joint["friction_weight"] == pytest.approx(71280.0, rel=0.01)


def test_a_valid_column_selects_the_samples(torsion_files, tmp_path):
    scenario, measurements = torsion_files
    columns = read_measurements(measurements)
    valid = np.ones(columns["t"].size)
    valid[3000:4000] = 0.0
    columns["bit_torque"] = columns["bit_torque"].copy()
    columns["bit_torque"][3000:4000] = 1e6  # garbage where invalid
    write_csv(tmp_path / "valid.csv", {**columns, "valid": valid})
    masked = _estimate(str(scenario), str(tmp_path / "valid.csv"), "--bit-signals", "recorded")
    assert masked["intrinsic_energy_mpa"] == pytest.approx(57.0, rel=0.03)
    # the axial fit takes the same samples (each valid run alone), as the joint one does
    axial = _estimate(str(scenario), str(tmp_path / "valid.csv"), "--bit-signals", "recorded", "--balances", "axial")
    assert axial["intrinsic_energy_mpa"] == pytest.approx(57.0, rel=0.03)
    assert axial["valid_fraction"] == masked["valid_fraction"] == pytest.approx(1 - 1000 / valid.size)


def test_reconstructed_bit_signals_use_both_balances(torsion_files):
    """The four bit signals reconstructed from the top ones (torsion, the wall's friction, its valid mask), then
    the joint fit; noise-free, so the issue's 3 % holds a fortiori."""
    scenario, measurements = torsion_files
    joint = _estimate(str(scenario), str(measurements))
    forced = _estimate(str(scenario), str(measurements), "--balances", "joint")  # auto: joint with the rotation
    assert forced["intrinsic_energy_mpa"] == joint["intrinsic_energy_mpa"]
    axial = _estimate(str(scenario), str(measurements), "--balances", "axial")
    report(joint, axial)
    assert joint["noise_compensated"] and axial["noise_compensated"]
    assert joint["intrinsic_energy_mpa"] == pytest.approx(57.0, rel=0.03)
    assert axial["intrinsic_energy_mpa"] != joint["intrinsic_energy_mpa"]


def test_joint_needs_the_bits_rotation(torsion_files, tmp_path):
    scenario, measurements = torsion_files
    columns = read_measurements(measurements)
    write_csv(
        tmp_path / "axial.csv", {k: columns[k] for k in ("t", "top_force", "top_velocity", "bit_force", "bit_velocity")}
    )
    _fails(
        "estimate",
        "direct",
        str(scenario),
        str(tmp_path / "axial.csv"),
        "--balances",
        "joint",
        match="needs the columns top_torque,top_angular_velocity",
    )
    _fails(
        "estimate",
        "direct",
        str(scenario),
        str(tmp_path / "axial.csv"),
        "--bit-signals",
        "recorded",
        "--balances",
        "joint",
        match="needs the columns bit_torque,bit_angular_velocity",
    )


@pytest.fixture(scope="module")
def off_bottom_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("off_bottom") / "off.csv"
    result = drillcosim("simulate", "off_bottom", "-o", str(out))
    assert result.returncode == 0, result.stderr
    return out


def test_estimate_friction(off_bottom_file):
    result = drillcosim("estimate", "friction", "off_bottom", str(off_bottom_file), "--window", "20", "35", "--json")
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    assert out["kinetic_friction"] == pytest.approx(0.28, rel=5e-3)
    assert {"viscous_coefficient", "torque_offset", "contact_integral", "bit_force", "wall_time_s"} <= set(out)
    both = drillcosim(
        "estimate",
        "friction",
        "off_bottom",
        str(off_bottom_file),
        "--window",
        "20",
        "35",
        "--window",
        "45",
        "65",
        "--viscous",
        "fit",
        "--json",
    )
    assert json.loads(both.stdout)["kinetic_friction"] == pytest.approx(0.28, rel=0.02)


@pytest.mark.parametrize(
    ("options", "match"),
    [
        (("--window", "20", "99"), "--window 20 99: allowed"),
        (("--window", "20", "35", "--viscous", "fit"), "two or more speeds"),
        (
            ("--window", "20", "35", "--window", "45", "45.0005"),
            "--window 45 45.0005 holds 1 samples: allowed at least 10, the samples the fit needs",
        ),
        # 11 samples hold what the fit needs but not the 32 the angular velocity's white-noise level is measured on
        # (it was a division by zero)
        (("--window", "20", "20.1"), "--window holds 11 samples in all: allowed at least 32"),
    ],
)
def test_estimate_friction_refuses_bad_windows(off_bottom_file, options, match):
    _fails("estimate", "friction", "off_bottom", str(off_bottom_file), *options, match=match)


def test_estimate_friction_refuses_a_record_without_torsion(torsion_files, tmp_path):
    columns = read_measurements(torsion_files[1])
    write_csv(tmp_path / "axial.csv", {k: columns[k] for k in ("t", "top_force", "top_velocity")})
    _fails(
        "estimate",
        "friction",
        "off_bottom",
        str(tmp_path / "axial.csv"),
        "--window",
        "1",
        "2",
        match="needs the columns top_torque,top_angular_velocity",
    )
