"""Accuracy of the DrillString FMU's torsion against independent grid-converged references, rms(FMU -
reference) / std(reference) of each signal.

    python benchmarks/bench_fmu_accuracy.py [--fmu PATH] [--cells 500 1000 2000] [--h 1.25] [--case short]

1. Torsion off bottom: the solver of tests/reference_solver.py (the method of lines, staggered grid, RK4,
   h = 0.5 m) on the paper's well without side friction, the bit off bottom (a 1.2 MN pull), the top drive
   spun up from rest to 10 rad/s by a smooth setpoint over 0.4 s, 1.5 s; the FMU steps at its internal step
   (the setpoint held over each).
2. The coupled string with side friction and the bit on bottom (tests/accuracy_case.py): the paper's well
   sliding at 10-12 rad/s (mu_k 0.28), the 1 Hz top-force sine, a top-drive speed step and a top-force
   step, with and without friction. The reference is Richardson's extrapolation (4 f(h/2) - f(h)) / 3 of
   the same solver on the coupled string at h and h/2; its self-convergence (2h, h, h/2) is printed first.
   Per window: the rms error, then the offsets (mean(FMU - reference) / std) of bit_force and bit_torque.

--fmu: an FMU file or an extracted FMU directory (default: the FMU of this checkout), e.g. another
branch's build, for before/after tables. --case issue: the issue's 80 s timeline (windows 20-40, 40-60,
60-80 s; some ten minutes at the default h) instead of the short one (1-2, 2-4, 4-6 s).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from fmpy import extract

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from accuracy_case import ISSUE, SHORT, SIGNALS, errors, extrapolated, fmu_run, reference_run, without_start  # noqa: E402
from reference_solver import torsion_off_bottom  # noqa: E402

from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values  # noqa: E402
from fmu_models.build import build_fmu  # noqa: E402
from scenario_helpers import paper_well  # noqa: E402

TOP_DRIVE = {"inertia": 2000.0, "kp": 1e4, "ki": 1e4}
TORSION = SIGNALS[:4]
CASES = {"short": SHORT, "issue": ISSUE}


def spin_up(t: float) -> float:
    u = min(max(t / 0.4, 0.0), 1.0)
    return 10.0 * u * u * (3 - 2 * u)


def off_bottom(fmu_dir: Path, cells: int) -> dict[str, float]:
    values = torsion_start_values(paper_well(), speed=0.0, **TOP_DRIVE) | {
        "cells": cells,
        "top_force": -1.2e6,
        "start_at_rest": True,
    }
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.fmu.getReal([slave.vr["time_step"]])
    n = int(1.5 / dt)
    rows = columns(run(slave, lambda t: -1.2e6, n * dt, dt, outputs=TORSION_OUTPUTS, speed=spin_up))
    slave.fmu.freeInstance()
    reference = torsion_off_bottom(paper_well(), speed=spin_up, h=0.5, step=dt, samples=n, **TOP_DRIVE)
    return {k: float(np.sqrt(np.mean((rows[k] - reference[k][1:]) ** 2)) / np.std(reference[k][1:])) for k in TORSION}


def fmu_directory(path: str | None, into: str) -> Path:
    if path and Path(path).is_dir():
        return Path(path)
    return Path(extract(str(path or build_fmu()), unzipdir=into))


def print_table(label: str, table: dict[tuple, dict[str, float]], signals=SIGNALS) -> None:
    for (start, end), row in table.items():
        print(f"{label:>16} {start:4.0f}-{end:<3.0f} " + " ".join(f"{row[k]:10.1e}" for k in signals))


def timed_reference(h: float, friction: bool, case) -> dict[str, np.ndarray]:
    began = time.perf_counter()
    rows = reference_run(h, friction, case)
    print(f"  reference h = {h} m: {time.perf_counter() - began:.1f} s")
    return rows


def coupled(fmu_dir: Path, cells: list[int], h: float, friction: bool, case) -> None:
    print(f"2. {'with' if friction else 'without'} side friction, the bit on bottom, windows (s):")
    grids = {g: timed_reference(g, friction, case) for g in (2 * h, h, h / 2)}
    reference = extrapolated(grids[h], grids[h / 2])
    header = f"{'':>16} {'window':8} " + " ".join(f"{k[:10]:>10}" for k in SIGNALS)
    print(header)
    print_table(f"ref {2 * h:g}-{h:g} m", errors(without_start(grids[2 * h]), grids[h], case))
    print_table(f"ref {h:g}-{h / 2:g} m", errors(without_start(grids[h]), grids[h / 2], case))
    rougher = extrapolated(grids[2 * h], grids[h])
    print_table("extrap. diff", errors(without_start(rougher), reference, case))
    for n in cells:
        began = time.perf_counter()
        rows = fmu_run(fmu_dir, n, friction, case)
        elapsed = time.perf_counter() - began
        print_table(f"FMU {n}", errors(rows, reference, case))
        print_table(f"offset {n}", errors(rows, reference, case, statistic=np.mean))
        print(f"  FMU {n} cells: {elapsed:.1f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", help="an FMU file or extracted directory (default: this checkout's)")
    parser.add_argument("--cells", type=int, nargs="+", default=[500, 1000, 2000])
    parser.add_argument("--h", type=float, default=1.25, help="the reference's grid (m), extrapolated with h/2")
    parser.add_argument("--case", choices=sorted(CASES), default="short", help="the timeline (default: short)")
    args = parser.parse_args()
    case = CASES[args.case]
    with tempfile.TemporaryDirectory() as tmp:
        fmu_dir = fmu_directory(args.fmu, tmp)
        print("1. torsion against the independent reference (no friction, bit off bottom, spin-up to 10 rad/s)")
        print("cells " + " ".join(f"{k:>21}" for k in TORSION))
        for cells in args.cells:
            table = off_bottom(fmu_dir, cells)
            print(f"{cells:5d} " + " ".join(f"{table[k]:21.2e}" for k in TORSION))
        for friction in (True, False):
            coupled(fmu_dir, args.cells, args.h, friction, case)


if __name__ == "__main__":
    main()
