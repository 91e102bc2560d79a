"""Accuracy of the DrillString FMU's torsion against grid-converged references, rms(FMU - reference) /
std(reference) of each signal.

    python benchmarks/bench_fmu_accuracy.py [--fmu PATH] [--cells 250 500 1000 2000]

1. Against the independent solver of tests/reference_solver.py (the method of lines, staggered grid, RK4,
   h = 0.5 m): the paper's well without side friction, the bit off bottom (a 1.2 MN pull), the top drive
   spun up from rest to 10 rad/s by a smooth setpoint over 0.4 s, 1.5 s; the FMU steps at its internal
   step (the setpoint held over each).
2. With the paper's side friction (mu_k 0.28, every point sliding), from the steady state at 10 rad/s, the
   default's 4 kN 1 Hz top-force sine, a top-drive step to 12 rad/s at 1 s, 4 s in 1 ms steps: against the
   same FMU at 8000 cells (the FMU's own convergence, not an independent reference).

--fmu: an FMU file or an extracted FMU directory (default: the FMU of this checkout), e.g. another
branch's build, for before/after tables.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
from fmpy import extract

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from reference_solver import torsion_off_bottom  # noqa: E402

from estimators.well import SideFriction  # noqa: E402
from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values  # noqa: E402
from fmu_models.build import build_fmu  # noqa: E402
from scenario_helpers import paper_well  # noqa: E402

TOP_DRIVE = {"inertia": 2000.0, "kp": 1e4, "ki": 1e4}
SIGNALS = ("top_torque", "top_angular_velocity", "bit_angular_velocity", "bit_torque", "bit_velocity", "bit_force")
TORSION = SIGNALS[:4]


def spin_up(t: float) -> float:
    u = min(max(t / 0.4, 0.0), 1.0)
    return 10.0 * u * u * (3 - 2 * u)


def against_reference(fmu_dir: Path, cells: int) -> dict[str, float]:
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


def sliding_run(fmu_dir: Path, cells: int) -> dict[str, np.ndarray]:
    well = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
    values = torsion_start_values(well, speed=10.0) | {
        "cells": cells,
        "top_force": -855e3,
        "rock_intrinsic_energy": 57e6,
    }
    slave = open_slave(fmu_dir, values)
    rows = columns(
        run(
            slave,
            lambda t: -855e3 + 4e3 * math.sin(2 * math.pi * t),
            4.0,
            1e-3,
            outputs=TORSION_OUTPUTS,
            speed=lambda t: 10.0 if t < 1.0 else 12.0,
        )
    )
    slave.fmu.freeInstance()
    return rows


def fmu_directory(path: str | None, into: str) -> Path:
    if path and Path(path).is_dir():
        return Path(path)
    return Path(extract(str(path or build_fmu()), unzipdir=into))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", help="an FMU file or extracted directory (default: this checkout's)")
    parser.add_argument("--cells", type=int, nargs="+", default=[250, 500, 1000, 2000])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        fmu_dir = fmu_directory(args.fmu, tmp)
        print("1. torsion against the independent reference (no friction, bit off bottom, spin-up to 10 rad/s)")
        print("cells " + " ".join(f"{k:>21}" for k in TORSION))
        for cells in args.cells:
            errors = against_reference(fmu_dir, cells)
            print(f"{cells:5d} " + " ".join(f"{errors[k]:21.2e}" for k in TORSION))
        print("2. with side friction, sliding, speed step 10 -> 12 rad/s at 1 s: against the FMU at 8000 cells")
        print("cells " + " ".join(f"{k:>21}" for k in SIGNALS))
        fine = sliding_run(fmu_dir, 8000)
        window = fine["t"] > 1.0
        for cells in args.cells:
            rows = sliding_run(fmu_dir, cells)
            errors = {
                k: np.sqrt(np.mean((rows[k][window] - fine[k][window]) ** 2)) / np.std(fine[k][window]) for k in SIGNALS
            }
            print(f"{cells:5d} " + " ".join(f"{errors[k]:21.2e}" for k in SIGNALS))


if __name__ == "__main__":
    main()
