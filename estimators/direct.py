"""Algorithm 2, direct estimation of eps from the bit balance (paper section 5.1.2).

Sign conventions (as in :mod:`estimators.well`): w positive in compression, v
positive downward. The bit balance (7)-(8) as the project writes it,

    Mb dv_b/dt = -w_b + w(t, L) + W_bha,    w_b = w_f + a zeta eps v_b / omega,

with W_bha = (rho_bar/rho) Mb g cos(theta(L)) (:meth:`Well.bha_weight`), gives with

    psi = Mb dv_b/dt - w(t, L)  (N),    phi = v_b / omega  (m/rad),       (38)
    psi = -a zeta eps phi + C,          C = W_bha - w_f  (N).             (37), (39)

The paper folds -a zeta into its phi and writes C = -w_f + (rho_bar/rho) Mb g; a
reconstruction's constant (gravity) errors land in C as well. The friction weight
follows as w_f = W_bha - C, which holds only if the reconstruction has no such offset.

Filtering: the same Butterworth low-pass acts on w(t, L) and v_b. (37) is linear with
constant coefficients, so it holds exactly for the filtered signals too (a linear
time-invariant filter commutes with d/dt and passes C with unit DC gain): the batch
fit (:class:`DirectEstimator`) uses the zero-phase filter (scipy sosfiltfilt) and drops
`edge` seconds at each end where it is not settled, dv_b/dt by second-order central
differences (numpy gradient); with a ``valid`` mask each run of valid samples is filtered on its own
and loses its edges (as :class:`estimators.joint_direct.JointDirectEstimator`). The online fit
(:class:`OnlineDirectEstimator`) band-passes causally, which also takes C to 0, and fits on a sliding
window.

What the batch fit assumes, and how it checks it on the record (:class:`DirectEstimator`): one rock
(eps constant) over the record, and a record the law (37) explains. The fitted window is cut into
segments of at most :data:`SEGMENT` s, each fitted alone; with eps_k the segments' estimates and s_k
their standard errors, the segments agree when

    X^2 = sum_k (eps_k - eps_w)^2 / s_k^2,   eps_w = sum_k eps_k s_k^-2 / sum_k s_k^-2,

is within chi^2 with K - 1 degrees of freedom (p-value ``change_p_value_``). s_k is the
heteroskedasticity and autocorrelation consistent (Newey-West, Bartlett weights over :data:`HAC_LAG` s)
standard error of the slope: the equation error is coloured (the low-pass, the reconstruction's noise
spectrum) and the regressor periodic, so the independent-sample formula would understate it by the
correlation time. ``r_squared_`` is the plain R^2 = 1 - mean r^2 / var psi of (37), which the noise in psi
holds down (to near 0 where the noise is most of var psi); ``explained_`` the share of psi's
signal the law explains, the noise taken out of both: 1 - (mean r^2 - var r~) / (var psi - R_psi_psi), with
var r~ = R_psi_psi + 2 k eps R_phi_psi + k^2 eps^2 R_phi_phi (k = a zeta) the residual a right law leaves
(NaN where the noise is over :data:`MAX_NOISE_SHARE` of var psi: the difference is then mostly noise;
R^2 without a noise model). On one rock it is 1 in expectation, but it is an estimate: the noise terms are the
noise model's expected values, and the noise one record holds differs from them by its sampling spread, so
``explained_`` scatters about 1 and can exceed it (at SNR 5 on 30 s of sandstone, five seeds give 0.91, 1.18,
1.09, 0.98, 1.05); it is not clipped, so that the scatter shows and its mean stays unbiased. Across a formation
change it is much less (0.5 and under). ``standard_error_`` is the Newey-West standard error of the whole fit's
eps (as the segments' s_k); it understates the error on fitted spans of a few :data:`HAC_LAG` (the Bartlett
window then covers much of the record), see :data:`estimators.pipelines.MIN_FIT_SPAN`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.signal import butter, sosfiltfilt, sosfreqz
from scipy.stats import chi2
from sklearn.base import BaseEstimator

from estimators.checks import check_step, non_negative, positive, record_step, require, samples
from estimators.reconstruction.filtering import SosStream
from estimators.reconstruction.noise import LinearNoise
from estimators.well import Well

#: The fit needs at least this many samples after the edges are dropped.
MIN_SAMPLES = 10
#: The formation-change test (module docstring): segments of at most SEGMENT s, none shorter than MIN_SEGMENT s
#: (a record whose fitted window holds fewer than two is not tested); Bartlett window of the standard errors
#: (s).
SEGMENT = 10.0
MIN_SEGMENT = 4.0
HAC_LAG = 1.0
#: ``explained_`` is not determined where the noise is over this share of var psi.
MAX_NOISE_SHARE = 0.8
# Internal units of the regression: eps in MPa, forces in kN, so both unknowns are O(1..100).
_EPS_UNIT = 1e6
_FORCE_UNIT = 1e3


def _regressor_filter(cutoff: float, order: int, dt: float) -> np.ndarray:
    """The Butterworth low-pass (second-order sections) both regressors go through, forward and backward."""
    nyquist = 0.5 / dt
    require(0.0 < cutoff < nyquist, "cutoff", f"0 < cutoff < {nyquist:g} Hz (Nyquist)", cutoff)
    require(isinstance(order, int) and order >= 1, "order", "an integer >= 1", order)
    return butter(order, cutoff, fs=1.0 / dt, output="sos")


def regressor_noise(
    well: Well, noise: LinearNoise, *, cutoff: float = 10.0, order: int = 2
) -> tuple[float, float, float]:
    """Per-sample covariance (R_phi_phi, R_phi_psi, R_psi_psi) of the noise in the regressors (38) of
    :func:`bit_regressors`, for bit estimates whose noise is ``noise`` (channels (v, w)): phi = B v / omega,
    psi = Mb D B v - B w with B the zero-phase low-pass (|B|^2) and D the central difference
    (i sin(2 pi f dt) / dt)."""
    dt = noise.dt
    sos = _regressor_filter(cutoff, order, dt)
    mb, omega = well.bha.mass, well.bit.omega

    def regressors(f: np.ndarray) -> np.ndarray:
        b = np.abs(sosfreqz(sos, worN=f, fs=1.0 / dt)[1]) ** 2
        d = 1j * np.sin(2.0 * np.pi * f * dt) / dt
        return np.array([[b / omega, np.zeros_like(b)], [mb * d * b, -b]])

    covariance = noise.then(regressors, length=round(8.0 / (cutoff * dt))).covariance()
    return float(covariance[0, 0]), float(covariance[0, 1]), float(covariance[1, 1])


def bit_regressors(
    well: Well, bit_force: np.ndarray, bit_velocity: np.ndarray, dt: float, *, cutoff: float = 10.0, order: int = 2
) -> tuple[np.ndarray, np.ndarray]:
    """phi = v_b/omega (m/rad) and psi = Mb dv_b/dt - w(t, L) (N) of (38), after low-pass filtering.

    bit_force w(t, L) (N) and bit_velocity v_b (m/s) sampled every dt (s); cutoff (Hz)
    and order of the zero-phase Butterworth filter.
    """
    dt = positive(dt, "dt")
    bit_force = samples(bit_force, "bit_force", MIN_SAMPLES)
    bit_velocity = samples(bit_velocity, "bit_velocity", MIN_SAMPLES)
    require(
        bit_velocity.size == bit_force.size, "len(bit_velocity)", f"{bit_force.size}, as bit_force", bit_velocity.size
    )
    sos = _regressor_filter(cutoff, order, dt)
    force, velocity = sosfiltfilt(sos, bit_force), sosfiltfilt(sos, bit_velocity)
    psi = well.bha.mass * np.gradient(velocity, dt) - force
    return velocity / well.bit.omega, psi


def _regressor_scale(well: Well) -> float:
    """kN of psi per (MPa of eps x m/rad of phi): -a zeta 1e6/1e3."""
    return -well.bit.radius * well.bit.zeta * (_EPS_UNIT / _FORCE_UNIT)


def fit_bit_balance(
    well: Well, phi: np.ndarray, psi: np.ndarray, noise: tuple[float, ...] | None = None
) -> tuple[float, float]:
    """Batch least squares (40): (eps (Pa), C (N)) minimizing sum (psi + a zeta eps phi - C)^2.

    Linear in (eps, C), so the minimum is the solution of the 2x2 normal equations,
    solved by CasADi's linear solve: no iterations, no solver options. With the
    regressor centred the normal matrix is diagonal, hence well conditioned whatever
    the scales of phi and psi.

    noise: the per-sample covariance (R_phi_phi in (m/rad)^2, R_phi_psi in m/rad N[, R_psi_psi]) of the noise
    in (phi, psi), when known (:func:`regressor_noise`). Least squares on noisy regressors is
    biased (errors in variables): sum phi^2 holds n R_phi_phi of noise and sum phi psi holds
    n R_phi_psi, which pull eps toward zero and aside. Both are taken out of the normal
    equations (bias-compensated least squares), which is unbiased to first order.
    """
    x = _regressor_scale(well) * phi
    y = psi / _FORCE_UNIT
    centred = x - np.mean(x)
    require(np.ptp(centred) > 0.0, "bit_velocity", "a velocity that varies (eps multiplies it)", "a constant")
    design = np.column_stack((centred, np.ones_like(x)))
    normal, right = design.T @ design, design.T @ y
    if noise is not None:
        scale = _regressor_scale(well)
        normal[0, 0] -= x.size * scale**2 * noise[0]
        right[0] -= x.size * scale * noise[1] / _FORCE_UNIT
        require(
            normal[0, 0] > 0.5 * float(centred @ centred),
            "bit_velocity",
            "a regressor whose noise is under half its variance (the fit would be mostly noise)",
            f"noise {100 * (1 - normal[0, 0] / float(centred @ centred)):.0f} % of it",
        )
    solution = np.array(ca.solve(ca.DM(normal), ca.DM(right))).ravel()
    eps = solution[0]
    constant = solution[1] - eps * np.mean(x)
    return eps * _EPS_UNIT, constant * _FORCE_UNIT


def valid_runs(mask: np.ndarray, min_length: int) -> list[slice]:
    """The maximal runs of True in ``mask`` at least ``min_length`` samples long, as slices."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return [slice(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True) if b - a >= min_length]


@dataclass(frozen=True)
class Segment:
    """One segment's fit of the formation-change test: [start, end] (s from the record's first sample), eps and
    its standard error (Pa)."""

    start: float
    end: float
    intrinsic_energy: float
    standard_error: float


def slope_standard_error(x: np.ndarray, residual: np.ndarray, lags: int, denominator: float) -> float:
    """Newey-West standard error of a least-squares slope: sqrt(sum_|l|<=lags (1 - |l|/(lags+1)) gamma_l) /
    denominator, gamma_l the autocovariance sums of z = (x - mean x) r at lag l (samples), ``denominator`` the
    slope's normal-equation entry (sum (x - mean x)^2, less the noise's share when compensated)."""
    z = (x - np.mean(x)) * residual
    spectrum = np.fft.rfft(z, 2 * z.size)
    gamma = np.fft.irfft(spectrum * np.conj(spectrum))[: min(lags, z.size - 1) + 1]
    weights = 1.0 - np.arange(gamma.size) / (lags + 1.0)
    return float(np.sqrt(max(gamma[0] + 2.0 * np.sum(weights[1:] * gamma[1:]), 0.0)) / denominator)


def _segment_bounds(times: np.ndarray, dt: float) -> list[np.ndarray]:
    """Masks of the segments of the fitted samples at ``times`` (s): equal cuts of their span, each at most
    :data:`SEGMENT` s, those with under :data:`MIN_SEGMENT` s of samples dropped."""
    span = float(times[-1] - times[0])
    if span < 2 * MIN_SEGMENT:
        return []
    count = max(2, int(np.ceil(span / SEGMENT)))
    edges = times[0] + span * np.arange(count + 1) / count
    masks = [
        (times >= a) & (times <= b if k == count - 1 else times < b)
        for k, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True))
    ]
    return [m for m in masks if m.sum() * dt >= MIN_SEGMENT]


class DirectEstimator(BaseEstimator):
    """Algorithm 2 in batch: eps and C from a record of the (reconstructed) bit force and velocity.

    Parameters: the well (Mb, a, zeta, omega, W_bha), the Butterworth cutoff (Hz) and
    order, and edge (s, finite, >= 0), the length dropped at each end where the filter is not settled.
    Learned: intrinsic_energy_ (Pa), its Newey-West ``standard_error_`` (Pa, module docstring), constant_ C (N),
    friction_weight_ = W_bha - C (N),
    residual_rms_ (N), the rms misfit of (37), ``noise_compensated_``: whether the fit took
    the estimates' noise out (:func:`fit_bit_balance`; given a noise model to :meth:`fit`); and what the
    record says of the fit's assumptions (module docstring): ``r_squared_``, ``explained_``, ``segments_``
    (:class:`Segment` each) and ``change_p_value_`` (NaN with fewer than two segments), ``samples_`` and
    ``span_`` (s, the samples fitted, edges dropped).
    """

    def __init__(self, well: Well, cutoff: float = 10.0, order: int = 2, edge: float = 0.5) -> None:
        self.well = well
        self.cutoff = cutoff
        self.order = order
        self.edge = edge

    def fit(
        self,
        t: np.ndarray,
        bit_force: np.ndarray,
        bit_velocity: np.ndarray,
        noise: LinearNoise | None = None,
        valid: np.ndarray | None = None,
    ) -> DirectEstimator:
        """Fit (40) to w(t, L) (N) and v_b (m/s) sampled at the times t (s, uniform: :func:`record_step`); the
        segments' times (``segments_``) are from t[0]; ``noise``: the estimates' noise model
        (:attr:`estimators.reconstruction.BitEstimate.noise`), to take out of the fit, or None (plain least
        squares, biased toward zero by the noise in the regressor); ``valid``: the samples the fit may use (one
        flag each; default all), each run of them filtered alone."""
        self.well.bit.require_linear_law("direct")
        dt = record_step(t)
        bit_force = samples(bit_force, "bit_force", MIN_SAMPLES)
        require(bit_force.size == np.size(t), "len(bit_force)", f"{np.size(t)}, one per time", bit_force.size)
        bit_velocity = samples(bit_velocity, "bit_velocity", MIN_SAMPLES)
        require(
            bit_velocity.size == bit_force.size,
            "len(bit_velocity)",
            f"{bit_force.size}, as bit_force",
            bit_velocity.size,
        )
        mask = np.ones(bit_force.size, bool) if valid is None else np.asarray(valid, dtype=bool)
        require(mask.shape == bit_force.shape, "valid.shape", f"{bit_force.shape}, one flag per sample", mask.shape)
        edge = non_negative(self.edge, "edge")
        drop = round(edge / dt)
        runs = valid_runs(mask, 2 * drop + MIN_SAMPLES)
        require(
            bool(runs),
            "len(bit_force)" if valid is None else "valid",
            f">= {2 * drop + MIN_SAMPLES} samples ({MIN_SAMPLES} plus edge = {edge:g} s at each end)"
            + ("" if valid is None else " in one run of valid samples"),
            bit_force.size if valid is None else f"{int(mask.sum())} valid, longest run too short",
        )
        pieces = [
            bit_regressors(self.well, bit_force[r], bit_velocity[r], dt, cutoff=self.cutoff, order=self.order)
            for r in runs
        ]
        keep = [slice(drop, r.stop - r.start - drop) for r in runs]
        phi = np.concatenate([p[0][k] for p, k in zip(pieces, keep, strict=True)])
        psi = np.concatenate([p[1][k] for p, k in zip(pieces, keep, strict=True)])
        times = dt * np.concatenate([np.arange(r.start + drop, r.stop - drop) for r in runs])
        covariance = None if noise is None else regressor_noise(self.well, noise, cutoff=self.cutoff, order=self.order)
        self.noise_compensated_ = covariance is not None
        self.intrinsic_energy_, self.constant_ = fit_bit_balance(self.well, phi, psi, covariance)
        self.friction_weight_ = self.well.bha_weight() - self.constant_
        residual = self._residual(phi, psi, self.intrinsic_energy_, self.constant_)
        self.residual_rms_ = float(np.sqrt(np.mean(residual**2)))
        self.r_squared_ = float(1.0 - np.mean(residual**2) / np.var(psi))
        self.explained_ = self._explained(residual, psi, covariance)
        self.standard_error_ = self._standard_error(phi, residual, dt, covariance)
        self.samples_ = int(phi.size)
        self.span_ = self.samples_ * dt
        segments = (self._segment(phi[m], psi[m], times[m], dt, covariance) for m in _segment_bounds(times, dt))
        self.segments_ = tuple(segment for segment in segments if segment is not None)
        self.change_p_value_ = self._change_p_value()
        return self

    def _residual(self, phi: np.ndarray, psi: np.ndarray, intrinsic_energy: float, constant: float) -> np.ndarray:
        """The misfit of (37), psi + a zeta eps phi - C (N)."""
        return psi + self.well.bit.radius * self.well.bit.zeta * intrinsic_energy * phi - constant

    def _explained(self, residual: np.ndarray, psi: np.ndarray, covariance: tuple[float, ...] | None) -> float:
        """The share of psi's signal the law explains, the noise taken out (module docstring)."""
        if covariance is None:
            return self.r_squared_
        r_phi_phi, r_phi_psi, r_psi_psi = covariance
        if r_psi_psi > MAX_NOISE_SHARE * np.var(psi):
            return float("nan")
        k = self.well.bit.radius * self.well.bit.zeta * self.intrinsic_energy_
        noise = r_psi_psi + 2.0 * k * r_phi_psi + k * k * r_phi_phi
        return float(1.0 - (np.mean(residual**2) - noise) / (np.var(psi) - r_psi_psi))

    def _segment(self, phi, psi, times, dt, covariance) -> Segment | None:
        """One segment fitted alone, with the slope's Newey-West standard error; None where the segment's regressor
        is too flat or too noisy for a fit of its own (:func:`fit_bit_balance`'s checks): it is left out."""
        try:
            eps, constant = fit_bit_balance(self.well, phi, psi, covariance)
        except ValueError:
            return None
        error = self._standard_error(phi, self._residual(phi, psi, eps, constant), dt, covariance)
        return Segment(float(times[0]), float(times[-1]), eps, error)

    def _standard_error(self, phi, residual, dt, covariance) -> float:
        """The Newey-West standard error (Pa) of eps fitted to ``phi`` (m/rad) with the misfit ``residual`` (N),
        Bartlett weights over :data:`HAC_LAG` s (module docstring)."""
        x = self.well.bit.radius * self.well.bit.zeta * phi  # N per Pa
        denominator = float(np.sum((x - x.mean()) ** 2))
        if covariance is not None:
            denominator -= x.size * (self.well.bit.radius * self.well.bit.zeta) ** 2 * covariance[0]
        return slope_standard_error(x, residual, round(HAC_LAG / dt), max(denominator, 1e-300))

    def _change_p_value(self) -> float:
        """P-value of X^2 (module docstring) under one rock; NaN with fewer than two segments."""
        if len(self.segments_) < 2:
            return float("nan")
        eps = np.array([s.intrinsic_energy for s in self.segments_])
        weight = 1.0 / np.maximum([s.standard_error**2 for s in self.segments_], 1e-300)
        mean = np.sum(weight * eps) / np.sum(weight)
        return float(chi2.sf(np.sum(weight * (eps - mean) ** 2), eps.size - 1))


class OnlineDirectEstimator(BaseEstimator):
    """Algorithm 2 online: eps from the bit balance (37) by sliding-window recursive least squares.

    One sample of the (reconstructed) bit force w(t, L) (N) and bit velocity v_b (m/s) per
    :meth:`update`, at the fixed interval ``dt`` (s). Per sample:

    1. a causal band-pass of both signals (2nd-order Butterworth high-pass at ``band[0]`` and
       low-pass at ``band[1]``, Hz), started at rest on the first sample. (37) holds for the
       band-passed signals too (the filter is linear and time invariant, commutes with d/dt, and
       takes C to 0), so only eps is left to fit, psi_f = -a zeta eps phi_f;
    2. psi = Mb dv_b/dt - w(t, L) (38) with the central difference, one sample late;
    3. least squares of psi_f on x = -a zeta phi_f over the last ``window`` seconds:
       eps = sum(x psi_f) / sum(x^2), kept as running sums (recomputed exactly every window
       so rounding cannot accumulate); given the streamed estimates' noise model (``noise``,
       :meth:`estimators.reconstruction.StreamingReconstructor.noise`), the noise's share of both
       sums, n R_xx and n R_x_psi, is taken out (bias-compensated least squares, as
       :func:`fit_bit_balance`).

    Why a band-pass and a rectangular window, not the textbook RLS with exponential forgetting
    on (psi, phi, 1): after a formation change the bit velocity drops (or rises) by several
    times its swing, and that step, an offset between two clusters of samples, dominates a
    least-squares fit of (37) with a constant until the old rock is forgotten; and exponential
    forgetting weighs a sample by its regressor power, so a rock that moves the bit more (sandstone
    against granite: 2 to 3 times the swing) keeps outweighing the new one for many memories.
    The band-pass removes the offset; the window
    forgets the old rock entirely after ``window`` seconds.

    Parameters: the well (a, zeta, omega, Mb), dt (s), window (s), band (Hz), noise (the noise model
    of the bit estimates it is fed, or None: plain least squares).
    After :meth:`reset`: ``sos_`` (the band-pass, high-pass section first), ``regressor_noise_`` (the noise's
    per-sample share (R_x_psi, R_xx) of the sums, zeros without ``noise``) and ``window_samples_`` (the
    window, samples); the Observer FMU ships them (``drillcosim fmu build-observer --rock-tracker``).
    State: ``intrinsic_energy_`` (Pa; NaN until the window is half full, so that neither the
    band-pass's start nor a few samples decide it, and while the noise would be over half the
    regressor's power) and ``samples_`` (samples in the window).
    w_f is not estimated (the band-pass removes C; the batch :class:`DirectEstimator` gives it).
    """

    def __init__(
        self,
        well: Well,
        dt: float,
        window: float = 10.0,
        band: tuple[float, float] = (0.3, 3.0),
        noise: LinearNoise | None = None,
    ) -> None:
        self.well = well
        self.dt = dt
        self.window = window
        self.band = band
        self.noise = noise

    def reset(self) -> OnlineDirectEstimator:
        """Start a new stream: empty window, filters to be started at the next sample."""
        self.well.bit.require_linear_law("tracker")
        dt = positive(self.dt, "dt")
        window = positive(self.window, "window")
        low, high = (float(b) for b in self.band)
        nyquist = 0.5 / dt
        require(0.0 < low < high < nyquist, "band", f"0 < low < high < {nyquist:g} Hz (Nyquist)", self.band)
        size = round(window / dt)
        require(size >= MIN_SAMPLES, "window", f">= {MIN_SAMPLES * dt:g} s ({MIN_SAMPLES} samples)", window)
        self.sos_ = np.vstack(
            [butter(2, low, "highpass", fs=1.0 / dt, output="sos"), butter(2, high, fs=1.0 / dt, output="sos")]
        )
        self.regressor_noise_ = np.zeros(2) if self.noise is None else self._regressor_noise(self.noise, low)
        self._stream: SosStream | None = None
        self._origin = [0.0, 0.0]
        self._recent: list[list[float]] = []  # the last three filtered (force, velocity)
        self.window_samples_ = size
        self._products = np.zeros((size, 2))  # (x psi, x^2) of the samples in the window, a ring
        self._sums = [0.0, 0.0]
        self._count = 0
        self.samples_ = 0
        self.intrinsic_energy_ = float("nan")
        return self

    def update(self, bit_force: float, bit_velocity: float) -> float:
        """Take the next sample of w(t, L) (N) and v_b (m/s); return eps (Pa) on the window so far."""
        if not hasattr(self, "sos_"):
            self.reset()
        sample = [float(bit_force), float(bit_velocity)]  # the per-sample arithmetic on Python floats
        require(all(map(math.isfinite, sample)), "bit_force, bit_velocity", "finite values", tuple(sample))
        if self._stream is None:  # start the band-pass at rest on the first sample
            self._stream = SosStream(self.sos_, np.zeros((self.sos_.shape[0], 2, 2)))
            self._origin = sample
        filtered = self._stream.step([value - origin for value, origin in zip(sample, self._origin, strict=True)])
        self._recent = [*self._recent[-2:], filtered]
        if len(self._recent) == 3:
            (_, v0), (force, velocity), (_, v2) = self._recent
            psi = self.well.bha.mass * (v2 - v0) / (2.0 * self.dt) - force
            x = -self.well.bit.radius * self.well.bit.zeta * velocity / self.well.bit.omega
            self._add(x * psi, x * x)
        return self.intrinsic_energy_

    def _add(self, product: float, square: float) -> None:
        """The window's sums with the sample's x psi (``product``) and x^2 (``square``) in, the oldest out."""
        size = self._products.shape[0]
        slot = self._count % size
        old_product, old_square = self._products[slot].tolist()
        self._sums = [self._sums[0] + (product - old_product), self._sums[1] + (square - old_square)]
        self._products[slot] = (product, square)
        self._count += 1
        if self._count % size == 0:  # exact sums once per window: no drift from the running updates
            self._sums = self._products.sum(axis=0).tolist()
        self.samples_ = min(self._count, size)
        noise_product, noise_square = self.regressor_noise_.tolist()
        numerator = self._sums[0] - self.samples_ * noise_product
        denominator = self._sums[1] - self.samples_ * noise_square
        ready = 2 * self.samples_ >= size and denominator > 0.5 * self._sums[1]
        self.intrinsic_energy_ = numerator / denominator if ready else float("nan")

    def _regressor_noise(self, noise: LinearNoise, low: float) -> np.ndarray:
        """Per-sample (R_x_psi, R_xx) of the noise in (x, psi) of step 3, from the estimates' ``noise``."""
        require(abs(noise.dt - self.dt) <= 1e-9 * self.dt, "noise.dt", f"{self.dt!r} s, the estimator's", noise.dt)
        sos, dt, w = self.sos_, self.dt, self.well

        def regressors(f: np.ndarray) -> np.ndarray:
            b = sosfreqz(sos, worN=f, fs=1.0 / dt)[1]
            d = 1j * np.sin(2.0 * np.pi * f * dt) / dt
            x = -w.bit.radius * w.bit.zeta / w.bit.omega * b
            return np.array([[x, np.zeros_like(b)], [w.bha.mass * d * b, -b]])

        covariance = noise.then(regressors, length=round(8.0 / (low * dt))).covariance()
        return np.array([covariance[0, 1], covariance[0, 0]])

    def track(self, t: np.ndarray, bit_force: np.ndarray, bit_velocity: np.ndarray) -> np.ndarray:
        """Reset, then update with every sample of the record at the times t (s, of step ``dt``): eps (Pa) after
        each sample."""
        self.reset()  # checks dt first
        check_step(t, self.dt, "the estimator's")
        bit_force = samples(bit_force, "bit_force", 3)
        require(bit_force.size == np.size(t), "len(bit_force)", f"{np.size(t)}, one per time", bit_force.size)
        bit_velocity = samples(bit_velocity, "bit_velocity", 3)
        require(
            bit_velocity.size == bit_force.size,
            "len(bit_velocity)",
            f"{bit_force.size}, as bit_force",
            bit_velocity.size,
        )
        return np.array([self.update(f, v) for f, v in zip(bit_force, bit_velocity, strict=True)])
