"""The regenerative law, the velocity top and the top drive's options in scenario files: their keys reach the
FMU (cosim.run.plant), a run with them drills at the imposed hook speed, and their errors name the key."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.run.plant import scenario_start_values
from cosim.run.simulation import simulate
from cosim.scenarios.loader import parse_scenario
from cosim.scenarios.schema import SchemaError
from scenario_helpers import small_data

HOOK_SPEED = 0.01  # m/s


def regenerative_data(**overrides) -> dict:
    """The paper's case shortened, with torsion, the regenerative law, the hook and top-drive speeds imposed."""
    return small_data(
        duration=1.0,
        overrides={
            "torsion": {"enabled": True},
            "top_drive": {"speed": 6.0, "mode": "imposed", "torque_max": 5e4},
            "bit.law": "regenerative",
            "bit.blades": 5,
            "bit.contact_stress": 50e6,
            "bit.wear_flat_length": 0.01,
            "bit.friction_coefficient": 0.5,
            "bit.geometry": 1.2,
            "bha.wall_contact": True,
            "top": {"boundary": "velocity", "velocity": HOOK_SPEED, "drawworks_stiffness": 5e6, "drawworks_mass": 2e4},
            **overrides,
        },
    )


def test_the_keys_reach_the_fmus_start_values():
    values = scenario_start_values(parse_scenario(regenerative_data()))
    assert {
        k: values[k]
        for k in (
            "bit_law",
            "bit_blades",
            "bit_contact_stress",
            "bit_wear_flat_length",
            "bit_friction_coefficient",
            "bit_geometry",
            "top_boundary",
            "top_velocity_setpoint",
            "top_drive_mode",
            "top_drive_torque_max",
            "top_drive_power_max",
            "bha_wall_contact",
            "drawworks_stiffness",
            "drawworks_mass",
        )
    } == {
        "bit_law": 1,
        "bit_blades": 5,
        "bit_contact_stress": 50e6,
        "bit_wear_flat_length": 0.01,
        "bit_friction_coefficient": 0.5,
        "bit_geometry": 1.2,
        "top_boundary": 1,
        "top_velocity_setpoint": HOOK_SPEED,
        "top_drive_mode": 1,
        "top_drive_torque_max": 5e4,
        "top_drive_power_max": 0.0,
        "bha_wall_contact": True,
        "drawworks_stiffness": 5e6,
        "drawworks_mass": 2e4,
    }
    default = scenario_start_values(parse_scenario(small_data()))
    names = ("bit_law", "top_boundary", "bha_wall_contact", "drawworks_stiffness")
    assert tuple(default[name] for name in names) == (0, 0, False, 0.0)


def test_a_velocity_top_run_drills_at_the_hook_speed_and_records_the_hook_load():
    # The steady start at the hook speed: the bit drills at it, and the recorded top force is the reaction.
    result = simulate(parse_scenario(regenerative_data()))
    s = result.signals
    np.testing.assert_allclose(s["bit_velocity"], HOOK_SPEED, rtol=1e-6)
    np.testing.assert_allclose(s["top_velocity"], HOOK_SPEED, rtol=1e-12)
    np.testing.assert_allclose(s["bit_angular_velocity"], 6.0, rtol=1e-6)
    assert np.ptp(s["top_force"]) < 1e-6 * np.abs(s["top_force"]).max() + 1.0  # steady: the hook load holds


def test_a_hook_speed_given_as_a_signal_is_fed_to_the_fmu():
    steps = {"kind": "steps", "initial": HOOK_SPEED, "times": [0.5], "values": [2 * HOOK_SPEED]}
    result = simulate(parse_scenario(regenerative_data(top={"boundary": "velocity", "velocity": steps})))
    t, v = result.signals["t"], result.signals["top_velocity"]
    # (the FMU's input derivatives ramp a step over the communication step after it)
    assert v[t < 0.5] == pytest.approx(HOOK_SPEED) and v[t > 0.6] == pytest.approx(2 * HOOK_SPEED)


@pytest.mark.parametrize(
    "estimators", [{"streaming": {}, "tracker": {}}, {"network": {"model": "m.joblib"}}, {"calibration": {}}]
)
def test_an_estimator_of_the_linear_law_is_refused_when_the_bit_is_regenerative(estimators):
    """The tracker, the network and the calibration fit the paper's linear bit law: refused when the file is read,
    naming the estimator's table and the law; the reconstructions (streamed and of the record) take either law."""
    name = next(k for k in estimators if k != "streaming")
    with pytest.raises(SchemaError, match=rf"\[estimators\.{name}\]: bit.law = 'regenerative' is out of range"):
        parse_scenario(regenerative_data(estimators=estimators))
    parse_scenario(regenerative_data(estimators={"streaming": {}, "record": {}}))
    parse_scenario(small_data(overrides={"estimators": estimators}))  # the linear law: allowed


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"torsion": {"enabled": False}}, r"\[bit\] law = 'regenerative' is out of range with the torsion off"),
        ({"top": {"boundary": "velocity"}}, r"\[top\] missing key 'velocity'"),
        ({"bit.law": "delayed"}, r"law"),
        ({"top_drive": {"speed": 6.0, "mode": "open"}}, r"mode"),
        ({"top": {"boundary": "velocity", "velocity": 200.0}}, r"velocity"),
    ],
)
def test_bad_keys_are_refused_naming_the_key(overrides, message):
    with pytest.raises(SchemaError, match=message):
        parse_scenario(regenerative_data(**overrides))
