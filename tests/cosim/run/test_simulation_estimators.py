"""The paper's estimators inside the co-simulation: ``[estimators]`` in a scenario, run by ``simulate``."""

from __future__ import annotations

import re

import numpy as np
import pytest

from cosim.run.simulation import simulate
from cosim.scenarios.loader import parse_scenario
from cosim.scenarios.schema import SchemaError
from estimators.direct import OnlineDirectEstimator
from estimators.metrics import quality_ac
from estimators.reconstruction import reconstruct_bit
from scenario_helpers import small_data

CELLS = 100


def scenario(duration: float = 4.0, sensors: bool = False, **estimators):
    data = small_data(duration=duration, cells=CELLS, overrides={"estimators": estimators})
    if not sensors:
        del data["sensors"]
    return parse_scenario(data, "estimators scenario")


def test_streamed_estimate_is_the_offline_estimate_delayed(fmu_path):
    """Noise-free, no low-pass: sample for sample the offline backstepping estimate, `delay_` samples late."""
    result = simulate(scenario(streaming={"cutoff": 0, "kernel_cells": CELLS}), fmu_path)
    delay = round(result.latency / result.scenario.step)
    streamed = np.array([result.streamed["bit_force_estimate"], result.streamed["bit_velocity_estimate"]])
    assert np.isnan(streamed[:, : 2 * delay]).all() and not np.isnan(streamed[:, 2 * delay :]).any()
    np.testing.assert_array_equal(result.measured["top_force"], result.signals["top_force"])  # no sensors
    offline = reconstruct_bit(
        result.scenario.well,
        result.signals["t"],
        result.measured["top_force"],
        result.measured["top_velocity"],
        kernel_cells=CELLS,
        smoother=None,
    )
    np.testing.assert_allclose(streamed[0, 2 * delay :], offline.bit_force, rtol=0.0, atol=1e-3)
    np.testing.assert_allclose(streamed[1, 2 * delay :], offline.bit_velocity, rtol=0.0, atol=1e-9)


def test_streamed_estimate_lags_by_the_predicted_latency(fmu_path):
    """SNR 5 sensors (a_rms from the pilot run), causal low-pass: the shift that best aligns the streamed
    bit velocity with the truth is the latency the reconstruction predicts (FIR advance + group delay)."""
    result = simulate(
        scenario(duration=6.0, sensors=True, streaming={"cutoff": "auto", "kernel_cells": CELLS}), fmu_path
    )
    noise = result.measured["top_velocity"] - result.sampled["top_velocity"]
    assert np.var(result.sampled["top_velocity"]) / np.var(noise) == pytest.approx(5.0, rel=0.1)
    step = result.scenario.step
    valid = np.flatnonzero(np.isfinite(result.streamed["bit_velocity_estimate"]))[500:]  # past the filter's start
    lags = np.arange(round(0.3 / step), round(0.7 / step))
    scores = [
        quality_ac(result.signals["bit_velocity"][valid - lag], result.streamed["bit_velocity_estimate"][valid])
        for lag in lags
    ]
    best = lags[int(np.argmax(scores))] * step
    assert best == pytest.approx(result.latency, abs=0.01)  # the group delay is exact only at f -> 0
    assert result.summary()["bit_velocity_q_ac"][0] == pytest.approx(max(scores), abs=1.0)


def test_tracker_follows_a_formation_change_noise_free(fmu_path):
    """Sandstone -> granite at 8 s, window 4 s: within 2 % of each rock once the window holds only it. The FMU
    at the paper's 500 cells: at 100, its numerical diffusion alone moves granite's eps by 3 %."""
    data = small_data(
        duration=16.0,
        cells=500,
        overrides={
            "rock.changes": [{"time": 8.0, "name": "granite"}],
            "estimators": {"streaming": {"cutoff": 0, "kernel_cells": CELLS}, "tracker": {"window": 4.0}},
        },
    )
    del data["sensors"]
    result = simulate(parse_scenario(data, "formation change"), fmu_path)
    t, eps = result.signals["t"], result.streamed["intrinsic_energy_estimate"]
    settled = result.latency + 4.0 + 3.0  # the window, and the band-pass's memory (exp(-1.33 t)) below 2 %
    before = (t > settled) & (t < 8.0)
    after = t > 8.0 + settled
    assert np.all(np.abs(eps[before] / 57e6 - 1.0) < 0.02), eps[before].min()
    assert np.all(np.abs(eps[after] / 175e6 - 1.0) < 0.02), (eps[after].min(), eps[after].max())
    figures = result.summary()
    assert figures["intrinsic_energy_estimate_before_changes"][0][0] == pytest.approx(57e6, rel=0.02)
    assert figures["intrinsic_energy_true"][0] == 175e6


def test_with_torsion_the_tracker_takes_the_bits_speed_as_the_top_drives(fmu_path):
    """The bit turns with the string at the top drive's 10 rad/s, not at the axial model's bit.omega = 5 rad/s
    (which the tracker took: -52 % in the default scenario): noise-free, within 2 % of sandstone's eps once the
    window is full. A varying setpoint is refused when the file is read."""
    estimators = {"streaming": {"cutoff": 0, "kernel_cells": CELLS}, "tracker": {"window": 4.0}}
    twisting = {"torsion": {"enabled": True}, "top_drive": {"speed": 10.0}, "estimators": estimators}
    data = small_data(duration=12.0, cells=500, overrides=twisting)
    del data["sensors"]
    result = simulate(parse_scenario(data, "torsion"), fmu_path)
    assert result.scenario.well.bit.omega == 5.0
    t, eps = result.signals["t"], result.streamed["intrinsic_energy_estimate"]
    settled = t > result.latency + 4.0 + 3.0
    assert np.all(np.abs(eps[settled] / 57e6 - 1.0) < 0.02), (eps[settled].min(), eps[settled].max())
    steps = {"kind": "steps", "initial": 10.0, "times": [5.0], "values": [8.0]}
    with pytest.raises(SchemaError, match=r"\[estimators.tracker\] with torsion and a \[top_drive\] speed of kind"):
        parse_scenario(small_data(overrides={**twisting, "top_drive": {"speed": steps}}))


def test_tracker_block_equals_the_estimator_on_the_streamed_record(fmu_path):
    result = simulate(
        scenario(duration=6.0, streaming={"cutoff": 0, "kernel_cells": CELLS}, tracker={"window": 2.0}), fmu_path
    )
    force, velocity = result.streamed["bit_force_estimate"], result.streamed["bit_velocity_estimate"]
    finite = np.isfinite(force)
    offline = OnlineDirectEstimator(result.scenario.well, result.scenario.step, 2.0).track(
        result.signals["t"][finite], force[finite], velocity[finite]
    )
    np.testing.assert_array_equal(result.streamed["intrinsic_energy_estimate"][finite], offline)


def test_record_reconstruction_is_the_batch_reconstruction_of_the_measurements(fmu_path):
    result = simulate(scenario(sensors=True, record={"kernel_cells": CELLS}), fmu_path)
    bit = result.record["record"]
    batch = reconstruct_bit(
        result.scenario.well,
        result.signals["t"],
        result.measured["top_force"],
        result.measured["top_velocity"],
        kernel_cells=CELLS,
    )
    np.testing.assert_array_equal(bit.bit_force, batch.bit_force)
    assert {"record_bit_force_q_ac", "record_bit_velocity_q_ac"} <= set(result.summary())


def test_swd_on_the_geophone_record(fmu_path):
    """Noise-free geophones through sandstone: Algorithm 1 returns the rock's Vp and Vs (the record's truth)."""
    result = simulate(scenario(duration=6.0, swd={"window": 5.0}, record={"kernel_cells": CELLS}), fmu_path)
    figures = result.summary()
    assert figures["swd_vp"][0] == pytest.approx(2710.0, rel=0.01)
    assert figures["swd_vs"][0] == pytest.approx(1500.0, rel=0.01)


@pytest.mark.parametrize(
    ("estimators", "fragment"),
    [
        ({"tracker": {}}, "[estimators.tracker] needs [estimators.streaming]"),
        ({"kalman": {}}, "unknown estimator 'kalman'"),
        ({"streaming": {"cutoff": "fast"}}, "cutoff = 'fast' is out of range"),
        ({"record": {"smoother": "wiener", "cutoff": 2.0}}, "allowed one of them"),
        ({"streaming": {}, "tracker": {"band": [3.0, 0.3]}}, "band = [3.0, 0.3]"),
        ({"network": {}}, "missing key 'model'"),
    ],
    ids=["tracker alone", "unknown", "bad cutoff", "smoother and cutoff", "band order", "no model"],
)
def test_bad_estimator_tables_name_the_key(estimators, fragment):
    with pytest.raises(SchemaError) as error:
        scenario(**estimators)
    assert fragment in str(error.value)


def test_swd_needs_the_final_rocks_velocities(fmu_path):
    data = small_data(
        duration=6.0,
        cells=CELLS,
        overrides={"rock.changes": [{"time": 2.0, "intrinsic_energy": 100e6}], "estimators": {"swd": {"window": 3.0}}},
    )
    with pytest.raises(ValueError, match=r"the \[\[rock.changes\]\] at 2 s has no vp and vs"):
        simulate(parse_scenario(data, "no velocities"), fmu_path)


@pytest.mark.parametrize(
    ("window", "fragment"),
    [
        (3.0, "window = 3.0 is out of range: allowed >= 3.792 s"),
        (7.0, "window = 7 s is out of range: allowed at most the run's 6 s"),
    ],
)
def test_swd_window_is_checked_before_the_run(fmu_path, window, fragment):
    with pytest.raises(ValueError, match=re.escape(fragment)):
        simulate(scenario(duration=6.0, swd={"window": window}), fmu_path)
