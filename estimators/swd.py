"""Algorithm 1, seismic while drilling (paper section 5.1.1): geophone forward model and estimator.

Conventions, stated once for this module:

* Geometry. The receivers lie on the surface (z = 0) in the well's vertical plane.
  x is the horizontal coordinate in that plane with its origin at the well head and
  positive toward the side the well deviates to (its horizontal departure); z is the
  true vertical depth, positive down. The bit is at (x_b, z_b) = (departure(L),
  TVD(L)) with inclination gamma = theta(L) from the vertical, leaning toward +x.
* phi_j is the angle of the ray bit -> receiver j from the upward vertical, positive
  toward +x: phi_j = atan2(x_j - x_b, z_b). cos(phi_j + gamma) is then the cosine of
  the angle between the ray and the bit axis pointing back up the hole, the P
  radiation pattern of an axial force; sin(phi_j + gamma) is the S pattern.
* Components. A record holds the far-field radial (along the ray: P, eq. 33) and
  transverse (across the ray, in the vertical plane: S, eq. 34) displacements, i.e.
  geophone data already rotated into ray coordinates, as the paper models them.
* Wavelet. The record is the source-compensated gather: the geophone traces
  correlated with the bit force, time zero at the source. Its wavelet is the
  autocorrelation of the bit force w(t, L) (N^2) after the record's mean is removed:
  a geophone sees no DC, and the static ~1e5 N would otherwise turn the
  autocorrelation into a wide triangle that carries no timing. Biased estimate,
  ac(k dt) = (1/N) sum_n f[n] f[n + k], zero beyond the record's length.
* Amplitudes. (32) with Gardner's rho_f(Vp) (see :mod:`estimators.rock_relations`):
  U_r = A1 cos(phi + gamma) / (rho_f(Vp) Vp^2 r) ac(t - r/Vp) and
  U_phi = A1 sin(phi + gamma) / (rho_f(Vp) Vs^2 r) ac(t - r/Vs): (33)-(34) with the
  constant 1.74 and the units of rho_f absorbed in A1 (1/N, so that U is in m).
* Noise (42), per channel: each component of each receiver gets white Gaussian
  noise of variance var(noise-free trace) / SNR, the variance over the recorded
  window (the project's convention, docs/model.md "Noise": the fluctuation about the mean).
* Fractional delays use a cubic spline of the sampled autocorrelation; signals are
  expected band-limited well below the Nyquist frequency (the reconstructed bit
  force is low-pass filtered anyway).

Estimator (:class:`SwdEstimator`), Algorithm 1 with three choices of ours:

* The least squares (35)-(36) are evaluated through each trace's cross-correlation
  with the wavelet (:mod:`estimators.swd_fit`): exactly the same cost, n_receivers
  terms instead of n_receivers x n_samples residuals, computed once by FFT.
* Start: the paper takes the mean of r_j / (cross-correlation delay of trace j). On a
  narrow-band wavelet (the simulator's ~1 Hz drive makes the autocorrelation nearly a
  cosine) those per-trace picks skip cycles; we stack the cross-correlations along the
  moveout r_j / V instead and take the global best V on a slowness grid fine enough
  not to step over a minimum (:func:`estimators.swd_fit.scan`), or the given vp_init.
* Solvers: A1 is linear given V, so (35) is solved with A1 projected out (variable
  projection: the same stationary points as the paper's alternation between A1 and
  V, in one 1-D solve instead of one per alternation), then A1 in closed form; (36)
  is a 1-D problem in Vs. Both are solved by CasADi (its SQP method) with exact
  derivatives through the B-splines, the solvers built once per number of receivers
  with the data as parameters (building them each call, and a spline per receiver,
  were most of an estimate's 0.6 s).
"""

from __future__ import annotations

import math
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import correlate
from sklearn.base import BaseEstimator

from estimators import swd_fit as fit
from estimators.checks import finite_array, positive, record_step, require, samples
from estimators.rock_relations import formation_density, intrinsic_energy_from_vp
from estimators.threads import one_blas_thread
from estimators.well import Survey, Well

#: The fit needs at least this many receivers (two unknowns per phase and a check).
MIN_RECEIVERS = 3
#: Component names of a record, in the order of its first axis.
COMPONENTS = ("radial", "transverse")
#: The arrays of a record's .npz file (:meth:`SwdRecord.save`).
RECORD_ARRAYS = ("data", "receiver_x", "t0", "dt", "bit", "components")
#: Default sample interval of the geophone records, s (1 kHz).
DEFAULT_DT = 1e-3

#: A wavelet as a function of lag (s -> N^2).
Wavelet = Callable[[np.ndarray], np.ndarray]


# ----------------------------------------------------------------------------- geometry


def horizontal_departure(survey: Survey, md: float) -> float:
    """integral_0^md sin(theta(s)) ds, m: horizontal departure at measured depth md.

    Exact on the survey's piecewise-linear inclination: on a piece from s0 to s1 where
    theta goes from t0 to t1 the integral is (s1 - s0)(cos t0 - cos t1)/(t1 - t0).
    """
    knots = np.array([m for m in survey.md if 0.0 < m < md])
    s = np.concatenate(([0.0], knots, [md]))
    theta = survey.inclination_at(s)
    ds, t0, t1 = np.diff(s), theta[:-1], theta[1:]
    dt = t1 - t0
    straight = np.abs(dt) < 1e-12
    ratio = np.where(straight, np.sin(t0), (np.cos(t0) - np.cos(t1)) / np.where(straight, 1.0, dt))
    return float(np.sum(ds * ratio))


@dataclass(frozen=True)
class BitPosition:
    """Bit position in the survey plane: departure x (m), true vertical depth z (m), inclination (rad)."""

    x: float
    tvd: float
    inclination: float

    @classmethod
    def of_well(cls, well: Well) -> BitPosition:
        """The bit at measured depth L, from the well's survey."""
        length = well.length
        return cls(
            horizontal_departure(well.survey, length),
            float(well.survey.cos_integral(length)),
            float(well.survey.inclination_at(length)),
        )

    def rays(self, receiver_x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distances r_j (m) and opening angles phi_j (rad) from the bit to surface receivers at x_j (m)."""
        dx = np.asarray(receiver_x, dtype=float) - self.x
        return np.hypot(dx, self.tvd), np.arctan2(dx, self.tvd)


def paper_receivers(per_side: int = 50, spacing: float = 25.0) -> np.ndarray:
    """Receiver x positions (m): per_side receivers each side of the well head, spacing m apart.

    The paper's array (section 6.2.1) is 50 a side, 25 m apart: x = -1250, ..., -25, 25, ..., 1250 m.
    """
    offsets = spacing * np.arange(1, per_side + 1)
    return np.concatenate((-offsets[::-1], offsets))


# ----------------------------------------------------------------------------- wavelet


def bit_force_wavelet(bit_force: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Autocorrelation of the bit force about its mean: lags (s) and values (N^2), lags -(N-1)dt..(N-1)dt."""
    fluctuation = bit_force - np.mean(bit_force)
    values = correlate(fluctuation, fluctuation, mode="full", method="fft") / fluctuation.size
    lags = dt * np.arange(-(fluctuation.size - 1), fluctuation.size)
    return lags, values


def _wavelet_function(bit_force: np.ndarray, dt: float) -> Wavelet:
    """The wavelet as a function of continuous lag (s): cubic spline, zero outside its support."""
    return _wavelet_spline(*bit_force_wavelet(bit_force, dt))


def _wavelet_spline(lags: np.ndarray, values: np.ndarray) -> Wavelet:
    spline = CubicSpline(lags, values)

    def wavelet(lag: np.ndarray) -> np.ndarray:
        inside = (lag >= lags[0]) & (lag <= lags[-1])
        return np.where(inside, spline(np.clip(lag, lags[0], lags[-1])), 0.0)

    return wavelet


def _wavelet_samples(lags: np.ndarray, values: np.ndarray, step: float, first: int, stop: int) -> np.ndarray:
    """The wavelet (N^2, sampled at ``lags``, s) at lags k step (s), k = first .. stop - 1: its own samples when
    step is a whole number of its sample interval (what its spline gives there, without building it), else
    the spline's."""
    force_dt = lags[1] - lags[0]
    ratio = round(step / force_dt)
    if ratio < 1 or not math.isclose(ratio * force_dt, step, rel_tol=1e-9):
        return _wavelet_spline(lags, values)(step * np.arange(first, stop))
    index = (values.size // 2) + ratio * np.arange(first, stop)
    inside = (index >= 0) & (index < values.size)
    return np.where(inside, values[np.clip(index, 0, values.size - 1)], 0.0)


def _p_spreading(vp: float) -> float:
    """rho_f(Vp) Vp^2 (Pa): the P amplitude's denominator per unit distance (33); works on CasADi symbols."""
    return formation_density(vp) * vp**2


def _s_spreading(vp: float, vs: float) -> float:
    """rho_f(Vp) Vs^2 (Pa): the S amplitude's denominator per unit distance (34)."""
    return formation_density(vp) * vs**2


# ----------------------------------------------------------------------------- record


@dataclass(frozen=True, eq=False)
class SwdRecord:
    """A source-compensated SWD gather and what the fit needs to know about it.

    data: array (2, n_receivers, n_samples), m; data[0] the radial (P) and data[1]
    the transverse (S) component (:data:`COMPONENTS`), sample i of every trace at
    time t0 + i dt (s, time zero = source time). receiver_x: surface positions (m) in
    the module's x convention. bit: where the bit was (its departure, TVD, inclination).
    span: (first, last) time (s) of the bit force the gather was made from, in the clock of the
    top-signal record it goes with (the measurement file), or None where unknown: Algorithm 1's
    wavelet is the autocorrelation of the bit force over the same seconds.
    Saved by :meth:`save` as a .npz with the arrays data, receiver_x, t0, dt, bit and
    components, and span when known.
    """

    data: np.ndarray
    receiver_x: np.ndarray
    t0: float
    dt: float
    bit: BitPosition
    span: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        receiver_x = finite_array(np.asarray(self.receiver_x, dtype=float), "record.receiver_x")
        require(
            receiver_x.ndim == 1 and receiver_x.size >= MIN_RECEIVERS,
            "record.receiver_x",
            f"a 1-D array of >= {MIN_RECEIVERS} receivers",
            receiver_x.shape,
        )
        require(
            np.unique(receiver_x).size == receiver_x.size,
            "record.receiver_x",
            "distinct positions",
            receiver_x.tolist(),
        )
        data = _gather(self.data, receiver_x.size)
        require(math.isfinite(self.t0), "record.t0", "a finite time, s", self.t0)
        positive(self.dt, "record.dt")
        require(self.bit.tvd > 0.0, "record.bit.tvd", "> 0 m (the bit below the surface)", self.bit.tvd)
        if self.span is not None:
            span = tuple(float(v) for v in np.ravel(self.span))
            require(
                len(span) == 2 and all(map(math.isfinite, span)) and span[0] < span[1],
                "record.span",
                "(first, last) finite times, first < last, s",
                self.span,
            )
            object.__setattr__(self, "span", span)
        object.__setattr__(self, "receiver_x", receiver_x)
        object.__setattr__(self, "data", data)

    @property
    def n_receivers(self) -> int:
        return self.data.shape[1]

    @property
    def n_samples(self) -> int:
        return self.data.shape[2]

    @property
    def time(self) -> np.ndarray:
        """Sample times t0 + i dt, s."""
        return self.t0 + self.dt * np.arange(self.n_samples)

    def save(self, path: str | Path) -> None:
        """Write the record to a .npz file (see the class docstring for its arrays)."""
        span = {} if self.span is None else {"span": np.array(self.span)}
        np.savez(
            path,
            data=self.data,
            receiver_x=self.receiver_x,
            t0=self.t0,
            dt=self.dt,
            bit=np.array([self.bit.x, self.bit.tvd, self.bit.inclination]),
            components=np.array(COMPONENTS),
            **span,
        )

    @classmethod
    def load(cls, path: str | Path) -> SwdRecord:
        """Read a record written by :meth:`save`; checks it like a new one. Every fault (no such file, not a .npz
        archive, a truncated or damaged one, an array missing or malformed) is one ValueError naming the file."""
        what = f"{path}: not an SWD record (the .npz of drillcosim simulate --swd-out)"
        try:
            archive = np.load(path, allow_pickle=False)
        except OSError as e:
            raise ValueError(f"{path}: cannot read ({e.strerror or e})") from None
        except (ValueError, EOFError, zipfile.BadZipFile):
            raise ValueError(f"{what}: not a .npz archive, or a truncated one") from None
        if not isinstance(archive, np.lib.npyio.NpzFile):
            raise ValueError(f"{what}: a single array (.npy), not a .npz archive")
        with archive:
            missing = [name for name in RECORD_ARRAYS if name not in archive.files]
            if missing:
                raise ValueError(f"{what}: no array {', '.join(missing)} (allowed {', '.join(RECORD_ARRAYS)})")
            try:
                components = tuple(str(c) for c in archive["components"])
                require(components == COMPONENTS, "components", f"{COMPONENTS}", components)
                return cls(
                    archive["data"],
                    archive["receiver_x"],
                    float(archive["t0"]),
                    float(archive["dt"]),
                    BitPosition(*(float(v) for v in archive["bit"])),
                    archive["span"] if "span" in archive.files else None,
                )
            except (ValueError, TypeError, EOFError, zipfile.BadZipFile, zlib.error) as e:
                raise ValueError(f"{what}: {e}") from None


def _gather(data: object, n_receivers: int) -> np.ndarray:
    """data as a (2, n_receivers, n_samples) float array; traces of unequal length are named."""
    if not isinstance(data, np.ndarray):
        require(len(data) == len(COMPONENTS), "record.data", f"{len(COMPONENTS)} components {COMPONENTS}", len(data))
        n_samples = len(data[0][0])
        for c, component in enumerate(data):
            for j, trace in enumerate(component):
                require(
                    len(trace) == n_samples,
                    f"record.data[{c}][{j}] length",
                    f"{n_samples} samples, as receiver 0 of the radial component",
                    len(trace),
                )
    array = np.asarray(data, dtype=float)
    require(
        array.ndim == 3 and array.shape[:2] == (len(COMPONENTS), n_receivers),
        "record.data.shape",
        f"({len(COMPONENTS)}, {n_receivers} receivers, n_samples)",
        array.shape,
    )
    require(array.shape[2] >= 2, "record.data.shape[2]", ">= 2 samples", array.shape[2])
    return finite_array(array, "record.data")


def simulate_record(
    bit_force: np.ndarray,
    force_dt: float,
    bit: BitPosition,
    vp: float,
    vs: float,
    *,
    receiver_x: np.ndarray | None = None,
    a1: float = 1.0,
    duration: float = 3.0,
    dt: float = DEFAULT_DT,
    t0: float = 0.0,
    snr: float | None = None,
    random_state: int | np.random.Generator | None = None,
) -> SwdRecord:
    """Forward model (33)-(34): the gather a bit force radiates to surface receivers.

    bit_force: w(t, L) (N) sampled every force_dt (s); bit: its position; vp, vs: the
    rock's velocities (m/s); receiver_x: positions (m, default :func:`paper_receivers`);
    a1: the constant A1 (1/N); the record covers [t0, t0 + duration) s every dt s.
    snr: per-channel SNR (42), or None for noise-free traces; random_state seeds it.
    """
    bit_force = samples(bit_force, "bit_force", 2)
    receiver_x = paper_receivers() if receiver_x is None else np.asarray(receiver_x, dtype=float)
    wavelet = _wavelet_function(bit_force, positive(force_dt, "force_dt"))
    time = t0 + positive(dt, "dt") * np.arange(round(positive(duration, "duration") / dt))
    r, phi = bit.rays(receiver_x)
    angle = phi + bit.inclination
    radial = (a1 * np.cos(angle) / (_p_spreading(vp) * r))[:, None] * wavelet(time[None, :] - (r / vp)[:, None])
    transverse = (a1 * np.sin(angle) / (_s_spreading(vp, vs) * r))[:, None] * wavelet(time[None, :] - (r / vs)[:, None])
    data = np.stack((radial, transverse))
    if snr is not None:
        sigma = np.std(data, axis=2, keepdims=True) / math.sqrt(positive(snr, "snr"))
        data = data + sigma * np.random.default_rng(random_state).standard_normal(data.shape)
    return SwdRecord(data, receiver_x, t0, dt, bit)


# ----------------------------------------------------------------------------- estimator


class SwdEstimator(BaseEstimator):
    """Algorithm 1: Vp and A1 by least squares (35) with A1 projected out, then Vs (36), then eps by (31).

    Parameters: vp_init (m/s, or None to start from the stacked cross-correlations),
    vp_bounds and vs_bounds (m/s, the search ranges; Vs is sought only where the record holds the S arrival
    at the farthest receiver, and a fit that stops there is refused: its arrivals may lie beyond the record).

    No well: what the fit needs of it, the bit's position, and the receivers' come with the record
    (:class:`SwdRecord`, placed by :meth:`BitPosition.of_well`).

    Learned: vp_init_, vp_, a1_ (1/N), vs_ (m/s), intrinsic_energy_ (Pa), vp_vs_ratio_.
    """

    def __init__(
        self,
        vp_init: float | None = None,
        vp_bounds: tuple[float, float] = (1000.0, 8000.0),
        vs_bounds: tuple[float, float] = (400.0, 5000.0),
    ) -> None:
        self.vp_init = vp_init
        self.vp_bounds = vp_bounds
        self.vs_bounds = vs_bounds

    def fit(self, t: np.ndarray, bit_force: np.ndarray, record: SwdRecord) -> SwdEstimator:
        """Fit to a gather ``record``, given the (reconstructed) bit force w(t, L) (N) sampled at the times t (s,
        uniform: :func:`estimators.checks.record_step`).

        The bit force must cover at least the record's duration, so that every lag the
        fit uses lies inside the wavelet's support.
        """
        with one_blas_thread():  # its products are small (estimators.threads)
            bit_force = samples(bit_force, "bit_force", 2)
            require(bit_force.size == np.size(t), "len(bit_force)", f"{np.size(t)}, one per time", bit_force.size)
            return self._fit(record, bit_force, record_step(t))

    def _fit(self, record: SwdRecord, bit_force: np.ndarray, dt: float) -> SwdEstimator:
        for name, (lo, hi) in (("vp_bounds", self.vp_bounds), ("vs_bounds", self.vs_bounds)):
            require(0.0 < lo < hi, name, "0 < low < high, m/s", (lo, hi))
        duration = bit_force.size * dt
        span = record.n_samples * record.dt
        require(duration >= span, "bit_force duration", f">= the record's {span:g} s", f"{duration:g} s")
        require(
            np.std(bit_force) > 0.0,
            "bit_force",
            "a force that varies (the wavelet is its autocorrelation)",
            "a constant",
        )
        r, phi = record.bit.rays(record.receiver_x)
        angle = phi + record.bit.inclination
        wavelet = bit_force_wavelet(bit_force, dt)

        p_weights = np.cos(angle) / r
        p_arrivals = _arrivals(record, 0, wavelet, r, self.vp_bounds)
        vp_start = fit.scan(p_arrivals, r, p_weights, self.vp_bounds)
        vp = vp_start if self.vp_init is None else float(self.vp_init)
        require(self.vp_bounds[0] <= vp <= self.vp_bounds[1], "vp_init", f"within vp_bounds {self.vp_bounds} m/s", vp)
        self.vp_init_ = vp
        self.vp_ = fit.fit_velocity("projected", p_arrivals, r, p_weights, self.vp_bounds, vp)
        self.a1_ = fit.amplitude(p_arrivals, r, p_weights, _p_spreading(self.vp_), self.vp_)

        require(
            record.t0 <= r.min() / self.vp_,
            "record.t0",
            f"<= {r.min() / self.vp_:.3f} s, the first P arrival",
            record.t0,
        )
        # the S arrivals must lie in the record: Vs >= r_max / (record's end); the S search stops there
        end = record.t0 + record.n_samples * record.dt
        vs_bounds = (max(self.vs_bounds[0], r.max() / end), self.vs_bounds[1])
        require(
            vs_bounds[0] < vs_bounds[1],
            "record duration",
            f"> {r.max() / self.vs_bounds[1] - record.t0:.3f} s "
            f"from t0, for the S arrivals at vs_bounds[1] = {self.vs_bounds[1]:g} m/s",
            f"{end - record.t0:g} s",
        )
        s_weights = np.sin(angle) / r
        s_arrivals = _arrivals(record, 1, wavelet, r, vs_bounds)
        vs_start = fit.scan(s_arrivals, r, s_weights, vs_bounds)
        gain = self.a1_ * s_arrivals.gain_scale / formation_density(self.vp_)
        self.vs_ = fit.fit_velocity("given_amplitude", s_arrivals, r, s_weights, vs_bounds, vs_start, gain)
        if vs_bounds[0] > self.vs_bounds[0] and math.isclose(self.vs_, vs_bounds[0], rel_tol=1e-6):
            raise ValueError(
                f"record duration = {end - record.t0:g} s from t0 is out of range: the S fit stopped at "
                f"Vs = {self.vs_:.1f} m/s, the slowest whose arrivals the record holds (the farthest "
                f"receiver, {r.max():.0f} m); allowed a record that holds the S arrivals"
            )
        self.intrinsic_energy_ = float(intrinsic_energy_from_vp(self.vp_))
        self.vp_vs_ratio_ = self.vp_ / self.vs_
        return self


def _arrivals(
    record: SwdRecord,
    component: int,
    wavelet: tuple[np.ndarray, np.ndarray],
    radii: np.ndarray,
    bounds: tuple[float, float],
) -> fit.Arrivals:
    """One component's :class:`estimators.swd_fit.Arrivals` on the lattice of the delays r_j / V, V in bounds;
    wavelet: (lags s, values N^2) of :func:`bit_force_wavelet`."""
    m_lo = math.floor((radii.min() / bounds[1] - record.t0) / record.dt) - fit.MARGIN
    m_hi = math.ceil((radii.max() / bounds[0] - record.t0) / record.dt) + fit.MARGIN
    lattice = _wavelet_samples(*wavelet, record.dt, -m_hi, record.n_samples - m_lo)
    return fit.Arrivals(record.data[component], lattice, record.t0, record.dt, m_lo)
