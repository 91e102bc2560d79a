"""Algorithm 3 at full size: training throughput, held-out R^2, feature sets, noise, Table 3's ML column.

On the default scenario (paper case, 20 s, 500 cells, 1 ms, SNR 5 sensors):
a training sweep of --runs simulations (Latin hypercube, :mod:`cosim.batch.network_training`'s
default ranges, a sensor seed per run), a held-out sweep of --held-out runs (another
seed), and the three rocks of Table 3 (sand 11, sandstone 57, granite 175 MPa, w_f
nominal, --rock-runs sensor seeds each). Prints runs/minute, the network's training
time, the CV R^2 per feature set and target, held-out R^2, and mean / std of eps per
rock for a network trained on noisy features and one trained on noise-free features
(same hyper-parameters), both tested on SNR 5 data. Sweeps are kept (and resumed)
under out/ml-bench/.

    python benchmarks/bench_spectral_ml.py [--runs 5000] [--held-out 500] [--rock-runs 75] [--workers 2] [--partial]

--partial trains on the runs of the training sweep finished so far (an interrupted
sweep, e.g. one stopped at a time budget: a random subset of its plan).
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from sklearn.exceptions import ConvergenceWarning
from sklearn.metrics import r2_score

from cosim.batch.executor import Executor
from cosim.batch.network_training import GRIDS, fit_model, read_training_set, training_base, training_set
from cosim.batch.sweep import Parameter, Sweep, run_sweep
from cosim.scenarios.loader import load_scenario
from estimators.spectral_ml import FEATURE_NAMES, TARGETS

OUT = Path(__file__).resolve().parents[1] / "out" / "ml-bench"
ROCKS = {"sand": 11e6, "sandstone": 57e6, "granite": 175e6}


def rock_features(scenario, runs: int, executor: Executor) -> dict[str, np.ndarray]:
    """Features of the measured top signals per rock, sensor seeds 10**6 + i (none used in training)."""
    sweep = Sweep(
        training_base(scenario)[0],
        [
            Parameter("rock.intrinsic_energy", values=tuple(ROCKS.values())),
            Parameter("sensors.seed", values=tuple(10**6 + i for i in range(runs))),
        ],
        row_function="cosim.batch.network_training:drive_feature_row",
    )
    table = pq.read_table(run_sweep(sweep, OUT / f"rocks-{runs}", executor, resume=True)).to_pydict()
    eps = np.asarray(table["rock.intrinsic_energy"])
    X = np.column_stack([table[name] for name in FEATURE_NAMES])
    return {rock: X[eps == value] for rock, value in ROCKS.items()}


def report(name: str, model, held_out, rocks: dict[str, np.ndarray]) -> None:
    r2 = r2_score(held_out.targets, model.predict(held_out.features), multioutput="raw_values")
    print(f"\n{name}: fit {model.fit_time_:.1f} s, features {model.features_}, {model.best_params_}")
    print(f"  CV R^2 {model.cv_score_:.4f} ({', '.join(f'{t} {s:.4f}' for t, s in model.cv_target_scores_.items())})")
    print(f"  held-out ({held_out.targets.shape[0]} runs, SNR 5) R^2: eps {r2[0]:.4f}, w_f {r2[1]:.4f}")
    for rock, X in rocks.items():
        predicted = model.predict(X)
        eps, wf = predicted[:, 0] / 1e6, predicted[:, 1] / 1e3
        print(
            f"  {rock:9s} (eps {ROCKS[rock] / 1e6:g} MPa, {len(X)} runs): "
            f"eps {eps.mean():.1f} / {eps.std():.1f} MPa, w_f {wf.mean():.2f} / {wf.std():.2f} kN"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5000)
    ap.add_argument("--held-out", type=int, default=500)
    ap.add_argument("--rock-runs", type=int, default=75)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cv", type=int, default=3)
    ap.add_argument("--partial", action="store_true", help="use the finished runs of the training sweep only")
    args = ap.parse_args()
    scenario = load_scenario()
    executor = Executor(args.workers)
    rocks = rock_features(scenario, args.rock_runs, executor)
    held_out = training_set(scenario, args.held_out, OUT / f"held-out-{args.held_out}", seed=1, executor=executor)
    began = time.perf_counter()
    train_dir = OUT / f"train-{args.runs}"
    if args.partial:
        data = read_training_set(train_dir)
    else:
        data = training_set(scenario, args.runs, train_dir, seed=0, executor=executor)
    print(
        f"training sweep: {data.runs} of {args.runs} runs ({data.failed} failed, {data.lifting_off} lifting off), "
        f"{time.perf_counter() - began:.0f} s this call, "
        f"{60 * (data.runs - data.resumed) / data.wall_time:.0f} runs/min with {args.workers} workers "
        f"({data.resumed} runs resumed)"
    )
    with warnings.catch_warnings():  # judged by held-out R^2, not by L-BFGS's iteration budget
        warnings.simplefilter("ignore", ConvergenceWarning)
        noisy = fit_model(scenario, data, param_grid=GRIDS["standard"], cv=args.cv, n_jobs=args.workers)
        print("CV R^2 by feature set (noisy training):")
        for features, scores in noisy.feature_set_target_scores_.items():
            print(f"  {len(features)} features {features}: " + ", ".join(f"{t} {scores[t]:.4f}" for t in TARGETS))
        report("trained on SNR 5 features", noisy, held_out, rocks)
        best = {k: [v] for k, v in noisy.best_params_.items()}
        clean = fit_model(scenario, data, noise_free=True, param_grid=best, cv=args.cv, n_jobs=args.workers)
        report("trained on noise-free features", clean, held_out, rocks)


if __name__ == "__main__":
    main()
