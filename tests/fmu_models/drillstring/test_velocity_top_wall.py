"""The velocity top on a well that touches the wall from the top. The rigid top: the top node keeps the imposed
speed, its half cell's wall force goes to the hook, and the work done at the ends balances the string's energy
and what it dissipated (g = 0, so that gravity does no work). The drawworks line: the hook block and the top
node's half cell are one body in the wall's Coulomb step, the block's share of the wall force in hook_force; the
work of the line's far end balances the line's, the block's and the string's energy and what they dissipated,
and the settled ends on a straight inclined well are the model's at second order."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from accuracy_case import drive
from figures import report
from test_side_friction_accuracy import settled_means, straight_well_case, straight_well_ends
from test_torsion_energy import balances, printed, violent_well

from estimators.well import Survey
from fmu_harness import TORSION_OUTPUTS, open_slave, torsion_start_values

SPEED = 2.0  # rad/s: the top drive's setpoint
HOOK_SPEED, SWING, FREQUENCY = 0.02, 0.05, 0.5  # m/s, m/s, Hz: the hook swings up and down
LINE_STIFFNESS, BLOCK_MASS = 1e6, 2e4  # N/m, kg: a drawworks line and a hook block with its top drive


def building_from_the_top():
    """violent_well's exact characteristic grid (CFL = 1 on both waves, no gravity) on a survey that builds
    from the top, 0 to 30 degrees over the string: the string's force presses it on the wall from x = 0 on."""
    well = violent_well(exact_grid=True)
    length = sum(s.length for s in well.sections)
    return dataclasses.replace(well, survey=Survey((0.0, length), (0.0, math.radians(30.0))))


def hook_speed(t: float) -> tuple[float, float, float]:
    """The hook speed setpoint (m/s), held over each step (no derivatives)."""
    return HOOK_SPEED + SWING * math.sin(2 * math.pi * FREQUENCY * t), 0.0, 0.0


def swinging_hook(fmu_dir, well, top: dict) -> dict[str, np.ndarray]:
    """The velocity top's run on ``well`` (512 cells: CFL = 1) with the start values ``top`` (the drawworks line),
    the hook swinging (hook_speed) for 10 s: the outputs at every internal step, the start's first."""
    values = torsion_start_values(well, speed=SPEED) | {
        "cells": 8 * 64,
        "top_boundary": 1,
        "top_velocity_setpoint": HOOK_SPEED,
        "rock_intrinsic_energy": 57e6,
    }
    slave = open_slave(fmu_dir, values | top)
    (dt,) = slave.get("time_step")
    names = (*TORSION_OUTPUTS, "top_velocity_setpoint")
    first = dict(zip(names, slave.get(*names)))
    inputs = {"top_velocity_setpoint": hook_speed, "top_drive_speed": lambda t: (SPEED, 0.0, 0.0)}
    rows = drive(slave, inputs, 10.0, dt, names)
    slave.fmu.freeInstance()
    return {name: np.concatenate([[0.0 if name == "t" else first[name]], rows[name]]) for name in ("t", *names)}


def test_the_rigid_velocity_top_keeps_its_speed_and_the_energy_balances_to_round_off(fmu_dir):
    # The wall's axial force on the top node's half cell is the hook's (body_impulse's held force in bodies.c):
    # its work is in the top's, hook_force times the imposed speed, and in the side friction's energy.
    well = building_from_the_top()
    r = swinging_hook(fmu_dir, well, {})
    e = balances(r, well)
    printed("rigid velocity top on a well building from the top", e)
    assert r["top_velocity"] == pytest.approx(r["top_velocity_setpoint"], rel=1e-12)  # the wall leaves it
    string = e["string change"] + e["damping"] + e["friction"]
    # The step books the top wall force's work F V dt at the step's end values, the outputs' trapezoid
    # (F_{k-1} V_{k-1} + F_k V_k) dt/2: they differ by dt (F V at the end - F V at the start)/2, 3.4e-4 J here
    # (6.6e-9 relative); without the wall's work in the side friction's energy, by its whole work, 3.1 J (6.0e-5).
    assert string == pytest.approx(e["string work"], rel=2e-8)
    report(f"hook_force from {np.min(r['top_force_applied']):.6g} to {np.max(r['top_force_applied']):.6g} N")


def line_balance(r: dict[str, np.ndarray], stiffness: float, mass: float) -> dict[str, float]:
    """The drawworks line's and the hook block's energies (J) from the outputs ``r`` of swinging_hook: the line's
    stretch e beyond the start's, de/dt = V - v(t, 0) (V the setpoint held over each step, read at its end), its
    force F0 + k_d e (F0 the start's hook_force), the work of its far end moving at V, the change of its strain
    energy F0 e + k_d e^2 / 2 and of the block's kinetic energy m_d v^2 / 2 (v = top_velocity), all by the
    trapezoidal rule over the steps; and the top drive's work on the string, top_torque times its speed."""
    dt = np.diff(r["t"])
    v = r["top_velocity"]
    stretch = np.concatenate([[0.0], np.cumsum(dt * (r["top_velocity_setpoint"][1:] - 0.5 * (v[:-1] + v[1:])))])
    force = r["top_force_applied"][0] + stiffness * stretch
    return {
        "line work": float(np.sum(dt * r["top_velocity_setpoint"][1:] * 0.5 * (force[:-1] + force[1:]))),
        "line change": float(force[0] * stretch[-1] + 0.5 * stiffness * stretch[-1] ** 2),
        "block change": float(0.5 * mass * (v[-1] ** 2 - v[0] ** 2)),
        "top drive work": float(np.trapezoid(r["top_torque"] * r["top_angular_velocity"], r["t"])),
    }


def test_on_the_drawworks_line_the_work_of_the_line_balances_the_line_block_and_string_energy(fmu_dir):
    # The hook block (2e4 kg) and the top node's half cell are one body in the wall's Coulomb step (top_body in
    # bodies.c): the wall's impulse slows the block with the half cell, and the block's share of the wall force,
    # -m_d dv/dt, is in hook_force (hook_wall_force). The far end of the line and the top drive do the work that
    # the line's and the block's energy, the string's and what they dissipated take, and the bit's (the string's
    # work at x = L): 176001.0729 J against 176001.0747 J (1.0e-8 relative, the string's own balance's). While the
    # impulse moved the half cell alone (the block's speed is the node's: it took the same change), the block
    # lost energy to the wall that no output booked: 176325.50 J against 175419.54 J (-5.1e-3).
    well = building_from_the_top()
    r = swinging_hook(fmu_dir, well, {"drawworks_stiffness": LINE_STIFFNESS, "drawworks_mass": BLOCK_MASS})
    e = balances(r, well)
    line = line_balance(r, LINE_STIFFNESS, BLOCK_MASS)
    printed("drawworks line on a well building from the top", e)
    string = e["string change"] + e["damping"] + e["friction"]
    bit_work = e["top work"] - e["string work"]
    work = line["line work"] + line["top drive work"]
    taken = line["line change"] + line["block change"] + string + bit_work
    report(f"drawworks line: the work of the line and the top drive {work:.10g} J, taken {taken:.10g} J ({line})")
    assert string == pytest.approx(e["string work"], rel=2e-8)
    assert taken == pytest.approx(work, rel=1e-7)


@pytest.mark.parametrize("mass", [0.0, BLOCK_MASS])
def test_on_the_drawworks_line_the_settled_ends_on_a_well_inclined_from_the_top_are_second_order(fmu_dir, mass):
    # The straight 15 degree well of test_side_friction_accuracy.py, its top node on the wall: at the model's
    # steady speed the line carries the model's top force. With the block (2e4 kg) its share of the wall force is
    # the hook's (hook_wall_force in bodies.c) and the block moves with the half cell in the wall's step; when the
    # half cell moved alone, the settled hook_force, weight on bit, top_torque and top_velocity were +0.126,
    # +0.150 N, +0.069, +0.094 N, +0.099, +0.101 N m and +3.8e-8 m/s off the model's at 250, 500 cells (they did
    # not fall with cells); now -3.7e-2, -9.0e-3 N, -3.5e-2, -8.6e-3 N, -3.5e-3, -8.3e-4 N m, -1.7e-11,
    # -3.9e-12 m/s. Without the block (the line's force in the node's balance) they were and are -3.3e-2,
    # -8.0e-3 N, -3.3e-2, -8.2e-3 N, -3.4e-3, -8.0e-4 N m, -1.7e-11, -3.7e-12 m/s.
    truth = straight_well_ends()
    values, top_force = straight_well_case()
    speed = truth["top_velocity"]
    line = {"top_boundary": 1, "top_velocity_setpoint": speed, "drawworks_stiffness": LINE_STIFFNESS}
    model = {
        "hook_force": top_force,
        "weight_on_bit": truth["weight_on_bit"],
        "top_torque": truth["top_torque"],
        "top_velocity": speed,
    }
    errors = {}
    for n in (250, 500):
        means = settled_means(fmu_dir, values | line | {"cells": n, "drawworks_mass": mass}, tuple(model))
        errors[n] = {name: means[name] - value for name, value in model.items()}
    report(f"straight well, drawworks line, m_d = {mass:g} kg: settled ends - the model's at 250, 500 cells: {errors}")
    for name in model:
        assert abs(errors[500][name]) <= abs(errors[250][name]) / 3  # 4: second order
