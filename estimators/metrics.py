"""Noise model and reconstruction quality (paper eqs. 42-43, docs/model.md "Noise").

* SNR (42) = a_rms^2 / sigma^2 with a_rms the standard deviation of the noise-free
  signal over the record (its fluctuation about its mean: the project's reading,
  so that the static hook load does not set the noise level).
* Q (43) = 10 log10(||y0||^2 / ||y0 - y||^2), dB; Q_ac the same with the mean of y0
  removed from the numerator only (no credit for the static part).
"""

from __future__ import annotations

import numpy as np


def noise_sigma(clean: np.ndarray, snr: float) -> float:
    """sigma = a_rms / sqrt(SNR), in the signal's unit, for white noise at ``snr`` (42)."""
    if not (np.isfinite(snr) and snr > 0.0):
        raise ValueError(f"snr = {snr!r} is out of range: allowed a finite value > 0")
    return float(np.std(clean)) / float(np.sqrt(snr))


def add_noise(clean: np.ndarray, snr: float, random_state: int | np.random.Generator | None = None) -> np.ndarray:
    """``clean`` plus independent white Gaussian noise per sample at signal-to-noise ratio ``snr`` (42)."""
    rng = np.random.default_rng(random_state)
    clean = np.asarray(clean, dtype=float)
    return clean + rng.normal(0.0, noise_sigma(clean, snr), clean.shape)


def snr(clean: np.ndarray, noisy: np.ndarray) -> float:
    """Measured a_rms^2 / sigma^2 of ``noisy`` against ``clean`` (42), dimensionless."""
    clean = np.asarray(clean, dtype=float)
    return float(np.var(clean) / np.var(np.asarray(noisy, dtype=float) - clean))


def _error_energy(truth: np.ndarray, estimate: np.ndarray) -> tuple[np.ndarray, float]:
    truth = np.asarray(truth, dtype=float)
    estimate = np.asarray(estimate, dtype=float)
    if truth.shape != estimate.shape:
        raise ValueError(f"estimate has shape {estimate.shape}: allowed the truth's shape {truth.shape}")
    return truth, float(np.sum((truth - estimate) ** 2))


def quality(truth: np.ndarray, estimate: np.ndarray) -> float:
    """Q = 10 log10(||y0||^2 / ||y0 - y||^2), dB (43)."""
    truth, error = _error_energy(truth, estimate)
    return float(10.0 * np.log10(np.sum(truth**2) / error))


def quality_ac(truth: np.ndarray, estimate: np.ndarray) -> float:
    """Q_ac = 10 log10(||y0 - mean(y0)||^2 / ||y0 - y||^2), dB: (43) without credit for the mean."""
    truth, error = _error_energy(truth, estimate)
    return float(10.0 * np.log10(np.sum((truth - truth.mean()) ** 2) / error))


def settling_time(
    t: np.ndarray, estimate: np.ndarray, target: float, start: float, end: float, tolerance: float
) -> float:
    """Time (s) from ``start`` until ``estimate`` enters and stays within ``tolerance`` (relative) of ``target``
    up to ``end`` (s): an online estimator's latency after a change at ``start``. NaN if it never settles
    there (a NaN estimate counts as outside)."""
    t = np.asarray(t, dtype=float)
    inside = np.abs(np.asarray(estimate, dtype=float) / target - 1.0) <= tolerance  # NaN compares False
    span = (t >= start) & (t < end)
    outside = np.flatnonzero(span & ~inside)
    last = int(np.flatnonzero(span)[-1]) if span.any() else -1
    if last < 0 or (outside.size and outside[-1] == last):
        return float("nan")
    first = outside[-1] + 1 if outside.size else int(np.flatnonzero(span)[0])
    return float(t[first] - start)


def stick_slip_severity(angular_velocity: np.ndarray, samples: int) -> np.ndarray:
    """The stick-slip severity (max - min) / (2 mean) of the bit angular velocity (rad/s) over the centred
    window of ``samples`` samples at each sample (the industry's index: 0 for steady rotation, 1 when the bit
    stops once per cycle and spins up to twice its mean, above 1 when it sticks); NaN where the window leaves
    the record, where it holds a NaN, or where the mean is not > 0."""
    omega = np.asarray(angular_velocity, dtype=float)
    if not (isinstance(samples, (int, np.integer)) and samples >= 1):
        raise ValueError(f"samples = {samples!r} is out of range: allowed an integer >= 1")
    out = np.full(omega.size, np.nan)
    if omega.size < samples:
        return out
    windows = np.lib.stride_tricks.sliding_window_view(omega, samples)
    mean = windows.mean(axis=1)
    spread = windows.max(axis=1) - windows.min(axis=1)
    values = np.divide(spread, 2.0 * mean, out=np.full(mean.size, np.nan), where=mean > 0.0)
    start = (samples - 1) // 2
    out[start : start + values.size] = values
    return out
