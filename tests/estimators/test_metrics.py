"""Noise model (42) and reconstruction quality (43)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from estimators.metrics import add_noise, noise_sigma, quality, quality_ac, snr


def test_quality_of_a_known_error() -> None:
    truth = np.array([3.0, 4.0, 3.0, 4.0])
    estimate = truth + np.array([0.1, -0.1, 0.1, -0.1])
    assert quality(truth, estimate) == pytest.approx(10 * math.log10(50.0 / 0.04))
    assert quality_ac(truth, estimate) == pytest.approx(10 * math.log10(1.0 / 0.04))


def test_quality_ac_gives_no_credit_for_the_mean() -> None:
    t = np.linspace(0.0, 1.0, 1001)
    truth = 1e3 + np.sin(2 * math.pi * t)
    estimate = 1e3 + 0.9 * np.sin(2 * math.pi * t)
    assert quality(truth, estimate) > 70.0
    assert quality_ac(truth, estimate) == pytest.approx(20.0, abs=0.01)


def test_noise_level_is_set_by_the_fluctuation_not_the_static_level() -> None:
    """a_rms is the standard deviation (docs/model.md, "Noise"): a 15 kN sine on -855 kN at SNR 5."""
    t = np.arange(100_000) * 1e-3
    clean = -855e3 + 15e3 * np.sin(2 * math.pi * t)
    assert noise_sigma(clean, 5.0) == pytest.approx(15e3 / math.sqrt(2 * 5.0), rel=1e-4)
    noisy = add_noise(clean, 5.0, random_state=3)
    assert snr(clean, noisy) == pytest.approx(5.0, rel=0.02)
    np.testing.assert_array_equal(noisy, add_noise(clean, 5.0, random_state=3))


def test_bad_arguments_are_rejected() -> None:
    with pytest.raises(ValueError, match=r"snr = 0.0 is out of range: allowed a finite value > 0"):
        add_noise(np.ones(3), 0.0)
    with pytest.raises(ValueError, match=r"estimate has shape \(2,\): allowed the truth's shape \(3,\)"):
        quality(np.ones(3), np.ones(2))


def test_stick_slip_severity_of_known_signals() -> None:
    """(max - min) / (2 mean) over a centred window: 0 for steady rotation, a / m for m + a sin over whole
    periods, 1 for a bit that stops and spins up to twice its mean; NaN where the window leaves the record."""
    from estimators.metrics import stick_slip_severity

    t = np.arange(0.0, 20.0, 0.01)
    np.testing.assert_allclose(stick_slip_severity(np.full(t.size, 7.0), 101)[50:-50], 0.0)
    sine = stick_slip_severity(5.0 + 2.0 * np.sin(2 * np.pi * t / 4.0), 400)  # whole periods of 4 s
    np.testing.assert_allclose(sine[np.isfinite(sine)], 0.4, atol=1e-4)
    assert np.isnan(sine[:199]).all() and np.isnan(sine[-200:]).all() and np.isfinite(sine[199:-200]).all()
    stops = stick_slip_severity(5.0 - 5.0 * np.cos(2 * np.pi * t / 4.0), 400)
    np.testing.assert_allclose(stops[np.isfinite(stops)], 1.0, atol=1e-4)
    with pytest.raises(ValueError, match="samples = 0"):
        stick_slip_severity(t, 0)
