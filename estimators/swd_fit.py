"""Algorithm 1's least squares (35)-(36) seen through cross-correlations, and their CasADi solvers.

Conventions of :mod:`estimators.swd`. One component's cost for per-receiver gains g_j
and delays tau_j is ||U_j - g_j ac(t - tau_j)||^2 summed over receivers, which expands to
||U||^2 - 2 sum_j g_j X_j(tau_j) + sum_j g_j^2 E(tau_j): X_j(tau) = sum_i U_j(t_i)
ac(t_i - tau) is trace j's cross-correlation with the wavelet and E(tau) = sum_i
ac(t_i - tau)^2 the wavelet's energy in the record window (:class:`Arrivals`). Both are
computed once by FFT on the delay lattice tau_m = t0 + m dt and interpolated by cubic
B-splines on that lattice, so a fit sees n_receivers terms instead of n_receivers x
n_samples residuals: the same least squares.

Fits (g_j = A1 w_j / (rho_f(V) V^2), w_j = radiation_j / r_j, tau_j = r_j / V):

* P, (35): A1 is linear, so it is projected out (variable projection): for each V the best
  A1 leaves 1 - (sum w X)^2 / (sum w^2 E ||U||^2), a function of V alone (the density
  rho_f(V) V^2 is common to all receivers and cancels), minimized over V; then A1 in
  closed form. It has the stationary points of the paper's alternation between A1 and V.
* S, (36): V = Vs with A1 (and rho_f(Vp)) given.

Start (:func:`scan`): the cost on a slowness grid, first at the step that resolves the
correlations' band (:attr:`Arrivals.scan_step`), then at one sample between the best point's
neighbours. Fit (:func:`fit_velocity`): a 1-D bounded problem solved by CasADi's SQP
(``sqpmethod`` with its QP solver ``qrqp``) with exact derivatives through the splines; a
fit that does not converge is an error. The solvers are built once per number of receivers
(:func:`_solver`, cached) and take the data as parameters: each solve is given only a window
of each receiver's spline coefficients, those of the delays that V spans over
:data:`WINDOW_SAMPLES` samples at the farthest receiver, made there by the exact
interpolation prefilter; the window follows the solution until it lies inside it (or on a
bound), so the fit is the unwindowed one.
"""

from __future__ import annotations

import math
from functools import lru_cache

import casadi as ca
import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import fft

from estimators.checks import require

#: Delay samples (at the farthest receiver) one solve's window spans.
WINDOW_SAMPLES = 16
#: Spline coefficients per receiver in a window: the samples and the cubic's support.
_COEFFICIENTS = WINDOW_SAMPLES + 4
#: CasADi's SQP with its own QP solver; the Hessian's negative eigenvalues clipped, so every step descends
#: (without, a start on a concave stretch ran out of iterations). The cost is O(1) in x = V / V_c of O(1) and
#: curves by ~1e4 over a wavelet's period, so a gradient of 1e-9 leaves V within ~1e-13; 1e-12 asked more than
#: the cost's rounding gives (steps shrank to nothing first).
_SQP_OPTIONS = {
    "qpsol": "qrqp",
    "convexify_strategy": "eigen-clip",
    "tol_du": 1e-9,
    "tol_pr": 1e-9,
    "min_step_size": 1e-16,
    "print_header": False,
    "print_iteration": False,
    "print_status": False,
    "print_time": False,
    "qpsol_options": {"print_iter": False, "print_header": False, "print_info": False},
}
#: The scan may step over the features of the cross-correlations that hold less than this fraction of their energy.
SCAN_NEGLIGIBLE = 1e-6
#: Fits of the least squares: "projected" (P, A1 projected out) and "given_amplitude" (S, A1 given).
KINDS = ("projected", "given_amplitude")


#: The cubic B-spline's interpolation prefilter, the inverse of (1, 4, 1) / 6, as FIR taps h_k = -6 z / (1 - z^2)
#: z^|k|, z = sqrt(3) - 2, |k| <= _PAD where |z|^k < 1e-16: exact to rounding on the lattice's own samples.
_POLE = math.sqrt(3.0) - 2.0
_PAD = 30
_PREFILTER = -6.0 * _POLE / (1.0 - _POLE**2) * _POLE ** np.abs(np.arange(-_PAD, _PAD + 1))
#: Lattice samples beyond the fits' delays at each end: the prefilter's reach and the cubic's support.
MARGIN = _PAD + 2


def _cubic_bspline(coefficients: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """sum_q c[q, j] beta3(s_j - q) for coefficient columns c (n, n_receivers) at positions s (n_receivers,)."""
    index = np.floor(positions).astype(int)
    u = positions - index
    weights = (
        (1.0 - u) ** 3 / 6.0,
        (3.0 * u**3 - 6.0 * u**2 + 4.0) / 6.0,
        (-3.0 * u**3 + 3.0 * u**2 + 3.0 * u + 1.0) / 6.0,
        u**3 / 6.0,
    )
    columns = np.arange(coefficients.shape[1])
    return sum(w * coefficients[index + k - 1, columns] for k, w in enumerate(weights))


class Arrivals:
    """One component's traces (n_receivers, n_samples) seen through their cross-correlations with the wavelet.

    lattice_wavelet: the wavelet (N^2) at lags (k - m_hi) dt, k = 0 .. n_samples + m_hi - m_lo - 1, where
    the delays tau_m = t0 + m dt, m = m_lo .. m_hi, cover the fit's with :data:`MARGIN` samples to spare (the
    splines' prefilter reads that far). Traces are scaled by their rms and the wavelet by its peak
    (``gain_scale`` undoes it); ``norm`` is ||U||^2 scaled. ``scan_step`` (s): a quarter period of the highest
    frequency of the noise-free X_j (the one below which all but :data:`SCAN_NEGLIGIBLE` of their energy lies),
    at least dt: the delay step that resolves them. The splines' coefficients are made where a fit looks
    (:meth:`window`).
    """

    def __init__(self, traces: np.ndarray, lattice_wavelet: np.ndarray, t0: float, dt: float, m_lo: int) -> None:
        n_samples = traces.shape[1]
        power = float(np.vdot(traces, traces))
        trace_scale = math.sqrt(power / traces.size)
        wavelet_scale = float(np.max(np.abs(lattice_wavelet)))
        require(trace_scale > 0.0, "record.data", "traces that are not all zero", 0.0)
        a = lattice_wavelet / wavelet_scale
        # X_j(tau_m) = sum_i a[i + m_hi - m] u_j[i]: a circular correlation of length >= len(a) wraps nothing
        size = fft.next_fast_len(a.size, real=True)
        wavelet_spectrum = fft.rfft(a, size)
        spectra = np.conj(fft.rfft(traces, size, axis=1))
        spectra *= wavelet_spectrum / trace_scale
        self.correlations = np.ascontiguousarray(
            fft.irfft(spectra, size, axis=1, overwrite_x=True)[:, a.size - n_samples :: -1]
        )
        cumulative = np.concatenate(([0.0], np.cumsum(a**2)))
        self.energy = (cumulative[n_samples:] - cumulative[:-n_samples])[::-1]
        self.first_delay = t0 + m_lo * dt
        self.dt = dt
        self.norm = power / trace_scale**2
        self.gain_scale = wavelet_scale / trace_scale
        # a noise-free X_j is g_j (ac * ac)(tau - tau_j): its power spectrum is |A|^2, A the wavelet's spectrum
        energy_density = (wavelet_spectrum.real**2 + wavelet_spectrum.imag**2) ** 2
        cumulative_energy = np.cumsum(energy_density)
        highest = fft.rfftfreq(size, dt)[
            np.searchsorted(cumulative_energy, (1.0 - SCAN_NEGLIGIBLE) * cumulative_energy[-1])
        ]
        self.scan_step = max(dt, 0.25 / max(highest, np.finfo(float).tiny))

    def linear_terms(self, delays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """X_j(tau_j) and E(tau_j) for delays (..., n_receivers) s, linearly interpolated (for the scan)."""
        positions = (delays - self.first_delay) / self.dt
        index = positions.astype(int)
        u = positions - index
        rows = np.arange(self.correlations.shape[0]) * self.correlations.shape[1]
        flat = self.correlations.ravel()
        x = flat[index + rows] * (1.0 - u) + flat[index + rows + 1] * u
        return x, self.energy[index] * (1.0 - u) + self.energy[index + 1] * u

    def window(self, first_delays: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per receiver: the lattice index of the first of :data:`_COEFFICIENTS` spline coefficients that cover
        WINDOW_SAMPLES samples from the delay first_delays[j] (s), and those coefficients of X_j and of E
        (_COEFFICIENTS, n_receivers)."""
        start = np.floor((first_delays - self.first_delay) / self.dt).astype(int) - 1
        start = np.clip(start, _PAD, self.energy.size - _PAD - _COEFFICIENTS)
        # coefficient q of receiver j = sum_k h_k X_j[start_j + q - k], k = -_PAD .. _PAD
        columns = start[:, np.newaxis] + np.arange(-_PAD, _COEFFICIENTS + _PAD)
        rows = np.arange(self.correlations.shape[0])[:, np.newaxis]
        taps = sliding_window_view(
            np.stack((self.correlations[rows, columns], self.energy[columns])), _PREFILTER.size, axis=2
        )
        x_coefficients, e_coefficients = taps @ _PREFILTER
        return start, x_coefficients.T, e_coefficients.T

    def spline_terms(self, delays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """X_j(tau_j) and E(tau_j) for one delay per receiver (n_receivers,) s: the splines the fits see."""
        start, x_coefficients, e_coefficients = self.window(delays)
        positions = (delays - self.first_delay) / self.dt - start
        return _cubic_bspline(x_coefficients, positions), _cubic_bspline(e_coefficients, positions)


def scan(arrivals: Arrivals, radii: np.ndarray, weights: np.ndarray, bounds: tuple[float, float]) -> float:
    """Starting velocity (m/s): the global minimum over a slowness grid of the projected cost with A1 >= 0.

    For each V the best A1 = max(sum h X, 0) / sum h^2 E leaves the cost 1 - max(sum w X, 0)^2 /
    (sum w^2 E ||U||^2): the cross-correlations stacked along the moveout r_j / V. A grid stepping the
    farthest receiver's delay by ``arrivals.scan_step`` finds the best minimum (none falls between its
    points), then one stepping it by a sample between that point's neighbours places it.
    """
    step = arrivals.scan_step / radii.max()  # s/m of slowness
    slowness = _best_slowness(arrivals, radii, weights, 1.0 / bounds[1], 1.0 / bounds[0], step)
    low, high = max(slowness - step, 1.0 / bounds[1]), min(slowness + step, 1.0 / bounds[0])
    return 1.0 / _best_slowness(arrivals, radii, weights, low, high, arrivals.dt / radii.max())


def _best_slowness(
    arrivals: Arrivals, radii: np.ndarray, weights: np.ndarray, low: float, high: float, step: float
) -> float:
    """The slowness (s/m) of the grid from low to high at about ``step`` with the least projected cost."""
    slowness = np.linspace(low, high, math.ceil((high - low) / step) + 1)
    x, e = arrivals.linear_terms(slowness[:, np.newaxis] * radii[np.newaxis, :])
    stacked = np.maximum(x @ weights, 0.0)
    return float(slowness[np.argmax(stacked**2 / (e @ weights**2))])


def amplitude(arrivals: Arrivals, radii: np.ndarray, weights: np.ndarray, spreading: float, velocity: float) -> float:
    """The A1 (1/N) minimizing the cost at ``velocity`` (m/s), ``spreading`` = rho_f V^2 there: closed form."""
    x, e = arrivals.spline_terms(radii / velocity)
    return float(np.dot(weights, x) / np.dot(weights**2, e) * spreading / arrivals.gain_scale)


def fit_velocity(
    kind: str,
    arrivals: Arrivals,
    radii: np.ndarray,
    weights: np.ndarray,
    bounds: tuple[float, float],
    start: float,
    gain: float = 0.0,
) -> float:
    """The velocity (m/s) of the local minimum of the ``kind`` cost (:data:`KINDS`) reached from ``start``.

    gain: for "given_amplitude", A1 gain_scale / rho_f(Vp) (the factor of w_j / V^2 in g_j). Each solve
    covers a window of delays around the current velocity and is repeated around its solution while that
    lies on the window's edge (not on a bound): a descent, so at most as many windows as fill the bounds.
    """
    solver = _solver(kind, radii.size)
    half_width = 0.5 * WINDOW_SAMPLES * arrivals.dt / radii.max()  # s/m of slowness
    slowness_bounds = (1.0 / bounds[1], 1.0 / bounds[0])
    velocity = start
    for _ in range(math.ceil((slowness_bounds[1] - slowness_bounds[0]) / half_width) + 1):
        low = max(1.0 / velocity - half_width, slowness_bounds[0])
        high = min(low + 2.0 * half_width, slowness_bounds[1])
        low = max(high - 2.0 * half_width, slowness_bounds[0])
        offsets, x_coefficients, e_coefficients = arrivals.window(radii * low)
        parameters = np.concatenate(
            (
                [velocity, arrivals.first_delay, arrivals.dt, arrivals.norm, gain],
                radii,
                weights,
                offsets,
                x_coefficients.ravel(order="F"),
                e_coefficients.ravel(order="F"),
            )
        )
        solution = solver(x0=1.0, p=parameters, lbx=1.0 / (high * velocity), ubx=1.0 / (low * velocity))
        stats = solver.stats()
        if not stats["success"]:
            raise ValueError(
                f"Algorithm 1's {kind} fit from {velocity:.1f} m/s did not converge "
                f"({stats['return_status']} after {stats['iter_count']} iterations)"
            )
        velocity = velocity * float(solution["x"])
        # a solution within 1e-6 of the window's edge may lie beyond it: move the window there
        at_window_edge = [
            math.isclose(1.0 / velocity, edge, rel_tol=1e-6) and not math.isclose(edge, bound, rel_tol=1e-12)
            for edge, bound in ((low, slowness_bounds[0]), (high, slowness_bounds[1]))
        ]
        if not any(at_window_edge):
            break
    return velocity


@lru_cache(maxsize=16)
def _solver(kind: str, n_receivers: int) -> ca.Function:
    """CasADi's SQP on x = V / V_c (V_c the window's centre velocity) for the ``kind`` cost of ``n_receivers``
    receivers, the data as parameters: V_c, the lattice's first delay and step, ||U||^2, the S gain, then per
    receiver r_j, w_j, its window's first lattice index and its windows of X and E coefficients."""
    require(kind in KINDS, "kind", f"one of {KINDS}", kind)
    n, c = n_receivers, _COEFFICIENTS
    x, p = ca.MX.sym("x"), ca.MX.sym("p", 5 + 3 * n + 2 * c * n)
    v_centre, first_delay, dt, norm, gain = (p[i] for i in range(5))
    radii, weights, offsets = (p[5 + k * n : 5 + (k + 1) * n] for k in range(3))
    x_coefficients = ca.reshape(p[5 + 3 * n : 5 + 3 * n + c * n], c, n)
    e_coefficients = ca.reshape(p[5 + 3 * n + c * n :], c, n)
    velocity = v_centre * x
    positions = (radii / velocity - first_delay) / dt - offsets
    s, coefficients = ca.MX.sym("s"), ca.MX.sym("c", c)
    knots = [float(k) for k in range(-2, c + 2)]
    spline = ca.Function("spline", [s, coefficients], [ca.bspline(s, coefficients, [knots], [3], 1, {})]).map(n)
    xs, es = spline(positions.T, x_coefficients).T, spline(positions.T, e_coefficients).T
    if kind == "projected":
        cost = 1.0 - ca.dot(weights, xs) ** 2 / (ca.dot(weights**2, es) * norm)
    else:
        g = gain * weights / velocity**2
        cost = 1.0 + (ca.dot(g * g, es) - 2.0 * ca.dot(g, xs)) / norm
    return ca.nlpsol(f"swd_{kind}", "sqpmethod", {"x": x, "p": p, "f": cost}, _SQP_OPTIONS)
