"""The FMU with torsion, side friction and the bit on bottom against the independent solver of the same
equations (tests/reference_solver.py), on the case of tests/accuracy_case.py: the paper's well sliding at
10-12 rad/s, the 1 Hz top-force sine, a top-drive speed step and a top-force step, with and without the
wall's friction; rms(FMU - reference) / std(reference) per output and window.

The reference here is the Richardson extrapolation (4 f(h/2) - f(h)) / 3 of the solver at h = 5 and 2.5 m
(the solver converges at second order: checked below), within 5e-5 of each signal's std of the same
extrapolation at 1.25 and 0.625 m (benchmarks/bench_fmu_accuracy.py prints that and the full tables), the
fine reference the convergence tests take: that one is within 1e-6 of each std of the extrapolation at 0.625
and 0.3125 m (4.5e-10 for the top torque in the first window), its offsets within 1e-8. The solver's runs on
the grids of accuracy_case.STORED are read from tests/data/accuracy_reference.npz (accuracy_reference), which
tests/fmu_models/drillstring/test_accuracy_reference.py holds to the solver's own runs; the others are solved.

With and without friction the FMU meets the issue's 2e-3 target at 500 cells, and its torsional outputs
converge at second order, and so do the offsets of bit_force and bit_torque from 500 to 1000 cells, and the
weight and torque on bit of the state the FMU settles in, with the survey points inside cells and without
(the slow tests at the end).
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
from accuracy_case import (
    MEAN_FORCE,
    ROCK,
    SETTLE,
    SHORT,
    SIGNALS,
    SPEED,
    STEP,
    TOP_DRIVE,
    TORSIONAL,
    accuracy_reference,
    drive,
    errors,
    extrapolated,
    fmu_run,
    start_values,
    well,
    without_start,
)
from figures import report
from reference_solver import Grid, Input, OutOfRegime, Rock, Solver, torsion_off_bottom

from estimators.well import Survey
from fmu_harness import open_slave, torsion_start_values
from fmu_models.drillstring.variables import MAX_SURVEY_POINTS
from scenario_helpers import paper_well

COARSE = 5.0  # m: the reference's grids, COARSE and COARSE / 2, extrapolated
TARGET = 2e-3  # the issue's: every torsional output within 2e-3 of its std at 500 cells
OFFSET_TARGET = 1e-2  # the issue's: bit_force and bit_torque offsets below 1 % of their std at 500 cells
FAST_ROCK = Rock(5e6)  # Pa: a soft rock
FAST_FORCE, FAST_SPEED = -600e3, 5.0  # N, rad/s: the string slides down at 0.53 m/s, the pipe's rim at 0.32 m/s
FAST_ENDS = ("weight_on_bit", "bit_torque", "top_torque")


def reference(friction: bool) -> dict[str, np.ndarray]:
    """The extrapolation of the solver at COARSE and COARSE / 2."""
    return extrapolated(accuracy_reference(COARSE, friction), accuracy_reference(COARSE / 2, friction))


def fine_reference(friction: bool) -> dict[str, np.ndarray]:
    """The extrapolation of the solver at COARSE / 4 and COARSE / 8 (where the FMU's error nears the other's)."""
    return extrapolated(accuracy_reference(COARSE / 4, friction), accuracy_reference(COARSE / 8, friction))


@functools.cache
def fmu_rows(fmu_dir, cells: int, friction: bool) -> dict[str, np.ndarray]:
    return fmu_run(fmu_dir, cells, friction)


def fmu_errors(fmu_dir, cells: int, friction: bool, statistic=None) -> dict[tuple, dict[str, float]]:
    return errors(fmu_rows(fmu_dir, cells, friction), reference(friction), statistic=statistic)


def offsets(fmu_dir, cells: int, truth: dict[str, np.ndarray] | None = None) -> dict[tuple, dict[str, float]]:
    """mean(FMU - truth) / std(truth) of bit_force and bit_torque per window, with friction (truth: the
    standard reference by default)."""
    table = errors(fmu_rows(fmu_dir, cells, True), reference(True) if truth is None else truth, statistic=np.mean)
    return {window: {k: row[k] for k in ("bit_force", "bit_torque")} for window, row in table.items()}


def test_the_reference_starts_in_its_grids_steady_state():
    solver = Solver(Grid(well(), 10.0), TOP_DRIVE, ROCK)
    start = solver.steady_state(MEAN_FORCE, SPEED)
    rates, ends = solver.rates(start, MEAN_FORCE, SPEED)
    velocity, _, angular, _ = (rates[s] for s in solver.slices)
    assert np.max(np.abs(velocity)) <= 1e-9  # m/s^2
    assert np.max(np.abs(angular)) <= 1e-9  # rad/s^2
    assert ends["bit_velocity"] > 0.0 and ends["weight_on_bit"] > well().bit.friction_weight


def test_the_fmu_starts_in_the_models_steady_state(fmu_dir):
    # The FMU's marched steady start against the reference's grid steady state (1.25 m, whose own error
    # is below 1e-7 of these values): the FMU's converges to it with cells.
    names = ("bit_velocity", "bit_force", "top_torque", "bit_torque")
    solver = Solver(Grid(well(), 1.25), TOP_DRIVE, ROCK)
    truth = solver.rates(solver.steady_state(MEAN_FORCE, SPEED), MEAN_FORCE, SPEED)[1]
    table = {}
    for cells in (500, 8000):
        slave = open_slave(fmu_dir, start_values(cells))
        table[cells] = {k: abs(v / truth[k] - 1) for k, v in zip(names, slave.get(*names))}
        slave.fmu.freeInstance()
    report("FMU start / reference steady state - 1:", table)
    assert max(table[8000].values()) <= 1e-4
    assert max(table[500].values()) <= 1e-3


def test_the_reference_refuses_what_it_does_not_model():
    with pytest.raises(OutOfRegime, match="slides at"):  # 3 rad/s: the pipe's rim at 0.19 m/s < v_c
        Solver(Grid(well(), 10.0), TOP_DRIVE, ROCK).steady_state(MEAN_FORCE, 3.0)
    with pytest.raises(OutOfRegime, match="does not drill"):  # a pull that lifts the bit
        Solver(Grid(well(), 10.0), TOP_DRIVE, ROCK).steady_state(-1.2e6, SPEED)
    with pytest.raises(ValueError, match="does not divide the section length 1750"):
        Grid(well(), 3.0)
    with pytest.raises(ValueError, match="no node on the survey point at 1600"):
        Grid(well(), 125.0)


@pytest.mark.parametrize("friction", [True, False], ids=["friction", "no-friction"])
def test_the_reference_converges_at_second_order(friction):
    steps = {h: accuracy_reference(h, friction) for h in (2 * COARSE, COARSE, COARSE / 2)}
    coarse = errors(without_start(steps[2 * COARSE]), steps[COARSE])
    fine = errors(without_start(steps[COARSE]), steps[COARSE / 2])
    ratios = {w: {k: coarse[w][k] / fine[w][k] for k in SIGNALS} for w in SHORT.windows}
    report("reference: difference(10, 5 m) / difference(5, 2.5 m):", ratios)
    for row in ratios.values():
        for name in SIGNALS:
            assert 3.5 <= row[name] <= 4.5  # 4: second order
    # the extrapolation one grid coarser is within a quarter of the target of it (its own error is smaller)
    spread = errors(without_start(extrapolated(steps[2 * COARSE], steps[COARSE])), reference(friction))
    assert max(max(row.values()) for row in spread.values()) <= TARGET / 4


@pytest.mark.parametrize("friction", [True, False], ids=["friction", "no-friction"])
def test_what_the_fmu_meets_now(fmu_dir, friction):
    # The FMU at 500 cells: every output within 4e-4 of its std, with the wall's friction and without (bit_torque
    # after the force step both). With friction it was 2.7e-2 (the bit angular velocity's steady offset in the
    # first window) before the wall's coupling was second order, and 1.4e-3 with quadratic torsional feet that
    # read the wall's kinks as curvature (transport.c).
    table = fmu_errors(fmu_dir, 500, friction)
    report(f"FMU at 500 cells, rms error / std ({'friction' if friction else 'no friction'}):", table)
    for row in table.values():
        for name in SIGNALS:
            assert row[name] <= 4e-4


def test_the_axial_motion_converges_at_second_order_with_friction(fmu_dir):
    # The wall's Coulomb step slows a contact opposite its velocity at the step's middle (coulomb in
    # friction.c): the rotation is more mobile than the axial motion (r_o^2 A / J = 1.16 in the pipe, 1.85 in
    # the collars), so the direction turns within a step, and the trial velocity's direction was first order
    # in the axial motion (1.9 per doubling). The bit velocity's error falls by 4.5-5.2 from 500 to 1000 cells.
    coarse, fine = fmu_errors(fmu_dir, 500, True), fmu_errors(fmu_dir, 1000, True)
    for window, row in coarse.items():
        assert fine[window]["bit_velocity"] <= row["bit_velocity"] / 3


def test_in_steady_sliding_the_bit_turns_with_the_top(fmu_dir):
    # Ten seconds at the start inputs, 500 cells: the bit turns at the top's speed to 1e-7 of it (4.0e-7 rad/s
    # measured, 2.9e-7 after 60 s), as the model's rigid rotation. A wall impulse lumped at a node is half a
    # cell's friction behind the invariants that arrive there; with the same change on the four invariants of
    # a junction whose two sections have different Courant numbers the two sides' steady speeds differed by
    # change (1/lam_s - 1/lam_t) / 2 (1.2e-6 of the speed; junction_shares in bodies.c), with the state read
    # after the whole impulse by 5e-5, and with the quadratic torsional feet reading the kinks the lumped
    # impulses leave in the profile as curvature by 5.5e-7 (kinks in transport.c).
    slave = open_slave(fmu_dir, start_values(500))
    constant = {"top_force": lambda t: (MEAN_FORCE, 0.0, 0.0), "top_drive_speed": lambda t: (SPEED, 0.0, 0.0)}
    rows = drive(slave, constant, 10.0, 1e-2, TORSIONAL)
    slave.fmu.freeInstance()
    top, bit = rows["top_angular_velocity"][-1], rows["bit_angular_velocity"][-1]
    report(f"after 10 s: bit - top = {bit - top:.3e} rad/s")
    assert abs(bit - top) <= 1e-7 * SPEED


def test_the_fmu_starts_in_its_grids_steady_state_with_friction(fmu_dir):
    # The start is the model's steady state with each node's velocity less half a cell's wall impulse (the
    # state after a step's impulse, steady_state.c), which the outputs take off again (view_ends in bodies.c):
    # the grid's own steady state to second order. What the bit's outputs move in the first 10 ms at the start
    # inputs falls by more than 3 from 500 to 1000 cells (6.0 and 9.9 measured).
    moves = {}
    for cells in (500, 1000):
        slave = open_slave(fmu_dir, start_values(cells))
        start = np.array(slave.get("bit_angular_velocity", "bit_torque"))
        constant = {"top_force": lambda t: (MEAN_FORCE, 0.0, 0.0), "top_drive_speed": lambda t: (SPEED, 0.0, 0.0)}
        rows = drive(slave, constant, 1e-2, 1e-3, ("bit_angular_velocity", "bit_torque"))
        slave.fmu.freeInstance()
        moves[cells] = np.abs(np.array([rows["bit_angular_velocity"][-1], rows["bit_torque"][-1]]) - start)
    report(f"bit angular velocity and torque moved in 10 ms: {moves}")
    assert np.all(moves[1000] <= moves[500] / 3)


def test_the_fmu_settles_in_the_models_steady_state_at_second_order(fmu_dir):
    # SETTLE at the start inputs: the state the FMU's steps keep, against the model's steady state (the
    # reference's of 1.25 and 0.625 m extrapolated, within 1e-4 N m and 2e-5 N). The Lie splitting's velocities
    # are off the model's by half a cell's wall change less the step's where the torsional Courant number is off
    # 1 (courant_excess in transport.c; the collars' 0.9985, 0.9988, 0.9979 at 500, 1000, 2000 cells): damped
    # as they were, the top torque, which carries the whole string's damping, was -3.9e-3 and -1.9e-3 N m off
    # at 500 and 1000 cells (now 2.1e-3 and 5.2e-4); with the axial friction's sliding direction taking that
    # rotation, bit_force was -4.8e-3 and -2.2e-3 N off at 1000 and 2000 cells (now -1.6e-3 and -3.5e-4), the
    # pair whose Courant numbers differ most.
    names = ("top_torque", "bit_force")
    steady = {h: Solver(Grid(well(), h), TOP_DRIVE, ROCK) for h in (1.25, 0.625)}
    ends = {
        h: solver.rates(solver.steady_state(MEAN_FORCE, SPEED), MEAN_FORCE, SPEED)[1] for h, solver in steady.items()
    }
    truth = {k: (4 * ends[0.625][k] - ends[1.25][k]) / 3 for k in names}
    constant = {"top_force": lambda t: (MEAN_FORCE, 0.0, 0.0), "top_drive_speed": lambda t: (SPEED, 0.0, 0.0)}
    offsets = {}
    for cells in (500, 1000, 2000):
        slave = open_slave(fmu_dir, start_values(cells))
        rows = drive(slave, constant, SETTLE, 1e-2, names)
        slave.fmu.freeInstance()
        offsets[cells] = {k: float(rows[k][-1] - truth[k]) for k in names}
    report("settled - the model's steady state (N m, N):", offsets)
    assert abs(offsets[1000]["top_torque"]) <= abs(offsets[500]["top_torque"]) / 3  # 4: second order
    assert abs(offsets[2000]["bit_force"]) <= abs(offsets[1000]["bit_force"]) / 3


def settled_means(fmu_dir, values: dict, names: tuple[str, ...]) -> dict[str, float]:
    """The outputs ``names`` after SETTLE at the start inputs of ``values`` (held: top_force, or
    top_velocity_setpoint with the velocity top), their means over the next
    second at every internal step (a small oscillation of the BHA on the collars, 2.7e-4 N m of bit_torque at
    500 cells, falls off with cells)."""
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.get("time_step")
    top = "top_velocity_setpoint" if values.get("top_boundary") == 1 else "top_force"
    held, speed = values[top], values["top_drive_speed"]
    constant = {top: lambda t: (held, 0.0, 0.0), "top_drive_speed": lambda t: (speed, 0.0, 0.0)}
    rows = drive(slave, constant, round(1.0 / dt) * dt, dt, names, settle=round(SETTLE / dt) * dt)
    slave.fmu.freeInstance()
    return {name: float(np.mean(rows[name])) for name in names}


def test_in_steady_sliding_the_bit_torque_is_the_torque_on_bit_at_second_order(fmu_dir):
    # bit_torque is the bit node's torque less the wall torque on its half cell that its own inertia does not take,
    # rho J (dx_t/2) dom/dt (half_cell_wall in bodies.c). With the impedance's response to half the change,
    # Zt (1 + kt) dom / 2, in its place the settled bit_torque was low by (1 - cfl_t) (rho J dx_t/2) |dom|/dt,
    # following the collars' torsional Courant number (1 - cfl_t = 1.2e-3 at 1000 cells, 2.1e-3 at 2000):
    # -8.5e-4 and -3.4e-4 N m (2.5 from 1000 to 2000 cells, the ratio bit_torque's offset fell by in the
    # accuracy case); with Zt (1 + kt) dom / (2 cfl_t) +4.8e-5 and +5.0e-6 (kt (rho J dx_t/2) |dom|/dt, third
    # order); now 2.0e-6 and 2.7e-7.
    errors = {}
    for cells in (1000, 2000):
        means = settled_means(fmu_dir, start_values(cells), ("bit_torque", "torque_on_bit"))
        errors[cells] = means["bit_torque"] - means["torque_on_bit"]  # 0 in steady sliding (the BHA's balance)
    report(f"settled bit_torque - torque_on_bit at 1000 and 2000 cells (N m): {errors}")
    assert abs(errors[2000]) <= abs(errors[1000]) / 3  # 4.6 for second order: 2088 cells against 971


def test_the_fmu_converges_to_the_reference_without_friction(fmu_dir):
    # Both solve the same equations: without friction every error falls by more than 1.7 from 500 to 1000
    # cells (2.8-3.7 measured), so the FMU tends to the reference. Its errors (2e-6 to 8e-5 of the std) are
    # near the standard reference's own (up to 5e-5): against the one of 1.25 and 0.625 m.
    reference = fine_reference(False)
    coarse, fine = (errors(fmu_rows(fmu_dir, cells, False), reference) for cells in (500, 1000))
    for window, row in coarse.items():
        for name in SIGNALS:
            assert fine[window][name] <= row[name] / 1.7


def test_the_bit_force_and_torque_are_the_strings_at_the_bit(fmu_dir):
    # The target, met: their offsets below 1 % of their std at 500 cells.
    table = offsets(fmu_dir, 500)
    report("mean(FMU - reference) / std at 500 cells:", table)
    for row in table.values():
        for value in row.values():
            assert abs(value) <= OFFSET_TARGET


def test_the_torsion_on_bottom_is_on_time_without_friction(fmu_dir):
    # The first window (the top-force sine, the setpoint constant): the lead of each torsional output on the
    # reference, by least squares on e(t) = lead y'(t). With the rock's weight and torque at the step's end
    # (backward Euler) it was about dt/3 (0.30 ms at 500 cells); trapezoidal while cutting, 0.8 us measured.
    slave = open_slave(fmu_dir, torsion_start_values(well(False), speed=SPEED) | {"cells": 500})
    (dt,) = slave.get("time_step")
    slave.fmu.freeInstance()
    rows, truth = fmu_rows(fmu_dir, 500, False), reference(False)
    first = (rows["t"] >= SHORT.windows[0][0]) & (rows["t"] < SHORT.windows[0][1])
    leads = {}
    for name in TORSIONAL:
        y = truth[name][1:]
        slope = np.gradient(y, STEP)[first]
        leads[name] = np.sum((rows[name] - y)[first] * slope) / np.sum(slope**2)
    report(f"lead on the reference (s), dt = {dt:.3g} s:", leads)
    for lead in leads.values():
        assert abs(lead) <= dt / 100


@pytest.mark.parametrize("friction", [True, False], ids=["friction", "no-friction"])
def test_every_torsional_output_within_the_target_at_500_cells(fmu_dir, friction):
    for row in fmu_errors(fmu_dir, 500, friction).values():
        for name in TORSIONAL:
            assert row[name] <= TARGET


@pytest.mark.parametrize(
    "friction",
    [
        pytest.param(True, id="friction", marks=pytest.mark.slow),  # the fine reference with friction: half a minute
        pytest.param(False, id="no-friction"),
    ],
)
def test_the_torsional_outputs_converge_at_second_order(fmu_dir, friction):
    # Judged against a reference whose own error is well below the FMU's at 1000 cells: those are 6.8e-7 to
    # 2.3e-5 of the std, below the standard reference's (up to 5e-5), so against the one of 1.25 and 0.625 m,
    # itself within 1e-6 of the std of the one of 0.625 and 0.3125 m (without friction 3.67-3.72 measured with
    # the quadratic feet of transport.c; 2.6-3.6 with linear ones). With friction 3.45-6.12; the top torque's
    # fell by 1.99-2.76 (3.9e-5, 2.0e-5 and 1.8e-5 of its std at 500, 1000 and 2000 cells in the first window)
    # while the damping took the Lie splitting's velocities, off the model's by half a cell's wall change less
    # the step's where the torsional Courant number is off 1 (courant_excess in transport.c).
    truth = fine_reference(friction)
    coarse, fine = (errors(fmu_rows(fmu_dir, cells, friction), truth) for cells in (500, 1000))
    ratios = {w: {k: coarse[w][k] / fine[w][k] for k in TORSIONAL} for w in coarse}
    report(f"FMU error at 500 / at 1000 cells ({'friction' if friction else 'no friction'}):", ratios)
    for row in ratios.values():
        for ratio in row.values():
            assert ratio >= 3  # 4: second order


@pytest.mark.slow  # offsets of some 1e-6 of the std: against the fine reference (with the test above)
def test_the_bit_force_and_torque_offsets_converge_at_second_order(fmu_dir):
    # bit_force's offset falls by 4.01-4.71 from 500 to 1000 cells, bit_torque's by 3.65-4.52. They are the
    # offsets of the state the FMU settles in at the start inputs: of the weight and torque on bit (the tests
    # below). They fell by 3.44-4.01 and 3.14-3.96 (3.26-3.41 and 3.01-3.47 from 1000 to 2000, 2.71-2.95 and
    # 2.49-3.12 from 2000 to 4000) while an axial node beside a survey point inside a cell took the torsional
    # nodes' wall change for its own in its sliding direction (own_omega in friction.c). Before that, bit_torque's
    # fell by only 2.5-2.6 from 1000 to 2000 cells while the outputs took the impedance's response to half the
    # wall change at the bit for the half cell's inertia (half_cell_wall in bodies.c): a term that followed the
    # collars' torsional Courant number (the test above). The fine reference's own offsets are within 1e-8 of
    # the std (its extrapolation against that of 0.625 and 0.3125 m), and a longer settle (80 or 120 s) moved
    # them by less than 1e-9.
    truth = fine_reference(True)
    coarse, fine = offsets(fmu_dir, 500, truth), offsets(fmu_dir, 1000, truth)
    report("offsets at 500 and 1000 cells against the fine reference:", coarse, fine)
    for window, row in coarse.items():
        for name, value in row.items():
            assert abs(fine[window][name]) <= abs(value) / 3


def straight_well():
    """The accuracy case's well (the paper's, with its friction) on a straight survey, 15 degrees from the top:
    no survey point inside the string."""
    return dataclasses.replace(well(), survey=Survey((0.0, 2000.0), (math.radians(15.0),) * 2))


@pytest.mark.slow  # the FMU settled on three grids and the model's steady state on two: half a minute
def test_without_survey_points_inside_the_settled_weight_on_bit_converges_at_second_order(fmu_dir):
    # A straight well has no survey point inside the string: the weight on bit the FMU settles in falls at
    # second order (3.76, 4.64, 3.59 measured from 500 to 4000 cells against 3.7, 4.6, 3.6 on these grids of
    # 507, 971, 2088 and 3944 cells; the paper's well: the test above).
    truth = straight_well_steady("weight_on_bit")
    values, _ = straight_well_case()
    errors = [
        float(settled_means(fmu_dir, values | {"cells": n}, ("weight_on_bit",))["weight_on_bit"] - truth)
        for n in (500, 1000, 2000)
    ]
    report(f"straight well: settled weight on bit - the model's at 500, 1000, 2000 cells (N): {errors}")
    for coarse, fine in zip(errors[:-1], errors[1:]):
        assert abs(fine) <= abs(coarse) / 3  # 4: second order


def straight_well_case() -> tuple[dict, float]:
    """The FMU's start values on straight_well() without cells, and its top force (N): the case's less the
    difference of the strings' buoyed axial weights, so that the bit drills under a similar weight."""
    straight = straight_well()
    top_force = MEAN_FORCE - (axial_weight(straight) - axial_weight(well()))
    values = torsion_start_values(straight, speed=SPEED) | {
        "top_force": top_force,
        "rock_intrinsic_energy": ROCK.intrinsic_energy,
    }
    return values, top_force


def model_ends(
    a_well, top_force: float, speed: float = SPEED, rock: Rock = ROCK, coarse: float = 0.625
) -> dict[str, float]:
    """The model's steady state's end values on a_well under the top force (N) and the top drive's speed
    (rad/s) on the rock: the reference's of coarse and coarse / 2 m extrapolated (a multiple of both on every
    survey point; within 1e-7 of the values at 0.625 m)."""
    steady = {}
    for h in (coarse, coarse / 2):
        solver = Solver(Grid(a_well, h), TOP_DRIVE, rock)
        steady[h] = solver.rates(solver.steady_state(top_force, speed), top_force, speed)[1]
    return {name: (4 * steady[coarse / 2][name] - steady[coarse][name]) / 3 for name in steady[coarse]}


@functools.cache
def straight_well_ends() -> dict[str, float]:
    """The model's steady state's end values on straight_well() (model_ends)."""
    return model_ends(straight_well(), straight_well_case()[1])


def straight_well_steady(name: str) -> float:
    """The model's steady state's output ``name`` on straight_well() (straight_well_ends)."""
    return straight_well_ends()[name]


def test_on_a_well_inclined_from_the_top_the_settled_top_torque_converges_at_second_order(fmu_dir):
    # The top node touches the wall from x = 0 on: top_torque is the string's at x = 0, the top node's torque
    # plus the wall torque of its half cell that the top drive takes (top_half_cell_torque in bodies.c). Without
    # that term the settled top_torque was -2.6, -1.30, -0.68 N m off the model's at 250, 500, 1000 cells (first
    # order); now -1.4e-3, -3.2e-4, -8.6e-5 (4.4 and 3.7 per doubling; 4 for second order).
    truth = straight_well_steady("top_torque")
    values, _ = straight_well_case()
    errors = {
        n: settled_means(fmu_dir, values | {"cells": n}, ("top_torque",))["top_torque"] - truth for n in (250, 500)
    }
    report(f"straight well: settled top_torque - the model's at 250, 500 cells (N m): {errors}")
    assert abs(errors[500]) <= abs(errors[250]) / 3  # 4: second order


def test_under_the_rigid_velocity_top_on_a_well_inclined_from_the_top_the_settled_ends_converge_at_second_order(
    fmu_dir,
):
    # The velocity top (top_boundary = 1, no drawworks compliance) imposes v(t,0): the top node's axial mass is
    # infinite, its half cell's wall force goes to the hook (body_impulse's held force in bodies.c) and its
    # rotation slides in the direction of the imposed v and its Omega. At the model's steady speed the hook
    # carries the model's top force. When the wall's impulse moved the top node off the imposed speed (the top
    # body its half cell alone) the settled hook_force, weight on bit and top_torque were -10.6, -5.4 N,
    # -7.6, -3.8 N and -0.63, -0.32 N m off the model's at 250, 500 cells (first order); now -3.7e-2, -9.0e-3 N,
    # -3.5e-2, -8.6e-3 N and -3.5e-3, -8.2e-4 N m (4.1, 4.0, 4.2 per doubling; 3.7-3.8 from 500 to 1000 cells).
    truth = straight_well_ends()
    values, top_force = straight_well_case()
    speed = truth["top_velocity"]
    names = ("hook_force", "weight_on_bit", "top_torque", "top_velocity")
    model = {"hook_force": top_force, "weight_on_bit": truth["weight_on_bit"], "top_torque": truth["top_torque"]}
    errors = {}
    for n in (250, 500):
        means = settled_means(fmu_dir, values | {"cells": n, "top_boundary": 1, "top_velocity_setpoint": speed}, names)
        assert means["top_velocity"] == pytest.approx(
            speed, rel=1e-12
        )  # the imposed one (was 7.3e-4, 3.7e-4 off, relative)
        errors[n] = {name: means[name] - value for name, value in model.items()}
    report(f"straight well, rigid velocity top: settled ends - the model's at 250, 500 cells (N, N m): {errors}")
    for name in model:
        assert abs(errors[500][name]) <= abs(errors[250][name]) / 3  # 4: second order


def test_the_rigid_velocity_tops_rotation_is_the_limit_of_a_heavy_hook_block_on_a_stiff_line(fmu_dir):
    # The rigid velocity top's top body has an infinite axial mass: its rotation takes the Coulomb step of equal
    # mobilities (body_impulse in bodies.c), which should be the finite-mass step's limit as the axial mobility
    # a1 = dt / (m_d + A rho dx/2) goes to 0. The drawworks line's top body is the hook block m_d with the half
    # cell: on a line of 1e9 N/m, at 0.5 m/s and 5 rad/s (the direction's (v / |u|)^2 = 0.71; a top drive of
    # 10 kg m^2, so that a1 / a2 = 0.40, 4.1e-2, 4.1e-3 at m_d = 1e4, 1e5, 1e6 kg) the settled top_torque is
    # -2.35e-5, -2.37e-6, -2.37e-7 N m off the rigid top's at 250 cells: linear in a1, to the limit. hook_force
    # is not: 4.5e-4, 3.4e-4, 3.3e-4 N off, the rigid top's held force being the sliding force at the trial
    # direction, cap v/|u|, and the limit's that of the step's middle, cap v/|u| (1 + t2 c2 / 2).
    values, _ = straight_well_case()
    rigid = values | {
        "cells": 250,
        "top_boundary": 1,
        "top_velocity_setpoint": 0.5,
        "top_drive_speed": 5.0,
        "top_drive_inertia": 10.0,
        "rock_intrinsic_energy": FAST_ROCK.intrinsic_energy,
    }
    names = ("top_torque",)
    held = settled_means(fmu_dir, rigid, names)["top_torque"]
    off = [
        settled_means(fmu_dir, rigid | {"drawworks_stiffness": 1e9, "drawworks_mass": m}, names)["top_torque"] - held
        for m in (1e4, 1e5, 1e6)
    ]
    report(f"heavy hook block on a stiff line: settled top_torque - the rigid top's at 1e4, 1e5, 1e6 kg (N m): {off}")
    for heavy, heavier in zip(off[:-1], off[1:]):
        assert abs(heavier) <= abs(heavy) / 5  # 10: linear in a1


def courant_one_well():
    """The paper's well with every Courant number 1 on 8 n cells (the collars' E for the pipe's wave speed, G =
    E / 4: torsional cells half the axial ones) and its survey points 0.625 m deeper: inside the cells, at other
    places in them on each grid (and nodes on them for the reference's grids)."""
    base = well()
    pipe, collars = base.sections
    stiffer = dataclasses.replace(collars, youngs_modulus=pipe.youngs_modulus * collars.density / pipe.density)
    sections = tuple(dataclasses.replace(s, shear_modulus=s.youngs_modulus / 4) for s in (pipe, stiffer))
    md = tuple(x + 0.625 if 0 < x < base.survey.md[-1] else x for x in base.survey.md)
    return dataclasses.replace(base, sections=sections, survey=Survey(md, base.survey.inclination))


def test_on_grids_at_courant_1_the_settled_weight_on_bit_converges_at_second_order(fmu_dir):
    # The transport is exact there: what is left is the wall's impulse. An axial node beside a survey point
    # inside a cell took the torsional nodes' wall change for its own in its sliding direction; the two grids'
    # cells hold the curvature jump in different proportions. The settled weight on bit was 5.44e-3, 2.36e-3,
    # 1.25e-3 N off the model's at 504, 1000, 2000 cells (2.30, 1.89); with the node's own change (own_omega in
    # friction.c) 7.57e-3, 2.04e-3, 5.25e-4 N (3.72, 3.88; 3.94 and 4 for second order), as with the survey
    # points on the nodes (2.02e-3, 5.21e-4 at 1000, 2000).
    a_well = courant_one_well()
    truth = model_ends(a_well, MEAN_FORCE)["weight_on_bit"]
    values = torsion_start_values(a_well, speed=SPEED) | {
        "top_force": MEAN_FORCE,
        "rock_intrinsic_energy": ROCK.intrinsic_energy,
    }
    errors = {
        n: settled_means(fmu_dir, values | {"cells": n}, ("weight_on_bit",))["weight_on_bit"] - truth
        for n in (504, 1000)
    }
    report(f"every Courant number 1: settled weight on bit - the model's at 504, 1000 cells (N): {errors}")
    assert abs(errors[1000]) <= abs(errors[504]) / 3  # 3.94: second order


@pytest.mark.slow  # the FMU settled on 971, 2088 and 3944 cells and the model's steady state on two grids: 40 s
def test_with_survey_points_inside_cells_the_settled_weight_and_torque_on_bit_converge_at_second_order(fmu_dir):
    # The paper's well: 1000 and 1600 m fall inside cells, at other places in them on each grid. An axial node
    # beside the curvature jump took the Omega of its sliding direction from the torsional nodes around it,
    # the model's less half their wall changes, whose cells hold the jump in other proportions than its own:
    # its direction at the step's middle was off the model's by a part of its wall change that followed the
    # jump's place in the cells. The settled weight on bit was -1.78e-3, -5.16e-4, -1.98e-4 N off the model's
    # at 1000, 2000, 4000 cells (3.46, 2.61 per doubling), bit_torque -1.47e-4, -4.27e-5, -1.64e-5 N m (3.43,
    # 2.60); with the node's own change (own_omega in friction.c) -1.63e-3, -3.50e-4, -9.62e-5 N and -1.34e-4,
    # -2.89e-5, -7.96e-6 N m (4.67, 3.64 and 4.64, 3.63 against 4.6, 3.6 for second order on these grids).
    names = ("weight_on_bit", "bit_torque")
    truth = model_ends(well(), MEAN_FORCE)
    errors = {}
    for n in (1000, 2000, 4000):
        means = settled_means(fmu_dir, start_values(n), names)
        errors[n] = {k: means[k] - truth[k] for k in names}
    report("paper's well: settled - the model's steady state at 1000, 2000, 4000 cells (N, N m):", errors)
    for coarse, fine in ((1000, 2000), (2000, 4000)):
        for name in names:
            assert abs(errors[fine][name]) <= abs(errors[coarse][name]) / 3  # 4.6 and 3.6: second order


def fast_sliding_well(shift: float = 0.0):
    """The paper's well with its survey points at 1000 and 1600 m moved `shift` m deeper (a multiple of 0.625 m:
    the reference's grids keep nodes on them), so that they fall at other places in the FMU's cells."""
    base = well()
    md = tuple(x + shift if 0 < x < base.survey.md[-1] else x for x in base.survey.md)
    return dataclasses.replace(base, survey=Survey(md, base.survey.inclination))


@functools.cache
def steady_ends(a_well, force: float, speed: float, rock: Rock, coarse: float = 0.625) -> dict[str, float]:
    """model_ends, once per well and inputs."""
    return model_ends(a_well, force, speed, rock, coarse)


def settled_errors(
    fmu_dir,
    a_well,
    cells: int,
    force: float,
    speed: float,
    rock: Rock,
    velocity_top: bool = False,
    coarse: float = 0.625,
) -> dict[str, float]:
    """The settled ends (settled_means) on a_well under the top force (N) at the top drive's speed (rad/s) on the
    rock less the model's steady state's (model_ends on the reference's grids of coarse and coarse / 2 m):
    FAST_ENDS, and with the rigid velocity top at the model's speed hook_force less the force (N, N m)."""
    truth = steady_ends(a_well, force, speed, rock, coarse)
    values = torsion_start_values(a_well, speed=speed) | {
        "cells": cells,
        "top_force": force,
        "rock_intrinsic_energy": rock.intrinsic_energy,
    }
    model = {name: truth[name] for name in FAST_ENDS}
    if velocity_top:
        values |= {"top_boundary": 1, "top_velocity_setpoint": truth["top_velocity"]}
        model["hook_force"] = force
    means = settled_means(fmu_dir, values, tuple(model))
    return {name: means[name] - value for name, value in model.items()}


def fast_sliding_errors(fmu_dir, cells: int, shift: float = 0.0, velocity_top: bool = False) -> dict[str, float]:
    """settled_errors on the fast sliding case: fast_sliding_well(shift) under FAST_FORCE at FAST_SPEED on
    FAST_ROCK."""
    return settled_errors(fmu_dir, fast_sliding_well(shift), cells, FAST_FORCE, FAST_SPEED, FAST_ROCK, velocity_top)


def test_where_the_string_slides_axially_fast_the_settled_top_torque_converges_at_second_order(fmu_dir):
    # The string slides down at 0.53 m/s while its pipe's rim turns at 0.32 m/s: a torsional node's wall torque
    # depends on its rotation through the direction, by (v / |u|)^2 = 0.74. Its Coulomb step turned from its trial
    # rotation, off the model's by its last wall change's courant_excess where the torsional Courant number is off
    # 1 (transport.c; the axial nodes' reading took that off, its own step did not), and the torsional nodes beside
    # a survey point took the axial nodes' wall change of v for their own. With the survey points 0.625 m deeper
    # than the paper's, the settled top_torque was -5.64e-3, -5.67e-3, -6.59e-3, -7.32e-5 N m off the model's at
    # 500, 1000, 2000, 4000 cells (1.00, 0.86, 90.0 per doubling: it followed the collars' 1 - CFL_t, 1.5e-3,
    # 1.2e-3, 2.1e-3, 1.6e-4); with the rotation less the excess (model_omega in friction.c) 2.10e-2, 5.10e-3,
    # 1.83e-3, 3.07e-4 (4.12, 2.79, 5.95: with the points at other places 2.50-6.11); with the node's own change
    # of v too (own_velocity) 1.28e-2, 3.75e-3, 8.61e-4, 2.18e-4 (3.41, 4.36, 3.95; 4.6 and 3.6 for second order
    # from 971 to 2088 and 3944 cells). The weight and torque on bit were second order already (3.6-5.0).
    errors = {n: fast_sliding_errors(fmu_dir, n, shift=0.625) for n in (1000, 2000)}
    report("fast axial sliding: settled - the model's at 1000, 2000 cells (N, N m):", errors)
    for name in FAST_ENDS:
        assert abs(errors[2000][name]) <= abs(errors[1000][name]) / 3  # 4.6: second order


@pytest.mark.slow  # the FMU settled on 971, 2088, 3944 cells in four cases, the model on two grids in three: 90 s
def test_where_the_string_slides_axially_fast_the_settled_ends_converge_at_second_order_wherever_the_survey_points_fall(
    fmu_dir,
):
    # The test above on 971, 2088, 3944 cells with the paper's survey points, 0.625 and 1.25 m deeper, and with
    # the rigid velocity top. Measured (N m): top_torque 3.40e-3, 8.87e-4, 2.13e-4 and 3.99e-3, 8.41e-4, 2.40e-4
    # with the paper's points and 1.25 m deeper (3.83, 4.16 and 4.75, 3.51; 4.6 and 3.6 for second order), where
    # it was -4.97e-3, -6.81e-3, -1.18e-4 and -3.89e-3, -7.05e-3, 2.91e-6 (0.73, 57.6 and 0.55, 2427); under the
    # velocity top top_torque 7.98e-3, 1.73e-3, 4.62e-4 and hook_force -6.06e-2, -1.12e-2, -3.28e-3 N (4.60,
    # 3.76 and 5.42, 3.41), top_torque -3.92e-4, -5.98e-3, 1.30e-4 before (0.07, 46.0). With each piece of a cut
    # cell at its own w~ (own_place_normal in friction.c): top_torque 3.32e-3, 7.48e-4, 1.87e-4 and 3.46e-3,
    # 7.08e-4, 2.12e-4 (4.44, 4.00 and 4.88, 3.34), the weight on bit -2.12e-2, -4.59e-3, -1.26e-3 N in all three
    # places (4.63, 3.63), under the velocity top hook_force -6.15e-2, -1.28e-2, -3.63e-3 N (4.80, 3.53).
    cases = [{"shift": shift} for shift in (0.0, 0.625, 1.25)] + [{"velocity_top": True}]
    for case in cases:
        errors = {n: fast_sliding_errors(fmu_dir, n, **case) for n in (1000, 2000, 4000)}
        report(f"fast axial sliding {case}: settled - the model's at 1000, 2000, 4000 cells (N, N m):", errors)
        for coarse, fine in ((1000, 2000), (2000, 4000)):
            for name in errors[coarse]:
                assert abs(errors[fine][name]) <= abs(errors[coarse][name]) / 3  # 4.6 and 3.6: second order


JUNCTION = 1750.0  # m: the paper's drill pipe over its collars


def surveyed_well(md: tuple[float, ...], degrees: tuple[float, ...]):
    """The paper's well on another survey: measured depths (m; multiples of 0.625 m, the reference's grids keep
    nodes on them) and inclinations (degrees)."""
    return dataclasses.replace(well(), survey=Survey(md, tuple(math.radians(d) for d in degrees)))


def build_ending_at(depth: float):
    """The paper's well with its build from 1000 m ending at `depth` (m) instead of 1600 m."""
    return surveyed_well((0.0, 1000.0, depth, 2000.0), (0.0, 0.0, 60.0, 60.0))


def kink_errors(fmu_dir, depth: float, cells: tuple[int, ...]) -> dict[int, dict[str, float]]:
    """settled_errors on build_ending_at(depth) at the accuracy case's start inputs, per number of cells."""
    a_well = build_ending_at(depth)
    return {n: settled_errors(fmu_dir, a_well, n, MEAN_FORCE, SPEED, ROCK) for n in cells}


def test_with_a_survey_point_in_the_junctions_cells_the_settled_ends_converge_at_second_order(fmu_dir):
    # The build ends 0.625 m above the junction: inside the junction's half cells of both grids at 971 cells
    # (0.625 m of the axial 1.02 m and of the torsional 0.63 m), in the cells of the nodes beside it at 2088. A
    # junction's (and an end's) body took the normal force over its torsional half cells as t_dx/dx times that
    # over its axial ones; the two hold the curvature jump in other proportions: its wall torque was O(dx) off.
    # The settled ends were -2.03e-3 N, -8.13e-4 N m, +1.14 N m off the model's at 971 cells and -6.91e-4,
    # -5.71e-5, +5.13e-5 at 2088 (2.93, 14.2, 22276 per doubling); with the torsional half cells' own normal force
    # (rotary_share in bodies.c) -2.86e-3, -2.35e-4, +2.39e-4 at 971 (4.15, 4.12, 4.96; 4.6 for second order). A
    # ratio far above 4.6 is a term the coarse grid carries and the fine one does not: bounded on both sides.
    errors = kink_errors(fmu_dir, JUNCTION - 0.625, (1000, 2000))
    report("build ending 0.625 m above the junction: settled - the model's at 1000, 2000 cells (N, N m):", errors)
    for name, coarse in errors[1000].items():
        assert 3 <= abs(coarse / errors[2000][name]) <= 6.5  # 4.6: second order


@pytest.mark.slow  # the FMU settled on 971, 2088, 3944 cells in six cases, the model on two grids in four: 150 s
def test_with_a_survey_point_in_the_junctions_or_the_tops_cells_the_settled_ends_converge_at_second_order(fmu_dir):
    # The test above from 971 to 3944 cells with the build ending 0.625 m below the junction (inside its half
    # cells at 971 cells, within two cells of them at 2088 and 3944), and where the string slides axially fast
    # (the fast sliding case) with a build from 0.625 m above the junction to 65 degrees at the bit, with the
    # force top and the rigid velocity top. The settled top_torque was +5.87 N m off the model's at 971 cells in
    # the first (990 per doubling), +0.301 and +0.303 N m in the others (119, 106); now (N m) 5.80e-4, 1.39e-4,
    # 3.61e-5 (4.17, 3.85), 5.04e-3, 1.06e-3, 2.70e-4 (4.78, 3.91) and 7.28e-3, 1.47e-3, 3.88e-4 (4.95, 3.79);
    # the weight and torque on bit 3.59-4.70, hook_force 5.39 and 3.50 (4.6 and 3.6 for second order). The
    # survey point leaves the junction's cells as the grid refines: a ratio above 10 is the coarse grid's
    # first-order term.
    # The top: a kink 0.625 m below it (the hole building to 1 degree at 1000 m, then the paper's build), inside
    # the top's half cells at 971 cells: top_torque +6.35e-2, +2.62e-2, +3.07e-2 N m off at 971 cells (577, 29.2,
    # 17.7 per doubling), now 5.07e-4, 1.08e-4, 2.79e-5 (4.70, 3.86), 3.37e-3, 7.58e-4, 1.90e-4 (4.45, 3.98),
    # 7.99e-3, 1.72e-3, 4.63e-4 (4.64, 3.71) in the normal, fast and velocity top cases.
    normal, fast = (MEAN_FORCE, SPEED, ROCK), (FAST_FORCE, FAST_SPEED, FAST_ROCK)
    at_the_junction = surveyed_well((0.0, 1000.0, 1600.0, JUNCTION - 0.625, 2000.0), (0.0, 0.0, 60.0, 60.0, 65.0))
    at_the_top = surveyed_well((0.0, 0.625, 1000.0, 1600.0, 2000.0), (0.0, 0.0, 1.0, 60.0, 60.0))
    runs = [
        ("build ending 0.625 m below the junction", build_ending_at(JUNCTION + 0.625), normal, False),
        ("fast sliding, a kink 0.625 m above the junction", at_the_junction, fast, False),
        ("the same with the rigid velocity top", at_the_junction, fast, True),
        ("a kink 0.625 m below the top", at_the_top, normal, False),
        ("fast sliding, a kink 0.625 m below the top", at_the_top, fast, False),
        ("the same with the rigid velocity top", at_the_top, fast, True),
    ]
    for label, a_well, (force, speed, rock), velocity_top in runs:
        errors = {n: settled_errors(fmu_dir, a_well, n, force, speed, rock, velocity_top) for n in (1000, 2000, 4000)}
        report(f"{label}: settled - the model's at 1000, 2000, 4000 cells (N, N m):", errors)
        for coarse, fine in ((1000, 2000), (2000, 4000)):
            for name, value in errors[coarse].items():
                assert 3 <= abs(value / errors[fine][name]) <= 10  # 4.6 and 3.6: second order


def short_kink_well(top: float):
    """The paper's well with a short strong kink 0.625 m long from `top` (m; a multiple of 0.625 m): 0.1 degrees
    more at its end than at its start (a curvature of 2.8e-3 rad/m, the paper's build 1.7e-3), straight again below
    it (or ending at the bit)."""
    end = top + 0.625
    md, degrees = (0.0, 1000.0, 1600.0, top, end), (0.0, 0.0, 60.0, 60.0, 60.1)
    return surveyed_well(md + (2000.0,), degrees + (60.1,)) if end < 2000.0 else surveyed_well(md, degrees)


def short_kink_errors(fmu_dir, top: float, cells: tuple[int, ...]) -> dict[int, dict[str, float]]:
    """settled_errors on short_kink_well(top) in the fast sliding case, per number of cells."""
    a_well = short_kink_well(top)
    return {n: settled_errors(fmu_dir, a_well, n, FAST_FORCE, FAST_SPEED, FAST_ROCK) for n in cells}


COLLARS_KINK = 1899.375  # m: a short strong kink in the middle of the collars


def test_with_a_short_strong_kink_inside_cells_the_settled_ends_converge_at_second_order(fmu_dir):
    # Where the string slides fast (the fast sliding case), a kink from 1899.375 to 1900 m: inside a cell of each
    # grid at 971 cells (the collars' cells 2.21 m and 1.37 m), cutting cells at 2088. A cut cell's pieces took the
    # node's w~ for their own: a piece off the cell's middle by O(dx) had its w~ theta' off by w~' dx theta', which
    # the pieces' offsets cancel where the curvature is smooth, but not a kink shorter than the cell: O(dx) in the
    # cell's normal force, with the kink's place in the cells. The settled weight on bit was +6.33e-3, -5.03e-3,
    # -2.19e-3 N off the model's at 971, 2088, 3944 cells (-1.26, 2.30 per doubling), top_torque -5.32e-3,
    # +1.03e-3, +3.81e-4 N m; with each piece's w~ at its own place (own_place_normal in friction.c) -2.11e-2,
    # -4.54e-3, -1.26e-3 N (4.65, 3.59; 4.6 and 3.6 for second order on these grids) and 2.85e-3, 6.95e-4,
    # 2.05e-4 N m (4.10, 3.39).
    errors = short_kink_errors(fmu_dir, COLLARS_KINK, (1000, 2000))
    report("a short strong kink in the collars: settled - the model's at 1000, 2000 cells (N, N m):", errors)
    for name, coarse in errors[1000].items():
        assert 3 <= coarse / errors[2000][name] <= 6.5  # 4.6: second order, of one sign


AT_THE_BIT = 1999.375  # m: a short strong kink from 0.625 m above the bit to the bit
IN_THE_BITS_CELL = 1998.125  # m: one from 1.875 to 1.25 m above the bit, in the bit's axial cell at 971 cells


@pytest.mark.parametrize(
    ("top", "cells"),
    [(AT_THE_BIT, (500, 1000)), (IN_THE_BITS_CELL, (1000, 2000))],
    ids=["in the bit's half cells", "in the bit's axial cell"],
)
def test_with_a_short_strong_kink_by_the_bit_the_settled_top_torque_converges_at_second_order(fmu_dir, top, cells):
    # The bit node's w~ is the string's above its axial half cell (L - dx/2). The bit body's rotary normal force
    # took it over its torsional half cell, and the torsional nodes in the bit's axial cell interpolated w~ to it:
    # O(dx) off the string's, which a short strong kink turns into an O(dx) torque. The kink at the bit, inside the
    # bit's half cells at 507 and 971 cells: the settled top_torque was 7.38e-2, 2.97e-2 N m off the model's (2.49
    # per doubling); over the torsional half cell at its own middle's w~ (bit_rotary_force in bodies.c) 3.54e-2,
    # 9.47e-3 N m (3.74; 3.7 for second order on these grids). The kink 1.25 m above the bit, in the bit's axial
    # cell at 971 cells and above it at 2088: 1.43e-2, 7.20e-4 N m (19.9: the coarse grid's first-order term);
    # interpolated to the string's w~ at x = L (force_at_bits_cell in friction.c) 3.06e-3, 7.20e-4 (4.25; 4.6).
    errors = short_kink_errors(fmu_dir, top, cells)
    report(f"a short strong kink from {top} m: settled - the model's at {cells} cells (N, N m):", errors)
    coarse, fine = cells
    assert 3 <= errors[coarse]["top_torque"] / errors[fine]["top_torque"] <= 6.5  # second order, of one sign


@pytest.mark.slow  # the FMU settled on 971, 2088, 3944 cells in two cases, the model on two grids in two: 60 s
def test_with_a_short_strong_kink_inside_cells_or_above_the_bit_the_settled_ends_converge_at_second_order(fmu_dir):
    # The collars' kink (the test before the one above) from 971 to 3944 cells, and with the kink from 0.625 m above
    # the bit to the bit: inside the
    # bit's half cells at 971 cells, in the last cells above them at 2088 and 3944. The weight on bit was -4.35e-2,
    # -1.37e-2, -4.95e-3 N off the model's there (3.18, 2.76 per doubling); now -4.32e-2, -1.03e-2, -2.87e-3 N
    # (4.20, 3.58), and so bit_torque. top_torque fell by 3.21 and 2.75 (2.97e-2, 9.25e-3, 3.36e-3 N m): the
    # torsional nodes in the bit's axial cell interpolated w~ to the bit node's, half a cell's wall force off the
    # string's at x = L (force_at_bits_cell in friction.c; with that alone 2.97e-2, 6.72e-3, 1.87e-3 N m, 4.42,
    # 3.59), and the bit body's rotary normal force took the node's w~ (the test above; with that alone 9.47e-3,
    # 4.43e-3, 2.01e-3 N m, 2.14, 2.21); now 9.47e-3, 1.91e-3, 5.22e-4 N m (4.96, 3.66; docs/decisions.md, "A
    # short strong kink inside a cell").
    for top in (COLLARS_KINK, AT_THE_BIT):
        errors = short_kink_errors(fmu_dir, top, (1000, 2000, 4000))
        report(f"a short strong kink from {top} m: settled - the model's at 1000, 2000, 4000 cells (N, N m):", errors)
        for coarse, fine in ((1000, 2000), (2000, 4000)):
            for name in FAST_ENDS:
                assert 3 <= errors[coarse][name] / errors[fine][name] <= 6.5  # 4.6 and 3.6: second order


# A survey point inside the cell of the torsional node next to an end's axial node at each number of cells
# requested (971, 2088, 3944 cells: the torsional cells 1.27, 0.59, 0.31 m in the pipe, 1.37, 0.64, 0.34 m in the
# collars, the axial ones 1.6 times as long), so that the torsional node reads v from the end's axial node: its
# sliding direction takes the interpolated v, the end's impulse being the body's, after its own (own_velocity in
# friction.c). Multiples of 0.3125 m: the reference's grids of 0.3125 and 0.15625 m keep nodes on them.
BESIDE_AN_END = {
    "the bit": {1000: 1998.75, 2000: 1999.375, 4000: 1999.6875},
    "the top": {1000: 1.25, 2000: 0.625, 4000: 0.3125},
    "the junction, above": {1000: 1748.75, 2000: 1749.375, 4000: 1749.6875},
    "the junction, below": {1000: 1751.25, 2000: 1750.625, 4000: 1750.3125},
}


def beside_an_end_well(end: str, point: float):
    """The paper's well with a survey point at `point` (m) beside `end` (BESIDE_AN_END): the hole curving on at
    0.1 degrees per metre from there to the bit, building to 1 degree from there to 1000 m (the top), building on
    from 60 degrees there to 65 at the bit (the junction)."""
    if end == "the bit":
        return surveyed_well((0.0, 1000.0, 1600.0, point, 2000.0), (0.0, 0.0, 60.0, 60.0, 60.0 + 0.1 * (2000 - point)))
    if end == "the top":
        return surveyed_well((0.0, point, 1000.0, 1600.0, 2000.0), (0.0, 0.0, 1.0, 60.0, 60.0))
    return surveyed_well((0.0, 1000.0, 1600.0, point, 2000.0), (0.0, 0.0, 60.0, 60.0, 65.0))


def beside_an_end_errors(fmu_dir, end: str, cells: tuple[int, ...]) -> dict[int, dict[str, float]]:
    """settled_errors in the fast sliding case on beside_an_end_well(end, point) with each number of cells' point."""
    return {
        n: settled_errors(
            fmu_dir,
            beside_an_end_well(end, BESIDE_AN_END[end][n]),
            n,
            FAST_FORCE,
            FAST_SPEED,
            FAST_ROCK,
            coarse=0.3125,
        )
        for n in cells
    }


def test_beside_the_bits_axial_node_the_torsional_nodes_interpolated_velocity_keeps_second_order(fmu_dir):
    # The survey point in the cell of the torsional node next to the bit's axial node at 971 and 2088 cells (the
    # slow test below: the top and the junction too, and 3944 cells). Measured: the settled weight on bit -3.75e-2,
    # -8.20e-3 N off the model's, top_torque 6.55e-3, 1.49e-3 N m (4.58, 4.40; 4.6 for second order; 2.67e-2,
    # 6.11e-3 before the bit's w~ was taken at its own place: force_at_bits_cell in friction.c, bit_rotary_force in
    # bodies.c).
    errors = beside_an_end_errors(fmu_dir, "the bit", (1000, 2000))
    report("a survey point beside the bit: settled - the model's at 1000, 2000 cells (N, N m):", errors)
    for name, coarse in errors[1000].items():
        assert 3 <= coarse / errors[2000][name] <= 6.5  # 4.6: second order


@pytest.mark.slow  # the FMU settled on 971, 2088, 3944 cells in four cases, the model on two fine grids: 150 s
def test_beside_an_ends_axial_node_the_torsional_nodes_interpolated_velocity_keeps_second_order(fmu_dir):
    # The test above at the bit, the top and the junction (on either side) from 971 to 3944 cells. Measured: the
    # weight and torque on bit and top_torque fall by 4.36-4.63 and 3.59-4.12 per doubling (4.6 and 3.6 for second
    # order; 4.37-4.63 and 3.59-3.98 before the bit's w~ was taken at its own place, force_at_bits_cell in
    # friction.c); before the cut cells' pieces took their own w~ (own_place_normal in friction.c) by 4.30-4.63 and
    # 3.65-4.14 (the bit's point then 1998.59375 m at 971 cells): the interpolated v costs no order there.
    for end in BESIDE_AN_END:
        errors = beside_an_end_errors(fmu_dir, end, (1000, 2000, 4000))
        report(f"a survey point beside {end}: settled - the model's at 1000, 2000, 4000 cells (N, N m):", errors)
        for coarse, fine in ((1000, 2000), (2000, 4000)):
            for name, value in errors[coarse].items():
                assert 3 <= value / errors[fine][name] <= 6.5  # 4.6 and 3.6: second order


def many_kinks_well():
    """The paper's well with the most survey points (MAX_SURVEY_POINTS): 62 between 1000 and 1572 m every 9.375 m
    (nodes of the reference's grids, inside cells of the FMU's), the inclination building to 60 degrees as
    ((x - 1000) / 600)^2, and G = E / 16 (torsional cells about a quarter of the axial ones)."""
    base = well()
    md = (0.0, *(1000.0 + 9.375 * k for k in range(MAX_SURVEY_POINTS - 2)), 2000.0)
    inclination = tuple(math.radians(60.0) * min(max((x - 1000.0) / 600.0, 0.0), 1.0) ** 2 for x in md)
    sections = tuple(dataclasses.replace(s, shear_modulus=s.youngs_modulus / 16) for s in base.sections)
    return dataclasses.replace(base, survey=Survey(md, inclination), sections=sections)


def test_with_the_most_survey_points_inside_cells_the_settled_ends_converge_at_second_order(fmu_dir):
    # Every survey point cuts a cell of each grid, and some eight torsional nodes read v from each cut axial cell
    # (own_velocity in friction.c): about 500 nodes in the torsional grid's list, which a bound per survey point
    # would not hold (grid.c sizes the lists by the grid's nodes). Measured: the settled weight on bit 4.43e-1,
    # 1.21e-1, 3.39e-2 N off the model's at 250, 500, 1000 cells, bit_torque 3.70e-2, 1.01e-2, 2.84e-3 N m,
    # top_torque 5.89e-2, 1.64e-2, 4.53e-3 N m (3.56-3.67 per doubling).
    a_well = many_kinks_well()
    truth = model_ends(a_well, MEAN_FORCE)
    values = torsion_start_values(a_well, speed=SPEED) | {
        "top_force": MEAN_FORCE,
        "rock_intrinsic_energy": ROCK.intrinsic_energy,
    }
    names = ("weight_on_bit", "bit_torque", "top_torque")
    errors = {}
    for n in (250, 500):
        means = settled_means(fmu_dir, values | {"cells": n}, names)
        errors[n] = {name: means[name] - truth[name] for name in names}
    report(f"{MAX_SURVEY_POINTS} survey points: settled - the model's at 250, 500 cells (N, N m):", errors)
    for name in names:
        assert abs(errors[500][name]) <= abs(errors[250][name]) / 3  # 4: second order


def axial_weight(a_well) -> float:
    """The buoyed weight of a well's string and BHA along its axis, N (the reference's grid of 10 m)."""
    grid = Grid(a_well, 10.0)
    return float(grid.weight.sum() + grid.bha_weight)


@pytest.mark.slow
@pytest.mark.parametrize("friction", [True, False], ids=["friction", "no-friction"])
def test_the_full_size_reference_converges_at_second_order(friction):
    # benchmarks/bench_fmu_accuracy.py's reference: the extrapolation of 1.25 and 0.625 m, and the one of
    # 2.5 and 1.25 m within 1e-5 of it (its own error is smaller still).
    steps = {h: accuracy_reference(h, friction) for h in (2.5, 1.25, 0.625)}
    coarse = errors(without_start(steps[2.5]), steps[1.25])
    fine = errors(without_start(steps[1.25]), steps[0.625])
    ratios = {w: {k: coarse[w][k] / fine[w][k] for k in SIGNALS} for w in SHORT.windows}
    report("reference: difference(2.5, 1.25 m) / difference(1.25, 0.625 m):", ratios)
    for row in ratios.values():
        for name in SIGNALS:
            assert 3.5 <= row[name] <= 4.5
    spread = errors(without_start(extrapolated(steps[2.5], steps[1.25])), extrapolated(steps[1.25], steps[0.625]))
    report("extrapolations (2.5, 1.25) against (1.25, 0.625):", spread)
    assert max(max(row.values()) for row in spread.values()) <= 1e-5


def spin_up(t: float) -> tuple[float, float, float]:
    """The setpoint 0 to 10 rad/s over 0.4 s by 10 u^2 (3 - 2u), and its first two derivatives."""
    u = min(max(t / 0.4, 0.0), 1.0)
    ramping = 0.0 < u < 1.0
    return 10 * u * u * (3 - 2 * u), 60 * u * (1 - u) / 0.4 * ramping, 60 * (1 - 2 * u) / 0.16 * ramping


def test_the_torsion_follows_a_smooth_setpoint_in_time(fmu_dir):
    # The torsion off bottom without friction, as tests/fmu_models/drillstring/test_torsion_reference.py, but
    # the setpoint given with its derivatives (a smooth input, not one held over each step): the PI takes the
    # setpoint's exact integral over each step (its step mean); with the end value at both ends of the
    # trapezoid the torsion led the reference by dt/2 (1.1e-3 to 1.5e-3 of each signal's std at 500 cells).
    values = torsion_start_values(paper_well(), speed=0.0) | {"cells": 500, "top_force": -1.2e6, "start_at_rest": True}
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.get("time_step")
    samples = int(1.5 / dt)
    pull = {"top_force": lambda t: (-1.2e6, 0.0, 0.0), "top_drive_speed": spin_up}
    rows = drive(slave, pull, samples * dt, dt, TORSIONAL)
    slave.fmu.freeInstance()
    reference = torsion_off_bottom(
        paper_well(), speed=Input(spin_up), inertia=2000.0, kp=1e4, ki=1e4, h=1.0, step=dt, samples=samples
    )
    for name in TORSIONAL:
        error = np.sqrt(np.mean((rows[name] - reference[name][1:]) ** 2)) / np.std(reference[name][1:])
        assert error <= 1e-4
