"""The case the FMU's accuracy with torsion, side friction and the bit on bottom is judged on, run by the
FMU and by the independent solver (reference_solver.py), and the error table between them.

The paper's well with torsion (the default scenario's), the paper's side friction (mu_s 0.45, mu_k 0.28,
v_c 0.25 m/s: every contact point slides at 10-12 rad/s, faster than 0.6 m/s), sandstone (57 MPa), the
top drive's default PI. From the steady state at -855 kN and 10 rad/s: the default scenario's 4 kN 1 Hz
sine on the top force, faded in over 0.5 s; a setpoint step 10 -> 12 rad/s over 0.1 s from 2 s; a +10 kN
top-force step over 0.2 s from 4 s (the three C2: 6u^5 - 15u^4 + 10u^3). Windows 1-2 s (the sine), 2-4 s
(the speed step), 4-6 s (the force step). Without friction: the same, mu = 0.

At every 1 ms communication point each input is set with its first two derivatives, so the FMU and the
reference take the same piecewise quadratic inputs: held inputs (or a sine started with a kink) would make
the solution's derivatives jump, which no second-order scheme converges on. The FMU first runs SETTLE s
at the start inputs: its marched steady start is not quite its grid's steady state, and the issue's
windows begin 20 s into a run; the reference starts in its own grid's steady state.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from reference_solver import Grid, Input, Rock, Solver, TopDrive, simulate

from estimators.well import SideFriction
from fmu_harness import open_slave, torsion_start_values
from scenario_helpers import paper_well

FRICTION = SideFriction(0.45, 0.28, 0.25)
ROCK = Rock(57e6)  # Pa: sandstone
TOP_DRIVE = TopDrive()
MEAN_FORCE = -855e3  # N
SPEED, SPEED_STEP_TO = 10.0, 12.0  # rad/s
SINE_RAMP = 0.5  # s
SPEED_STEP_AT, SPEED_RAMP = 2.0, 0.1  # s
FORCE_STEP_AT, FORCE_RAMP, FORCE_STEP = 4.0, 0.2, 10e3  # s, s, N
DURATION, STEP = 6.0, 1e-3  # s
SETTLE = 40.0  # s: the FMU's run at the start inputs before the case
WINDOWS = ((1.0, 2.0), (2.0, 4.0), (4.0, 6.0))  # s
SIGNALS = (
    "top_torque",
    "top_angular_velocity",
    "bit_angular_velocity",
    "bit_torque",
    "bit_velocity",
    "bit_force",
    "top_velocity",
)
TORSIONAL = SIGNALS[:4]


def well(friction: bool = True):
    """The paper's well, with the paper's side friction or none."""
    return dataclasses.replace(paper_well(), friction=FRICTION if friction else SideFriction())


def smooth_step(t: float, start: float, duration: float) -> tuple[float, float, float]:
    """0 to 1 over [start, start + duration] (s) by 6u^5 - 15u^4 + 10u^3 (C2), and its first two time
    derivatives (1/s, 1/s^2)."""
    u = min(max((t - start) / duration, 0.0), 1.0)
    return (
        u**3 * (10 - 15 * u + 6 * u * u),
        30 * u * u * (1 - u) ** 2 / duration,
        60 * u * (1 - u) * (1 - 2 * u) / duration**2,
    )


def top_force(t: float) -> tuple[float, float, float]:
    """The top force (N) and its first two time derivatives: the mean, the 4 kN 1 Hz sine faded in over
    SINE_RAMP and the smoothed step."""
    omega = 2 * math.pi
    sine = (math.sin(omega * t), omega * math.cos(omega * t), -omega * omega * math.sin(omega * t))
    fade = smooth_step(t, 0.0, SINE_RAMP)
    faded = (
        sine[0] * fade[0],
        sine[1] * fade[0] + sine[0] * fade[1],
        sine[2] * fade[0] + 2 * sine[1] * fade[1] + sine[0] * fade[2],
    )
    step = smooth_step(t, FORCE_STEP_AT, FORCE_RAMP)
    return tuple((MEAN_FORCE if j == 0 else 0.0) + 4e3 * faded[j] + FORCE_STEP * step[j] for j in range(3))


def speed(t: float) -> tuple[float, float, float]:
    """The top drive's setpoint (rad/s) and its first two time derivatives: the smoothed step."""
    step = smooth_step(t, SPEED_STEP_AT, SPEED_RAMP)
    return tuple((SPEED if j == 0 else 0.0) + (SPEED_STEP_TO - SPEED) * step[j] for j in range(3))


def fmu_run(fmu_dir, cells: int, friction: bool = True, settle: float = SETTLE) -> dict[str, np.ndarray]:
    """The FMU's outputs at the communication points t = STEP .. DURATION of the case, after ``settle`` (s)
    of the case's constant start inputs (from its steady start: the start's ripple, a grid's steady state off
    the marched one, decays meanwhile). Each input is set at every point with its first two derivatives
    (fmi2SetRealInputDerivatives)."""
    values = torsion_start_values(well(friction), speed=SPEED) | {
        "cells": cells,
        "top_force": MEAN_FORCE,
        "rock_intrinsic_energy": ROCK.intrinsic_energy,
    }
    slave = open_slave(fmu_dir, values)
    inputs = {slave.vr["top_force"]: top_force, slave.vr["top_drive_speed"]: speed}
    outputs = [slave.vr[name] for name in SIGNALS]
    first, n = round(settle / STEP), round(DURATION / STEP)
    rows = {"t": STEP * np.arange(1, n + 1)} | {name: np.empty(n) for name in SIGNALS}
    for k in range(-first, n):
        for vr, signal in inputs.items():
            value, *derivatives = signal(k * STEP)
            slave.fmu.setReal([vr], [value])
            slave.fmu.setRealInputDerivatives([vr] * len(derivatives), [1, 2], derivatives)
        slave.fmu.doStep((k + first) * STEP, STEP)
        if k >= 0:
            for name, value in zip(SIGNALS, slave.fmu.getReal(outputs)):
                rows[name][k] = value
    slave.fmu.freeInstance()
    return rows


def reference_run(h: float, friction: bool = True, duration: float = DURATION) -> dict[str, np.ndarray]:
    """The independent solver's outputs at t = 0, STEP, .. duration on a grid of spacing h (m), from its
    own steady state."""
    solver = Solver(Grid(well(friction), h), TOP_DRIVE, ROCK)
    start = solver.steady_state(MEAN_FORCE, SPEED)
    return simulate(
        solver, start, top_force=Input(top_force), speed=Input(speed), step=STEP, samples=round(duration / STEP)
    )


def errors(rows: dict[str, np.ndarray], reference: dict[str, np.ndarray]) -> dict[tuple, dict[str, float]]:
    """rms(rows - reference) / std(reference) per window and signal; ``rows`` from t = STEP, ``reference``
    from t = 0 (both every STEP)."""
    table = {}
    for start, end in WINDOWS:
        inside = (rows["t"] > start + STEP / 2) & (rows["t"] < end + STEP / 2)
        table[start, end] = {
            k: float(np.sqrt(np.mean((rows[k] - reference[k][1:])[inside] ** 2)) / np.std(reference[k][1:][inside]))
            for k in SIGNALS
        }
    return table
