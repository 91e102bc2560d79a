"""Bit force and bit velocity from the top force and top velocity (paper section 4).

Conventions (docs/model.md): x measured depth (0 at the top, L at the bit);
w axial force, N, positive in compression; v axial velocity, m/s, positive
downward. Inputs are the top force w(t, 0) and top velocity v(t, 0) on a uniform
time grid; outputs are the string force at the bit end w(t, L) (not the weight on
bit) and the bit velocity v(t, L). Independent of the bit-rock law.

Gravity is handled exactly by the shift w~ = w - W_g(x), W_g = Well.gravity_load:
w~ obeys the PDEs (3)-(4) without the source h, is continuous at the junctions and
equals w at the top; the bit force is w~(t, L) + W_g(L) (the paper's G terms, 28).

Two methods, which agree to the discretisation error:

* ``"backstepping"`` (the paper's): Volterra transform per section, kernels by the
  method of characteristics and successive approximations
  (:mod:`estimators.reconstruction.kernels`), delayed/advanced integrals (26)-(27) chained over the
  sections (:mod:`estimators.reconstruction.backstepping`), all folded at ``fit``
  into one 2x2 FIR matrix, so that ``reconstruct`` is four convolutions.
* ``"characteristics"``: space marching of the Riemann invariants from the top
  down (:mod:`estimators.reconstruction.characteristics`).

Window convention: the estimate needs the top signals from t - T to t + T,
T = sum(length_i / c_i) the travel time, so it is returned on the valid interior
only: the record trimmed by ``trim`` = sum(floor(tau_i/dt) + 2) samples at each
end (T plus at most two samples per section for the fractional delays). The
result is a :class:`BitEstimate` with its own time axis.

Noise, two options (:mod:`estimators.reconstruction.filtering`):

* ``cutoff`` (paper section 6.1): both top signals first go through a zero-phase
  2nd-order Butterworth low-pass; ``cutoff="auto"`` uses
  :func:`estimators.reconstruction.filtering.default_cutoff`.
* ``smoother="wiener"``: the unfiltered estimates go through a spectral Wiener
  filter whose noise spectrum is the top signals' white-noise levels (measured in
  the upper half of the band) carried to the bit by the string's exact transfer
  matrix. Assumptions: additive white noise, independent on the two top signals,
  of unknown level; bit signals with negligible power above half the Nyquist
  frequency; no use of the bit-rock law.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError

from estimators.reconstruction.backstepping import well_filter
from estimators.reconstruction.characteristics import march_well
from estimators.reconstruction.filtering import (
    butterworth_response,
    default_cutoff,
    latency,
    lowpass,
    spectral_wiener,
    string_transfer_matrix,
    white_noise_variance,
)
from estimators.reconstruction.fir import split_lag
from estimators.reconstruction.noise import LinearNoise, TopNoise
from estimators.reconstruction.options import DEFAULT_SMOOTHER, METHODS, SMOOTHERS
from estimators.well import Well

#: Relative tolerance on the time step for a record to count as uniformly sampled.
UNIFORM_TOLERANCE = 1e-6


@dataclass(frozen=True)
class BitEstimate:
    """Reconstructed bit states on the valid window: t (s), bit_force w(t, L) (N), bit_velocity v(t, L) (m/s),
    and, from a linear reconstruction (no Wiener smoother), the noise they carry
    (:class:`estimators.reconstruction.noise.LinearNoise`, channels (v, w); None otherwise)."""

    t: np.ndarray
    bit_force: np.ndarray
    bit_velocity: np.ndarray
    noise: LinearNoise | None = None


def trim_samples(well: Well, dt: float) -> int:
    """Samples lost at each end of the record: sum over sections of floor(tau_i/dt) + 2."""
    return sum(split_lag(s.travel_time / dt)[0] + 2 for s in well.sections)


def record_step(t: np.ndarray) -> float:
    """The uniform time step of ``t`` (s); ValueError naming the fault otherwise."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t has shape {t.shape}: allowed a 1-D array of at least 2 samples")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise ValueError(f"t[{bad[0]}] = {float(t[bad[0]])!r} is out of range: allowed finite times (s)")
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        i = bad[0] + 1
        raise ValueError(
            f"t[{i}] = {float(t[i])!r} s is out of range: allowed strictly increasing (> {float(t[i - 1])!r} s)"
        )
    typical = float(np.median(steps))
    bad = np.flatnonzero(np.abs(steps - typical) > UNIFORM_TOLERANCE * typical)
    if bad.size:
        i = bad[0]
        raise ValueError(
            f"t is not uniformly sampled: t[{i + 1}] - t[{i}] = {float(steps[i])!r} s, "
            f"allowed {typical!r} s within a relative {UNIFORM_TOLERANCE:g}"
        )
    return float((t[-1] - t[0]) / (t.size - 1))


def _check_signal(name: str, unit: str, values: np.ndarray, size: int) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.shape != (size,):
        raise ValueError(f"{name} has shape {values.shape}: allowed ({size},), one value per time sample")
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        i = bad[0]
        raise ValueError(f"{name}[{i}] = {float(values[i])!r} is out of range: allowed finite values ({unit})")
    return values


class BitReconstructor(BaseEstimator):
    """Fitted reconstruction of the bit states for one well and one sample interval.

    Parameters: ``method`` in :data:`METHODS`; ``kernel_cells``, the backstepping kernel
    grid over the whole string (intervals, split among sections pro rata to length;
    the paper uses 500); ``cutoff``, the low-pass cut-off (Hz), ``"auto"`` or None
    (no filtering); ``smoother``, None, ``"wiener"`` (then ``cutoff`` must be None) or ``"auto"``
    (the default, as on the command line: ``"wiener"`` without a cut-off, None with one).

    Learned at :meth:`fit`: ``well_``, ``dt_`` (s), ``cutoff_`` (Hz or None), ``smoother_`` (None or "wiener"),
    ``trim_`` (samples), ``latency_`` (s, see :func:`estimators.reconstruction.filtering.latency`)
    and, for backstepping, ``kernels_`` (one :class:`estimators.reconstruction.kernels.SectionKernels`
    per section) and ``filter_`` (the well's FIR matrix, (v, w~)(L) <- (v, w)(0)).
    """

    def __init__(
        self,
        method: str = "backstepping",
        kernel_cells: int = 500,
        cutoff: float | str | None = None,
        smoother: str | None = DEFAULT_SMOOTHER,
    ) -> None:
        self.method = method
        self.kernel_cells = kernel_cells
        self.cutoff = cutoff
        self.smoother = smoother

    def fit(self, well: Well, dt: float) -> BitReconstructor:
        """Compute everything that does not depend on measurements; dt is the sample interval (s)."""
        if self.method not in METHODS:
            raise ValueError(f"method = {self.method!r} is out of range: allowed one of {METHODS}")
        if not (np.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt = {dt!r} is out of range: allowed a finite value > 0 s")
        if self.cutoff == "auto":
            self.cutoff_ = default_cutoff(well)
        elif self.cutoff is None or isinstance(self.cutoff, (int, float)):
            self.cutoff_ = None if self.cutoff is None else float(self.cutoff)
        else:
            raise ValueError(f"cutoff = {self.cutoff!r} is out of range: allowed a frequency in Hz, 'auto' or None")
        if self.smoother not in SMOOTHERS or (self.smoother == "wiener" and self.cutoff_ is not None):
            raise ValueError(
                f"smoother = {self.smoother!r} is out of range: allowed one of {SMOOTHERS} "
                "('wiener' with cutoff = None)"
            )
        self.smoother_ = ("wiener" if self.cutoff_ is None else None) if self.smoother == "auto" else self.smoother
        if self.method == "backstepping":
            if not (isinstance(self.kernel_cells, (int, np.integer)) and self.kernel_cells >= 2):
                raise ValueError(f"kernel_cells = {self.kernel_cells!r} is out of range: allowed an integer >= 2")
            self.kernels_, self.filter_ = well_filter(well, dt, int(self.kernel_cells))
        self.well_ = well
        self.dt_ = float(dt)
        self.trim_ = trim_samples(well, dt)
        self.latency_ = latency(well, self.cutoff_)
        return self

    def reconstruct(self, t: np.ndarray, top_force: np.ndarray, top_velocity: np.ndarray) -> BitEstimate:
        """Bit force (N) and bit velocity (m/s) on the valid window, from the top force (N) and velocity (m/s)."""
        if not hasattr(self, "dt_"):
            raise NotFittedError("this BitReconstructor is not fitted yet: call fit(well, dt) before reconstruct")
        t = np.asarray(t, dtype=float)
        dt = record_step(t)
        if abs(dt - self.dt_) > UNIFORM_TOLERANCE * self.dt_:
            raise ValueError(f"t has step {dt!r} s: allowed the fitted dt = {self.dt_!r} s (fit again for another dt)")
        force = _check_signal("top_force", "N", top_force, t.size)
        velocity = _check_signal("top_velocity", "m/s", top_velocity, t.size)
        needed = 2 * self.trim_ + 1
        if t.size < needed:
            raise ValueError(
                f"the record has {t.size} samples ({t[-1] - t[0]:g} s): allowed at least {needed} samples "
                f"({(needed - 1) * dt:g} s, twice the travel time {self.well_.travel_time:g} s plus the stencils)"
            )
        noise = None if self.smoother_ else self.noise(TopNoise.measured(force, velocity))
        if self.cutoff_ is not None:
            force = lowpass(force, dt, self.cutoff_)
            velocity = lowpass(velocity, dt, self.cutoff_)
        if self.method == "backstepping":
            bit_velocity, shifted_force = self.filter_.apply(np.array([velocity, force]))
        else:
            bit_velocity, shifted_force = march_well(self.well_, dt, velocity, force)
        if self.smoother_ == "wiener":
            bit_velocity, shifted_force = self._wiener(velocity, force, bit_velocity, shifted_force)
        bit_force = shifted_force + float(self.well_.gravity_load(self.well_.length)[0])
        return BitEstimate(t[self.trim_ : t.size - self.trim_], bit_force, bit_velocity, noise)

    def noise(self, top: TopNoise) -> LinearNoise:
        """The noise of this reconstruction's bit estimates (v, w) for white noise ``top`` on the top signals:
        the FIR matrix (backstepping) or the exact transfer matrix (characteristics), behind the zero-phase
        low-pass when there is one. Not for the Wiener smoother, whose gain depends on the record."""
        if self.smoother_:
            raise ValueError("smoother = 'wiener': its gain depends on the record, so its noise is not linear in the "
                             "top noise; allowed smoother = None")
        well, dt = self.well_, self.dt_
        transfer = self.filter_.frequency_response if self.method == "backstepping" else (
            lambda f: string_transfer_matrix(well, f))
        length = self.filter_.taps.shape[-1] if self.method == "backstepping" else 2 * self.trim_
        if self.cutoff_ is None:
            return LinearNoise(transfer, top, dt, length)
        lowpassed = butterworth_response(self.cutoff_, dt, zero_phase=True)
        return LinearNoise(lambda f: transfer(f) * lowpassed(f)[None, None, :], top, dt,
                           length + round(4.0 / (self.cutoff_ * dt)))

    def _wiener(self, velocity: np.ndarray, force: np.ndarray, *estimates: np.ndarray) -> list[np.ndarray]:
        """Spectral Wiener filter of the bit estimates (v, w~), noise carried from the top (none detected:
        the estimates pass unchanged)."""
        top_noise = np.array([white_noise_variance(velocity), white_noise_variance(force)])
        if not top_noise.any():
            return list(estimates)

        def noise_power(row: int) -> Callable[[int], np.ndarray]:
            return lambda size: top_noise @ self._transfer_power(size)[row]

        return [spectral_wiener(y, noise_power(row), self.dt_) for row, y in enumerate(estimates)]

    def _transfer_power(self, size: int) -> np.ndarray:
        """|T(f)|^2 of the string's transfer matrix on the rfft grid of ``size`` samples, kept per size (a
        study reconstructs many records of one length)."""
        cache = self.__dict__.setdefault("_transfer_powers", {})
        if size not in cache:
            cache.clear()
            cache[size] = np.abs(string_transfer_matrix(self.well_, np.fft.rfftfreq(size, self.dt_))) ** 2
        return cache[size]


def reconstruct_bit(
    well: Well,
    t: np.ndarray,
    top_force: np.ndarray,
    top_velocity: np.ndarray,
    method: str = "backstepping",
    cutoff: float | str | None = None,
    kernel_cells: int = 500,
    smoother: str | None = DEFAULT_SMOOTHER,
) -> BitEstimate:
    """One-shot :class:`BitReconstructor`:
    ``BitReconstructor(method, kernel_cells, cutoff, smoother).fit(well, dt).reconstruct(...)``."""
    reconstructor = BitReconstructor(method=method, kernel_cells=kernel_cells, cutoff=cutoff, smoother=smoother)
    return reconstructor.fit(well, record_step(t)).reconstruct(t, top_force, top_velocity)
