"""Algorithm 3 with the top torque's features: plumbing, refusal, and the SNR 5 figures.

The reduced tests train on a small torsional sweep (the paper's well twisting, top drive at 10 rad/s, 20 s
records at 200 cells, SNR 5) and check what the torque adds: its features in the training set and the
model, a torsional model refusing an axial record and an axial model a torsional one. The slow study
(docs/decisions.md, "Torque features") trains the network with and without the torque's
features on the same runs and reads the three rocks at SNR 5.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from figures import report
from sklearn.exceptions import ConvergenceWarning

from cosim.batch.executor import Executor
from cosim.batch.network_training import FRICTION, cache_key, default_ranges, fit_model, grid_for, training_set
from cosim.engine.sensor import Sensor
from cosim.run.simulation import simulate
from cosim.scenarios.loader import paper_rocks
from estimators.spectral_ml import (
    FEATURE_NAMES,
    FEATURE_SETS,
    TORQUE_FEATURE_SETS,
    TORQUE_FEATURES,
    TORSION_FEATURE_NAMES,
    spectral_features,
)
from estimators.spectral_online import SlidingSpectralEstimator
from fmu_models.build import cache_root
from scenario_helpers import small_scenario

#: The paper's well twisting, turned by the top drive at 10 rad/s (side friction off: docs/decisions.md).
TORSION = {"torsion": {"enabled": True}, "top_drive": {"speed": 10.0}}


def torsion_scenario(duration: float, cells: int, overrides: dict | None = None):
    return small_scenario(duration, cells, {**TORSION, **(overrides or {})})


@pytest.fixture(autouse=True)
def _quiet_lbfgs():
    with warnings.catch_warnings():  # judged by the estimates, not by L-BFGS's iteration budget
        warnings.simplefilter("ignore", ConvergenceWarning)
        yield


SMALL = torsion_scenario(20.0, 200)


@pytest.fixture(scope="module")
def small_set(tmp_path_factory, fmu_path):
    return training_set(SMALL, 40, tmp_path_factory.mktemp("ml-torque") / "train", seed=0, executor=Executor(2))


@pytest.fixture(scope="module")
def models(small_set):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        torque = fit_model(SMALL, small_set, param_grid=grid_for("quick", True), cv=3)
        axial = fit_model(SMALL, small_set.axial(), param_grid=grid_for("quick", False), cv=3)
    return torque, axial


def test_a_torsional_sweep_has_the_torque_features(small_set) -> None:
    assert small_set.torque and small_set.features.shape == (small_set.runs, len(TORSION_FEATURE_NAMES))
    assert small_set.axial().features.shape[1] == len(FEATURE_NAMES) and not small_set.axial().torque
    torque = small_set.noise_free_features[:, len(FEATURE_NAMES) :]
    mean_torque = torque[:, TORQUE_FEATURES.index("mean_torque")]
    assert np.all(mean_torque > 0.0)  # the top drive turns the string against the bit and the damping
    assert not np.array_equal(small_set.features, small_set.noise_free_features)  # the torque measured too
    gain = torque[:, TORQUE_FEATURES.index("torque_gain")]
    eps = small_set.targets[:, 0]
    assert np.corrcoef(np.log(eps), np.log(gain))[0, 1] ** 2 > 0.5  # the drive's torque response carries eps


def test_models_record_their_features(models) -> None:
    torque, axial = models
    assert torque.torque and torque.record_features_ == TORSION_FEATURE_NAMES
    assert set(torque.feature_set_scores_) >= set(TORQUE_FEATURE_SETS)  # the torque's sets were searched
    assert not axial.torque and axial.record_features_ == FEATURE_NAMES
    assert not set(TORQUE_FEATURES) & set(axial.features_)


@pytest.fixture(scope="module")
def record(fmu_path):
    """One torsional run of sandstone (57 MPa), the training's noise, its bit's w_f inside the training range
    (the scenario's own w_f is at 97 % of that range, default_ranges: at its edge a 40-run network's w_f may
    leave the domain, which the domain check refuses; the plumbing wants a record the models must read)."""
    low, high = default_ranges(SMALL).friction_weight
    return simulate(SMALL.with_overrides({FRICTION: 0.5 * (low + high)}), progress=False)


def test_each_model_reads_its_own_records_and_refuses_the_other(models, record) -> None:
    torque, axial = models
    m, t = record.measured, record.signals["t"]
    eps, _ = torque.predict_measurements(t, m["top_force"], m["top_velocity"], top_torque=record.signals["top_torque"])
    assert 57e6 / 2 < eps < 57e6 * 2  # 40 runs and the quick grid: plumbing, not accuracy (the slow study)
    axial.predict_measurements(t, m["top_force"], m["top_velocity"])
    with pytest.raises(ValueError, match="top_torque: allowed a torsional record"):
        torque.predict_measurements(t, m["top_force"], m["top_velocity"])
    with pytest.raises(ValueError, match="top_torque: allowed an axial record"):
        axial.predict_measurements(t, m["top_force"], m["top_velocity"], top_torque=record.signals["top_torque"])
    axial_features = spectral_features(m["top_force"], m["top_velocity"], t[1] - t[0])[np.newaxis]
    with pytest.raises(ValueError, match="X.shape"):
        torque.predict(axial_features)


def test_torque_features_are_in_the_domain_check(models, record) -> None:
    torque, _ = models
    used = [f for f in torque.features_ if f in TORQUE_FEATURES]
    if not used:
        pytest.skip(f"CV chose no torque feature on 40 runs: {torque.features_}")
    m, t = record.measured, record.signals["t"]
    doubled = 2.0 * record.signals["top_torque"]  # another string's torque: every torque feature twice its own
    with pytest.raises(ValueError, match="outside the training domain"):
        torque.predict_measurements(t, m["top_force"], m["top_velocity"], top_torque=doubled)


def test_online_with_the_torque_is_the_models_estimate_of_each_window(models, record) -> None:
    torque, axial = models
    m, t, top_torque = record.measured, record.signals["t"], record.signals["top_torque"]
    dt = t[1] - t[0]
    estimator = SlidingSpectralEstimator(torque, dt, interval=1.0).reset()
    for k in range(t.size):
        estimate = estimator.update(m["top_force"][k], m["top_velocity"][k], top_torque[k])
    window = slice(t.size - estimator.window_samples_, t.size)
    expected = torque.predict(
        spectral_features(m["top_force"][window], m["top_velocity"][window], dt, top_torque[window])[np.newaxis]
    )[0]
    np.testing.assert_allclose(estimate, expected, rtol=1e-12)
    with pytest.raises(ValueError, match="top_torque: allowed a torsional record"):
        estimator.update(m["top_force"][0], m["top_velocity"][0])
    with pytest.raises(ValueError, match="top_torque: allowed an axial record"):
        SlidingSpectralEstimator(axial, dt).reset().update(0.0, 0.0, 0.0)


def test_network_block_with_the_torque_streams_the_estimators_values(models, fmu_path, tmp_path) -> None:
    """``[estimators.network]`` with a torsional model: the block takes the FMU's top torque (the sensors measure
    the axial signals only) and streams the sliding estimator's values on the same record."""
    path = tmp_path / "torque.joblib"
    models[0].save(path)
    scenario = torsion_scenario(22.0, 200, {"estimators": {"network": {"model": str(path), "interval": 0.5}}})
    result = simulate(scenario, fmu_path)
    estimator = SlidingSpectralEstimator(models[0], SMALL.step, interval=0.5).reset()
    offline = np.array(
        [
            estimator.update(*sample)
            for sample in zip(
                result.measured["top_force"], result.measured["top_velocity"], result.signals["top_torque"], strict=True
            )
        ]
    )
    np.testing.assert_array_equal(result.streamed["network_intrinsic_energy_estimate"], offline[:, 0])
    assert np.isfinite(offline[-1, 0])


# The slow studies: the standard grid, the three rocks at SNR 5, 30 draws; 400 runs of 20 s at 500 cells
# without side friction, 300 at 200 cells with the paper's (a run with friction costs many times more).
STUDY_DRAWS, SNR = 30, 5.0
PAPER_FRICTION = {"friction": {"static": 0.45, "kinetic": 0.28, "velocity": 0.25}}
STUDIES = {
    "no side friction": (torsion_scenario(20.0, 500), 400),
    "side friction": (torsion_scenario(20.0, 200, PAPER_FRICTION), 300),
}


def noisy_records(scenario, rock: str, draws: int) -> tuple[np.ndarray, list[tuple[np.ndarray, ...]]]:
    """One noise-free torsional run of ``rock`` (w_f the scenario's) and ``draws`` measurements of its top
    force, velocity and torque, white noise at SNR 5 on each (eq. 42), seeds [draw, signal]."""
    result = simulate(scenario.with_overrides({"rock": {"name": rock}}), progress=False)
    t = result.signals["t"]
    clean = (result.sampled["top_force"], result.sampled["top_velocity"], result.signals["top_torque"])
    return t, [
        tuple(Sensor(snr=SNR, rate=1.0 / (t[1] - t[0]), seed=(k, i)).measure(t, x)[1] for i, x in enumerate(clean))
        for k in range(draws)
    ]


#: The torque's dynamic features only (no mean torque): how much of the gain is the drive's torque response.
DYNAMIC_TORQUE_SETS = [features + ("torque_gain", "torque_phase") for features in FEATURE_SETS]


def fit_on_sets(scenario, data, sets: list[tuple[str, ...]]):
    return fit_model(
        scenario, data, param_grid={**grid_for("standard", data.torque), "regressor__select__features": sets}, n_jobs=2
    )


@pytest.mark.slow
@pytest.mark.parametrize("study", list(STUDIES))
def test_torque_features_at_snr_5(study, fmu_path) -> None:
    """The sweep is the one ``train_for_well`` would run for this scenario (its cache entry: a second run
    resumes it); three networks on its runs, the same noise draws for all."""
    scenario, runs = STUDIES[study]
    ranges = default_ranges(scenario)
    sweep_dir = cache_root() / "spectral-ml" / cache_key(scenario, runs, 0, ranges, False, "standard") / "training"
    data = training_set(scenario, runs, sweep_dir, seed=0, ranges=ranges, executor=Executor(2))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        with_torque = fit_on_sets(scenario, data, list(TORQUE_FEATURE_SETS))
        dynamic = fit_on_sets(scenario, data, DYNAMIC_TORQUE_SETS)
        axial = fit_on_sets(scenario, data.axial(), list(FEATURE_SETS))
    report(
        f"\n{data.runs} runs ({data.failed} failed, {data.lifting_off} lifting off), {data.resumed} resumed, "
        f"sweep {data.wall_time:.0f} s"
    )
    networks = (("with torque", with_torque), ("torque gain, phase only", dynamic), ("axial only", axial))
    for name, model in networks:
        report(f"{name}: features {model.features_}, CV R^2 {model.cv_target_scores_}")
    rocks = paper_rocks()
    spread = {}
    for rock in ("sand", "sandstone", "granite"):
        truth = rocks[rock].intrinsic_energy
        t, draws = noisy_records(scenario, rock, STUDY_DRAWS)
        for name, model in networks:
            values = np.array(
                [
                    model.predict_measurements(t, force, velocity, top_torque=torque if model.torque else None)[0]
                    for force, velocity, torque in draws
                ]
            )
            spread[rock, name] = values.mean() / truth - 1.0, values.std()
            report(
                f"{rock} ({truth / 1e6:g} MPa), {name}: {values.mean() / 1e6:.2f} +- {values.std() / 1e6:.2f} MPa "
                f"({100 * (values.mean() / truth - 1):+.1f} %)"
            )
    for rock in ("sand", "sandstone", "granite"):
        bias, std = spread[rock, "with torque"]
        assert abs(bias) < 0.05  # Algorithm 3's target (issue 12): within 5 % of the truth
        assert std < spread[rock, "axial only"][1]  # the torque's information on eps narrows the spread
