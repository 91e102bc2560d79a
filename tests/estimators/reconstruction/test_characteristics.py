"""The state along the whole string (paper section 7.1: "for all drill-string points"), reconstructed with
the wall's kinetic friction, against the FMU's own profiles.

The FMU's serialized state gives v, w, Omega, tau at every node (fmu_harness), snapshots every 50 ms of a
5 s run (friction on, 10 rad/s, the paper's top force) at 1000 and 2000 cells; the reconstruction takes the
Richardson record of the two runs' top signals and keeps the state at six depths (pipe, build, tangent,
the junction, collars). Axially the FMU is converged: v and w reach Q_ac >= 25 dB (the bit's target) against
the Richardson profiles at every depth. Torsionally the FMU's profiles carry a first-order error (its
wall friction lumped per node) as large as the swing, so the checks are the FMU's convergence and its
own accuracy: its Omega approaches the reconstruction as its cells double, the distance falling by >= 1.5
(first order: 2; measured 2.0-3.3), and its tau at 1000 cells lies within its measured profile accuracy
(3.4e-3 of the wall torque) of the reconstruction (measured: within 4e-4; the distance stops halving at
the junction, where it reaches the reconstruction's own few N m).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from figures import report

from estimators.reconstruction.characteristics import TopRecord, march_string
from estimators.well import SideFriction
from fmu_harness import open_slave, state_profiles, torsion_profiles, torsion_start_values
from scenario_helpers import paper_well

DT = 1e-3
DEPTHS = (500.0, 1000.0, 1300.0, 1600.0, 1750.0, 1900.0)
TOP = ("top_velocity", "top_force_applied", "top_angular_velocity", "top_torque")
WELL = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
#: The FMU's torque profile at 1000 cells against the soft-string integral, relative to the whole wall
#: torque (docs/model.md, "What the checks measured").
TAU_PROFILE_ACCURACY = 3.4e-3


def run(fmu_dir, cells: int, duration: float = 5.0, every: int = 50) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """The top signals per sample (n, 4) and, every ``every`` samples from 1 s to 4 s, (v, w, Omega, tau) x
    DEPTHS (linear between the FMU's nodes)."""
    slave = open_slave(
        fmu_dir,
        torsion_start_values(WELL, speed=10.0) | {"cells": cells, "top_force": -855e3, "rock_intrinsic_energy": 57e6},
    )
    n = round(duration / DT)
    rows, snapshots = np.empty((n + 1, len(TOP))), {}
    rows[0] = slave.get(*TOP)
    for i in range(n):
        slave.fmu.setReal([slave.vr["top_force"]], [-855e3 + 4e3 * np.sin(2 * np.pi * (i + 1) * DT)])
        slave.fmu.doStep(i * DT, DT)
        rows[i + 1] = slave.get(*TOP)
        if (i + 1) % every == 0 and 1.0 <= (i + 1) * DT <= 4.0:
            x, v, w = state_profiles(slave, WELL)
            xt, omega, tau = torsion_profiles(slave, WELL)
            snapshots[i + 1] = np.array(
                [[np.interp(d, x, y) for d in DEPTHS] for y in (v, w)]
                + [[np.interp(d, xt, y) for d in DEPTHS] for y in (omega, tau)]
            )
    slave.fmu.freeInstance()
    return rows, snapshots


def test_the_state_along_the_string_against_the_fmus_profiles(fmu_dir) -> None:
    (top_a, snap_a), (top_b, snap_b) = run(fmu_dir, 1000), run(fmu_dir, 2000)
    keys = sorted(snap_a)
    coarse, fine = (np.array([s[k] for k in keys]) for s in (snap_a, snap_b))  # (snapshot, variable, depth)
    reference = 2.0 * fine - coarse
    marched = march_string(WELL, DT, TopRecord(*(2.0 * top_b - top_a).T), depths=DEPTHS)
    profiles = marched.profiles
    assert np.array_equal(profiles.depth, DEPTHS)
    estimate = np.array(
        [[getattr(profiles, name)[:, k] for name in ("velocity", "force", "angular_velocity", "torque")] for k in keys]
    )
    assert np.all(np.isfinite(estimate)) and marched.sliding[keys].all()
    for q, name in enumerate(("v", "w")):
        truth = reference[:, q, :]
        q_ac = 10 * np.log10(np.sum((truth - truth.mean(0)) ** 2, 0) / np.sum((estimate[:, q, :] - truth) ** 2, 0))
        report(f"{name}: Q_ac against the Richardson profiles at {DEPTHS} m: {np.round(q_ac, 1)} dB")
        assert np.all(q_ac >= 25.0)
    distance = [np.sqrt(np.mean((estimate[:, 2, :] - fmu[:, 2, :]) ** 2, 0)) for fmu in (coarse, fine)]
    report(
        f"Omega: rms distance to the FMU at 2000 cells {np.round(distance[1], 4)} rad/s, falling by "
        f"{np.round(distance[0] / distance[1], 2)} from 1000"
    )
    assert np.all(distance[0] / distance[1] >= 1.5)
    wall_torque = float(np.mean(top_b[:, 3]) - np.mean(reference[:, 3, -1]))  # above the deepest depth
    gap = np.sqrt(np.mean((estimate[:, 3, :] - coarse[:, 3, :]) ** 2, 0))
    report(
        f"tau: rms distance to the FMU at 1000 cells {np.round(gap, 1)} N m, of the wall torque above "
        f"{DEPTHS[-1]:g} m, {wall_torque:.0f} N m"
    )
    assert np.all(gap <= TAU_PROFILE_ACCURACY * wall_torque)
