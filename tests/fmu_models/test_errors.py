"""Bad parameters and calls out of order: fmi2Error with a logged message naming the
variable or the call, never a crash and never a NaN output."""

from __future__ import annotations

import ctypes
import math

import pytest
from fmpy.fmi1 import FMICallException

from fmu_harness import open_slave

BAD_PARAMETERS = [
    ({"section[1].length": 0.0}, "section[1].length = 0 is out of range"),
    ({"section[2].length": -5.0}, "section[2].length = -5 is out of range"),
    ({"section[2].area": 0.0}, "section[2].area = 0 is out of range"),
    ({"section[1].youngs_modulus": -1.0}, "section[1].youngs_modulus"),
    ({"section[1].damping": -0.1}, "section[1].damping = -0.1 is out of range"),
    ({"n_sections": 9}, "n_sections = 9 is out of range (allowed: 1 to 8)"),
    ({"n_sections": 0}, "n_sections = 0 is out of range"),
    ({"n_survey": 65}, "n_survey = 65 is out of range (allowed: 1 to 64)"),
    ({"survey[3].md": 900.0}, "survey[3].md = 900 m is out of range (allowed: > survey[2].md = 1000 m"),
    ({"survey[2].inclination": 4.0}, "survey[2].inclination = 4 rad is out of range (allowed: 0 to pi)"),
    ({"mud_density": 8000.0}, "mud_density = 8000 kg/m3 is out of range (allowed: below section[1].density"),
    ({"bha_mass": 0.0}, "bha_mass = 0 is out of range"),
    ({"bit_radius": -0.1}, "bit_radius = -0.1 is out of range"),
    ({"cells": 1}, "cells = 1 is out of range"),
    ({"cells": 10_000_000}, "cells = 10000000 is out of range"),
    ({"bit_omega": 0.0}, "bit_omega = 0 rad/s is out of range"),
    ({"rock_intrinsic_energy": -1.0}, "rock_intrinsic_energy = -1 Pa is out of range"),
    (
        {"rock_intrinsic_energy": 0.0, "section[1].damping": 0.0, "section[2].damping": 0.0},
        "rock_intrinsic_energy = 0 Pa and section[i].damping = 0 in every section: the steady start has nothing to "
        "resist the top force",
    ),
    ({"bit_law": 2}, "bit_law = 2 is out of range (allowed: 0 to 1: 0 linear, 1 regenerative)"),
    ({"bit_law": 1}, "bit_law = 1 (regenerative) is out of range without torsion"),
    ({"bit_blades": 0}, "bit_blades = 0 is out of range (allowed: 1 to 64)"),
    ({"top_boundary": -1}, "top_boundary = -1 is out of range (allowed: 0 to 1: 0 force, 1 velocity)"),
    ({"top_drive_mode": 2}, "top_drive_mode = 2 is out of range (allowed: 0 to 1: 0 PI controller, 1 imposed"),
    ({"bit_contact_stress": -1.0}, "bit_contact_stress = -1 is out of range (allowed: >= 0)"),
    ({"bit_wear_flat_length": -1e-3}, "bit_wear_flat_length = -0.001 is out of range (allowed: >= 0)"),
    ({"bit_friction_coefficient": -0.1}, "bit_friction_coefficient = -0.1 is out of range (allowed: >= 0)"),
    ({"bit_geometry": -2.0}, "bit_geometry = -2 is out of range (allowed: >= 0)"),
    ({"top_drive_torque_max": -5.0}, "top_drive_torque_max = -5 is out of range (allowed: >= 0)"),
    ({"top_drive_power_max": -5.0}, "top_drive_power_max = -5 is out of range (allowed: >= 0)"),
    ({"drawworks_stiffness": -1.0}, "drawworks_stiffness = -1 is out of range (allowed: >= 0)"),
    ({"drawworks_mass": -1.0}, "drawworks_mass = -1 is out of range (allowed: >= 0)"),
]


@pytest.mark.parametrize("values, message", BAD_PARAMETERS, ids=[next(iter(v)) for v, _ in BAD_PARAMETERS])
def test_bad_parameter_fails_exit_initialization_with_a_message(fmu_dir, values, message):
    slave = open_slave(fmu_dir, initialize=False)
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    slave.set_values(values)
    with pytest.raises(FMICallException):
        slave.fmu.exitInitializationMode()
    assert message in slave.errors()
    # The instance stays usable: reset brings back the valid start values.
    slave.fmu.reset()
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    slave.fmu.exitInitializationMode()
    slave.fmu.doStep(0.0, 1e-3)
    assert all(math.isfinite(v) for v in slave.get("top_velocity", "bit_force", "bit_velocity"))


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("name", ["section[1].length", "top_force", "survey[2].md"])
def test_non_finite_value_is_rejected_by_set_real(fmu_dir, name, value):
    slave = open_slave(fmu_dir, initialize=False)
    with pytest.raises(FMICallException):
        slave.set_values({name: value})
    assert f"fmi2SetReal: {name} = " in slave.errors()
    assert "(allowed: a finite number)" in slave.errors()


def test_nan_input_during_the_run_is_rejected_and_outputs_stay_finite(fmu_dir):
    slave = open_slave(fmu_dir)
    slave.fmu.doStep(0.0, 1e-3)
    with pytest.raises(FMICallException):
        slave.set_values({"top_force": math.nan})
    assert "top_force = nan" in slave.errors()
    assert all(math.isfinite(v) for v in slave.get("top_velocity", "bit_force"))


def test_zero_bit_speed_during_the_run_fails_the_step(fmu_dir):
    slave = open_slave(fmu_dir)
    slave.fmu.doStep(0.0, 1e-3)
    slave.set_values({"bit_omega": 0.0})
    with pytest.raises(FMICallException):
        slave.fmu.doStep(1e-3, 1e-3)
    assert "fmi2DoStep: invalid input: bit_omega = 0 rad/s is out of range" in slave.errors()


@pytest.mark.parametrize("way_out", [{"start_at_rest": True}, {"section[2].damping": 1e-3}])
def test_a_start_without_rock_nor_damping_runs_from_rest_or_with_some_damping(fmu_dir, way_out):
    """The steady-start check refuses only what has no steady state: from rest, or with one section's damping,
    the FMU starts and steps (the bit then drills through no rock: the top force accelerates the string)."""
    values = {"rock_intrinsic_energy": 0.0, "section[1].damping": 0.0, "section[2].damping": 0.0} | way_out
    slave = open_slave(fmu_dir, start_values=values)
    slave.fmu.doStep(0.0, 0.1)
    (velocity,) = slave.fmu.getReal([slave.vr["bit_velocity"]])
    assert math.isfinite(velocity)


def test_fixed_parameter_cannot_change_after_initialization(fmu_dir):
    slave = open_slave(fmu_dir)
    with pytest.raises(FMICallException):
        slave.set_values({"section[1].length": 1500.0})
    assert "section[1].length is a fixed parameter and cannot be changed after initialization" in slave.errors()


@pytest.mark.parametrize("name", ["bit_force", "travel_time"])
def test_outputs_and_calculated_parameters_cannot_be_set(fmu_dir, name):
    slave = open_slave(fmu_dir, initialize=False)
    with pytest.raises(FMICallException):
        slave.set_values({name: 1.0})
    assert f"{name} is an" in slave.errors()


def test_unknown_value_reference(fmu_dir):
    slave = open_slave(fmu_dir)
    with pytest.raises(FMICallException):
        slave.fmu.getReal([999])
    assert "fmi2GetReal: unknown value reference 999" in slave.errors()


def test_do_step_before_initialization(fmu_dir):
    slave = open_slave(fmu_dir, initialize=False)
    with pytest.raises(FMICallException):
        slave.fmu.doStep(0.0, 1e-3)
    assert "fmi2DoStep must not be called in state 'instantiated'" in slave.errors()


def test_exit_initialization_without_entering(fmu_dir):
    slave = open_slave(fmu_dir, initialize=False)
    with pytest.raises(FMICallException):
        slave.fmu.exitInitializationMode()
    assert "fmi2ExitInitializationMode must not be called in state 'instantiated'" in slave.errors()


def test_setup_experiment_after_initialization(fmu_dir):
    slave = open_slave(fmu_dir)
    with pytest.raises(FMICallException):
        slave.fmu.setupExperiment(startTime=0.0)
    assert "fmi2SetupExperiment must not be called in state 'step complete'" in slave.errors()


def test_output_before_initialization_mode(fmu_dir):
    slave = open_slave(fmu_dir, initialize=False)
    with pytest.raises(FMICallException):
        slave.get("bit_force")
    assert "fmi2GetReal must not be called in state 'instantiated'" in slave.errors()


def test_outputs_in_initialization_mode_follow_the_values_set(fmu_dir):
    slave = open_slave(fmu_dir, initialize=False)
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    (sandstone,) = slave.get("bit_velocity")
    slave.set_values({"rock_intrinsic_energy": 11e6})
    (sand,) = slave.get("bit_velocity")
    assert sand > 3 * sandstone > 0


def test_do_step_at_the_wrong_time(fmu_dir):
    slave = open_slave(fmu_dir)
    with pytest.raises(FMICallException):
        slave.fmu.doStep(0.5, 1e-3)
    assert "currentCommunicationPoint = 0.5 s, but the FMU is at 0 s" in slave.errors()
    slave.fmu.doStep(0.0, 1e-3)  # nothing changed: the right call still works


@pytest.mark.parametrize("start", [1e6, 1.7e9])
def test_do_step_at_the_wrong_time_long_after_time_zero(fmu_dir, start):
    """The clock's tolerance is the round-off of the run, not 1e-9 of the start time (which let a run started
    at 1e6 s take a point 0.9 ms off, more than an internal step, and one at a date in seconds 1.7 s off);
    an importer's running sum of its steps is still its own time."""
    slave = open_slave(fmu_dir, start_time=start)
    with pytest.raises(FMICallException):
        slave.fmu.doStep(start + 0.9e-3, 1e-3)
    assert f"currentCommunicationPoint = {start + 0.9e-3!r} s" in slave.errors()
    t = start
    for _ in range(50):
        slave.fmu.doStep(t, 1e-3)
        t += 1e-3


@pytest.mark.parametrize("step", [0.0, -1e-3, math.nan])
def test_do_step_with_a_bad_step_size(fmu_dir, step):
    slave = open_slave(fmu_dir)
    with pytest.raises(FMICallException):
        slave.fmu.doStep(0.0, step)
    assert "communicationStepSize" in slave.errors()


def test_do_step_past_the_stop_time(fmu_dir):
    slave = open_slave(fmu_dir, stop_time=0.01)
    slave.fmu.doStep(0.0, 0.01)
    with pytest.raises(FMICallException):
        slave.fmu.doStep(0.01, 0.01)
    assert "goes past stopTime" in slave.errors()


def test_terminate_then_step(fmu_dir):
    slave = open_slave(fmu_dir)
    slave.fmu.terminate()
    with pytest.raises(FMICallException):
        slave.fmu.doStep(0.0, 1e-3)
    assert "fmi2DoStep must not be called in state 'terminated'" in slave.errors()


def test_model_exchange_calls_are_refused(fmu_dir):
    slave = open_slave(fmu_dir)
    enter_event_mode = slave.fmu.dll.fmi2EnterEventMode
    enter_event_mode.argtypes = [ctypes.c_void_p]
    enter_event_mode.restype = ctypes.c_int
    assert enter_event_mode(slave.fmu.component) == 3  # fmi2Error
    assert "Co-Simulation FMU only" in slave.errors()
