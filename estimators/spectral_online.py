"""Algorithm 3 online: the spectral network on a sliding window of the top signals.

One sample of the top force w(t, 0) (N) and top velocity v(t, 0) (m/s) per :meth:`SlidingSpectralEstimator.update`,
and of the top torque T(t, 0) (N m) for a model trained with the torque's features (and only
for one), at the fixed interval ``dt`` (s). The last ``window`` seconds are kept (a ring); once it is
full, and then every ``interval`` seconds, the window's features
(:func:`estimators.spectral_ml.spectral_features`, which do not depend on the window's
length or sample rate) go through the network (:meth:`SpectralModel.predict`). Between
estimates the last one is held.

After a formation change the window holds both rocks for ``window`` seconds: the estimate
moves from the old rock's to the new one's as the window's weight (the spectrum's taper,
largest in its middle) passes to the new rock, and holds only the new one a window after the
change. A shorter window follows faster and is noisier; the window is at least the model's
training records (shorter ones the model refuses, see
:meth:`~estimators.spectral_ml.SpectralModel.predict_measurements`).

A window the model refuses (features outside its training domain: while a window straddles
two rocks, or a record unlike the training records) gives NaN, not a guess: ``refusals_``
counts them and ``last_refusal_`` keeps the reason.
"""

from __future__ import annotations

import math

import numpy as np
from sklearn.base import BaseEstimator

from estimators.checks import positive, require
from estimators.spectral_ml import DURATION_TOLERANCE, SpectralModel, spectral_features


class SlidingSpectralEstimator(BaseEstimator):
    """eps (Pa) and w_f (N) of the last ``window`` s of the top signals, every ``interval`` s.

    Parameters: model (a fitted :class:`~estimators.spectral_ml.SpectralModel`, whose ``well`` the signals come
    from: for another, :meth:`~estimators.spectral_ml.SpectralModel.check_well` first), dt (s, the sample
    interval), window (s; None: the model's training records' duration, the least allowed) and interval (s between
    estimates, at least dt).
    State after :meth:`reset`: ``window_samples_``, ``interval_samples_``, ``estimate_`` ((eps, w_f), NaN
    until the window is full or where the model refuses it), ``samples_`` (seen), ``refusals_``,
    ``last_refusal_``.
    """

    def __init__(self, model: SpectralModel, dt: float, window: float | None = None, interval: float = 1.0) -> None:
        self.model = model
        self.dt = dt
        self.window = window
        self.interval = interval

    def reset(self) -> SlidingSpectralEstimator:
        """Start a new stream: an empty window, no estimate."""
        dt = positive(self.dt, "dt")
        least = self.model.record_duration
        window = least if self.window is None else positive(self.window, "window")
        require(
            window >= least * (1.0 - DURATION_TOLERANCE),
            "window",
            f">= {least:g} s (the model's training records)",
            window,
        )
        interval = positive(self.interval, "interval")
        require(interval >= dt, "interval", f">= dt = {dt:g} s", interval)
        self.model.check_fitted()
        self.window_samples_ = round(window / dt) + 1
        self.interval_samples_ = max(1, round(interval / dt))
        self._ring = np.zeros((3 if self.model.torque else 2, self.window_samples_))
        self.samples_ = 0
        self.refusals_ = 0
        self.last_refusal_ = ""
        self.estimate_ = (math.nan, math.nan)
        return self

    def update(self, top_force: float, top_velocity: float, top_torque: float | None = None) -> tuple[float, float]:
        """Take the next sample of w(t, 0) (N), v(t, 0) (m/s) and, for a torsional model, T(t, 0) (N m); return
        (eps Pa, w_f N) of the window so far."""
        if not hasattr(self, "_ring"):
            self.reset()
        if (top_torque is not None) != self.model.torque:
            self.model.check_torque(top_torque is not None)
        sample = (top_force, top_velocity) if top_torque is None else (top_force, top_velocity, top_torque)
        self._ring[:, self.samples_ % self.window_samples_] = sample
        self.samples_ += 1
        beyond = self.samples_ - self.window_samples_
        if beyond >= 0 and beyond % self.interval_samples_ == 0:
            self.estimate_ = self._estimate()
        return self.estimate_

    def _estimate(self) -> tuple[float, float]:
        oldest = self.samples_ % self.window_samples_
        force, velocity, *torque = np.roll(self._ring, -oldest, axis=1)
        try:
            features = spectral_features(force, velocity, self.dt, *torque)[np.newaxis, :]
            eps, friction_weight = self.model.predict(features)[0]
        except ValueError as e:  # outside the training domain: no estimate, and why
            self.refusals_ += 1
            self.last_refusal_ = str(e)
            return (math.nan, math.nan)
        return float(eps), float(friction_weight)
