"""Matrices of FIR filters on a uniform time grid, and fractional delays.

The reconstruction maps (v, w~) at one depth to (v, w~) deeper as a 2x2 matrix of
linear time-invariant filters with finite support: delays, advances and the
integral terms of (26)-(27). On a time grid of step dt each entry is a finite set of
taps over integer lags; a positive lag n weighs the sample n dt in the past
(a delay), a negative one a sample in the future (an advance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import oaconvolve

#: Lags within this fraction of a sample are snapped to the grid.
LAG_SNAP = 1e-9


def split_lag(lag: float) -> tuple[int, float]:
    """lag = whole + fraction with 0 <= fraction < 1 (lag in samples, snapped)."""
    whole = int(np.floor(lag + LAG_SNAP))
    fraction = lag - whole
    return whole, fraction if fraction > LAG_SNAP else 0.0


def lagrange_weights(fraction: float) -> np.ndarray:
    """Cubic Lagrange weights of the nodes -1, 0, 1, 2 for the point ``fraction`` in [0, 1)."""
    f = fraction
    return np.array(
        [
            -f * (f - 1.0) * (f - 2.0) / 6.0,
            (f + 1.0) * (f - 1.0) * (f - 2.0) / 2.0,
            -(f + 1.0) * f * (f - 2.0) / 2.0,
            (f + 1.0) * f * (f - 1.0) / 6.0,
        ]
    )


def add_fractional_lag(taps: np.ndarray, lead: int, lag: float, gain: float) -> None:
    """Add ``gain`` times y(t - lag dt) to ``taps`` (index = integer lag + lead), in place.

    The value between samples is the cubic Lagrange interpolant on the four nearest
    samples, exact for integer lags and O(dt^4) otherwise.
    """
    if lag >= 0.0:
        whole, fraction = split_lag(lag)
        nodes = whole + np.arange(-1, 3)
    else:
        whole, fraction = split_lag(-lag)
        nodes = -(whole + np.arange(-1, 3))
    taps[nodes + lead] += gain * lagrange_weights(fraction)


@dataclass(frozen=True)
class FirMatrix:
    """A (rows x cols) matrix of FIR filters sharing one lag range.

    ``taps`` has shape (rows, cols, M): taps[..., m] weighs the lag m - lead (samples);
    ``dt`` is the sample interval (s).
    """

    taps: np.ndarray
    lead: int
    dt: float

    @property
    def delay(self) -> int:
        """Largest lag, samples: the output starts this many samples after the input."""
        return self.taps.shape[-1] - 1 - self.lead

    def __matmul__(self, first: FirMatrix) -> FirMatrix:
        """The filter that applies ``first`` and then ``self``."""
        rows, inner, _ = self.taps.shape
        cols = first.taps.shape[1]
        length = self.taps.shape[-1] + first.taps.shape[-1] - 1
        taps = np.zeros((rows, cols, length))
        for a in range(rows):
            for b in range(cols):
                for m in range(inner):
                    taps[a, b] += np.convolve(self.taps[a, m], first.taps[m, b])
        return FirMatrix(taps, self.lead + first.lead, self.dt)

    def scaled(self, left: np.ndarray, right: np.ndarray) -> FirMatrix:
        """left @ self @ right, with constant matrices on either side."""
        return FirMatrix(np.einsum("ab,bcm,cd->adm", left, self.taps, right), self.lead, self.dt)

    def apply(self, inputs: np.ndarray) -> np.ndarray:
        """Filter ``inputs`` (cols, n) to (rows, n - M + 1): the samples delay .. n-1-lead."""
        rows, cols, _ = self.taps.shape
        out = np.zeros((rows, inputs.shape[1] - self.taps.shape[-1] + 1))
        for a in range(rows):
            for b in range(cols):
                out[a] += oaconvolve(inputs[b], self.taps[a, b], mode="valid")
        return out

    def frequency_response(self, frequency: np.ndarray) -> np.ndarray:
        """H[a, b, f] = sum over the taps m of taps[a, b, m] e^(-i 2 pi f (m - lead) dt), frequency in Hz.

        On the grid of ``np.fft.fftfreq(n, dt)`` (n >= the number of taps) this is one FFT per entry;
        elsewhere a direct sum."""
        frequency = np.asarray(frequency, dtype=float)
        n, size = frequency.size, self.taps.shape[-1]
        if n >= size and np.array_equal(frequency, np.fft.fftfreq(n, self.dt)):
            return np.fft.fft(self.taps, n, axis=-1) * np.exp(2j * np.pi * frequency * self.lead * self.dt)
        lags = np.arange(size) - self.lead
        phase = np.exp(-2j * np.pi * np.outer(lags * self.dt, frequency))
        return np.einsum("abm,mf->abf", self.taps, phase)


def shifted(signal: np.ndarray, lag: float) -> np.ndarray:
    """``signal`` (uniform samples) delayed by ``lag`` samples (negative: advanced), y[m] = signal(m - lag), on the
    same samples: exact for a whole lag, the cubic Lagrange interpolant of the four nearest samples otherwise (as
    :func:`add_fractional_lag`); NaN where the stencil leaves the record (and NaN propagates)."""
    n = signal.size
    out = np.full(n, np.nan)
    whole, fraction = split_lag(lag)
    if fraction == 0.0:
        kept = slice(max(0, whole), min(n, n + whole))
        out[kept] = signal[kept.start - whole : kept.stop - whole]
        return out
    # m - lag = (m - whole - 1) + (1 - fraction): the nodes -1..2 about p = m - whole - 1, at 1 - fraction.
    base = -whole - 1
    low, high = max(0, 1 - base), min(n, n - base - 2)
    if high <= low:
        return out
    weights = lagrange_weights(1.0 - fraction)
    out[low:high] = sum(
        wt * signal[low + base + node : high + base + node] for node, wt in zip(range(-1, 3), weights, strict=True)
    )
    return out


def reach(lag: float) -> int:
    """Samples of the record on one side that :func:`shifted` by ``lag`` needs beyond the shift itself's side:
    the whole lag for a whole one, floor(|lag|) + 2 otherwise (its stencil)."""
    whole, fraction = split_lag(abs(lag))
    return whole if fraction == 0.0 else whole + 2
