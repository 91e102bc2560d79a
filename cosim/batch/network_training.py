"""Algorithm 3's training: a sweep of simulations of one well, varying eps and w_f, then the network.

API (for the studies, e.g. ``study rock-table`` and ``study mismatch``)::

    from cosim.batch.network_training import train_for_well
    model = train_for_well(scenario, n_runs=2000, seed=0, executor=Executor(2))   # cached on disk
    eps, w_f = model.predict_measurements(t, top_force, top_velocity)  # Pa, N (records of model.well)

``train_for_well`` trains on simulations of ``scenario`` (its well, input, record,
cells and sensors) in which only eps, w_f and the sensors' seed change, and caches
the model under ``$DRILLCOSIM_CACHE/spectral-ml/<key>/`` (default
``~/.cache/drillcosim``), the key a hash of the training sweep's fingerprint (the
scenario without the varied values, the plan, the FMU: :func:`cosim.batch.sweep.sweep_record`),
the noise and the grid, so a second call returns the stored model (of the current
:data:`~estimators.spectral_ml.NETWORK_VERSION`). ``well`` in
``predict_measurements`` is the well the measurements are believed to come from; the
model refuses any other (a mismatch study passes the nominal well, the one the
estimator believes).

Training set (:func:`training_set`): a Latin-hypercube sweep (:func:`training_sweep`,
:mod:`cosim.batch.sweep`) over ``rock.intrinsic_energy`` (log-uniform), ``bit.friction_weight``
(uniform) and ``sensors.seed`` (a different noise draw per run). Its base (:func:`training_base`) is the
scenario without what no training run uses: its ``[[rock.changes]]`` (each run is labelled with the eps
it draws, so it drills that one rock throughout) and its ``[estimators]`` (the features are the measured
top signals'; the estimators' figures are never read). Its directory is
reused only for the same sweep (the fingerprint of :mod:`cosim.batch.sweep`); one of another
well or plan is an error unless ``overwrite``. Its row function :func:`drive_feature_row`
computes the spectral features in the worker, of the measured top signals and of the
noise-free ones (``noise_free_`` columns), so one sweep trains either way and no time
series is stored.

A scenario with torsion (``[torsion] enabled = true``) also gives the top torque's
features (:data:`~estimators.spectral_ml.TORQUE_FEATURES`) and trains a torsional model
(``torque``), which searches the feature sets with and without them. The scenario's
``[sensors]`` measure the top force and velocity only; until they measure the torque
too, the training measures it as it measures the top force (:func:`measured_torque`:
the top force sensor's SNR, seed [seed, 3]: 0 and 1 are the top signals', 2 the geophones'), so a
training at the sensors' SNR has the torque at the same.

Default ranges (:func:`default_ranges`): eps 5 to 250 MPa (sand's 11 to granite's 175
with margin, log-uniform: equal density per decade) and w_f from 0.5 to 1.03 times the
scenario's. The upper bound keeps the bit drilling: w_f only shifts the steady state,
v_s = (w0 + W_g + W_bha - w_f)/(a zeta eps/omega + D), while the fluctuation does not
depend on it; in the paper's case at eps = 250 MPa, v_s is 4.8 mm/s at w_f = 71.28 kN
and the drive's swing of the bit velocity about it is of the same order, so w_f may grow
by 3 % (v_s 4.1 mm/s) and not 10 % (lift-off). :func:`check_ranges` refuses ranges whose
corner (highest eps and w_f) has v_s <= 0
(:meth:`~estimators.well.Well.steady_velocity`); runs in which the bit still lifts off
(``bit_drilling`` false) are dropped from training and counted.

Well uncertainty (``well_uncertainty`` = d > 0, the user's protocol of ``study mismatch``): each
run's well is drawn too, every parameter the estimators are given (:data:`UNCERTAIN`: per
section the length, E, rho, A, k; the BHA mass; the bit's radius, zeta, omega; each non-zero
survey inclination; the mud density) uniform in [1 - d, 1 + d] times the scenario's, so that
the network learns what the top signals say about eps across the wells the user's description
allows. Drawn independently, those factors move the buoyed weight by several times the load on
the bit (the paper's case drills on 1.5 % of it), so the top force would lift most drawn wells
off the bottom; each run's top force is set as a driller sets it, from the hook load off bottom:
the mean load on the bit w0 + W_g(L) + W_bha is the scenario's (:func:`drilling_load_held`, the
sweep's ``derived`` values, with the survey described to the drawn bit depth).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from cosim.batch.executor import Executor
from cosim.batch.sweep import Parameter, Sweep, combine, run_sweep, sweep_record
from cosim.engine.sensor import Sensor
from cosim.run.plant import default_fmu
from cosim.run.simulation import SimulationResult
from cosim.scenarios.loader import Scenario, apply_overrides, parse_scenario
from estimators.reconstruction import record_step
from estimators.spectral_ml import (
    FEATURE_NAMES,
    FEATURE_SETS,
    FEATURES_VERSION,
    NETWORK_VERSION,
    TORSION_FEATURE_NAMES,
    SpectralModel,
    feature_sets,
    spectral_features,
)
from estimators.well import Survey, Well
from fmu_models.build import cache_root

#: Scenario paths the training sweep varies.
EPS, FRICTION, SEED = "rock.intrinsic_energy", "bit.friction_weight", "sensors.seed"
#: With a well uncertainty, also these (see :func:`uncertain_values`): per section ...
UNCERTAIN_SECTION = ("length", "youngs_modulus", "density", "area", "damping")
#: ... and these, and each non-zero survey inclination.
UNCERTAIN = ("string.mud_density", "bha.mass", "bit.radius", "bit.zeta", "bit.omega")
#: Columns of the noise-free features in a training sweep's rows (the torque's only with torsion).
NOISE_FREE = tuple(f"noise_free_{name}" for name in TORSION_FEATURE_NAMES)
#: Sensor seeds are drawn from [0, MAX_SEED].
MAX_SEED = 2**31 - 1
_FEATURES, _HIDDEN, _ALPHA = (
    "regressor__select__features",
    "regressor__mlp__hidden_layer_sizes",
    "regressor__mlp__alpha",
)
#: The least cross-validated R^2 (mean over eps and w_f) of a network ``drillcosim train-ml`` writes without
#: ``--force``: below it the network explains less than half the variance of what it estimates across its own
#: training runs (too few runs, or a grid that does not fit them; docs/decisions.md, "A poor network is not written").
MIN_CV_R2 = 0.5
#: Named hyper-parameter grids (all search the feature sets, :func:`grid_for` adds the torque's with torsion):
#: "quick" for tests and tiny sets, "standard" (the default), "wide" (SpectralModel's own default: 3x as many
#: candidates).
GRIDS: dict[str, dict | None] = {
    "quick": {_FEATURES: list(FEATURE_SETS), _HIDDEN: [(20,)], _ALPHA: [1e-3]},
    "standard": {_FEATURES: list(FEATURE_SETS), _HIDDEN: [(20,), (50,)], _ALPHA: [1e-3]},
    "wide": None,
}


@dataclass(frozen=True)
class TrainingRanges:
    """Ranges of the varied parameters: intrinsic_energy (Pa, log-uniform), friction_weight (N, uniform)."""

    intrinsic_energy: tuple[float, float]
    friction_weight: tuple[float, float]


@dataclass(frozen=True)
class TrainingSet:
    """Features (n, len(FEATURE_NAMES)) of the measured and of the noise-free top signals (n,
    len(TORSION_FEATURE_NAMES) with the top torque: ``torque``), targets (n, 2)
    eps (Pa) and w_f (N), and how they were made: runs finished, dropped (failed or lifting off), wall time (s)
    of the call that ran them, and how many of them an earlier call had run (resumed)."""

    features: np.ndarray
    noise_free_features: np.ndarray
    targets: np.ndarray
    runs: int
    failed: int
    lifting_off: int
    wall_time: float
    resumed: int = 0

    @property
    def torque(self) -> bool:
        """The features hold the top torque's (a torsional sweep)."""
        return self.features.shape[1] == len(TORSION_FEATURE_NAMES)

    def axial(self) -> TrainingSet:
        """The same runs with the axial features only (a model of the same runs without the torque)."""
        n = len(FEATURE_NAMES)
        return replace(self, features=self.features[:, :n], noise_free_features=self.noise_free_features[:, :n])


def default_ranges(scenario: Scenario) -> TrainingRanges:
    """eps 5 to 250 MPa, w_f 0.5 to 1.03 times the scenario's (module docstring: why)."""
    wf = scenario.well.bit.friction_weight
    return TrainingRanges((5e6, 250e6), (0.5 * wf, 1.03 * wf))


def check_ranges(scenario: Scenario, ranges: TrainingRanges) -> None:
    """ValueError unless the ranges are ordered, positive, and the bit drills steadily at their worst corner."""
    for name, (low, high) in asdict(ranges).items():
        if not 0.0 < low < high:
            raise ValueError(f"{name} range ({low:g}, {high:g}): allowed 0 < low < high")
    level = scenario.top_force_source().steady_level
    eps, wf = ranges.intrinsic_energy[1], ranges.friction_weight[1]
    well = scenario.with_overrides({FRICTION: wf}).well
    v_s = well.steady_velocity(level, eps)
    if v_s <= 0.0:
        raise ValueError(
            f"friction_weight range up to {wf:g} N with intrinsic_energy up to {eps:g} Pa: the bit "
            f"does not drill (steady velocity {v_s:.3g} m/s at top force {level:g} N); allowed ranges "
            "whose corner drills (v_s > 0): lower the highest w_f or eps"
        )


def measured_torque(result: SimulationResult) -> np.ndarray:
    """The top torque (N m) of a torsional run as the training measures it: by the scenario's own top torque
    sensor (``[sensors] snr_top_torque``) when it has one; else noise-free without a top force sensor, or white
    noise at the top force sensor's SNR (paper eq. 42, a_rms of this torque), seed [seed, 3] (the torque
    sensor's stream; module docstring)."""
    if "top_torque" in result.measured:
        return result.measured["top_torque"]
    clean = result.signals["top_torque"]
    force_sensor = result.scenario.sensors.get("top_force")
    if force_sensor is None:
        return clean.copy()
    sensor = Sensor(snr=force_sensor.snr, rate=force_sensor.rate, seed=(force_sensor.seed[0], 3))
    return sensor.measure(result.signals["t"], clean)[1]


def drive_feature_row(result: SimulationResult) -> dict[str, float]:
    """Sweep row function: the drive's spectral features (:func:`estimators.spectral_ml.spectral_features`) of the
    measured and of the noise-free sampled top signals, with the top torque's in a torsional run. Its ``version``
    (:data:`~estimators.spectral_ml.FEATURES_VERSION`) is part of the training sweep's fingerprint, so runs of
    other features are never resumed into these."""
    dt = record_step(result.signals["t"])
    torsion = result.scenario.torsion
    measured = spectral_features(
        result.measured["top_force"], result.measured["top_velocity"], dt, measured_torque(result) if torsion else None
    )
    noise_free = spectral_features(
        result.sampled["top_force"],
        result.sampled["top_velocity"],
        dt,
        result.signals["top_torque"] if torsion else None,
    )
    return {
        **dict(zip(TORSION_FEATURE_NAMES, map(float, measured), strict=False)),
        **dict(zip(NOISE_FREE, map(float, noise_free), strict=False)),
    }


drive_feature_row.version = FEATURES_VERSION


def uncertain_values(well: Well) -> dict[str, float]:
    """The scenario paths of the well's :data:`UNCERTAIN` values and their values (inclinations in degrees)."""
    values = {
        "string.mud_density": well.mud_density,
        "bha.mass": well.bha.mass,
        "bit.radius": well.bit.radius,
        "bit.zeta": well.bit.zeta,
        "bit.omega": well.bit.omega,
    }
    for i, section in enumerate(well.sections, start=1):
        values.update({f"string.sections.{i}.{name}": getattr(section, name) for name in UNCERTAIN_SECTION})
    values.update(
        {
            f"survey.inclination_deg.{i}": math.degrees(theta)
            for i, theta in enumerate(well.survey.inclination, start=1)
            if theta > 0.0
        }
    )
    return {path: value for path, value in values.items() if value > 0.0}


def drilling_load_held(base: Scenario, values: dict[str, float]) -> dict[str, object]:
    """The sweep's ``derived`` values of a run with a drawn well: the survey described to the drawn bit depth
    (:meth:`estimators.well.Survey.ending_at`) and the top force's ``input.mean`` that keeps the mean load on
    the bit, w0 + W_g(L) + W_bha (N), the base scenario's."""
    if "mean" not in base.data["input"]:
        raise ValueError(
            f"[input] kind = {base.data['input']['kind']!r}: a drawn well needs an input with a mean "
            "(its level follows the drawn weight)"
        )
    document = apply_overrides(base.data, values)
    length = sum(section["length"] for section in document["string"]["sections"])
    survey = Survey.from_degrees(document["survey"]["md"], document["survey"]["inclination_deg"]).ending_at(length)
    shape = {"survey.md": list(survey.md), "survey.inclination_deg": [math.degrees(x) for x in survey.inclination]}
    well = parse_scenario(apply_overrides(document, shape), base.source).well

    def hanging(w: Well) -> float:
        return float(w.gravity_load(w.length)[0]) + w.bha_weight()

    return {**shape, "input.mean": base.data["input"]["mean"] + hanging(base.well) - hanging(well)}


def training_base(scenario: Scenario) -> tuple[Scenario, tuple[str, ...]]:
    """The scenario the training runs are made of: ``scenario`` without its ``[[rock.changes]]`` and its
    ``[estimators]`` (module docstring: no run uses them), and what it left out, in words (empty: nothing)."""
    document = copy.deepcopy(scenario.document)
    left_out = []
    changes = document.get("rock", {}).pop("changes", None)
    if changes:
        left_out.append(
            f"[[rock.changes]] ({len(changes)}, the first at {changes[0].get('time')!r} s): each run "
            "is labelled with the eps it draws, so it drills that one rock throughout"
        )
    if document.pop("estimators", None):
        left_out.append("[estimators]: the network learns from the measured top signals, no estimator's figures")
    return parse_scenario(document, scenario.source, scenario.base_dir), tuple(left_out)


def training_sweep(
    scenario: Scenario, n_runs: int, seed: int = 0, ranges: TrainingRanges | None = None, well_uncertainty: float = 0.0
) -> Sweep:
    """The training sweep of ``scenario``: ``n_runs`` Latin-hypercube runs over eps (log-uniform), w_f and the
    sensors' seed, features by :func:`drive_feature_row`; with ``well_uncertainty`` d > 0 the well's
    :data:`UNCERTAIN` values too, uniform in [1 - d, 1 + d] times the scenario's, drilling as the scenario
    (:func:`drilling_load_held`). Its base is :func:`training_base`'s with the varied values neutral (every
    run sets them), so scenarios that differ only there share a training set."""
    if n_runs < 1:
        raise ValueError(f"n_runs = {n_runs}: allowed >= 1")
    scenario.well.bit.require_linear_law("training")
    if not 0.0 <= well_uncertainty < 1.0:
        raise ValueError(f"well_uncertainty = {well_uncertainty!r}: allowed 0 <= d < 1 (a relative half-width)")
    ranges = ranges or default_ranges(scenario)
    check_ranges(scenario, ranges)
    parameters = [
        Parameter(EPS, low=ranges.intrinsic_energy[0], high=ranges.intrinsic_energy[1], scale="log"),
        Parameter(FRICTION, low=ranges.friction_weight[0], high=ranges.friction_weight[1]),
        Parameter(SEED, low=0.0, high=float(MAX_SEED), integer=True),
    ]
    neutral = training_base(scenario)[0].with_overrides({EPS: 1.0, FRICTION: 0.0, SEED: 0})
    derived = ""
    if well_uncertainty > 0.0:
        parameters += [
            Parameter(path, low=value * (1.0 - well_uncertainty), high=value * (1.0 + well_uncertainty))
            for path, value in uncertain_values(scenario.well).items()
        ]
        derived = f"{__name__}:drilling_load_held"
    return Sweep(
        neutral,
        parameters,
        "lhs",
        samples=n_runs,
        seed=seed,
        row_function=f"{__name__}:drive_feature_row",
        derived=derived,
    )


def training_set(
    scenario: Scenario,
    n_runs: int,
    out_dir: str | Path,
    seed: int = 0,
    ranges: TrainingRanges | None = None,
    executor: Executor | None = None,
    overwrite: bool = False,
    progress: bool = False,
    well_uncertainty: float = 0.0,
) -> TrainingSet:
    """Run (or resume) the training sweep of ``scenario`` in ``out_dir`` (a sweep directory).

    executor: where the runs go (default: a local pool; on Dask the workers must see
    ``out_dir``); overwrite: replace the runs of another sweep found in ``out_dir``
    (otherwise an error naming what differs); well_uncertainty: see :func:`training_sweep`.
    """
    sweep = training_sweep(scenario, n_runs, seed, ranges, well_uncertainty)
    ran: list[dict] = []
    began = time.perf_counter()
    run_sweep(sweep, out_dir, executor, resume=True, overwrite=overwrite, progress=progress, on_row=ran.append)
    return replace(read_training_set(out_dir, time.perf_counter() - began), resumed=n_runs - len(ran))


def read_training_set(sweep_dir: str | Path, wall_time: float = float("nan")) -> TrainingSet:
    """The training set in a training sweep's directory, from its part files: an interrupted sweep
    gives the runs finished so far (a random subset of the plan). wall_time (s) is recorded as given."""
    table = pq.read_table(combine(sweep_dir)).to_pydict()
    ok = np.array(table["status"]) != "error"  # a run lifting off ran: it is counted below as not drilling
    if not ok.any():
        raise ValueError(f"{sweep_dir}: all {ok.size} training runs failed, the first with: {table['error'][0]}")
    drilling = ok & np.array([bool(d) for d in table.get("bit_drilling", [False] * ok.size)])

    def columns(names: tuple[str, ...]) -> np.ndarray:
        return np.column_stack([np.asarray(table[n], dtype=float)[drilling] for n in names])

    names = TORSION_FEATURE_NAMES if TORSION_FEATURE_NAMES[-1] in table else FEATURE_NAMES
    return TrainingSet(
        columns(names),
        columns(NOISE_FREE[: len(names)]),
        columns((EPS, FRICTION)),
        int(ok.size),
        int((~ok).sum()),
        int((ok & ~drilling).sum()),
        wall_time,
    )


def fit_model(
    scenario: Scenario,
    data: TrainingSet,
    noise_free: bool = False,
    param_grid: dict | None = None,
    cv: int = 5,
    random_state: int = 0,
    provenance: dict | None = None,
    n_jobs: int | None = None,
) -> SpectralModel:
    """The network of ``scenario``'s well fitted on the noisy (default) or the noise-free features of ``data``,
    with the torque's if ``data`` has them (a torsional model: :meth:`TrainingSet.axial` for one without)."""
    if data.targets.shape[0] < 2 * cv:
        raise ValueError(
            f"training set: {data.targets.shape[0]} usable runs of {data.runs} ({data.failed} failed, "
            f"{data.lifting_off} lifting off): allowed >= {2 * cv} (2 per CV fold)"
        )
    model = SpectralModel(
        scenario.well,
        scenario.duration,
        param_grid=param_grid,
        torque=data.torque,
        cv=cv,
        random_state=random_state,
        provenance=provenance,
        n_jobs=n_jobs,
    )
    start_fit_workers(n_jobs)
    return model.fit(data.noise_free_features if noise_free else data.features, data.targets)


def start_fit_workers(n_jobs: int | None) -> None:
    """Start joblib's worker processes for the parallel CV fits (``n_jobs`` > 1) now, with Ctrl-C deferred
    (:mod:`cosim.batch.executor`): started with SIGINT blocked, they keep it blocked, so a terminal's Ctrl-C, which
    reaches every process of the command, stops this one alone, which then ends them (a worker that took it
    while importing would print its KeyboardInterrupt's traceback). GridSearchCV reuses them (joblib's reusable
    executor, the same for the same ``n_jobs``)."""
    if n_jobs is None or n_jobs == 1:
        return
    from joblib import Parallel, delayed

    from cosim.batch.executor import _sigint_deferred

    with _sigint_deferred():
        Parallel(n_jobs=n_jobs)(delayed(os.getpid)() for _ in range(n_jobs))


def check_runs(n_runs: int, cv: int, names: tuple[str, str] = ("n_runs", "cv")) -> None:
    """ValueError, before any run, unless ``n_runs`` can fill ``cv`` cross-validation folds (2 runs per fold; runs
    that fail or lift off count against it later, :func:`fit_model`); ``names``: theirs in the message."""
    if cv < 2:
        raise ValueError(f"{names[1]} = {cv}: allowed >= 2 (cross-validation folds)")
    if n_runs < 2 * cv:
        raise ValueError(
            f"{names[0]} = {n_runs}: allowed >= {2 * cv} (2 runs per cross-validation fold, {names[1]} = {cv})"
        )


def grid_for(name: str, torque: bool) -> dict | None:
    """The :data:`GRIDS` entry ``name``, searching the torque's feature sets too if ``torque``
    (:func:`estimators.spectral_ml.feature_sets`)."""
    if name not in GRIDS:
        raise ValueError(f"grid = {name!r}: allowed one of {', '.join(GRIDS)}")
    grid = GRIDS[name]
    return None if grid is None else {**grid, _FEATURES: feature_sets(torque)}


def train(
    scenario: Scenario,
    n_runs: int,
    out_dir: str | Path,
    seed: int = 0,
    ranges: TrainingRanges | None = None,
    executor: Executor | None = None,
    noise_free: bool = False,
    grid: str = "standard",
    cv: int = 5,
    overwrite: bool = False,
    progress: bool = False,
    well_uncertainty: float = 0.0,
    on_training_set: Callable[[TrainingSet], None] | None = None,
) -> SpectralModel:
    """Training sweep in ``out_dir`` (:func:`training_set`) then the network (``grid``: a :data:`GRIDS` name,
    ``cv`` folds; ``on_training_set`` is called with the training set before the fit); the model's provenance
    says how it was made. ValueError before any run if ``n_runs`` cannot fill the folds (:func:`check_runs`)."""
    check_runs(n_runs, cv)
    ranges = ranges or default_ranges(scenario)
    param_grid = grid_for(grid, scenario.torsion)
    executor = executor or Executor()
    data = training_set(scenario, n_runs, out_dir, seed, ranges, executor, overwrite, progress, well_uncertainty)
    if on_training_set is not None:
        on_training_set(data)
    provenance = {
        "scenario": scenario.source,
        "runs": data.runs,
        "runs_used": int(data.targets.shape[0]),
        "runs_failed": data.failed,
        "runs_lifting_off": data.lifting_off,
        "seed": seed,
        "ranges": asdict(ranges),
        "noise": "noise-free" if noise_free else "measured (scenario sensors)",
        "sensors": {name: sensor.snr for name, sensor in scenario.sensors.items()},
        "runs_resumed": data.resumed,
        "sweep_wall_time_s": data.wall_time,
        "runs_per_minute": 60.0 * (data.runs - data.resumed) / max(data.wall_time, 1e-9),
        "workers": executor.describe(),
        "grid": grid,
        "well_uncertainty": well_uncertainty,
        "left_out": list(training_base(scenario)[1]),
    }
    return fit_model(scenario, data, noise_free, param_grid, cv, provenance=provenance, n_jobs=executor.workers)


@dataclass(frozen=True)
class Training:
    """A network trained by :func:`train_file`: the ``model`` (not written yet: :func:`save_training`), the
    model file it goes to, and the training's wall time (s: the sweep and the fit)."""

    model: SpectralModel
    path: Path
    wall_time: float


def train_file(
    scenario: Scenario,
    n_runs: int,
    output: str | Path,
    seed: int = 0,
    ranges: TrainingRanges | None = None,
    executor: Executor | None = None,
    noise_free: bool = False,
    grid: str = "standard",
    cv: int = 5,
    overwrite: bool = False,
    progress: bool = False,
    on_note: Callable[[str], None] | None = None,
) -> Training:
    """``drillcosim train-ml``: the training sweep in ``output.training/`` (resumed if interrupted) and the
    network (:func:`train`) for the model file ``output`` (an existing one replaced only with ``overwrite``,
    checked with the runs and folds before the first run). ``on_note`` gets a line on what the training
    leaves out of the scenario, on what it runs, and when the runs are done; L-BFGS's iteration warnings are
    silenced (the CV scores judge the fit)."""
    import warnings

    from sklearn.exceptions import ConvergenceWarning

    from cosim.io.output_dir import output_file

    note = on_note or (lambda text: None)
    check_runs(n_runs, cv, ("-n/--runs", "--cv"))
    out = output_file(output, overwrite)
    began = time.perf_counter()
    for left_out in training_base(scenario)[1]:
        note(f"the training runs leave out the scenario's {left_out}")
    note(f"{n_runs} runs of {scenario.source}, then the network ({grid} grid, {cv}-fold cross-validation)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        model = train(
            scenario,
            n_runs,
            out.with_name(out.name + ".training"),
            seed,
            ranges,
            executor,
            noise_free,
            grid,
            cv,
            overwrite,
            progress=progress,
            on_training_set=lambda data: note(
                f"{data.runs} runs done in {data.wall_time:.1f} s; fitting the network on "
                f"{data.targets.shape[0]} of them"
            ),
        )
    return Training(model, out, time.perf_counter() - began)


def save_training(training: Training, force: bool = False) -> list[str]:
    """Write the trained model to its file; returns a warning per target whose own CV R^2 is below
    :data:`MIN_CV_R2`. A ValueError (nothing written) when the model's CV R^2 is below it, unless ``force``."""
    model, out = training.model, training.path
    if model.cv_score_ < MIN_CV_R2 and not force:
        raise ValueError(
            f"{out}: not written: CV R^2 = {model.cv_score_:.4g} is below {MIN_CV_R2:g} (the network "
            "explains little of eps and w_f across its training runs): train on more runs (another -n is "
            "another plan, none of these runs reused: --overwrite, or another -o) or another --grid, or "
            "write it anyway with --force"
        )
    warnings = [
        f"{out}: the CV R^2 of {target} is {score:.4g}, below {MIN_CV_R2:g}: its estimates are unreliable"
        + (" (written anyway: --force)" if model.cv_score_ < MIN_CV_R2 else "")
        for target, score in model.cv_target_scores_.items()
        if score < MIN_CV_R2
    ]
    model.save(out)
    return warnings


def cache_key(
    scenario: Scenario,
    n_runs: int,
    seed: int,
    ranges: TrainingRanges,
    noise_free: bool,
    grid: str = "standard",
    fmu: str | Path | None = None,
    well_uncertainty: float = 0.0,
) -> str:
    """Hash of what a trained model depends on: the training sweep's fingerprint (the scenario but the varied
    values, the plan, the FMU), the noise and the grid."""
    sweep = sweep_record(training_sweep(scenario, n_runs, seed, ranges, well_uncertainty), fmu or default_fmu())
    text = json.dumps([sweep["fingerprint"], noise_free, grid])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def train_for_well(
    scenario: Scenario,
    n_runs: int,
    seed: int = 0,
    executor: Executor | None = None,
    ranges: TrainingRanges | None = None,
    noise_free: bool = False,
    grid: str = "standard",
    cache_dir: str | Path | None = None,
    well_uncertainty: float = 0.0,
) -> SpectralModel:
    """The model of ``scenario``'s well from the cache, trained (and stored) first if missing.

    cache_dir: default ``$DRILLCOSIM_CACHE/spectral-ml``; entry ``<key>/model-v<NETWORK_VERSION>.joblib``
    beside its training sweep ``<key>/training/`` (an interrupted training resumes; a network of another
    definition is fitted again on the same sweep); well_uncertainty: see :func:`training_sweep`.
    """
    ranges = ranges or default_ranges(scenario)
    key = cache_key(scenario, n_runs, seed, ranges, noise_free, grid, well_uncertainty=well_uncertainty)
    entry = Path(cache_dir or cache_root() / "spectral-ml") / key
    path = entry / f"model-v{NETWORK_VERSION}.joblib"
    if path.exists():
        return SpectralModel.load(path)
    model = train(
        scenario,
        n_runs,
        entry / "training",
        seed,
        ranges,
        executor,
        noise_free,
        grid,
        well_uncertainty=well_uncertainty,
    )
    model.save(path)
    return model
