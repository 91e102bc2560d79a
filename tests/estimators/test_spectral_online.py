"""Algorithm 3 online (estimators.spectral_online): the sliding window against the batch features, a change of
the response, refusals, bad input. A network fitted on the synthetic features of test_spectral_ml."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from sklearn.exceptions import ConvergenceWarning
from test_spectral_ml import WELL, synthetic_dataset

from estimators.online import OnlineEstimator
from estimators.spectral_ml import FEATURE_SETS, SpectralModel, spectral_features
from estimators.spectral_online import SlidingSpectralEstimator

DT = 1e-3
WINDOW = 20.0


@pytest.fixture(scope="module")
def model() -> SpectralModel:
    X, y = synthetic_dataset(400, seed=0)
    grid = {
        "regressor__select__features": [FEATURE_SETS[-1]],
        "regressor__mlp__hidden_layer_sizes": [(20,)],
        "regressor__mlp__alpha": [1e-3],
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        return SpectralModel(WELL, WINDOW, param_grid=grid, cv=3).fit(X, y)


def stream(duration: float, change: float, admittances: tuple[float, float]) -> tuple[np.ndarray, ...]:
    """t, top force and top velocity: the synthetic drive's response, its admittance (m/(s N)) admittances[0]
    before ``change`` (s) and admittances[1] after; the phase -1.35 rad and the mean 0.02 m/s throughout."""
    t = DT * np.arange(round(duration / DT) + 1)
    admittance = np.where(t < change, *admittances)
    force = -855e3 + 4e3 * np.sin(2 * math.pi * t)
    return t, force, 0.02 + 4e3 * admittance * np.sin(2 * math.pi * t - 1.35)


def run(estimator: SlidingSpectralEstimator, force: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    estimator.reset()
    return np.array([estimator.update(f, v) for f, v in zip(force, velocity, strict=True)])


def test_estimates_are_the_networks_on_the_last_window(model):
    t, force, velocity = stream(30.0, 40.0, (1.2e-5, 1.2e-5))
    estimator = SlidingSpectralEstimator(model, DT, interval=2.0)
    estimates = run(estimator, force, velocity)
    n = estimator.window_samples_
    assert n == 20001 and np.isnan(estimates[: n - 1]).all()
    for last in (n - 1, n - 1 + 2000, n - 1 + 8000):  # the window full, then every 2 s
        window = slice(last - n + 1, last + 1)
        expected = model.predict(spectral_features(force[window], velocity[window], DT)[np.newaxis])[0]
        np.testing.assert_array_equal(estimates[last], expected)
        np.testing.assert_array_equal(estimates[last + 1 : last + 2000], np.tile(expected, (1999, 1)))  # held


def test_follows_a_change_within_a_window(model):
    """Admittance 1.3e-5 then 1.05e-5 m/(s N) at 25 s: mixed while the window straddles the change, then the
    estimate of a record of the new response alone."""
    t, force, velocity = stream(70.0, 25.0, (1.3e-5, 1.05e-5))
    estimates = run(SlidingSpectralEstimator(model, DT), force, velocity)[:, 0]
    old, new = (
        model.predict(spectral_features(*stream(WINDOW, 40.0, (a, a))[1:], DT)[np.newaxis])[0, 0]
        for a in (1.3e-5, 1.05e-5)
    )
    assert abs(old / new - 1.0) > 0.2  # the change is one the network sees
    before, after = t < 25.0, t >= 25.0 + WINDOW + DT
    np.testing.assert_allclose(estimates[before & (t >= WINDOW)], old, rtol=1e-6)
    np.testing.assert_allclose(estimates[after], new, rtol=1e-6)
    between = estimates[(t > 25.0) & ~after]
    assert np.all((between - old) * (between - new) <= 1e-9 * old * new)  # between the two


def test_a_refused_window_gives_nan_and_says_why(model):
    """The drive moves to 1.5 Hz at 25 s: windows holding it are outside the training domain."""
    t = DT * np.arange(50001)
    drive = np.where(t < 25.0, 1.0, 1.5)
    force = -855e3 + 4e3 * np.sin(2 * math.pi * drive * t)
    velocity = 0.02 + 4e3 * 1.2e-5 * np.sin(2 * math.pi * drive * t - 1.35)
    estimator = SlidingSpectralEstimator(model, DT, interval=5.0)
    estimates = run(estimator, force, velocity)
    assert np.isfinite(estimates[t < 25.0][-1]).all() and np.isnan(estimates[-1]).all()
    assert estimator.refusals_ >= 1 and "outside the training domain" in estimator.last_refusal_


def test_bad_settings(model):
    with pytest.raises(ValueError, match=r"window = 10\.0 is out of range: allowed >= 20 s"):
        SlidingSpectralEstimator(model, DT, window=10.0).reset()
    with pytest.raises(ValueError, match=r"interval = 0\.0001 is out of range: allowed >= dt"):
        SlidingSpectralEstimator(model, DT, interval=1e-4).reset()
    with pytest.raises(ValueError, match=r"SpectralModel.*call fit first"):
        SlidingSpectralEstimator(SpectralModel(WELL, 20.0), DT).reset()


def test_the_first_update_starts_the_stream_as_reset_does(model):
    """The online protocol (estimators.online): an estimator never reset starts its stream at the first update."""
    _, force, velocity = stream(WINDOW + 2.0, 100.0, (1.4e-5, 1.4e-5))
    fresh = SlidingSpectralEstimator(model, DT, interval=1.0)
    assert isinstance(fresh, OnlineEstimator)
    first = np.array([fresh.update(f, v) for f, v in zip(force, velocity, strict=True)])
    np.testing.assert_array_equal(run(SlidingSpectralEstimator(model, DT, interval=1.0), force, velocity), first)
    assert np.isfinite(first[-1]).all()
