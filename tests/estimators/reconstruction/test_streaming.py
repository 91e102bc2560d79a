"""Streaming reconstruction: equal to the offline backstepping result delayed by its latency."""

from __future__ import annotations

import math

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from estimators.reconstruction import reconstruct_bit, trim_samples
from estimators.reconstruction.filtering import default_cutoff, filter_delay, lowpass, string_transfer_matrix
from estimators.reconstruction.noise import TopNoise
from estimators.reconstruction.streaming import StreamingReconstructor
from scenario_helpers import paper_well

DT = 1e-3
CELLS = 100


def broadband_record(n: int = 3000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t, top force and top velocity: static levels plus white noise (the hardest case for round-off)."""
    rng = np.random.default_rng(2)
    return np.arange(n) * DT, -8.55e5 + rng.normal(0.0, 5e3, n), 0.02 + rng.normal(0.0, 0.05, n)


def stream(reconstructor: StreamingReconstructor, force: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """(bit force, bit velocity) x samples, one update per sample."""
    return np.array([reconstructor.update(f, v) for f, v in zip(force, velocity, strict=True)]).T


@pytest.mark.parametrize("cutoff", [None, 5.0], ids=["unfiltered", "causal low-pass"])
def test_stream_is_the_offline_estimate_of_the_causally_filtered_record_delayed(cutoff) -> None:
    well = paper_well()
    t, force, velocity = broadband_record()
    if cutoff is not None:
        force, velocity = (lowpass(x, DT, cutoff, causal=True) for x in (force, velocity))
    offline = reconstruct_bit(well, t, force, velocity, kernel_cells=CELLS, smoother=None)
    online = StreamingReconstructor(well, DT, kernel_cells=CELLS, cutoff=cutoff).reset()
    streamed = stream(online, *broadband_record()[1:])
    warm_up = 2 * online.delay_
    assert online.delay_ == trim_samples(well, DT) == 400
    assert np.isnan(streamed[:, :warm_up]).all() and not np.isnan(streamed[:, warm_up:]).any()
    # sample n carries the estimate of sample n - delay_: the offline window starts at sample delay_
    np.testing.assert_allclose(streamed[0, warm_up:], offline.bit_force, rtol=0.0, atol=1e-9 * 8.55e5)
    np.testing.assert_allclose(streamed[1, warm_up:], offline.bit_velocity, rtol=0.0, atol=1e-9)


def test_latency_is_the_fir_advance_plus_the_filter_group_delay() -> None:
    well = paper_well()
    online = StreamingReconstructor(well, DT, kernel_cells=CELLS, cutoff="auto").reset()
    assert online.cutoff_ == pytest.approx(default_cutoff(well))
    assert online.latency_ == pytest.approx(0.400 + filter_delay(default_cutoff(well)))
    assert online.latency_ == pytest.approx(0.489, abs=1e-3)
    assert StreamingReconstructor(well, DT, kernel_cells=CELLS).reset().latency_ == pytest.approx(0.400)


def test_streamed_estimate_lags_the_true_bit_state_by_the_latency() -> None:
    """A slow exact solution (0.1 Hz): the estimate at t is the bit state at t - latency_, to 1% of its swing."""
    well = paper_well()
    frequency = 0.1
    t = np.arange(30_000) * DT
    top = np.array([0.02 - 0.01j, 3e3 + 1e3j])  # (V, W~) at x = 0
    bottom = string_transfer_matrix(well, np.array([frequency]))[:, :, 0] @ top
    phase = lambda s: np.exp(2j * math.pi * frequency * s)  # noqa: E731
    online = StreamingReconstructor(well, DT, kernel_cells=CELLS, cutoff="auto").reset()
    streamed = stream(online, np.real(top[1] * phase(t)), np.real(top[0] * phase(t)))
    later = t > 10.0  # past the filter's start-up
    truth = np.real(np.outer(bottom, phase(t[later] - online.latency_)))
    gravity = float(well.gravity_load(well.length)[0])
    assert np.max(np.abs(streamed[0, later] - gravity - truth[1])) < 0.01 * np.abs(bottom[1])
    assert np.max(np.abs(streamed[1, later] - truth[0])) < 0.01 * np.abs(bottom[0])


def test_reset_starts_a_new_stream() -> None:
    online = StreamingReconstructor(paper_well(), DT, kernel_cells=CELLS, cutoff=5.0).reset()
    _, force, velocity = broadband_record(1000)
    first = stream(online, force, velocity)
    np.testing.assert_array_equal(stream(online.reset(), force, velocity), first)


def test_the_noise_model_needs_a_reset_and_a_reset_follows_new_parameters() -> None:
    online = StreamingReconstructor(paper_well(), DT, kernel_cells=CELLS, cutoff=5.0)
    with pytest.raises(NotFittedError, match=r"no stream yet: call reset\(\) first"):
        online.noise(TopNoise(1.0, 1.0))
    assert online.reset().cutoff_ == 5.0
    assert online.set_params(cutoff=None).reset().cutoff_ is None and online.sos_ is None


def test_streamed_torsion_is_the_offline_estimate_delayed_by_the_torsional_lead() -> None:
    """With torsion all four outputs are the offline backstepping estimates of one instant, delay_ = the
    torsional FIR's lead (642 samples at 1 kHz: travel time 0.639 s), the axial ones unchanged by it."""
    well = paper_well()
    t, force, velocity = broadband_record(4000)
    rng = np.random.default_rng(3)
    torque, omega = 4e4 + rng.normal(0.0, 2e3, t.size), 10.0 + rng.normal(0.0, 0.5, t.size)
    offline = reconstruct_bit(
        well, t, force, velocity, kernel_cells=CELLS, smoother=None, top_torque=torque, top_angular_velocity=omega
    )
    online = StreamingReconstructor(well, DT, kernel_cells=CELLS, torsion=True).reset()
    assert online.delay_ == trim_samples(well, DT, torsion=True) == 642
    streamed = np.array([online.update(*row) for row in zip(force, velocity, torque, omega, strict=True)]).T
    warm_up = 2 * online.delay_
    assert np.isnan(streamed[:, :warm_up]).all() and not np.isnan(streamed[:, warm_up:]).any()
    for row, (name, scale) in enumerate(
        [("bit_force", 8.55e5), ("bit_velocity", 1.0), ("bit_torque", 4e4), ("bit_angular_velocity", 10.0)]
    ):
        np.testing.assert_allclose(streamed[row, warm_up:], getattr(offline, name), rtol=0.0, atol=1e-9 * scale)
    with pytest.raises(ValueError, match="top_torque and top_angular_velocity"):
        online.update(0.0, 0.0)
    with pytest.raises(
        ValueError, match=r"top_velocity, top_force, top_angular_velocity, top_torque = .* allowed finite values"
    ):
        online.update(0.0, 0.0, math.nan, 10.0)


def test_streaming_refuses_a_well_with_side_friction() -> None:
    import dataclasses

    from estimators.well import SideFriction

    well = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
    with pytest.raises(ValueError, match="well.friction.static = 0.45 is out of range"):
        StreamingReconstructor(well, DT, kernel_cells=CELLS).reset()


@pytest.mark.parametrize("cutoff", [None, "auto"])
def test_a_sample_that_is_not_finite_is_refused_and_leaves_the_stream_as_it_was(cutoff) -> None:
    """A NaN top sample entered the low-pass's state (cutoff "auto"), and every later output was NaN; now it is
    refused naming the fields, as OnlineDirectEstimator.update does, and the stream goes on as if it had not come:
    its outputs are those of the record without that sample."""
    well = paper_well()
    _, force, velocity = broadband_record(1500)
    online = StreamingReconstructor(well, DT, kernel_cells=CELLS, cutoff=cutoff).reset()
    head = stream(online, force[:700], velocity[:700])
    for bad in (math.nan, math.inf):
        with pytest.raises(ValueError, match=r"top_velocity, top_force = \(.*\) is out of range: allowed finite"):
            online.update(bad, velocity[700])
    with pytest.raises(ValueError, match=r"top_velocity, top_force = \(nan, .*\) is out of range"):
        online.update(force[700], math.nan)
    tail = stream(online, force[700:], velocity[700:])
    expected = stream(online.reset(), force, velocity)
    np.testing.assert_array_equal(np.hstack([head, tail]), expected)
    assert not np.isnan(tail[:, -1]).any()


def test_a_sample_interval_not_under_the_travel_time_is_refused() -> None:
    """dt = 1 s (times in ms read as s) was accepted; the rule of the measurement files refuses it, naming dt."""
    with pytest.raises(ValueError, match=r"dt = 1.0 is out of range: allowed 1e-06 s <= dt < 0.396 s"):
        StreamingReconstructor(paper_well(), 1.0, kernel_cells=CELLS).reset()


@pytest.mark.parametrize("cutoff", [0.0, True])
def test_a_cutoff_that_is_no_frequency_is_refused(cutoff) -> None:
    with pytest.raises(ValueError, match=rf"cutoff = {cutoff!r} is out of range"):
        StreamingReconstructor(paper_well(), DT, kernel_cells=CELLS, cutoff=cutoff).reset()
