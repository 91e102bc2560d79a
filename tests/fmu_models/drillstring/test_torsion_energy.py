"""Energy with torsion, side friction, stick-slip and lift-off (g = 0, so that gravity does no work):
the work done on the string at its ends equals the change of its kinetic and strain energy, axial and
torsional, plus what the damping and the side friction dissipated; with the BHA, the work at the top
equals the change of the string's and the BHA's energy plus all dissipation, the bit's included."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from figures import report

from estimators.well import SideFriction
from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values
from scenario_helpers import paper_well

MEAN, AMPLITUDE, FREQUENCY = 85e3, 90e3, 0.5  # N, N, Hz: the top force lifts the bit off every period
SPEED = 2.0  # rad/s: slow enough for the bit to stick


def violent_run(
    fmu_dir, well, cells: int, duration: float = 20.0, eps: float = 57e6, speed: float = SPEED
) -> dict[str, np.ndarray]:
    """One output per internal step, the initial one included (eps: the rock's, Pa; speed: the top drive's, rad/s)."""
    slave = open_slave(
        fmu_dir,
        torsion_start_values(well, speed=speed) | {"cells": cells, "top_force": MEAN, "rock_intrinsic_energy": eps},
    )
    (dt,) = slave.get("time_step")
    first = [0.0, *slave.get(*TORSION_OUTPUTS)]
    rows = run(
        slave, lambda t: MEAN + AMPLITUDE * math.sin(2 * math.pi * FREQUENCY * t), duration, dt, outputs=TORSION_OUTPUTS
    )
    slave.fmu.freeInstance()
    return columns(np.vstack([first, rows]))


def balances(r: dict[str, np.ndarray], well) -> dict[str, float]:
    t = r["t"]
    top = r["top_force_applied"] * r["top_velocity"] + r["top_torque"] * r["top_angular_velocity"]
    bit = r["bit_force"] * r["bit_velocity"] + r["bit_torque"] * r["bit_angular_velocity"]
    string = r["string_kinetic_energy"] + r["string_strain_energy"]
    bha = 0.5 * well.bha.mass * r["bit_velocity"] ** 2 + 0.5 * well.bha.inertia * r["bit_angular_velocity"] ** 2
    # The BHA is integrated by the trapezoidal rule: it takes the mean force times the mean velocity of a
    # step, where the string's end gives the mean of their products: dt/4 dF dv per step apart.
    coupling = (
        0.25
        * np.sum(
            np.diff(r["bit_force"]) * np.diff(r["bit_velocity"])
            + np.diff(r["bit_torque"]) * np.diff(r["bit_angular_velocity"])
        )
        * (t[1] - t[0])
    )
    return {
        "string work": float(np.trapezoid(top - bit, t)),
        "top work": float(np.trapezoid(top, t)),
        "string change": float(string[-1] - string[0]),
        "bha change": float(bha[-1] - bha[0]),
        "damping": float(r["damping_dissipation"][-1]),
        "friction": float(r["side_friction_dissipation"][-1]),
        "bit": float(r["bit_dissipation"][-1]),
        "coupling": float(coupling),
        "stuck": float(np.mean(r["bit_angular_velocity"] == 0.0)),
        "off": float(np.mean(r["bit_on_bottom"] < 0.5)),
    }


def printed(name: str, e: dict[str, float]) -> None:
    string = e["string change"] + e["damping"] + e["friction"]
    full = string + e["bha change"] + e["bit"] + e["coupling"]
    report(
        f"{name}: string work {e['string work']:.10g} J = change + damping + friction {string:.10g} J "
        f"({string / e['string work'] - 1:+.1e}); top work {e['top work']:.10g} J = with the BHA and the bit "
        f"{full:.10g} J ({full / e['top work'] - 1:+.1e}; the coupling {e['coupling']:.4g} J); dissipated: damping "
        f"{e['damping']:.4g}, friction {e['friction']:.4g}, bit {e['bit']:.4g} J; bit stuck {e['stuck']:.0%}, "
        f"off bottom {e['off']:.0%} of the time"
    )


def violent_well(exact_grid: bool):
    """The paper's well without gravity, with the paper's friction; on the exact grid the collars are
    shortened to a seventh of the pipe's travel time and G = E, so that both waves run at CFL = 1."""
    well = dataclasses.replace(paper_well(), gravity=0.0, friction=SideFriction(0.45, 0.28, 0.25))
    if not exact_grid:
        return well
    pipe, collars = well.sections
    length = collars.wave_speed * pipe.travel_time / 7
    return dataclasses.replace(
        well,
        sections=(
            dataclasses.replace(pipe, shear_modulus=pipe.youngs_modulus),
            dataclasses.replace(collars, length=length, shear_modulus=collars.youngs_modulus),
        ),
    )


@pytest.mark.parametrize(
    ("bha_inertia", "eps"),
    [(None, 57e6), (10.0, 5e6)],
    ids=["the paper's BHA", "a light BHA cutting deep in a soft rock"],
)
def test_energy_balances_to_round_off_on_an_exact_characteristic_grid(fmu_dir, bha_inertia, eps):
    # The light BHA (10 kg m^2 for 30 t, a soft rock of 5 MPa) cuts beyond the limit (Bv / Bw)(2 zeta / a) and lands
    # with deep cuts (measured: 8587 of its 8818 cutting steps deeper than (I_b / M_b)(2 zeta / a), up to 0.67
    # m/rad): the bit law's continuation of a cut (docs/decisions.md, "A deep cut goes on cutting") books its work
    # like any cut (measured: 8.9e-16 and 3.3e-15 of the works).
    well = violent_well(exact_grid=True)
    if bha_inertia is not None:
        well = dataclasses.replace(well, bha=dataclasses.replace(well.bha, inertia=bha_inertia))
    e = balances(violent_run(fmu_dir, well, 8 * 64, eps=eps), well)
    printed("CFL = 1 everywhere", e)
    assert e["stuck"] > 0.01 and e["off"] > 0.1 and e["friction"] > 0.2 * e["top work"]  # the violent case
    string = e["string change"] + e["damping"] + e["friction"]
    assert string == pytest.approx(e["string work"], rel=1e-10)
    full = string + e["bha change"] + e["bit"] + e["coupling"]
    assert full == pytest.approx(e["top work"], rel=1e-10)


@pytest.mark.parametrize(("speed", "falls"), [(SPEED, True), (20.0, False)], ids=["sticking", "sliding"])
def test_the_friction_dissipation_falls_only_while_motions_are_held(fmu_dir, speed, falls):
    """On the exact grid, side_friction_dissipation is the wall's work plus the strain energy the kept force of a
    held motion changes (docs/model.md, "Side friction"), which has either sign: at 2 rad/s, the bit sticking, it
    falls in some steps (78 of 25 600, 22 J in all against 191 kJ); at 20 rad/s nothing sticks, and it never falls
    (the implicit Coulomb step only takes kinetic energy)."""
    r = violent_run(fmu_dir, violent_well(exact_grid=True), 8 * 64, speed=speed)
    steps = np.diff(r["side_friction_dissipation"])
    report(
        f"{speed:g} rad/s: falls in {int(np.sum(steps < 0))} of {steps.size} steps, by {-steps[steps < 0].sum():.3g} J"
    )
    assert (np.min(r["bit_angular_velocity"]) <= 0.0) == falls  # the bit sticks (or turns back) at the slow speed
    if falls:
        assert 0.0 < -steps[steps < 0].sum() < 1e-3 * r["side_friction_dissipation"][-1]
    else:
        assert np.all(steps >= 0.0)


def test_energy_is_never_created_on_the_papers_grid_and_its_loss_falls_with_the_cells(fmu_dir):
    # The sections' travel times are not commensurate there: the axial waves of one section have their feet
    # interpolated linearly (the upwind scheme's diffusion c dx (1 - CFL) / 2) and the torsional waves (CFL
    # within one cell of 1) by the quadratic through three nodes (transport.c), whose dissipation is of fourth
    # order in the wave number (Lax-Wendroff's: |g|^2 = 1 - 4 CFL^2 (1 - CFL^2) sin^4(k dx / 2) <= 1, never a
    # gain): 0.026 % of the string's work at 500 cells, 0.0014 % at 2000, 19 times less (0.15 % and 0.035 % were
    # quoted for an earlier state of the scheme; with linear torsional feet 0.28 % and 0.12 %, 2.3 times less; 8 %
    # and 4 % with the torsion at CFL 0.62 on the axial grid).
    well = violent_well(exact_grid=False)
    numerical = []
    for cells in (500, 2000):
        e = balances(violent_run(fmu_dir, well, cells), well)
        printed(f"paper's grid, {cells} cells", e)
        numerical.append(1 - (e["string change"] + e["damping"] + e["friction"]) / e["string work"])
    report(f"numerical dissipation {numerical[0]:.3g} and {numerical[1]:.3g} of the string's work")
    assert 0 <= numerical[1] <= numerical[0] / 10
