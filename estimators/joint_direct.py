"""Algorithm 2 with both bit balances: eps and w_f from the axial (9) and the torque balance (paper 7.2).

Sign conventions (as in :mod:`estimators.well`): w positive in compression, v positive downward,
Omega and the torque tau positive in the drilling direction (tau(t, L): the string's torque on the
BHA). With torsion the bit turns at its own Omega_b, so the depth of cut per radian of (8) is
d = v_b / Omega_b, and the two balances of the BHA (docs/model.md, section 7) read

    Mb dv_b/dt = w(t, L) + W_bha - w_f - a zeta eps d                        (7)-(9)
    I_b dOmega_b/dt = tau(t, L) - a^2 eps d / 2 - mu_gamma a w_f / 2         (Detournay and Defourny 1992)

With y_a = Mb dv_b/dt - w(t, L) - W_bha (N) and y_t = I_b dOmega_b/dt - tau(t, L) (N m), both are linear
in theta = (eps, w_f) and share its two unknowns:

    y_a = -a zeta eps d - w_f,      y_t = -(a^2 / 2) eps d - (mu_gamma a / 2) w_f.

Sharing w_f is what the torque adds beyond a second look at the fluctuations: the two means alone fix
eps, mean(y_a) - 2 mean(y_t) / (mu_gamma a) = a (1 / mu_gamma - zeta) eps mean(d) (the torque-weight
relation of the cutting bit), and the mean of d is known far better than its swing under noise. The
price: a constant error in either bit estimate (a reconstruction's static load) biases eps, where the
axial-only fit (:mod:`estimators.direct`) absorbs it in its free constant C.

Filtering: d is formed sample by sample, then the same Butterworth low-pass B acts on d, v_b, Omega_b,
w(t, L) and tau(t, L); both balances are linear with constant coefficients in (d, dv_b/dt, dOmega_b/dt,
w, tau), so they hold exactly for the filtered signals (B commutes with d/dt and passes the constants
with unit DC gain). Filtering v_b and Omega_b first and dividing them would not be exact.

Weighting and noise (errors in variables). Per sample the equation errors e = y - X theta are, for
noise in the bit estimates, e_k = y~_k + c_k eps d~ with c = (a zeta, a^2 / 2): the shared d~ correlates
them. The fit is generalized least squares with the 2x2 weight Sigma_e^-1, Sigma_e = R_yy +
eps (c R_dy' + R_dy c') + eps^2 R_dd c c' from the regressors' noise covariances R (given the noise of
the bit estimates; two passes, eps from the pass before), or from the covariance of the residuals of a
first fit of each balance alone when no noise is given. The noise's share of the normal equations,
n R_dd c' W c in the (eps, eps) entry and -n c' W R_dy in the eps right-hand side, is subtracted
(bias-compensated least squares, as :func:`estimators.direct.fit_bit_balance`).
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np
from scipy.signal import butter, sosfilt_zi, sosfiltfilt, sosfreqz
from sklearn.base import BaseEstimator

from estimators.checks import check_step, positive, record_step, require, samples
from estimators.direct import MIN_SAMPLES, valid_runs
from estimators.reconstruction.filtering import SosStream
from estimators.reconstruction.noise import LinearNoise, TopNoise, stack_noises
from estimators.well import Well

# Internal units of the regression: eps in MPa, w_f and y_a in kN, y_t in kN m: all unknowns O(1..100).
_EPS_UNIT = 1e6
_LOAD_UNIT = 1e3

#: The four bit signals, in the order the fits take them.
BIT_SIGNALS = ("bit_force", "bit_velocity", "bit_torque", "bit_angular_velocity")


def white_bit_noise(dt: float, velocity_variance: float, force_variance: float) -> LinearNoise:
    """The noise model of bit estimates carrying white noise of the given per-sample variances, independent
    per sample and channel: channels (bit velocity (m/s)^2, bit force N^2), or for the torsional pair (bit
    angular velocity (rad/s)^2, bit torque (N m)^2). For bit signals measured downhole, or simulated truth with
    noise added; a reconstruction gives its own (coloured) model."""
    dt = positive(dt, "dt")
    for value, name in ((velocity_variance, "velocity_variance"), (force_variance, "force_variance")):
        require(np.isfinite(value) and value >= 0.0, name, "a finite variance >= 0", value)
    return LinearNoise(
        lambda f: np.eye(2)[:, :, None] * np.ones_like(f)[None, None, :],
        TopNoise(float(velocity_variance), float(force_variance)),
        dt,
    )


def _law(well: Well, torque_offset: bool) -> tuple[np.ndarray, np.ndarray]:
    """c (kN per MPa per m/rad, kN m per MPa per m/rad) and E (2, 1 or 2) of the rows [-c_k d, -E_k] of the two
    balances in internal units, for the unknowns (eps MPa, w_f kN[, delta_t kN m]): E = [[1], [mu_gamma a / 2]],
    with a column [0, 1] more for the torque balance's own constant delta_t when ``torque_offset``."""
    a, bit = well.bit.radius, well.bit
    scale = _EPS_UNIT / _LOAD_UNIT
    nuisance = np.array([[1.0, 0.0], [0.5 * bit.mu_gamma * a, 1.0]])
    return np.array([a * bit.zeta * scale, 0.5 * a * a * scale]), nuisance if torque_offset else nuisance[:, :1]


def _check_signals(bit_force, bit_velocity, bit_torque, bit_angular_velocity, valid, min_length: int):
    arrays = [
        samples(x, name, min_length)
        for x, name in zip((bit_force, bit_velocity, bit_torque, bit_angular_velocity), BIT_SIGNALS, strict=True)
    ]
    n = arrays[0].size
    for x, name in zip(arrays[1:], BIT_SIGNALS[1:], strict=True):
        require(x.size == n, f"len({name})", f"{n}, as bit_force", x.size)
    if valid is None:
        mask = np.ones(n, dtype=bool)
    else:
        mask = np.asarray(valid)
        require(mask.shape == (n,), "valid.shape", f"({n},), one flag per sample", mask.shape)
        require(mask.dtype == bool or bool(np.isin(mask, (0, 1)).all()), "valid", "booleans (or 0/1)", mask.dtype)
        mask = mask.astype(bool)
    omega = arrays[3][mask]
    require(
        omega.size == 0 or float(omega.min()) > 0.0,
        "bit_angular_velocity",
        "> 0 rad/s on every valid sample (d = v_b / Omega_b; mark stick phases invalid)",
        float(omega.min()) if omega.size else None,
    )
    return arrays, mask


def _regressor_noise(
    well: Well,
    response: Callable[[np.ndarray], np.ndarray],
    length: int,
    noise: LinearNoise,
    omega: float,
    depth: float,
) -> np.ndarray:
    """(3, 3) per-sample covariance of the noise in (d (m/rad), y_a (kN), y_t (kN m)) after the filter of
    frequency response ``response(f)`` (the low-pass as it acts on the samples: |B|^2 zero phase, B causal;
    ``length``: its impulse response's, samples), from the noise of the four bit estimates (channels (v, w,
    Omega, tau): :func:`estimators.reconstruction.noise.stack_noises` of two independent pairs, or a coupled
    model). d~ = v~ / Omega - d Omega~ / Omega to first order about the means ``omega`` (rad/s) and ``depth``
    (m/rad)."""
    mb, ib, dt = well.bha.mass, well.bha.inertia, noise.dt

    def regressors(f: np.ndarray) -> np.ndarray:
        """(d, y_a, y_t) from (v, w, Omega, tau)."""
        b = response(f)
        derivative = 1j * np.sin(2.0 * np.pi * f * dt) / dt
        rows = np.zeros((3, 4, f.size), dtype=complex)
        rows[0, 0], rows[0, 2] = b / omega, -depth / omega * b
        rows[1, 0], rows[1, 1] = mb * derivative * b / _LOAD_UNIT, -b / _LOAD_UNIT
        rows[2, 2], rows[2, 3] = ib * derivative * b / _LOAD_UNIT, -b / _LOAD_UNIT
        return rows

    return noise.then(regressors, length=length).covariance()


def _four_channels(
    axial: LinearNoise | None, torsional: LinearNoise | None, noise: LinearNoise | None
) -> LinearNoise | None:
    """The one four-channel noise model of the fit's arguments: ``noise`` (v, w, Omega, tau), or the two pairs
    stacked (both or neither; not with ``noise``)."""
    require(
        (axial is None) == (torsional is None),
        "torsional_noise",
        "given with axial_noise (both or neither)",
        "only one",
    )
    require(
        noise is None or axial is None,
        "noise",
        "given without axial_noise and torsional_noise (one form)",
        "both forms",
    )
    return stack_noises(axial, torsional) if axial is not None else noise


def _noise_dt(noise: LinearNoise | None, dt: float, name: str) -> None:
    if noise is not None:
        require(abs(noise.dt - dt) <= 1e-9 * dt, f"{name}.dt", f"{dt!r} s, the record's", noise.dt)


def _error_covariance(noise: np.ndarray, c: np.ndarray, eps: float) -> np.ndarray:
    """Sigma_e = R_yy + eps (c R_dy' + R_dy c') + eps^2 R_dd c c' of the two equation errors (internal units)."""
    r_dy, r_yy = noise[0, 1:], noise[1:, 1:]
    return r_yy + eps * (np.outer(c, r_dy) + np.outer(r_dy, c)) + eps * eps * noise[0, 0] * np.outer(c, c)


def _casadi_solve(normal: np.ndarray, right: np.ndarray) -> np.ndarray:
    return np.array(ca.solve(ca.DM(normal), ca.DM(right))).ravel()


def _solve(
    moments: np.ndarray,
    c: np.ndarray,
    nuisance: np.ndarray,
    weight: np.ndarray,
    noise: np.ndarray | None,
    solve: Callable[[np.ndarray, np.ndarray], np.ndarray] = _casadi_solve,
) -> tuple[np.ndarray, float]:
    """theta (eps MPa, w_f kN[, delta_t kN m]) of the weighted normal equations from the moments (n, sum d,
    sum d^2, sum d y (2), sum y (2)), with the noise's share taken out; and the noise's share of the
    (eps, eps) entry's information beyond the means. ``solve``: the linear solve (CasADi's in batch; the
    online fit, one small solve per sample, takes numpy's, 20 times cheaper a call)."""
    n, sd, sdd, sdy, sy = moments[0], moments[1], moments[2], moments[3:5], moments[5:7]
    cwc, cwe, ewe = c @ weight @ c, c @ weight @ nuisance, nuisance.T @ weight @ nuisance
    normal = np.block([[np.array([[sdd * cwc]]), sd * cwe[None, :]], [sd * cwe[:, None], n * ewe]])
    right = -np.concatenate(([c @ weight @ sdy], nuisance.T @ weight @ sy))
    spread = (sdd - sd * sd / n) * cwc
    share = 0.0
    if noise is not None:
        normal[0, 0] -= n * noise[0, 0] * cwc
        right[0] += n * c @ weight @ noise[0, 1:]
        share = n * noise[0, 0] * cwc / spread if spread > 0.0 else np.inf
    return solve(normal, right), share


def _moments(d: np.ndarray, y: np.ndarray) -> np.ndarray:
    """(n, sum d, sum d^2, sum d y_a, sum d y_t, sum y_a, sum y_t) of samples d (n,) and y (n, 2)."""
    return np.concatenate(([d.size, d.sum(), d @ d], d @ y, y.sum(axis=0)))


def _single_fit(d: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Residuals of one balance fitted alone, y = slope d + const (ordinary least squares, centred)."""
    x = d - d.mean()
    return y - y.mean() - (x @ y) / (x @ x) * x


def fit_joint_balances(
    well: Well, d: np.ndarray, y: np.ndarray, noise: np.ndarray | None = None, torque_offset: bool = True
) -> dict:
    """Generalized least squares of the two balances (module docstring) on filtered samples: d (m/rad),
    y = (y_a (N), y_t (N m)) as (n, 2); ``noise``: the (3, 3) per-sample covariance of the noise in
    (d, y_a / 1e3, y_t / 1e3) (m/rad, kN, kN m), or None; ``torque_offset``: the torque balance has its own
    constant (:class:`JointDirectEstimator`). Returns intrinsic_energy (Pa), friction_weight (N), torque_offset
    (N m, 0 unless fitted), weight (the 2x2 weight in internal units) and noise_share (the noise's share of the
    eps information)."""
    c, e = _law(well, torque_offset)
    y = y / _LOAD_UNIT
    require(np.ptp(d) > 0.0, "bit_velocity", "a depth of cut that varies", "a constant")
    moments = _moments(d, y)
    # without a noise model each balance is weighted by its own misfit alone: residuals of a noise-free fit are
    # model errors, whose correlation is no noise's and would make the combination extrapolate
    residuals = np.column_stack([_single_fit(d, y[:, k]) for k in range(2)])
    weight = np.diag(1.0 / (np.mean(residuals**2, axis=0) + 1e-30))
    theta, share = _solve(moments, c, e, weight, noise)
    if noise is not None and min(noise[1, 1], noise[2, 2]) > 0.0:
        for _ in range(2):  # the weight from the noise at the eps of the pass before
            weight = np.linalg.inv(_error_covariance(noise, c, theta[0]))
            theta, share = _solve(moments, c, e, weight, noise)
    require(
        share < 0.5,
        "bit_velocity",
        "a depth of cut whose noise is under half its variance (the fit would be mostly noise)",
        f"noise {100 * share:.0f} % of it",
    )
    return {
        "intrinsic_energy": theta[0] * _EPS_UNIT,
        "friction_weight": theta[1] * _LOAD_UNIT,
        "torque_offset": theta[2] * _LOAD_UNIT if torque_offset else 0.0,
        "weight": weight,
        "noise_share": share,
    }


class JointDirectEstimator(BaseEstimator):
    """Algorithm 2 in batch on both bit balances: eps and w_f from records of the (reconstructed or measured)
    bit force w(t, L) (N), bit velocity v_b (m/s), bit torque tau(t, L) (N m) and bit angular velocity
    Omega_b (rad/s), on the samples a ``valid`` mask keeps.

    Parameters: the well (Mb, I_b, a, zeta, mu_gamma, W_bha), the Butterworth cutoff (Hz) and order, and
    edge (s), the length dropped at each end of every valid run, where the zero-phase filter is not settled.
    Each run of valid samples is filtered on its own (a stick phase's d would leak into its neighbours).
    ``torque_offset`` (default True): the torque balance gets its own constant delta_t (N m; y_t = ... - delta_t:
    by how much the bit torque estimate exceeds the torque the BHA's balance transmits), which takes the
    static error of the bit torque estimate (a reconstruction's wall friction, the simulator's half cell at
    the bit) off eps, at the price of the means' information (module docstring); w_f then comes from the
    axial balance. False: w_f shared in full.
    Learned: intrinsic_energy_ (Pa), friction_weight_ (N), torque_offset_ (N m, 0 unless fitted),
    residual_rms_ (N, N m) of the two balances, samples_ (the samples fitted), noise_compensated_.
    """

    def __init__(
        self, well: Well, cutoff: float = 10.0, order: int = 2, edge: float = 0.5, torque_offset: bool = True
    ) -> None:
        self.well = well
        self.cutoff = cutoff
        self.order = order
        self.edge = edge
        self.torque_offset = torque_offset

    def fit(
        self,
        t: np.ndarray,
        bit_force: np.ndarray,
        bit_velocity: np.ndarray,
        bit_torque: np.ndarray,
        bit_angular_velocity: np.ndarray,
        valid: np.ndarray | None = None,
        axial_noise: LinearNoise | None = None,
        torsional_noise: LinearNoise | None = None,
        noise: LinearNoise | None = None,
    ) -> JointDirectEstimator:
        """Fit both balances to the signals sampled at the times t (s, uniform: :func:`record_step`).
        ``axial_noise``, ``torsional_noise``: the noise models of the axial (bit velocity,
        bit force) and torsional (bit angular velocity, bit torque) estimates (:func:`white_bit_noise` for white
        noise), both or neither, independent; or ``noise``, one model of the four (v, w, Omega, tau), which may
        couple them (a reconstruction with the wall's friction,
        :attr:`estimators.reconstruction.BitEstimate.joint_noise`). Without any the fit is weighted by a first
        fit's residuals and not compensated."""
        well = self.well
        well.check_torsion()
        well.bit.require_linear_law("joint")
        dt = record_step(t)
        _noise_dt(axial_noise, dt, "axial_noise")
        _noise_dt(torsional_noise, dt, "torsional_noise")
        _noise_dt(noise, dt, "noise")
        noise = _four_channels(axial_noise, torsional_noise, noise)
        (force, velocity, torque, omega), mask = _check_signals(
            bit_force, bit_velocity, bit_torque, bit_angular_velocity, valid, MIN_SAMPLES
        )
        require(force.size == np.size(t), "len(bit_force)", f"{np.size(t)}, one per time", force.size)
        require(0.0 < self.cutoff < 0.5 / dt, "cutoff", f"0 < cutoff < {0.5 / dt:g} Hz (Nyquist)", self.cutoff)
        require(isinstance(self.order, int) and self.order >= 1, "order", "an integer >= 1", self.order)
        sos = butter(self.order, self.cutoff, fs=1.0 / dt, output="sos")
        drop = round(positive(self.edge, "edge") / dt) if self.edge else 0
        runs = valid_runs(mask, 2 * drop + max(MIN_SAMPLES, 3 * 2 * sos.shape[0] + 1))
        require(
            bool(runs),
            "valid",
            f"a run of >= {2 * drop + MIN_SAMPLES} valid samples (edge = {self.edge:g} s dropped at each end)",
            f"{int(mask.sum())} valid samples, longest run too short",
        )
        pieces = [self._regressors(sos, dt, force[r], velocity[r], torque[r], omega[r], drop) for r in runs]
        d = np.concatenate([p[0] for p in pieces])
        y = np.concatenate([p[1] for p in pieces])
        covariance = None
        if noise is not None:
            filtered = lambda f: np.abs(sosfreqz(sos, worN=f, fs=1.0 / dt)[1]) ** 2  # noqa: E731
            covariance = _regressor_noise(
                well, filtered, round(8.0 / (self.cutoff * dt)), noise, float(np.mean(omega[mask])), float(np.mean(d))
            )
        result = fit_joint_balances(well, d, y, covariance, bool(self.torque_offset))
        self.noise_compensated_ = covariance is not None
        self.intrinsic_energy_ = result["intrinsic_energy"]
        self.friction_weight_ = result["friction_weight"]
        self.torque_offset_ = result["torque_offset"]
        c, nuisance = _law(well, bool(self.torque_offset))
        unknowns = np.array([self.friction_weight_, self.torque_offset_])[: nuisance.shape[1]] / _LOAD_UNIT
        residual = y / _LOAD_UNIT + np.outer(d, c) * self.intrinsic_energy_ / _EPS_UNIT + nuisance @ unknowns
        self.residual_rms_ = tuple(float(x) for x in _LOAD_UNIT * np.sqrt(np.mean(residual**2, axis=0)))
        self.samples_ = int(d.size)
        return self

    def _regressors(self, sos, dt, force, velocity, torque, omega, drop) -> tuple[np.ndarray, np.ndarray]:
        """Filtered d (m/rad) and (y_a (N), y_t (N m)) of one valid run, its edges dropped."""
        well = self.well
        d = sosfiltfilt(sos, velocity / omega)
        v, w, o, tau = (sosfiltfilt(sos, x) for x in (velocity, force, omega, torque))
        y_a = well.bha.mass * np.gradient(v, dt) - w - well.bha_weight()
        y_t = well.bha.inertia * np.gradient(o, dt) - tau
        keep = slice(drop, d.size - drop)
        return d[keep], np.column_stack((y_a, y_t))[keep]


class OnlineJointDirectEstimator(BaseEstimator):
    """Algorithm 2 online on both bit balances: eps and w_f by least squares on a sliding window.

    One sample of the four bit signals (w(t, L) N, v_b m/s, tau(t, L) N m, Omega_b rad/s) and its validity
    per :meth:`update`, every ``dt`` s. Per sample: d = v_b / Omega_b, a causal 2nd-order Butterworth
    low-pass at ``cutoff`` (Hz) of d, v_b, Omega_b, w, tau (started in the steady state of the first sample
    after each (re)start: the DC, and so w_f and the means' information on eps, pass); dv_b/dt and dOmega_b/dt
    by central differences, one sample late; then the moments of the normal equations of the two balances
    (module docstring) over the last ``window`` s, kept as running sums (recomputed exactly once per window).
    eps and w_f are solved from them at every sample, weighted by the equations' noise (given the two noise
    models) or by the residuals of the window, with the noise's share taken out.

    Why a low-pass and not the band-pass of :class:`estimators.direct.OnlineDirectEstimator`: with w_f shared
    the means carry eps (module docstring), which a band-pass would throw away; the rectangular window still
    forgets an old rock entirely one window after a formation change.

    An invalid sample (a stick, the bit off bottom) is skipped and restarts the filters at the next valid
    one, whose first ``settle`` s (default 4 / cutoff) are not used. ``torque_offset``: as
    :class:`JointDirectEstimator`. State: ``intrinsic_energy_`` (Pa) and ``friction_weight_`` (N), NaN until
    the window is half full, ``torque_offset_`` (N m); ``samples_`` in the window.
    """

    def __init__(
        self,
        well: Well,
        dt: float,
        window: float = 10.0,
        cutoff: float = 2.0,
        axial_noise: LinearNoise | None = None,
        torsional_noise: LinearNoise | None = None,
        settle: float | None = None,
        torque_offset: bool = True,
    ) -> None:
        self.well = well
        self.torque_offset = torque_offset
        self.dt = dt
        self.window = window
        self.cutoff = cutoff
        self.axial_noise = axial_noise
        self.torsional_noise = torsional_noise
        self.settle = settle

    def reset(self) -> OnlineJointDirectEstimator:
        """Start a new stream: empty window, filters started at the next valid sample."""
        well = self.well
        well.check_torsion()
        well.bit.require_linear_law("joint")
        dt = positive(self.dt, "dt")
        size = round(positive(self.window, "window") / dt)
        require(size >= MIN_SAMPLES, "window", f">= {MIN_SAMPLES * dt:g} s ({MIN_SAMPLES} samples)", self.window)
        require(0.0 < self.cutoff < 0.5 / dt, "cutoff", f"0 < cutoff < {0.5 / dt:g} Hz (Nyquist)", self.cutoff)
        _noise_dt(self.axial_noise, dt, "axial_noise")
        _noise_dt(self.torsional_noise, dt, "torsional_noise")
        self._stacked = _four_channels(self.axial_noise, self.torsional_noise, None)
        self._sos = butter(2, self.cutoff, fs=1.0 / dt, output="sos")
        settle = 4.0 / self.cutoff if self.settle is None else float(self.settle)
        require(np.isfinite(settle) and settle >= 0.0, "settle", "a finite time >= 0 s", settle)
        self._settle = round(settle / dt)
        self._c, self._e = _law(well, bool(self.torque_offset))
        self._ring = np.zeros((size, 11))  # per sample: n, d, d^2, d y (2), y (2), y y' (3), Omega
        self._sums = np.zeros(11)
        self._noise_covariance: np.ndarray | None = None
        self._count = 0
        self._restart()
        self.samples_ = 0
        self.intrinsic_energy_ = float("nan")
        self.friction_weight_ = float("nan")
        self.torque_offset_ = 0.0
        return self

    def _restart(self) -> None:
        self._stream: SosStream | None = None
        self._recent: list[list[float]] = []
        self._since = 0

    def update(
        self, bit_force: float, bit_velocity: float, bit_torque: float, bit_angular_velocity: float, valid: bool = True
    ) -> tuple[float, float]:
        """Take the next sample; return (eps (Pa), w_f (N)) on the window so far."""
        if not hasattr(self, "_sos"):
            self.reset()
        sample = np.array([bit_force, bit_velocity, bit_torque, bit_angular_velocity], dtype=float)
        require(bool(np.isfinite(sample).all()), ", ".join(BIT_SIGNALS), "finite values", tuple(sample))
        if not valid or sample[3] <= 0.0:
            self._restart()
            return self.intrinsic_energy_, self.friction_weight_
        signals = np.concatenate(([sample[1] / sample[3]], sample))  # d, w, v, tau, Omega
        if self._stream is None:
            self._stream = SosStream(self._sos, sosfilt_zi(self._sos)[:, None, :] * signals[None, :, None])
        self._recent = [*self._recent[-2:], self._stream.step(signals.tolist())]
        self._since += 1
        if len(self._recent) == 3 and self._since > self._settle:
            previous, (d, w, _, tau, _), following = self._recent
            well, dt = self.well, self.dt
            y = (
                np.array(
                    [
                        well.bha.mass * (following[2] - previous[2]) / (2.0 * dt) - w - well.bha_weight(),
                        well.bha.inertia * (following[4] - previous[4]) / (2.0 * dt) - tau,
                    ]
                )
                / _LOAD_UNIT
            )
            self._add(
                np.concatenate(
                    ([1.0, d, d * d], d * y, y, [y[0] * y[0], y[0] * y[1], y[1] * y[1]], [self._recent[1][4]])
                )
            )
        return self.intrinsic_energy_, self.friction_weight_

    def _add(self, products: np.ndarray) -> None:
        size = self._ring.shape[0]
        slot = self._count % size
        self._sums += products - self._ring[slot]
        self._ring[slot] = products
        self._count += 1
        if self._count % size == 0:
            self._sums = self._ring.sum(axis=0)
        self.samples_ = int(round(self._sums[0]))
        if 2 * self.samples_ < size:
            return
        noise = self._noise()
        c, e = self._c, self._e
        eps = self.intrinsic_energy_ / _EPS_UNIT
        if noise is None or not np.isfinite(eps) or min(noise[1, 1], noise[2, 2]) <= 0.0:
            weight = np.linalg.inv(self._residual_variances())
        else:  # the noise at the eps of the sample before
            weight = np.linalg.inv(_error_covariance(noise, c, eps))
        theta, share = _solve(self._sums[:7], c, e, weight, noise, np.linalg.solve)
        ready = share < 0.5
        self.intrinsic_energy_ = float(theta[0] * _EPS_UNIT) if ready else float("nan")
        self.friction_weight_ = float(theta[1] * _LOAD_UNIT) if ready else float("nan")
        self.torque_offset_ = float(theta[2] * _LOAD_UNIT) if ready and theta.size > 2 else 0.0

    def _residual_variances(self) -> np.ndarray:
        """The variances of the two balances' residuals about their means, each fitted alone on the window, as a
        diagonal matrix (as :func:`fit_joint_balances` without a noise model)."""
        n, sd, sdd, sdy, sy, syy = (
            self._sums[0],
            self._sums[1],
            self._sums[2],
            self._sums[3:5],
            self._sums[5:7],
            self._sums[7:10],
        )
        var_d = sdd / n - (sd / n) ** 2
        cov_dy = sdy / n - sd * sy / n**2
        var_y = np.array([syy[0], syy[2]]) / n - (sy / n) ** 2
        explained = cov_dy**2 / var_d if var_d > 0.0 else 0.0
        return np.diag(var_y - explained + 1e-30)

    def _noise(self) -> np.ndarray | None:
        """The regressors' noise covariance, computed once, from the means of Omega_b and d of the first half
        window (the linearization of d~ needs them only roughly)."""
        if self._stacked is None:
            return None
        if self._noise_covariance is None:
            dt = self.dt
            causal = lambda f: sosfreqz(self._sos, worN=f, fs=1.0 / dt)[1]  # noqa: E731
            n = self._sums[0]
            self._noise_covariance = _regressor_noise(
                self.well,
                causal,
                round(8.0 / (self.cutoff * dt)),
                self._stacked,
                float(self._sums[10] / n),
                float(self._sums[1] / n),
            )
        return self._noise_covariance

    def track(
        self,
        t: np.ndarray,
        bit_force: np.ndarray,
        bit_velocity: np.ndarray,
        bit_torque: np.ndarray,
        bit_angular_velocity: np.ndarray,
        valid: np.ndarray | None = None,
    ) -> np.ndarray:
        """Reset, then update with every sample of the record at the times t (s, of step ``dt``): (n, 2) of
        (eps (Pa), w_f (N)) after each sample."""
        self.reset()  # checks dt first
        check_step(t, self.dt, "the estimator's")
        arrays, mask = _check_signals(bit_force, bit_velocity, bit_torque, bit_angular_velocity, valid, 3)
        require(arrays[0].size == np.size(t), "len(bit_force)", f"{np.size(t)}, one per time", arrays[0].size)
        return np.array([self.update(*values, valid=bool(ok)) for *values, ok in zip(*arrays, mask, strict=True)])
