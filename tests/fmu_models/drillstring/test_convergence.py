"""Grid convergence against a finer grid, at the order the scheme predicts (docs/model.md,
"How the FMU solves it"). Each grid is driven by the continuous input at its own internal steps
(``lookahead_run``), so that the differences are the scheme's, not those of an input
sampled at other instants; the input rises smoothly from the steady state,
w0(t) = mean + A (1 - cos(2 pi f t)) / 2, so that no kink limits the order.

- Where CFL = 1 in every section the transport is exact and the only errors are those of
  the trapezoidal rule (damping along the characteristics, the bit balance): second order
  in dt. Collars shortened to a seventh of the pipe's travel time make CFL = 1 in both
  sections for cells = 8 m, and the grids nest, so they are compared at common times.
- On the paper's grid the collars run at CFL just below 1, where the foot of the
  characteristic is interpolated (first-order upwind): the differences to a finer grid
  must fall at least at first order.
"""

from __future__ import annotations

import math

import numpy as np
from figures import report
from scipy.interpolate import CubicSpline

from fmu_harness import lookahead_run, open_slave
from scenario_helpers import paper_well

SIGNALS = {"bit_velocity": 1, "top_velocity": 2, "bit_force": 3}
DURATION = 2.0  # s: more than two round trips of the waves


def force(t: float) -> float:
    return -855e3 + 10e3 * (1 - math.cos(2 * math.pi * 1.0 * t)) / 2


def simulate(fmu_dir, values: dict) -> tuple[np.ndarray, list[float]]:
    """Rows (t, signals) at the internal steps, and the CFL of the two sections."""
    slave = open_slave(fmu_dir, values)
    cfl = slave.get("section[1].cfl", "section[2].cfl")
    rows = lookahead_run(slave, force, DURATION, outputs=tuple(SIGNALS))
    slave.fmu.freeInstance()
    return rows, cfl


def relative_rms(a: np.ndarray, reference: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - reference) ** 2)) / np.std(reference))


def test_second_order_where_the_transport_is_exact(fmu_dir):
    well = paper_well()
    collars = well.sections[1].wave_speed * well.sections[0].travel_time / 7  # m: tau_2 = tau_1 / 7
    grids, finest = (16, 32, 64, 128), 512  # m: 8 m cells, 7 m in the pipe and m in the collars
    reference, cfl = simulate(fmu_dir, {"section[2].length": collars, "cells": 8 * finest})
    assert cfl == [1.0, 1.0]
    errors = {name: [] for name in SIGNALS}
    for m in grids:
        rows, cfl = simulate(fmu_dir, {"section[2].length": collars, "cells": 8 * m})
        assert cfl == [1.0, 1.0]
        common = reference[:: finest // m][: len(rows)]  # the reference at this grid's times
        rows = rows[: len(common)]
        np.testing.assert_allclose(rows[:, 0], common[:, 0], rtol=1e-12)
        for name, column in SIGNALS.items():
            errors[name].append(relative_rms(rows[:, column], common[:, column]))
    for name, e in errors.items():
        orders = [math.log2(a / b) for a, b in zip(e, e[1:])]
        report(
            f"{name}: difference to {8 * finest} cells for {[8 * m for m in grids]} cells: "
            + ", ".join(f"{x:.3g}" for x in e)
            + "; orders "
            + ", ".join(f"{p:.3f}" for p in orders)
        )
        # 2 within higher-order terms and the reference's own error, which raises the finest
        # pair's apparent order by at most log2((4^3 - 1) / (4^2 - 1)) - 2 = 0.07
        assert all(abs(p - 2) <= 0.15 for p in orders), orders


def test_at_least_first_order_on_the_papers_grid(fmu_dir):
    grids, finest = (250, 500, 1000), 4000
    reference, _ = simulate(fmu_dir, {"cells": finest})
    times = np.linspace(0.5, DURATION - 0.01, 3001)  # cubic interpolation between grid times: O(dt^4)
    errors = {name: [] for name in SIGNALS}
    for cells in grids:
        rows, cfl = simulate(fmu_dir, {"cells": cells})
        assert cfl[0] == 1.0 and 0.99 < cfl[1] < 1.0  # the collars interpolate
        for name, column in SIGNALS.items():
            coarse = CubicSpline(rows[:, 0], rows[:, column])(times)
            errors[name].append(relative_rms(coarse, CubicSpline(reference[:, 0], reference[:, column])(times)))
    for name, e in errors.items():
        orders = [math.log2(a / b) for a, b in zip(e, e[1:])]
        report(
            f"{name} on the paper's grid: difference to {finest} cells for {grids} cells: "
            + ", ".join(f"{x:.3g}" for x in e)
            + "; orders "
            + ", ".join(f"{p:.2f}" for p in orders)
        )
        assert all(p >= 1 for p in orders), orders
