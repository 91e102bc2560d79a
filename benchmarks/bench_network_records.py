"""Algorithm 3 on records unlike its training records, and online: prints figures, asserts nothing.

The network of the paper's case trained on 20 s records at 1 kHz (SNR 5,
``cosim.batch.network_training.train_for_well``, --train-runs simulations, cached), then:

* records of other lengths and rates: each rock (sand 11, sandstone 57, granite 175 MPa,
  w_f nominal) simulated once noise-free through the FMU at each (duration, rate), --runs
  SNR 5 noise draws of the sensors' model on its top signals; eps mean / std, its error, and
  how many the network refused;
* records of other wells (and drives) read as this one's (sandstone, 30 s at 976 Hz, 20 draws):
  refused, or what the network returns;
* the target case (30 s at 976 Hz) with networks fitted on the same training sweep from
  --network-seeds initial weights and CV splits (``random_state``): eps mean / std per seed
  over the --runs draws, and across seeds the mean and std of those means;
* online: :class:`estimators.spectral_online.SlidingSpectralEstimator` (the block of
  ``[estimators.network]``) on sand -> sandstone -> granite -> sand (40 s each, changes at 40,
  80, 120 s) at 976 Hz, noise-free and over --online-runs draws at SNR 5 on each rock's stretch: the
  time from each change until the estimate stays within 5 % of the new eps (its latency), of
  the mean estimate and per draw, the first time it is within 5 %, and the estimate's mean /
  std at the end of each rock.

Run: python benchmarks/bench_network_records.py [--runs 75] [--online-runs 20] [--train-runs 2000] [--network-seeds 1]
[--workers 2] [--skip-records]
"""

from __future__ import annotations

import argparse
import math
import warnings

import numpy as np
from sklearn.exceptions import ConvergenceWarning

from cosim.batch.executor import Executor
from cosim.batch.network_training import GRIDS, cache_key, default_ranges, fit_model, read_training_set, train_for_well
from cosim.engine.sensor import Sensor
from cosim.run.simulation import simulate
from cosim.run.summary import SETTLED
from cosim.scenarios.loader import Scenario, paper_case, paper_rocks
from estimators.metrics import settling_time
from estimators.spectral_online import SlidingSpectralEstimator
from fmu_models.build import cache_root

SNR = 5.0
#: (duration s, sample rate Hz) of the test records; the first is the training records'.
RECORDS = ((20.0, 1000.0), (30.0, 976.0), (30.0, 1000.0), (20.0, 976.0), (60.0, 500.0), (25.0, 1234.0))
#: Other wells and drives, as scenario overrides (lengths with the survey to the bit).
OTHERS = {
    "pipe length +10 %": {"string.sections.1.length": 1925.0, "survey.md": [0.0, 1000.0, 1600.0, 2175.0]},
    "pipe length -10 %": {"string.sections.1.length": 1575.0, "survey.md": [0.0, 1000.0, 1600.0, 1825.0]},
    "collar length +10 %": {"string.sections.2.length": 275.0, "survey.md": [0.0, 1000.0, 1600.0, 2025.0]},
    "pipe E +10 %": {"string.sections.1.youngs_modulus": 2.2e11},
    "pipe area +10 %": {"string.sections.1.area": 3.85e-3},
    "mud 1300 kg/m3": {"string.mud_density": 1300.0},
    "BHA mass +10 %": {"bha.mass": 33000.0},
    "pipe damping +50 %": {"string.sections.1.damping": 0.345},
    "drive 1.2 Hz": {"input.frequency": 1.2},
    "drive 5 kN": {"input.amplitude": 5000.0},
}
#: The online run: the rocks in turn, each for SEGMENT s.
SEQUENCE, SEGMENT, ONLINE_RATE = ("sand", "sandstone", "granite", "sand"), 40.0, 976.0


def noisy(t: np.ndarray, clean: dict[str, np.ndarray], rate: float, seed: tuple[int, ...]) -> list[np.ndarray]:
    """The top force and velocity as the scenario's sensors measure them (SNR 5 on the record), one draw."""
    return [
        Sensor(snr=SNR, rate=rate, seed=(*seed, k)).measure(t, clean[name])[1]
        for k, name in enumerate(("top_force", "top_velocity"))
    ]


def rock_run(base: Scenario, rock: str, duration: float, rate: float, overrides: dict | None = None):
    r = paper_rocks()[rock]
    return simulate(
        base.with_overrides(
            {
                "rock.name": r.name,
                "rock.intrinsic_energy": r.intrinsic_energy,
                "simulation.duration": duration,
                "simulation.step": 1.0 / rate,
                **(overrides or {}),
            }
        ),
        progress=False,
    )


def estimates(model, base: Scenario, result, rate: float, runs: int, seed: int) -> tuple[np.ndarray, list[str]]:
    """eps (MPa) of each noise draw the network answers, and the refusals' messages."""
    t, answered, refused = result.signals["t"], [], []
    for k in range(runs):
        try:
            answered.append(model.predict_measurements(t, *noisy(t, result.sampled, rate, (seed, k)))[0])
        except ValueError as e:
            refused.append(str(e))
    return np.array(answered) / 1e6, refused


def records(model, base: Scenario, runs: int) -> None:
    print(f"\nrecords of other lengths and rates, SNR {SNR:g}, {runs} draws each: eps mean / std MPa (error)")
    for duration, rate in RECORDS:
        for name, rock in paper_rocks().items():
            eps, refused = estimates(model, base, rock_run(base, name, duration, rate), rate, runs, 7)
            true = rock.intrinsic_energy / 1e6
            print(
                f"  {duration:5.1f} s {rate:6.0f} Hz {name:9s} {eps.mean():7.2f} / {eps.std():5.2f} "
                f"({100 * (eps.mean() / true - 1):+5.1f} %, std {100 * eps.std() / true:4.1f} %), refused "
                f"{len(refused)}",
                flush=True,
            )
    print("\nrecords of other wells and drives read as the paper's (sandstone, 30 s at 976 Hz, 20 draws)")
    for label, overrides in OTHERS.items():
        result = rock_run(base, "sandstone", 30.0, 976.0, overrides)
        if not result.summary()["bit_drilling"][0]:
            print(f"  {label:20s} the bit does not drill")
            continue
        eps, refused = estimates(model, base, result, 976.0, 20, 9)
        answer = f", the others {eps.mean():.1f} / {eps.std():.1f} MPa" if eps.size else ""
        reason = f" ({refused[0][:80]}...)" if refused else ""
        print(f"  {label:20s} refused {len(refused):2d}/20{answer}{reason}", flush=True)


def network_seeds(model, base: Scenario, train_runs: int, seeds: int, runs: int, workers: int) -> None:
    """The target case by networks of other random states fitted on the cached training sweep of ``model``."""
    entry = cache_root() / "spectral-ml" / cache_key(base, train_runs, 0, default_ranges(base), False)
    data = read_training_set(entry / "training")
    duration, rate = RECORDS[1]
    results = {name: rock_run(base, name, duration, rate) for name in paper_rocks()}
    print(
        f"\n{duration:g} s at {rate:g} Hz, SNR {SNR:g}, {runs} draws, networks of random_state 0..{seeds - 1} on "
        "the same training sweep: eps mean / std MPa"
    )
    means = {name: [] for name in results}
    for seed in range(seeds):
        network = (
            model
            if seed == 0
            else fit_model(base, data, param_grid=GRIDS["standard"], random_state=seed, n_jobs=workers)
        )
        line = []
        for name, result in results.items():
            eps, refused = estimates(network, base, result, rate, runs, 7)
            means[name].append(eps.mean())
            line.append(f"{name} {eps.mean():.2f} / {eps.std():.2f} (refused {len(refused)})")
        print(
            f"  random_state {seed}: features {network.features_}, L-BFGS {network.iterations_} iterations; "
            + ", ".join(line),
            flush=True,
        )
    for name, rock in paper_rocks().items():
        m, true = np.array(means[name]), rock.intrinsic_energy / 1e6
        print(
            f"  across seeds {name:9s} {m.mean():7.2f} +- {m.std():5.2f} MPa ({100 * (m.mean() / true - 1):+.1f} %,"
            f" worst seed {100 * np.max(np.abs(m / true - 1)):.1f} %)"
        )


def stretch_noise(
    t: np.ndarray, clean: dict[str, np.ndarray], bounds: list[float], seed: tuple[int, ...]
) -> list[np.ndarray]:
    """The top force and velocity with white noise at SNR 5 on each rock's stretch of the record (sigma from
    the a_rms of that stretch's second half, steady drilling), one draw: the SNR of Table 3's records of each
    rock. The scenario's sensors take a_rms over the whole record, which across formations holds the steps of
    the rate of penetration (sand's 83 mm/s against granite's 7): the noise of a granite stretch would be at an
    SNR far below 5; and a stretch's whole a_rms holds its own step after the change (printed by :func:`online`)."""
    rng = np.random.default_rng(seed)
    edges = np.searchsorted(t, bounds)
    measured = []
    for name in ("top_force", "top_velocity"):
        signal = clean[name].copy()
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            sigma = np.std(clean[name][(lo + hi) // 2 : hi]) / math.sqrt(SNR)
            signal[lo:hi] += sigma * rng.standard_normal(hi - lo)
        measured.append(signal)
    return measured


def online(model, base: Scenario, runs: int, window: float | None) -> None:
    rocks = paper_rocks()
    changes = [{"time": SEGMENT * (k + 1), "name": name} for k, name in enumerate(SEQUENCE[1:])]
    scenario = base.with_overrides(
        {
            "rock": {"name": SEQUENCE[0], "changes": changes},
            "simulation.duration": SEGMENT * len(SEQUENCE),
            "simulation.step": 1 / ONLINE_RATE,
        }
    )
    result = simulate(scenario, progress=False)
    t = result.signals["t"]
    estimator = SlidingSpectralEstimator(model, scenario.step, window)
    times = [c["time"] for c in changes]
    spans = list(
        zip(times, [*times[1:], math.inf], [rocks[name].intrinsic_energy for name in SEQUENCE[1:]], strict=True)
    )
    ends = [int(np.searchsorted(t, c)) - 1 for c in [*times, t[-1] + scenario.step]]

    def track(force: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        estimator.reset()
        return np.array([estimator.update(f, v)[0] for f, v in zip(force, velocity, strict=True)])

    def stays(eps: np.ndarray) -> list[float]:
        return [settling_time(t, eps, target, c, end, SETTLED) for c, end, target in spans]

    print(
        f"\nonline, window {window or model.record_duration:g} s, estimate every 1 s, {' -> '.join(SEQUENCE)} at "
        f"{', '.join(f'{c:g}' for c in times)} s, {ONLINE_RATE:g} Hz; latency: from a change until the estimate "
        f"stays within {100 * SETTLED:g} % of the new eps (reaches: first within)"
    )
    clean = track(result.sampled["top_force"], result.sampled["top_velocity"])
    print(
        "  noise-free: latency "
        + ", ".join(f"{v:.1f}" for v in stays(clean))
        + " s; eps at the end of each rock "
        + ", ".join(f"{clean[i] / 1e6:.2f}" for i in ends)
        + " MPa"
    )
    bounds = [t[0], *times, t[-1] + scenario.step]
    edges = np.searchsorted(t, bounds)
    v = result.sampled["top_velocity"]
    print(
        "  top velocity a_rms of each rock's stretch against its second half's: "
        + ", ".join(
            f"{np.std(v[lo:hi]) / np.std(v[(lo + hi) // 2 : hi]):.3f}"
            for lo, hi in zip(edges[:-1], edges[1:], strict=True)
        )
    )
    draws = np.array([track(*stretch_noise(t, result.sampled, bounds, (11, k))) for k in range(runs)])
    mean = np.mean(draws, axis=0)
    per_draw = np.array([stays(eps) for eps in draws])
    first = np.array([[_first_within(t, eps, target, c, end) for c, end, target in spans] for eps in draws])
    print(
        f"  SNR {SNR:g} on each rock's stretch, {runs} draws; the mean estimate's latency "
        + ", ".join(f"{v:.1f}" for v in stays(mean))
        + " s"
    )
    for i, (change, name) in enumerate(zip(times, SEQUENCE[1:], strict=True)):
        settled, reached = per_draw[:, i][np.isfinite(per_draw[:, i])], first[:, i][np.isfinite(first[:, i])]
        print(
            f"    {SEQUENCE[i]} -> {name} at {change:g} s: per draw, latency {settled.mean():.1f} / "
            f"{settled.std():.1f} s ({runs - settled.size} never stay within {100 * SETTLED:g} %), reaches "
            f"{reached.mean():.1f} / {reached.std():.1f} s ({runs - reached.size} never)"
        )
    for i, name in enumerate(SEQUENCE):
        true, eps = rocks[name].intrinsic_energy / 1e6, draws[:, ends[i]] / 1e6
        print(
            f"    end of {name} ({true:g} MPa): {eps.mean():.2f} / {eps.std():.2f} MPa "
            f"({100 * (eps.mean() / true - 1):+.1f} %)"
        )


def _first_within(t: np.ndarray, eps: np.ndarray, target: float, start: float, end: float) -> float:
    """Time (s) from ``start`` to the first estimate within SETTLED of ``target`` before ``end``; NaN if none."""
    inside = np.flatnonzero((t >= start) & (t < end) & (np.abs(eps / target - 1.0) <= SETTLED))
    return float(t[inside[0]] - start) if inside.size else math.nan


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=75, help="noise draws per record (default 75)")
    ap.add_argument("--online-runs", type=int, default=20, help="noise draws of the online run (default 20)")
    ap.add_argument("--train-runs", type=int, default=2000, help="training simulations (default 2000, cached)")
    ap.add_argument("--network-seeds", type=int, default=1, help="networks of the target case (default 1)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--window", type=float, action="append", help="online window(s), s (default: the training's)")
    ap.add_argument("--skip-records", action="store_true", help="no records of other lengths, rates and wells")
    ap.add_argument("--skip-online", action="store_true", help="no online run")
    args = ap.parse_args()
    base = paper_case().with_overrides({"simulation.duration": 20.0})
    with warnings.catch_warnings():  # L-BFGS's iteration budget; the CV scores judge the fit
        warnings.simplefilter("ignore", ConvergenceWarning)
        model = train_for_well(base, args.train_runs, executor=Executor(args.workers))
    print(
        f"network: {args.train_runs} runs of 20 s at 1 kHz, features {model.features_}, CV R^2 "
        + ", ".join(f"{k} {v:.4f}" for k, v in model.cv_target_scores_.items())
        + f"; L-BFGS {model.iterations_} iterations ({'converged' if model.converged_ else 'at its budget'})"
    )
    if not args.skip_records:
        records(model, base, args.runs)
    if args.network_seeds > 1:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            network_seeds(model, base, args.train_runs, args.network_seeds, args.runs, args.workers)
    for window in [] if args.skip_online else args.window or [None]:
        online(model, base, args.online_runs, window)


if __name__ == "__main__":
    main()
