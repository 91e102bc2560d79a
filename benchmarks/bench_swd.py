"""Benchmark of Algorithm 1 (SWD) on the paper's case: prints figures, asserts nothing.

Per rock (sand, sandstone, granite), the paper's 100 receivers, SNR 5 on the top
signals and on every geophone channel, a fresh noise draw per estimate: the bit force
is reconstructed (Wiener smoother, kernels fitted once) from one noise-free 20 s
simulation of the rock, and ``SwdEstimator.fit`` is timed, wall and CPU (process)
time. The first estimate of the process is cold (it builds the CasADi solvers); the
others are warm (the same receiver count: the solvers are reused). Printed: cold and
warm times, their ratio, the warm time against the paper's 0.06 s and the project's
0.03 s target, the load average (the machine is shared: CPU time is the steadier
figure), and eps (31) mean / std against (31) of the true Vp, so speed is not bought
with accuracy.

Run: python benchmarks/bench_swd.py [--runs 20]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from cosim.engine.sensor import Sensor
from cosim.run.geophones import GeophoneArray
from cosim.scenarios.loader import paper_case, paper_rocks
from cosim.studies.noisy_trials import clean_run
from estimators.reconstruction import BitReconstructor
from estimators.rock_relations import intrinsic_energy_from_vp
from estimators.swd import BitPosition, SwdEstimator

SNR = 5.0
PAPER_TIME = 0.06
TARGET_TIME = 0.03


def timed(function) -> tuple[object, float, float]:
    """(function(), wall time s, CPU time s)."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = function()
    return result, time.perf_counter() - wall, time.process_time() - cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20, help="estimates per rock (default 20)")
    args = ap.parse_args()
    base = paper_case().with_overrides({"simulation.duration": 20.0})
    reconstructor = BitReconstructor(base.well, smoother="wiener").fit(np.arange(2) * base.step)  # the runs' step
    bit = BitPosition.of_well(base.well)
    times: list[tuple[float, float]] = []
    print(f"Algorithm 1, paper's case, 100 receivers, 3 s gathers at 1 kHz, SNR {SNR:g}, {args.runs} estimates a rock")
    for rock in paper_rocks().values():
        clean = clean_run(base, rock)
        eps = []
        for run in range(args.runs):
            top = [
                Sensor(snr=SNR, rate=1.0 / base.step, seed=(0, run, k)).measure(clean.t, signal)[1]
                for k, signal in enumerate((clean.top_force, clean.top_velocity))
            ]
            record = GeophoneArray(snr=SNR, seed=np.random.default_rng((0, run, 2))).record(
                bit, rock.vp, rock.vs, clean.bit_force, base.step
            )
            estimate = reconstructor.reconstruct(clean.t, *top)
            fitted, wall, cpu = timed(
                lambda record=record, estimate=estimate: SwdEstimator().fit(estimate.t, estimate.bit_force, record)
            )
            times.append((wall, cpu))
            eps.append(fitted.intrinsic_energy_ / 1e6)
        target = float(intrinsic_energy_from_vp(rock.vp)) / 1e6
        print(f"  {rock.name:9s} eps {np.mean(eps):7.2f} / {np.std(eps):.2f} MPa ((31) of the true Vp {target:.2f})")
    (cold_wall, cold_cpu), warm = times[0], np.array(times[1:])
    warm_wall, warm_cpu = np.median(warm, axis=0)
    print(f"cold (first estimate, builds the solvers): wall {cold_wall:.3f} s, CPU {cold_cpu:.3f} s")
    print(
        f"warm (median of {len(warm)}): wall {warm_wall:.4f} s (min {warm[:, 0].min():.4f}), "
        f"CPU {warm_cpu:.4f} s (min {warm[:, 1].min():.4f})"
    )
    print(
        f"cold / warm: wall {cold_wall / warm_wall:.1f}x, CPU {cold_cpu / warm_cpu:.1f}x; "
        f"warm CPU / paper's {PAPER_TIME:g} s: {warm_cpu / PAPER_TIME:.2f}, / target {TARGET_TIME:g} s: "
        f"{warm_cpu / TARGET_TIME:.2f}"
    )
    print(f"load average (1, 5, 15 min) on {os.cpu_count()} cores: {', '.join(f'{v:.1f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
