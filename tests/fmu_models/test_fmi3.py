"""The FMI 3.0 Co-Simulation FMU: the same model and variables as the FMI 2.0 one,
validated by fmpy, giving the same outputs, with FMU states and errors of its own API."""

from __future__ import annotations

import math
import re
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave, fmi3Error

from cosim.run.plant import default_fmu
from fmu_harness import open_slave, run
from fmu_models.build import validate_fmu_file
from fmu_models.drillstring.spec import SPEC
from fmu_models.generate import included_files

OUTPUTS = ("top_velocity", "top_force_applied", "bit_force", "bit_velocity", "weight_on_bit", "depth_of_cut")


def sine(t: float) -> float:
    return -855e3 + 4e3 * math.sin(2 * math.pi * t)


@pytest.fixture(scope="module")
def fmu3_dir(tmp_path_factory):
    return extract(str(default_fmu(fmi_version=3)), unzipdir=str(tmp_path_factory.mktemp("fmu3")))


class Slave3:
    """An initialized FMI 3 instance with its log."""

    def __init__(self, unzipped: str, start_values: dict | None = None, initialize: bool = True):
        md = read_model_description(unzipped)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[tuple[int, str]] = []
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="DrillString", instanceName="fmi3")
        self.fmu.instantiate(
            logMessage=lambda env, status, category, message: self.messages.append((status, message.decode()))
        )
        if initialize:
            self.fmu.enterInitializationMode(startTime=0.0)
            for name, value in (start_values or {}).items():
                self.fmu.setFloat64([self.vr[name]], [value])
            self.fmu.exitInitializationMode()

    def run(self, duration: float, step: float, t0: float = 0.0) -> np.ndarray:
        vr_out = [self.vr[n] for n in OUTPUTS]
        rows = []
        for i in range(int(round(duration / step))):
            t = t0 + i * step
            self.fmu.setFloat64([self.vr["top_force"]], [sine(t)])
            self.fmu.doStep(t, step)
            rows.append(self.fmu.getFloat64(vr_out))
        return np.array(rows)

    def errors(self) -> str:
        return "\n".join(text for status, text in self.messages if status >= fmi3Error)


def test_fmpy_validation_reports_no_problems():
    assert validate_fmu_file(default_fmu(fmi_version=3)) == []


def test_fmi3_fmu_holds_binary_sources_and_build_description():
    with zipfile.ZipFile(default_fmu(fmi_version=3)) as fmu:
        names = set(fmu.namelist())
        build_description = fmu.read("sources/buildDescription.xml").decode()
    assert "binaries/x86_64-linux/DrillString.so" in names
    for source in (*included_files(SPEC), "fmi3_functions.c", "model_variables.h", "model_variant_data.h"):
        assert f"sources/{source}" in names
    # One translation unit (it includes the others), and no library to link: not even libm.
    assert re.findall(r'<SourceFile name="([^"]+)"/>', build_description) == ["fmi3_functions.c"]
    assert "<Library" not in build_description


def test_fmi3_and_fmi2_give_the_same_outputs(fmu_dir, fmu3_dir):
    slave2 = open_slave(fmu_dir)
    fmi2 = run(slave2, sine, 2.0, 1e-3, outputs=OUTPUTS)[:, 1:]
    fmi3 = Slave3(fmu3_dir).run(2.0, 1e-3)
    np.testing.assert_array_equal(fmi3, fmi2)


def test_fmi3_time_is_the_independent_variable(fmu3_dir):
    slave = Slave3(fmu3_dir)
    slave.run(0.25, 0.05)
    assert slave.fmu.getFloat64([slave.vr["time"], slave.vr["bit_velocity"]])[0] == pytest.approx(0.25)


def test_fmi3_state_serialization_replays_identically(fmu3_dir):
    slave = Slave3(fmu3_dir)
    slave.run(0.5, 1e-3)
    data = slave.fmu.serializeFMUState(slave.fmu.getFMUState())
    first = slave.run(0.5, 1e-3, t0=0.5)
    state = slave.fmu.deserializeFMUState(data)
    slave.fmu.setFMUState(state)
    slave.fmu.freeFMUState(state)
    second = slave.run(0.5, 1e-3, t0=0.5)
    np.testing.assert_array_equal(first, second)


def test_fmi3_bad_parameter_is_refused_with_a_message(fmu3_dir):
    slave = Slave3(fmu3_dir, initialize=False)
    slave.fmu.enterInitializationMode(startTime=0.0)
    slave.fmu.setFloat64([slave.vr["section[2].area"]], [0.0])
    with pytest.raises(FMICallException):
        slave.fmu.exitInitializationMode()
    assert "section[2].area = 0 is out of range" in slave.errors()


def test_fmi3_step_before_initialization_is_refused(fmu3_dir):
    slave = Slave3(fmu3_dir, initialize=False)
    with pytest.raises(FMICallException):
        slave.fmu.doStep(0.0, 1e-3)
    assert "fmi3DoStep must not be called in state 'instantiated'" in slave.errors()
