"""Records quantised by their sensor coarser than their resolution floor: found, and dequantised before the
reconstruction (estimators.reconstruction.quantisation).

The records are the FMU's (the default scenario's first 20 s, and 20 s of the calibration's PRBS drive of the
same well), quantised as the project's own sensor quantises (cosim.engine.sensor.Sensor, its resolution); the
quality is Q_ac (estimators.metrics) of the default reconstruction's bit force and velocity against the FMU's,
with and without the dequantisation (reconstructor.dequantised replaced by the identity: the code before it).
"""

from __future__ import annotations

import numpy as np
import pytest
from figures import report

import estimators.reconstruction.reconstructor as reconstructor
from cosim.engine.sensor import Sensor
from cosim.scenarios.loader import load_scenario
from cosim.studies.mismatch.user import calibration_scenario
from estimators.metrics import quality_ac
from estimators.reconstruction import BitReconstructor
from estimators.reconstruction.quantisation import dequantised, quantisation_step

DT = 1e-3


def simulated(scenario):
    """t, top force, top velocity, bit force, bit velocity of a noise-free FMU run of ``scenario``."""
    from cosim.run.simulation import simulate

    result = simulate(scenario, progress=False)
    s = result.signals
    return s["t"], result.sampled["top_force"], result.sampled["top_velocity"], s["bit_force"], s["bit_velocity"]


@pytest.fixture(scope="module")
def default_record():
    scenario = load_scenario().with_overrides({"simulation.duration": 20.0})
    return scenario.well, simulated(scenario)


@pytest.fixture(scope="module")
def prbs_record():
    scenario = calibration_scenario(load_scenario(), duration=20.0)
    return scenario.well, simulated(scenario)


def quantise(signal: np.ndarray, step: float) -> np.ndarray:
    return Sensor(quantization=step, rate=1.0 / DT).measure(np.arange(signal.size) * DT, signal)[1]


def qualities(case, force, velocity, monkeypatch=None) -> np.ndarray:
    """Q_ac (dB) of the default reconstruction's bit force and velocity from ``force``, ``velocity``; with
    ``monkeypatch``, without the dequantisation."""
    well, (t, _, _, bit_force, bit_velocity) = case
    if monkeypatch is not None:
        monkeypatch.setattr(reconstructor, "dequantised", lambda signal, dt: signal)
    e = BitReconstructor(well).fit(t).reconstruct(t, force, velocity)
    if monkeypatch is not None:
        monkeypatch.undo()
    return np.array(
        [
            quality_ac(np.interp(e.t, t, bit_force), e.bit_force),
            quality_ac(np.interp(e.t, t, bit_velocity), e.bit_velocity),
        ]
    )


def test_the_step_of_a_quantised_record_is_found(default_record):
    """The hook load in steps of 500 N, on a lattice offset from 0, or written in kN to one decimal and read back
    (steps of 100 N, each off by its decimal round-off): its step; the record itself, with white noise, written to
    0.1 N, quantised to 16 bits over its swing (both under the resolution floor) or held constant: none."""
    force = default_record[1][1]
    assert quantisation_step(quantise(force, 500.0)) == 500.0
    assert quantisation_step(np.round((force - 123.4) / 500.0) * 500.0 + 123.4) == pytest.approx(500.0, rel=1e-9)
    in_kn = np.array([float(f"{x / 1e3:.1f}") for x in force]) * 1e3
    assert quantisation_step(in_kn) == pytest.approx(100.0, rel=1e-9)
    noisy = Sensor(snr=5.0, rate=1.0 / DT, seed=(0, 0)).measure(np.arange(force.size) * DT, force)[1]
    decimal = np.array([float(f"{x:.1f}") for x in force])
    sixteen_bits = quantise(force, float(np.ptp(force)) / 2**16)
    for signal in (force, noisy, decimal, sixteen_bits, np.full(force.size, -855e3)):
        assert quantisation_step(signal) == 0.0


@pytest.mark.parametrize("step", [100.0, 500.0, 2000.0])
def test_a_dequantised_record_stays_in_its_cells(default_record, step):
    """Every sample of the dequantised hook load within half a step of the recorded one (a record the sensor
    could have written), and nearer the true force than the record: its rms error under half the record's."""
    force = default_record[1][1]
    recorded = quantise(force, step)
    estimate = dequantised(recorded, DT)
    assert np.max(np.abs(estimate - recorded)) <= 0.5 * step * (1 + 1e-12)
    error, raw = np.std(estimate - force), np.std(recorded - force)
    report(f"{step:g} N steps: the hook load's rms error {raw:.1f} N recorded, {error:.1f} N dequantised")
    assert error < 0.5 * raw


@pytest.mark.parametrize(
    ("force_step", "velocity_step", "gain"),
    [(100.0, 1e-4, 10.0), (500.0, 1e-4, 9.0), (2000.0, 1e-3, 5.0)],
)
def test_coarse_steps_of_the_top_signals_are_taken_out(default_record, monkeypatch, force_step, velocity_step, gain):
    """The hook load in steps of ``force_step`` N and the hook speed in ``velocity_step`` m/s: the default
    reconstruction's bit force and velocity gain at least ``gain`` dB of Q_ac over the code without the
    dequantisation. Measured (bit force, bit velocity): 28.3, 29.6 -> 41.7, 41.4 dB; 12.0, 13.5 -> 22.7, 30.4 dB;
    1.9, -1.3 -> 12.4, 5.1 dB (the hook speed's 0.1 mm/s steps are under its resolution floor, left as they are)."""
    _, (_, force, velocity, _, _) = default_record
    recorded = quantise(force, force_step), quantise(velocity, velocity_step)
    before = qualities(default_record, *recorded, monkeypatch)
    after = qualities(default_record, *recorded)
    report(f"{force_step:g} N, {velocity_step:g} m/s: Q_ac {np.round(before, 1)} dB before, {np.round(after, 1)} dB")
    assert np.all(after >= before + gain), (before, after)


@pytest.mark.parametrize("step", [100.0, 500.0, 2000.0])
def test_a_drive_that_holds_its_levels_is_not_dequantised(prbs_record, monkeypatch, step):
    """The calibration's PRBS drive (the hook load held between its switches) in steps of ``step`` N: the
    dequantised record leaves the recorded one by more than an error uniform over a cell (1.4-1.9 times q^2/12;
    dequantised, the bit force lost 9 dB at 500 N), so the record is kept as it is and the reconstruction is the
    code's without the dequantisation, to the last bit."""
    _, (_, force, velocity, _, _) = prbs_record
    recorded = quantise(force, step)
    assert quantisation_step(recorded) == step
    assert dequantised(recorded, DT) is recorded
    before = qualities(prbs_record, recorded, velocity, monkeypatch)
    np.testing.assert_array_equal(qualities(prbs_record, recorded, velocity), before)


def test_a_noisy_quantised_record_is_left_to_the_smoother(default_record, monkeypatch):
    """White noise at SNR 5 before steps of 500 N: the noise is the larger error, the record is not dequantised,
    and the reconstruction is the one without dequantisation, to the last bit."""
    _, (t, force, velocity, _, _) = default_record
    noisy = Sensor(snr=5.0, rate=1.0 / DT, quantization=500.0, seed=(1, 0)).measure(t, force)[1]
    assert quantisation_step(noisy) == 500.0
    np.testing.assert_array_equal(dequantised(noisy, DT), noisy)
    np.testing.assert_array_equal(
        qualities(default_record, noisy, velocity), qualities(default_record, noisy, velocity, monkeypatch)
    )


@pytest.mark.parametrize(
    "rpm",
    [[60.0, 80.0, 100.0, 80.0, 120.0], [20.0, 22.0]],
    ids=["a staircase of setpoints", "a kick of 10 % and back"],
)
def test_set_levels_are_not_dequantised(rpm):
    """A top-drive speed held at setpoints (rpm, 4 s each) lies on a lattice, trivially, but is exact: the
    dequantisation would round its steps off and leave it by 0.02-0.08 of q^2/12 (an error uniform over a cell:
    0.60-0.96 on the quantised hook loads above), so the record is kept as it is."""
    speed = np.repeat(np.array(rpm) * 2 * np.pi / 60, 4000)
    assert quantisation_step(speed) > 0.0
    assert dequantised(speed, DT) is speed
