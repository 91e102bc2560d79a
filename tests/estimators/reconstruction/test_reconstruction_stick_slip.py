"""The validity mask of the reconstruction with side friction (paper section 7.1) against the simulator's own
sliding speeds: in stick-slip no sample is valid while any point of the FMU's string is at or below v_c.
The release of stuck stretches sends fronts along the string shorter than a 100 Hz sample's wave travel
(31 m), behind which the string slides below v_c at times (73-78 s of the stick-slip scenario); the mask
judges each point by the least speed it can have between samples (docs/decisions.md, "The validity mask").

Each communication step the FMU's state is serialized and decoded (fmu_harness) into v(x) and Omega(x) at
every node, so |u| = sqrt(v^2 + (r_o Omega)^2) is the simulator's, node by node (a junction node at either
section's radius, the smaller taken: the stricter check).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from figures import report
from repo_paths import ROOT

from cosim.scenarios.loader import load_scenario
from estimators.reconstruction import reconstruct_bit
from fmu_harness import grid_nodes, open_slave, torsion_start_values

STEP = 1e-2  # s: the record's sample interval unless a test says otherwise
OUTPUTS = ("top_velocity", "top_force_applied", "top_torque", "top_angular_velocity", "bit_angular_velocity")


def run_with_speeds(fmu_dir, cells: int, duration: float, speed, step: float = STEP) -> dict[str, np.ndarray]:
    """The stick-slip scenario's well at ``cells``, the top drive's setpoint ``speed(t)``: the top signals and
    the least sliding speed over the string's nodes (m/s), every ``step`` s."""
    scenario = load_scenario("stick_slip")
    well = scenario.well
    values = torsion_start_values(well, speed=speed(0.0)) | {
        "cells": cells,
        "top_force": -855e3,
        "rock_intrinsic_energy": scenario.intrinsic_energy,
    }
    slave = open_slave(fmu_dir, values)
    x, owner = grid_nodes(slave, well)
    xt, _ = grid_nodes(slave, well, "torsional_cells")
    radius = np.array([s.outer_radius for s in well.sections])[owner]
    z = np.array([s.impedance for s in well.sections])[owner]
    n = round(duration / step)
    rows, slowest = np.empty((n + 1, len(OUTPUTS))), np.empty(n + 1)

    def sample(i: int) -> None:
        rows[i] = slave.get(*OUTPUTS)
        state = slave.fmu.getFMUState()
        data = bytes(slave.fmu.serializeFMUState(state))
        slave.fmu.freeFMUState(state)
        # the model arrays end with Pt, Mt (at the torsional nodes), P, M (at the axial nodes), then the
        # 8-byte checksum; Omega is interpolated at the axial nodes (linear, as the FMU's friction does)
        axial = np.frombuffer(data[len(data) - 8 - 16 * x.size : len(data) - 8], dtype=np.float64).reshape(2, x.size)
        rotary = np.frombuffer(
            data[len(data) - 8 - 16 * x.size - 16 * xt.size : len(data) - 8 - 16 * x.size], dtype=np.float64
        ).reshape(2, xt.size)
        omega, v = np.interp(x, xt, 0.5 * (rotary[0] + rotary[1])), 0.5 * (axial[0] + axial[1])
        slowest[i] = np.min(np.hypot(v, radius * omega))

    assert z.size == x.size
    sample(0)
    for i in range(n):
        slave.fmu.setReal([slave.vr["top_drive_speed"]], [float(speed(i * step))])
        slave.fmu.doStep(i * step, step)
        sample(i + 1)
    slave.fmu.freeInstance()
    return {"t": np.arange(n + 1) * step, "slowest": slowest, **{k: rows[:, j] for j, k in enumerate(OUTPUTS)}}


def check_mask(fmu_dir, cells: int, duration: float, speed, sliding_phases, step: float = STEP) -> None:
    well = load_scenario("stick_slip").well
    record = run_with_speeds(fmu_dir, cells, duration, speed, step)
    estimate = reconstruct_bit(
        well,
        record["t"],
        record["top_force_applied"],
        record["top_velocity"],
        method="characteristics",
        smoother=None,
        top_torque=record["top_torque"],
        top_angular_velocity=record["top_angular_velocity"],
    )
    window = np.isin(record["t"], estimate.t)
    slowest = record["slowest"][window]
    stuck = slowest <= well.friction.velocity
    valid = estimate.valid_mask
    report(
        f"\n{cells} cells, {duration:g} s sampled every {step:g} s: some point at or below v_c on {stuck.mean():.1%} "
        f"of the window, valid {valid.mean():.1%}, valid while stuck {np.sum(valid & stuck)} samples; least |u| on "
        f"valid samples {slowest[valid].min() / well.friction.velocity:.2f} v_c"
    )
    assert stuck.any() and not np.any(valid & stuck)
    for start, end in sliding_phases:  # the mask is not empty where the string slides throughout
        phase = (estimate.t > start) & (estimate.t < end)
        report(f"valid {valid[phase].mean():.1%} of {start:g}-{end:g} s")
        assert valid[phase].mean() > 0.9


@functools.cache
def scenario_speed_source():
    return load_scenario("stick_slip").top_drive_speed_source()


def scenario_speed(t: float) -> float:
    """The stick-slip scenario's top-drive setpoint at t (rad/s)."""
    return float(scenario_speed_source().values(np.array([t]))[0])


def test_the_mask_excludes_every_stick_interval_reduced(fmu_dir) -> None:
    """The scenario to 80 s at 250 cells: through the fronts after the speed-up at 70 s, which the mask by the
    plain reconstructed speed let through (2 samples valid with a node at 0.85 v_c)."""
    check_mask(fmu_dir, 250, 80.0, scenario_speed, [(1.0, 9.0)])


@pytest.mark.slow
@pytest.mark.parametrize("step", [1e-2, 1e-3])
def test_the_mask_excludes_every_stick_interval_in_the_stick_slip_scenario(fmu_dir, step) -> None:
    """The whole scenario at 500 cells, sampled at 100 Hz and at 1 kHz (by the plain reconstructed speed: 29
    samples valid with a node at 0.43 v_c at 100 Hz, none at 1 kHz)."""
    check_mask(fmu_dir, 500, 110.0, scenario_speed, [(1.0, 9.0), (90.0, 109.0)], step)


def test_the_main_jobs_summary_gives_the_stick_slip_severity_and_the_record_reconstructions(tmp_path) -> None:
    """The stick-slip scenario cut to 40 s with a record reconstruction: the true severity, the reconstructed
    one, and none over wholly valid windows (none is: the string sticks from 10 s on, and every 30 s window
    reaches into it)."""
    from cosim.run.simulation import simulate
    from estimators.metrics import stick_slip_severity
    from estimators.reconstruction.options import DEFAULT_SEVERITY_WINDOW

    text = (ROOT / "cosim" / "scenarios" / "stick_slip.toml").read_text()
    path = tmp_path / "s.toml"
    path.write_text(text.replace("duration = 110.0", "duration = 40.0") + '\n[estimators.record]\nsmoother = "none"\n')
    result = simulate(load_scenario(path))
    figures = result.summary()
    omega = result.signals["bit_angular_velocity"]
    samples = round(DEFAULT_SEVERITY_WINDOW / 1e-2)
    assert figures["stick_slip_severity"][0] == np.nanmax(stick_slip_severity(omega, samples)) > 1.0
    bit = result.record["record"]
    assert figures["record_valid_fraction"][0] == bit.valid_fraction < 0.5
    assert figures["record_stick_slip_severity"][0] == np.nanmax(stick_slip_severity(bit.bit_angular_velocity, samples))
    assert figures["record_stick_slip_severity_valid"][0] is None
    assert np.isfinite(figures["record_bit_torque_q_ac"][0])
