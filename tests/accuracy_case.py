"""The case the FMU's accuracy with torsion, side friction and the bit on bottom is judged on, run by the
FMU and by the independent solver (reference_solver.py), and the error table between them.

The paper's well with torsion (the default scenario's), the paper's side friction (mu_s 0.45, mu_k 0.28,
v_c 0.25 m/s: every contact point slides at 10-12 rad/s, faster than 0.6 m/s), sandstone (57 MPa), the
top drive's default PI. From the steady state at -855 kN and 10 rad/s: the default scenario's 4 kN 1 Hz
sine on the top force, faded in over 0.5 s; a setpoint step 10 -> 12 rad/s over 0.1 s; a +10 kN top-force
step over 0.2 s (the three C2: 6u^5 - 15u^4 + 10u^3). SHORT, the tests' and the benchmark's: the steps at 2
and 4 s, windows 1-2 s (the sine), 2-4 s (the speed step), 4-6 s (the force step); ISSUE, the issue's
timeline: the steps at 40 and 60 s, windows 20-40, 40-60, 60-80 s. Without friction: the same, mu = 0.

At every 1 ms communication point each input is set with its first two derivatives, so the FMU and the
reference take the same piecewise quadratic inputs: held inputs (or a sine started with a kink) would make
the solution's derivatives jump, which no second-order scheme converges on. The FMU first runs SETTLE s
at the start inputs: its marched steady start is not quite its grid's steady state (without the settle the
torsional outputs are up to 4.0e-4 of their std off at 500 cells, with it 8.3e-5; 80 or 120 s change the
errors by 1.2e-6 of the std at most), and the issue's windows begin 20 s into a run; the reference starts in
its own grid's steady state.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from reference_solver import OUTPUTS, Grid, Input, Rock, Solver, TopDrive, simulate

from estimators.well import SideFriction
from fmu_harness import open_slave, torsion_start_values
from scenario_helpers import paper_well

FRICTION = SideFriction(0.45, 0.28, 0.25)
ROCK = Rock(57e6)  # Pa: sandstone
TOP_DRIVE = TopDrive()
MEAN_FORCE, AMPLITUDE, FREQUENCY = -855e3, 4e3, 1.0  # N, N, Hz
SPEED, SPEED_STEP_TO = 10.0, 12.0  # rad/s
SINE_RAMP, SPEED_RAMP, FORCE_RAMP, FORCE_STEP = 0.5, 0.1, 0.2, 10e3  # s, s, s, N
STEP = 1e-3  # s: the communication step
SETTLE = 40.0  # s: the FMU's run at the start inputs before the case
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


@dataclass(frozen=True)
class Case:
    """The timeline (s): when the speed and force steps start, the duration and the error windows."""

    speed_step_at: float
    force_step_at: float
    duration: float
    windows: tuple[tuple[float, float], ...]

    def top_force(self, t: float) -> tuple[float, float, float]:
        """The top force (N) and its first two time derivatives: the mean, the sine faded in over SINE_RAMP
        and the smoothed step."""
        omega = 2 * math.pi * FREQUENCY
        sine = (math.sin(omega * t), omega * math.cos(omega * t), -omega * omega * math.sin(omega * t))
        fade = smooth_step(t, 0.0, SINE_RAMP)
        faded = (
            sine[0] * fade[0],
            sine[1] * fade[0] + sine[0] * fade[1],
            sine[2] * fade[0] + 2 * sine[1] * fade[1] + sine[0] * fade[2],
        )
        step = smooth_step(t, self.force_step_at, FORCE_RAMP)
        return tuple((MEAN_FORCE if j == 0 else 0.0) + AMPLITUDE * faded[j] + FORCE_STEP * step[j] for j in range(3))

    def speed(self, t: float) -> tuple[float, float, float]:
        """The top drive's setpoint (rad/s) and its first two time derivatives: the smoothed step."""
        step = smooth_step(t, self.speed_step_at, SPEED_RAMP)
        return tuple((SPEED if j == 0 else 0.0) + (SPEED_STEP_TO - SPEED) * step[j] for j in range(3))


SHORT = Case(2.0, 4.0, 6.0, ((1.0, 2.0), (2.0, 4.0), (4.0, 6.0)))
ISSUE = Case(40.0, 60.0, 80.0, ((20.0, 40.0), (40.0, 60.0), (60.0, 80.0)))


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


def drive(slave, inputs: dict, duration: float, step: float, outputs, settle: float = 0.0) -> dict[str, np.ndarray]:
    """Step the slave ``settle`` + ``duration`` (s): the settle in one doStep at the inputs' values at t = 0
    (each input name -> t -> (value, first, second derivative), constant before t = 0: checked), then
    communication steps ``step``, each input set at every point with its first two derivatives
    (fmi2SetRealInputDerivatives), t counted from the end of ``settle``; the outputs at t = step .. duration.
    The FMU's internal steps do not depend on the communication points, so the settle in one call is the
    settle in steps, to the bit."""
    first, n = round(settle / step), round(duration / step)
    rows = {"t": step * np.arange(1, n + 1)} | {name: np.empty(n) for name in outputs}
    references = [slave.vr[name] for name in outputs]

    def set_inputs(t: float) -> None:
        for name, signal in inputs.items():
            value, *derivatives = signal(t)
            slave.fmu.setReal([slave.vr[name]], [value])
            slave.fmu.setRealInputDerivatives([slave.vr[name]] * len(derivatives), [1, 2], derivatives)

    if first:
        moving = [name for name, signal in inputs.items() if signal(-first * step) != signal(0.0)]
        if moving:
            raise ValueError(f"drive settles at constant inputs: {moving} change from t = {-first * step} s to 0")
        set_inputs(0.0)
        slave.fmu.doStep(0.0, first * step)
    for k in range(n):
        set_inputs(k * step)
        slave.fmu.doStep((k + first) * step, step)
        for name, value in zip(outputs, slave.fmu.getReal(references)):
            rows[name][k] = value
    return rows


def start_values(cells: int, friction: bool = True) -> dict:
    """The FMU's start values of the case on ``cells`` cells: the well, the top drive at SPEED, the start's top
    force and the rock."""
    return torsion_start_values(well(friction), speed=SPEED) | {
        "cells": cells,
        "top_force": MEAN_FORCE,
        "rock_intrinsic_energy": ROCK.intrinsic_energy,
    }


def fmu_run(fmu_dir, cells: int, friction: bool = True, case: Case = SHORT) -> dict[str, np.ndarray]:
    """The FMU's outputs at the communication points t = STEP .. duration of the case, after SETTLE of the
    case's start inputs, the inputs given with their derivatives (:func:`drive`)."""
    slave = open_slave(fmu_dir, start_values(cells, friction))
    inputs = {"top_force": case.top_force, "top_drive_speed": case.speed}
    rows = drive(slave, inputs, case.duration, STEP, SIGNALS, settle=SETTLE)
    slave.fmu.freeInstance()
    return rows


def reference_run(h: float, friction: bool = True, case: Case = SHORT) -> dict[str, np.ndarray]:
    """The independent solver's outputs at t = 0, STEP, .. duration on a grid of spacing h (m), from its
    own steady state."""
    solver = Solver(Grid(well(friction), h), TOP_DRIVE, ROCK)
    start = solver.steady_state(MEAN_FORCE, SPEED)
    samples = round(case.duration / STEP)
    return simulate(solver, start, top_force=Input(case.top_force), speed=Input(case.speed), step=STEP, samples=samples)


#: The (h in m, friction) of the reference runs stored in tests/data/accuracy_reference.npz (made by
#: tests/data/make_accuracy_reference.py): the standard reference's grids (5 and 2.5 m), the coarser one its
#: convergence test takes (10 m), and without friction the fine reference's (1.25 and 0.625 m).
STORED = (
    (10.0, True),
    (5.0, True),
    (2.5, True),
    (10.0, False),
    (5.0, False),
    (2.5, False),
    (1.25, False),
    (0.625, False),
)
REFERENCE_FILE = Path(__file__).resolve().parent / "data" / "accuracy_reference.npz"


def reference_key(h: float, friction: bool, name: str) -> str:
    """The name of output ``name`` of ``reference_run(h, friction)`` in the stored file."""
    return f"{'friction' if friction else 'no_friction'}_{h:g}m_{name}"


@functools.cache
def accuracy_reference(h: float, friction: bool = True) -> dict[str, np.ndarray]:
    """``reference_run(h, friction)`` of the SHORT case: the stored outputs where (h, friction) is in STORED
    (the same to 1e-9 of each std: tests/fmu_models/drillstring/test_accuracy_reference.py), else solved."""
    if (h, friction) not in STORED:
        return reference_run(h, friction)
    with np.load(REFERENCE_FILE) as stored:
        rows = {name: stored[reference_key(h, friction, name)] for name in OUTPUTS}
    return rows | {"t": STEP * np.arange(len(rows[OUTPUTS[0]]))}


def extrapolated(coarse: dict[str, np.ndarray], fine: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Richardson's (4 f(h/2) - f(h)) / 3 of a second-order solver's outputs on grids h and h/2."""
    return {k: (4 * fine[k] - coarse[k]) / 3 for k in coarse}


def errors(rows, reference, case: Case = SHORT, statistic=None) -> dict[tuple, dict[str, float]]:
    """rms(rows - reference) / std(reference) per window and signal (``statistic``: another function of
    the difference than the rms, e.g. np.mean for the offset); ``rows`` from t = STEP, ``reference`` from
    t = 0 (both every STEP)."""
    statistic = statistic or (lambda e: np.sqrt(np.mean(e**2)))
    table = {}
    for start, end in case.windows:
        inside = (rows["t"] > start + STEP / 2) & (rows["t"] < end + STEP / 2)
        table[start, end] = {
            k: float(statistic((rows[k] - reference[k][1:])[inside]) / np.std(reference[k][1:][inside]))
            for k in SIGNALS
        }
    return table


def without_start(rows: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """A reference's outputs from t = STEP on, as an FMU run's (to compare two references with errors)."""
    return {k: v[1:] for k, v in rows.items()}


def sine_pull(force: float, amplitude: float, frequency: float):
    """t -> the top force (N) and its first two time derivatives: `force` and a sine of `amplitude` (N) at
    `frequency` (Hz) faded in over SINE_RAMP."""

    def top_force(t: float) -> tuple[float, float, float]:
        w, fade = 2 * math.pi * frequency, smooth_step(t, 0.0, SINE_RAMP)
        sine = (math.sin(w * t), w * math.cos(w * t), -w * w * math.sin(w * t))
        return (
            force + amplitude * sine[0] * fade[0],
            amplitude * (sine[1] * fade[0] + sine[0] * fade[1]),
            amplitude * (sine[2] * fade[0] + 2 * sine[1] * fade[1] + sine[0] * fade[2]),
        )

    return top_force


def transient_errors(
    fmu_dir, a_well, top_drive: TopDrive, rock: Rock, force: float, speed: float, top_force, outputs, cells=(250, 500)
) -> dict[int, dict[str, float]]:
    """rms(FMU - reference) / std(reference) of each output over t > 1 s of 3 s from the steady state at the top
    force `force` (N) and the top drive's speed (rad/s), under the input top_force (sine_pull) at that speed, per
    number of the FMU's cells; the reference the solver at 5 and 2.5 m extrapolated. Raises OutOfRegime where the
    solver's smooth regime does not hold."""
    duration, samples = 3.0, round(3.0 / STEP)

    def setpoint(t: float) -> tuple[float, float, float]:
        return (speed, 0.0, 0.0)

    runs = []
    for h in (5.0, 2.5):
        solver = Solver(Grid(a_well, h), top_drive, rock)
        start = solver.steady_state(force, speed)
        runs.append(
            simulate(solver, start, top_force=Input(top_force), speed=Input(setpoint), step=STEP, samples=samples)
        )
    reference = extrapolated(*runs)
    table = {}
    for n in cells:
        values = torsion_start_values(a_well, speed=speed, kp=top_drive.kp, ki=top_drive.ki) | {
            "cells": n,
            "top_force": force,
            "rock_intrinsic_energy": rock.intrinsic_energy,
            "top_drive_inertia": top_drive.inertia,
        }
        slave = open_slave(fmu_dir, values)
        rows = drive(slave, {"top_force": top_force, "top_drive_speed": setpoint}, duration, STEP, outputs)
        slave.fmu.freeInstance()
        inside = rows["t"] > 1.0
        table[n] = {
            k: float(np.sqrt(np.mean((rows[k] - reference[k][1:])[inside] ** 2)) / np.std(reference[k][1:][inside]))
            for k in outputs
        }
    return table
