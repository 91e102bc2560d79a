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

Torsion (section 7.2, ``torsion=True``): the bit torque tau(t, L) (N m) and angular velocity Omega(t, L)
(rad/s) from the top torque and angular velocity, by the same two methods on the torsional waves
(:mod:`estimators.reconstruction.waves`); the window is then the slower (torsional) wave's.

Side friction (section 7.1): when the well has any, ``"characteristics"`` adds the wall's kinetic force to
the marching's source, axial and torsional coupled through the sliding direction
(:mod:`estimators.reconstruction.characteristics`), and the estimate carries a ``valid`` mask: True where
every point of the string that the estimate depends on slides faster than v_c (1 + ``margin``), even
between the record's samples (:mod:`estimators.reconstruction.characteristics`, "Validity"). The
backstepping kernels are linear and cannot carry it: a well with friction needs ``"characteristics"``
(or ``friction=False``, the friction ignored).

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

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted

from estimators.checks import check_step, positive, record_step, require, sample_interval
from estimators.reconstruction.backstepping import wave_filter, well_filter
from estimators.reconstruction.characteristics import (
    DEFAULT_SLIDING_MARGIN,
    TopRecord,
    lost_samples,
    march_string,
    sliding_sections,
    sliding_steps,
    sliding_transfer_matrix,
)
from estimators.reconstruction.estimate import BitEstimate
from estimators.reconstruction.filtering import (
    butterworth_response,
    default_cutoff,
    latency,
    lowpass,
    noise_to_smooth,
    spectral_wiener,
    wave_transfer_matrix,
)
from estimators.reconstruction.fir import split_lag
from estimators.reconstruction.noise import LinearNoise, StackedTopNoise, TopNoise, stack_noises
from estimators.reconstruction.options import DEFAULT_SMOOTHER, METHODS, SMOOTHERS
from estimators.reconstruction.quantisation import dequantised
from estimators.reconstruction.waves import WaveSection, axial_sections, torsional_sections
from estimators.well import Well


def trim_samples(well: Well, dt: float, torsion: bool = False) -> int:
    """Samples lost at each end of the record without side friction: sum over sections of floor(tau_i/dt) + 2,
    of the torsional waves' when ``torsion`` (the slower)."""
    return wave_trim(torsional_sections(well) if torsion else axial_sections(well), dt)


def wave_trim(sections: tuple[WaveSection, ...], dt: float) -> int:
    """sum over ``sections`` of floor(tau_i/dt) + 2: the FIR's lead (and delay) of one wave system."""
    return sum(split_lag(s.travel_time / dt)[0] + 2 for s in sections)


def check_cutoff(cutoff: object, well: Well) -> float | None:
    """The low-pass cut-off (Hz) ``cutoff`` stands for: a finite number > 0 (not a bool: True is no frequency),
    ``"auto"`` (:func:`estimators.reconstruction.filtering.default_cutoff`) or None (no filtering); ValueError
    naming ``cutoff`` otherwise. Its upper bound, Nyquist, is checked by the filter
    (:func:`estimators.reconstruction.filtering.butterworth`)."""
    if cutoff is None:
        return None
    if isinstance(cutoff, str) and cutoff == "auto":
        return default_cutoff(well)
    require(
        isinstance(cutoff, (int, float, np.integer, np.floating)) and not isinstance(cutoff, bool),
        "cutoff",
        "a frequency in Hz, 'auto' or None",
        cutoff,
    )
    return positive(cutoff, "cutoff")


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

    Parameters: ``well``, the string reconstructed; ``method`` in :data:`METHODS`; ``kernel_cells``, the
    backstepping kernel grid over the whole string (intervals, split among sections pro rata to length;
    the paper uses 500); ``cutoff``, the low-pass cut-off (Hz), ``"auto"`` or None
    (no filtering); ``smoother``, None, ``"wiener"`` (then ``cutoff`` must be None; a top signal quantised by its
    sensor coarser than its resolution floor is first dequantised,
    :func:`estimators.reconstruction.quantisation.dequantised`) or ``"auto"``
    (the default, as on the command line: ``"wiener"`` without a cut-off, None with one); ``torsion``: also
    the bit torque and angular velocity (the well needs its torsion fields); ``friction``: use the well's
    side friction (characteristics only; False ignores it); ``margin``: the validity mask's, |u| > v_c
    (1 + margin) (docs/decisions.md).

    Learned at :meth:`fit`: ``dt_`` (s), ``cutoff_`` (Hz or None), ``smoother_`` (None or "wiener"),
    ``trim_`` (samples), ``latency_`` (s, see :func:`estimators.reconstruction.filtering.latency`)
    and, for backstepping, ``kernels_`` (one :class:`estimators.reconstruction.kernels.SectionKernels`
    per section) and ``filter_`` (the well's FIR matrix, (v, w~)(L) <- (v, w)(0)), with torsion
    ``torsion_filter_`` ((Omega, tau)(L) <- (Omega, tau)(0)); ``friction_`` (whether the wall's friction is
    marched).
    """

    def __init__(
        self,
        well: Well,
        method: str = "backstepping",
        kernel_cells: int = 500,
        cutoff: float | str | None = None,
        smoother: str | None = DEFAULT_SMOOTHER,
        torsion: bool = False,
        friction: bool = True,
        margin: float = DEFAULT_SLIDING_MARGIN,
    ) -> None:
        self.well = well
        self.method = method
        self.kernel_cells = kernel_cells
        self.cutoff = cutoff
        self.smoother = smoother
        self.torsion = torsion
        self.friction = friction
        self.margin = margin

    def fit(self, t: np.ndarray) -> BitReconstructor:
        """Compute everything that does not depend on the measurements, for records sampled as ``t`` (s, uniform:
        :func:`record_step`; only its step matters, so any record of that step can be reconstructed after)."""
        well = self.well
        dt = sample_interval(record_step(t), well, "t's step")
        if self.method not in METHODS:
            raise ValueError(f"method = {self.method!r} is out of range: allowed one of {METHODS}")
        self.cutoff_ = check_cutoff(self.cutoff, well)
        if self.smoother not in SMOOTHERS or (self.smoother == "wiener" and self.cutoff_ is not None):
            raise ValueError(
                f"smoother = {self.smoother!r} is out of range: allowed one of {SMOOTHERS} "
                "('wiener' with cutoff = None)"
            )
        self.smoother_ = ("wiener" if self.cutoff_ is None else None) if self.smoother == "auto" else self.smoother
        if not (np.isfinite(self.margin) and self.margin >= 0.0):
            raise ValueError(f"margin = {self.margin!r} is out of range: allowed a finite value >= 0")
        if self.torsion:
            well.check_torsion()
        self.friction_ = bool(self.friction) and well.friction.static > 0.0
        if self.friction_ and self.method != "characteristics":
            raise ValueError(
                f"method = {self.method!r} is out of range for a well with side friction (static = "
                f"{well.friction.static:g}): allowed 'characteristics', the method that marches the "
                "wall's friction (or friction = False to ignore it)"
            )
        if self.method == "backstepping":
            if not (isinstance(self.kernel_cells, (int, np.integer)) and self.kernel_cells >= 2):
                raise ValueError(f"kernel_cells = {self.kernel_cells!r} is out of range: allowed an integer >= 2")
            self.kernels_, self.filter_ = well_filter(well, dt, int(self.kernel_cells))
            if self.torsion:
                self.torsion_filter_ = wave_filter(torsional_sections(well), dt, int(self.kernel_cells))[1]
        self.dt_ = float(dt)
        self.trim_ = (
            lost_samples(well, dt, torsion=bool(self.torsion))
            if self.friction_
            else trim_samples(well, dt, bool(self.torsion))
        )
        self.latency_ = latency(well, self.cutoff_)
        return self

    def reconstruct(
        self,
        t: np.ndarray,
        top_force: np.ndarray,
        top_velocity: np.ndarray,
        top_torque: np.ndarray | None = None,
        top_angular_velocity: np.ndarray | None = None,
    ) -> BitEstimate:
        """Bit force (N) and bit velocity (m/s) on the valid window, from the top force (N) and velocity (m/s),
        and with torsion the bit torque (N m) and angular velocity (rad/s) from the top's."""
        check_is_fitted(self, "dt_")
        t = np.asarray(t, dtype=float)
        dt = check_step(t, self.dt_, "the fitted")
        force = _check_signal("top_force", "N", top_force, t.size)
        velocity = _check_signal("top_velocity", "m/s", top_velocity, t.size)
        twist = None
        if self.torsion:
            for name, value in (("top_torque", top_torque), ("top_angular_velocity", top_angular_velocity)):
                if value is None:
                    raise ValueError(f"{name} = None is out of range: allowed a signal (torsion = True)")
            twist = [
                _check_signal("top_angular_velocity", "rad/s", top_angular_velocity, t.size),
                _check_signal("top_torque", "N m", top_torque, t.size),
            ]
        needed = 2 * self.trim_ + 1
        if t.size < needed:
            raise ValueError(
                f"the record has {t.size} samples ({t[-1] - t[0]:g} s): allowed at least {needed} samples "
                f"({(needed - 1) * dt:g} s, twice the travel time {self.well.travel_time:g} s plus the stencils)"
            )
        steady = (float(np.mean(velocity)), float(np.mean(force)), *([float(np.mean(twist[0]))] if twist else []))
        noise = None if self.smoother_ else self.noise(TopNoise.measured(force, velocity), steady)
        joint_noise = (
            None
            if self.smoother_ or twist is None
            else self.joint_noise(TopNoise.measured(force, velocity), TopNoise.measured(twist[1], twist[0]), steady)
        )
        if self.smoother_ == "wiener":  # a sensor's coarse steps are no white noise: taken out before (quantisation)
            force, velocity = dequantised(force, dt), dequantised(velocity, dt)
            twist = None if twist is None else [dequantised(x, dt) for x in twist]
        if self.cutoff_ is not None:
            force = lowpass(force, dt, self.cutoff_)
            velocity = lowpass(velocity, dt, self.cutoff_)
            twist = None if twist is None else [lowpass(x, dt, self.cutoff_) for x in twist]
        kept = slice(self.trim_, t.size - self.trim_)
        valid = None
        gravity = float(self.well.gravity_load(self.well.length)[0])
        if self.method == "backstepping":
            bit_velocity, shifted_force = self._window(self.filter_.apply(np.array([velocity, force])), t.size)
            bit_twist = None if twist is None else self._window(self.torsion_filter_.apply(np.array(twist)), t.size)
        else:
            top = TopRecord(velocity, force, *(twist or (None, None)))
            marched = march_string(self.well, dt, top, friction=self.friction_, margin=self.margin)
            bit_velocity, shifted_force = marched.bit_velocity[kept], marched.bit_force[kept] - gravity
            bit_twist = None if twist is None else [marched.bit_angular_velocity[kept], marched.bit_torque[kept]]
            valid = marched.sliding[kept] if self.friction_ else None
        if self.smoother_ == "wiener":
            bit_velocity, shifted_force = self._wiener(
                axial_sections(self.well), velocity, force, bit_velocity, shifted_force
            )
            if twist is not None:
                bit_twist = self._wiener(torsional_sections(self.well), *twist, *bit_twist)
        bit_force = shifted_force + gravity
        omega, torque = (None, None) if bit_twist is None else bit_twist
        return BitEstimate(t[kept], bit_force, bit_velocity, noise, torque, omega, valid, joint_noise)

    def _window(self, filtered: np.ndarray, size: int) -> np.ndarray:
        """A FIR's output (samples lead .. size-1-lead) cut to the window ``trim_`` .. size-1-``trim_``."""
        cut = (filtered.shape[-1] - (size - 2 * self.trim_)) // 2
        return filtered[:, cut : filtered.shape[-1] - cut]

    def noise(self, top: TopNoise, steady: tuple[float, ...] | None = None) -> LinearNoise:
        """The noise of this reconstruction's axial bit estimates (v, w) for white noise ``top`` (top velocity,
        top force) on the top signals: the FIR matrix (backstepping) or the exact transfer matrix
        (characteristics), behind the zero-phase low-pass when there is one. Not for the Wiener smoother, whose
        gain depends on the record. With the wall's friction the marching is not linear: its noise is that of
        its linearization about steady sliding at ``steady`` = the top's mean (velocity m/s, force N[, angular
        velocity rad/s]) (:func:`estimators.reconstruction.characteristics.sliding_sections`)."""
        transfer, length = (
            (self.filter_.frequency_response, self.filter_.taps.shape[-1])
            if self.method == "backstepping"
            else (None, 0)
        )
        return self._linear_noise(self._systems(steady)[0], transfer, length, top)

    def torsion_noise(self, top: TopNoise, steady: tuple[float, ...] | None = None) -> LinearNoise:
        """As :meth:`noise` for the torsional bit estimates (Omega, tau), ``top`` the white noise of the top
        angular velocity ((rad/s)^2, in the ``velocity`` field) and the top torque ((N m)^2, ``force``): the
        same linear map on the torsional waves (:mod:`estimators.reconstruction.waves`)."""
        if not self.torsion:
            raise ValueError("torsion = False: this reconstruction has no torsional estimates; allowed torsion = True")
        transfer, length = (
            (self.torsion_filter_.frequency_response, self.torsion_filter_.taps.shape[-1])
            if self.method == "backstepping"
            else (None, 0)
        )
        return self._linear_noise(self._systems(steady)[1], transfer, length, top)

    def joint_noise(self, axial: TopNoise, torsional: TopNoise, steady: tuple[float, ...] | None = None) -> LinearNoise:
        """The noise of the four bit estimates (v, w, Omega, tau) for white noise on the four top signals (``axial``
        as :meth:`noise`'s ``top``, ``torsional`` as :meth:`torsion_noise`'s): without the wall's friction the two
        systems' models side by side (independent); with it the marching linearized about ``steady`` as a whole
        (:func:`estimators.reconstruction.characteristics.sliding_transfer_matrix`), whose contact force F_N(w)
        puts the force's noise into the torque."""
        if not self.friction_:
            return stack_noises(self.noise(axial, steady), self.torsion_noise(torsional, steady))
        if not self.torsion:
            raise ValueError("torsion = False: this reconstruction has no torsional estimates; allowed torsion = True")
        self._systems(steady)  # checks steady
        steps = sliding_steps(self.well, *steady)
        return self._linear_noise(
            (), lambda f: sliding_transfer_matrix(steps, f), 2 * self.trim_, StackedTopNoise(axial, torsional)
        )

    def _systems(self, steady: tuple[float, ...] | None) -> tuple[tuple[WaveSection, ...], ...]:
        """The (axial, torsional) wave systems the noise goes through: the well's, or with the wall's friction its
        linearization about ``steady`` (:meth:`noise`)."""
        well = self.well
        if not self.friction_:
            return axial_sections(well), torsional_sections(well) if self.torsion else ()
        if steady is None or len(steady) != (3 if self.torsion else 2):
            raise ValueError(
                f"steady = {steady!r} is out of range for a reconstruction with the wall's friction: "
                "allowed the top's mean (velocity, force[, angular velocity with torsion])"
            )
        return (*sliding_sections(well, *steady), ())[:2]

    def _linear_noise(
        self, sections: tuple[WaveSection, ...], transfer: Callable | None, length: int, top: TopNoise | StackedTopNoise
    ) -> LinearNoise:
        """The :class:`LinearNoise` of a linear map of the top signals, behind the low-pass if any: ``transfer``
        its response (a FIR's, ``length`` taps, or the coupled marching's) or, None, the exact transfer matrix of
        the wave system ``sections`` over the window 2 ``trim_``."""
        if self.smoother_:
            raise ValueError(
                "smoother = 'wiener': its gain depends on the record, so its noise is not linear in the "
                "top noise; allowed smoother = None"
            )
        if transfer is None:
            transfer, length = (lambda f: wave_transfer_matrix(sections, f)), 2 * self.trim_
        dt = self.dt_
        if self.cutoff_ is None:
            return LinearNoise(transfer, top, dt, length)
        lowpassed = butterworth_response(self.cutoff_, dt, zero_phase=True)
        return LinearNoise(
            lambda f: transfer(f) * lowpassed(f)[None, None, :], top, dt, length + round(4.0 / (self.cutoff_ * dt))
        )

    def _wiener(
        self, sections: tuple[WaveSection, ...], velocity: np.ndarray, force: np.ndarray, *estimates: np.ndarray
    ) -> list[np.ndarray]:
        """Spectral Wiener filter of the bit estimates (V, F) of one wave system, noise carried from the top by
        its transfer matrix without the wall's friction (none detected: the estimates pass unchanged)."""
        top_noise = np.array([noise_to_smooth(velocity), noise_to_smooth(force)])
        if not top_noise.any():
            return list(estimates)

        def noise_power(row: int) -> Callable[[int], np.ndarray]:
            return lambda size: top_noise @ self._transfer_power(sections, size)[row]

        return [spectral_wiener(y, noise_power(row), self.dt_) for row, y in enumerate(estimates)]

    def _transfer_power(self, sections: tuple[WaveSection, ...], size: int) -> np.ndarray:
        """|T(f)|^2 of a wave system's transfer matrix on the rfft grid of ``size`` samples, kept per system and
        size (a study reconstructs many records of one length)."""
        cache = self.__dict__.setdefault("_transfer_powers", {})
        if (sections, size) not in cache:
            if len(cache) > 2:
                cache.clear()
            cache[sections, size] = np.abs(wave_transfer_matrix(sections, np.fft.rfftfreq(size, self.dt_))) ** 2
        return cache[sections, size]


def reconstruct_bit(
    well: Well,
    t: np.ndarray,
    top_force: np.ndarray,
    top_velocity: np.ndarray,
    method: str = "backstepping",
    cutoff: float | str | None = None,
    kernel_cells: int = 500,
    smoother: str | None = DEFAULT_SMOOTHER,
    top_torque: np.ndarray | None = None,
    top_angular_velocity: np.ndarray | None = None,
    friction: bool = True,
    margin: float = DEFAULT_SLIDING_MARGIN,
) -> BitEstimate:
    """One-shot :class:`BitReconstructor`: ``BitReconstructor(well, method, kernel_cells, cutoff, smoother, torsion,
    friction, margin).fit(t).reconstruct(t, ...)``, with torsion when the top torque is given."""
    reconstructor = BitReconstructor(
        well,
        method=method,
        kernel_cells=kernel_cells,
        cutoff=cutoff,
        smoother=smoother,
        torsion=top_torque is not None,
        friction=friction,
        margin=margin,
    )
    return reconstructor.fit(t).reconstruct(t, top_force, top_velocity, top_torque, top_angular_velocity)
