"""A held input set at a communication point inside an internal step acts from that point: the step takes
the input's exact integral (its mean over the step, piecewise: the old value up to the point, the new one
after; fmu_models/model_interface.h, ModelValues.means), not the new value over the whole step.

The case: the torsion off bottom without side friction (the pull of 1.2 MN lifts the bit), a linear system
in the setpoint; the top drive's setpoint stepped from 0 to 5 rad/s. Set at t_k + dt/2, the step's mean
is the average of the step set at t_k and at t_(k+1), so by linearity every torsional output at the grid
times after it is the average of those two runs' (to round-off); a step taken as acting from t_k (the
new value over the whole internal step) equals the first run instead."""

from __future__ import annotations

import numpy as np

from fmu_harness import open_slave, torsion_start_values
from scenario_helpers import paper_well

SIGNALS = ("top_torque", "top_angular_velocity", "bit_angular_velocity", "bit_torque")
PULL = -1.2e6  # N: the bit hangs off bottom
SPEED = 5.0  # rad/s: the setpoint after the step
STEP_AT = 40  # the internal step whose start (or middle) the setpoint steps at
SAMPLES = 400  # grid times recorded after it


def step_response(fmu_dir, fraction: float, restored: bool = False) -> np.ndarray:
    """The torsional outputs at the grid times t_(STEP_AT + 1) .. with the setpoint stepped to SPEED at
    t_STEP_AT + fraction dt (communication points on the grid, and one there); ``restored``: the FMU state
    serialized right after the setpoint is set, and the run continued from it in a fresh instance."""
    values = torsion_start_values(paper_well(), speed=0.0) | {"cells": 200, "top_force": PULL, "start_at_rest": True}
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.get("time_step")
    t = 0.0
    for _ in range(STEP_AT):
        slave.fmu.doStep(t, dt)
        t += dt
    if fraction > 0:
        slave.fmu.doStep(t, fraction * dt)
        t += fraction * dt
    slave.fmu.setReal([slave.vr["top_drive_speed"]], [SPEED])
    if restored:
        data = slave.fmu.serializeFMUState(slave.fmu.getFMUState())
        slave.fmu.freeInstance()
        slave = open_slave(fmu_dir, values)
        slave.fmu.setFMUState(slave.fmu.deserializeFMUState(data))
    rows = []
    slave.fmu.doStep(t, (STEP_AT + 1) * dt - t)
    t = (STEP_AT + 1) * dt
    for _ in range(SAMPLES):
        rows.append(slave.get(*SIGNALS, "bit_on_bottom"))
        slave.fmu.doStep(t, dt)
        t += dt
    slave.fmu.freeInstance()
    rows = np.array(rows)
    assert not rows[:, -1].any()  # off bottom throughout: the linear case
    return rows[:, :-1]


def test_a_setpoint_set_inside_an_internal_step_acts_from_its_communication_point(fmu_dir):
    at_start, at_end, halfway = (step_response(fmu_dir, f) for f in (0.0, 1.0, 0.5))
    shift = np.max(np.abs(at_start - at_end), axis=0)  # what half a step's delay changes, per signal
    scale = np.max(np.abs(at_start), axis=0)
    assert np.all(shift > 1e-4 * scale)  # the test sees the step's timing
    deviation = np.max(np.abs(halfway - 0.5 * (at_start + at_end)), axis=0)
    assert np.all(deviation <= 1e-9 * scale)


def test_the_part_of_the_step_before_the_setting_survives_a_serialized_state(fmu_dir):
    # The slave carries the integral of the old setpoint over the part of the internal step before the
    # communication point into the FMU state.
    assert np.array_equal(step_response(fmu_dir, 0.5, restored=True), step_response(fmu_dir, 0.5))
