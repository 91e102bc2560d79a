"""Torsional stick-slip (paper section 7): with the side friction's velocity weakening (mu_k < mu_s) the
string turned slowly sticks and slips, the bit stopping and then spinning up to several times the top
drive's speed; turned fast it does not, nor without the weakening; the cycle converges in cells; the
shipped scenario shows both."""

from __future__ import annotations

import dataclasses

import numpy as np
from figures import report
from scipy.signal import find_peaks

from cosim.run.simulation import simulate
from cosim.scenarios.loader import load_scenario
from estimators.well import SideFriction
from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values
from scenario_helpers import paper_well

PAPER = SideFriction(0.45, 0.28, 0.25)


def from_rest(fmu_dir, friction: SideFriction, speed: float, cells: int, duration: float) -> dict[str, np.ndarray]:
    """The paper's well at rest on bottom, the top drive turned to ``speed`` (rad/s)."""
    well = dataclasses.replace(paper_well(), friction=friction)
    values = torsion_start_values(well, speed=speed) | {
        "cells": cells,
        "top_force": -855e3,
        "start_at_rest": True,
        "rock_intrinsic_energy": 175e6,
    }
    slave = open_slave(fmu_dir, values)
    rows = columns(run(slave, lambda t: -855e3, duration, 1e-2, outputs=TORSION_OUTPUTS))
    slave.fmu.freeInstance()
    return rows


def late_range(rows: dict[str, np.ndarray], speed: float, after: float) -> tuple[float, float, float]:
    """(min, max) of the bit's speed over the top drive's after ``after`` s, and the share of time stuck."""
    omega = rows["bit_angular_velocity"][rows["t"] > after]
    return float(omega.min() / speed), float(omega.max() / speed), float(np.mean(omega == 0.0))


def test_stick_slip_appears_with_velocity_weakening_at_low_speed_and_not_at_high(fmu_dir):
    cases = {
        "weakening, 4 rad/s": (PAPER, 4.0),
        "weakening, 20 rad/s": (PAPER, 20.0),
        "no weakening, 4 rad/s": (SideFriction(0.45, 0.45, 0.25), 4.0),
    }
    ranges = {}
    for name, (friction, speed) in cases.items():
        ranges[name] = late_range(from_rest(fmu_dir, friction, speed, 200, 120.0), speed, 60.0)
        report(
            f"{name}: bit speed {ranges[name][0]:.3f} to {ranges[name][1]:.3f} of the top drive's, "
            f"stuck {ranges[name][2]:.0%} of the time"
        )
    low, high, flat = ranges.values()
    assert low[2] > 0.2 and low[1] > 3.0  # it sticks, then spins up to over 3 times the top drive's speed
    for steady in (high, flat):
        assert steady[2] == 0.0 and 0.95 < steady[0] and steady[1] < 1.05


def cycle(fmu_dir, cells: int) -> tuple[float, float]:
    """The stick-slip cycle at 4 rad/s: its period (s) and the bit's peak speed (rad/s), from 100 s."""
    rows = from_rest(fmu_dir, PAPER, 4.0, cells, 100.0)
    peaks, _ = find_peaks(rows["bit_angular_velocity"], height=2 * 4.0, distance=500)
    return float(np.mean(np.diff(rows["t"][peaks]))), float(rows["bit_angular_velocity"][peaks[-1]])


def test_the_stick_slip_cycle_converges_in_cells(fmu_dir):
    runs = {cells: cycle(fmu_dir, cells) for cells in (250, 500, 1000)}
    for cells, (period, peak) in runs.items():
        report(f"{cells} cells: period {period:.4f} s, peak bit speed {peak:.4f} rad/s")
    for k in range(2):
        coarse = abs(runs[500][k] - runs[250][k])
        fine = abs(runs[1000][k] - runs[500][k])
        assert fine <= coarse / 1.5 and fine <= 1e-2 * runs[1000][k]


def test_the_stick_slip_scenario_sticks_at_38_rpm_and_not_at_191_rpm():
    scenario = load_scenario("stick_slip")
    assert scenario.well.sections == load_scenario().well.sections  # the paper's well, one definition
    assert scenario.well.survey == load_scenario().well.survey
    result = simulate(scenario)
    s, figures = result.signals, result.summary()
    slow, fast = (s["t"] > 30) & (s["t"] < 70), s["t"] > 100
    omega = s["bit_angular_velocity"]
    report(
        f"38 rpm: bit speed {omega[slow].min() / 4:.3f} to {omega[slow].max() / 4:.3f} of the top drive's; "
        f"191 rpm: {omega[fast].min() / 20:.3f} to {omega[fast].max() / 20:.3f}; stuck "
        f"{figures['bit_stuck_time'][0]:.1f} s in all"
    )
    assert np.mean(omega[slow] == 0.0) > 0.3 and omega[slow].max() > 3 * 4.0
    assert omega[fast].min() > 0.9 * 20 and omega[fast].max() < 1.1 * 20
    assert figures["bit_speed_ratio_max"][0] == float(np.max(omega / scenario.top_drive_speed_source().values(s["t"])))
