"""Processor time per sample of the online estimators, fed one sample at a time (the main job's streamed blocks).

    python benchmarks/bench_online.py [--samples 20000] [--repeat 5]

On the paper's well at 1 kHz, bit signals of a 1 Hz drive (the bit velocity 20 +- 6 mm/s, the bit turning at
10 rad/s, the forces of a 57 MPa rock): Algorithm 2 online (``OnlineDirectEstimator.update``: the band-pass, psi
and the window's sums), its joint form with the torsion (``OnlineJointDirectEstimator.update``), and the
streaming reconstruction from the top signals (``StreamingReconstructor.update``, the top signals of the same
drive). The best of --repeat runs (the machine is shared; the best is the least disturbed), in us a sample, by
the process's processor time.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cosim.scenarios.loader import load_scenario
from estimators import OnlineDirectEstimator, OnlineJointDirectEstimator
from estimators.reconstruction import StreamingReconstructor

DT = 1e-3


def per_sample(feed, samples: int, repeat: int) -> float:
    """Best processor time (us) per sample of ``repeat`` calls of ``feed()``, which takes ``samples`` samples."""
    best = float("inf")
    for _ in range(repeat):
        began = time.process_time()
        feed()
        best = min(best, time.process_time() - began)
    return 1e6 * best / samples


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=20000)
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    well = load_scenario().well
    t = DT * np.arange(args.samples)
    velocity = 0.02 + 0.006 * np.sin(2 * np.pi * t)
    omega = 10.0 + 0.05 * np.sin(2 * np.pi * 0.7 * t)
    depth = velocity / omega
    a, bit, bha = well.bit.radius, well.bit, well.bha
    force = bha.mass * np.gradient(velocity, DT) - well.bha_weight() + 7e4 + a * bit.zeta * 57e6 * depth
    torque = bha.inertia * np.gradient(omega, DT) + 0.5 * a * a * 57e6 * depth + 0.5 * bit.mu_gamma * a * 7e4
    bit_samples = list(zip(force.tolist(), velocity.tolist(), strict=True))
    joint_samples = list(zip(force.tolist(), velocity.tolist(), torque.tolist(), omega.tolist(), strict=True))
    top_samples = list(zip((-855e3 + 1e4 * np.sin(2 * np.pi * t)).tolist(), velocity.tolist(), strict=True))
    direct = OnlineDirectEstimator(well, DT)
    joint = OnlineJointDirectEstimator(well, DT, window=4.0)
    streaming = StreamingReconstructor(well, DT, cutoff="auto").reset()

    def feed(estimator, rows):
        def run() -> None:
            estimator.reset()
            for row in rows:
                estimator.update(*row)

        return run

    print(f"online estimators, {args.samples} samples at {1 / DT:g} Hz, best of {args.repeat}")
    for name, estimator, rows in (
        ("Algorithm 2 online (direct)", direct, bit_samples),
        ("Algorithm 2 online, joint with torsion", joint, joint_samples),
        ("streaming reconstruction", streaming, top_samples),
    ):
        print(f"  {name:40s} {per_sample(feed(estimator, rows), args.samples, args.repeat):8.2f} us a sample")


if __name__ == "__main__":
    main()
