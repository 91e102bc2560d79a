"""FMU state: run, save, run on, restore, run on again gives identical outputs, in
memory (get/set) and through the serialized bytes (serialize/deserialize), also into a
fresh instance; fmi2Reset returns to the start values."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from fmu_harness import open_slave, run


def sine(t: float) -> float:
    return -855e3 + 12e3 * math.sin(2 * math.pi * 0.9 * t)


def test_get_and_set_state_replays_identically(fmu_dir):
    slave = open_slave(fmu_dir)
    run(slave, sine, 1.0, 1e-3)
    state = slave.fmu.getFMUState()
    first = run(slave, sine, 1.0, 1e-3, t0=1.0)
    slave.fmu.setFMUState(state)
    second = run(slave, sine, 1.0, 1e-3, t0=1.0)
    slave.fmu.freeFMUState(state)
    np.testing.assert_array_equal(first, second)


def test_serialized_state_restores_into_a_new_instance(fmu_dir):
    slave = open_slave(fmu_dir, {"cells": 300, "rock_intrinsic_energy": 11e6})
    run(slave, sine, 0.7, 1e-3)
    state = slave.fmu.getFMUState()
    data = slave.fmu.serializeFMUState(state)
    slave.fmu.freeFMUState(state)
    first = run(slave, sine, 0.5, 1e-3, t0=0.7)

    other = open_slave(fmu_dir)  # default parameters: the state carries the run's own
    restored = other.fmu.deserializeFMUState(data)
    other.fmu.setFMUState(restored)
    other.fmu.freeFMUState(restored)
    second = run(other, sine, 0.5, 1e-3, t0=0.7)
    np.testing.assert_array_equal(first, second)


def test_corrupt_serialized_state_is_rejected(fmu_dir):
    slave = open_slave(fmu_dir)
    state = slave.fmu.getFMUState()
    data = bytearray(slave.fmu.serializeFMUState(state))
    data[0] ^= 0xFF
    with pytest.raises(FMICallException):
        slave.fmu.deserializeFMUState(bytes(data))
    assert "not a state of this DrillString version" in slave.errors()


def test_reset_returns_to_start_values_and_runs_again(fmu_dir):
    slave = open_slave(fmu_dir)
    first = run(slave, sine, 0.5, 1e-3)
    slave.fmu.reset()
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    slave.fmu.exitInitializationMode()
    second = run(slave, sine, 0.5, 1e-3)
    np.testing.assert_array_equal(first, second)


def test_instances_in_one_process_are_independent(fmu_dir):
    a = open_slave(fmu_dir)
    b = open_slave(fmu_dir, {"rock_intrinsic_energy": 175e6})
    alone = run(open_slave(fmu_dir), sine, 0.5, 1e-3)
    interleaved = np.empty_like(alone)
    for i in range(len(alone)):
        for s in (a, b):
            s.fmu.setReal([s.vr["top_force"]], [sine(i * 1e-3)])
            s.fmu.doStep(i * 1e-3, 1e-3)
        interleaved[i, 0] = (i + 1) * 1e-3
        interleaved[i, 1:] = a.get("top_velocity", "top_force_applied", "bit_force", "bit_velocity",
                                    "weight_on_bit", "depth_of_cut", "string_kinetic_energy",
                                    "string_strain_energy")
    np.testing.assert_array_equal(alone, interleaved)
