"""The FMU's torsion against an independent solver of the same equations (tests/reference_solver.py: the
method of lines on a staggered grid, RK4): the paper's well without side friction, the bit hanging off
bottom (a pull of 1.2 MN, more than the string's pick-up load), the top drive spun up from rest to 10 rad/s
by a smooth setpoint over 0.4 s. The torsion is then the wave equation with the PI top drive and the BHA's
inertia, whatever the axial motion does."""

from __future__ import annotations

import numpy as np
from figures import report
from reference_solver import torsion_off_bottom

from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values
from scenario_helpers import paper_well

TOP_DRIVE = {"inertia": 2000.0, "kp": 1e4, "ki": 1e4}
PULL = -1.2e6  # N
DURATION = 1.5  # s: past the torsional travel time (0.64 s) twice
#: rms error / std that the FMU's torsional outputs keep at 500 cells: 2.6 times the largest measured (3.8e-6,
#: the bit torque), near the solver's own accuracy (its 1 m and 0.5 m runs differ by up to 3.2e-6). The old
#: first-order transport (0.5 % to 1.7 % of the std at 500 cells without side friction) would fail it by 500 times.
REGRESSION = 1e-5
SIGNALS = ("top_torque", "top_angular_velocity", "bit_angular_velocity", "bit_torque")


def setpoint(t: float) -> float:
    """0 to 10 rad/s over 0.4 s, smoothly (C1)."""
    u = min(max(t / 0.4, 0.0), 1.0)
    return 10.0 * u * u * (3 - 2 * u)


def fmu_run(fmu_dir, cells: int) -> tuple[float, dict[str, np.ndarray]]:
    """The FMU's internal time step and its outputs at every internal step (the communication step)."""
    values = torsion_start_values(paper_well(), speed=0.0, **TOP_DRIVE) | {
        "cells": cells,
        "top_force": PULL,
        "start_at_rest": True,
    }
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.fmu.getReal([slave.vr["time_step"]])
    n = int(DURATION / dt)
    rows = columns(run(slave, lambda t: PULL, n * dt, dt, outputs=TORSION_OUTPUTS, speed=setpoint))
    slave.fmu.freeInstance()
    assert not rows["bit_on_bottom"].any()
    return dt, rows


def errors(rows, reference) -> dict[str, float]:
    """rms(FMU - reference) / std(reference) of each signal (the reference's first sample is t = 0)."""
    return {k: float(np.sqrt(np.mean((rows[k] - reference[k][1:]) ** 2)) / np.std(reference[k][1:])) for k in SIGNALS}


def test_the_reference_solver_is_converged_at_one_metre():
    dt = 1e-3
    coarse, fine = (
        torsion_off_bottom(paper_well(), speed=setpoint, h=h, step=dt, samples=1000, **TOP_DRIVE) for h in (1.0, 0.5)
    )
    difference = {k: float(np.sqrt(np.mean((coarse[k] - fine[k]) ** 2)) / np.std(fine[k])) for k in SIGNALS}
    report("reference at 1 m against 0.5 m:", difference)
    assert max(difference.values()) <= 1e-5


def test_the_torsional_outputs_converge_to_the_reference_at_second_order(fmu_dir):
    # Against the solver at 0.5 m: the FMU's errors at 500 cells (measured 5.2e-7 to 3.0e-6 of the std; at 250
    # cells 1.7e-6 to 2.6e-5) are near the solver's own at 1 m (its difference to 0.5 m, up to 3.2e-6: the test
    # above). The target, 2e-3, is 700 times what is measured: REGRESSION holds the measured figures.
    table = {}
    for cells in (250, 500):
        dt, rows = fmu_run(fmu_dir, cells)
        table[cells] = errors(
            rows, torsion_off_bottom(paper_well(), speed=setpoint, h=0.5, step=dt, samples=len(rows["t"]), **TOP_DRIVE)
        )
    report("rms error / std against the reference:", table)
    for name in SIGNALS:
        assert table[500][name] <= REGRESSION  # the target (2e-3) at the default 500 cells, and below
        assert table[500][name] <= table[250][name] / 3  # second order (4 times) or better


def test_the_torsional_outputs_stay_on_the_reference_after_the_spin_up(fmu_dir):
    # The last 0.5 s, the waves reflected at the bit and the top: every output within REGRESSION of its std
    # (measured 2.3e-7 to 3.8e-6, the solver at 1 m).
    dt, rows = fmu_run(fmu_dir, 500)
    reference = torsion_off_bottom(paper_well(), speed=setpoint, h=1.0, step=dt, samples=len(rows["t"]), **TOP_DRIVE)
    late = rows["t"] > DURATION - 0.5
    for name in SIGNALS:
        truth = reference[name][1:][late]
        assert np.sqrt(np.mean((rows[name][late] - truth) ** 2)) <= REGRESSION * np.std(reference[name][1:])
