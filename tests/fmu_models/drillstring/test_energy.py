"""Energy: with k = 0 (and g = 0, so no work by gravity) the work done on the string at
its two ends equals the change of its kinetic plus strain energy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from figures import report

from fmu_harness import OUTPUTS, open_slave, run
from scenario_helpers import paper_well

MEAN = 85e3  # N: with g = 0 a compressive top force keeps the bit drilling
AMPLITUDE = 20e3


def energy_balance(fmu_dir, values: dict, duration: float = 5.0) -> tuple[float, float]:
    """(change of string energy, work done on the string at its ends), J."""
    values = values | {"gravity": 0.0, "top_force": MEAN, "section[1].damping": 0.0, "section[2].damping": 0.0}
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.get("time_step")
    initial = np.array([[0.0, *slave.get(*OUTPUTS)]])
    rows = np.vstack([initial, run(slave, lambda t: MEAN + AMPLITUDE * math.sin(2 * math.pi * 1.3 * t), duration, dt)])
    slave.fmu.freeInstance()
    t, top_velocity, top_force, bit_force, bit_velocity = rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3], rows[:, 4]
    energy = rows[:, 7] + rows[:, 8]
    # Power into the string: w(0) v(0) at the top (w pushes down on the string), -w(L) v(L) at the bit.
    power = top_force * top_velocity - bit_force * bit_velocity
    return energy[-1] - energy[0], float(np.trapezoid(power, t))


def exact_cfl_values() -> dict:
    """Collars shortened so that tau_2 = tau_1 / 7 exactly: CFL = 1 in both sections."""
    well = paper_well()
    tau1 = well.sections[0].travel_time
    c2 = well.sections[1].wave_speed
    return {"section[2].length": c2 * tau1 / 7, "cells": 8 * 64}


def test_energy_balance_on_an_exact_characteristic_grid(fmu_dir):
    change, work = energy_balance(fmu_dir, exact_cfl_values())
    report(
        f"CFL = 1 everywhere: energy change {change:.6g} J, boundary work {work:.6g} J, "
        f"relative mismatch {abs(change - work) / abs(work):.3g}"
    )
    assert change == pytest.approx(work, rel=1e-9)


def test_energy_balance_on_the_paper_grid(fmu_dir):
    # The collars run at CFL < 1 there: interpolation dissipates a little energy (measured 2.7e-6 of the work: an
    # unbooked damping of 1e-4 1/s would be 4.6e-3), never creates it.
    change, work = energy_balance(fmu_dir, {})
    report(
        f"paper's grid: energy change {change:.6g} J, boundary work {work:.6g} J, "
        f"numerical dissipation {(work - change) / abs(work):.3g} of the work"
    )
    assert change == pytest.approx(work, rel=1e-5)
    assert change <= work
