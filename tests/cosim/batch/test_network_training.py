"""Algorithm 3 on simulator data: the training sweep, held-out accuracy, the cache, the well check, bad input.

Short runs to stay fast: 20 s records at 200 cells (the default scenario's well,
input and SNR 5 sensors), 120 training runs and 30 held-out runs (another plan
seed, so other parameters and other sensor seeds), the "quick" grid, 3 folds.
Measured on this plan: held-out R^2 0.997 (eps) and 0.94 (w_f), the online block's
granite 179 MPa (150 and 50 runs: 0.997, 0.96, 181 MPa).
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
from figures import report
from sklearn.exceptions import ConvergenceWarning
from sklearn.metrics import r2_score

from cosim.batch.executor import Executor
from cosim.batch.network_training import (
    GRIDS,
    Training,
    TrainingRanges,
    check_ranges,
    default_ranges,
    fit_model,
    save_training,
    train_for_well,
    training_set,
    training_sweep,
)
from cosim.run.simulation import simulate
from estimators.spectral_ml import FEATURE_NAMES, RESPONSE_FEATURES, SpectralModel, spectral_features
from scenario_helpers import small_scenario

SCENARIO = small_scenario(duration=20.0, cells=200)
#: Runs of the training sweep and of the held-out one (module docstring).
TRAINING_RUNS, HELD_OUT_RUNS = 120, 30


@pytest.fixture(autouse=True)
def _quiet_lbfgs():
    with warnings.catch_warnings():  # judged by held-out R^2, not by L-BFGS's iteration budget
        warnings.simplefilter("ignore", ConvergenceWarning)
        yield


@pytest.fixture(scope="module")
def sets(tmp_path_factory, fmu_path):
    tmp = tmp_path_factory.mktemp("ml")
    train = training_set(SCENARIO, TRAINING_RUNS, tmp / "train", seed=0, executor=Executor(2))
    held_out = training_set(SCENARIO, HELD_OUT_RUNS, tmp / "held-out", seed=1, executor=Executor(2))
    return train, held_out


@pytest.fixture(scope="module")
def model(sets) -> SpectralModel:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        return fit_model(SCENARIO, sets[0], param_grid=GRIDS["quick"], cv=3)


def test_training_sweep_keeps_the_bit_drilling(sets):
    train, _ = sets
    assert (train.runs, train.failed, train.lifting_off) == (TRAINING_RUNS, 0, 0)
    eps, wf = train.targets.T
    low, high = default_ranges(SCENARIO).intrinsic_energy
    assert low <= eps.min() < 6e6 and 200e6 < eps.max() <= high  # log-uniform: sand to granite covered
    assert not np.array_equal(train.features, train.noise_free_features)  # a noise draw per run


def test_network_generalizes_to_held_out_runs(sets, model):
    _, held_out = sets
    r2 = r2_score(held_out.targets, model.predict(held_out.features), multioutput="raw_values")
    report(
        f"\nheld-out R^2 (20 s, 200 cells, SNR 5): eps {r2[0]:.4f}, w_f {r2[1]:.4f}; "
        f"features {model.features_}; CV {model.cv_target_scores_}"
    )
    assert r2[0] >= 0.95 and r2[1] >= 0.8


def test_cross_validation_needs_the_rate_of_penetration_for_w_f(model):
    """The fluctuation does not depend on w_f (a linear model; w_f only shifts the steady state)."""
    assert model.feature_set_target_scores_[RESPONSE_FEATURES]["friction_weight"] < 0.2
    assert "mean_velocity" in model.features_


def test_predict_measurements_of_one_run(model):
    scenario = SCENARIO.with_overrides({"rock.intrinsic_energy": 57e6, "sensors.seed": 123456})
    m = simulate(scenario, progress=False).measurements()
    eps, wf = model.predict_measurements(m["t"], m["top_force"], m["top_velocity"])
    assert eps == pytest.approx(57e6, rel=0.15) and wf == pytest.approx(71280.0, rel=0.1)


def test_refuses_another_well_but_not_another_friction_weight(model, fmu_path):
    result = simulate(SCENARIO, fmu_path)
    signals = result.signals["t"], result.measured["top_force"], result.measured["top_velocity"]
    other = SCENARIO.with_overrides({"string.mud_density": 1300.0}).well
    with pytest.raises(ValueError, match=r"not the well this model was trained for"):
        model.check_well(other)
    same = SCENARIO.with_overrides({"bit.friction_weight": 50e3}).well
    model.check_well(same)
    eps, _ = model.predict_measurements(*signals)
    assert eps == pytest.approx(SCENARIO.intrinsic_energy, rel=0.2)


def test_refuses_a_record_of_another_well_read_as_this_one(model):
    """A drill pipe 10 % longer (the survey to its bit), measured as the scenario's sensors do and given as the
    nominal well's: its drive response and rate of penetration are none this well's runs produce (measured on
    the paper's case: pipe length +-10 %, collar length, E or area +10 % refused; mud +100 kg/m3 or pipe
    length -10 % do not drill at this top force)."""
    longer = SCENARIO.with_overrides(
        {"string.sections.1.length": 1925.0, "survey.md": [0.0, 1000.0, 1600.0, 2175.0], "sensors.seed": 4321}
    )
    m = simulate(longer, progress=False).measurements()
    with pytest.raises(ValueError, match=r"outside the training domain"):
        model.predict_measurements(m["t"], m["top_force"], m["top_velocity"])


def test_refuses_a_record_unlike_the_training_records(model):
    """Two tones at 1 and 2 Hz on a made-up hook speed: its spectral peaks are nothing this well's runs
    produce, and the model says so instead of answering."""
    t = SCENARIO.step * np.arange(20001)
    two_peaks = np.sin(2 * np.pi * t) + 0.3 * np.sin(2 * np.pi * 2.0 * t)
    with pytest.raises(ValueError, match=r"outside the training domain"):
        model.predict_measurements(t, -855e3 + 4e3 * two_peaks, 0.02 + 1e-3 * two_peaks)


def test_bad_measurements(model):
    t = SCENARIO.step * np.arange(20001)
    force, velocity = -855e3 + 4e3 * np.sin(2 * np.pi * t), 0.02 + 1e-3 * np.sin(2 * np.pi * t)
    bad = velocity.copy()
    bad[4321] = np.nan
    with pytest.raises(ValueError, match=r"top_velocity\[4321\] = nan"):
        model.predict_measurements(t, force, bad)
    with pytest.raises(ValueError, match=r"record duration = '10 s'.*>= 20 s"):
        model.predict_measurements(t[:10001], force[:10001], velocity[:10001])
    with pytest.raises(ValueError, match=r"feature drive_frequency = 0\.5 is outside the training domain"):
        model.predict_measurements(2 * t, force, velocity)  # the same samples, twice as slow
    with pytest.raises(ValueError, match=r"top_force\.shape"):
        model.predict_measurements(t, force[:-1], velocity)


def sandstone_record(model: SpectralModel, duration: float, step: float) -> tuple[np.ndarray, tuple[float, float]]:
    """Noise-free sandstone simulated for ``duration`` (s) at the communication ``step`` (s): its spectral
    features and ``model``'s estimate (eps Pa, w_f N)."""
    scenario = SCENARIO.with_overrides(
        {"rock.intrinsic_energy": 57e6, "simulation.duration": duration, "simulation.step": step}
    )
    result = simulate(scenario, progress=False)
    t, force, velocity = result.signals["t"], result.sampled["top_force"], result.sampled["top_velocity"]
    return spectral_features(force, velocity, step), model.predict_measurements(t, force, velocity)


@pytest.fixture(scope="module")
def training_kind_record(model) -> tuple[np.ndarray, tuple[float, float]]:
    """:func:`sandstone_record` of the training records' kind (20 s at 1 ms), the reference of every other."""
    return sandstone_record(model, 20.0, 1e-3)


@pytest.mark.parametrize("duration, step", [(30.0, 1.0 / 976.0), (40.0, 2e-3), (25.0, 1.0 / 1234.0)])
def test_records_of_other_lengths_and_rates(model, training_kind_record, duration, step):
    """Noise-free sandstone simulated through the FMU at another communication step and for longer: the
    features of the training records' kind (20 s at 1 ms) to 1e-3 (measured 1e-4: the start-up transient's
    leakage through the window's sidelobes and the FMU's time step; SNR 5 moves them by 6e-3), and the
    same estimate."""
    (features, estimate), (reference, expected) = sandstone_record(model, duration, step), training_kind_record
    for name, value, ref in zip(FEATURE_NAMES, features, reference, strict=True):
        assert value == pytest.approx(ref, rel=1e-3), name
    assert estimate == pytest.approx(expected, rel=0.01)


def test_ranges_where_the_bit_lifts_off_are_refused():
    with pytest.raises(ValueError, match=r"the bit does not drill"):
        check_ranges(SCENARIO, TrainingRanges((5e6, 250e6), (35e3, 90e3)))
    with pytest.raises(ValueError, match=r"allowed 0 < low < high"):
        check_ranges(SCENARIO, TrainingRanges((50e6, 5e6), (35e3, 70e3)))


def test_a_poor_network_is_refused_and_another_n_is_another_plan(tmp_path):
    """The refusal says what is true: the plan of a larger -n shares no run with the plan of a smaller one
    (Latin hypercube), so training again on more runs needs --overwrite or another -o."""
    small, large = (training_sweep(SCENARIO, n, seed=0).plan() for n in (4, 6))
    assert not [run for run in large if run in small]
    poor = dataclasses.make_dataclass("Poor", ["cv_score_", "cv_target_scores_"])(0.1, {})
    out = tmp_path / "model.joblib"
    with pytest.raises(ValueError, match=r"another -n is another plan.*--overwrite, or another -o") as refused:
        save_training(Training(poor, out, 0.0))
    assert "reused)" not in str(refused.value) and not out.exists()


def test_train_for_well_is_cached(tmp_path):
    model = train_for_well(SCENARIO, 12, seed=3, executor=Executor(1), grid="quick", cache_dir=tmp_path)
    again = train_for_well(SCENARIO, 12, seed=3, executor=Executor(1), grid="quick", cache_dir=tmp_path)
    assert again.fit_time_ == model.fit_time_ and again.provenance == model.provenance
    assert len(list(tmp_path.glob("*/model-v*.joblib"))) == 1
    assert model.provenance["runs"] == 12 and model.provenance["grid"] == "quick"
    other = dataclasses.replace(default_ranges(SCENARIO), friction_weight=(40e3, 70e3))
    with pytest.raises(ValueError, match=r"grid = 'huge'"):
        train_for_well(SCENARIO, 12, seed=3, executor=Executor(1), ranges=other, grid="huge", cache_dir=tmp_path)


@pytest.fixture(scope="module")
def model_file(model, tmp_path_factory):
    path = tmp_path_factory.mktemp("network") / "model.joblib"
    model.save(path)
    return path


def test_network_block_follows_a_formation_change(model_file, fmu_path, tmp_path):
    """``[estimators.network]`` in a run: sandstone, granite from 25 s, noise-free sensors. The block's stream
    is the sliding estimator's on the measured record, and it holds granite within 5 % once its window has
    passed the change (latency at most the window and one interval)."""
    from cosim.scenarios.loader import parse_scenario
    from estimators.spectral_online import SlidingSpectralEstimator
    from scenario_helpers import small_data

    data = small_data(
        55.0,
        200,
        {
            "rock.changes": [{"time": 25.0, "name": "granite"}],
            "estimators": {"network": {"model": str(model_file), "interval": 0.5}},
        },
    )
    del data["sensors"]
    result = simulate(parse_scenario(data, "formation change"), fmu_path)
    eps = result.streamed["network_intrinsic_energy_estimate"]
    estimator = SlidingSpectralEstimator(SpectralModel.load(model_file), SCENARIO.step, interval=0.5)
    estimator.reset()
    offline = np.array(
        [
            estimator.update(f, v)
            for f, v in zip(result.measured["top_force"], result.measured["top_velocity"], strict=True)
        ]
    )
    np.testing.assert_array_equal(eps, offline[:, 0])
    np.testing.assert_array_equal(result.streamed["network_friction_weight_estimate"], offline[:, 1])
    figures = {k: v for k, (v, _) in result.summary().items()}
    before, latency = (
        figures[f"network_intrinsic_energy_estimate_{k}"][0] for k in ("before_changes", "latency_after_changes")
    )
    report(
        f"\nnetwork online, noise-free: sandstone {before / 1e6:.2f} MPa before the change, granite "
        f"{figures['network_intrinsic_energy_estimate'] / 1e6:.2f} MPa at the end, latency {latency:.2f} s"
    )
    assert before == pytest.approx(57e6, rel=0.05)
    assert figures["network_intrinsic_energy_estimate"] == pytest.approx(175e6, rel=0.05)
    assert latency <= 20.0 + 0.5
    import json

    from cosim.run.report import describe_run, write_run

    files = {p.name for p in write_run(result, tmp_path)}
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert "rock.png" in files and "network_intrinsic_energy_estimate" in summary
    assert any(line.startswith("network eps") and "after the changes" in line for line in describe_run(result))
