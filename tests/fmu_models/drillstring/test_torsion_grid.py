"""The torsional waves on their own characteristic grid (docs/model.md, "How the FMU solves it"): the
torsional invariants take the axial time step dt on nodes about sqrt(G/rho) dt apart, at a Courant number
within one cell of 1, so a front crosses the string undiffused; and the bit's outputs are the string's at
x = L, the wall friction of the bit node's half cell not in them."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from figures import report

from estimators.well import SideFriction
from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values
from scenario_helpers import paper_well

TOP_FORCE, EPS = -855e3, 57e6  # N, Pa


def torsion_slave(fmu_dir, well, cells: int, speed: float):
    values = torsion_start_values(well, speed=speed) | {
        "cells": cells,
        "top_force": TOP_FORCE,
        "rock_intrinsic_energy": EPS,
    }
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
    rows = columns(
        run(
            slave,
            lambda t: TOP_FORCE,
            1.5,
            1e-3,
            outputs=TORSION_OUTPUTS,
            speed=lambda t: 10.0 if t < 0.5 - 1e-9 else 12.0,
        )
    )
    slave.fmu.freeInstance()
    t, change = rows["t"], np.abs(rows["bit_angular_velocity"] - rows["bit_angular_velocity"][0])
    before = t < 0.5 + travel - 2 * dt - 1e-3  # the step may act from the internal step before 0.5 s
    assert np.max(change[before]) <= 1e-10
    assert np.max(change[t < 0.5 + travel + 0.05]) > 1e-3  # and the front arrives


def steady_sliding(fmu_dir, well, cells: int, contact: bool = False) -> dict[str, float]:
    """In steady sliding at 5 rad/s (the last of 30 s from the steady start; ``contact``: the BHA's own
    wall contact on): the means over the last second of TORSION_OUTPUTS, and the last section's outer
    radius r_o (m) as ``radius``."""
    slave = open_slave(
        fmu_dir,
        torsion_start_values(well, speed=5.0)
        | {"cells": cells, "top_force": TOP_FORCE, "rock_intrinsic_energy": EPS, "bha_wall_contact": contact},
    )
    (radius,) = slave.fmu.getReal([slave.vr[f"section[{len(well.sections)}].outer_radius"]])
    rows = columns(run(slave, lambda t: TOP_FORCE, 30.0, 1e-2, outputs=TORSION_OUTPUTS))
    slave.fmu.freeInstance()
    last = rows["t"] > 29.0
    return {name: float(np.mean(rows[name][last])) for name in TORSION_OUTPUTS} | {"radius": radius}


def bha_contact(well, r: dict[str, float]) -> tuple[float, float]:
    """The BHA's own wall contact in steady sliding r (steady_sliding): its soft-string normal force
    N = (1 - rho_mud/rho) Mb g sin(theta(L)) sliding at u = (v, r_o Omega) with mu_k, the torque
    mu_k N r_o (r_o Omega)/|u| (N m) and the axial force mu_k N v/|u| (N) it resists with."""
    inclination = float(well.survey.inclination_at(well.length))
    normal = well.buoyancy_factor(well.sections[-1]) * well.bha.mass * well.gravity * math.sin(inclination)
    rim = r["radius"] * r["bit_angular_velocity"]
    speed = math.hypot(r["bit_velocity"], rim)
    force = well.friction.kinetic * normal / speed
    return force * r["radius"] * rim, force * r["bit_velocity"]


def bit_output_errors(fmu_dir, well, contact: bool) -> list[tuple[float, float]]:
    """At 250, 500, 1000 cells in steady sliding (steady_sliding): bit_torque less the torque on bit and
    bit_force less the weight on bit plus the BHA's buoyed weight (the BHA's balances at x = L), less the
    BHA's own wall torque and force when it touches (bha_contact), N m and N: 0 for the continuum."""
    errors = []
    for cells in (250, 500, 1000):
        r = steady_sliding(fmu_dir, well, cells, contact)
        torque, force = bha_contact(well, r) if contact else (0.0, 0.0)
        errors.append(
            (
                r["bit_torque"] - r["torque_on_bit"] - torque,
                r["bit_force"] - r["weight_on_bit"] + well.bha_weight() - force,
            )
        )
    report(f"bit outputs' errors (N m, N) at 250, 500, 1000 cells, BHA contact {contact}: {errors}")
    return errors


def test_the_bit_outputs_are_the_strings_at_the_bit(fmu_dir):
    # The paper's friction, every point sliding. The bit node carries the wall friction of its half cell as
    # the end of the trapezoidal rule; bit_torque and bit_force leave it out (and the split's response to
    # it, half_cell_wall in bodies.c). Were it in them, they would be off by half a cell's wall torque and
    # force (first order: 450, 235, 125 N m and 25, 13, 7 N here); without the split's response, by 10.7,
    # 2.8, 0.78 N m and 2.9, 0.76, 0.21 N (second order).
    well = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
    errors = bit_output_errors(fmu_dir, well, contact=False)
    for coarse, fine in zip(errors[:-1], errors[1:]):
        assert abs(fine[0]) <= 0.6 * abs(coarse[0]) and abs(fine[1]) <= 0.6 * abs(coarse[1])
    r = steady_sliding(fmu_dir, well, 500)
    assert abs(errors[1][0]) <= 1e-4 * r["torque_on_bit"] and abs(errors[1][1]) <= 1e-4 * r["weight_on_bit"]


def test_with_the_bhas_contact_the_bit_outputs_carry_it_and_not_the_half_cell(fmu_dir):
    # The same, the BHA's own wall contact on: the bit node's Coulomb step carries the half cell's contact and
    # the BHA's (8.1 kN m, 0.83 kN here). bit_torque and bit_force leave out the half cell's share only; the
    # split's response to the BHA's impulse (half_cell_wall) would be 1.9 % of its torque at 500 cells, first
    # order. What is left: the torque to 2e-5 of the BHA's; the axial force to 1e-5 at 500 cells (3.4e-6
    # measured), its sliding direction turning within the step (coulomb in friction.c; the bit's v is 2 % of
    # r_o Omega): with the trial velocity's direction, a first-order approximation, it was 0.2 %.
    well = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
    errors = bit_output_errors(fmu_dir, well, contact=True)
    for coarse, fine in zip(errors[:-1], errors[1:]):
        assert abs(fine[0]) <= 0.6 * abs(coarse[0]) and abs(fine[1]) <= 0.6 * abs(coarse[1])
    torque, force = bha_contact(well, steady_sliding(fmu_dir, well, 500, contact=True))
    assert abs(errors[1][0]) <= 1e-4 * torque and abs(errors[1][1]) <= 1e-5 * force
