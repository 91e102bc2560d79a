"""The string's kinetic wall friction mu_k from off-bottom rotation (paper section 7.1).

With the bit off bottom (no torque on bit) and the string turning steadily at Omega and moving axially at
a steady v (a slow rise, the driller's pick-up), each point slides at u = (v, r_o Omega) and every
quantity is steady. The torsional balance of section 7 (docs/model.md), tau_t = 0 and Omega_t = 0, gives
tau_x = -rho J k_t Omega - s(x), s the wall's friction torque per length; the BHA, off bottom and steady,
transmits no torque: tau(L) = 0. Integrating from the bit to the top (the top drive steady: the torque it
measures is tau(0)):

    top torque = tau_0 + c Omega + mu_k S,     c = sum_i rho_i J_i k_t,i L_i  (N m s/rad),
    S = integral_0^L r_o(x) F_N(x) r_o(x) Omega / |u(x)| dx                  (N m),

F_N = |q_b sin(theta) + w theta'| the soft-string contact force per length (w compression positive, q_b =
A (rho - rho_mud) g, theta' the survey's curvature), kinetic above v_c. The axial force follows the
steady axial balance marched from the measured top force w(0),

    dw/dx = A rho (h(x) - k v) - mu_k F_N v / |u|,

whose last term (the axial part of the friction, v / |u| ~ 3 % for a 2 cm/s rise at 10 rad/s) makes S
depend on mu_k weakly: the fit iterates mu_k -> S -> mu_k to a fixed point.

What the top torque can tell apart. S is set by the hanging string's weight, the same at every speed and
every sample of a steady window; a constant torque offset tau_0 (a sensor's bias) therefore cannot be told
from mu_k S by any record of steady off-bottom rotation, and is taken as known (default 0). The
speed-proportional part c Omega, the torque that is not the wall's (the mud's and the pipe's damping), is
the model's by default; with ``viscous="fit"`` it is fitted beside mu_k from a window with two or more
speeds (least squares on (S, Omega), CasADi; the noise of the measured Omega taken out of its normal
equation, bias-compensated as Algorithm 2). The fitted ``torque_offset_`` is c Omega at the window's mean
speed.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp
from sklearn.base import BaseEstimator

from estimators.checks import record_step, require, samples
from estimators.well import Well

#: The fit needs at least this many samples.
MIN_SAMPLES = 10
#: A window holds two speeds when its angular velocity spreads by at least this fraction of its mean (std).
MIN_SPEED_SPREAD = 0.05
VISCOUS = ("model", "fit")
#: Fixed-point iterations mu_k -> S -> mu_k (the axial friction's feedback on the tension is a few percent).
ITERATIONS = 4


def viscous_coefficient(well: Well) -> float:
    """c = sum_i rho_i J_i k_t,i L_i, N m s/rad: the steady torque of the string's torsional damping per rad/s."""
    return sum(s.inertia_per_length * s.torsional_damping * s.length for s in well.sections)


def _stretches(well: Well) -> list[tuple[float, float, int, float]]:
    """(start, end, section index, curvature theta' rad/m) of the pieces on which the section and the survey's
    slope are constant."""
    md, inclination = np.array(well.survey.md), np.array(well.survey.inclination)
    points = sorted({0.0, *well.edges, *md[(md > 0.0) & (md < well.length)]})
    out = []
    for a, b in zip(points[:-1], points[1:], strict=True):
        middle = 0.5 * (a + b)
        k = int(np.searchsorted(md, middle, side="right"))
        slope = 0.0 if k in (0, len(md)) else (inclination[k] - inclination[k - 1]) / (md[k] - md[k - 1])
        out.append((a, b, well.section_index(middle), float(slope)))
    return out


def contact_integral(
    well: Well, top_force: float, velocity: float, angular_velocity: float, kinetic: float
) -> tuple[float, float]:
    """S (N m, module docstring) of a string sliding steadily at (v m/s, Omega rad/s) under the top force
    w(0) (N, compression positive), the axial force marched down with the axial friction of mu_k = ``kinetic``;
    and the axial force at the bit w(L) (N): an off-bottom BHA at rest holds -W_bha there."""
    require(angular_velocity > 0.0, "top_angular_velocity", "> 0 rad/s (a turning string)", angular_velocity)
    well.check_torsion()
    g, mud = well.gravity, well.mud_density

    def rhs(x: float, y: np.ndarray, section, slope: float) -> list[float]:
        theta = float(well.survey.inclination_at(x))
        r = section.outer_radius
        speed = math.hypot(velocity, r * angular_velocity)
        normal = abs(section.area * (section.density - mud) * g * math.sin(theta) + y[0] * slope)
        load = section.mass_per_length * (
            (1.0 - mud / section.density) * g * math.cos(theta) - section.damping * velocity
        )
        return [load - kinetic * normal * velocity / speed, r * normal * r * angular_velocity / speed]

    y = np.array([float(top_force), 0.0])
    for a, b, index, slope in _stretches(well):
        section = well.sections[index]
        y = solve_ivp(rhs, (a, b), y, args=(section, slope), rtol=1e-10, atol=1e-8).y[:, -1]
    return float(y[1]), float(y[0])


class FrictionEstimator(BaseEstimator):
    """mu_k (and the torque besides the wall's) by least squares on the top torque of a window of steady
    off-bottom rotation (module docstring).

    Parameters: the well (sections with their outer radii and torsional damping, the survey, the mud, the
    friction's v_c); ``viscous``: ``"model"`` (c from the well) or ``"fit"`` (c fitted too, which needs two
    or more speeds in the window); ``offset`` (N m): the known constant torque offset tau_0 (a sensor's bias).
    Learned: kinetic_friction_ (mu_k), viscous_coefficient_ c (N m s/rad), torque_offset_ (N m, c Omega at
    the mean speed), contact_integral_ S (N m), bit_force_ (N, the marched w(L): -W_bha when the bit hangs
    free), residual_rms_ (N m), samples_.
    """

    def __init__(self, well: Well, viscous: str = "model", offset: float = 0.0) -> None:
        self.well = well
        self.viscous = viscous
        self.offset = offset

    def fit(
        self,
        t: np.ndarray,
        top_torque: np.ndarray,
        top_angular_velocity: np.ndarray,
        top_force: np.ndarray,
        top_velocity: np.ndarray,
        valid: np.ndarray | None = None,
        angular_velocity_noise: float = 0.0,
    ) -> FrictionEstimator:
        """Fit on the samples of the window (``valid``: a mask of them; default all) of the record at the times t
        (s, uniform: :func:`estimators.checks.record_step`; the steady fit uses no time, the record is checked as
        every estimator's): top torque (N m), top angular velocity (rad/s), top force (N), top velocity (m/s).
        ``angular_velocity_noise``: the per-sample
        variance ((rad/s)^2) of the white noise on the angular velocity, taken out of the ``viscous="fit"``
        normal equations (0: none)."""
        require(self.viscous in VISCOUS, "viscous", " or ".join(VISCOUS), self.viscous)
        require(math.isfinite(self.offset), "offset", "a finite torque (N m)", self.offset)
        require(
            math.isfinite(angular_velocity_noise) and angular_velocity_noise >= 0.0,
            "angular_velocity_noise",
            "a finite variance >= 0",
            angular_velocity_noise,
        )
        names = ("top_torque", "top_angular_velocity", "top_force", "top_velocity")
        arrays = [
            samples(x, name, MIN_SAMPLES)
            for x, name in zip((top_torque, top_angular_velocity, top_force, top_velocity), names, strict=True)
        ]
        record_step(t)
        for x, name in zip(arrays, names, strict=True):
            require(x.size == np.size(t), f"len({name})", f"{np.size(t)}, one per time", x.size)
        mask = np.ones(arrays[0].size, dtype=bool) if valid is None else np.asarray(valid, dtype=bool)
        require(mask.shape == arrays[0].shape, "valid.shape", f"({arrays[0].size},)", mask.shape)
        require(int(mask.sum()) >= MIN_SAMPLES, "valid", f">= {MIN_SAMPLES} samples in the window", int(mask.sum()))
        torque, omega, force, velocity = (x[mask] for x in arrays)
        mean_omega, mean_velocity, mean_force = float(np.mean(omega)), float(np.mean(velocity)), float(np.mean(force))
        self.well.check_torsion()
        slowest = min(math.hypot(mean_velocity, s.outer_radius * mean_omega) for s in self.well.sections)
        require(
            slowest > self.well.friction.velocity,
            "top_angular_velocity",
            f"a speed at which every section slides faster than v_c = {self.well.friction.velocity:g} m/s "
            "(the kinetic coefficient applies only there)",
            mean_omega,
        )
        y = torque - self.offset
        fitted = self.viscous == "fit"
        if fitted:
            require(
                np.std(omega) >= MIN_SPEED_SPREAD * mean_omega,
                "top_angular_velocity",
                f"two or more speeds in the window (std >= {MIN_SPEED_SPREAD:g} of the mean) to fit the viscous torque",
                f"std {np.std(omega) / mean_omega:.3g} of the mean",
            )
        mu, contact = 0.0, 0.0
        for _ in range(ITERATIONS):
            contact, bit_force = contact_integral(self.well, mean_force, mean_velocity, mean_omega, mu)
            if fitted:
                mu, c = self._fit_both(y, omega, contact, angular_velocity_noise)
            else:
                c = viscous_coefficient(self.well)
                mu = float(np.mean(y - c * omega)) / contact  # least squares on one constant regressor
        self.kinetic_friction_, self.viscous_coefficient_ = mu, c
        self.contact_integral_, self.bit_force_ = contact, bit_force
        self.torque_offset_ = c * mean_omega
        self.residual_rms_ = float(np.sqrt(np.mean((y - c * omega - mu * contact) ** 2)))
        self.samples_ = int(torque.size)
        return self

    @staticmethod
    def _fit_both(y: np.ndarray, omega: np.ndarray, contact: float, noise: float) -> tuple[float, float]:
        """(mu_k, c) of y = mu_k S + c Omega by least squares, n sigma^2 of the noise out of sum Omega^2."""
        design = np.column_stack((np.full_like(omega, contact), omega))
        normal, right = design.T @ design, design.T @ y
        normal[1, 1] -= omega.size * noise
        solution = np.array(ca.solve(ca.DM(normal), ca.DM(right))).ravel()
        return float(solution[0]), float(solution[1])
