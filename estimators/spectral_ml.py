"""Algorithm 3, a neural network on spectral features of the top signals (paper section 5.2).

Signals: the top force w(t, 0) (N, positive in compression) and top velocity v(t, 0)
(m/s, positive downward), uniformly sampled. Spectrum (41): the DFT of the record
(numpy rfft) after removing its mean and applying a Hann window, a departure from the
plain DFT of (41) that keeps the sidelobes of the main peak from passing for a second
peak. Gains are one-sided amplitudes in the signal's unit (a sine of amplitude A has
gain A), and each peak's frequency and gain are refined by a parabola through the log
gains of its three bins.

Features (:data:`FEATURE_NAMES`): the two dominant peaks' gains and frequencies of the
top-velocity spectrum (the paper's four, :data:`PAPER_FEATURES`), the same for the top
force, and the mean top velocity (the rate of penetration: a steady state gives
v_s = (w0 + W_g + W_bha - w_f) / (a zeta eps/omega + D), so it carries eps and w_f
strongly). Which of these help is left to cross-validation: the default grid searches
over feature sets as well as network sizes, and :attr:`SpectralModel.feature_set_scores_`
reports the best cross-validated R^2 of each set.

Targets: eps (Pa) and w_f (N), predicted together by an
``sklearn.neural_network.MLPRegressor`` (scaled inputs and targets) chosen by
``GridSearchCV``. A model is valid only for the well it was trained for:
:class:`SpectralModel` stores a fingerprint of the :class:`~estimators.well.Well` and
refuses any other.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import joblib
import numpy as np
from scipy.signal import find_peaks, get_window
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.compose import TransformedTargetRegressor
from sklearn.model_selection import GridSearchCV, KFold
from sklearn.neural_network import MLPRegressor
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler

from estimators._input_checks import finite_array, positive, require, samples
from estimators.well import Well

PAPER_FEATURES = ("velocity_gain_1", "velocity_frequency_1", "velocity_gain_2", "velocity_frequency_2")
FORCE_FEATURES = ("force_gain_1", "force_frequency_1", "force_gain_2", "force_frequency_2")
FEATURE_NAMES = PAPER_FEATURES + FORCE_FEATURES + ("mean_velocity",)
#: Candidate feature sets of the default grid.
FEATURE_SETS = (PAPER_FEATURES, PAPER_FEATURES + ("mean_velocity",), FEATURE_NAMES)
TARGETS = ("intrinsic_energy", "friction_weight")
#: Shortest record the spectrum accepts (the peak search needs a few bins).
MIN_SAMPLES = 64


def spectrum(signal: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz) and gains (signal unit) of (41) for a record sampled every dt (s).

    Mean removed, Hann window, one-sided: a sine of amplitude A on a bin has gain A.
    """
    signal = samples(signal, "signal", MIN_SAMPLES)
    window = get_window("hann", signal.size)
    gains = 2.0 * np.abs(np.fft.rfft((signal - np.mean(signal)) * window)) / np.sum(window)
    return np.fft.rfftfreq(signal.size, positive(dt, "dt")), gains


def dominant_peaks(frequencies: np.ndarray, gains: np.ndarray, n_peaks: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Gains and frequencies (Hz) of the n_peaks largest local maxima, largest first, parabola-refined."""
    peaks, _ = find_peaks(gains)
    require(peaks.size >= n_peaks, "signal spectrum", f">= {n_peaks} peaks", peaks.size)
    peaks = peaks[np.argsort(gains[peaks])[::-1][:n_peaks]]
    left, centre, right = (np.log(gains[peaks + k]) for k in (-1, 0, 1))
    shift = 0.5 * (left - right) / (left - 2.0 * centre + right)
    bin_width = frequencies[1] - frequencies[0]
    return np.exp(centre - 0.25 * (left - right) * shift), frequencies[peaks] + shift * bin_width


def spectral_features(top_force: np.ndarray, top_velocity: np.ndarray, dt: float) -> np.ndarray:
    """The :data:`FEATURE_NAMES` of one record of w(t, 0) (N) and v(t, 0) (m/s) sampled every dt (s)."""
    velocity_gains, velocity_frequencies = dominant_peaks(*spectrum(top_velocity, dt))
    force_gains, force_frequencies = dominant_peaks(*spectrum(top_force, dt))
    return np.concatenate((np.column_stack((velocity_gains, velocity_frequencies)).ravel(),
                           np.column_stack((force_gains, force_frequencies)).ravel(), [np.mean(top_velocity)]))


class FeatureSelector(TransformerMixin, BaseEstimator):
    """Keeps the named columns of a :data:`FEATURE_NAMES` matrix (a pipeline step, so CV can choose them)."""

    def __init__(self, features: tuple[str, ...] = PAPER_FEATURES) -> None:
        self.features = features

    def fit(self, X: np.ndarray, y: np.ndarray | None = None) -> FeatureSelector:
        unknown = [f for f in self.features if f not in FEATURE_NAMES]
        require(not unknown and len(self.features) > 0, "features", f"a non-empty subset of {FEATURE_NAMES}",
                self.features)
        self.columns_ = [FEATURE_NAMES.index(f) for f in self.features]
        return self

    def transform(self, X: np.ndarray) -> np.ndarray:
        return np.asarray(X)[:, self.columns_]


def well_fingerprint(well: Well) -> str:
    """SHA-256 of the well's full description (its repr: every field, exact floats)."""
    return hashlib.sha256(repr(well).encode()).hexdigest()


def _default_grid() -> dict[str, list]:
    return {"regressor__select__features": list(FEATURE_SETS),
            "regressor__mlp__hidden_layer_sizes": [(20,), (50,), (20, 20)],
            "regressor__mlp__alpha": [1e-4, 1e-2]}


class SpectralModel:
    """Algorithm 3 for one well: spectral features -> (eps (Pa), w_f (N)) by a cross-validated MLP.

    Parameters: the well it is trained for, param_grid (GridSearchCV grid over the
    pipeline ``TransformedTargetRegressor(Pipeline(select, scale, mlp))``; None for
    the default: feature sets x hidden layers x L2 penalty), cv folds, random_state,
    and max_iter of the L-BFGS solver (the paper's "BFGS").
    Learned: search_ (the fitted GridSearchCV), best_params_, cv_score_ (best mean R^2),
    feature_set_scores_ (best mean R^2 per feature set), well_fingerprint_.
    """

    def __init__(self, well: Well, param_grid: dict | None = None, cv: int = 5, random_state: int = 0,
                 max_iter: int = 2000) -> None:
        self.well = well
        self.param_grid = param_grid
        self.cv = cv
        self.random_state = random_state
        self.max_iter = max_iter

    def fit(self, X: np.ndarray, y: np.ndarray) -> SpectralModel:
        """X: (n_runs, len(FEATURE_NAMES)) from :func:`spectral_features`; y: (n_runs, 2) eps (Pa), w_f (N)."""
        X, y = self._features(X), finite_array(np.asarray(y, dtype=float), "y")
        require(y.shape == (X.shape[0], len(TARGETS)), "y.shape", f"({X.shape[0]}, 2): {TARGETS}", y.shape)
        require(X.shape[0] >= 2 * self.cv, "X.shape[0]", f">= {2 * self.cv} runs (2 per CV fold)", X.shape[0])
        mlp = MLPRegressor(solver="lbfgs", max_iter=self.max_iter, random_state=self.random_state)
        pipeline = Pipeline([("select", FeatureSelector()), ("scale", StandardScaler()), ("mlp", mlp)])
        model = TransformedTargetRegressor(regressor=pipeline, transformer=StandardScaler())
        folds = KFold(self.cv, shuffle=True, random_state=self.random_state)
        grid = _default_grid() if self.param_grid is None else self.param_grid
        self.search_ = GridSearchCV(model, grid, cv=folds, scoring="r2").fit(X, y)
        self.best_params_ = self.search_.best_params_
        self.cv_score_ = float(self.search_.best_score_)
        results = self.search_.cv_results_
        features = results.get("param_regressor__select__features", [PAPER_FEATURES] * len(results["params"]))
        self.feature_set_scores_ = {}
        for feature_set, score in zip(features, results["mean_test_score"], strict=True):
            key = tuple(feature_set)
            self.feature_set_scores_[key] = max(score, self.feature_set_scores_.get(key, -np.inf))
        self.well_fingerprint_ = well_fingerprint(self.well)
        return self

    def predict(self, X: np.ndarray, well: Well) -> np.ndarray:
        """(n_runs, 2): eps (Pa) and w_f (N) for features measured on `well`, which must be the training well."""
        require(hasattr(self, "search_"), "SpectralModel", "a fitted model (call fit first)", "not fitted")
        fingerprint = well_fingerprint(well)
        if fingerprint != self.well_fingerprint_:
            raise ValueError(f"well (fingerprint {fingerprint[:12]}) is not the well this model was trained for "
                             f"(fingerprint {self.well_fingerprint_[:12]}): retrain on simulations of this well")
        return self.search_.predict(self._features(X))

    def save(self, path: str | Path) -> None:
        """Write the fitted model (with its well) to a joblib file."""
        joblib.dump(self, path)

    @staticmethod
    def load(path: str | Path) -> SpectralModel:
        """Read a model written by :meth:`save` (joblib: load only files you trust)."""
        model = joblib.load(path)
        require(isinstance(model, SpectralModel), f"{path}", "a saved SpectralModel", type(model).__name__)
        return model

    @staticmethod
    def _features(X: np.ndarray) -> np.ndarray:
        X = finite_array(np.asarray(X, dtype=float), "X")
        require(X.ndim == 2 and X.shape[1] == len(FEATURE_NAMES), "X.shape",
                f"(n_runs, {len(FEATURE_NAMES)}): {FEATURE_NAMES}", X.shape)
        return X
