"""The rigid velocity top on a well that touches the wall from the top: the top node keeps the imposed speed,
its half cell's wall force goes to the hook, and the work done at the ends balances the string's energy and
what it dissipated (g = 0, so that gravity does no work)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from accuracy_case import drive
from figures import report
from test_torsion_energy import balances, printed, violent_well

from estimators.well import Survey
from fmu_harness import TORSION_OUTPUTS, open_slave, torsion_start_values

SPEED = 2.0  # rad/s: the top drive's setpoint
HOOK_SPEED, SWING, FREQUENCY = 0.02, 0.05, 0.5  # m/s, m/s, Hz: the hook swings up and down


def building_from_the_top():
    """violent_well's exact characteristic grid (CFL = 1 on both waves, no gravity) on a survey that builds
    from the top, 0 to 30 degrees over the string: the string's force presses it on the wall from x = 0 on."""
    well = violent_well(exact_grid=True)
    length = sum(s.length for s in well.sections)
    return dataclasses.replace(well, survey=Survey((0.0, length), (0.0, math.radians(30.0))))


def hook_speed(t: float) -> tuple[float, float, float]:
    """The hook speed setpoint (m/s), held over each step (no derivatives)."""
    return HOOK_SPEED + SWING * math.sin(2 * math.pi * FREQUENCY * t), 0.0, 0.0


def test_the_rigid_velocity_top_keeps_its_speed_and_the_energy_balances_to_round_off(fmu_dir):
    # The wall's axial force on the top node's half cell is the hook's (body_impulse's held force in bodies.c):
    # its work is in the top's, hook_force times the imposed speed, and in the side friction's energy.
    well = building_from_the_top()
    values = torsion_start_values(well, speed=SPEED) | {
        "cells": 8 * 64,
        "top_boundary": 1,
        "top_velocity_setpoint": HOOK_SPEED,
        "rock_intrinsic_energy": 57e6,
    }
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.get("time_step")
    names = (*TORSION_OUTPUTS, "top_velocity_setpoint")
    first = dict(zip(names, slave.get(*names)))
    inputs = {"top_velocity_setpoint": hook_speed, "top_drive_speed": lambda t: (SPEED, 0.0, 0.0)}
    rows = drive(slave, inputs, 10.0, dt, names)
    slave.fmu.freeInstance()
    r = {name: np.concatenate([[0.0 if name == "t" else first[name]], rows[name]]) for name in ("t", *names)}
    e = balances(r, well)
    printed("rigid velocity top on a well building from the top", e)
    assert r["top_velocity"] == pytest.approx(r["top_velocity_setpoint"], rel=1e-12)  # the wall leaves it
    string = e["string change"] + e["damping"] + e["friction"]
    # The step books the top wall force's work F V dt at the step's end values, the outputs' trapezoid
    # (F_{k-1} V_{k-1} + F_k V_k) dt/2: they differ by dt (F V at the end - F V at the start)/2, 3.4e-4 J here
    # (6.6e-9 relative); without the wall's work in the side friction's energy, by its whole work, 3.1 J (6.0e-5).
    assert string == pytest.approx(e["string work"], rel=2e-8)
    report(f"hook_force from {np.min(r['top_force_applied']):.6g} to {np.max(r['top_force_applied']):.6g} N")
