"""Self-calibration of the well from its own top signals: :class:`WellCalibrator`.

What the top signals can tell (:mod:`estimators.calibration.admittance`): per section the
travel time tau_i = L_i / c_i, the impedance Z_i = A_i sqrt(E_i rho_i) and the damping k_i; at the
bit the BHA mass Mb and K = a zeta eps / omega. Not L, E, rho, A apart; not a, zeta, omega or eps
apart; not the survey, the mud, g or w_f (static: they set the steady state only). What the
bit-state reconstruction needs is exactly tau, Z and k per section (its kernels and delays),
Algorithm 2 needs Mb besides, and its eps is K omega / (a zeta): the bit's a, zeta, omega stay
the user's.

The fit (:mod:`estimators.calibration.fit`): the measured top admittance at the harmonics of a
periodic drive (:mod:`estimators.calibration.spectra`), by errors-in-variables least squares
with a Gaussian prior centred on the user's well (each of L, E, rho, A, k per section and Mb
known to a relative standard deviation ``uncertainty``; K without prior), started from the
user's well and a scan over K, and continued over widening bands, each doubling the last.

The first band (the scan over K and the first fit, both from the user's well): up to where the phase
of three prior standard deviations of the travel time reaches pi / 4, f = 1 / (8 x 3 sigma_tau),
raised to a decade above the band's low end, but by that to :data:`FIRST_BAND` (2 Hz) at most
(:meth:`WellCalibrator._first_band`). What makes the first band work is that it ends low, not the
phase. Measured at SNR 10 from 8 wrong wells each, on the paper's well and on two others (travel
times 0.26 and 0.61 s): a first band a decade above a low end of 0.5 Hz (5 Hz) failed on 2 to 5 of 8 on
each well (the misfit refusal below); ending at 2 Hz, every well calibrates for low ends of 0.05 to
0.5 Hz at uncertainties 0.05 and 0.1, and mostly at 0.03 and 0.2 (at 0.03 the phase rule raises the
shortest well's first band to 4.4 Hz, where 2 of 8 fail whatever the low end, the default band's too;
at 0.2 the longest well calibrates 7 of 8 with low ends of 0.2 and 0.35 Hz, 5 of 8 with 0.5 Hz). The
first band must hold two octaves of lines below 2 Hz: a band whose low end is above
min(high, :data:`FIRST_BAND`) / 4 (0.5 Hz for a band reaching 2 Hz; :func:`highest_low`) is refused
before any fit.

Identifiability: the posterior standard deviation of each parameter (Gauss-Newton Fisher
information of the data plus the prior's) against its prior: a parameter whose uncertainty
the data do not at least halve (:data:`IDENTIFIED`) is *not identified*; it is then held at
the user's value and the others refitted, and it is reported (``not_identified_``), with the
combinations of parameters the data cannot tell apart (``weak_combinations_``). K, which has
no prior, is identified when its relative standard deviation is below :data:`IDENTIFIED`; if not, it is
held at its start (the scan's best point, not a value of the user's) and listed as well.

The calibrated well (``well_``): with the prior's independent errors on log L, log E, log rho,
log A (equal variance), the data fix log tau = log L - (log E - log rho) / 2 and
log Z = log A + (log E + log rho) / 2; the most probable physical values given both are the
user's moved along the two (orthogonal) rows of that map, each by its change / 1.5:
d log L = d log tau / 1.5, d log E = (d log Z - d log tau) / 3, d log rho = (d log tau + d log Z) / 3,
d log A = d log Z / 1.5. So the calibrated well has exactly the fitted tau and Z, and the bit
depth, the survey's end and the buoyed weight move by what the data and the prior together
say. The survey is described to the new bit depth (:meth:`estimators.well.Survey.ending_at`).

A fit whose data cost per line exceeds :data:`MISFIT` times the noise's is refused (a record the
model cannot have made: the bit lifting off, a drive not periodic in the record, a sensor's sign); that
is judged on the fit with every parameter free, the best the model does. When only the refit with the
parameters the data do not identify held at the user's values (K at the scan's best point) exceeds it,
the record is not at fault but those values, which it contradicts and cannot fix (a drive of too few
lines, Table 3's sine): refused too, saying so, since the calibrated well would not reproduce the
record.
Below that, on a record with white noise on both top signals, a cost per line above
1 + :data:`MISFIT_SIGMAS` sqrt(2 / lines) is a warning (``warnings_``): a model that fits to the
noise has a cost per line of 1 +- 1 / sqrt(lines) (each |e_k|^2 of unit mean and variance), so
this is about 7 of its standard deviations; a slightly wrong drive period (0.2 %: cost 6 per
line) or a model the well does not follow lies there, and the standard deviations then understate
the errors. If the fit with every parameter free is below that and only the refit with some held is
above, the warning says it is the held values. Clean records (the noise level the periods' differences
or the round-off, not white noise) are not judged so: they sit at a few per line from the model's own
errors.

Ipopt's verdict (:class:`~estimators.calibration.fit.FitResult`): a fit the values rest on (the one with
every parameter free on the whole band, which sets the identification and the standard deviations, and
the refit with some held, which gives the values) that did not converge (Ipopt's ``success`` false:
``Maximum_Iterations_Exceeded``, ``Restoration_Failed``...) is a warning naming the fit and Ipopt's status
(``converged_`` False, ``status_``); the widening bands before it only give it its start. A parameter the
fit giving the values left on its bound (:data:`~estimators.calibration.fit.MAX_FACTOR` from that fit's
start) is a warning too, and its value is marked (``at_bound``) with no standard deviation (NaN): the
record and the prior would move it further, so the value is the bound's, not their best.

Start-up transient: the drive's first seconds excite the string's free modes, which decay as
exp(-alpha t) (alpha the smallest decay rate of the string's resonances in the band,
:func:`~estimators.calibration.fit.slowest_decay`, of the user's well); ``settle`` = "auto" skips
ln(:data:`TRANSIENT_DECAY`) / alpha seconds, by which their amplitude has fallen 1000-fold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from sklearn.base import BaseEstimator

from estimators.calibration.admittance import UNITS, parameter_names, well_parameters
from estimators.calibration.fit import (
    MAX_FACTOR,
    FitResult,
    cramer_rao_bound,
    data_cost,
    fisher_information,
    fit,
    slowest_decay,
)
from estimators.calibration.spectra import AdmittanceData, detect_period, periodic_spectra, record_noise
from estimators.checks import record_step, require
from estimators.reconstruction.filtering import white_noise_variance
from estimators.well import Well

#: A parameter is identified when the data cut its prior standard deviation at least by half.
IDENTIFIED = 0.5
#: ``settle = "auto"``: skip the time in which the slowest mode's amplitude falls by this factor.
TRANSIENT_DECAY = 1e3
#: A fit whose data cost per line exceeds this (the noise's is 1) is refused: the model does not fit the record.
MISFIT = 10.0
#: On a record with white noise, a cost per line above 1 + this times sqrt(2 / lines) is warned of (the model
#: does not fit the record to its noise).
MISFIT_SIGMAS = 5.0
#: The first band's upper end (Hz) is raised to a decade above the band's low end by at most this (module docstring).
FIRST_BAND = 2.0
#: The band's low end is at least this many octaves below min(its upper end, FIRST_BAND) (module docstring).
FIRST_BAND_OCTAVES = 2
#: The start of K: a scan over this range (N s/m), log-spaced, at the user's string.
CUTTING_COEFFICIENT_SCAN = (1e3, 1e9, 61)
#: What the top signals cannot see at all (reported with every calibration).
NOT_SEEN = (
    "per section the length, Young's modulus, density and area apart (only the travel time "
    "L/c and the impedance A sqrt(E rho) are seen)",
    "the bit's radius, zeta, omega and the rock's eps apart (only K = a zeta eps/omega)",
    "the survey, the mud density, g and w_f (static: they set the steady state only)",
)


@dataclass(frozen=True)
class CalibratedValue:
    """One parameter of the calibration: name (``travel_time[1]``...), unit, assumed (the user's; for K the
    scan's start) and calibrated values, relative standard deviations (prior; data alone, the Cramer-Rao bound;
    posterior), whether the data identify it, whether it was fitted (False: held at the assumed value) and whether
    the fit left it on its bound (then both standard deviations NaN: none describes a constrained value)."""

    name: str
    unit: str
    assumed: float
    calibrated: float
    prior_std: float
    crb_std: float
    std: float
    identified: bool
    fitted: bool
    at_bound: bool = False

    @property
    def change(self) -> float:
        """calibrated / assumed - 1."""
        return self.calibrated / self.assumed - 1.0 if self.assumed else math.nan


class WellCalibrator(BaseEstimator):
    """Calibrated well from a record of the top force (N) and top velocity (m/s) under a periodic drive.

    Parameters: ``well``, the user's description of the string (what is calibrated); ``uncertainty``, the
    relative standard deviation (1 sigma) of each of the user's L, E, rho, A, k per section and Mb; ``band``
    (Hz), the frequencies fitted; ``period`` (s), the drive's, or None
    (found from the top force, :func:`~estimators.calibration.spectra.detect_period`), any number of samples
    (a rig's clock need not divide it); ``settle`` (s) before
    the periods used, or "auto" (module docstring).

    Learned at :meth:`fit`: ``well_`` (the calibrated :class:`~estimators.well.Well`), ``values_`` (one
    :class:`CalibratedValue` per :func:`~estimators.calibration.admittance.parameter_names` entry),
    ``not_identified_`` (names), ``weak_combinations_`` (texts), ``cutting_coefficient_`` (K, N s/m),
    ``intrinsic_energy_`` (K omega / (a zeta) with the user's bit, Pa), ``period_``, ``settle_`` (s),
    ``periods_`` (averaged), ``lines_`` (frequencies fitted), ``decay_rate_`` (alpha, 1/s),
    ``cost_ratio_`` (the data cost per line: about 1 when the model and the noise levels fit the record),
    ``status_`` (Ipopt's return status of the fit giving the values), ``converged_`` (whether every fit the values
    rest on converged), ``warnings_`` (texts: what the report must say of a calibration that was not refused: a
    misfit, a fit that did not converge, a parameter on its bound; module docstring).

    Uncertainties (``values_``): ``crb_std``, the Cramer-Rao bound of the data alone with every parameter
    free (inf where the data cannot fix it), and ``std``, the posterior's (data and prior, every parameter
    free): also for a parameter fitted while others were held, so that it includes their uncertainty; NaN
    both for a value on the fit's bound. On a record with white noise on both top signals they are its
    uncertainties (the spread over noise draws); on a clean record (a noise-free simulation) the noise level is
    how far the record repeats itself, and they are only the calibration's repeatability: the actual errors,
    the model's own, are 4 to 25 times larger (measured noise-free from two wrong wells, the paper's case).
    """

    def __init__(
        self,
        well: Well,
        uncertainty: float = 0.05,
        band: tuple[float, float] = (0.2, 20.0),
        period: float | None = None,
        settle: float | str = "auto",
    ) -> None:
        self.well = well
        self.uncertainty = uncertainty
        self.band = band
        self.period = period
        self.settle = settle

    def fit(self, t: np.ndarray, top_force: np.ndarray, top_velocity: np.ndarray) -> WellCalibrator:
        """Calibrate ``well`` on the record: top force (N) and top velocity (m/s) at the times t (s, uniform:
        :func:`estimators.checks.record_step`)."""
        well = self.well
        well.bit.require_linear_law("calibration")
        t, force, velocity, band = self._checked(t, top_force, top_velocity)
        dt = record_step(t)
        period = detect_period(force, dt) if self.period is None else float(self.period)
        assumed = well_parameters(well, 1.0)
        prior = self._prior(well)
        white = (white_noise_variance(force), white_noise_variance(velocity))
        noise = record_noise(force, velocity, dt, period, white)
        last = periodic_spectra(t, force, velocity, period, (t.size - round(period / dt)) * dt, band, noise)
        first = self._first_band(well, *band)
        assumed[-1] = _scan_cutting_coefficient(assumed, last.band(first))
        self.decay_rate_ = slowest_decay(assumed, band)
        self.settle_ = math.log(TRANSIENT_DECAY) / self.decay_rate_ if self.settle == "auto" else float(self.settle)
        data = periodic_spectra(t, force, velocity, period, self.settle_, band, noise)
        if data.frequency.size == 0:
            raise ValueError(
                f"the drive has no power at the harmonics of its period ({period:g} s) in "
                f"{band[0]:g} to {band[1]:g} Hz: allowed a drive that excites the band (a PRBS)"
            )
        free = (prior > 0.0) & (assumed > 0.0)
        names = parameter_names(len(well.sections))
        result = self._continued(data, assumed, assumed, prior, free, first)
        fitted = result.parameters
        posterior, crb = _uncertainties(fitted, data, prior, free)
        identified = _identified(posterior, prior)
        free_cost = data_cost(fitted, data) / data.frequency.size
        fits = [("the fit with every parameter free", result)]
        held: list[str] = []
        if not identified[free].all():  # held at the user's values, the others refitted; their (marginal)
            held = [names[j] for j in np.flatnonzero(free & ~identified)]
            free = free & identified  # uncertainties stay those with every parameter free
            result = fit(data, np.where(free, fitted, assumed), assumed, prior, free)
            fitted = result.parameters
            fits.append((f"the refit with {', '.join(held)} held", result))
        self.period_, self.periods_, self.lines_ = data.period, data.periods, data.frequency
        self.cost_ratio_ = data_cost(fitted, data) / data.frequency.size
        self.status_ = result.status
        self.converged_ = all(r.success for _, r in fits)
        if not free_cost <= MISFIT:
            unconverged = "" if fits[0][1].success else f" (and the fit did not converge: Ipopt {fits[0][1].status})"
            raise ValueError(
                f"the string's model does not fit the record: its data cost is {free_cost:.3g} "
                f"times the noise's (allowed <= {MISFIT:g}){unconverged}: the bit lifting off, a drive not "
                "periodic in the record, a bit whose rotation moves its depth of cut (torsion at a low speed: the "
                "model's bit is the axial one), or a well far outside its description?"
            )
        if not self.cost_ratio_ <= MISFIT:
            raise ValueError(_held_misfit(held, self.cost_ratio_, free_cost, data.frequency.size))
        self.warnings_ = _misfit_warnings(self.cost_ratio_, data.frequency.size, white, free_cost, held)
        self.warnings_ += _fit_warnings(fits)
        self.warnings_ += _bound_warnings(result, names)
        self.values_ = [
            CalibratedValue(
                n,
                UNITS[n.split("[")[0]],
                a,
                f,
                p if np.isfinite(p) else math.nan,
                math.nan if b else c,
                math.nan if b else s,
                bool(i),
                bool(fr),
                bool(b),
            )
            for n, a, f, p, c, s, i, fr, b in zip(
                names, assumed, fitted, prior, crb, posterior, identified, free, result.at_bound, strict=True
            )
        ]
        self.not_identified_ = not_identified(self.values_)
        self.weak_combinations_ = _weak_combinations(fitted, data, prior, names)
        self.cutting_coefficient_ = float(fitted[-1])
        self.intrinsic_energy_ = self.cutting_coefficient_ * well.bit.omega / (well.bit.radius * well.bit.zeta)
        self.well_ = calibrated_well(well, fitted)
        return self

    def _checked(
        self, t: np.ndarray, top_force: np.ndarray, top_velocity: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[float, float]]:
        """The record as float arrays and the band, or ValueError naming the first parameter out of range."""
        require(
            isinstance(self.uncertainty, int | float)
            and math.isfinite(self.uncertainty)
            and 0.0 < self.uncertainty <= 1.0,
            "uncertainty",
            "a relative standard deviation in (0, 1]",
            self.uncertainty,
        )
        low, high = (float(x) for x in self.band)
        require(0.0 < low < high, "band", "[low, high] Hz with 0 < low < high", list(self.band))
        require(low <= highest_low(high), "band", band_allowed(high), list(self.band))
        require(
            self.period is None
            or (isinstance(self.period, int | float) and math.isfinite(self.period) and self.period > 0.0),
            "period",
            "a time > 0 s or None",
            self.period,
        )
        require(
            self.settle == "auto" or (isinstance(self.settle, int | float) and 0.0 <= self.settle < math.inf),
            "settle",
            'a time >= 0 s or "auto"',
            self.settle,
        )
        t = np.asarray(t, dtype=float)
        dt = record_step(t)
        require(
            self.period is None or self.period >= 2.0 * dt,
            "period",
            f"at least 2 samples ({2.0 * dt:g} s)",
            self.period,
        )
        require(
            high < 0.25 / dt,
            "band",
            f"an upper end below half the Nyquist frequency ({0.25 / dt:g} Hz), above which the noise is measured",
            list(self.band),
        )
        arrays = []
        for name, values in (("top_force", top_force), ("top_velocity", top_velocity)):
            values = np.asarray(values, dtype=float)
            require(
                values.shape == t.shape and bool(np.all(np.isfinite(values))),
                name,
                f"{t.size} finite samples, one per time",
                f"shape {values.shape}",
            )
            arrays.append(values)
        return t, *arrays, (low, high)

    def _prior(self, well: Well) -> np.ndarray:
        """Prior standard deviation of log p per parameter, u = ``uncertainty`` that of each of log L, log E,
        log rho, log A, log k, log Mb: sqrt(1.5) u for log tau and log Z (sums of three of them with weights 1,
        1/2, 1/2), u for log k and log Mb, none (inf) for K; 0 for a damping given as 0 (held at 0)."""
        u = float(self.uncertainty)
        per_section = [(math.sqrt(1.5) * u, math.sqrt(1.5) * u, u if s.damping > 0.0 else 0.0) for s in well.sections]
        return np.array([x for triple in per_section for x in triple] + [u, math.inf])

    def _first_band(self, well: Well, low: float, high: float) -> float:
        """The first band's upper end (Hz), for a band of ``low`` to ``high`` Hz: where the phase of three prior
        standard deviations of the travel time (s) reaches pi / 4, or a decade above ``low`` but at most
        :data:`FIRST_BAND`, whichever is higher; at most ``high`` (module docstring)."""
        spread = 3.0 * math.sqrt(1.5) * self.uncertainty * well.travel_time
        return min(high, max(1.0 / (8.0 * spread), min(10.0 * low, FIRST_BAND)))

    @staticmethod
    def _continued(
        data: AdmittanceData, start: np.ndarray, assumed: np.ndarray, prior: np.ndarray, free: np.ndarray, first: float
    ) -> FitResult:
        """Fits on bands of upper end first, 2 first, 4 first, ... (Hz) up to the whole band, each started from the
        last: the last one's result."""
        top = float(data.frequency[-1])
        edge = first
        while True:
            result = fit(data.band(edge), start, assumed, prior, free)
            if edge >= top:
                return result
            start = result.parameters
            edge = min(2.0 * edge, top)


def highest_low(high: float) -> float:
    """The highest low end (Hz) of a band up to ``high`` Hz: :data:`FIRST_BAND_OCTAVES` octaves below
    min(``high``, :data:`FIRST_BAND`), so that the first band holds that many octaves of lines."""
    return min(high, FIRST_BAND) / 2.0**FIRST_BAND_OCTAVES


def band_allowed(high: float) -> str:
    """What ``band`` allows, for an upper end of ``high`` Hz (the calibrator's refusal and a scenario's)."""
    return (
        f"a low end at most {highest_low(high):g} Hz for an upper end of {high:g} Hz ({FIRST_BAND_OCTAVES} octaves "
        f"below min(upper end, {FIRST_BAND:g} Hz): the first fits, from the given well, need that many octaves of "
        f"lines below {FIRST_BAND:g} Hz)"
    )


def not_identified(values: list[CalibratedValue]) -> list[str]:
    """The names of the parameters not fitted but for those held as given without a prior (a damping given as 0):
    also K, which has no prior (``prior_std`` NaN) and is then held at the scan's best point."""
    return [v.name for v in values if not v.fitted and not v.prior_std == 0.0]


def _misfit_warnings(
    cost_ratio: float,
    lines: int,
    white: tuple[float, float],
    free_cost: float | None = None,
    held: list[str] | tuple[str, ...] = (),
) -> list[str]:
    """The warning of a data cost per line (``cost_ratio``) above 1 + :data:`MISFIT_SIGMAS` sqrt(2 / ``lines``) on a
    record whose top force and top velocity both carry white noise (their levels ``white``,
    :func:`~estimators.reconstruction.filtering.white_noise_variance`, not zero); none otherwise. With ``held``
    parameters refitted, ``free_cost`` is the cost per line with every parameter free: if that is below the
    threshold, the warning names the held values as the cause."""
    if min(white) == 0.0:
        return []
    threshold = 1.0 + MISFIT_SIGMAS * math.sqrt(2.0 / lines)
    if cost_ratio <= threshold:
        return []
    if held and free_cost is not None and free_cost <= threshold:
        return [
            f"holding {', '.join(held)} at the given values (the data do not identify them) raises the cost per line "
            f"from {free_cost:.3g} to {cost_ratio:.3g} over {lines} lines: the record disagrees with those values "
            "but cannot fix them; the standard deviations understate the errors"
        ]
    return [
        f"the model does not fit the record to its noise (cost per line {cost_ratio:.3g} over {lines} lines): "
        "a wrong drive period, or a model the well does not follow; the standard deviations understate the errors"
    ]


def _held_misfit(held: list[str], cost_ratio: float, free_cost: float, lines: int) -> str:
    """The refusal of a refit whose data cost per line (``cost_ratio``) exceeds :data:`MISFIT` only because the
    parameters ``held`` are: with every parameter free it is ``free_cost``."""
    where = "at the given values" + (
        ", cutting_coefficient at the scan's best point" if "cutting_coefficient" in held else ""
    )
    return (
        f"with {', '.join(held)} held {where} (the data do not identify them), the string's model does not fit "
        f"the record: its data cost is {cost_ratio:.3g} times the noise's (allowed <= {MISFIT:g}), against "
        f"{free_cost:.3g} with every parameter free: the record is not at fault, it contradicts those values but "
        f"cannot fix them ({lines} line(s) in the band); allowed a record whose drive identifies them, e.g. "
        '[input] kind = "prbs"'
    )


def _fit_warnings(fits: list[tuple[str, FitResult]]) -> list[str]:
    """A warning for each fit of ``fits`` ((what it is, its result); the last gives the values) that did not
    converge."""
    texts = []
    for k, (label, result) in enumerate(fits):
        if result.success:
            continue
        rests = (
            "the values are where it stopped, not the best fit, and the standard deviations do not apply"
            if k == len(fits) - 1
            else "which parameters are identified, and the standard deviations, rest on where it stopped"
        )
        texts.append(f"{label} did not converge (Ipopt: {result.status} after {result.iterations} iterations): {rests}")
    return texts


def _bound_warnings(result: FitResult, names: list[str]) -> list[str]:
    """A warning for each parameter the fit giving the values (``result``) left on its bound."""
    return [
        f"{names[j]} = {result.parameters[j]:.6g} {UNITS[names[j].split('[')[0]]} ended on the fit's bound (a "
        f"factor {MAX_FACTOR:g} from where its last fit started): the record and the prior would move it further, "
        "so it is not their best value and has no standard deviation (a description far from the record?)"
        for j in np.flatnonzero(result.at_bound)
    ]


def _scan_cutting_coefficient(parameters: np.ndarray, data: AdmittanceData) -> float:
    """The K (N s/m) of :data:`CUTTING_COEFFICIENT_SCAN` that fits ``data`` best with the other parameters held."""
    low, high, n = CUTTING_COEFFICIENT_SCAN
    candidates = np.logspace(math.log10(low), math.log10(high), n)
    costs = [data_cost(np.r_[parameters[:-1], k], data) for k in candidates]
    return float(candidates[int(np.argmin(costs))])


def _uncertainties(
    parameters: np.ndarray, data: AdmittanceData, prior: np.ndarray, free: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(posterior, Cramer-Rao) relative standard deviations; a held parameter keeps its prior's (and an infinite
    bound: the data alone do not fix it)."""
    information = fisher_information(parameters, data)
    index = np.flatnonzero(free)
    data_part = information[np.ix_(index, index)]
    prior_part = np.diag([1.0 / p**2 if np.isfinite(p) and p > 0 else 0.0 for p in prior[index]])
    posterior = np.where(np.isfinite(prior), prior, math.inf).astype(float)
    crb = np.full(prior.size, math.inf)
    posterior[index] = np.sqrt(np.diag(np.linalg.inv(data_part + prior_part)))
    crb[index] = cramer_rao_bound(data_part)
    return posterior, crb


def _identified(posterior: np.ndarray, prior: np.ndarray) -> np.ndarray:
    reference = np.where(np.isfinite(prior), prior, 1.0)
    return posterior <= IDENTIFIED * reference


def _weak_combinations(parameters: np.ndarray, data: AdmittanceData, prior: np.ndarray, names: list[str]) -> list[str]:
    """The products of powers of parameters whose prior uncertainty the data cut by less than half (the data's
    information along them below 3 times the prior's), as text: the strongest loadings of each such direction."""
    scale = np.where(np.isfinite(prior), prior, 1.0)
    held = scale == 0.0
    keep = np.flatnonzero(~held)
    information = fisher_information(parameters, data)[np.ix_(keep, keep)] * np.outer(scale[keep], scale[keep])
    values, vectors = np.linalg.eigh(information)
    texts = []
    for value, vector in zip(values, vectors.T, strict=True):
        if value >= (1.0 / IDENTIFIED) ** 2 - 1.0:
            continue
        powers = vector / scale[keep]
        powers = powers / np.max(np.abs(powers))
        strong = np.argsort(-np.abs(powers))[:3]
        terms = " ".join(f"{names[keep[j]]}^{powers[j]:+.2f}" for j in strong if abs(powers[j]) > 0.1)
        texts.append(f"{terms} (the data's information {max(value, 0.0):.2g} times the prior's)")
    return texts


def calibrated_well(well: Well, parameters: np.ndarray) -> Well:
    """``well`` with the tau, Z, k of each section and Mb of ``parameters`` (model units), the physical values
    moved as the module docstring says; the survey described to the new bit depth."""
    sections = []
    for i, s in enumerate(well.sections):
        tau, z, k = parameters[3 * i : 3 * i + 3]
        d_tau, d_z = math.log(tau / s.travel_time), math.log(z / s.impedance)
        sections.append(
            replace(
                s,
                length=s.length * math.exp(d_tau / 1.5),
                youngs_modulus=s.youngs_modulus * math.exp((d_z - d_tau) / 3.0),
                density=s.density * math.exp((d_tau + d_z) / 3.0),
                area=s.area * math.exp(d_z / 1.5),
                damping=float(k),
            )
        )
    calibrated = replace(well, sections=tuple(sections), bha=replace(well.bha, mass=float(parameters[-2])))
    return replace(calibrated, survey=well.survey.ending_at(calibrated.length))
