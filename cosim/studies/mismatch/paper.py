"""The paper's protocol of the mismatch study (Table 4, section 6.2.4, estimation with a wrong model).

Case: the default scenario drilling sandstone (eps = 57 MPa), simulated once
noise-free with the TRUE parameters. In each of ``runs`` runs per disturbance d
(default 10, 20, 30 %), every physical parameter the estimators assume is multiplied
by its own factor 1 + u, u uniform in [-d, d] (seeded by (seed, d in %, run)):
:data:`cosim.studies.mismatch.wells.PERTURBED`, i.e. per section the length, E, rho, A and k; the BHA mass; the
bit radius, zeta and omega; every non-zero survey inclination; the mud density.
(The friction weight is not assumed: Algorithm 2 estimates it in C.) The estimators
then work as in Table 3 with that well: the reconstruction (kernels fitted per run),
Algorithm 2's bit balance, and Algorithm 1's bit position (from the wrong survey)
and wavelet (from the wrong reconstruction); the geophone data themselves come from
the true bit and rock.

The network (Algorithm 3) is "trained with the wrong model" in the paper: one training
sweep per perturbed well. We swap the roles, which gives the same mismatch between the
model and the truth at the cost of one simulation per run: the network is trained once
on the nominal well at the study's SNR (:func:`cosim.studies.noisy_trials.train_network` on
:func:`~cosim.studies.noisy_trials.study_base`, shared with ``rock-table`` at the same ``--snr``)
and estimates eps from a simulation of the run's perturbed well taken as the truth
(:func:`ml_mismatch_estimates`, one executor task per run; the perturbation
factors of run k are the ones the other two algorithms assume in run k). ``ml_runs = 0``
leaves the column out.

SNR: the paper's caption of Table 4 says 5, its text says 10; we follow the text
(``snr``, default 10), since it states the choice explicitly.

Files (:data:`FILES`, checked before the first run): ``runs.csv``, ``table4.csv``,
``table4.md``, ``table4.png``, ``network.joblib``.

It is one of the two protocols :func:`cosim.studies.mismatch.run_mismatch` runs (the other:
:mod:`cosim.studies.mismatch.user`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path

from cosim.batch.executor import Executor
from cosim.batch.worker_caches import frozen_options
from cosim.engine.sensor import Sensor
from cosim.io.models import network
from cosim.io.signals import TOP_AXIAL
from cosim.scenarios.loader import Scenario, paper_case, paper_rocks
from cosim.studies.mismatch.wells import PAPER_TABLE4, perturbation
from cosim.studies.noisy_trials import Trial, clean_run, run_trials, study_base, train_network
from cosim.studies.paper_tables import (
    algorithm_cells,
    markdown,
    plot_groups,
    reconstruction_text,
    write_runs_csv,
    write_table_csv,
)
from cosim.studies.table3_rocks import PaperTable
from estimators.well import Well

DISTURBANCES = (0.1, 0.2, 0.3)
#: The files the paper's protocol writes (the user's: :data:`cosim.studies.mismatch.user.FILES`).
FILES = ("runs.csv", "table4.csv", "table4.md", "table4.png", "network.joblib")


def scenario_with_well(base: Scenario, well: Well) -> Scenario:
    """``base`` with its well's parameters replaced by those of ``well`` (same number of sections); the survey
    described to the well's bit (:meth:`estimators.well.Survey.ending_at`: the same trajectory), since a
    perturbed length moves the bit."""
    survey = well.survey.ending_at(well.length)
    overrides: dict[str, object] = {
        "string.mud_density": well.mud_density,
        "string.gravity": well.gravity,
        "survey.md": list(survey.md),
        "survey.inclination_deg": [math.degrees(x) for x in survey.inclination],
    }
    tables = {
        "bha": well.bha,
        "bit": well.bit,
        "friction": well.friction,
        **{f"string.sections.{i}": s for i, s in enumerate(well.sections, start=1)},
    }
    for path, part in tables.items():
        for item in fields(part):
            value = getattr(part, item.name)
            if item.name != "name" and value is not None:
                overrides[f"{path}.{item.name}"] = value
    return base.with_overrides(overrides)


@dataclass(frozen=True)
class NetworkRun:
    """One run of the network's column: the nominal scenario, disturbance, seed, run, SNR, the network's file."""

    base: Scenario
    disturbance: float
    seed: int
    run: int
    snr: float
    model: str


def _label(disturbance: float) -> str:
    return f"{round(100 * disturbance)} %"


def network_run(task: NetworkRun) -> tuple[tuple[str, int], tuple[float, float, str]]:
    """((label, run), (eps MPa, wall time s, error)) of the network trained on the nominal well, on a noisy
    simulation (SNR ``snr`` on both top signals) of the run's perturbed well drilling sandstone; a record the
    network refuses (its features outside the training domain) gives NaN and the refusal."""
    from cosim.run.simulation import simulate

    rock = paper_rocks()["sandstone"]
    truth = scenario_with_well(task.base, perturbation(task.base.well, task.disturbance, task.seed, task.run))
    truth = truth.with_overrides({"rock.intrinsic_energy": rock.intrinsic_energy})
    result = simulate(truth, progress=False)
    t, sampled = result.signals["t"], result.sampled
    top = [
        Sensor(snr=task.snr, rate=1.0 / truth.step, seed=(task.seed, task.run, j, 7)).measure(t, sampled[name])[1]
        for j, name in enumerate(TOP_AXIAL)
    ]
    began = time.perf_counter()
    try:
        model = network(task.model)
        model.check_well(task.base.well)
        eps, _ = model.predict_measurements(t, *top)
    except ValueError as e:
        return (_label(task.disturbance), task.run), (math.nan, math.nan, f"ml: {e}; ")
    return (_label(task.disturbance), task.run), (eps / 1e6, time.perf_counter() - began, "")


def ml_mismatch_estimates(
    base: Scenario,
    model_path: str,
    disturbances: tuple[float, ...],
    runs: int,
    snr: float,
    seed: int,
    executor: Executor | None = None,
    progress: bool = False,
) -> dict[tuple[str, int], tuple[float, float, str]]:
    """(label, run) -> (eps MPa, wall time s, error) of :func:`network_run` for every disturbance and run."""
    tasks = [NetworkRun(base, d, seed, k, snr, model_path) for d in disturbances for k in range(runs)]
    return dict((executor or Executor()).map(network_run, tasks, progress=progress, unit="run"))


def mismatch_table(
    runs: int,
    snr: float,
    options: Mapping[str, object] | None = None,
    executor: Executor | None = None,
    seed: int = 0,
    disturbances: tuple[float, ...] = DISTURBANCES,
    ml_model: str | None = None,
    progress: bool = False,
) -> tuple[list[dict], list[dict]]:
    """(every run's row, one table row per disturbance); ml_model: the network's file, or None."""
    base = paper_case()
    clean = clean_run(base, paper_rocks()["sandstone"])
    frozen = frozen_options(options)
    trials = [
        Trial(clean, perturbation(base.well, d, seed, k), snr, seed, k, frozen, _label(d))
        for d in disturbances
        for k in range(runs)
    ]
    rows = run_trials(trials, executor, progress)
    if ml_model is not None:
        estimates = ml_mismatch_estimates(base, ml_model, disturbances, runs, snr, seed, executor, progress)
        for row in rows:
            row["ml_mpa"], row["ml_s"], refused = estimates[(row["label"], row["run"])]
            row["error"] += refused
    truth = clean.rock.intrinsic_energy / 1e6
    table = []
    for d in disturbances:
        mine = [r for r in rows if r["label"] == _label(d)]
        row = {"disturbance": _label(d), "true_mpa": truth, "runs": len(mine)}
        for algorithm in ("swd", "direct", "ml"):
            row.update(algorithm_cells(mine, algorithm, PAPER_TABLE4[d][algorithm], truth))
        table.append(row)
    return rows, table


def paper_protocol(
    out: Path,
    runs: int,
    snr: float,
    options: Mapping[str, object] | None,
    seed: int,
    ml_runs: int,
    executor: Executor,
    progress: bool,
) -> PaperTable:
    """The paper's protocol into ``out`` (checked by the caller): its rows, table, text and files."""
    network_file = train_network(study_base(snr), ml_runs, seed, executor, out)
    rows, table = mismatch_table(runs, snr, options, executor, seed, ml_model=network_file, progress=progress)
    write_runs_csv(out / "runs.csv", rows)
    write_table_csv(out / "table4.csv", table)
    text = (
        f"Table 4, the paper's protocol: sandstone (57 MPa), eps (MPa) mean / std over {runs} runs per "
        f"disturbance, SNR {snr:g}; {reconstruction_text(options)}\n\n" + markdown(table, "disturbance", "d")
    )
    (out / "table4.md").write_text(text)
    plot_groups(
        rows,
        "label",
        [r["disturbance"] for r in table],
        [r["true_mpa"] for r in table],
        [PAPER_TABLE4[d] for d in DISTURBANCES],
        out / "table4.png",
        f"Table 4, SNR {snr:g}",
    )
    written = [out / name for name in FILES if name != "network.joblib" or network_file]
    return PaperTable(rows, table, text, tuple(written))
