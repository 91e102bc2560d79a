"""The FMU's hot loops against the machine's limits, in one run.

    python benchmarks/bench_machine.py [--duration 20] [--repeat 5] [--cells-fit 100 500 2000] [--against REVISION]

Compiles and runs benchmarks/machine_limits.c (the C compiler of the FMU's build, its -O3 and ISO C
mode): the bandwidth of a triad over arrays from L1-sized to DRAM-sized, the rate of unfused
multiplies and adds in the widest vectors, the core clock. Then times the FMU of bench_fmu.py with
torsion and the paper's side friction at 500 cells (one doStep, best of --repeat, CPU time of the thread
as machine_limits.c measures: the machine is shared) and prints the nodes
of its two grids, its internal steps per second and its node updates per second and per clock cycle:
with the work per node update that docs/model.md counts ("How the FMU solves it"), how close the
loops run to the bandwidth and to the arithmetic rate. Last, the same case at --cells-fit grid sizes
(the simulated time scaled so that each size does about as many node updates), and the least-squares
line through their CPU time per internal step against the nodes: the clock cycles of a step that do not
grow with the grid (the ends, the bodies, the loops' set-up) and those of each node update. A grid whose
arrays fit in L1 (100 cells) costing as much per node as one that streams them from L2 (2000 cells)
says the loops are not held up by the bandwidth. With --against (a git revision, e.g. main) the FMU of that
revision's fmu_models/ (bench_fmu.py's revision_fmu) is measured the same way, each run of one beside a run
of the other (the load of a shared machine changes within seconds), and the ratio of their real-time
factors printed last.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from bench_fmu import TORSION, new_slave, one_step, revision_fmu
from fmpy import extract

from cosim.run.plant import default_fmu
from fmu_models.build import CFLAGS

SOURCE = Path(__file__).resolve().parent / "machine_limits.c"
#: The build's flags that make a program rather than the FMU's shared library.
PROGRAM_FLAGS = [flag for flag in CFLAGS if flag != "-fPIC"]


def machine_limits() -> dict[str, tuple[float, str]]:
    """machine_limits.c's figures: name -> (value, unit)."""
    with tempfile.TemporaryDirectory(prefix="bench-machine-") as tmp:
        binary = Path(tmp) / "machine_limits"
        compiler = os.environ.get("CC", "cc")
        subprocess.run([compiler, *PROGRAM_FLAGS, str(SOURCE), "-o", str(binary)], check=True)
        lines = subprocess.run([str(binary)], capture_output=True, text=True, check=True).stdout.splitlines()
    figures = {}
    for line in lines:
        name, value, unit = line.split()
        figures[name] = (float(value), unit)
    return figures


def grid_nodes(unzipped: str, values: dict = TORSION) -> tuple[int, int, float]:
    """Axial nodes, torsional nodes and the internal time step (s) of the torsion case (or of `values`)."""
    slave, vr = new_slave(unzipped, values)
    sections = slave.getInteger([vr["n_sections"]])[0]
    axial = slave.getInteger([vr[f"section[{i + 1}].cells"] for i in range(sections)])
    torsional = slave.getInteger([vr[f"section[{i + 1}].torsional_cells"] for i in range(sections)])
    dt = slave.getReal([vr["time_step"]])[0]
    slave.terminate()
    slave.freeInstance()
    return sum(axial) + sections, sum(torsional) + sections, dt


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds (default 20)")
    parser.add_argument("--repeat", type=int, default=5, help="FMU runs, best taken (default 5)")
    parser.add_argument("--against", metavar="REVISION", help="also measure the FMU of this git revision (e.g. main)")
    parser.add_argument(
        "--cells-fit",
        type=int,
        nargs="+",
        default=[100, 500, 2000],
        metavar="CELLS",
        help="grid sizes of the per-step and per-node fit (default 100 500 2000)",
    )
    args = parser.parse_args()
    limits = machine_limits()
    print("machine (best of 5 each):")
    for name, (value, unit) in limits.items():
        print(f"  {name:14s} {value:10.1f} {unit}")
    clock = limits["clock"][0] * 1e9
    fmus = {"FMU": extract(str(default_fmu()))}
    with tempfile.TemporaryDirectory(prefix="bench-machine-") as workspace:
        if args.against:
            fmus[f"{args.against}'s FMU"] = revision_fmu(args.against, Path(workspace))
        factors = print_fmu_figures(fmus, args, clock)
    if args.against:
        print(f"ratio of the real-time factors (this tree / {args.against}): {factors[0] / factors[1]:.3f}")


def best_times(unzipped: list[str], duration: float, values: dict, repeat: int) -> list[float]:
    """The least CPU time of one doStep of `duration` s of the case `values` over `repeat` runs of each FMU in
    `unzipped`, the FMUs' runs taken in turn."""
    best = [float("inf")] * len(unzipped)
    for _ in range(repeat):
        for n, directory in enumerate(unzipped):
            best[n] = min(best[n], one_step(directory, duration, values, clock=time.thread_time))
    return best


def print_fmu_figures(fmus: dict[str, str], args: argparse.Namespace, clock: float) -> list[float]:
    """The figures of each FMU (label -> unzipped directory), measured in turn: its real-time factor, node
    updates per second and clock cycles per node update at 500 cells, and the fit over --cells-fit
    (step_cost_fits). Returns their real-time factors at 500 cells."""
    directories = list(fmus.values())
    best = best_times(directories, args.duration, TORSION, args.repeat)
    fits = step_cost_fits(directories, args.cells_fit, args.duration, args.repeat, clock)
    for label, unzipped, seconds, (fixed, per_node) in zip(fmus, directories, best, fits):
        axial, torsional, dt = grid_nodes(unzipped)
        steps = args.duration / dt / seconds
        updates = steps * (axial + torsional)
        print(
            f"{label} with torsion and side friction, 500 cells: {axial} axial + {torsional} torsional nodes, "
            f"dt {dt:.6g} s"
        )
        print(f"  real-time factor {args.duration / seconds:.0f} (CPU time), {steps / 1e6:.3f} M internal steps/s")
        print(f"  {updates / 1e9:.3f} G node updates/s, {clock / updates:.2f} clock cycles per node update")
        print(
            f"  fit over {', '.join(map(str, args.cells_fit))} cells: {fixed:.0f} clock cycles a step "
            f"+ {per_node:.2f} per node update"
        )
    return [args.duration / seconds for seconds in best]


def step_cost_fits(
    unzipped: list[str], sizes: list[int], duration: float, repeat: int, clock: float
) -> list[tuple[float, float]]:
    """For each FMU in `unzipped`, the least-squares line of the clock cycles of one internal step against the
    nodes of both grids, over the torsion case at `sizes` cells (each simulating duration * 500 / cells s, best
    of `repeat`, the FMUs' runs in turn): (cycles a step, cycles per node update)."""
    nodes, cycles = [], []
    for cells in sizes:
        values = TORSION | {"cells": cells}
        grids = [grid_nodes(directory, values) for directory in unzipped]
        simulated = duration * 500 / cells
        times = best_times(unzipped, simulated, values, repeat)
        nodes.append([axial + torsional for axial, torsional, _ in grids])
        cycles.append([seconds * clock / (simulated / dt) for seconds, (_, _, dt) in zip(times, grids)])
    fits = []
    for n in range(len(unzipped)):
        per_node, fixed = np.polyfit([row[n] for row in nodes], [row[n] for row in cycles], 1)
        fits.append((fixed, per_node))
    return fits


if __name__ == "__main__":
    main()
