"""The user's protocol of the mismatch study (Table 4 as a user meets it): :func:`user_protocol`.

The truth is the nominal well drilling sandstone as in Table 3 (the paper's case, its 1 Hz
drive, noise at ``snr`` on every signal); the well the estimators are given is off, in run k at
disturbance d, by the same independent factors 1 + u, u ~ U[-d, d], as in the paper's protocol
(:func:`cosim.studies.mismatch.wells.perturbed_well`, the same seeds: run k assumes the same
well in both protocols). Each run gives:

* ``swd``, ``direct``: Algorithms 1 and 2 with the given well, as in the paper's protocol;
* ``swd_cal``, ``direct_cal``: the same after calibrating the given well
  (:class:`estimators.calibration.WellCalibrator`, ``uncertainty`` d / sqrt(3), the standard
  deviation of U[-d, d]) on a calibration record of the true well and rock (a PRBS on the hook
  load, :data:`CALIBRATION_DRIVE`, :data:`CALIBRATION_PERIODS` periods, noise at ``snr``, a fresh
  draw per run), made before the Table 3 record; ``cal``: the calibration's own eps,
  K omega / (a zeta) with the given bit;
* ``ml``: the network trained with the same uncertainty (one training sweep per d, the well's
  parameters drawn in [1 - d, 1 + d] per run: :func:`cosim.batch.network_training.training_sweep` with
  ``well_uncertainty`` d, at the study's SNR), on the Table 3 record; it is given no well.

A second group at the smallest d perturbs only what the top signals can see and the
reconstruction needs (:data:`STRING_ONLY`: per section E, rho, A, k and the BHA mass; the
lengths, the survey, the mud and the bit exact), which separates what calibration can repair
from what no top signal can tell (the bit's a, zeta, omega scale Algorithm 2's eps; the lengths
and the survey place SWD's source).

Targets: at d = 10 %, each estimator's mean within :data:`MEAN_TARGET` of 57 MPa and
its standard deviation at most half the paper's; every table row says which are met.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import numpy as np

from cosim.batch.executor import Executor
from cosim.batch.worker_caches import frozen_options
from cosim.scenarios.loader import Scenario, paper_case, paper_rocks
from cosim.studies.mismatch.wells import PAPER_TABLE4, perturbation
from cosim.studies.noisy_trials import (
    CalibrationTask,
    Trial,
    clean_run,
    rock_scenario,
    run_trials,
    study_base,
    train_network,
)
from cosim.studies.paper_tables import algorithm_cells, markdown, plot_groups, write_runs_csv, write_table_csv
from estimators.well import Rock, Well

#: The PRBS on the hook load of the calibration record (the mean is the study's): 2.5 kN keeps the bit
#: drilling in sandstone (``study calibration-drive`` prints the least bit velocity); a 20 ms clock puts its power up to
#: about 20 Hz, a 10 ms half-cosine ramp keeps the force smooth; period 511 x 20 ms = 10.22 s.
CALIBRATION_DRIVE = {"kind": "prbs", "amplitude": 2.5e3, "clock": 0.02, "register": 9, "ramp": 0.01}
#: Periods of the calibration record (its first ~50 s are the start-up transient the calibrator skips).
CALIBRATION_PERIODS = 10
#: The second group's perturbed values (see the module docstring) and its disturbances.
STRING_ONLY = ("youngs_modulus", "density", "area", "damping")
STRING_ONLY_DISTURBANCES = (0.1,)
#: The target on the mean, relative to the truth.
MEAN_TARGET = 0.05
#: The algorithms' columns, their titles, and the paper's column each is held against.
ALGORITHMS = {
    "swd": ("SWD (Alg. 1)", "swd"),
    "swd_cal": ("SWD calibrated", "swd"),
    "direct": ("direct (Alg. 2)", "direct"),
    "direct_cal": ("direct calibrated", "direct"),
    "ml": ("network (Alg. 3)", "ml"),
    "cal": ("calibration's K", None),
}
#: The files this protocol writes (the networks as ``user_network_<d %>.joblib``).
FILES = ("user_runs.csv", "user_table4.csv", "user_table4.md", "user_table4.png")


def network_files(disturbances: tuple[float, ...]) -> tuple[str, ...]:
    return tuple(f"user_network_{round(100 * d)}.joblib" for d in disturbances)


def perturbed_string(well: Well, disturbance: float, rng: np.random.Generator) -> Well:
    """``well`` with each section's E, rho, A, k and the BHA mass times its own 1 + u, u ~ U[-d, d]."""

    def factor() -> float:
        return 1.0 + rng.uniform(-disturbance, disturbance)

    sections = tuple(replace(s, **{name: getattr(s, name) * factor() for name in STRING_ONLY}) for s in well.sections)
    return replace(well, sections=sections, bha=replace(well.bha, mass=well.bha.mass * factor()))


def calibration_scenario(base: Scenario, duration: float | None = None) -> Scenario:
    """``base`` under :data:`CALIBRATION_DRIVE` about its own mean top force, for :data:`CALIBRATION_PERIODS`
    periods (or ``duration`` s)."""
    period = (2 ** CALIBRATION_DRIVE["register"] - 1) * CALIBRATION_DRIVE["clock"]
    drive = {**CALIBRATION_DRIVE, "mean": base.top_force_source().steady_level}
    return base.with_overrides({"input": drive, "simulation.duration": duration or CALIBRATION_PERIODS * period})


def calibration_record(base: Scenario, rock: Rock) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The noise-free calibration record of ``base`` drilling ``rock`` (one FMU run): t (s), top force (N),
    top velocity (m/s)."""
    from cosim.run.simulation import simulate

    result = simulate(calibration_scenario(rock_scenario(base, rock)), progress=False)
    return result.signals["t"], result.sampled["top_force"], result.sampled["top_velocity"]


def _label(disturbance: float, group: str) -> str:
    return f"{round(100 * disturbance)} %" + (", string only" if group == "string" else "")


def user_table(
    runs: int,
    snr: float,
    options: Mapping[str, object] | None = None,
    executor: Executor | None = None,
    seed: int = 0,
    disturbances: tuple[float, ...] = (0.1, 0.2, 0.3),
    ml_models: Mapping[float, str] | None = None,
    string_only: tuple[float, ...] = STRING_ONLY_DISTURBANCES,
    progress: bool = False,
) -> tuple[list[dict], list[dict]]:
    """(every run's row, one table row per group); ml_models: disturbance -> the network's file."""
    base = paper_case()
    rock = paper_rocks()["sandstone"]
    clean = clean_run(base, rock)
    frozen = frozen_options(options)
    record = calibration_record(base, rock)
    calibration = {d: CalibrationTask(*record, uncertainty=d / math.sqrt(3.0)) for d in {*disturbances, *string_only}}
    groups = [(d, "all") for d in disturbances] + [(d, "string") for d in string_only]
    trials = []
    for d, group in groups:
        for k in range(runs):
            if group == "all":
                assumed = perturbation(base.well, d, seed, k)
                model = (ml_models or {}).get(d)
            else:
                assumed = perturbed_string(base.well, d, np.random.default_rng((seed, round(100 * d), k, 1)))
                model = None
            trials.append(Trial(clean, assumed, snr, seed, k, frozen, _label(d, group), model, calibration[d]))
    rows = run_trials(trials, executor, progress)
    truth = rock.intrinsic_energy / 1e6
    table = []
    for d, group in groups:
        mine = [r for r in rows if r["label"] == _label(d, group)]
        row = {"disturbance": _label(d, group), "true_mpa": truth, "runs": len(mine)}
        for name, (_, paper) in ALGORITHMS.items():
            reference = PAPER_TABLE4[d][paper] if paper and d in PAPER_TABLE4 else (math.nan, math.nan)
            row.update(algorithm_cells(mine, name, reference, truth, missing=_missing(name, group)))
            row[f"{name}_target"] = _target(row, name, truth)
        row.update(_calibration_errors(mine))
        table.append(row)
    return rows, table


def _missing(name: str, group: str) -> str:
    if name == "ml" and group == "string":
        return "the network is given no well: as the row with all parameters perturbed"
    return "not available: no network trained for this study (--ml-runs 0)"


def _target(row: dict, name: str, truth: float) -> str:
    """Whether the algorithm meets the study's target: mean within 5 % of the truth and std at most half the
    paper's ("met", "missed: ...", or "" where there is no estimate or no paper value)."""
    mean, std, paper = row.get(f"{name}_mean"), row.get(f"{name}_std"), row.get(f"{name}_paper_std")
    if mean is None or not np.isfinite(mean) or paper is None or not np.isfinite(paper):
        return ""
    missed = []
    if abs(mean - truth) > MEAN_TARGET * truth:
        missed.append(f"mean {100 * (mean / truth - 1):+.1f} %")
    if std > 0.5 * paper:
        missed.append(f"std {std / paper:.2f} x the paper's")
    return "met" if not missed else "missed: " + ", ".join(missed)


def _calibration_errors(rows: list[dict]) -> dict:
    """Per model parameter, the rms error (%) of the given and of the calibrated value against the truth."""
    out = {}
    names = sorted({k[4:-4] for r in rows for k in r if k.startswith("cal_") and k.endswith("_pct")})
    for name in names:
        for kind in ("assumed", "cal"):
            values = np.array([r.get(f"{kind}_{name}_pct", math.nan) for r in rows], dtype=float)
            out[f"{kind}_{name}_rms_pct"] = (
                float(np.sqrt(np.nanmean(values**2))) if np.isfinite(values).any() else math.nan
            )
    return out


def user_text(table: list[dict], runs: int, snr: float, reconstruction: str) -> str:
    """The protocol's tables as Markdown: the estimators beside the paper's, the targets, the calibration."""
    titles = {name: title for name, (title, _) in ALGORITHMS.items()}
    lines = [
        f"Table 4, the user's protocol: the truth is the nominal well drilling sandstone (57 MPa) as in Table "
        f'3; the estimators are given a well with every parameter off by its own factor in [-d, d] ("string '
        f'only": E, rho, A, k per section and the BHA mass). eps (MPa) mean / std over {runs} runs, SNR '
        f"{snr:g}; calibration on a PRBS record of the true well; {reconstruction}\n",
        markdown(table, "disturbance", "d", algorithms=list(ALGORITHMS), titles=titles),
        "\nTargets (mean within 5 % of 57 MPa, std at most half the paper's):\n",
    ]
    for row in table:
        verdicts = [f"{titles[name]} {row[f'{name}_target']}" for name in ALGORITHMS if row.get(f"{name}_target")]
        lines.append(f"- {row['disturbance']}: " + "; ".join(verdicts))
    names = sorted({k[8:-8] for row in table for k in row if k.startswith("assumed_") and k.endswith("_rms_pct")})
    lines.append("\nCalibration, rms error against the true well (%), given -> calibrated:\n")
    lines.append("| d | " + " | ".join(names) + " |")
    lines.append("|" + "---|" * (len(names) + 1))
    for row in table:
        cells = [f"{row[f'assumed_{n}_rms_pct']:.2f} -> {row[f'cal_{n}_rms_pct']:.3f}" for n in names]
        lines.append(f"| {row['disturbance']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def user_protocol(
    out: Path,
    runs: int,
    snr: float,
    options: Mapping[str, object] | None,
    seed: int,
    ml_runs: int,
    executor: Executor,
    disturbances: tuple[float, ...],
    reconstruction: str,
    progress: bool = False,
) -> tuple[list[dict], list[dict], str, list[Path]]:
    """The protocol's files in ``out`` (checked by the caller): rows, table, text, files written."""
    models = {}
    for d, name in zip(disturbances, network_files(disturbances), strict=True):
        path = train_network(study_base(snr), ml_runs, seed, executor, out, well_uncertainty=d, name=name)
        if path is not None:
            models[d] = path
    rows, table = user_table(runs, snr, options, executor, seed, disturbances, models, progress=progress)
    write_runs_csv(out / "user_runs.csv", rows)
    write_table_csv(out / "user_table4.csv", table)
    text = user_text(table, runs, snr, reconstruction)
    (out / "user_table4.md").write_text(text)
    plot_groups(
        rows,
        "label",
        [r["disturbance"] for r in table],
        [r["true_mpa"] for r in table],
        [PAPER_TABLE4.get(_disturbance(r["disturbance"]), PAPER_TABLE4[0.1]) for r in table],
        out / "user_table4.png",
        f"Table 4, the user's protocol, SNR {snr:g}",
        algorithms=ALGORITHMS,
    )
    written = [out / name for name in FILES] + [Path(models[d]) for d in disturbances if d in models]
    return rows, table, text, written


def _disturbance(label: str) -> float:
    return float(label.split(" %")[0]) / 100.0
