"""The measured top admittance's data: the spectra of a periodic drive's steady response, and their noise.

A drive of period P (a PRBS, or sines at harmonics of 1/P) makes the string's response
periodic once the start-up transient has decayed; over a whole number of periods the DFT of
the two top signals then obeys V_k = Y(i 2 pi k / P) W_k exactly (no leakage, no window),
at the harmonics k / P the drive excites. :func:`periodic_spectra` averages the last
``periods`` whole periods after ``settle`` seconds (which divides the noise's variance by the
number of periods) and keeps the excited harmonics of a band.

Noise (:func:`record_noise`): additive white noise on each top signal, of the variance
:func:`estimators.reconstruction.filtering.white_noise_variance` measures in the upper half of
the band (where the string's signals are negligible); on the averaged period's DFT (unnormalised,
n_P samples) each line's noise is complex Gaussian of variance n_P sigma^2 / periods. A signal
without white noise (a clean simulation) gets instead the variance of its periods about their
mean over the record's second half: how far the record repeats itself, the finest difference
the fit can resolve in it.

Excited lines: the harmonics where the drive's line power exceeds both :data:`LINE_SNR` times
its noise and :data:`LINE_FLOOR` times the strongest line (a line 40 dB below the drive carries
next to no information, and a noise-free record would otherwise pass round-off).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from estimators.reconstruction.filtering import white_noise_variance

#: A line is used when its drive power is this many times its noise power ...
LINE_SNR = 10.0
#: ... and at least this fraction of the strongest line's.
LINE_FLOOR = 1e-4
#: Normalised autocorrelation a repetition of the top force must reach to count as its period.
PERIODIC = 0.5
#: The noise level of a signal is at least this fraction of its standard deviation (double precision's
#: reach, well above its 1e-16: the fit's weights stay finite).
ROUND_OFF = 1e-12


@dataclass(frozen=True)
class AdmittanceData:
    """The averaged period's excited lines: frequency (Hz), W and V (the unnormalised DFT of the top force, N,
    and of the top velocity, m/s, over one period), their noise variances per line (N^2, (m/s)^2), the period (s),
    the number of periods averaged and the time the first of them starts (s, from the record's start)."""

    frequency: np.ndarray
    force: np.ndarray
    velocity: np.ndarray
    force_noise: float
    velocity_noise: float
    period: float
    periods: int
    start: float

    def band(self, high: float) -> AdmittanceData:
        """The lines up to ``high`` Hz."""
        keep = self.frequency <= high
        return AdmittanceData(self.frequency[keep], self.force[keep], self.velocity[keep], self.force_noise,
                              self.velocity_noise, self.period, self.periods, self.start)


def detect_period(top_force: np.ndarray, dt: float) -> int:
    """The top force's period in samples: the first repetition (beyond the autocorrelation's main lobe)
    within 10 % of the best one, if that reaches :data:`PERIODIC`; ValueError when the force does not repeat
    within half the record (no periodic drive)."""
    x = np.asarray(top_force, dtype=float) - float(np.mean(top_force))
    n = x.size
    spectrum = np.fft.rfft(x, 2 * n)
    r = np.fft.irfft(np.abs(spectrum) ** 2)[: n // 2 + 1]
    if not r[0] > 0.0:
        raise ValueError("top_force is constant: allowed a periodic drive (e.g. [input] kind = \"prbs\")")
    r = r / r[0] * n / (n - np.arange(r.size))  # unbiased: each lag over the samples it has
    below = np.flatnonzero(r < PERIODIC)
    if below.size == 0:
        raise ValueError("top_force: its autocorrelation stays above 0.5 over half the record: allowed a drive "
                         "that repeats at least twice in the record")
    lags = np.arange(below[0], r.size)
    best = float(np.max(r[lags]))
    if best < PERIODIC:
        raise ValueError(f"top_force does not repeat within half the record ({n * dt:g} s): its autocorrelation "
                         f"reaches {best:.2f} at most, allowed a periodic drive (>= {PERIODIC}), e.g. [input] kind = "
                         "\"prbs\" repeated at least twice")
    candidates = lags[r[lags] >= 0.9 * best]
    # the first repetition: the run of consecutive lags from the first candidate on
    breaks = np.flatnonzero(np.diff(candidates) > 1)
    run = candidates[: breaks[0] + 1] if breaks.size else candidates
    # the period within that run that repeats best over all its multiples in half the record (a flat peak, a
    # sine's, would otherwise be placed to a sample or two by the noise)
    scores = [float(np.mean(r[np.arange(lag, r.size, lag)])) for lag in run]
    return int(run[int(np.argmax(scores))])


def excited_lines(frequency: np.ndarray, force: np.ndarray, force_noise: float,
                  band: tuple[float, float]) -> np.ndarray:
    """Mask of the lines in ``band`` (Hz, the zero frequency excluded) whose drive power |W|^2 exceeds
    :data:`LINE_SNR` times its noise and :data:`LINE_FLOOR` times the strongest line's."""
    power = np.abs(force) ** 2
    in_band = (frequency >= band[0]) & (frequency <= band[1]) & (frequency > 0.0)
    strongest = float(np.max(power[in_band])) if in_band.any() else 0.0
    return in_band & (power > LINE_SNR * force_noise) & (power > LINE_FLOOR * strongest)


def record_noise(top_force: np.ndarray, top_velocity: np.ndarray, period: int) -> tuple[float, float]:
    """Per-sample noise variances of the top force (N^2) and velocity ((m/s)^2): see the module docstring.
    ValueError for a clean record with fewer than two whole periods in its second half."""
    levels = []
    for name, signal in (("top_force", top_force), ("top_velocity", top_velocity)):
        signal = np.asarray(signal, dtype=float)
        level = white_noise_variance(signal)
        if level == 0.0:
            periods = (signal.size // 2) // period
            if periods < 2:
                raise ValueError(f"{name} shows no white noise (a clean record?) and its second half holds "
                                 f"{periods} whole period(s): allowed at least 2, whose differences give the "
                                 "level the fit can resolve")
            tail = signal[signal.size - periods * period :].reshape(periods, period)
            level = float(np.sum((tail - tail.mean(axis=0)) ** 2) / (period * (periods - 1)))
        levels.append(max(level, (ROUND_OFF * float(np.std(signal))) ** 2))
    return levels[0], levels[1]


def periodic_spectra(t: np.ndarray, top_force: np.ndarray, top_velocity: np.ndarray, period: int, settle: float,
                     band: tuple[float, float], noise: tuple[float, float]) -> AdmittanceData:
    """The excited lines in ``band`` (Hz) of the average of the record's last whole periods (``period`` samples)
    that start ``settle`` s or more after its first sample; ``noise``: the per-sample variances of
    :func:`record_noise`."""
    dt = float(t[1] - t[0])
    n = t.size
    first = math.ceil(settle / dt - 1e-9)
    periods = (n - first) // period
    if periods < 1:
        needed = (first + period - 1) * dt
        raise ValueError(f"the record is {(n - 1) * dt:g} s long: allowed at least {needed:g} s, the "
                         f"start-up transient ({settle:.3g} s, skipped) and one period of the drive "
                         f"({period * dt:g} s)")
    start = n - periods * period
    force = np.asarray(top_force, dtype=float)[start:].reshape(periods, period).mean(axis=0)
    velocity = np.asarray(top_velocity, dtype=float)[start:].reshape(periods, period).mean(axis=0)
    frequency = np.fft.rfftfreq(period, dt)
    w, v = np.fft.rfft(force), np.fft.rfft(velocity)
    force_noise, velocity_noise = (period * level / periods for level in noise)
    keep = excited_lines(frequency, w, force_noise, band)
    return AdmittanceData(frequency[keep], w[keep], v[keep], force_noise, velocity_noise, period * dt, periods,
                          start * dt)
