"""The Observer FMU gives the Python StreamingReconstructor's estimates to round-off (FMI 2 and 3, with
and without torsion and low-pass), says when they are valid and which instant they are of, refuses bad
input, steps off its sample grid, and a corrupted or missing resource with a logged message, validates
and runs in libcosim."""

from __future__ import annotations

import ctypes
import struct
import zipfile
import zlib

import numpy as np
import pytest
from figures import report
from fmpy.fmi1 import FMICallException
from observer_harness import (
    BIT,
    DT,
    TOP,
    built,
    max_relative_difference,
    open_fmi3,
    reconstructor,
    reference_estimates,
    reference_intrinsic_energy,
    run_observer,
    top_signals,
    unzipped,
    window,
)

from fmu_harness import open_slave
from fmu_models.build import validate_fmu_file


@pytest.mark.parametrize("fmi_version", (2, 3))
@pytest.mark.parametrize("torsion", (False, True), ids=("axial", "torsion"))
@pytest.mark.parametrize("cutoff", ("auto", 0), ids=("lowpass", "no-lowpass"))
def test_the_fmu_gives_the_python_estimates_to_round_off(fmi_version, torsion, cutoff, tmp_path):
    inputs, expected = reference_estimates(torsion, cutoff, 300)
    out = run_observer(built(torsion, cutoff, fmi_version), fmi_version, inputs, DT, tmp_path)
    ready = ~np.isnan(expected[:, 0])
    assert np.array_equal(out["valid"], ready) and ready.sum() == 301
    columns = expected.shape[1]
    difference = max_relative_difference(out["estimates"][ready][:, :columns], expected[ready])
    report(f"observer FMI {fmi_version}, torsion {torsion}, cutoff {cutoff}: max relative difference", difference)
    assert difference < 1e-12
    assert np.all(out["estimates"][~ready] == 0.0)
    if not torsion:  # the torsional outputs of an axial build are 0
        assert out["estimates"].shape[1] > columns and np.all(out["estimates"][:, columns:] == 0.0)


@pytest.mark.parametrize("fmi_version", (2, 3))
def test_the_rock_tracker_gives_the_python_estimates_to_round_off(fmi_version, tmp_path):
    # the tracker's window is 1000 samples: three exact recomputations
    inputs, expected = reference_intrinsic_energy(3500)
    out = run_observer(built(False, "auto", fmi_version, rock_tracker=True), fmi_version, inputs, DT, tmp_path)
    ready = ~np.isnan(expected)
    assert np.array_equal(out["intrinsic_energy_valid"], ready) and ready.sum() > 2500
    difference = float(
        np.max(np.abs(out["intrinsic_energy"][ready] - expected[ready])) / np.max(np.abs(expected[ready]))
    )
    report(f"observer rock tracker FMI {fmi_version}: max relative difference", difference)
    assert difference < 1e-11
    assert np.all(out["intrinsic_energy"][~ready] == 0.0)


def test_without_the_tracker_its_outputs_are_0_and_not_valid(tmp_path):
    out = run_observer(built(False), 2, top_signals(1000, DT), DT, tmp_path)
    assert not out["intrinsic_energy_valid"].any() and np.all(out["intrinsic_energy"] == 0.0)


def test_estimate_time_is_the_sample_time_minus_the_delay(tmp_path):
    out = run_observer(built(True), 2, top_signals(50, DT), DT, tmp_path)
    delay = reconstructor(True).delay_
    np.testing.assert_allclose(out["estimate_time"], np.arange(50) * DT - delay * DT, rtol=0, atol=1e-12)


def test_calculated_parameters_are_the_reconstructions(tmp_path):
    reconstruction = reconstructor(True)
    slave = open_slave(unzipped(built(True), tmp_path))
    assert slave.fmu.getInteger([slave.vr["delay_samples"], slave.vr["window_samples"]]) == [
        reconstruction.delay_,
        window(True),
    ]
    latency, cutoff = slave.get("latency", "cutoff")
    assert latency == reconstruction.latency_ and cutoff == reconstruction.cutoff_
    slave.fmu.freeInstance()


def test_a_nan_input_is_refused_with_its_name(tmp_path):
    slave = open_slave(unzipped(built(False), tmp_path))
    with pytest.raises(FMICallException):
        slave.fmu.setReal([slave.vr["top_force"]], [float("nan")])
    assert "top_force = nan (allowed: a finite number)" in slave.errors()
    slave.fmu.freeInstance()


@pytest.mark.parametrize("fmi_version", (2, 3))
def test_a_step_off_the_sample_grid_is_refused(fmi_version, tmp_path):
    directory = unzipped(built(False, "auto", fmi_version), tmp_path)
    if fmi_version == 2:
        slave = open_slave(directory)
    else:
        slave = open_fmi3(built(False, "auto", 3), directory)
        slave.fmu.enterInitializationMode(startTime=0.0)
        slave.fmu.exitInitializationMode()
    with pytest.raises(FMICallException):
        slave.fmu.doStep(0.0, 1.5 * DT)
    assert "between the model's samples" in slave.errors() and "whole multiples of dt" in slave.errors()
    slave.fmu.doStep(0.0, 3 * DT)  # a whole multiple is fine
    slave.fmu.freeInstance()


def test_input_derivatives_are_refused(tmp_path):
    slave = open_slave(unzipped(built(False), tmp_path))
    with pytest.raises(FMICallException):
        slave.fmu.setRealInputDerivatives([slave.vr["top_force"]], [1], [1.0])
    assert "takes no derivatives" in slave.errors()
    slave.fmu.freeInstance()


def test_a_sample_interval_other_than_the_builds_is_refused(tmp_path):
    slave = open_slave(unzipped(built(False), tmp_path), initialize=False)
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    slave.set_values({"sample_interval": 2e-3})
    with pytest.raises(FMICallException):
        slave.fmu.exitInitializationMode()
    assert "sample_interval = 0.002" in slave.errors() and "this observer was built for" in slave.errors()
    slave.fmu.freeInstance()


def _corrupt(path):
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x10
    path.write_bytes(bytes(data))


def _rewritten(offset: int, value: float):
    """A damage that writes the double ``value`` at byte ``offset`` and the file's checksum anew: a resource
    whose CRC holds but whose field is out of range (docs/observer.md, "The resource file")."""

    def damage(path):
        data = bytearray(path.read_bytes())
        data[offset : offset + 8] = struct.pack("<d", value)
        data[-4:] = struct.pack("<I", zlib.crc32(bytes(data[:-4])))
        path.write_bytes(bytes(data))

    return damage


#: The byte offsets of the latency (the header's fourth double) and of the first low-pass section's a0 (its b0
#: three doubles before).
LATENCY, FIRST_A0 = 48, 56 + 3 * 8


@pytest.mark.parametrize(
    "damage, message",
    [
        (_corrupt, "checksum mismatch"),
        (lambda path: path.unlink(), "cannot be opened"),
        (_rewritten(FIRST_A0, 2.0), "low-pass section 1 has a0 = 2 (allowed: 1, normalized)"),
        (_rewritten(LATENCY, 0.0), "latency = 0 s (allowed: delay sample_interval"),
        (_rewritten(FIRST_A0 - 3 * 8, 1.0), "the low-pass passes a constant with gain"),
    ],
    ids=("corrupted", "missing", "a0", "latency", "static gain"),
)
@pytest.mark.parametrize("fmi_version", (2, 3))
def test_a_damaged_resource_is_an_error_at_initialization(damage, message, fmi_version, tmp_path):
    fmu = built(False, "auto", fmi_version)
    directory = unzipped(fmu, tmp_path)
    damage(directory / "resources" / "observer.bin")
    if fmi_version == 2:
        slave = open_slave(directory, initialize=False)
        slave.fmu.setupExperiment(startTime=0.0)
        slave.fmu.enterInitializationMode()
    else:
        slave = open_fmi3(fmu, directory)
        slave.fmu.enterInitializationMode(startTime=0.0)
    with pytest.raises(FMICallException):
        slave.fmu.exitInitializationMode()
    assert message in slave.errors() and "observer.bin" in slave.errors()
    slave.fmu.freeInstance()


def test_an_instance_without_a_resource_location_is_refused(tmp_path):
    directory = unzipped(built(False), tmp_path)
    slave = open_slave(directory, initialize=False)
    component = slave.fmu.fmi2Instantiate(
        b"again",
        1,
        slave.fmu.guid.encode(),
        b"http://example.org/resources",
        ctypes.byref(slave._callbacks),
        False,
        False,
    )
    assert component is None
    assert "is not a file: URI of a local directory" in slave.errors()
    slave.fmu.freeInstance()


@pytest.mark.parametrize("form", ("file:///{}", "file://localhost/{}", "file:/{}"))
def test_fmi2_resource_uris_are_decoded(form, tmp_path):
    directory = unzipped(built(False), tmp_path / "a dir, 100%")
    slave = open_slave(directory)  # fmpy's URI: file:///... with the space and the % percent-encoded
    assert slave.errors() == ""
    resources = (directory / "resources").as_uri().removeprefix("file:///")
    dll = slave.fmu.dll
    component = dll.fmi2Instantiate(
        b"again", 1, slave.fmu.guid.encode(), form.format(resources).encode(), ctypes.byref(slave._callbacks), 0, 0
    )
    assert component
    assert dll.fmi2SetupExperiment(component, 0, ctypes.c_double(0), ctypes.c_double(0), 0, ctypes.c_double(0)) == 0
    assert dll.fmi2EnterInitializationMode(component) == 0
    assert dll.fmi2ExitInitializationMode(component) == 0, slave.errors()
    dll.fmi2FreeInstance(component)
    slave.fmu.freeInstance()


def test_an_fmi3_instance_without_a_resource_path_is_refused(tmp_path):
    from fmpy.fmi3 import fmi3Boolean, fmi3InstanceEnvironment, fmi3ValueReference

    fmu = built(False, "auto", 3)
    slave = open_fmi3(fmu, unzipped(fmu, tmp_path))
    component = slave.fmu.fmi3InstantiateCoSimulation(
        b"again",
        slave.fmu.guid.encode(),
        None,
        *(fmi3Boolean(False),) * 4,
        (fmi3ValueReference * 0)(),
        0,
        fmi3InstanceEnvironment(),
        slave.fmu.logMessage,
        slave.fmu.intermediateUpdate,
    )
    assert not component
    assert "resourcePath is missing" in slave.errors()
    slave.fmu.freeInstance()


@pytest.mark.parametrize("fmi_version", (2, 3))
def test_fmpy_validation_reports_no_problems(fmi_version):
    fmu = built(True, "auto", fmi_version)
    assert validate_fmu_file(fmu, fmi_version) == []
    with zipfile.ZipFile(fmu) as archive:
        assert "resources/observer.bin" in archive.namelist()


def test_libcosim_loads_and_steps_it_as_fmpy_does(tmp_path):
    libcosim = pytest.importorskip("libcosimpy.CosimExecution")
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    fmu = built(False)
    samples = window(False)
    inputs = top_signals(samples + 50, DT)
    expected = run_observer(fmu, 2, inputs, DT, tmp_path, read_after_step=True)["estimates"]
    slave = open_slave(unzipped(fmu, tmp_path / "vr"), initialize=False)
    vr = slave.vr
    slave.fmu.freeInstance()
    execution = libcosim.CosimExecution.from_step_size(step_size=int(round(DT * 1e9)))
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu), instance_name="observer"))
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    rows = []
    # libcosim sets the inputs before a step and reads the outputs after it (the input held as the newest sample)
    for row in inputs:
        override.slave_real_values(index, [vr[n] for n in TOP], list(map(float, row)))
        assert execution.step(1)
        rows.append(observer.last_real_values(index, [vr[n] for n in BIT]))
    got, want = np.array(rows)[samples:], expected[samples:]
    assert max_relative_difference(got[:, :2], want[:, :2]) < 1e-12


def test_a_serialized_state_replays_identically(tmp_path):
    slave = open_slave(unzipped(built(True), tmp_path))
    inputs, top, bit = top_signals(1600, DT), [slave.vr[n] for n in TOP], [slave.vr[n] for n in BIT]

    def run(rows: np.ndarray, k0: int) -> np.ndarray:
        out = []
        for k, row in enumerate(rows, start=k0):
            slave.fmu.setReal(top, list(map(float, row)))
            out.append(slave.fmu.getReal(bit))
            slave.fmu.doStep(k * DT, DT)
        return np.array(out)

    run(inputs[:1200], 0)
    state = slave.fmu.getFMUstate()
    data = slave.fmu.serializeFMUstate(state)
    first = run(inputs[1200:], 1200)
    restored = slave.fmu.deSerializeFMUstate(data)
    slave.fmu.setFMUstate(restored)
    second = run(inputs[1200:], 1200)
    slave.fmu.freeFMUstate(state)
    slave.fmu.freeFMUstate(restored)
    slave.fmu.freeInstance()
    np.testing.assert_array_equal(first, second)
    assert np.all(first[-100:] != 0.0)  # valid by then: the replay holds estimates
