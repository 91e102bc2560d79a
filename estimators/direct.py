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
fit uses the zero-phase filter (scipy sosfiltfilt) and drops `edge` seconds at each
end where it is not settled; the online one a causal filter (sosfilt, started at the
first sample's steady state). dv_b/dt by second-order central differences (numpy
gradient), one sample late in the online case.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.signal import butter, sosfilt, sosfilt_zi, sosfiltfilt

from estimators._input_checks import positive, require, samples
from estimators.well import Well

#: The fit needs at least this many samples after the edges are dropped.
MIN_SAMPLES = 10
# Internal units of the regression: eps in MPa, forces in kN, so both unknowns are O(1..100).
_EPS_UNIT = 1e6
_FORCE_UNIT = 1e3


def bit_regressors(well: Well, bit_force: np.ndarray, bit_velocity: np.ndarray, dt: float, *,
                   cutoff: float = 10.0, order: int = 2, causal: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """phi = v_b/omega (m/rad) and psi = Mb dv_b/dt - w(t, L) (N) of (38), after low-pass filtering.

    bit_force w(t, L) (N) and bit_velocity v_b (m/s) sampled every dt (s); cutoff (Hz)
    and order of the Butterworth filter; causal selects the online (sosfilt) filter.
    """
    dt = positive(dt, "dt")
    bit_force = samples(bit_force, "bit_force", MIN_SAMPLES)
    bit_velocity = samples(bit_velocity, "bit_velocity", MIN_SAMPLES)
    require(bit_velocity.size == bit_force.size, "len(bit_velocity)", f"{bit_force.size}, as bit_force",
            bit_velocity.size)
    nyquist = 0.5 / dt
    require(0.0 < cutoff < nyquist, "cutoff", f"0 < cutoff < {nyquist:g} Hz (Nyquist)", cutoff)
    require(isinstance(order, int) and order >= 1, "order", "an integer >= 1", order)
    sos = butter(order, cutoff, fs=1.0 / dt, output="sos")
    if causal:
        zi = sosfilt_zi(sos)
        force = sosfilt(sos, bit_force, zi=zi * bit_force[0])[0]
        velocity = sosfilt(sos, bit_velocity, zi=zi * bit_velocity[0])[0]
    else:
        force, velocity = sosfiltfilt(sos, bit_force), sosfiltfilt(sos, bit_velocity)
    psi = well.bha.mass * np.gradient(velocity, dt) - force
    return velocity / well.bit.omega, psi


def _regressor_scale(well: Well) -> float:
    """kN of psi per (MPa of eps x m/rad of phi): -a zeta 1e6/1e3."""
    return -well.bit.radius * well.bit.zeta * (_EPS_UNIT / _FORCE_UNIT)


def fit_bit_balance(well: Well, phi: np.ndarray, psi: np.ndarray) -> tuple[float, float]:
    """Batch least squares (40): (eps (Pa), C (N)) minimizing sum (psi + a zeta eps phi - C)^2.

    Linear in (eps, C), so the minimum is the solution of the 2x2 normal equations,
    solved by CasADi's linear solve: no iterations, no solver options. With the
    regressor centred the normal matrix is diagonal, hence well conditioned whatever
    the scales of phi and psi.
    """
    x = _regressor_scale(well) * phi
    y = psi / _FORCE_UNIT
    centred = x - np.mean(x)
    require(np.ptp(centred) > 0.0, "bit_velocity", "a velocity that varies (eps multiplies it)", "a constant")
    design = np.column_stack((centred, np.ones_like(x)))
    solution = np.array(ca.solve(ca.DM(design.T @ design), ca.DM(design.T @ y))).ravel()
    eps = solution[0]
    constant = solution[1] - eps * np.mean(x)
    return eps * _EPS_UNIT, constant * _FORCE_UNIT


class DirectEstimator:
    """Algorithm 2 in batch: eps and C from a record of the (reconstructed) bit force and velocity.

    Parameters: the well (Mb, a, zeta, omega, W_bha), the Butterworth cutoff (Hz) and
    order, and edge (s), the length dropped at each end where the filter is not settled.
    Learned: intrinsic_energy_ (Pa), constant_ C (N), friction_weight_ = W_bha - C (N),
    residual_rms_ (N), the rms misfit of (37).
    """

    def __init__(self, well: Well, cutoff: float = 10.0, order: int = 2, edge: float = 0.5) -> None:
        self.well = well
        self.cutoff = cutoff
        self.order = order
        self.edge = edge

    def fit(self, bit_force: np.ndarray, bit_velocity: np.ndarray, dt: float) -> DirectEstimator:
        """Fit (40) to w(t, L) (N) and v_b (m/s) sampled every dt (s)."""
        phi, psi = bit_regressors(self.well, bit_force, bit_velocity, dt, cutoff=self.cutoff, order=self.order)
        drop = round(self.edge / dt)
        kept = phi.size - 2 * drop
        require(kept >= MIN_SAMPLES, "len(bit_force)",
                f">= {2 * drop + MIN_SAMPLES} samples ({MIN_SAMPLES} plus edge = {self.edge:g} s at each end)",
                phi.size)
        phi, psi = phi[drop:phi.size - drop], psi[drop:psi.size - drop]
        self.intrinsic_energy_, self.constant_ = fit_bit_balance(self.well, phi, psi)
        self.friction_weight_ = self.well.bha_weight() - self.constant_
        residual = psi + self.well.bit.radius * self.well.bit.zeta * self.intrinsic_energy_ * phi - self.constant_
        self.residual_rms_ = float(np.sqrt(np.mean(residual**2)))
        return self


class RecursiveDirectEstimator:
    """Algorithm 2 online: recursive least squares with exponential forgetting on (37).

    Parameters: the well, forgetting factor lambda in (0, 1] (memory about
    dt / (1 - lambda) s: 0.999 at 1 kHz remembers ~1 s), the Butterworth cutoff (Hz)
    and order of the causal filter, the initial guess eps0 (Pa) and the prior standard
    deviations of eps (Pa) and C (N) (large: the data take over at once).
    State after updates: intrinsic_energy_ (Pa), constant_ (N), covariance_ (MPa, kN units).
    """

    def __init__(self, well: Well, forgetting: float = 0.999, cutoff: float = 10.0, order: int = 2,
                 eps0: float = 0.0, eps_prior: float = 1e9, constant_prior: float = 1e7) -> None:
        self.well = well
        self.forgetting = forgetting
        self.cutoff = cutoff
        self.order = order
        self.eps0 = eps0
        self.eps_prior = eps_prior
        self.constant_prior = constant_prior

    def reset(self) -> RecursiveDirectEstimator:
        """Back to the prior: eps = eps0, C = 0."""
        require(0.0 < self.forgetting <= 1.0, "forgetting", "0 < lambda <= 1", self.forgetting)
        self._theta = np.array([self.eps0 / _EPS_UNIT, 0.0])
        self.covariance_ = np.diag([(self.eps_prior / _EPS_UNIT) ** 2, (self.constant_prior / _FORCE_UNIT) ** 2])
        self._publish()
        return self

    def update(self, phi: float, psi: float) -> float:
        """One RLS step with a sample (phi (m/rad), psi (N)) of (38); returns the new eps (Pa)."""
        if not hasattr(self, "_theta"):
            self.reset()
        x = np.array([_regressor_scale(self.well) * phi, 1.0])
        p_x = self.covariance_ @ x
        gain = p_x / (self.forgetting + x @ p_x)
        self._theta = self._theta + gain * (psi / _FORCE_UNIT - x @ self._theta)
        self.covariance_ = (self.covariance_ - np.outer(gain, p_x)) / self.forgetting
        self._publish()
        return self.intrinsic_energy_

    def track(self, bit_force: np.ndarray, bit_velocity: np.ndarray, dt: float) -> np.ndarray:
        """Reset, then update with every sample of w(t, L) (N), v_b (m/s) at dt (s): eps(t) (Pa) per sample."""
        phi, psi = bit_regressors(self.well, bit_force, bit_velocity, dt, cutoff=self.cutoff, order=self.order,
                                  causal=True)
        self.reset()
        return np.array([self.update(f, p) for f, p in zip(phi, psi, strict=True)])

    def _publish(self) -> None:
        self.intrinsic_energy_ = float(self._theta[0] * _EPS_UNIT)
        self.constant_ = float(self._theta[1] * _FORCE_UNIT)
