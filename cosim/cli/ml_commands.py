"""Algorithm 3 on the command line: ``drillcosim train-ml`` and ``drillcosim estimate ml``.

``train-ml SCENARIO -n RUNS -o MODEL``: the training sweep of :mod:`cosim.batch.network_training`
(kept beside the model in ``MODEL.training/``, resumed if interrupted; the runs of
another sweep there, e.g. of another well, are an error unless ``--overwrite``; the
scenario's ``[[rock.changes]]`` and ``[estimators]`` left out of the runs, with a note on
stderr), then the network; prints the feature set chosen, the CV R^2 (per feature set
and target) and the timings, and writes the model (joblib, with its well's fingerprint,
ranges and provenance) unless its CV R^2 is below :data:`cosim.batch.network_training.MIN_CV_R2`
(then only with ``--force``). An existing MODEL is replaced only with ``--overwrite``;
that, and enough runs for the folds (2 per fold), are checked before the first run.

``estimate ml MODEL MEASUREMENTS``: eps and w_f from a measurement file.
``--scenario`` names the well the measurements come from (the model refuses any
other); without it the model's own well is assumed. ``--json`` prints
``intrinsic_energy_mpa``, ``friction_weight`` (N), ``wall_time_s`` (features and
network) and ``reconstruction_time_s`` (0: none needed).
"""

from __future__ import annotations

import argparse
import sys

from cosim.cli.estimate_output import print_estimate
from cosim.cli.execution_options import add_execution_arguments, add_overwrite_argument, executor_from_args
from cosim.cli.registry import PROG, command
from cosim.cli.run_commands import add_set_argument, scenario_from_args


class _Renamed(argparse.Action):
    """An option that was renamed: a usage error naming the new name (one name per concept: eps is
    ``intrinsic_energy`` on the command line as in files and scenarios)."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        parser.error(f"{option_string} is renamed --intrinsic-energy-range (LOW HIGH, MPa)")


def _train_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML) of the well, input, record and sensors, or 'default'")
    p.add_argument("-n", "--runs", type=int, required=True, help="simulations in the training sweep")
    p.add_argument("-o", "--output", required=True, help="model file to write (joblib)")
    add_execution_arguments(p)
    add_overwrite_argument(p, "MODEL and the training runs of another sweep in MODEL.training")
    p.add_argument("--seed", type=int, default=0, help="seed of the sampling plan and of the sensor seeds")
    p.add_argument(
        "--intrinsic-energy-range",
        type=float,
        nargs=2,
        metavar=("LOW", "HIGH"),
        default=None,
        help="range of the rock's intrinsic specific energy eps, MPa (default 5 250, log-uniform)",
    )
    p.add_argument("--eps-range", nargs="*", action=_Renamed, help=argparse.SUPPRESS)
    p.add_argument(
        "--friction-range",
        type=float,
        nargs=2,
        metavar=("LOW", "HIGH"),
        default=None,
        help="friction weight range, N (default 0.5 to 1.03 times the scenario's)",
    )
    p.add_argument("--noise-free", action="store_true", help="train on noise-free top signals (default: measured)")
    p.add_argument(
        "--grid",
        default="standard",
        help="hyper-parameter grid, a name in cosim.batch.network_training.GRIDS (default standard)",
    )
    p.add_argument("--cv", type=int, default=5, help="cross-validation folds (default 5; at least 2 runs per fold)")
    p.add_argument(
        "--force",
        action="store_true",
        help="write the model even when its CV R^2 is below 0.5 (cosim.batch.network_training.MIN_CV_R2)",
    )
    add_set_argument(p)


@command("train-ml", "Algorithm 3: train the spectral network on a sweep of simulations of one well", _train_args)
def train_ml(args: argparse.Namespace) -> int:
    # imported in the handler: ``drillcosim --help`` imports every command module, and this imports numpy,
    # scikit-learn and the executor (the CLI's start-up budget, benchmarks/bench_cli.py)
    from cosim.batch.network_training import TrainingRanges, default_ranges, save_training, train_file

    executor = executor_from_args(args)
    scenario = scenario_from_args(args)
    default = default_ranges(scenario)
    ranges = TrainingRanges(
        tuple(1e6 * e for e in args.intrinsic_energy_range)
        if args.intrinsic_energy_range
        else default.intrinsic_energy,
        tuple(args.friction_range) if args.friction_range else default.friction_weight,
    )
    training = train_file(
        scenario,
        args.runs,
        args.output,
        args.seed,
        ranges,
        executor,
        args.noise_free,
        args.grid,
        args.cv,
        args.overwrite,
        progress=sys.stderr.isatty(),
        on_note=lambda text: print(f"{PROG}: train-ml: {text}", file=sys.stderr),
    )
    _report_training(training.model, training.path, training.wall_time)
    for warning in save_training(training, args.force):
        print(f"{PROG}: warning: {warning}", file=sys.stderr)
    return 0


def _report_training(model, out, total: float) -> None:
    """The training's figures (stdout): runs used, timings, the features chosen, the CV R^2 per feature set."""
    info = model.provenance
    print(
        f"{out}: {info['runs_used']} of {info['runs']} runs used ({info['runs_failed']} failed, "
        f"{info['runs_lifting_off']} lifting off), sweep {info['sweep_wall_time_s']:.1f} s "
        f"({info['runs_per_minute']:.0f} runs/min), network {model.fit_time_:.1f} s, total {total:.1f} s"
    )
    print(
        f"features {', '.join(model.features_)}; CV R^2 {model.cv_score_:.4f} ("
        + ", ".join(f"{t} {s:.4f}" for t, s in model.cv_target_scores_.items())
        + "); L-BFGS "
        + (
            f"converged in {model.iterations_} iterations"
            if model.converged_
            else f"stopped at its budget of {model.max_iter} iterations (the CV scores judge the fit)"
        )
    )
    for features, scores in model.feature_set_target_scores_.items():
        print(f"  {len(features)} features: " + ", ".join(f"{t} {s:.4f}" for t, s in scores.items()))


def _ml_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", help="model file written by drillcosim train-ml")
    p.add_argument(
        "measurements",
        help="measurement file (CSV): t,top_force,top_velocity[,bit_force,bit_velocity]"
        "[,top_torque,top_angular_velocity] (the top torque for a model trained with torsion)",
    )
    p.add_argument(
        "--scenario",
        default=None,
        help="scenario (TOML, or 'default') whose well the measurements come from (default: the model's)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


@command(
    "estimate ml", "Algorithm 3: eps and w_f from the top signals' spectra by a network trained with train-ml", _ml_args
)
def estimate_ml(args: argparse.Namespace) -> int:
    from cosim.run.analysis import estimate_ml_file  # here: it imports numpy (drillcosim --help's start-up)

    print_estimate(estimate_ml_file(args.model, args.measurements, args.scenario).as_json(), args.json)
    return 0
