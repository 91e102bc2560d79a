"""Section 7 in scenario files: the keys of torsion, the top drive (its speed a number or a signal),
the side friction and the sections, their defaults and their errors; the measurement files the
simulate command writes gain the top's rotation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from repo_paths import ROOT

from cosim.io.measurements import read_measurements
from cosim.io.tables import write_csv
from cosim.run.simulation import simulate
from cosim.scenarios.loader import apply_overrides, load_scenario, parse_scenario
from cosim.scenarios.schema import SchemaError
from scenario_helpers import small_data


def torsion_data(**overrides) -> dict:
    return small_data(overrides={"torsion": {"enabled": True}, "top_drive": {"speed": 6.0}, **overrides})


def test_the_papers_torsion_defaults_follow_the_pipe_and_collar_sizes():
    pipe, collars = load_scenario().well.sections
    assert pipe.shear_modulus == pytest.approx(2.0e11 / 2.6) and collars.shear_modulus == pytest.approx(2.5e11 / 2.6)
    # 5 in pipe (r_o = 63.5 mm), 10.38 in collars with a 3 in bore: J of the round tubes of the paper's areas.
    assert pipe.polar_moment == pytest.approx(math.pi / 2 * (0.0635**4 - (0.0635**2 - 3.5e-3 / math.pi) ** 2))
    inner = math.sqrt(0.1318**2 - 0.05 / math.pi)
    assert inner == pytest.approx(0.0381, abs=2e-4)
    assert collars.polar_moment == pytest.approx(math.pi / 2 * (0.1318**4 - inner**4))
    assert (pipe.torsional_damping, collars.torsional_damping) == (0.23, 0.30)
    assert not load_scenario().torsion and load_scenario("stick_slip").torsion


def test_a_top_drive_speed_is_a_number_or_a_signal():
    constant = parse_scenario(torsion_data())
    assert constant.top_drive_speed_source().value(1.0) == 6.0
    assert constant.data["top_drive"]["speed"] == {"kind": "constant", "value": 6.0}
    assert (constant.top_drive.inertia, constant.top_drive.kp, constant.top_drive.ki) == (2000.0, 1e4, 1e4)
    steps = parse_scenario(
        torsion_data(top_drive={"speed": {"kind": "steps", "initial": 8.0, "times": [1.0], "values": [3.0]}, "kp": 5e3})
    )
    source = steps.top_drive_speed_source()
    assert (source.steady_level, source.value(1.5), steps.top_drive.kp) == (8.0, 3.0, 5e3)
    reloaded = parse_scenario(steps.data)
    assert reloaded.data == steps.data


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"top_drive": None}, "[top_drive] is missing: the torsion needs the top drive's speed"),
        ({"top_drive": {"inertia": 10.0}}, "[top_drive] missing key 'speed'"),
        ({"top_drive": {"speed": -1.0}}, "[top_drive] speed value = -1.0 is out of range: allowed >= 0 rad/s"),
        (
            {"top_drive": {"speed": {"kind": "sine", "mean": 2.0, "amplitude": 3.0, "frequency": 1.0}}},
            "[top_drive] speed falls to -1 rad/s: allowed >= 0",
        ),
        ({"top_drive": {"speed": 5.0, "spin": 1.0}}, "[top_drive] unknown key 'spin': allowed keys are speed, inertia"),
        ({"top_drive": {"speed": 5.0, "ki": 0.0}}, "[top_drive] ki = 0.0 is out of range: allowed > 0 for a start"),
        (
            {"friction": {"static": 0.2, "kinetic": 0.3}},
            "friction.kinetic = 0.3 is out of range: allowed <= friction.static",
        ),
        ({"bha": {"mass": 30000.0}}, "bha.inertia = None is out of range: allowed a value for torsion"),
        (
            {"string.sections.2.outer_radius": 0.1},
            "section 'collars'.outer_radius = 0.1 is out of range: allowed >= sqrt(area / pi) = 0.126157 m",
        ),
        (
            {"string.sections.1.shear_modulus": 3e11},
            "section 'drill pipe'.shear_modulus = 300000000000.0 is out of range",
        ),
    ],
)
def test_bad_section_7_keys_are_errors_naming_them(overrides, message):
    data = torsion_data()
    for path, value in overrides.items():
        if value is None:
            data.pop(path)
        elif path in data and isinstance(value, dict):
            data[path] = value
        else:
            data = apply_overrides(data, {path: value})
    with pytest.raises(SchemaError) as error:
        parse_scenario(data)
    assert message in str(error.value)


def test_without_torsion_the_top_drive_is_not_needed_and_friction_works_axially():
    scenario = parse_scenario(small_data(overrides={"friction": {"static": 0.45, "kinetic": 0.28}}))
    assert not scenario.torsion and scenario.well.friction.kinetic == 0.28
    with pytest.raises(ValueError, match="the torsion is off"):
        scenario.top_drive_speed_source()


def test_simulate_with_torsion_records_and_measures_the_rotation(tmp_path):
    scenario = parse_scenario(torsion_data(simulation={"duration": 1.0, "cells": 100, "step": 1e-3}))
    result = simulate(scenario)
    measured = result.measurements()
    assert list(measured) == [
        "t",
        "top_force",
        "top_velocity",
        "bit_force",
        "bit_velocity",
        "top_torque",
        "top_angular_velocity",
        "bit_torque",
        "bit_angular_velocity",
    ]
    assert measured["top_angular_velocity"][-1] == pytest.approx(6.0, rel=1e-5)  # the top drive holds 6 rad/s

    path = tmp_path / "m.csv"
    write_csv(path, measured)
    read = read_measurements(path)
    for name in measured:
        np.testing.assert_allclose(read[name], measured[name], rtol=1e-12)
    figures = result.summary()
    documented = (ROOT / "docs" / "outputs.md").read_text()
    assert [k for k in figures if f"`{k}`" not in documented] == []
    assert [k for k in result.signals if f"`{k}`" not in documented and k != "t"] == []
    assert 0.9 < figures["bit_speed_ratio_min"][0] <= figures["bit_speed_ratio_max"][0] < 1.1  # no stick-slip
    assert figures["bit_stuck_time"][0] == 0.0 and figures["bit_off_bottom_time"][0] == 0.0


def test_a_measurement_file_with_half_a_torsion_pair_is_an_error(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("t,top_force,top_velocity,top_torque\n0,1,2,3\n0.001,1,2,3\n")
    with pytest.raises(ValueError, match="only one of top_torque, top_angular_velocity"):
        read_measurements(path)


def test_sensors_of_the_tops_rotation_add_their_noise(tmp_path):
    """snr_top_torque, snr_top_angular_velocity as the axial pair's: sigma^2 = var(clean) / SNR (42), each its own
    stream; the clean record in the *_true columns."""
    sensors = {"seed": 3, "snr_top_torque": 5.0, "snr_top_angular_velocity": 2.0}
    result = simulate(
        parse_scenario(torsion_data(simulation={"duration": 2.0, "cells": 100, "step": 1e-3}, sensors=sensors))
    )
    measured, columns = result.measurements(), result.columns()
    for name, snr in (("top_torque", 5.0), ("top_angular_velocity", 2.0)):
        clean = result.signals[name]
        noise = measured[name] - clean
        n = noise.size
        # the sample variance of n Gaussian draws has relative std sqrt(2 / n): 5 of them
        assert np.var(noise) == pytest.approx(np.var(clean) / snr, rel=5 * math.sqrt(2 / n))
        np.testing.assert_array_equal(columns[name], measured[name])
        np.testing.assert_array_equal(columns[f"{name}_true"], clean)
    assert (
        abs(
            np.corrcoef(
                measured["top_torque"] - result.signals["top_torque"],
                measured["top_angular_velocity"] - result.signals["top_angular_velocity"],
            )[0, 1]
        )
        < 0.1
    )


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"torsion": {"enabled": False}}, "snr_top_torque is out of range with the torsion off"),
        ({"estimators": {"record": {}}}, "snr_top_torque is out of range with [estimators]"),
    ],
)
def test_sensors_of_the_tops_rotation_need_the_torsion_and_no_estimators(overrides, message):
    data = torsion_data(sensors={"snr_top_torque": 5.0}, **overrides)
    with pytest.raises(SchemaError, match=message.replace("[", r"\[")):
        parse_scenario(data)
