"""FMU state: run, save, run on, restore, run on again gives identical outputs, in
memory (get/set) and through the serialized bytes (serialize/deserialize), also into a
fresh instance and from a build with other start values; a corrupted serialized state
is refused, field by field, with a message (random corruptions: test_fmu_fuzz.py);
fmi2Reset returns to the start values."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

from cosim.run.plant import default_fmu
from fmu_harness import decode_state, encode_state, open_slave, run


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


def _replace(fields: dict, name: str, index: int, value) -> dict:
    """fields with element ``index`` of the array ``name`` set to value."""
    values = list(fields[name])
    values[index] = value
    return fields | {name: tuple(values)}


def _corruptions(md) -> dict:
    """name -> (make the corrupted bytes from (good bytes, decoded fields), the message it must get)."""
    real = {v.name: i for i, v in enumerate(v for v in md.modelVariables if v.type == "Real")}
    integer = {v.name: i for i, v in enumerate(v for v in md.modelVariables if v.type == "Integer")}
    sealed = lambda change: lambda data, f: encode_state(md, change(f))  # noqa: E731
    return {
        "magic": (lambda data, f: bytes([data[0] ^ 0xFF]) + data[1:], "are not a serialized DrillString state"),
        "empty": (lambda data, f: b"", "the 0 bytes are not a serialized DrillString state"),
        "truncated": (lambda data, f: data[:-1], "but its header says"),
        "extended": (lambda data, f: data + bytes(8), "but its header says"),
        "flipped value": (lambda data, f: data[:-100] + bytes([data[-100] ^ 1]) + data[-99:], "checksum"),
        "other build": (sealed(lambda f: f | {"fingerprint": b"0123456789abcdef"}), "of another DrillString build"),
        "other format": (sealed(lambda f: f | {"version": f["version"] + 1}), "of another DrillString build"),
        "unknown state": (sealed(lambda f: f | {"state": 7}), "state = 7 is none of the slave's states"),
        # the case: stepping on a model that was never built
        "step without model": (sealed(lambda f: f | {"initialized": 0}), "state 'step complete' with initialized = 0"),
        "flag": (sealed(lambda f: f | {"stop_time_defined": 2}), "stop_time_defined = 2 (allowed: 0 or 1)"),
        "boolean": (sealed(lambda f: _replace(f, "booleans", 0, 2)), "start_at_rest = 2 (allowed: 0 or 1)"),
        "steps": (sealed(lambda f: f | {"steps": f["steps"] + 1}), "does not match time"),
        "time": (sealed(lambda f: f | {"time": math.nan}), "(allowed: finite, start <= time"),
        "past stop": (sealed(lambda f: f | {"stop_time_defined": 1, "stop_time": f["time"] / 2}), "past stopTime"),
        "input": (sealed(lambda f: _replace(f, "reals", real["top_force"], math.inf)), "top_force = inf"),
        "input slope": (sealed(lambda f: _replace(f, "inputs", 0, math.nan)), "the derivatives of top_force"),
        "state value": (sealed(lambda f: _replace(f, "values", 3, math.nan)), "model state value 3 = nan"),
        "parameter": (
            sealed(lambda f: _replace(f, "reals", real["section[1].length"], -1.0)),
            "its parameters build no model: invalid parameter: section[1].length = -1",
        ),
        "grid": (
            sealed(lambda f: _replace(f, "integers", integer["cells"], 400)),
            "values; the grid of its parameters has",
        ),
        "array length": (sealed(lambda f: _replace(f, "lengths", 0, 2**62)), "do not fill its"),
    }


@pytest.mark.parametrize("corruption", list(_corruptions(read_model_description(str(default_fmu())))))
def test_corrupted_serialized_state_is_refused_with_a_message(fmu_dir, corruption):
    md = read_model_description(str(fmu_dir))
    make, message = _corruptions(md)[corruption]
    slave = open_slave(fmu_dir)
    run(slave, sine, 0.1, 1e-3)
    state = slave.fmu.getFMUState()
    data = bytes(slave.fmu.serializeFMUState(state))
    slave.fmu.freeFMUState(state)
    assert encode_state(md, decode_state(md, data)) == data  # the test's own reading of the layout
    with pytest.raises(FMICallException):
        slave.fmu.deserializeFMUState(make(data, decode_state(md, data)))
    assert message in slave.errors()
    assert run(slave, sine, 0.01, 1e-3, t0=0.1).shape == (10, 9)  # the instance is untouched


def test_serialized_state_moves_between_builds_with_other_start_values(fmu_dir, tmp_path):
    """The state fingerprint is of the sources and the table: start values may differ."""
    from fmpy import extract

    from fmu_models.build import build_fmu

    other = open_slave(extract(str(build_fmu(start_values={"cells": 321})), unzipdir=str(tmp_path)))
    run(other, sine, 0.2, 1e-3)
    state = other.fmu.getFMUState()
    data = other.fmu.serializeFMUState(state)
    first = run(other, sine, 0.1, 1e-3, t0=0.2)
    slave = open_slave(fmu_dir)
    restored = slave.fmu.deserializeFMUState(data)
    slave.fmu.setFMUState(restored)
    np.testing.assert_array_equal(run(slave, sine, 0.1, 1e-3, t0=0.2), first)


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
        interleaved[i, 1:] = a.get(
            "top_velocity",
            "top_force_applied",
            "bit_force",
            "bit_velocity",
            "weight_on_bit",
            "depth_of_cut",
            "string_kinetic_energy",
            "string_strain_energy",
        )
    np.testing.assert_array_equal(alone, interleaved)
