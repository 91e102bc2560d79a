"""The noise of a linear bit-state estimate, carried from the top signals' white noise.

The sensors add white noise to the top force and the top velocity (paper eq. 42), independent
of each other. A reconstruction without the data-dependent Wiener smoother is linear and time
invariant: the FIR matrix of the backstepping (or the exact string transfer matrix for the
characteristics), behind an optional Butterworth low-pass. So the noise in its bit estimates is
known exactly from the two top noise levels: at frequency f the bit noise is H(f) n_top(f), and
the per-sample covariance of any further linear map M(f) of the estimate (a filter, a
derivative, a regressor of Algorithm 2) is

    R = sum over the top signals c of sigma_c^2 * mean over f of Re[(M H)_c (M H)_c^*],

the mean taken over a uniform grid of frequencies in [-fs/2, fs/2) (Parseval: for white noise
of variance sigma^2, a filter of response h gives the variance sigma^2 mean |h|^2). Algorithm 2
uses it to take the noise out of its least-squares sums (:mod:`estimators.direct`), where the
noise in the regressor would otherwise bias eps (errors in variables).

Conventions: the estimate's channels are (bit velocity v(t, L) m/s, bit force w(t, L) N), the
top channels (top velocity m/s, top force N), both in that order.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from estimators.reconstruction.filtering import white_noise_variance

#: The frequency grid of the covariances has at least this many points (and at least 4x the longest filter).
MIN_GRID = 4096

Response = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class TopNoise:
    """Variances of the white noise on the top velocity ((m/s)^2) and the top force (N^2), per sample."""

    velocity: float
    force: float

    @classmethod
    def measured(cls, top_force: np.ndarray, top_velocity: np.ndarray) -> TopNoise:
        """The levels a record shows in the upper half of its band (:func:`white_noise_variance`)."""
        return cls(
            white_noise_variance(np.asarray(top_velocity, dtype=float)),
            white_noise_variance(np.asarray(top_force, dtype=float)),
        )

    @classmethod
    def of_sensors(
        cls, force_sigma: float, velocity_sigma: float, force_step: float = 0.0, velocity_step: float = 0.0
    ) -> TopNoise:
        """From the sensors' noise standard deviations (N, m/s) and quantization steps (the rounding's
        uniform error adds step^2 / 12)."""
        return cls(velocity_sigma**2 + velocity_step**2 / 12.0, force_sigma**2 + force_step**2 / 12.0)

    def variances(self) -> np.ndarray:
        return np.array([self.velocity, self.force])


@dataclass(frozen=True)
class StackedTopNoise:
    """The white noise of both top pairs: ``axial`` (top velocity, top force) and ``torsional`` (top angular
    velocity (rad/s)^2 in its ``velocity``, top torque (N m)^2 in its ``force``), independent; channels in that
    order (v, w, Omega, tau)."""

    axial: TopNoise
    torsional: TopNoise

    def variances(self) -> np.ndarray:
        return np.concatenate((self.axial.variances(), self.torsional.variances()))


def stack_noises(axial: LinearNoise, torsional: LinearNoise) -> LinearNoise:
    """One model of four channels (v, w, Omega, tau) from the axial and torsional ones of two-channel tops, the
    two independent (block diagonal)."""
    if abs(axial.dt - torsional.dt) > 1e-9 * axial.dt:
        raise ValueError(f"torsional.dt = {torsional.dt!r} s is out of range: allowed {axial.dt!r} s, the axial's")

    def response(f: np.ndarray) -> np.ndarray:
        out = np.zeros((4, 4, np.size(f)), dtype=complex)
        out[:2, :2], out[2:, 2:] = axial.response(f), torsional.response(f)
        return out

    return LinearNoise(
        response, StackedTopNoise(axial.top, torsional.top), axial.dt, max(axial.length, torsional.length)
    )


@dataclass(frozen=True)
class LinearNoise:
    """The noise of an estimate that is a linear map of the top signals: ``response(f)`` has shape
    (channels, tops, n), f in Hz: the estimate's channels from the top velocity and top force (``top`` a
    :class:`TopNoise`) or from the four top signals (a :class:`StackedTopNoise`); ``top`` the white-noise levels,
    ``dt`` the sample interval (s), ``length`` the longest impulse response (samples, so that the frequency grid
    resolves it)."""

    response: Response
    top: TopNoise | StackedTopNoise
    dt: float
    length: int = 1

    def then(self, response: Response, length: int = 0) -> LinearNoise:
        """The noise after a further linear map ``response(f)`` of shape (k, channels, n) (e.g. a filter and
        the regressors of Algorithm 2) of impulse response ``length`` samples."""
        first = self.response
        return LinearNoise(
            lambda f: np.einsum("kcf,ctf->ktf", response(f), first(f)), self.top, self.dt, self.length + length
        )

    def covariance(self) -> np.ndarray:
        """(channels, channels) per-sample covariance of the noise (its unit squared)."""
        n = max(MIN_GRID, 1 << int(np.ceil(np.log2(4 * self.length))))
        f = np.fft.fftfreq(n, self.dt)
        h = self.response(f)
        weighted = h * np.sqrt(self.top.variances())[None, :, None]
        return np.einsum("atf,btf->ab", weighted, np.conj(weighted)).real / n
