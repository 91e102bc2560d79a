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
revision's fmu_models/ (bench_fmu.py's revision_fmu) is measured the same way after this tree's.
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
PROGRAM_FLAGS = [flag for flag in CFLAGS if flag not in ("-fPIC", "-shared")]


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
    print_fmu_figures("FMU", extract(str(default_fmu())), args, clock)
    if args.against:
        with tempfile.TemporaryDirectory(prefix="bench-machine-") as workspace:
            print_fmu_figures(f"{args.against}'s FMU", revision_fmu(args.against, Path(workspace)), args, clock)


def print_fmu_figures(label: str, unzipped: str, args: argparse.Namespace, clock: float) -> None:
    """The figures of the FMU unzipped in `unzipped`: its real-time factor, node updates per second and clock
    cycles per node update at 500 cells, and the fit over --cells-fit (step_cost_fit)."""
    axial, torsional, dt = grid_nodes(unzipped)
    best = min(one_step(unzipped, args.duration, TORSION, clock=time.thread_time) for _ in range(args.repeat))
    steps = args.duration / dt / best
    updates = steps * (axial + torsional)
    print(
        f"{label} with torsion and side friction, 500 cells: {axial} axial + {torsional} torsional nodes, dt {dt:.6g} s"
    )
    print(f"  real-time factor {args.duration / best:.0f} (CPU time), {steps / 1e6:.3f} M internal steps/s")
    print(f"  {updates / 1e9:.3f} G node updates/s, {clock / updates:.2f} clock cycles per node update")
    fixed, per_node = step_cost_fit(unzipped, args.cells_fit, args.duration, args.repeat, clock)
    print(
        f"  fit over {', '.join(map(str, args.cells_fit))} cells: {fixed:.0f} clock cycles a step "
        f"+ {per_node:.2f} per node update"
    )


def step_cost_fit(unzipped: str, sizes: list[int], duration: float, repeat: int, clock: float) -> tuple[float, float]:
    """The least-squares line of the clock cycles of one internal step against the nodes of both grids,
    over the torsion case at `sizes` cells (each simulating duration * 500 / cells s, best of `repeat`):
    (cycles a step, cycles per node update)."""
    nodes, cycles = [], []
    for cells in sizes:
        values = TORSION | {"cells": cells}
        axial, torsional, dt = grid_nodes(unzipped, values)
        simulated = duration * 500 / cells
        best = min(one_step(unzipped, simulated, values, clock=time.thread_time) for _ in range(repeat))
        nodes.append(axial + torsional)
        cycles.append(best * clock / (simulated / dt))
    per_node, fixed = np.polyfit(nodes, cycles, 1)
    return fixed, per_node


if __name__ == "__main__":
    main()
