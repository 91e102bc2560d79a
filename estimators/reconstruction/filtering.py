"""Noise reduction for the bit-state reconstruction, and the latency it adds.

* The paper's 2nd-order Butterworth low-pass of the top measurements (section 6.1):
  zero phase (forward-backward, ``sosfiltfilt``) on a recorded window, causal
  (``sosfilt``) when streaming.
* A spectral Wiener smoother of the reconstructed bit signals (records only): white
  noise levels measured on the top signals (:func:`noise_to_smooth`: above their resolution) are
  carried to the bit by the string's exact transfer matrix
  (:func:`string_transfer_matrix`); the gain follows from the record's own
  periodogram (:func:`spectral_wiener`). Neither uses the bit-rock law.

Default cut-off, from the string's physics: the string with a heavy BHA rings near
the quarter-wave frequencies (2n - 1) / (4 T) of the whole string, T the one-way
travel time (paper's case: 0.63, 1.9, 3.2 Hz for T = 0.396 s, against simulated
resonances near 0.75 and 2 Hz), and the paper's input sits between the first two.
:func:`default_cutoff` keeps the first ``modes`` of them and puts the cut-off half a
mode spacing above the last one: f_c = (2 modes) / (4 T) = modes / (2 T); the
default two modes give f_c = 1 / T (2.5 Hz for the paper's case). It is a rule for
inputs below the second string mode; inputs at higher frequencies need a higher
cut-off (pass ``cutoff`` explicitly).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.fft import irfft, next_fast_len, rfft
from scipy.ndimage import uniform_filter1d
from scipy.signal import butter, sosfilt, sosfiltfilt, sosfreqz

from estimators.checks import require
from estimators.reconstruction.waves import WaveSection
from estimators.well import Well

#: Butterworth order (the paper's choice).
ORDER = 2
#: Axial modes kept by the default cut-off.
DEFAULT_MODES = 2
#: White-noise level taken from the periodogram above this fraction of the Nyquist frequency.
NOISE_BAND = 0.5
#: The low-pass must pass a constant with gain 1 to this (a hook load of 855 kN to 0.9 N).
STATIC_GAIN = 1e-6
#: The fewest samples a white-noise level is measured on: the periodogram's upper half (NOISE_BAND) in quarters of
#: at least 2 bins (n / 16 >= 2).
MIN_NOISE_SAMPLES = 32
#: For a floor to count as white noise, the mean powers of the lowest and highest quarters of that band must
#: agree within this many times their sampling spread (6: a noise record fails once in 5e8).
NOISE_FLATNESS = 6.0
#: A flat floor counts as noise only above the signal's variance divided by this (60 dB): finer "noise" is the
#: record's resolution (a 16-bit sensor's quantisation unless its range exceeds the signal's swing ~80-fold), which
#: the smoother could only lose against (docs/decisions.md, "The smoother's noise floor").
NOISE_FLOOR_SNR = 1e6
#: ... and above the round-off of the signal's values: this fraction of their largest magnitude (double
#: precision's 2.2e-16 and the arithmetic of a simulator, with room).
VALUE_ROUND_OFF = 1e-12
#: Adjacent bins of a Hann-windowed periodogram are correlated: the window's spectrum (-1/4, 1/2, -1/4) gives
#: neighbouring bins amplitude correlations -2/3 and 1/6, so powers 4/9 and 1/36, and a mean over b bins the
#: relative variance of b / (1 + 2 (4/9 + 1/36)) independent ones.
HANN_BIN_CORRELATION = 1.0 + 2.0 * (4.0 / 9.0 + 1.0 / 36.0)
#: The reflection at each end of a record is about a line fitted to this long an end (s): half the period of the
#: string's ~1 Hz motion, long enough to average the noise, short enough to follow the oscillation
#: (docs/decisions.md, "The smoother takes a floor only when it is flat").
WIENER_ANCHOR = 0.5
#: Spectral Wiener smoother: periodogram averaging width (Hz) and over-subtraction factor.
WIENER_SMOOTHING = 0.5
WIENER_OVER_SUBTRACTION = 3.0


def default_cutoff(well: Well, modes: int = DEFAULT_MODES) -> float:
    """f_c = modes / (2 T), Hz, T = well.travel_time (s): passes the first ``modes`` quarter-wave modes."""
    return modes / (2.0 * well.travel_time)


def butterworth(cutoff: float, dt: float) -> np.ndarray:
    """Second-order sections of the :data:`ORDER` Butterworth low-pass, cut-off in Hz, sample interval dt (s);
    ValueError unless 0 < cutoff < Nyquist and the sections pass a constant with gain 1 to :data:`STATIC_GAIN`
    (their coefficients b ~ (pi cutoff dt)^2 lose it to round-off below cutoff dt ~ 1e-5: 1e-3 Hz at 1 kHz
    passed a constant with gain 1 + 1.1e-6, 1e-6 Hz with an infinite one)."""
    nyquist = 0.5 / dt
    if not (math.isfinite(cutoff) and 0.0 < cutoff < nyquist):
        raise ValueError(f"cutoff = {cutoff!r} Hz is out of range: allowed 0 < cutoff < {nyquist:g} Hz (Nyquist)")
    sos = butter(ORDER, cutoff, btype="low", fs=1.0 / dt, output="sos")
    with np.errstate(divide="ignore", invalid="ignore"):
        gain = float(np.prod(np.sum(sos[:, :3], axis=1) / np.sum(sos[:, 3:], axis=1)))
    if not abs(gain - 1.0) <= STATIC_GAIN:
        raise ValueError(
            f"cutoff = {cutoff!r} Hz is out of range for the sample interval {dt:g} s: its low-pass passes a constant "
            f"with gain {gain!r}; allowed a cut-off whose gain at 0 Hz is 1 to {STATIC_GAIN:g} (about cutoff dt >= "
            "1e-5)"
        )
    return sos


def butterworth_response(cutoff: float, dt: float, zero_phase: bool) -> Callable[[np.ndarray], np.ndarray]:
    """f (Hz) -> the complex response of :func:`butterworth` (causal), or its squared magnitude when applied
    forward and backward (``zero_phase``: :func:`lowpass` on a record)."""
    sos = butterworth(cutoff, dt)

    def response(frequency: np.ndarray) -> np.ndarray:
        h = sosfreqz(sos, worN=np.asarray(frequency, dtype=float), fs=1.0 / dt)[1]
        return np.abs(h) ** 2 if zero_phase else h

    return response


def lowpass(signal: np.ndarray, dt: float, cutoff: float, causal: bool = False) -> np.ndarray:
    """Butterworth low-pass of ``signal`` sampled at dt (s), cut-off in Hz; zero phase unless ``causal``."""
    sos = butterworth(cutoff, dt)
    signal = np.asarray(signal, dtype=float)
    if causal:
        # Start from rest at the first sample's value so that the static level passes without a transient.
        return signal[0] + sosfilt(sos, signal - signal[0])
    return sosfiltfilt(sos, signal)


class SosStream:
    """``scipy.signal.sosfilt(sos, x, zi=zi)`` fed one sample per channel at a time, for a stream (sosfilt's call
    costs several times the arithmetic): per channel, the cascade of second-order sections (rows b0 b1 b2 1 a1 a2)
    in the transposed direct form II that sosfilt computes, in its order, so bit for bit its output: y = b0 x + z0,
    z0 <- b1 x - a1 y + z1, z1 <- b2 x - a2 y, then y into the next section. ``zi``: the start state (sections,
    channels, 2), as sosfilt's. The coefficients and the state are Python floats, read and written in place."""

    def __init__(self, sos: np.ndarray, zi: np.ndarray) -> None:
        self._rows = [tuple(row) for row in np.asarray(sos, dtype=float).tolist()]
        self._state = np.asarray(zi, dtype=float).tolist()

    @property
    def state(self) -> np.ndarray:
        """The state now (sections, channels, 2), as sosfilt's final ``zf``."""
        return np.array(self._state)

    def step(self, x: list[float]) -> list[float]:
        """The next sample of each channel (a list of floats, in the unit of the signals) in, filtered out."""
        out = []
        for channel, value in enumerate(x):
            for (b0, b1, b2, _, a1, a2), section in zip(self._rows, self._state, strict=True):
                z = section[channel]
                y = b0 * value + z[0]
                z[0] = b1 * value - a1 * y + z[1]
                z[1] = b2 * value - a2 * y
                value = y
            out.append(value)
        return out


def filter_delay(cutoff: float) -> float:
    """Low-frequency group delay of the causal 2nd-order Butterworth, s: sqrt(2) / (2 pi f_c)."""
    return math.sqrt(2.0) / (2.0 * math.pi * cutoff)


def latency(well: Well, cutoff: float | None) -> float:
    """Delay of a streamed bit estimate behind real time, s.

    The estimate at t needs the top signals up to t + T (the advanced terms of (26)-(27)),
    plus the causal filter's group delay when filtering.
    """
    return well.travel_time + (0.0 if cutoff is None else filter_delay(cutoff))


def string_transfer_matrix(well: Well, frequency: np.ndarray) -> np.ndarray:
    """T[a, b, f]: exact (V, W~)(L) = T (V, W~)(0) for solutions e^(i 2 pi f t) of (3)-(4), f in Hz (the axial
    waves' :func:`wave_transfer_matrix`)."""
    return wave_transfer_matrix(well.sections, frequency)


def wave_transfer_matrix(sections: Sequence[WaveSection], frequency: np.ndarray) -> np.ndarray:
    """T[a, b, f]: exact (V, F)(L) = T (V, F)(0) of a wave system (:mod:`estimators.reconstruction.waves`:
    V the velocity, F the force, axial or torsional) for solutions e^(i 2 pi f t), f in Hz.

    Per section X' = [[0, -i omega/(c Z)], [-(Z/c)(i omega + k), 0]] X, whose exponential
    over the length Delta is [[cosh(g Delta), a sinh(g Delta)/g], [b sinh(g Delta)/g, cosh(g Delta)]]
    with a, b the off-diagonal entries and g = sqrt(a b).
    """
    omega = 2.0 * math.pi * np.asarray(frequency, dtype=float)
    total = np.broadcast_to(np.eye(2, dtype=complex)[:, :, None], (2, 2, omega.size)).copy()
    for s in sections:
        c, z = s.wave_speed, s.impedance
        a = -1j * omega / (c * z)
        b = -(z / c) * (1j * omega + s.damping)
        g = np.sqrt(a * b)
        gl = g * s.length
        sinhc = np.where(np.abs(gl) > 1e-12, np.sinh(gl) / np.where(gl == 0, 1.0, g), s.length)
        step = np.array([[np.cosh(gl), a * sinhc], [b * sinhc, np.cosh(gl)]])
        total = np.einsum("abf,bcf->acf", step, total)
    return total


def white_noise_variance(signal: np.ndarray, band: float = NOISE_BAND) -> float:
    """Variance of additive white noise in ``signal``, from the flat floor of its periodogram above
    ``band`` x Nyquist; 0 when the periodogram has no flat floor there (a clean record). ValueError for fewer
    than :data:`MIN_NOISE_SAMPLES` samples.

    The string's outputs decay fast above a few Hz, so at 1 kHz sampling the upper half of a noisy
    record's (Hann-windowed) periodogram is the noise's, flat: the lowest and the highest quarter of
    that band hold the same mean power to within their sampling spread. A clean record's upper band
    is the signal's own tail (or a simulator's numerical dynamics), which still falls across it;
    taking it for noise would make the smoother cut a clean estimate. So the floor is
    accepted only if the two quarters' log ratio lies within :data:`NOISE_FLATNESS` spreads of 0
    (and is then the band's mean); otherwise the record shows no white noise above its signal,
    and the level returned is 0. (The smoother takes :func:`noise_to_smooth`: this level above the
    record's resolution.)
    """
    signal = np.asarray(signal, dtype=float)
    require(signal.size >= MIN_NOISE_SAMPLES, "len(signal)", f">= {MIN_NOISE_SAMPLES} samples", signal.size)
    window = np.hanning(signal.size)  # without it the leakage of a record's low frequencies (its ends do not
    # meet) puts a floor ~90 dB under the signal that is as flat as noise
    spectrum = np.abs(np.fft.rfft(window * (signal - np.mean(signal)))) ** 2 / np.sum(window**2)
    upper = spectrum[int(band * spectrum.size) :]
    low, high = np.array_split(upper, 4)[0], np.array_split(upper, 4)[-1]
    # a mean over b bins of a Hann-windowed white periodogram has relative spread sqrt(HANN_BIN_CORRELATION / b)
    spread = np.sqrt(2.0 * HANN_BIN_CORRELATION / min(low.size, high.size))
    ratio = np.mean(low) / np.mean(high) if np.mean(high) > 0.0 else np.inf
    if not abs(np.log(ratio)) <= NOISE_FLATNESS * spread:
        return 0.0
    return float(np.mean(upper))


def noise_to_smooth(signal: np.ndarray) -> float:
    """The :func:`white_noise_variance` of ``signal`` if above its :func:`resolution_floor`, else 0.

    A flat floor is also the signature of a record's resolution: one sample off by one round-off step
    (its periodogram a constant) or values quantised finely (a uniform error of variance q^2 / 12).
    Neither is noise the smoother can remove with profit (its own distortion, the cut above
    :data:`NOISE_BAND` x Nyquist and the ends, costs more), so the smoother leaves such a record as it is.
    """
    level = white_noise_variance(signal)
    return level if level > resolution_floor(signal) else 0.0


def resolution_floor(signal: np.ndarray) -> float:
    """The white-noise variance (the signal's unit squared) below which a flat floor is the record's resolution,
    not noise: the larger of var / :data:`NOISE_FLOOR_SNR` and (:data:`VALUE_ROUND_OFF` max |x|)^2."""
    return max(float(np.var(signal)) / NOISE_FLOOR_SNR, (VALUE_ROUND_OFF * float(np.max(np.abs(signal)))) ** 2)


def _odd_extension(signal: np.ndarray, anchor: int) -> tuple[np.ndarray, int]:
    """signal padded at each end by its point reflection about the end's value (a line fitted to
    ``anchor`` samples, so that one noisy sample does not set the level): [pre, signal, post] with
    pre and post m <= n - 1 samples long, m the largest that makes the whole a fast FFT length.
    Returns the extension and m (the record starts at index m)."""

    def end_value(part: np.ndarray) -> float:
        return float(np.polyfit(np.arange(part.size), part, 1)[1])

    n = signal.size
    m = next(m for m in range(n - 1, -1, -1) if next_fast_len(n + 2 * m, real=True) == n + 2 * m)
    first, last = end_value(signal[:anchor]), end_value(signal[::-1][:anchor])
    return np.concatenate([2.0 * first - signal[m:0:-1], signal, 2.0 * last - signal[-2 : -2 - m : -1]]), m


def spectral_wiener(
    signal: np.ndarray,
    noise_power: Callable[[int], np.ndarray],
    dt: float,
    smoothing: float = WIENER_SMOOTHING,
    over_subtraction: float = WIENER_OVER_SUBTRACTION,
    band: float = NOISE_BAND,
) -> np.ndarray:
    """Zero-phase spectral Wiener filter of a record (s = signal + coloured noise of known spectrum).

    The record is padded at both ends by point reflection (continuous in value and
    slope, :func:`_odd_extension`, anchored on a line fitted to the last :data:`WIENER_ANCHOR` s of each end,
    to a fast FFT length m of about 3 records); on that rfft grid the gain is
    H = max(0, 1 - beta N~ / P~), with N = ``noise_power(m)`` the
    noise's expected periodogram |X_k|^2 / m on the rfft grid of m samples (for white noise
    its variance), P~ the record's periodogram and N~ the noise's, both averaged over
    ``smoothing`` Hz (averaging only P~ would open the gain in the narrow notches of a
    coloured N, whose neighbouring peaks fill P~: there it passed a few per cent of the noise,
    which dominated when one top signal was much noisier than the other), beta =
    ``over_subtraction`` (> 1 removes the periodogram's chance excursions above the noise).
    The zero frequency passes unchanged; frequencies above ``band`` x Nyquist, where
    :func:`white_noise_variance` found a flat noise floor and nothing else, are removed (there
    the reconstruction's discrete response departs from the exact transfer matrix the noise is
    carried with, so the gain alone would let some noise through). Call it only on a record
    with noise: a clean one (no floor found) is best left unfiltered, as the reconstruction does.
    """
    n = signal.size
    mean = float(np.mean(signal))
    extended, start = _odd_extension(signal - mean, min(n, max(2, round(WIENER_ANCHOR / dt))))
    size = extended.size
    spectrum = rfft(extended)
    power = np.abs(spectrum) ** 2 / size
    width = max(1, round(smoothing * size * dt))
    smoothed = uniform_filter1d(power, width, mode="reflect")
    noise = uniform_filter1d(noise_power(size), width, mode="reflect")
    gain = np.clip(1.0 - over_subtraction * noise / np.maximum(smoothed, np.finfo(float).tiny), 0.0, 1.0)
    gain[int(band * gain.size) :] = 0.0  # the band where white_noise_variance found only noise
    gain[0] = 1.0
    return irfft(gain * spectrum, size)[start : start + n] + mean
