"""Streaming bit-state reconstruction: one top sample in, one bit estimate out (paper section 4, online).

Conventions as in :mod:`estimators.reconstruction`: top force w(t, 0) and bit force
w(t, L) in N, positive in compression; velocities in m/s, positive downward; one
sample per call at the fixed sample interval dt (s) given to ``fit``.

Per sample:

1. optionally, the causal 2nd-order Butterworth low-pass of both top signals
   (paper section 6.1; the same filter as
   ``estimators.reconstruction.filtering.lowpass(..., causal=True)``: it starts at rest at the
   first sample's value), second-order sections in transposed direct form II;
2. a ring buffer of the last M filtered samples (M = taps of the well's FIR matrix,
   :attr:`estimators.reconstruction.BitReconstructor.filter_`, i.e. the backstepping
   expressions (26)-(28) chained over the sections) and one 2x2 dot product.

Latency. The FIR needs the top signals from ``delay_`` samples before to ``delay_``
samples after the estimated instant (its advance: the travel time rounded up per
section plus the cubic interpolation stencils; 400 samples for the paper's case at
1 kHz, travel time 0.396 s). So the output at sample n is the bit state at sample
n - ``delay_``: exactly the offline backstepping estimate of the causally filtered
record, shifted by ``delay_`` samples. The causal low-pass delays it further by its
group delay at zero frequency, sqrt(2)/(2 pi f_c) (:func:`estimators.reconstruction.filtering.filter_delay`;
the delay of signals well below f_c, 89 ms at the default 2.52 Hz). ``latency_`` =
``delay_`` dt + that group delay (s): the streamed estimate at t approximates the
true bit state at t - ``latency_``.

Warm-up. The first M - 1 = 2 ``delay_`` outputs after ``fit`` or ``reset`` are NaN
(0.8 s for the paper's case): the FIR has not yet seen the samples it needs.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import sosfilt_zi
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError

from estimators.reconstruction.filtering import butterworth, butterworth_response, filter_delay
from estimators.reconstruction.noise import LinearNoise, TopNoise
from estimators.reconstruction.reconstructor import BitReconstructor
from estimators.well import Well


class StreamingReconstructor(BaseEstimator):
    """Online bit force (N) and bit velocity (m/s) from the top force (N) and top velocity (m/s).

    Parameters: ``kernel_cells``, the backstepping kernel grid over the string; ``cutoff``, the
    causal low-pass cut-off (Hz), ``"auto"`` (:func:`estimators.reconstruction.filtering.default_cutoff`)
    or None (no filtering).

    Learned at :meth:`fit`: ``well_``, ``dt_`` (s), ``cutoff_`` (Hz or None), ``filter_``
    (the well's FIR matrix), ``sos_`` (the low-pass sections or None), ``delay_``
    (samples) and ``latency_`` (s), see the module docstring.
    """

    def __init__(self, kernel_cells: int = 500, cutoff: float | str | None = None) -> None:
        self.kernel_cells = kernel_cells
        self.cutoff = cutoff

    def fit(self, well: Well, dt: float) -> StreamingReconstructor:
        """Compute the FIR matrix and the filter for sample interval dt (s); clears the stream."""
        offline = BitReconstructor(method="backstepping", kernel_cells=self.kernel_cells, cutoff=self.cutoff,
                                   smoother=None).fit(well, dt)
        self.well_, self.dt_, self.cutoff_, self.filter_ = offline.well_, offline.dt_, offline.cutoff_, offline.filter_
        self.sos_ = None if self.cutoff_ is None else butterworth(self.cutoff_, dt)
        self.delay_ = self.filter_.lead
        self.latency_ = self.delay_ * dt + (0.0 if self.cutoff_ is None else filter_delay(self.cutoff_))
        taps = self.filter_.taps[:, :, ::-1]  # oldest sample first, as in the buffer
        self._weights = taps.reshape(2, -1)
        self._size = taps.shape[-1]
        self._gravity = float(well.gravity_load(well.length)[0])
        return self.reset()

    def noise(self, top: TopNoise) -> LinearNoise:
        """The noise of the streamed bit estimates (v, w) for white noise ``top`` on the top signals: the FIR
        matrix behind the causal low-pass (:mod:`estimators.reconstruction.noise`)."""
        if not hasattr(self, "filter_"):
            raise NotFittedError("this StreamingReconstructor is not fitted yet: call fit(well, dt) first")
        transfer, length = self.filter_.frequency_response, self.filter_.taps.shape[-1]
        if self.cutoff_ is None:
            return LinearNoise(transfer, top, self.dt_, length)
        lowpassed = butterworth_response(self.cutoff_, self.dt_, zero_phase=False)
        return LinearNoise(lambda f: transfer(f) * lowpassed(f)[None, None, :], top, self.dt_,
                           length + round(4.0 / (self.cutoff_ * self.dt_)))

    def reset(self) -> StreamingReconstructor:
        """Start a new stream: empty buffer, filter to be started at the next sample."""
        if not hasattr(self, "filter_"):
            raise NotFittedError("this StreamingReconstructor is not fitted yet: call fit(well, dt) first")
        self._buffer = np.zeros((2, 2, self._size))  # (v, w) x two copies, so the window is one slice
        self._count = 0
        self._state: np.ndarray | None = None
        return self

    def update(self, top_force: float, top_velocity: float) -> tuple[float, float]:
        """Take the next top sample; return (bit force, bit velocity) at ``delay_`` samples ago (NaN in warm-up)."""
        if not hasattr(self, "_buffer"):
            raise NotFittedError("this StreamingReconstructor is not fitted yet: call fit(well, dt) first")
        sample = np.array([top_velocity, top_force], dtype=float)
        if self.sos_ is not None:
            sample = self._lowpass(sample)
        slot = self._count % self._size
        self._buffer[:, :, slot] = sample[:, None]
        self._count += 1
        if self._count < self._size:
            return float("nan"), float("nan")
        start = self._count % self._size
        window = self._buffer.reshape(2, -1)[:, start : start + self._size]  # oldest .. newest
        velocity, shifted_force = self._weights @ window.ravel()
        return float(shifted_force) + self._gravity, float(velocity)

    def _lowpass(self, sample: np.ndarray) -> np.ndarray:
        """One step of the causal Butterworth on (v, w), started at rest at the first sample's value."""
        if self._state is None:
            self._state = sosfilt_zi(self.sos_)[:, :, None] * sample
        for section, (b0, b1, b2, _, a1, a2) in enumerate(self.sos_):
            z = self._state[section]
            out = b0 * sample + z[0]
            z[0] = b1 * sample - a1 * out + z[1]
            z[1] = b2 * sample - a2 * out
            sample = out
        return sample
