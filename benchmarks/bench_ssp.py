"""The exported SSP package in libcosim against our master on the same scenario: time and agreement.

The scenario is the paper's case drilling sandstone without sensor noise, with its streaming
reconstruction (the Observer FMU in the package), or with --torsion the top drive turning the string.
``drillcosim export-ssp`` writes the package; libcosim (``libcosimpy``) loads and runs it; our master
runs the scenario with held inputs (``[simulation] input_derivatives = false``, as an FMI master gives
them) and, for the record, with its default input derivatives. libcosim is timed reading the outputs
after every step from Python (as the comparison does) and alone (all steps in one call). Prints the
seconds of each and their ratios, and the largest differences of the plant outputs (relative to each
output's largest magnitude) and of the bit estimates.

    python benchmarks/bench_ssp.py [--duration 20] [--cells 500] [--torsion]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path[:0] = [str(Path(__file__).resolve().parents[1]), str(Path(__file__).resolve().parents[1] / "tests")]

from ssp_harness import run_ssp, time_ssp  # noqa: E402

from cosim.io.signals import BIT_AXIAL, BIT_TORSION  # noqa: E402
from cosim.run.simulation import recorded_outputs, simulate  # noqa: E402
from cosim.run.ssp_export import OBSERVER, PLANT, export_ssp  # noqa: E402
from cosim.scenarios.loader import load_scenario, parse_scenario  # noqa: E402
from scenario_helpers import small_data  # noqa: E402


def scenario(duration: float, cells: int, torsion: bool):
    data = small_data(duration, cells, {"torsion.enabled": torsion} if torsion else None)
    data.pop("sensors")
    data["estimators"] = {"streaming": load_scenario().data["estimators"]["streaming"]}
    return parse_scenario(data, "the paper's case in sandstone, noise-free, streaming reconstruction")


def relative(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / max |b| (0 where both are 0 throughout)."""
    scale = np.max(np.abs(b))
    return float(np.max(np.abs(a - b)) / scale) if scale > 0 else float(np.max(np.abs(a)))


def largest(difference: dict[str, float]) -> str:
    name = max(difference, key=difference.get)
    return f"{difference[name]:.2e} ({name})"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=20.0, help="s (default 20)")
    p.add_argument("--cells", type=int, default=500, help="grid cells (default 500)")
    p.add_argument("--torsion", action="store_true", help="with the torsion (the top drive turns the string)")
    p.add_argument("--repeat", type=int, default=3, help="runs of each, the fastest counts (default 3)")
    args = p.parse_args()
    chosen = scenario(args.duration, args.cells, args.torsion)
    steps = round(chosen.duration / chosen.step)
    outputs = recorded_outputs(chosen)
    estimates = [*BIT_AXIAL, *(BIT_TORSION if args.torsion else ())]
    read = {PLANT: list(dict.fromkeys(outputs.values())), OBSERVER: estimates}
    with tempfile.TemporaryDirectory() as tmp:
        began = time.perf_counter()
        package = export_ssp(chosen, Path(tmp) / "scenario.ssp")
        exported = time.perf_counter() - began
        runs = [run_ssp(package, read, steps) for _ in range(args.repeat)]
        alone = min((time_ssp(package, steps) for _ in range(args.repeat)), key=sum)
    packaged = min(runs, key=lambda r: r.seconds)
    holding = chosen.with_overrides({"simulation.input_derivatives": False})  # as the package holds them
    held = min((simulate(holding) for _ in range(args.repeat)), key=lambda r: r.wall_time)
    interpolated = simulate(chosen)

    def plant_difference(run) -> dict[str, float]:
        return {name: relative(packaged[PLANT][v], run.signals[name][1:]) for name, v in outputs.items()}

    estimate_difference = {}
    for name in estimates:
        streamed = held.streamed[f"{name}_estimate"][1:]
        valid = np.isfinite(streamed)
        estimate_difference[name] = relative(packaged[OBSERVER][name][valid], streamed[valid])
    print(f"{chosen.source}: {chosen.duration:g} s at {chosen.step:g} s, {chosen.cells} cells, torsion {args.torsion}")
    print(f"export-ssp (build or cache, zip): {exported:.3f} s")
    print(
        f"our master (simulate, held inputs): {held.wall_time:.3f} s; libcosim reading the outputs after every "
        f"step from Python: load {packaged.load_seconds:.3f} s + run {packaged.run_seconds:.3f} s = "
        f"{packaged.seconds:.3f} s, ratio libcosim / master {packaged.seconds / held.wall_time:.2f}; libcosim alone "
        f"(all steps in one call): {alone[0]:.3f} s + {alone[1]:.3f} s = {sum(alone):.3f} s, ratio "
        f"{sum(alone) / held.wall_time:.2f} (fastest of {args.repeat} each)"
    )
    print(f"plant outputs, max relative difference to the master with held inputs: {largest(plant_difference(held))}")
    print(f"  to the master's default run (input derivatives): {largest(plant_difference(interpolated))}")
    print(f"bit estimates, max relative difference to the streaming block: {largest(estimate_difference)}")


if __name__ == "__main__":
    main()
