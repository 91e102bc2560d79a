"""Held inputs against interpolated ones on the default scenario: what ``[simulation] input_derivatives`` changes.

An SSP package (``drillcosim export-ssp``) runs in an FMI master that holds the plant's inputs over each
communication step; ``drillcosim run`` by default gives the plant its inputs' slopes too (FMI 2 input
interpolation). Runs the embedded default scenario without its sensors and estimators (the plant alone,
noise-free) both ways and prints, per signal, the rms and the largest |held - interpolated| and the rms over the
signal's standard deviation.

    python benchmarks/bench_held_inputs.py [--duration 60]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path[:0] = [str(Path(__file__).resolve().parents[1])]

from cosim.run.simulation import simulate  # noqa: E402
from cosim.scenarios.loader import load_scenario, parse_scenario  # noqa: E402

SIGNALS = {"bit_force": "N", "bit_velocity": "m/s", "top_force": "N", "top_velocity": "m/s"}


def main() -> None:
    default = load_scenario()
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=default.duration, help=f"s (default {default.duration:g})")
    args = p.parse_args()
    data = {k: v for k, v in default.data.items() if k not in ("sensors", "estimators")}
    data["simulation"] = {**data["simulation"], "duration": args.duration}
    interpolating = parse_scenario(data, "the default scenario, noise-free, without estimators")
    interpolated = simulate(interpolating).signals
    held = simulate(interpolating.with_overrides({"simulation.input_derivatives": False})).signals
    print(
        f"{interpolating.source}: {interpolating.duration:g} s at {interpolating.step:g} s, "
        f"{interpolating.cells} cells; held minus interpolated inputs:"
    )
    for name, unit in SIGNALS.items():
        difference = held[name] - interpolated[name]
        rms = float(np.sqrt(np.mean(difference**2)))
        std = float(np.std(interpolated[name]))
        print(
            f"{name}: rms {rms:.3g} {unit}, max {np.max(np.abs(difference)):.3g} {unit}, "
            f"std of the signal {std:.4g} {unit}, rms / std {rms / std:.2e}"
        )


if __name__ == "__main__":
    main()
