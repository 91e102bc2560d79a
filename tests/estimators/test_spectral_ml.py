"""Algorithm 3 (spectral ML): feature extraction on known peaks, the CV pipeline on a known mapping, wells."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from figures import report
from sklearn.exceptions import ConvergenceWarning
from sklearn.metrics import r2_score

from estimators.spectral_ml import (
    FEATURE_NAMES,
    FEATURE_SETS,
    RESPONSE_FEATURES,
    TORSION_FEATURE_NAMES,
    SpectralModel,
    amplitude_at,
    dominant_peaks,
    spectral_features,
    spectrum,
)
from scenario_helpers import paper_well

DT = 1e-3
TIME = DT * np.arange(20000)
WELL = paper_well()
#: A top admittance at the drive (m/(s N)) and its phase (rad), of the order of the paper's case.
ADMITTANCE, PHASE = 1.2e-5, -1.3


def sines(mean: float, components: list[tuple[float, float]], noise: float, seed: int = 0) -> np.ndarray:
    """mean + sum A sin(2 pi f t + f) + white noise of std `noise`; components (A, f Hz)."""
    signal = mean + sum(a * np.sin(2 * math.pi * f * TIME + f) for a, f in components)
    return signal + noise * np.random.default_rng(seed).standard_normal(TIME.size)


def drive_record(duration: float, rate: float, drive: float = 1.0) -> tuple[np.ndarray, np.ndarray, float]:
    """A top force -855 kN + 4 kN sin(2 pi drive t) and the top velocity of a linear string: 0.02 m/s, the
    drive through ADMITTANCE, PHASE, and the first mode's free oscillation started with the record (0.77 Hz,
    10 mm/s decaying at 0.15 /s: what a simulation's start adds). Noise-free, sampled at ``rate`` Hz."""
    t = np.arange(round(duration * rate) + 1) / rate
    force = -855e3 + 4e3 * np.sin(2 * math.pi * drive * t)
    velocity = (
        0.02
        + 4e3 * ADMITTANCE * np.sin(2 * math.pi * drive * t + PHASE)
        + 0.01 * np.exp(-0.15 * t) * np.sin(2 * math.pi * 0.77 * t)
    )
    return force, velocity, 1.0 / rate


@pytest.mark.parametrize("f1, f2", [(0.75, 2.0), (0.77, 2.013), (0.726, 1.981)])
def test_dominant_peaks_of_known_sines(f1: float, f2: float) -> None:
    velocity = sines(0.02, [(0.0015, f2), (0.004, f1)], 1e-4)
    gains, frequencies = dominant_peaks(*spectrum(velocity, DT))
    np.testing.assert_allclose(frequencies, [f1, f2], atol=0.002)  # bin 0.05 Hz
    np.testing.assert_allclose(gains, [0.004, 0.0015], rtol=0.05)  # the window's scalloping, mostly corrected


@pytest.mark.parametrize("frequency", [1.0, 1.013, 0.7071])
def test_amplitude_at_any_frequency_has_no_scalloping(frequency: float) -> None:
    signal = 3.0 + 2.5 * np.cos(2 * math.pi * frequency * TIME + 0.4)
    amplitude = amplitude_at(signal, DT, frequency)
    assert abs(amplitude) == pytest.approx(2.5, rel=1e-6) and np.angle(amplitude) == pytest.approx(0.4, abs=1e-6)


def test_spectral_features_of_a_known_response() -> None:
    features = dict(zip(FEATURE_NAMES, spectral_features(*drive_record(20.0, 1000.0)), strict=True))
    assert features["drive_frequency"] == pytest.approx(1.0, abs=1e-4)
    assert features["admittance_gain"] == pytest.approx(ADMITTANCE, rel=1e-4)
    assert features["admittance_phase"] == pytest.approx(PHASE, abs=1e-4)
    assert features["velocity_gain"] == pytest.approx(4e3 * ADMITTANCE, rel=1e-4)
    assert features["mean_velocity"] == pytest.approx(0.02, rel=1e-4)


def test_features_are_the_same_bits_whatever_blas_threads_it_may_use() -> None:
    """OpenBLAS splits a long dot product between its threads, and the split changes its rounding: the features
    (dot products of 20001 terms here) take one thread, so a record gives the same features on every machine."""
    from threadpoolctl import ThreadpoolController

    controller = ThreadpoolController()
    if max((info["num_threads"] for info in controller.info() if info["user_api"] == "blas"), default=1) < 2:
        pytest.skip("one BLAS thread here: nothing to compare")
    force, velocity, dt = drive_record(20.0, 1000.0)
    torque = 1e4 + 0.3 * force
    with controller.limit(limits=1, user_api="blas"):
        one = spectral_features(force, velocity, dt, torque)
    with controller.limit(limits=2, user_api="blas"):
        two = spectral_features(force, velocity, dt, torque)
    np.testing.assert_array_equal(one, two)


@pytest.mark.parametrize("drive", [1.0, 1.013])
@pytest.mark.parametrize("duration, rate", [(30.0, 976.0), (60.0, 500.0), (25.0, 1234.0), (20.5, 1000.0)])
def test_features_do_not_depend_on_the_record(duration: float, rate: float, drive: float) -> None:
    """The same signals recorded for another length at another rate, the drive on a bin of the spectrum or
    between two: the features of the 20 s record at 1 kHz. The free oscillation leaks into the drive's bin
    through the window's sidelobes (below -92 dB: < 1e-4 of its amplitude, 10 mm/s against 48 mm/s). The
    drive's frequency, refined between bins, is checked against the training drive's to half a bin (0.025 Hz
    at 20 s): its estimate must be well inside that."""
    reference = spectral_features(*drive_record(20.0, 1000.0, drive))
    features = spectral_features(*drive_record(duration, rate, drive))
    assert features[0] == pytest.approx(drive, abs=1e-3) and reference[0] == pytest.approx(drive, abs=1e-3)
    np.testing.assert_allclose(features[1:], reference[1:], rtol=1e-4)


#: A top torque's gain against the top force at the drive (m: N m per N) and its phase (rad), and its mean (N m),
#: of the order of the paper's well turned at 10 rad/s.
TORQUE_GAIN, TORQUE_PHASE, MEAN_TORQUE = 6.5e-3, 2.3, 6600.0


def torque_record(duration: float, rate: float) -> tuple[np.ndarray, ...]:
    """:func:`drive_record` with a top torque: MEAN_TORQUE, the drive through TORQUE_GAIN, TORQUE_PHASE, and the
    first torsional mode's free oscillation started with the record (0.4 Hz, 500 N m decaying at 0.1 /s)."""
    force, velocity, dt = drive_record(duration, rate)
    t = dt * np.arange(force.size)
    torque = (
        MEAN_TORQUE
        + 4e3 * TORQUE_GAIN * np.sin(2 * math.pi * t + TORQUE_PHASE)
        + 500.0 * np.exp(-0.1 * t) * np.sin(2 * math.pi * 0.4 * t)
    )
    return force, velocity, dt, torque


def test_torque_features_of_a_known_response() -> None:
    force, velocity, dt, torque = torque_record(20.0, 1000.0)
    features = dict(zip(TORSION_FEATURE_NAMES, spectral_features(force, velocity, dt, torque), strict=True))
    assert features["torque_gain"] == pytest.approx(TORQUE_GAIN, rel=1e-4)
    assert features["torque_phase"] == pytest.approx(TORQUE_PHASE, abs=1e-4)
    assert features["mean_torque"] == pytest.approx(MEAN_TORQUE, rel=1e-4)
    np.testing.assert_array_equal(
        spectral_features(force, velocity, dt, torque)[: len(FEATURE_NAMES)], spectral_features(force, velocity, dt)
    )  # the axial features unchanged


@pytest.mark.parametrize("duration, rate", [(30.0, 976.0), (60.0, 500.0), (25.0, 1234.0)])
def test_torque_features_do_not_depend_on_the_record(duration: float, rate: float) -> None:
    reference = spectral_features(*torque_record(20.0, 1000.0))
    features = spectral_features(*torque_record(duration, rate))
    np.testing.assert_allclose(features[1:], reference[1:], rtol=1e-4)


def synthetic_dataset(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Features from a known smooth mapping of (eps, w_f), 1 % noise.

    The drive's response (admittance, velocity gain) depends on eps only; w_f shows only in the mean
    velocity (the steady-state formula with the paper's numbers), so the response alone cannot predict it.
    """
    rng = np.random.default_rng(seed)
    eps, wf = rng.uniform(10e6, 180e6, n), rng.uniform(50e3, 90e3, n)
    e = eps / 180e6
    load = -855e3 + float(WELL.gravity_load(WELL.length)[0]) + WELL.bha_weight() - wf
    mean_velocity = load / (WELL.bit.cutting_coefficient(1.0) * eps + float(WELL.damping_load_per_velocity(2000.0)[0]))
    admittance = 1.4e-5 / (1 + 0.5 * e)
    columns = [1.0 + 0.0 * e, 4e3 * admittance, admittance, -1.4 + 0.1 * np.sqrt(e), mean_velocity]
    X = np.column_stack(columns) * (1 + 0.01 * rng.standard_normal((n, len(columns))))
    X[:, 0] = 1.0 + 1e-4 * rng.standard_normal(n)  # the drive: its frequency, known to its estimate's error
    return X, np.column_stack((eps, wf))


@pytest.fixture(scope="module")
def model() -> SpectralModel:
    X, y = synthetic_dataset(400, seed=0)
    grid = {
        "regressor__select__features": list(FEATURE_SETS),
        "regressor__mlp__hidden_layer_sizes": [(20,)],
        "regressor__mlp__alpha": [1e-3],
    }
    with warnings.catch_warnings():  # judged by held-out R^2 below, not by L-BFGS's iteration budget
        warnings.simplefilter("ignore", ConvergenceWarning)
        return SpectralModel(WELL, 20.0, param_grid=grid, cv=3).fit(X, y)


def test_network_learns_a_known_mapping(model: SpectralModel) -> None:
    X, y = synthetic_dataset(200, seed=1)
    predicted = model.predict(X)
    r2 = r2_score(y, predicted, multioutput="raw_values")
    report(
        f"\nsynthetic held-out R^2: eps {r2[0]:.3f}, w_f {r2[1]:.3f}; CV by feature set:",
        {len(k): round(float(v), 3) for k, v in model.feature_set_scores_.items()},
    )
    assert r2[0] > 0.95 and r2[1] > 0.9


def test_records_whether_the_network_converged(model: SpectralModel) -> None:
    """The refitted network's L-BFGS iterations, and converged_ as L-BFGS itself judges it (scikit-learn warns
    when the budget runs out): on a learnable set the default budget of 2000 is enough (345 iterations measured
    with the grid's first point), none of the fits warns; a budget of 3 is spent before any tolerance is met."""
    X, y = synthetic_dataset(40, seed=7)
    grid = {key: [values[0]] for key, values in model.search_.param_grid.items()}

    def fit(max_iter: int) -> tuple[SpectralModel, bool]:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ConvergenceWarning)
            fitted = SpectralModel(WELL, 20.0, param_grid=grid, cv=2, max_iter=max_iter).fit(X, y)
        return fitted, any(issubclass(w.category, ConvergenceWarning) for w in caught)

    enough, warned = fit(2000)
    assert enough.converged_ and 1 <= enough.iterations_ < enough.max_iter and not warned
    starved, warned = fit(3)
    assert starved.iterations_ == 3 and not starved.converged_ and warned


def test_cross_validation_prefers_features_that_carry_w_f(model: SpectralModel) -> None:
    assert "mean_velocity" in model.best_params_["regressor__select__features"]
    assert model.feature_set_scores_[RESPONSE_FEATURES] < model.cv_score_ - 0.1


def test_refuses_another_well(model: SpectralModel) -> None:
    X, _ = synthetic_dataset(5, seed=2)
    other = dataclasses.replace(WELL, mud_density=1300.0)
    with pytest.raises(ValueError, match=r"well \(fingerprint .*\) is not the well this model was trained for"):
        model.check_well(other)


def test_save_and_load(model: SpectralModel, tmp_path) -> None:
    X, _ = synthetic_dataset(5, seed=3)
    path = tmp_path / "model.joblib"
    model.save(path)
    np.testing.assert_array_equal(SpectralModel.load(path).predict(X), model.predict(X))


# ----------------------------------------------------------------------------- bad input


def test_refuses_features_outside_the_training_domain(model: SpectralModel) -> None:
    X, _ = synthetic_dataset(5, seed=5)
    far = X.copy()
    far[2, FEATURE_NAMES.index("admittance_phase")] = 0.0
    with pytest.raises(ValueError, match=r"feature admittance_phase = 0 is outside the training domain"):
        model.predict(far)
    other_drive = X.copy()
    other_drive[:, 0] = 1.03  # more than half a bin (0.025 Hz) of the 20 s training records away
    with pytest.raises(ValueError, match=r"feature drive_frequency = 1\.03 is outside the training domain"):
        model.predict(other_drive)
    within = X.copy()
    within[:, 0] = 1.02
    assert np.all(np.isfinite(model.predict(within)))


def test_unfitted_model() -> None:
    with pytest.raises(ValueError, match=r"SpectralModel.*call fit first"):
        SpectralModel(WELL, 20.0).predict(np.zeros((1, len(FEATURE_NAMES))))


def test_model_of_older_features(model: SpectralModel) -> None:
    import copy

    old = copy.copy(model)
    del old.features_version_
    with pytest.raises(ValueError, match=r"SpectralModel.*one trained by an older version: train it again"):
        old.predict(synthetic_dataset(2, seed=6)[0])


def test_wrong_feature_width(model: SpectralModel) -> None:
    with pytest.raises(ValueError, match=r"X\.shape.*\(n_runs, 5\)"):
        model.predict(np.zeros((3, 4)))


def test_short_or_nan_signal() -> None:
    with pytest.raises(ValueError, match=r"len\(signal\).*>= 64 samples"):
        spectrum(np.ones(10), DT)
    signal = sines(0.0, [(1.0, 1.0)], 0.1)
    signal[42] = np.nan
    with pytest.raises(ValueError, match=r"signal\[42\] = nan"):
        spectrum(signal, DT)


def test_unknown_feature_name() -> None:
    X, y = synthetic_dataset(20, seed=4)
    with pytest.raises(ValueError, match=r"features.*subset"):
        SpectralModel(WELL, 20.0, param_grid={"regressor__select__features": [("rop",)]}, cv=2).fit(X, y)
