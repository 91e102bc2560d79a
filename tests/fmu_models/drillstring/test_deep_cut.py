"""The bit cutting deeper than its static limit (docs/decisions.md, "A deep cut goes on cutting"): where the depth
of cut d = v / Omega exceeds (Bv / Bw)(2 zeta / a), about (I_b / M_b)(2 zeta / a) (the BHA's rotary over its axial
inertia; 5.9e-3 m/rad, 2.5 cm a turn, for the paper's 30 t BHA with an inertia of 10 kg m^2 at 500 cells; 0.11
m/rad with the paper's 282.4 kg m^2, the FMU's default), the holding torque of a step lies below the static limit and
the rock could hold the bit as well as let it cut. The bit that moved down and forward in the last step goes on
cutting: its steady drilling holds to round-off (here and over random BHAs, rocks, speeds and grids in
test_random_drilling.py), its transient converges to the independent solver's (tests/reference_solver.py, whose
bit only cuts) at second order, and a bit landing with a deep cut cuts by the law. All failed before: the bit
stopped in the first step."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from accuracy_case import sine_pull, transient_errors
from figures import report
from reference_solver import Rock, TopDrive

from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values
from scenario_helpers import paper_well

SPEED = 5.0  # rad/s


@pytest.mark.parametrize(
    ("bha_inertia", "eps", "top_force"),
    [(10.0, 60e6, -840e3), (10.0, 60e6, -800e3), (None, 5e6, -800e3)],
    ids=["light BHA, 60 MPa, 99 kN on bit", "light BHA, 60 MPa, 137 kN", "paper's BHA, 5 MPa, 112 kN"],
)
def test_a_bit_cutting_deeper_than_its_static_limit_drills_on_steadily(fmu_dir, bha_inertia, eps, top_force):
    # In a step the bit's two balances v = Av - Bv W, Omega = Aw - Bw T close on a root of a quadratic in d; as d
    # grows along the balances Omega reaches 0 before v where d exceeds the limit above. There the quadratic has two
    # roots with Omega > 0, the smaller one the cut's continuation. The law cut only beyond the static limit: from
    # the steady start the bit jumped to a hold after one step. After 10 ms the weight on bit was 87.9 kN (v 0.0234
    # m/s of 0.0387), 1.18 MN and 1.67 MN (the bit stopped). A bit that cut in the last step now goes on with the
    # smaller root (bit_law in bit.c). Without side friction the steady state is exact: it holds to round-off
    # (measured: 3e-13 to 1e-12 relative over 1 s).
    values = torsion_start_values(paper_well(), speed=SPEED) | {
        "cells": 500,
        "top_force": top_force,
        "rock_intrinsic_energy": eps,
    }
    if bha_inertia is not None:
        values["bha_inertia"] = bha_inertia
    names = ("weight_on_bit", "torque_on_bit", "bit_velocity", "bit_angular_velocity")
    slave = open_slave(fmu_dir, values)
    start = dict(zip(names, slave.get(*names)))
    rows = columns(run(slave, lambda t: top_force, 1.0, 1e-2, outputs=TORSION_OUTPUTS))
    slave.fmu.freeInstance()
    misfit = {name: float(np.max(np.abs(rows[name] / start[name] - 1))) for name in names}
    report(f"deep cut, {start['bit_velocity'] / start['bit_angular_velocity']:.3g} m/rad: relative drift {misfit}")
    assert start["bit_velocity"] > 0.01
    for name in names:
        np.testing.assert_allclose(rows[name], start[name], rtol=1e-10)


LIGHT_BHA = 10.0  # kg m^2: a light BHA inertia for the paper's 30 t (its 282.4 kg m^2 is the FMU's default)
ROCK = Rock(60e6)  # Pa
MEAN_FORCE, AMPLITUDE = -820e3, 20e3  # N: 118 kN on bit, a cut of 0.013 m/rad at the start; a 1 Hz sine
SIGNALS = ("weight_on_bit", "bit_velocity", "bit_angular_velocity", "bit_torque", "top_torque")


def light_bha_well():
    """The paper's well (no side friction) with the light BHA."""
    well = paper_well()
    return dataclasses.replace(well, bha=dataclasses.replace(well.bha, inertia=LIGHT_BHA))


def test_a_deep_cut_under_a_varying_pull_converges_to_the_reference_at_second_order(fmu_dir):
    # A 20 kN sine at the top swings the weight on bit over 82-155 kN and the cut over 2.9e-3 to 2.3e-2 m/rad, in
    # and out of the deep regime (its limit 5.9e-3) every second. Measured: 9.9e-6 to 1.1e-5 of the std at 250
    # cells, 2.1e-6 to 2.2e-6 at 500 (4.6-4.9 per doubling); the reference within 1.5e-7 of the std of its own
    # extrapolation at 2.5 and 1.25 m. Before, the bit stopped in the first step (FAILED at every output).
    table = transient_errors(
        fmu_dir, light_bha_well(), TopDrive(), ROCK, MEAN_FORCE, SPEED, sine_pull(MEAN_FORCE, AMPLITUDE, 1.0), SIGNALS
    )
    report("deep cut under a 1 Hz pull: rms(FMU - reference) / std at 250, 500 cells:", table)
    for name in SIGNALS:
        assert table[500][name] <= 2e-3
        assert table[500][name] <= table[250][name] / 3  # 4: second order


def test_a_bit_landing_with_a_deep_cut_cuts_by_the_law(fmu_dir):
    # A 300 kN, 2 Hz pull on the string of the steady test's 137 kN case lifts the bit off at 0.58 s; it lands at
    # 2.0 s at 1.39 m/s and 9.1 rad/s, a cut of 0.153 m/rad, and the law's torque then stops its rotation within
    # some 2.5 ms. The rock held a landing bit whose cut was beyond the limit, whatever its speed: one step's
    # impulse of M_b v / dt, a weight on bit of 29, 55 and 104 MN at 250, 500 and 1000 cells. A landing bit moves
    # down and forward, so it takes the law's continuation like a cutting one: at 1000 cells, where the stop takes
    # six steps, it cuts on landing (0.76 MN, then 1.67 MN) before the rock holds it (at 250 and 500 cells, the stop
    # shorter than a step, the impulse stays: the hold is the step's answer there).
    values = torsion_start_values(paper_well(), speed=SPEED) | {
        "cells": 1000,
        "top_force": -800e3,
        "rock_intrinsic_energy": ROCK.intrinsic_energy,
        "bha_inertia": LIGHT_BHA,
    }
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.get("time_step")
    outputs = (*TORSION_OUTPUTS, "depth_of_cut")
    rows = columns(run(slave, lambda t: -800e3 + 300e3 * math.sin(4 * math.pi * t), 2.1, dt, outputs=outputs), outputs)
    slave.fmu.freeInstance()
    on = rows["bit_on_bottom"]
    landing = int(np.flatnonzero((on[1:] > 0) & (on[:-1] == 0))[0]) + 1
    bit = paper_well().bit
    cut, weight = rows["depth_of_cut"][landing], rows["weight_on_bit"][landing]
    report(f"landing at {rows['t'][landing]:.4f} s: cut {cut:.4g} m/rad, weight on bit {weight:.4g} N")
    assert on[:landing].min() == 0 and rows["bit_velocity"][landing - 1] > 1.0  # off bottom first, landing fast
    assert cut > 0.1  # deep: beyond the limit of 5.9e-3 m/rad at 500 cells (less at 1000)
    law = bit.friction_weight + bit.radius * bit.zeta * ROCK.intrinsic_energy * cut
    assert weight == pytest.approx(law, rel=1e-9)
