"""Wave physics: a step in the top force reaches the bit after sum(length_i/c_i), and
the first reflection at the pipe/collar junction has the amplitude the impedances give."""

from __future__ import annotations

import numpy as np
import pytest
from figures import report

from fmu_harness import open_slave, run
from scenario_helpers import paper_well

TOP_FORCE = -855e3
STEP = 10e3  # N, the step added to the top force


def grid_step(fmu_dir, **values) -> float:
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.get("time_step")
    slave.fmu.freeInstance()
    return dt


def step_response(fmu_dir, n_before: int, n_after: int, **values) -> tuple[np.ndarray, float]:
    """Rows (t, outputs) with communication step = internal step, and the step time."""
    dt = grid_step(fmu_dir, **values)
    slave = open_slave(fmu_dir, values | {"top_force": TOP_FORCE})
    t_step = n_before * dt
    rows = run(slave, lambda t: TOP_FORCE + (STEP if t >= t_step - 0.5 * dt else 0.0), (n_before + n_after) * dt, dt)
    slave.fmu.freeInstance()
    return rows, t_step


def test_step_reaches_the_bit_after_the_travel_time(fmu_dir):
    well = paper_well()
    rows, t_step = step_response(fmu_dir, 100, 700)
    dt = rows[1, 0] - rows[0, 0]
    t, bit_velocity = rows[:, 0], rows[:, 4]
    change = np.abs(bit_velocity - bit_velocity[0])
    arrived = t[np.argmax(change > 1e-9 * change.max())]
    expected = t_step + well.travel_time
    report(f"step at {t_step:.6f} s; first bit motion at {arrived:.6f} s; expected {expected:.6f} s; dt = {dt:.3g} s")
    assert abs(arrived - expected) <= dt


def test_first_junction_reflection_has_the_impedance_amplitude(fmu_dir):
    well = paper_well()
    undamped = {"section[1].damping": 0.0, "section[2].damping": 0.0}
    rows, t_step = step_response(fmu_dir, 50, 950, **undamped)
    t, top_velocity = rows[:, 0], rows[:, 1]
    z1, z2 = (s.impedance for s in well.sections)
    tau1 = well.sections[0].travel_time
    before_step = top_velocity[t < t_step - 1e-9].mean()
    incident = top_velocity[(t > t_step + 0.05) & (t < t_step + 2 * tau1 - 0.05)]
    reflected = top_velocity[(t > t_step + 2 * tau1 + 0.01) & (t < t_step + 2 * well.travel_time - 0.01)]
    direct_jump = incident.mean() - before_step
    reflection_jump = reflected.mean() - incident.mean()
    r = (z2 - z1) / (z1 + z2)  # force reflection coefficient at the junction
    report(
        f"top velocity jump {direct_jump:.6g} m/s (expected {STEP / z1:.6g}); "
        f"at 2 tau_1: {reflection_jump:.6g} m/s (expected {-2 * r * STEP / z1:.6g})"
    )
    assert np.ptp(incident) < 1e-9 and np.ptp(reflected) < 1e-9
    assert direct_jump == pytest.approx(STEP / z1, rel=1e-9)
    assert reflection_jump == pytest.approx(-2 * r * STEP / z1, rel=1e-6)
