"""The FMU's hot loops against the machine's limits, in one run.

    python benchmarks/bench_machine.py [--duration 20] [--repeat 5]

Compiles and runs benchmarks/machine_limits.c (the C compiler of the FMU's build, its -O3 and ISO C
mode): the bandwidth of a triad over arrays from L1-sized to DRAM-sized, the rate of unfused
multiplies and adds in the widest vectors, the core clock. Then times the FMU of bench_fmu.py with
torsion and the paper's side friction at 500 cells (one doStep, best of --repeat, CPU time of the thread
as machine_limits.c measures: the machine is shared) and prints the nodes
of its two grids, its internal steps per second and its node updates per second and per clock cycle:
with the work per node update that docs/model.md counts ("How the FMU solves it"), how close the
loops run to the bandwidth and to the arithmetic rate.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
import time
from pathlib import Path

from bench_fmu import TORSION, new_slave, one_step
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


def grid_nodes(unzipped: str) -> tuple[int, int, float]:
    """Axial nodes, torsional nodes and the internal time step (s) of the torsion case."""
    slave, vr = new_slave(unzipped, TORSION)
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
    args = parser.parse_args()
    limits = machine_limits()
    print("machine (best of 5 each):")
    for name, (value, unit) in limits.items():
        print(f"  {name:14s} {value:10.1f} {unit}")
    unzipped = extract(str(default_fmu()))
    axial, torsional, dt = grid_nodes(unzipped)
    best = min(one_step(unzipped, args.duration, TORSION, clock=time.thread_time) for _ in range(args.repeat))
    steps = args.duration / dt / best
    updates = steps * (axial + torsional)
    clock = limits["clock"][0] * 1e9
    print(f"FMU with torsion and side friction, 500 cells: {axial} axial + {torsional} torsional nodes, dt {dt:.6g} s")
    print(f"  real-time factor {args.duration / best:.0f} (CPU time), {steps / 1e6:.3f} M internal steps/s")
    print(f"  {updates / 1e9:.3f} G node updates/s, {clock / updates:.2f} clock cycles per node update")


if __name__ == "__main__":
    main()
