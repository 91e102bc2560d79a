"""Algorithm 3, a neural network on spectral features of the top signals (paper section 5.2).

Signals: the top force w(t, 0) (N, positive in compression) and top velocity v(t, 0)
(m/s, positive downward), uniformly sampled. Spectrum (41): the DFT of the record
(numpy rfft) after removing its mean and applying a :data:`WINDOW` (4-term
Blackman-Harris: a departure from the plain DFT of (41) that keeps the free oscillations
of the string's modes out of the drive's bin), scaled so that a sine of amplitude A has
gain A whatever the record's length and sample rate; frequencies are physical (Hz).

Features (:data:`FEATURE_NAMES`), all of the drive's steady response, and so the same on a
record of any length and sample rate: the drive's frequency (the top force spectrum's
dominant peak, parabola-refined), the top velocity's complex amplitude at that frequency
(:func:`amplitude_at`: the windowed DFT evaluated there, free of scalloping) as its gain,
the top admittance V/W there (gain in m/(s N), phase in rad: free of the time origin too)
and the window-weighted mean top velocity (the rate of penetration: a steady state gives
v_s = (w0 + W_g + W_bha - w_f) / (a zeta eps/omega + D), so it carries eps and w_f).

The paper's second velocity peak is left out: in a simulation it is the free oscillation
of the first string mode that the run's start (or a change of rock) sets off, whose gain
depends on where that start lies in the record, not only on the rock, and which is noise once it has decayed; no
scaling of the spectrum makes such a gain mean the same on every record
(docs/decisions.md). The window's main lobe spans +-4 / T around the drive, so records
must be long enough for it to clear the first mode (0.72-0.80 Hz in the paper's case, a
1 Hz drive: T >= ~17 s); from there on the features do not depend on the record's length
or rate (tests/cosim/batch/test_network_training.py). No resampling is needed: the
features are read at physical frequencies in the signal's units, which the sample rate
does not change. Which features help is left to cross-validation: the default grid
searches over :data:`FEATURE_SETS` as well as network sizes, and
:attr:`SpectralModel.feature_set_scores_` reports the best cross-validated R^2 of each
set. The drive's frequency is not a network input: it is checked (below).

With torsion (section 7.2: "the torque spectrum" among the features), a record also gives
the top torque T(t, 0) (N m) and :data:`TORQUE_FEATURES`: the top torque's gain (m) and
phase (rad) against the top force at the drive, T/W read like the admittance, and its
window-weighted mean, normalised alike (free of the record's length and rate). A model
trained with them (``torque``; grid :data:`FEATURE_SETS` and :data:`TORQUE_FEATURE_SETS`)
records the features it reads (``record_features_``: :data:`TORSION_FEATURE_NAMES`) and
refuses a record without a top torque, as an axial model refuses one with it.

Targets: eps (Pa) and w_f (N), predicted together by an
``sklearn.neural_network.MLPRegressor`` (scaled inputs; targets ln eps and w_f, scaled, so
that eps's error counts relative) chosen by ``GridSearchCV``. A model is valid only for
the well it was trained for: :class:`SpectralModel` stores a fingerprint of the
:class:`~estimators.well.Well` and refuses any other. The fingerprint leaves out the bit's
friction weight w_f, which is a target (unknown), not part of the well's identity.

With the duration of its training records (``record_duration``), the model also reads
measurements directly: :meth:`SpectralModel.predict_measurements` takes t (s), w(t, 0)
(N), v(t, 0) (m/s) (and T(t, 0) (N m) with the torque) at any uniform sample rate, at least
``record_duration`` long, and
returns (eps (Pa), w_f (N)) of the whole record (one rock: for a record that crosses
formations, :class:`~estimators.spectral_online.SlidingSpectralEstimator`).

Training domain. A network answers anything, also far outside what it was trained on
(a record of another well read as this one's, orders of magnitude off). The model keeps the
range of each feature and of each target over its training runs and refuses
(``ValueError`` naming the feature) features, or predictions, that lie outside that range
widened by :data:`DOMAIN_MARGIN` of its span on each side, and a drive whose frequency
lies more than half a bin of the training records (1 / (2 record_duration)) outside the
training drives'.
"""

from __future__ import annotations

import dataclasses
import hashlib
import time
from functools import lru_cache
from pathlib import Path

import joblib
import numpy as np
from scipy.signal import find_peaks, get_window
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.compose import TransformedTargetRegressor
from sklearn.metrics import make_scorer, r2_score
from sklearn.model_selection import GridSearchCV, KFold
from sklearn.neural_network import MLPRegressor
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler

from estimators.checks import finite_array, positive, record_step, require, samples
from estimators.threads import dot, one_blas_thread
from estimators.well import Well

#: Candidate features of the network: the top admittance at the drive (gain, phase), the top velocity's gain
#: there and the rate of penetration.
NETWORK_FEATURES = ("velocity_gain", "admittance_gain", "admittance_phase", "mean_velocity")
#: Every feature of a record, in the order of :func:`spectral_features`: the drive's frequency (checked, not learned)
#: and the network's candidates.
FEATURE_NAMES = ("drive_frequency",) + NETWORK_FEATURES
#: The top torque's features of a torsional record (section 7.2, "the torque spectrum"): the top torque's gain
#: (m: N m per N) and phase (rad) against the top force at the drive's frequency, and its window-weighted mean (N m).
TORQUE_FEATURES = ("torque_gain", "torque_phase", "mean_torque")
#: Every feature of a torsional record, in the order of :func:`spectral_features` with a top torque: the axial
#: record's first (the same columns), then the torque's.
TORSION_FEATURE_NAMES = FEATURE_NAMES + TORQUE_FEATURES
#: Changed whenever what :func:`spectral_features` computes changes (training sets and models of another are refused).
FEATURES_VERSION = 4
#: Changed whenever the network's definition (:meth:`SpectralModel.fit`'s pipeline) or what a fitted model records
#: changes: a cache of fitted models (``cosim.batch.network_training.train_for_well``) refits instead of returning an
#: older definition.
NETWORK_VERSION = 4
#: The spectrum's window (scipy.signal.get_window name): 4-term Blackman-Harris, sidelobes below -92 dB.
WINDOW = "blackmanharris"
#: The drive's response alone (blind to w_f, which only shifts the steady state).
RESPONSE_FEATURES = ("admittance_gain", "admittance_phase")
#: Candidate feature sets of the default grid.
FEATURE_SETS = (
    RESPONSE_FEATURES,
    RESPONSE_FEATURES + ("mean_velocity",),
    ("velocity_gain", "admittance_phase", "mean_velocity"),
    NETWORK_FEATURES,
)
#: The candidate feature sets with the torque's features added (a torsional model's grid searches these and
#: :data:`FEATURE_SETS`).
TORQUE_FEATURE_SETS = tuple(features + TORQUE_FEATURES for features in FEATURE_SETS)
TARGETS = ("intrinsic_energy", "friction_weight")
#: Shortest record the spectrum accepts (the peak search needs a few bins).
MIN_SAMPLES = 64


@lru_cache(maxsize=8)
def _window(size: int) -> np.ndarray:
    """The :data:`WINDOW` of ``size`` samples (made once per size: a sliding estimator asks for the same often)."""
    window = get_window(WINDOW, size)
    window.flags.writeable = False
    return window


def amplitude_spectrum(signal: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz) and complex amplitudes (signal unit) of (41) for a record sampled every dt (s).

    Mean removed, :data:`WINDOW`, one-sided, scaled by the window's sum: a sine of amplitude A on a bin has
    |amplitude| = A, whatever the record's length and sample rate.
    """
    signal = samples(signal, "signal", MIN_SAMPLES)
    window = _window(signal.size)
    amplitudes = 2.0 * np.fft.rfft((signal - np.mean(signal)) * window) / np.sum(window)
    return np.fft.rfftfreq(signal.size, positive(dt, "dt")), amplitudes


def spectrum(signal: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz) and gains (signal unit, :func:`amplitude_spectrum`'s moduli) of (41)."""
    frequencies, amplitudes = amplitude_spectrum(signal, dt)
    return frequencies, np.abs(amplitudes)


def dominant_peaks(frequencies: np.ndarray, gains: np.ndarray, n_peaks: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Gains and frequencies (Hz) of the n_peaks largest local maxima, largest first, refined by a parabola
    through the log gains of each peak's three bins."""
    peaks, _ = find_peaks(gains)
    require(peaks.size >= n_peaks, "signal spectrum", f">= {n_peaks} peaks", peaks.size)
    peaks = peaks[np.argsort(gains[peaks])[::-1][:n_peaks]]
    left, centre, right = (np.log(gains[peaks + k]) for k in (-1, 0, 1))
    shift = 0.5 * (left - right) / (left - 2.0 * centre + right)
    bin_width = frequencies[1] - frequencies[0]
    return np.exp(centre - 0.25 * (left - right) * shift), frequencies[peaks] + shift * bin_width


def amplitude_at(signal: np.ndarray, dt: float, frequency: float) -> complex:
    """The complex amplitude (signal unit) of (41) at ``frequency`` (Hz, any, not only a bin's): the windowed DFT
    of :func:`amplitude_spectrum` evaluated there, so a sine of amplitude A at that frequency has |amplitude| = A
    with no scalloping."""
    signal = samples(signal, "signal", MIN_SAMPLES)
    window = _window(signal.size)
    phases = np.exp(-2j * np.pi * frequency * positive(dt, "dt") * np.arange(signal.size))
    return complex(2.0 * dot((signal - np.mean(signal)) * window, phases) / np.sum(window))


def spectral_features(
    top_force: np.ndarray, top_velocity: np.ndarray, dt: float, top_torque: np.ndarray | None = None
) -> np.ndarray:
    """The :data:`FEATURE_NAMES` of one record of w(t, 0) (N) and v(t, 0) (m/s) sampled every dt (s); with the
    top torque T(t, 0) (N m) of a torsional record, the :data:`TORSION_FEATURE_NAMES`.

    The drive is the top force spectrum's dominant peak; the signals' amplitudes are then read at its
    refined frequency (:func:`amplitude_at`); the means are weighted by the same window. The torque's gain and
    phase are those of T/W at the drive (a ratio, free of the time origin like the admittance)."""
    top_velocity = samples(top_velocity, "top_velocity", MIN_SAMPLES)
    others = {"top_force": top_force} if top_torque is None else {"top_force": top_force, "top_torque": top_torque}
    for name, signal in others.items():
        require(
            np.shape(signal) == top_velocity.shape,
            f"{name}.shape",
            f"{top_velocity.shape}, one sample per top velocity sample",
            np.shape(signal),
        )
    frequencies, force_gains = spectrum(top_force, dt)
    _, (drive_frequency,) = dominant_peaks(frequencies, force_gains, 1)
    force = amplitude_at(top_force, dt, drive_frequency)
    velocity = amplitude_at(top_velocity, dt, drive_frequency)
    admittance = velocity / force
    window = _window(top_velocity.size)
    features = [
        drive_frequency,
        abs(velocity),
        abs(admittance),
        np.angle(admittance),
        dot(window, top_velocity) / np.sum(window),
    ]
    if top_torque is not None:
        top_torque = samples(top_torque, "top_torque", MIN_SAMPLES)
        torque = amplitude_at(top_torque, dt, drive_frequency) / force
        features += [abs(torque), np.angle(torque), dot(window, top_torque) / np.sum(window)]
    return np.array(features)


class FeatureSelector(TransformerMixin, BaseEstimator):
    """Keeps the named columns of a :data:`FEATURE_NAMES` or :data:`TORSION_FEATURE_NAMES` matrix (a pipeline
    step, so CV can choose them)."""

    def __init__(self, features: tuple[str, ...] = NETWORK_FEATURES) -> None:
        self.features = features

    def fit(self, X: np.ndarray, y: np.ndarray | None = None) -> FeatureSelector:
        names = TORSION_FEATURE_NAMES[: np.shape(X)[1]]
        unknown = [f for f in self.features if f not in names[1:]]
        require(not unknown and len(self.features) > 0, "features", f"a non-empty subset of {names[1:]}", self.features)
        self.columns_ = [names.index(f) for f in self.features]
        return self

    def transform(self, X: np.ndarray) -> np.ndarray:
        return np.asarray(X)[:, self.columns_]


def well_fingerprint(well: Well) -> str:
    """SHA-256 of the well's description (its repr: every field, exact floats, but the bit's law, which
    :meth:`SpectralModel.check_well` requires linear) but w_f, a target."""
    anonymous = dataclasses.replace(well, bit=dataclasses.replace(well.bit, friction_weight=0.0))
    return hashlib.sha256(repr(anonymous).encode()).hexdigest()


#: Features and predictions may lie this fraction of their training span outside the training range.
DOMAIN_MARGIN = 0.25
#: Relative tolerance on a record's duration against the training records'.
DURATION_TOLERANCE = 1e-6


def _log_intrinsic_energy(y: np.ndarray) -> np.ndarray:
    """Targets (eps Pa, w_f N) -> (ln eps, w_f): the network fits eps's relative error, so that sand's few MPa
    weigh as much as granite's tens (fitted on eps itself, sand's errors hardly entered the loss)."""
    return np.column_stack((np.log(y[:, 0]), y[:, 1]))


def _exp_intrinsic_energy(z: np.ndarray) -> np.ndarray:
    return np.column_stack((np.exp(z[:, 0]), z[:, 1]))


def _target_r2(y_true: np.ndarray, y_pred: np.ndarray, column: int) -> float:
    return float(r2_score(np.asarray(y_true)[:, column], np.asarray(y_pred)[:, column]))


#: Cross-validation scores: "r2" (mean over the targets, the one that chooses) and R^2 per target.
SCORING = {"r2": "r2", **{target: make_scorer(_target_r2, column=i) for i, target in enumerate(TARGETS)}}


def feature_sets(torque: bool) -> list[tuple[str, ...]]:
    """The candidate feature sets of a grid: :data:`FEATURE_SETS`, and with the torque the
    :data:`TORQUE_FEATURE_SETS` too (CV tells whether the torque helps)."""
    return list(FEATURE_SETS + TORQUE_FEATURE_SETS) if torque else list(FEATURE_SETS)


def _default_grid(torque: bool) -> dict[str, list]:
    return {
        "regressor__select__features": feature_sets(torque),
        "regressor__mlp__hidden_layer_sizes": [(20,), (50,), (20, 20)],
        "regressor__mlp__alpha": [1e-4, 1e-2],
    }


def _check_domain(
    values: np.ndarray, training: np.ndarray, names: list[str], what: str, floor: np.ndarray | float = 0.0
) -> None:
    """ValueError naming the first value outside ``training`` ((low, high) per column) widened by the margin
    (:data:`DOMAIN_MARGIN` of the span, at least ``floor`` per column, the column's unit)."""
    low, high = training
    margin = np.maximum(DOMAIN_MARGIN * (high - low), floor)
    outside = np.argwhere((values < low - margin) | (values > high + margin))
    if outside.size:
        row, col = outside[0]
        raise ValueError(
            f"{what} {names[col]} = {values[row, col]:.6g} is outside the training domain "
            f"[{low[col]:.6g}, {high[col]:.6g}] (+- {margin[col]:.3g}): the record is "
            "unlike the training records (another well, input or sensor quality?)"
        )


class SpectralModel(BaseEstimator):
    """Algorithm 3 for one well: spectral features -> (eps (Pa), w_f (N)) by a cross-validated MLP.

    Parameters: the well it is trained for, record_duration (s: the training records'
    duration, the shortest record the model reads, and the frequency resolution
    1 / record_duration its drive check allows half of), param_grid (GridSearchCV grid
    over the pipeline ``TransformedTargetRegressor(Pipeline(select, scale, mlp))``; None
    for the default: feature sets x hidden layers x L2 penalty), torque (the records are
    torsional and X holds the :data:`TORSION_FEATURE_NAMES`; False: the axial
    :data:`FEATURE_NAMES`), cv folds, random_state,
    max_iter of the L-BFGS solver (the paper's "BFGS") and provenance (a free-form dict
    saved with the model: how the training set was made); n_jobs: parallel CV fits
    (GridSearchCV's).
    Learned: search_ (the fitted GridSearchCV), best_params_, features_ (the feature
    set chosen), cv_score_ (best mean R^2), cv_target_scores_ (its R^2 per target),
    iterations_ (L-BFGS iterations of the refitted network) and converged_ (it stopped before
    max_iter: on its tolerance, not on the budget), feature_set_scores_ (best mean R^2 per
    feature set), feature_set_target_scores_
    (per feature set, the R^2 per target of that best candidate), fit_time_ (s, search
    and refit), well_fingerprint_, features_version_ (:data:`FEATURES_VERSION` at fit),
    feature_range_ and target_range_ (the training domain), record_features_ (the record's
    features it reads: :data:`FEATURE_NAMES`, or :data:`TORSION_FEATURE_NAMES` with the torque).
    """

    def __init__(
        self,
        well: Well,
        record_duration: float,
        param_grid: dict | None = None,
        torque: bool = False,
        cv: int = 5,
        random_state: int = 0,
        max_iter: int = 2000,
        provenance: dict | None = None,
        n_jobs: int | None = None,
    ) -> None:
        self.well = well
        self.record_duration = record_duration
        self.param_grid = param_grid
        self.torque = torque
        self.cv = cv
        self.random_state = random_state
        self.max_iter = max_iter
        self.provenance = provenance
        self.n_jobs = n_jobs

    def fit(self, X: np.ndarray, y: np.ndarray) -> SpectralModel:
        """X: (n_runs, len(FEATURE_NAMES)) from :func:`spectral_features` (len(TORSION_FEATURE_NAMES) with the
        torque); y: (n_runs, 2) eps (Pa), w_f (N)."""
        positive(self.record_duration, "record_duration")
        self.record_features_ = TORSION_FEATURE_NAMES if self.torque else FEATURE_NAMES
        X, y = self._features(X), finite_array(np.asarray(y, dtype=float), "y")
        require(y.shape == (X.shape[0], len(TARGETS)), "y.shape", f"({X.shape[0]}, 2): {TARGETS}", y.shape)
        require(bool(np.all(y[:, 0] > 0.0)), "y[:, 0]", "intrinsic energies > 0 Pa", float(y[:, 0].min()))
        require(X.shape[0] >= 2 * self.cv, "X.shape[0]", f">= {2 * self.cv} runs (2 per CV fold)", X.shape[0])
        mlp = MLPRegressor(solver="lbfgs", max_iter=self.max_iter, random_state=self.random_state)
        pipeline = Pipeline([("select", FeatureSelector()), ("scale", StandardScaler()), ("mlp", mlp)])
        targets = Pipeline(
            [
                ("log_eps", FunctionTransformer(_log_intrinsic_energy, _exp_intrinsic_energy, check_inverse=False)),
                ("scale", StandardScaler()),
            ]
        )
        model = TransformedTargetRegressor(regressor=pipeline, transformer=targets)
        folds = KFold(self.cv, shuffle=True, random_state=self.random_state)
        grid = _default_grid(self.torque) if self.param_grid is None else self.param_grid
        began = time.perf_counter()
        with one_blas_thread():  # a small MLP's matrices are too small to share (estimators.threads)
            self.search_ = GridSearchCV(model, grid, cv=folds, scoring=SCORING, refit="r2", n_jobs=self.n_jobs).fit(
                X, y
            )
        self.fit_time_ = time.perf_counter() - began
        self.best_params_ = self.search_.best_params_
        best = self.search_.best_estimator_.regressor_.named_steps
        self.features_ = tuple(best["select"].features)
        self.iterations_ = int(best["mlp"].n_iter_)
        self.converged_ = self.iterations_ < self.max_iter
        self.cv_score_ = float(self.search_.best_score_)
        results = self.search_.cv_results_
        self.cv_target_scores_ = {t: float(results[f"mean_test_{t}"][self.search_.best_index_]) for t in TARGETS}
        features = results.get(
            "param_regressor__select__features", [FeatureSelector().features] * len(results["params"])
        )
        self.feature_set_scores_, self.feature_set_target_scores_ = {}, {}
        for i, feature_set in enumerate(features):
            key, score = tuple(feature_set), float(results["mean_test_r2"][i])
            if score > self.feature_set_scores_.get(key, -np.inf):
                self.feature_set_scores_[key] = score
                self.feature_set_target_scores_[key] = {t: float(results[f"mean_test_{t}"][i]) for t in TARGETS}
        self.well_fingerprint_ = well_fingerprint(self.well)
        self.features_version_ = FEATURES_VERSION
        self.feature_range_ = np.array([X.min(axis=0), X.max(axis=0)])
        self.target_range_ = np.array([y.min(axis=0), y.max(axis=0)])
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        """(n_runs, 2): eps (Pa) and w_f (N) for features measured on the model's ``well`` (records of another
        well: :meth:`check_well` first); ValueError for features or predictions outside the training domain
        (module docstring)."""
        self.check_fitted()
        X = self._features(X)
        names = self.record_features_
        used = [names.index(f) for f in ("drive_frequency", *self.features_)]
        floor = np.zeros(len(used))
        floor[0] = 0.5 / self.record_duration  # the drive within half a bin of the training records
        _check_domain(X[:, used], self.feature_range_[:, used], [names[i] for i in used], "feature", floor)
        y = self.search_.predict(X)
        _check_domain(y, self.target_range_, list(TARGETS), "prediction")
        return y

    def check_fitted(self) -> None:
        """ValueError unless the model is fitted, by this version of the features."""
        require(hasattr(self, "search_"), "SpectralModel", "a fitted model (call fit first)", "not fitted")
        require(
            getattr(self, "features_version_", None) == FEATURES_VERSION,
            "SpectralModel",
            f"a model of features version {FEATURES_VERSION}",
            "one trained by an older version: train it again",
        )

    def check_well(self, well: Well) -> None:
        """ValueError unless the model is fitted (by this version) and for ``well``: whether records of ``well``
        may be given to :meth:`predict`."""
        self.check_fitted()
        well.bit.require_linear_law("network")
        fingerprint = well_fingerprint(well)
        if fingerprint != self.well_fingerprint_:
            raise ValueError(
                f"well (fingerprint {fingerprint[:12]}) is not the well this model was trained for "
                f"(fingerprint {self.well_fingerprint_[:12]}): retrain on simulations of this well"
            )

    def predict_measurements(
        self, t: np.ndarray, top_force: np.ndarray, top_velocity: np.ndarray, top_torque: np.ndarray | None = None
    ) -> tuple[float, float]:
        """eps (Pa) and w_f (N) from one record: t (s, uniform, any sample rate), w(t, 0) (N), v(t, 0) (m/s),
        and for a model trained with the torque (``torque``) T(t, 0) (N m, required; refused by an axial model),
        measured on the model's ``well`` (records of another: :meth:`check_well` first), at least
        ``record_duration`` long (one rock: the features are the whole record's).
        """
        self.check_fitted()
        self.check_torque(top_torque is not None)
        dt = record_step(t)
        t = np.asarray(t, dtype=float)
        signals = {"top_force": top_force, "top_velocity": top_velocity, "top_torque": top_torque}
        for name, signal in signals.items():
            if signal is not None:
                require(
                    np.shape(signal) == t.shape, f"{name}.shape", f"{t.shape}, one sample per time", np.shape(signal)
                )
        duration = t[-1] - t[0]
        require(
            duration >= self.record_duration * (1.0 - DURATION_TOLERANCE),
            "record duration",
            f">= {self.record_duration:g} s (the training records' duration)",
            f"{duration:g} s",
        )
        features = spectral_features(
            samples(top_force, "top_force", MIN_SAMPLES),
            samples(top_velocity, "top_velocity", MIN_SAMPLES),
            dt,
            top_torque,
        )
        eps, friction_weight = self.predict(features[np.newaxis, :])[0]
        return float(eps), float(friction_weight)

    def check_torque(self, has_torque: bool) -> None:
        """ValueError unless a record with (``has_torque``) or without a top torque is what the model reads."""
        if has_torque != self.torque:
            wanted = (
                "a torsional record with its top torque: this model was trained with the torque's features "
                f"{', '.join(TORQUE_FEATURES)}"
                if self.torque
                else "an axial record without a top torque: this model was trained on the axial features only"
            )
            given = "a record with a top torque" if has_torque else "a record without a top torque"
            raise ValueError(f"top_torque: allowed {wanted}; got {given} (train a model on records like this one)")

    def save(self, path: str | Path) -> None:
        """Write the fitted model (with its well) to a joblib file."""
        joblib.dump(self, path)

    @staticmethod
    def load(path: str | Path) -> SpectralModel:
        """Read a model written by :meth:`save` (joblib: load only files you trust); ValueError naming the
        file for anything else."""
        try:
            model = joblib.load(path)
        except Exception as e:  # whatever unpickling a foreign or missing file raises
            raise ValueError(f"{path}: not a model written by train-ml ({type(e).__name__}: {e})") from None
        require(isinstance(model, SpectralModel), f"{path}", "a saved SpectralModel", type(model).__name__)
        return model

    def _features(self, X: np.ndarray) -> np.ndarray:
        X = finite_array(np.asarray(X, dtype=float), "X")
        names = self.record_features_
        require(X.ndim == 2 and X.shape[1] == len(names), "X.shape", f"(n_runs, {len(names)}): {names}", X.shape)
        return X
