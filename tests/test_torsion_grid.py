"""The torsional waves on their own characteristic grid (docs/model.md, "How the FMU solves it"): the
torsional invariants take the axial time step dt on nodes about sqrt(G/rho) dt apart, at a Courant number
within one cell of 1, so a front crosses the string undiffused; and the bit's outputs are the string's at
x = L, the wall friction of the bit node's half cell not in them."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from estimators.well import SideFriction
from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values
from scenario_helpers import paper_well

TOP_FORCE, EPS = -855e3, 57e6  # N, Pa


def torsion_slave(fmu_dir, well, cells: int, speed: float):
    values = torsion_start_values(well, speed=speed) | {"cells": cells, "top_force": TOP_FORCE,
                                                        "rock_intrinsic_energy": EPS}
    return open_slave(fmu_dir, values)


@pytest.mark.parametrize("cells", [250, 500, 1000])
def test_each_section_runs_within_one_torsional_cell_of_courant_number_one(fmu_dir, cells):
    well = paper_well()
    slave = torsion_slave(fmu_dir, well, cells, 10.0)
    (dt,) = slave.fmu.getReal([slave.vr["time_step"]])
    for i, section in enumerate(well.sections, start=1):
        (n,) = slave.fmu.getInteger([slave.vr[f"section[{i}].torsional_cells"]])
        (cfl,) = slave.fmu.getReal([slave.vr[f"section[{i}].torsional_cfl"]])
        speed = math.sqrt(section.shear_modulus / section.density)
        assert cfl == pytest.approx(speed * dt * n / section.length, rel=1e-12)
        assert 1 - 1 / n < cfl <= 1  # floor(tau_t / dt) cells: the most at which CFL <= 1
    slave.fmu.freeInstance()


@pytest.mark.parametrize("cells", [250, 500])
def test_a_top_drive_speed_step_reaches_the_bit_no_earlier_than_the_torsional_travel_time(fmu_dir, cells):
    # Without friction, from the steady state at 10 rad/s: the setpoint steps to 12 rad/s at 0.5 s. The bit
    # does not move before the torsional wave can arrive (on the axial grid, at CFL 0.62, linear interpolation
    # of the feet let a precursor reach it 70 ms early at 250 cells, 2.5e-3 rad/s before the front).
    slave = torsion_slave(fmu_dir, paper_well(), cells, 10.0)
    (travel,) = slave.fmu.getReal([slave.vr["torsional_travel_time"]])
    (dt,) = slave.fmu.getReal([slave.vr["time_step"]])
    rows = columns(run(slave, lambda t: TOP_FORCE, 1.5, 1e-3, outputs=TORSION_OUTPUTS,
                       speed=lambda t: 10.0 if t < 0.5 - 1e-9 else 12.0))
    slave.fmu.freeInstance()
    t, change = rows["t"], np.abs(rows["bit_angular_velocity"] - rows["bit_angular_velocity"][0])
    before = t < 0.5 + travel - 2 * dt - 1e-3  # the step may act from the internal step before 0.5 s
    assert np.max(change[before]) <= 1e-10
    assert np.max(change[t < 0.5 + travel + 0.05]) > 1e-3  # and the front arrives


def bit_offsets(fmu_dir, well, cells: int) -> tuple[float, float]:
    """In steady sliding at 5 rad/s (the last of 30 s from the steady start): bit_torque less the torque on
    bit, and bit_force less the weight on bit plus the BHA's buoyed weight (the BHA's balances at x = L, the
    BHA touching no wall), N m and N."""
    slave = torsion_slave(fmu_dir, well, cells, 5.0)
    rows = columns(run(slave, lambda t: TOP_FORCE, 30.0, 1e-2, outputs=TORSION_OUTPUTS))
    slave.fmu.freeInstance()
    last = rows["t"] > 29.0
    torque = np.mean(rows["bit_torque"][last] - rows["torque_on_bit"][last])
    force = np.mean(rows["bit_force"][last] - rows["weight_on_bit"][last] + well.bha_weight())
    return float(torque), float(force)


def test_the_bit_outputs_are_the_strings_at_the_bit_to_second_order(fmu_dir):
    # The paper's friction, every point sliding. The bit node carries the wall friction of its half cell as
    # the end of the trapezoidal rule; bit_torque and bit_force leave it out. Were it in them, they would be
    # off by half a cell's wall torque and force (first order: 450, 235, 125 N m and 25, 13, 7 N here).
    well = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
    offsets = [bit_offsets(fmu_dir, well, cells) for cells in (250, 500, 1000)]
    print("bit_torque - torque_on_bit (N m), bit_force - weight_on_bit + W_bha (N) at 250, 500, 1000 cells:",
          offsets)
    for coarse, fine in zip(offsets[:-1], offsets[1:]):
        assert abs(fine[0]) <= abs(coarse[0]) / 3 and abs(fine[1]) <= abs(coarse[1]) / 3  # second order
    slave = torsion_slave(fmu_dir, well, 500, 5.0)
    rows = columns(run(slave, lambda t: TOP_FORCE, 0.1, 1e-2, outputs=TORSION_OUTPUTS))
    slave.fmu.freeInstance()
    # At 500 cells the half cell's wall torque is 9 % of the torque on bit; what is left, 0.1 %.
    assert abs(offsets[1][0]) <= 1.5e-3 * rows["torque_on_bit"][-1]
    assert abs(offsets[1][1]) <= 1.5e-3 * rows["weight_on_bit"][-1]
