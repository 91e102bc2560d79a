"""Streaming bit-state reconstruction: one top sample in, one bit estimate out (paper section 4, online).

Conventions as in :mod:`estimators.reconstruction`: top force w(t, 0) and bit force
w(t, L) in N, positive in compression; velocities in m/s, positive downward; one
sample per :meth:`~StreamingReconstructor.update` at the fixed sample interval ``dt`` (s) of the constructor.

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

Torsion (section 7.2, ``torsion=True``): the top torque and angular velocity go through the torsional
waves' FIR (:attr:`estimators.reconstruction.BitReconstructor.torsion_filter_`) beside the axial one; the
slower torsional waves set ``delay_`` (642 samples for the paper's case at 1 kHz, travel time 0.639 s), and
the axial FIR is padded to the same lead, so all four outputs are of the same instant. The streaming
reconstruction is linear: it has no side friction (a well with some is refused; the record's
characteristics carry it, :class:`estimators.reconstruction.BitReconstructor`).

Warm-up. The first M - 1 = 2 ``delay_`` outputs after ``reset`` are NaN
(0.8 s for the paper's case): the FIR has not yet seen the samples it needs.

Samples. Finite ones only: a NaN or inf is refused (ValueError naming the fields) before it enters the state,
where the recursive low-pass would keep it in every later output. The sample interval ``dt`` must be
plausible for the well (:func:`estimators.checks.sample_interval`: under the axial travel time), as for
:class:`estimators.reconstruction.BitReconstructor`.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import sosfilt_zi
from sklearn.base import BaseEstimator

from estimators.checks import positive, require, sample_interval
from estimators.online import check_reset
from estimators.reconstruction.filtering import SosStream, butterworth, butterworth_response, filter_delay
from estimators.reconstruction.noise import LinearNoise, TopNoise
from estimators.reconstruction.reconstructor import BitReconstructor
from estimators.well import Well

#: The names of :meth:`StreamingReconstructor.update`'s samples, in the order it reads them (axial, with torsion).
_FIELDS = {
    False: "top_velocity, top_force",
    True: "top_velocity, top_force, top_angular_velocity, top_torque",
}


class StreamingReconstructor(BaseEstimator):
    """Online bit force (N) and bit velocity (m/s) from the top force (N) and top velocity (m/s).

    Parameters: ``well``; ``dt``, the sample interval (s); ``kernel_cells``, the backstepping kernel grid over
    the string; ``cutoff``, the causal low-pass cut-off (Hz), ``"auto"``
    (:func:`estimators.reconstruction.filtering.default_cutoff`) or None (no filtering); ``torsion``.
    State after :meth:`reset` (the online protocol, :class:`estimators.online.OnlineEstimator`): ``dt_`` (s),
    ``cutoff_`` (Hz or None), ``filter_`` (the well's FIR matrix), ``sos_`` (the low-pass sections or None),
    ``zi_`` (their state at rest for a unit input, or None), ``delay_`` (samples), ``latency_`` (s),
    ``weights_`` (the dot product's matrix: channels x channels window, the window's oldest sample first) and
    ``gravity_`` (N, W_g(L) added to the bit force), see the module docstring; they are computed once per set
    of parameters (the Observer FMU ships them: ``drillcosim fmu build-observer``).
    """

    def __init__(
        self, well: Well, dt: float, kernel_cells: int = 500, cutoff: float | str | None = None, torsion: bool = False
    ) -> None:
        self.well = well
        self.dt = dt
        self.kernel_cells = kernel_cells
        self.cutoff = cutoff
        self.torsion = torsion

    def reset(self) -> StreamingReconstructor:
        """Start a new stream: empty buffer, filter to be started at the next sample (the FIR matrix and the
        filter computed first if the parameters changed since they were)."""
        params = self.get_params(deep=False)
        built = getattr(self, "_built_for", None)
        if built is None or any(built[name] is not value for name, value in params.items()):
            self._build()
            self._built_for = params
        self._buffer = np.zeros((self._channels, 2, self._size))  # channels x two copies: the window is one slice
        self._count = 0
        self._stream: SosStream | None = None
        return self

    def _build(self) -> None:
        """The FIR matrix and the filter for the sample interval ``dt`` (s)."""
        well = self.well
        if well.friction.static > 0.0:
            raise ValueError(
                f"well.friction.static = {well.friction.static:g} is out of range for the streaming "
                "reconstruction (a linear FIR, without the wall's friction): allowed 0; reconstruct the "
                "record with method = 'characteristics'"
            )
        times = np.arange(2) * sample_interval(positive(self.dt, "dt"), well)  # what the offline fit reads: its step
        offline = BitReconstructor(
            well,
            method="backstepping",
            kernel_cells=self.kernel_cells,
            cutoff=self.cutoff,
            smoother=None,
            torsion=bool(self.torsion),
        ).fit(times)
        dt = offline.dt_
        self.dt_, self.cutoff_, self.filter_ = dt, offline.cutoff_, offline.filter_
        self.sos_ = None if self.cutoff_ is None else butterworth(self.cutoff_, dt)
        self.zi_ = None if self.sos_ is None else sosfilt_zi(self.sos_)
        filters = [self.filter_, *([offline.torsion_filter_] if self.torsion else [])]
        self.delay_ = max(f.lead for f in filters)
        self.latency_ = self.delay_ * dt + (0.0 if self.cutoff_ is None else filter_delay(self.cutoff_))
        self._channels = 2 * len(filters)
        self._size = 2 * self.delay_ + 1
        taps = np.zeros((self._channels, self._channels, self._size))  # (v, w~[, Omega, tau]), block diagonal
        for k, fir in enumerate(filters):
            start = self.delay_ - fir.lead
            taps[2 * k : 2 * k + 2, 2 * k : 2 * k + 2, start : start + fir.taps.shape[-1]] = fir.taps
        self.weights_ = taps[:, :, ::-1].reshape(self._channels, -1)  # oldest sample first, as in the buffer
        self.gravity_ = float(well.gravity_load(well.length)[0])

    def noise(self, top: TopNoise) -> LinearNoise:
        """The noise of the streamed bit estimates (v, w) for white noise ``top`` on the top signals: the FIR
        matrix behind the causal low-pass (:mod:`estimators.reconstruction.noise`)."""
        check_reset(self, "filter_")
        transfer, length = self.filter_.frequency_response, self.filter_.taps.shape[-1]
        if self.cutoff_ is None:
            return LinearNoise(transfer, top, self.dt_, length)
        lowpassed = butterworth_response(self.cutoff_, self.dt_, zero_phase=False)
        return LinearNoise(
            lambda f: transfer(f) * lowpassed(f)[None, None, :],
            top,
            self.dt_,
            length + round(4.0 / (self.cutoff_ * self.dt_)),
        )

    def update(
        self,
        top_force: float,
        top_velocity: float,
        top_torque: float | None = None,
        top_angular_velocity: float | None = None,
    ) -> tuple[float, ...]:
        """Take the next top sample; return (bit force, bit velocity) at ``delay_`` samples ago (NaN in warm-up),
        and with torsion also (bit torque, bit angular velocity). A sample that is not finite (NaN, inf) is a
        ValueError naming the fields, and leaves the stream as it was (as
        :meth:`estimators.direct.OnlineDirectEstimator.update`)."""
        if not hasattr(self, "_buffer"):
            self.reset()
        if self.torsion and (top_torque is None or top_angular_velocity is None):
            raise ValueError("top_torque and top_angular_velocity: allowed a value each (torsion = True)")
        signals = (top_velocity, top_force, *((top_angular_velocity, top_torque) if self.torsion else ()))
        values = [float(value) for value in signals]
        # refused before it enters the low-pass's state or the FIR's window, where it would stay (for good in the
        # recursive low-pass)
        require(all(map(math.isfinite, values)), _FIELDS[bool(self.torsion)], "finite values", tuple(values))
        if self.sos_ is not None:
            if self._stream is None:  # the causal Butterworth, started at rest at the first sample's value
                self._stream = SosStream(self.sos_, self.zi_[:, None, :] * np.array(values)[None, :, None])
            values = self._stream.step(values)
        slot = self._count % self._size
        self._buffer[:, :, slot] = np.array(values)[:, None]
        self._count += 1
        if self._count < self._size:
            return (float("nan"),) * self._channels
        start = self._count % self._size
        window = self._buffer.reshape(self._channels, -1)[:, start : start + self._size]  # oldest .. newest
        out = self.weights_ @ window.ravel()
        axial = (float(out[1]) + self.gravity_, float(out[0]))
        return axial if not self.torsion else (*axial, float(out[3]), float(out[2]))
