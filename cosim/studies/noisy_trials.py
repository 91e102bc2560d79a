"""Noisy estimation runs shared by ``study rock-table`` (Table 3) and ``study mismatch`` (Table 4).

To keep the studies cheap each rock is simulated ONCE, noise-free, through the FMU
(:func:`clean_run`); every run then draws a fresh noise realization on the top force,
the top velocity (the scenario sensors' model, :class:`cosim.engine.sensor.Sensor`: noise
added after the run, SNR (42) on the record's fluctuation) and the SWD traces
(:mod:`cosim.run.geophones`, per channel), seeded by (seed, run). The noise-free
simulation is the same in every run, so the spread measures the estimators under
noise (and, for mismatch, under the wrong model), not the simulator.

One run (:func:`run_trial`): reconstruct the bit states with the well the estimators
assume (the true one, or a perturbed one), then Algorithm 2 (batch, (40)) and
Algorithm 1 (started from the cross-correlations) on the same reconstruction, and
Algorithm 3 on the noisy top signals when a network is given (:func:`train_network`, trained on records at the
study's SNR: :func:`study_base`).
A run whose estimator fails is kept with NaN and its message (counted in the tables).

Truth: the simulated eps for Algorithm 2; for Algorithm 1 both the simulated eps and
(31) of the rock's true Vp, its own target (:mod:`cosim.run.geophones`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim.batch.executor import Executor
from cosim.batch.worker_caches import fitted_reconstructor, frozen_options
from cosim.engine.sensor import Sensor
from cosim.io.models import network
from cosim.run.geophones import GeophoneArray
from cosim.scenarios.loader import Scenario, paper_case
from estimators.pipelines import estimate_direct, estimate_swd, linear_options, reconstruct
from estimators.rock_relations import intrinsic_energy_from_vp
from estimators.swd import BitPosition, SwdRecord
from estimators.well import Rock, Well

ALGORITHMS = ("swd", "direct", "ml")
#: Why the network's column is empty when no model is given (``--ml-runs 0``).
ML_UNAVAILABLE = "not available: no network trained for this study (--ml-runs 0)"


@dataclass(frozen=True)
class CleanRun:
    """A noise-free simulation of one rock: t (s), top force (N) and top velocity (m/s) as a
    noise-free sensor samples them (:func:`cosim.run.simulation.point_samples`), true bit force (N)."""

    rock: Rock
    well: Well
    t: np.ndarray
    top_force: np.ndarray
    top_velocity: np.ndarray
    bit_force: np.ndarray


def rock_scenario(base: Scenario, rock: Rock) -> Scenario:
    """The base scenario drilling ``rock`` (eps, Vp, Vs, density)."""
    return base.with_overrides(
        {
            "rock.name": rock.name,
            "rock.intrinsic_energy": rock.intrinsic_energy,
            "rock.vp": rock.vp,
            "rock.vs": rock.vs,
            "rock.density": rock.density,
        }
    )


def clean_run(base: Scenario, rock: Rock) -> CleanRun:
    """Simulate ``rock`` once through the FMU; the true signals only."""
    from cosim.run.simulation import simulate

    result = simulate(rock_scenario(base, rock), progress=False)
    s, sampled = result.signals, result.sampled
    return CleanRun(rock, base.well, s["t"], sampled["top_force"], sampled["top_velocity"], s["bit_force"])


@dataclass(frozen=True)
class Trial:
    """One noisy run: the clean simulation, the well the estimators assume, SNR (all signals), seed, run,
    reconstruction options (:class:`estimators.reconstruction.BitReconstructor` keywords), label, and the
    trained network's file (:func:`cosim.batch.network_training.train_for_well`; workers must see it) or None."""

    clean: CleanRun
    assumed: Well
    snr: float
    seed: int
    run: int
    options: tuple[tuple[str, object], ...]
    label: str
    ml_model: str | None = None
    calibration: CalibrationTask | None = None


@dataclass(frozen=True)
class CalibrationTask:
    """The run's well calibrated before the estimators (:class:`estimators.calibration.WellCalibrator`): a
    noise-free calibration record of the same well and rock under a periodic drive (t s, top force N, top
    velocity m/s; noise added per run at the trial's SNR) and the calibrator's ``uncertainty``."""

    t: np.ndarray
    top_force: np.ndarray
    top_velocity: np.ndarray
    uncertainty: float


def _estimate_ml(trial: Trial, top: list[np.ndarray]) -> tuple[float, float]:
    """Algorithm 3 on the noisy top signals: eps (Pa) and its wall time (s). The network knows only
    the nominal well it was trained on (the true one here)."""
    began = time.perf_counter()
    model = network(trial.ml_model)
    model.check_well(trial.clean.well)
    eps, _ = model.predict_measurements(trial.clean.t, *top)
    return float(eps), time.perf_counter() - began


def run_trial(trial: Trial) -> dict:
    """The estimates of one run as a row: eps (MPa), Vp, Vs (m/s), wall times (s), errors."""
    clean, rng_seed = trial.clean, (trial.seed, trial.run)
    dt = float(clean.t[1] - clean.t[0])
    top = [
        Sensor(snr=trial.snr, rate=1.0 / dt, seed=(*rng_seed, k)).measure(clean.t, signal)[1]
        for k, signal in enumerate((clean.top_force, clean.top_velocity))
    ]
    array = GeophoneArray(snr=trial.snr, seed=np.random.default_rng((*rng_seed, 2)))
    record = array.record(BitPosition.of_well(clean.well), clean.rock.vp, clean.rock.vs, clean.bit_force, dt)
    row: dict = {
        "label": trial.label,
        "rock": clean.rock.name,
        "run": trial.run,
        "true_mpa": clean.rock.intrinsic_energy / 1e6,
        "eq31_true_vp_mpa": float(intrinsic_energy_from_vp(clean.rock.vp)) / 1e6,
    }
    row.update(_rock_estimates(trial, trial.assumed, top, record, ""))
    if trial.calibration is not None:
        try:
            calibrated, figures = _calibrate(trial)
        except ValueError as e:
            row["error"] += f"calibration: {e}; "
        else:
            row.update(figures)
            estimates = _rock_estimates(trial, calibrated, top, record, "_cal")
            row["error"] += estimates.pop("error")
            row.update(estimates)
    if trial.ml_model is not None:
        try:
            eps, elapsed = _estimate_ml(trial, top)
            row.update(ml_mpa=eps / 1e6, ml_s=elapsed)
        except ValueError as e:
            row.update(ml_mpa=math.nan, ml_s=math.nan)
            row["error"] += f"ml: {e}; "
    return row


def _rock_estimates(trial: Trial, well: Well, top: list[np.ndarray], record: SwdRecord, suffix: str) -> dict:
    """Reconstruction with ``well``, then Algorithms 2 and 1 (the geophone processing places the bit of the true
    ``record`` where ``well``'s survey puts it): ``direct{suffix}_mpa``, ``swd{suffix}_mpa``, their wall times
    (s), SWD's Vp and Vs; a failing estimator's column is NaN and its message goes to ``error``."""
    clean = trial.clean
    row: dict = {"error": ""}
    dt = float(clean.t[1] - clean.t[0])
    reconstructor = fitted_reconstructor(well, dt, trial.options)
    bit, row[f"reconstruction{suffix}_s"] = reconstruct(reconstructor, clean.t, *top)
    linear = fitted_reconstructor(well, dt, frozen_options(linear_options(dict(trial.options))))
    linear_bit, _ = reconstruct(linear, clean.t, *top)
    located = SwdRecord(record.data, record.receiver_x, record.t0, record.dt, BitPosition.of_well(well))
    for name, estimate in (
        ("direct", lambda: estimate_direct(well, linear_bit)),
        ("swd", lambda: estimate_swd(well, bit, located)),
    ):
        try:
            result = estimate()
        except ValueError as e:
            row.update({f"{name}{suffix}_mpa": math.nan, f"{name}{suffix}_s": math.nan})
            row["error"] += f"{name}{suffix}: {e}; "
            continue
        row[f"{name}{suffix}_mpa"] = result.intrinsic_energy / 1e6
        row[f"{name}{suffix}_s"] = result.wall_time
        if name == "swd":
            row.update({f"swd{suffix}_vp": result.vp, f"swd{suffix}_vs": result.vs})
    return row


def _calibrate(trial: Trial) -> tuple[Well, dict]:
    """The assumed well calibrated on a noisy copy of the trial's calibration record, and figures for the row:
    ``cal_s`` (wall time), ``cal_mpa`` (the calibration's own eps, K omega / (a zeta) with the assumed bit),
    ``cal_cost_ratio``, ``cal_not_identified`` and, per model parameter, its error against the true well
    (``cal_<name>_pct``) and the assumed one's (``assumed_<name>_pct``)."""
    from estimators.calibration import WellCalibrator
    from estimators.calibration.admittance import well_parameters

    task, clean = trial.calibration, trial.clean
    rate = 1.0 / float(task.t[1] - task.t[0])
    top = [
        Sensor(snr=trial.snr, rate=rate, seed=(trial.seed, trial.run, 3 + k)).measure(task.t, signal)[1]
        for k, signal in enumerate((task.top_force, task.top_velocity))
    ]
    began = time.perf_counter()
    calibrator = WellCalibrator(trial.assumed, uncertainty=task.uncertainty).fit(task.t, *top)
    figures: dict = {
        "cal_s": time.perf_counter() - began,
        "cal_mpa": calibrator.intrinsic_energy_ / 1e6,
        "cal_cost_ratio": calibrator.cost_ratio_,
        "cal_not_identified": " ".join(calibrator.not_identified_),
    }
    truth = well_parameters(clean.well, clean.well.bit.cutting_coefficient(clean.rock.intrinsic_energy))
    for value, true in zip(calibrator.values_, truth, strict=True):
        figures[f"cal_{value.name}_pct"] = 100.0 * (value.calibrated / true - 1.0)
        figures[f"assumed_{value.name}_pct"] = 100.0 * (value.assumed / true - 1.0)
    return calibrator.well_, figures


def run_trials(trials: Iterable[Trial], executor: Executor | None = None, progress: bool = False) -> list[dict]:
    """Rows of the trials, in order; ``executor``: where they run (default: a local pool)."""
    return list((executor or Executor()).map(run_trial, trials, ordered=True, progress=progress, unit="run"))


def study_base(snr: float) -> Scenario:
    """The paper's case with sensors at ``snr`` on both top signals: what the rock studies' networks are trained
    on, at the SNR of the records they then read (``snr`` is part of the sweep, so of the network's cache key)."""
    return paper_case().with_overrides({"sensors.snr_top_force": snr, "sensors.snr_top_velocity": snr})


def train_network(
    base: Scenario,
    runs: int,
    seed: int,
    executor: Executor | None,
    out: Path,
    well_uncertainty: float = 0.0,
    name: str = "network.joblib",
) -> str | None:
    """Algorithm 3's network for the base scenario's well (:func:`cosim.batch.network_training.train_for_well`:
    ``runs`` simulations varying eps and w_f, and with ``well_uncertainty`` the well, at the base scenario's
    sensors; cached on disk), saved as ``out/name``; its absolute path (workers, e.g. a Dask cluster's, may run in
    another directory), or None when runs is 0 (the column is then "not available")."""
    if runs == 0:
        return None
    import warnings

    from sklearn.exceptions import ConvergenceWarning

    from cosim.batch.network_training import train_for_well

    with warnings.catch_warnings():  # L-BFGS's iteration budget; the model's CV scores judge the fit
        warnings.simplefilter("ignore", ConvergenceWarning)
        model = train_for_well(base, runs, seed=seed, executor=executor, well_uncertainty=well_uncertainty)
    path = (out / name).resolve()
    model.save(path)
    return str(path)


def check_sizes(runs: int, snr: float, ml_runs: int = 0) -> None:
    """ValueError naming the first of the rock studies' sizes out of range (``snr``: finite, > 0; checked before
    any work, so that ``--snr inf`` is not found out after the network is trained)."""
    if runs < 1:
        raise ValueError(f"runs = {runs}: allowed >= 1")
    if ml_runs < 0:
        raise ValueError(f"ml_runs = {ml_runs}: allowed >= 0")
    if not (math.isfinite(snr) and snr > 0.0):
        raise ValueError(f"snr = {snr!r} (--snr): allowed a finite value > 0")


def summary(rows: list[dict], column: str) -> tuple[float, float, int]:
    """Mean and std (MPa, population std as the paper's) of a column over the runs that succeeded, and failures."""
    values = np.array([r[column] for r in rows], dtype=float)
    ok = values[np.isfinite(values)]
    if ok.size == 0:
        return math.nan, math.nan, values.size
    return float(np.mean(ok)), float(np.std(ok)), int(values.size - ok.size)
