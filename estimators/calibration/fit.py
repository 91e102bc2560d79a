"""The least-squares fit of the top admittance (CasADi/Ipopt), its Fisher information and the string's slowest mode.

Cost (errors in variables: both top signals are noisy): the sample maximum-likelihood cost of
the frequency domain (Pintelon and Schoukens, System Identification, 2nd ed., 2012, ch. 10),
sum_k |V_k - Y(i omega_k) W_k|^2 / (sigma_V^2 + |Y(i omega_k)|^2 sigma_W^2), which is consistent
when the input is noisy too (its expectation is minimal at the true Y; plain output error
|V - Y W|^2 would shrink |Y|), plus a Gaussian prior on the logarithms of the parameters that
have one. Each normalised residual e_k = (V_k - Y W_k) / sqrt(sigma_V^2 + |Y|^2 sigma_W^2) is a
circular complex Gaussian of unit variance (its real and imaginary parts of variance 1/2 each),
so minus the log-posterior is sum_k |e_k|^2 + (1/2) sum_j ((log p_j - log p_j,assumed) / sigma_j)^2,
the cost minimised. At the truth the data part is about the number of lines.

Parameters: the logarithms of :func:`~estimators.calibration.admittance.parameter_names` relative
to a start, those marked free; the others held. The Fisher information of the data is
2 J^T J (J the Jacobian of the real and imaginary parts of e in the log-parameters: the
Gauss-Newton Hessian of sum |e|^2); its inverse is the Cramer-Rao bound of the relative errors,
and with the prior's information diag(1 / sigma_j^2) added, the posterior's (checked against the
spread over noise draws in tests/estimators/calibration/test_calibration.py).

Each fit reports what Ipopt says of it (:class:`FitResult`): its return status and whether it converged
(CasADi's ``solver.stats()["success"]``: ``Solve_Succeeded`` or ``Solved_To_Acceptable_Level``), and which
parameters ended on the bound :data:`MAX_FACTOR` (a constrained point: the cost still falls beyond it, so the value
is the bound's and no standard deviation describes it). What the calibration does with them:
:mod:`~estimators.calibration.calibrator`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from estimators.calibration.admittance import admittance, admittance_function
from estimators.calibration.spectra import AdmittanceData

_IPOPT_OPTIONS = {"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-10, "ipopt.max_iter": 500}
#: A free parameter moves at most by this factor from its start in one fit (a bound that keeps Ipopt in the
#: physical range). A fit that ends on it says so (``FitResult.at_bound``).
MAX_FACTOR = 3.0
#: A fitted parameter is on its bound when its log is within this of log(MAX_FACTOR) from its start's (0.1 % of
#: the factor): Ipopt, an interior-point method, stops a few 1e-5 inside an active bound or up to its
#: ``bound_relax_factor`` (1e-8) beyond it, and an interior optimum that close to the bound is one in effect.
ON_BOUND = 1e-3


@dataclass(frozen=True)
class FitResult:
    """One fit: the fitted parameters (model units), the data part of the cost at them (dimensionless, sum of
    |e_k|^2), Ipopt's return status (``Solve_Succeeded``, ``Maximum_Iterations_Exceeded``...), whether it
    converged (CasADi's ``success``), its iterations, and per parameter whether it ended on its bound (a factor
    :data:`MAX_FACTOR` from its start; False for a held one)."""

    parameters: np.ndarray
    data_cost: float
    status: str
    success: bool
    iterations: int
    at_bound: np.ndarray


def _residuals(p: ca.MX, data: AdmittanceData) -> ca.MX:
    """Normalised complex residuals (real parts, then imaginary parts) of the lines of ``data``."""
    n = data.frequency.size
    omega = 2.0 * math.pi * data.frequency
    y_re, y_im = admittance_function((p.shape[0] - 2) // 3).map(n)(p, ca.DM.zeros(1, n), ca.DM(omega).T)
    w_re, w_im = ca.DM(data.force.real).T, ca.DM(data.force.imag).T
    v_re, v_im = ca.DM(data.velocity.real).T, ca.DM(data.velocity.imag).T
    r_re = v_re - (y_re * w_re - y_im * w_im)
    r_im = v_im - (y_re * w_im + y_im * w_re)
    scale = ca.sqrt(data.velocity_noise + (y_re * y_re + y_im * y_im) * data.force_noise)
    return ca.vertcat((r_re / scale).T, (r_im / scale).T)


def fit(
    data: AdmittanceData, start: np.ndarray, assumed: np.ndarray, prior_std: np.ndarray, free: np.ndarray
) -> FitResult:
    """The MAP parameters from ``start`` (model units: s, N s/m, 1/s, kg): the free ones fitted, each within a
    factor :data:`MAX_FACTOR` of its start, the others held at their start.

    assumed: the prior's centre (model units); prior_std: the prior's standard deviation of log p_j (0 or inf:
    none; only free parameters use it); free: a mask. Ipopt's verdict is in the result: this does not judge it."""
    index = np.flatnonzero(free)
    x = ca.MX.sym("x", index.size)
    entries = [ca.MX(float(v)) for v in start]
    for k, j in enumerate(index):
        entries[j] = float(start[j]) * ca.exp(x[k])
    p = ca.vertcat(*entries)
    data_part = ca.sumsqr(_residuals(p, data))
    offsets = np.log(start[index] / assumed[index])
    with np.errstate(divide="ignore"):
        weights = np.where(np.isfinite(prior_std[index]) & (prior_std[index] > 0), 1.0 / prior_std[index], 0.0)
    prior_part = 0.5 * ca.sumsqr((x + ca.DM(offsets)) * ca.DM(weights))
    cost_at_start = float(ca.Function("c", [x], [data_part])(np.zeros(index.size)))
    scale = 1.0 / max(1.0, cost_at_start)
    solver = ca.nlpsol("calibration", "ipopt", {"x": x, "f": scale * (data_part + prior_part)}, _IPOPT_OPTIONS)
    bound = math.log(MAX_FACTOR)
    solution = solver(x0=np.zeros(index.size), lbx=-bound, ubx=bound)
    stats = solver.stats()
    logs = np.asarray(solution["x"]).ravel()
    fitted = np.array(start, dtype=float)
    fitted[index] = start[index] * np.exp(logs)
    at_bound = np.zeros(start.size, dtype=bool)
    at_bound[index] = np.abs(logs) >= bound - ON_BOUND
    data_cost = float(ca.Function("c", [x], [data_part])(solution["x"]))
    return FitResult(
        fitted, data_cost, str(stats["return_status"]), bool(stats["success"]), int(stats["iter_count"]), at_bound
    )


def fisher_information(parameters: np.ndarray, data: AdmittanceData) -> np.ndarray:
    """The data's Fisher information 2 J^T J in the logarithms of all the parameters, at ``parameters``."""
    u = ca.MX.sym("u", parameters.size)
    p = ca.DM(parameters) * ca.exp(u)
    jacobian = ca.Function("j", [u], [ca.jacobian(_residuals(p, data), u)])
    j = np.asarray(jacobian(np.zeros(parameters.size)))
    return 2.0 * j.T @ j


def cramer_rao_bound(information: np.ndarray) -> np.ndarray:
    """sqrt(diag(F^-1)) of a Fisher information F, inf for a parameter that loads on a direction along which F is
    singular (below 1e-12 of its largest eigenvalue): the data cannot fix it."""
    values, vectors = np.linalg.eigh(information)
    tiny = values <= 1e-12 * max(float(values[-1]), 1e-300)
    variances = (vectors[:, ~tiny] ** 2) @ (1.0 / values[~tiny])
    loads = (vectors[:, tiny] ** 2).sum(axis=1) > 1e-6
    return np.where(loads, math.inf, np.sqrt(variances))


def data_cost(parameters: np.ndarray, data: AdmittanceData) -> float:
    """The data part of the cost at ``parameters``."""
    p = ca.MX.sym("p", parameters.size)
    return float(ca.Function("c", [p], [ca.sumsqr(_residuals(p, data))])(parameters))


def slowest_decay(parameters: np.ndarray, band: tuple[float, float], resolution: float = 0.002) -> float:
    """The smallest decay rate alpha (1/s) of the string's modes resonating in ``band`` (Hz): the poles
    s = -alpha + i omega of Y (zeros of 1/Y, by Newton from each peak of |Y(i omega)| on a grid of
    ``resolution`` Hz). The start-up transient of a drive decays as exp(-alpha t)."""
    f = np.arange(max(band[0], resolution), band[1], resolution)
    magnitude = np.abs(admittance(parameters, 2j * math.pi * f))
    peaks = np.flatnonzero((magnitude[1:-1] > magnitude[:-2]) & (magnitude[1:-1] > magnitude[2:])) + 1
    rates = []
    with np.errstate(divide="ignore", invalid="ignore"):
        for k in peaks:
            s = _pole_near(parameters, 2j * math.pi * f[k])
            if np.isfinite(s) and s.real < 0.0 and band[0] <= s.imag / (2 * math.pi) <= band[1]:
                rates.append(-s.real)
    if not rates:
        raise ValueError(
            f"the string has no resonance in the band {band[0]:g} to {band[1]:g} Hz: allowed a band "
            "holding at least one mode (widen it)"
        )
    return float(min(rates))


def _pole_near(parameters: np.ndarray, s: complex, iterations: int = 50) -> complex:
    """A zero of 1/Y by Newton's method from s (derivative by a complex difference); NaN if it diverges."""
    for _ in range(iterations):
        h = 1e-7 * abs(s)
        g = 1.0 / admittance(parameters, np.array([s]))[0]
        step = g * h / (1.0 / admittance(parameters, np.array([s + h]))[0] - g)
        s -= step
        if not np.isfinite(s) or abs(step) < 1e-12 * abs(s):
            break
    return s
