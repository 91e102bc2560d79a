"""Grid convergence. The default 500-cell grid agrees with 2000 cells on the paper's
case, and on a transient with no input sampling (start at rest, constant top force)
the difference to a fine reference shrinks steadily as the grid is refined.

With a sine input held over 1 ms communication steps most of the 500/2000 difference
is that staircase input sampled by each grid at its own instants (at 0.1 ms steps it
falls to about a tenth), not the transport."""

from __future__ import annotations

import math

import numpy as np

from fmu_harness import open_slave, run

SIGNALS = {"top_velocity": 1, "bit_force": 3, "bit_velocity": 4}


def simulate(fmu_dir, cells: int, top_force, duration: float, step: float = 1e-3, **values) -> np.ndarray:
    slave = open_slave(fmu_dir, {"cells": cells} | values)
    rows = run(slave, top_force, duration=duration, step=step)
    slave.fmu.freeInstance()
    return rows


def relative_difference(a: np.ndarray, b: np.ndarray, column: int) -> float:
    """max |a - b| over the run, relative to the standard deviation of b (the fluctuation)."""
    return float(np.max(np.abs(a[:, column] - b[:, column])) / np.std(b[:, column]))


def test_500_and_2000_cells_agree_on_the_paper_case(fmu_dir):
    def sine(t):
        return -855e3 + 10e3 * math.sin(2 * math.pi * 1.0 * t)

    at_1ms = [simulate(fmu_dir, n, sine, 10.0) for n in (500, 2000)]
    coarse, fine = (simulate(fmu_dir, n, sine, 5.0, step=1e-4) for n in (500, 2000))
    for name, column in SIGNALS.items():
        difference = relative_difference(coarse, fine, column)
        print(f"{name}: max |500 cells - 2000 cells| = {difference:.3g} of its standard deviation at 0.1 ms steps, "
              f"{relative_difference(*at_1ms, column):.3g} at 1 ms steps")
        assert difference < 0.01


def test_refinement_converges_on_a_transient_from_rest(fmu_dir):
    def constant(t):
        return -855e3

    grids = (250, 500, 1000, 2000)
    reference = simulate(fmu_dir, 8000, constant, 3.0, start_at_rest=True)
    for name, column in SIGNALS.items():
        differences = [relative_difference(simulate(fmu_dir, n, constant, 3.0, start_at_rest=True), reference, column)
                       for n in grids]
        print(f"{name}: difference to 8000 cells for {grids} cells: " + ", ".join(f"{d:.3g}" for d in differences))
        assert all(b < a for a, b in zip(differences, differences[1:]))
