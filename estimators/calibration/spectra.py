"""The measured top admittance's data: the spectra of a periodic drive's steady response, and their noise.

A drive of period P (a PRBS, or sines at harmonics of 1/P) makes the string's response
periodic once the start-up transient has decayed; over a whole number of periods the DFT of
the two top signals then obeys V_k = Y(i 2 pi k / P) W_k exactly (no leakage, no window),
at the harmonics k / P the drive excites. :func:`periodic_spectra` averages the last
``periods`` whole periods after ``settle`` seconds (which divides the noise's variance by the
number of periods) and keeps the excited harmonics of a band.

The period is a time, not a number of samples: a rig's acquisition clock is not synchronised with
its drive, so P / dt is generally not a whole number (10.22 s is 9980.47 samples of 1.024 ms). The
lines are evaluated at the harmonics k / P themselves (:func:`harmonic_lines`, a chirp z-transform)
on the whole samples nearest whole periods: a window that misses them by a fraction of a sample
leaks that fraction of one sample's value into the lines, against the periods' P / dt samples
(hence the signals' means, which would leak most, are taken out first). Where P / dt is whole,
this is the FFT of the averaged period, as before.

Noise (:func:`record_noise`): additive white noise on each top signal, of the variance
:func:`estimators.reconstruction.filtering.white_noise_variance` measures in the upper half of
the band (where the string's signals are negligible); on the averaged period's DFT (unnormalised,
n_P samples) each line's noise is complex Gaussian of variance n_P sigma^2 / periods. A signal
without white noise (a clean simulation) gets instead the variance of its periods about their
mean over the record's second half (:func:`_repetition_variance`, periods that do not start on a
sample aligned in phase): how far the record repeats itself, the finest difference the fit can
resolve in it.

Excited lines: the harmonics where the drive's line power exceeds both :data:`LINE_SNR` times
its noise and :data:`LINE_FLOOR` times the strongest line (a line 40 dB below the drive carries
next to no information, and a noise-free record would otherwise pass round-off).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.signal import czt

from estimators.checks import record_step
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
        return AdmittanceData(
            self.frequency[keep],
            self.force[keep],
            self.velocity[keep],
            self.force_noise,
            self.velocity_noise,
            self.period,
            self.periods,
            self.start,
        )


def detect_period(top_force: np.ndarray, dt: float) -> float:
    """The top force's period in seconds, dt the sample interval (s).

    Whole samples first: the first repetition (beyond the autocorrelation's main lobe) within 10 % of the best
    one, if that reaches :data:`PERIODIC`; ValueError when the force does not repeat within half the record (no
    periodic drive). A rig's acquisition clock is not synchronised with its drive, so the period is generally no
    whole number of samples: it is then refined (:func:`_fractional_lag`) at the largest multiple q of that lag
    within half the record, to the fraction of a sample where the record's parts q periods apart agree best, and
    divided by q (the error of that place divided by q too)."""
    x = np.asarray(top_force, dtype=float) - float(np.mean(top_force))
    n = x.size
    power = np.abs(np.fft.rfft(x, 2 * n)) ** 2
    r = np.fft.irfft(power)[: n // 2 + 1]
    if not r[0] > 0.0:
        raise ValueError('top_force is constant: allowed a periodic drive (e.g. [input] kind = "prbs")')
    r = r / r[0] * n / (n - np.arange(r.size))  # unbiased: each lag over the samples it has
    lag = _whole_period(r, n, dt)
    q = (r.size - 2) // lag
    around = np.arange(q * lag - q, min(q * lag + q, r.size - 2) + 1)
    peak = int(around[np.argmax(r[around])])
    return _fractional_lag(x, power, peak) / q * dt


def _whole_period(r: np.ndarray, n: int, dt: float) -> int:
    """The period in whole samples from the normalised unbiased autocorrelation ``r`` of an ``n``-sample record
    (lags 0 to n/2): see :func:`detect_period`."""
    below = np.flatnonzero(r < PERIODIC)
    if below.size == 0:
        raise ValueError(
            "top_force: its autocorrelation stays above 0.5 over half the record: allowed a drive "
            "that repeats at least twice in the record"
        )
    lags = np.arange(below[0], r.size)
    best = float(np.max(r[lags]))
    if best < PERIODIC:
        raise ValueError(
            f"top_force does not repeat within half the record ({n * dt:g} s): its autocorrelation "
            f"reaches {best:.2f} at most, allowed a periodic drive (>= {PERIODIC}), e.g. [input] kind = "
            '"prbs" repeated at least twice'
        )
    candidates = lags[r[lags] >= 0.9 * best]
    # the first repetition: the run of consecutive lags from the first candidate on
    breaks = np.flatnonzero(np.diff(candidates) > 1)
    run = candidates[: breaks[0] + 1] if breaks.size else candidates
    # the period within that run that repeats best over all its multiples in half the record (a flat peak, a
    # sine's, would otherwise be placed to a sample or two by the noise)
    scores = [float(np.mean(r[np.arange(lag, r.size, lag)])) for lag in run]
    return int(run[int(np.argmax(scores))])


def _fractional_lag(x: np.ndarray, power: np.ndarray, peak: int) -> float:
    """The lag tau (samples, within one of ``peak``) at which the record x repeats best: the largest correlation
    coefficient rho(tau) = c(tau) / sqrt(E_head(tau) E_tail(tau)) of its first and its last n - tau samples.
    c is the autocorrelation, between integer lags its trigonometric interpolation from ``power`` (the
    periodogram of x's 2n-sample zero-padded rfft): c(tau) = (1 / 2n) sum_k w_k P_k cos(pi k tau / n), w_k = 2
    but at 0 and n; E_head and E_tail are the energies of the two parts, linear between integer lags. By
    Cauchy-Schwarz rho <= 1, with equality exactly where the parts are equal: at a whole number of periods, with
    no bias from the record's ends (a sine's flat peak moved by them when divided by n - tau instead)."""
    n = x.size
    k = np.arange(power.size)
    weights = np.where((k == 0) | (k == n), 1.0, 2.0) * power / (2 * n)
    energy = np.concatenate(([0.0], np.cumsum(x**2)))  # energy[m]: of the first m samples

    def minus_rho(tau: float) -> float:
        head = np.interp(n - tau, np.arange(n + 1), energy)
        tail = energy[-1] - np.interp(tau, np.arange(n + 1), energy)
        return -float(np.dot(weights, np.cos(np.pi * k * tau / n))) / math.sqrt(head * tail)

    return float(
        minimize_scalar(minus_rho, bounds=(peak - 1.0, peak + 1.0), method="bounded", options={"xatol": 1e-6}).x
    )


def harmonic_lines(signal: np.ndarray, dt: float, period: float, count: int) -> np.ndarray:
    """X_k = sum_m x_m e^(-i 2 pi k m dt / P), k = 0 .. count - 1: the unnormalised DFT of ``signal`` (sampled at
    dt s, its first sample at m = 0) at the harmonics k / P of the period P (s), which need not be a whole number
    of samples (a chirp z-transform; the FFT's bins when it is)."""
    return czt(np.asarray(signal, dtype=float), count, np.exp(-2j * np.pi * dt / period), 1.0)


def _fluctuation(signal: np.ndarray) -> np.ndarray:
    """``signal`` less its mean: a window a fraction of a sample off whole periods leaks that fraction of its
    mean into every line (the hook load's -855 kN against lines of a few kN), and none of its zero-mean part's."""
    return signal - float(np.mean(signal))


def whole_periods(samples: int, per_period: float) -> tuple[int, int]:
    """(periods, their samples): the most whole periods of ``per_period`` samples (a real number) whose rounded
    length round(periods per_period) fits in ``samples``."""
    periods = int((samples + 0.5) // per_period)
    while periods > 0 and round(periods * per_period) > samples:
        periods -= 1
    return periods, round(periods * per_period)


def excited_lines(
    frequency: np.ndarray, force: np.ndarray, force_noise: float, band: tuple[float, float]
) -> np.ndarray:
    """Mask of the lines in ``band`` (Hz, the zero frequency excluded) whose drive power |W|^2 exceeds
    :data:`LINE_SNR` times its noise and :data:`LINE_FLOOR` times the strongest line's."""
    power = np.abs(force) ** 2
    in_band = (frequency >= band[0]) & (frequency <= band[1]) & (frequency > 0.0)
    strongest = float(np.max(power[in_band])) if in_band.any() else 0.0
    return in_band & (power > LINE_SNR * force_noise) & (power > LINE_FLOOR * strongest)


def record_noise(
    top_force: np.ndarray,
    top_velocity: np.ndarray,
    dt: float,
    period: float,
    white: tuple[float, float] | None = None,
) -> tuple[float, float]:
    """Per-sample noise variances of the top force (N^2) and velocity ((m/s)^2), dt the sample interval and
    ``period`` the drive's (s): see the module docstring; ``white``: the two signals' white-noise levels if the
    caller has them (:func:`estimators.reconstruction.filtering.white_noise_variance`). ValueError for a clean
    record with fewer than two whole periods in its second half."""
    if white is None:
        white = (white_noise_variance(top_force), white_noise_variance(top_velocity))
    levels = []
    for name, signal, level in (("top_force", top_force, white[0]), ("top_velocity", top_velocity, white[1])):
        signal = np.asarray(signal, dtype=float)
        if level == 0.0:
            level = _repetition_variance(name, signal, dt, period)
        levels.append(max(level, (ROUND_OFF * float(np.std(signal))) ** 2))
    return levels[0], levels[1]


def _repetition_variance(name: str, signal: np.ndarray, dt: float, period: float) -> float:
    """The per-sample variance of the whole periods of the record's second half about their mean (ValueError
    naming ``name`` with fewer than two).

    Each period's lines at f_k = k / P, k = 0 .. N / 2 (:func:`harmonic_lines` on the N = round(P / dt) samples
    from the one nearest its start t_j), are moved to t_j by the phase e^(-i 2 pi f_k (t_m - t_j)), which aligns
    periods that do not start on a sample; by Parseval the variance is sum over the periods and the lines of
    c_k |X_k - mean|^2 / (N^2 (periods - 1)), c_k = 2 but at 0 and N / 2 (the negative frequencies), on a whole
    number of samples per period that of the periods' own samples."""
    per_period = period / dt
    signal = _fluctuation(signal)
    periods = whole_periods(signal.size - signal.size // 2, per_period)[0]
    if periods < 2:
        raise ValueError(
            f"{name} shows no white noise (a clean record?) and its second half holds "
            f"{periods} whole period(s): allowed at least 2, whose differences give the "
            "level the fit can resolve"
        )
    samples = round(per_period)
    k = np.arange(samples // 2 + 1)
    weights = np.where((k == 0) | (2 * k == samples), 1.0, 2.0)
    lines = []
    for j in range(periods):
        begin = signal.size - (periods - j) * per_period  # the period's start, in samples
        first = min(round(begin), signal.size - samples)
        lines.append(
            harmonic_lines(signal[first : first + samples], dt, period, k.size)
            * np.exp(-2j * np.pi * k * (first - begin) / per_period)
        )
    lines = np.array(lines)
    return float(np.sum(weights * np.abs(lines - lines.mean(axis=0)) ** 2) / (samples**2 * (periods - 1)))


def periodic_spectra(
    t: np.ndarray,
    top_force: np.ndarray,
    top_velocity: np.ndarray,
    period: float,
    settle: float,
    band: tuple[float, float],
    noise: tuple[float, float],
) -> AdmittanceData:
    """The excited lines in ``band`` (Hz) of the average of the record's last whole periods of ``period`` s that
    start ``settle`` s or more after its first sample; ``noise``: the per-sample variances of :func:`record_noise`.

    The periods are a window of round(periods P / dt) samples ending with the record, its lines at the harmonics
    k / P (:func:`harmonic_lines`) divided by the number of periods: the average period's DFT. It is exact (no
    leakage) when a period is a whole number of samples; otherwise the window misses whole periods by at most
    half a sample, which leaks at most half of one sample's value into each line, against the periods P / dt
    samples that make it."""
    dt = record_step(t)
    n = t.size
    first = math.ceil(settle / dt - 1e-9)
    periods, samples = whole_periods(n - first, period / dt)
    if periods < 1:
        needed = (first - 1) * dt + period  # the last sample of a window of P / dt samples from the first
        raise ValueError(
            f"the record is {(n - 1) * dt:g} s long: allowed at least {needed:g} s, the "
            f"start-up transient ({settle:.3g} s, skipped) and one period of the drive "
            f"({period:g} s)"
        )
    start = n - samples
    count = math.floor(band[1] * period) + 1
    w, v = (
        harmonic_lines(_fluctuation(np.asarray(x, dtype=float)[start:]), dt, period, count) / periods
        for x in (top_force, top_velocity)
    )
    frequency = np.arange(count) / period
    force_noise, velocity_noise = (samples / periods * level / periods for level in noise)
    keep = excited_lines(frequency, w, force_noise, band)
    return AdmittanceData(frequency[keep], w[keep], v[keep], force_noise, velocity_noise, period, periods, start * dt)
