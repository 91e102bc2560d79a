"""Drilling over random draws of the BHA's mass and inertia, the rock, the top drive's speed and gains, the top force
and the grid: without side friction the steady start is exact, so the FMU must hold it to round-off wherever the
model's steady state is stable, under every top and bit law; and a transient must converge to the independent
solver's (tests/reference_solver.py) at second order wherever the solver's smooth regime holds. The draws found the
deep cut's stop (test_deep_cut.py; docs/decisions.md, "A deep cut goes on cutting")."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from accuracy_case import sine_pull, transient_errors
from figures import report
from reference_solver import OutOfRegime, Rock, TopDrive

from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values
from scenario_helpers import paper_well


def weakening_share(well, eps: float, v: float, omega: float) -> float:
    """How fast the torque on bit falls with the bit's speed at a fixed axial speed, kt d / Omega (N m s; kt = a^2
    eps / 2, d = v / Omega), over the collars' torsional impedance Zt = J sqrt(G rho): the cutting law is a negative
    damping at the bit against the string's. Near a share of 1 the model's steady state grows from round-off within
    a second: measured over 0.5 s, 1.9e-9 relative at a share of 1.01, 3.4e-11 at 1.08, 2e-13 at 0.95."""
    collars, bit = well.sections[-1], well.bit
    zt = collars.polar_moment * math.sqrt(collars.shear_modulus * collars.density)
    return 0.5 * bit.radius**2 * eps * v / omega**2 / zt


def with_top(values: dict, rng: np.random.Generator, kind: str) -> dict:
    """The start values with the top and bit law of `kind`: the force top (as given), the rigid velocity top at a
    hook speed of 1 mm/s to 0.3 m/s, the same on a drawworks line (1e5-1e8 N/m, a block of 0.1-30 t), or the
    regenerative law (3-8 blades) under the velocity top."""
    if kind == "force top":
        return values
    values = values | {"top_boundary": 1, "top_velocity_setpoint": 10 ** rng.uniform(-3, -0.5)}
    if kind == "drawworks line":
        values |= {"drawworks_stiffness": 10 ** rng.uniform(5, 8), "drawworks_mass": 10 ** rng.uniform(2, 4.5)}
    if kind == "regenerative":
        values |= {"bit_law": 1, "bit_blades": int(rng.integers(3, 9))}
    return values


@pytest.mark.parametrize(
    ("kind", "draws", "least", "least_deep"),  # the regenerative law had no limit: its draws need none beyond it
    [("force top", 60, 30, 5), ("velocity top", 30, 20, 2), ("drawworks line", 30, 20, 2), ("regenerative", 30, 20, 0)],
)
def test_steady_drilling_holds_to_round_off_over_random_bhas_rocks_and_speeds(fmu_dir, kind, draws, least, least_deep):
    # Without side friction the steady start is exact, so wherever the model's steady state is stable the FMU must
    # hold it to round-off, whatever the BHA, the rock, the speed, the grid and the top (with_top). Draws (seeded)
    # of the BHA's mass (1-50 t) and inertia (1-1000 kg m^2), the rock (3-300 MPa), the speed (0.5-20 rad/s), the
    # top force, the cells and the top's parameters; draws whose bit lifts off at the start, or whose share of
    # weakening (weakening_share) exceeds 1/2, are left out. In 320 draws of a trial sweep two left the steady state
    # fast, at shares of 1.5 and 2.3; the reference solver, given the first, diverges too (the bit stops drilling
    # within 0.5 s). On the law that cut only beyond the static limit the largest drift of the force top's draws
    # was 58 (the deep draws stopped).
    rng = np.random.default_rng(2026)
    base = paper_well()
    names = ("weight_on_bit", "torque_on_bit", "bit_velocity", "bit_angular_velocity", "top_torque")
    if kind != "force top":
        names += ("hook_force",)
    drifts, deep = [], 0
    for _ in range(draws):
        bha = dataclasses.replace(base.bha, mass=10 ** rng.uniform(3, 4.7), inertia=10 ** rng.uniform(0, 3))
        well = dataclasses.replace(base, bha=bha)
        eps, speed, force = 10 ** rng.uniform(6.5, 8.5), rng.uniform(0.5, 20), rng.uniform(-0.95e6, -0.5e6)
        values = torsion_start_values(well, speed=speed, inertia=10 ** rng.uniform(1, 4)) | {
            "cells": int(rng.choice([100, 250, 500])),
            "top_force": force,
            "rock_intrinsic_energy": eps,
        }
        values = with_top(values, rng, kind)
        slave = open_slave(fmu_dir, values)
        start = dict(zip(names, slave.get(*names)))
        if not (start["bit_velocity"] > 0 and weakening_share(well, eps, start["bit_velocity"], speed) < 0.5):
            slave.fmu.freeInstance()
            continue
        outputs = (*TORSION_OUTPUTS, "hook_force")  # the velocity top's: top_force is not its input
        rows = columns(run(slave, lambda t, held=force: held, 0.5, 1e-2, outputs=outputs), outputs)
        slave.fmu.freeInstance()
        drifts.append(max(float(np.max(np.abs(rows[n] / start[n] - 1))) for n in names))
        deep += start["bit_velocity"] / speed > (bha.inertia / bha.mass) * 2 * well.bit.zeta / well.bit.radius
    report(f"steady drilling, {kind}, {len(drifts)} draws ({deep} deep): largest drift over 0.5 s {max(drifts):.2e}")
    assert len(drifts) >= least and deep >= least_deep
    assert max(drifts) <= 1e-10  # measured 8.8e-13 (force top) to 1.9e-11 (drawworks line)


TRANSIENT = ("weight_on_bit", "bit_velocity", "bit_angular_velocity", "bit_torque", "top_torque", "top_velocity")


@pytest.mark.slow  # 40 draws, the solver on two grids and the FMU on two for each in the regime: about 100 s
def test_transients_over_random_bhas_rocks_and_drives_converge_to_the_reference_at_second_order(fmu_dir):
    # Draws of the BHA (3-50 t, 3-1000 kg m^2), the rock (3-300 MPa), the speed (2-15 rad/s), the top drive's gains
    # (1e3-1e5), the top force and a sine of 2-30 kN at 0.3-3 Hz on it, 3 s. The solver's smooth regime (the bit
    # drilling throughout) holds for most of them; the rest are left out. Measured: 29 of the 40 in the regime,
    # rms(FMU - solver) / std at most 7.7e-5 at 500 cells, at least 3.48 per doubling from 250 cells (in a trial of
    # 52 other draws: 26 in the regime, at most 5.5e-4, 3.89-5.96, cuts up to 0.39 m/rad, inertias down to 5.9 kg
    # m^2).
    rng = np.random.default_rng(7)
    base = paper_well()
    ratios, worst = [], 0.0
    for _ in range(40):
        bha = dataclasses.replace(base.bha, mass=10 ** rng.uniform(3.5, 4.7), inertia=10 ** rng.uniform(0.5, 3))
        well = dataclasses.replace(base, bha=bha)
        eps, speed, force = 10 ** rng.uniform(6.5, 8.5), rng.uniform(2, 15), rng.uniform(-0.9e6, -0.6e6)
        top_force = sine_pull(force, rng.uniform(2e3, 30e3), rng.uniform(0.3, 3))
        top_drive = TopDrive(2000.0, 10 ** rng.uniform(3, 5), 10 ** rng.uniform(3, 5))
        try:
            errors = transient_errors(fmu_dir, well, top_drive, Rock(eps), force, speed, top_force, TRANSIENT)
        except OutOfRegime:
            continue
        worst = max(worst, *errors[500].values())
        ratios.append(min(errors[250][k] / errors[500][k] for k in TRANSIENT))
    report(f"random transients: {len(ratios)} in the regime, worst {worst:.2e} at 500 cells, ratios {min(ratios):.2f}+")
    assert len(ratios) >= 15
    assert worst <= 2e-3  # the target at 500 cells
    assert min(ratios) >= 3  # 4 for second order
