"""Noise filtering for the reconstruction: Butterworth low-pass, spectral Wiener, latency; a stream's sample step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from estimators.reconstruction.filtering import (
    MIN_NOISE_SAMPLES,
    SosStream,
    butterworth,
    default_cutoff,
    filter_delay,
    latency,
    lowpass,
    spectral_wiener,
    string_transfer_matrix,
    white_noise_variance,
)
from scenario_helpers import paper_well

DT = 1e-3


def test_default_cutoff_is_one_over_the_travel_time() -> None:
    well = paper_well()
    assert default_cutoff(well) == pytest.approx(1.0 / well.travel_time)
    assert default_cutoff(well) == pytest.approx(2.52, abs=0.01)


def test_lowpass_keeps_the_static_level_and_removes_noise() -> None:
    t = np.arange(20_000) * DT
    clean = -855e3 + 15e3 * np.sin(2 * math.pi * 0.5 * t)
    noisy = clean + np.random.default_rng(0).normal(0.0, 5e3, t.size)
    for causal in (False, True):
        filtered = lowpass(noisy, DT, 2.5, causal=causal)
        assert abs(np.mean(filtered[5000:]) - np.mean(clean[5000:])) < 200.0
        assert np.std(filtered - noisy) > 4e3  # most of the noise is gone
    zero_phase = lowpass(noisy, DT, 2.5)
    assert np.std(zero_phase[2000:-2000] - clean[2000:-2000]) < 0.05 * np.std(clean)


def test_causal_filter_delay_matches_the_group_delay() -> None:
    """A slow sine comes out of the causal filter late by sqrt(2)/(2 pi f_c)."""
    cutoff, frequency = 5.0, 0.2
    t = np.arange(40_000) * DT
    out = lowpass(np.sin(2 * math.pi * frequency * t), DT, cutoff, causal=True)
    phase = np.angle(np.sum(out[10_000:] * np.exp(-2j * math.pi * frequency * t[10_000:])))
    delay = -(phase + math.pi / 2) / (2 * math.pi * frequency)  # sin = cos shifted by pi/2
    assert delay == pytest.approx(filter_delay(cutoff), rel=0.01)
    assert latency(paper_well(), cutoff) == pytest.approx(paper_well().travel_time + filter_delay(cutoff))
    assert latency(paper_well(), None) == paper_well().travel_time


def test_bad_cutoff_is_rejected() -> None:
    with pytest.raises(ValueError, match=r"cutoff = 0.0 Hz is out of range: allowed 0 < cutoff < 500 Hz"):
        lowpass(np.zeros(100), DT, 0.0)


def test_transfer_matrix_matches_the_matrix_exponential() -> None:
    well = paper_well()
    frequency = np.array([0.0, 0.75, 2.0, 40.0])
    closed_form = string_transfer_matrix(well, frequency)
    for n, f in enumerate(frequency):
        omega = 2 * math.pi * f
        total = np.eye(2, dtype=complex)
        for s in well.sections:
            c, z, k = s.wave_speed, s.impedance, s.damping
            total = expm(np.array([[0, -1j * omega / (c * z)], [-(z / c) * (1j * omega + k), 0]]) * s.length) @ total
        np.testing.assert_allclose(closed_form[:, :, n], total, rtol=1e-12, atol=1e-12 * np.abs(total).max())


def test_white_noise_level_and_wiener_smoother() -> None:
    """Noise level from the upper band; the Wiener filter keeps a line and drops most white noise."""
    rng = np.random.default_rng(1)
    t = np.arange(20_000) * DT
    clean = 10.0 + np.sin(2 * math.pi * 1.0 * t)
    noisy = clean + rng.normal(0.0, 0.5, t.size)
    assert white_noise_variance(noisy) == pytest.approx(0.25, rel=0.05)
    level = white_noise_variance(noisy)
    smoothed = spectral_wiener(noisy, lambda size: np.full(size // 2 + 1, level), DT)
    assert np.std(smoothed - clean) < 0.15 * np.std(noisy - clean)
    assert np.std((smoothed - clean)[1000:-1000]) < 0.08 * np.std(noisy - clean)  # the ends are the weak part
    assert np.mean(smoothed) == pytest.approx(np.mean(noisy), abs=1e-3)  # the static level is kept


@pytest.mark.parametrize("cutoff", [1e-3, 1e-6])
def test_a_cutoff_too_low_for_the_sample_interval_is_refused(cutoff: float) -> None:
    """At 1 kHz a 1e-3 Hz low-pass passed a constant with gain 1 + 1.1e-6 and a 1e-6 Hz one with an infinite
    gain (its coefficients lost to round-off; the observer's bit velocity came out -0.0036 m/s for 0.01): refused
    naming the cut-off; 0.01 Hz passes a constant to 1.2e-8."""
    with pytest.raises(ValueError, match=f"cutoff = {cutoff!r} Hz is out of range for the sample interval 0.001 s"):
        butterworth(cutoff, DT)
    sos = butterworth(1e-2, DT)
    assert np.prod(sos[:, :3].sum(axis=1) / sos[:, 3:].sum(axis=1)) == pytest.approx(1.0, abs=1e-7)


def test_a_noise_level_needs_the_samples_of_its_band_quarters() -> None:
    """Under MIN_NOISE_SAMPLES the band's quarters hold under 2 bins (an empty one was a division by zero)."""
    noise = np.random.default_rng(1).normal(0.0, 0.5, MIN_NOISE_SAMPLES)
    assert white_noise_variance(noise) >= 0.0
    with pytest.raises(ValueError, match=f"len\\(signal\\) = 31 is out of range: allowed >= {MIN_NOISE_SAMPLES}"):
        white_noise_variance(noise[:-1])


def test_a_clean_record_shows_no_white_noise_floor() -> None:
    """A sine on an offset (leakage of a record whose ends do not meet) and a decaying broadband tail:
    no flat floor in the upper half of the band, level 0."""
    t = np.arange(20_001) * DT
    assert white_noise_variance(-855e3 + 15e3 * np.sin(2 * math.pi * t)) == 0.0
    tail = np.convolve(np.random.default_rng(2).standard_normal(t.size), np.exp(-np.arange(50) / 5.0), "same")
    assert white_noise_variance(tail) == 0.0


@pytest.mark.parametrize("samples", [20_001, 3_001])
def test_white_noise_is_never_taken_for_a_clean_record(samples: int) -> None:
    """400 records of a sine plus white noise: the flatness test accepts the floor of every one (its
    threshold is 6 sampling spreads of the two quarters' ratio), at the noise's level."""
    rng = np.random.default_rng(3)
    t = np.arange(samples) * DT
    levels = [white_noise_variance(np.sin(2 * math.pi * t) + rng.normal(0.0, 0.1, samples)) for _ in range(400)]
    assert min(levels) > 0.0
    assert np.mean(levels) == pytest.approx(0.01, rel=0.02)


@pytest.mark.parametrize(
    ("band", "channels"), [((0.3, 3.0), 2), ((0.8, 1.25), 5)], ids=["the direct fit's", "the joint fit's"]
)
def test_a_stream_filtered_sample_by_sample_is_sosfilt_bit_for_bit(band, channels) -> None:
    """The online fits' band-pass (a high-pass and a low-pass section, Hz) fed one sample at a time by SosStream:
    each output and the final state are those of sosfilt on the whole record, to the last bit, from rest and from
    a state of its own."""
    from scipy.signal import butter, sosfilt

    sos = np.vstack(
        [butter(2, band[0], "highpass", fs=1.0 / DT, output="sos"), butter(2, band[1], fs=1.0 / DT, output="sos")]
    )
    rng = np.random.default_rng(7)
    record = 1e5 * rng.standard_normal((channels, 5000)) + rng.uniform(-1e6, 1e6, (channels, 1))
    for start in (np.zeros((2, channels, 2)), rng.standard_normal((2, channels, 2))):
        expected, final = sosfilt(sos, record, axis=-1, zi=start)
        stream = SosStream(sos, start)
        streamed = np.column_stack([stream.step(record[:, n].tolist()) for n in range(record.shape[1])])
        np.testing.assert_array_equal(streamed, expected)
        np.testing.assert_array_equal(stream.state, final)
