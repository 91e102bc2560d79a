"""The torsion FMU as other tools see it: FMI 3.0 gives FMI 2.0's outputs, torsion's included; a second
importer (libcosim) gets fmpy's; FMU states replay identically; bad torsion parameters and inputs are
refused with a message that names them."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from figures import report
from fmpy import extract
from fmpy.fmi1 import FMICallException

from cosim.run.plant import default_fmu, scenario_start_values
from cosim.run.simulation import recorded_outputs, simulate
from cosim.scenarios.loader import load_scenario
from estimators.well import SideFriction
from fmu_harness import open_slave, run, torsion_start_values
from fmu_models.build import build_fmu
from scenario_helpers import paper_well


def short_stick_slip():
    """The stick-slip scenario on 200 cells, until just after the bit first sticks."""
    return load_scenario("stick_slip").with_overrides({"simulation.cells": 200, "simulation.duration": 30.0})


def test_fmi3_and_fmi2_give_the_same_torsion_outputs():
    scenario = short_stick_slip()
    fmi2 = simulate(scenario, default_fmu(), input_derivatives=0)
    fmi3 = simulate(scenario, default_fmu(fmi_version=3))
    names = recorded_outputs(scenario)
    assert {"top_torque", "bit_angular_velocity", "bit_on_bottom", "side_friction_dissipation"} <= set(names)
    for name in names:
        np.testing.assert_allclose(fmi3.signals[name], fmi2.signals[name], rtol=1e-12, atol=1e-12, err_msg=name)


def test_libcosim_matches_fmpy_with_torsion_and_friction(tmp_path):
    libcosim = pytest.importorskip("libcosimpy.CosimExecution")
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    scenario = short_stick_slip()
    path = build_fmu(tmp_path / "stick_slip.fmu", start_values=scenario_start_values(scenario))
    outputs = (
        "top_torque",
        "top_angular_velocity",
        "bit_torque",
        "bit_angular_velocity",
        "torque_on_bit",
        "bit_velocity",
        "weight_on_bit",
        "side_friction_dissipation",
    )
    step, n = 1e-2, 1500  # 15 s: the speed drops at 10 s and the string starts to stick

    def speed(t: float) -> float:
        return 10.0 if t < 10.0 else 4.0

    slave = open_slave(extract(str(path)))
    fmpy_rows = run(slave, lambda t: -855e3, n * step, step, outputs=outputs, speed=speed)[:, 1:]
    vr = slave.vr
    slave.fmu.freeInstance()
    execution = libcosim.CosimExecution.from_step_size(step_size=int(round(step * 1e9)))
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(path), instance_name="drillstring"))
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    rows = []
    for i in range(n):
        override.slave_real_values(index, [vr["top_force"], vr["top_drive_speed"]], [-855e3, speed(i * step)])
        assert execution.step(1)
        rows.append(observer.last_real_values(index, [vr[name] for name in outputs]))
    difference = np.max(np.abs(np.array(rows) - fmpy_rows), axis=0) / np.max(np.abs(fmpy_rows), axis=0)
    report("libcosim vs fmpy with torsion, max relative difference:", dict(zip(outputs, difference)))
    assert np.all(difference <= 1e-9)


def test_fmu_state_replays_a_stick_slip_identically(fmu_dir):
    well = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
    slave = open_slave(fmu_dir, torsion_start_values(well, speed=4.0) | {"cells": 200, "start_at_rest": True})
    run(slave, lambda t: -855e3, 20.0, 1e-2)
    state = slave.fmu.getFMUState()
    data = slave.fmu.serializeFMUState(state)
    outputs = ("bit_angular_velocity", "top_torque", "side_friction_dissipation", "bit_on_bottom")
    first = run(slave, lambda t: -855e3, 20.0, 1e-2, outputs=outputs, t0=20.0)
    restored = slave.fmu.deserializeFMUState(data)
    slave.fmu.setFMUState(restored)
    second = run(slave, lambda t: -855e3, 20.0, 1e-2, outputs=outputs, t0=20.0)
    slave.fmu.freeFMUState(state)
    slave.fmu.freeFMUState(restored)
    np.testing.assert_array_equal(first, second)
    assert np.any(first[:, 1] == 0.0)  # it did stick in the replayed part


@pytest.mark.parametrize(
    "values, message",
    [
        (
            {"section[1].shear_modulus": 3e11},
            "section[1].shear_modulus = 3e+11 Pa is out of range (allowed: <= section[1].youngs_modulus = 2e+11 Pa)",
        ),
        ({"section[2].outer_radius": 0.0}, "section[2].outer_radius = 0 is out of range (allowed: > 0)"),
        ({"bha_inertia": -1.0}, "bha_inertia = -1 is out of range (allowed: > 0)"),
        ({"top_drive_ki": 0.0}, "top_drive_ki = 0 is out of range (allowed: > 0 for a start in the steady state"),
        (
            {"side_friction_static": 0.2, "side_friction_kinetic": 0.3},
            "side_friction_kinetic = 0.3 is out of range (allowed: <= side_friction_static = 0.2)",
        ),
        ({"top_drive_speed": -1.0}, "top_drive_speed = -1 rad/s is out of range (allowed: finite, >= 0)"),
    ],
)
def test_bad_torsion_values_are_refused_naming_them(fmu_dir, values, message):
    slave = open_slave(fmu_dir, initialize=False)
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    slave.set_values(torsion_start_values(paper_well(), speed=5.0) | values)
    with pytest.raises(FMICallException):
        slave.fmu.exitInitializationMode()
    assert message in slave.errors()
    slave.fmu.freeInstance()
