"""Sticking (paper section 7): the bit sticks until the string's torque reaches the torque its weight
allows (Detournay and Defourny's static limit), and a string held by the wall's static friction keeps
its load at rest, to round-off, until the pull mobilizes it down to the bit, and lifts the bit off at
the pick-up load that the soft-string model (Johancsik et al. 1984) predicts: the buoyed weight plus
the static drag, integrated here along the survey with the tension it raises."""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
from figures import report
from scipy.integrate import solve_ivp

from cosim.run.plant import well_parameters
from estimators.well import SideFriction
from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values
from scenario_helpers import paper_well

TOP_FORCE, EPS = -855e3, 175e6  # N: at rest the bit carries 86 kN; Pa: granite


def at_rest(well, cells: int) -> dict:
    return torsion_start_values(well, speed=0.0) | {
        "cells": cells,
        "top_force": TOP_FORCE,
        "start_at_rest": True,
        "rock_intrinsic_energy": EPS,
    }


def test_the_bit_sticks_until_the_string_torque_reaches_its_static_limit(fmu_dir):
    well = paper_well()  # no side friction: the string passes the top drive's torque down to the bit
    slave = open_slave(fmu_dir, at_rest(well, 200))
    (dt,) = slave.get("time_step")
    rows = columns(run(slave, lambda t: TOP_FORCE, 25.0, dt, outputs=TORSION_OUTPUTS, speed=lambda t: 0.05 * t))
    slave.fmu.freeInstance()
    omega, torque, weight = rows["bit_angular_velocity"], rows["bit_torque"], rows["weight_on_bit"]
    k = int(np.argmax(omega > 0))
    assert k > 0 and np.all(omega[:k] == 0.0)  # stuck exactly, then turning
    # Detournay and Defourny: the bit cutting under the weight W transmits, at any speed, T_s(W) =
    # mu gamma a w_f / 2 + a (W - w_f) / (2 zeta); stuck, it holds up to that.
    a, zeta, wf, mu_gamma = 0.1, 0.6, 71280.0, well.bit.mu_gamma
    limit = 0.5 * mu_gamma * a * wf + 0.5 * a / zeta * (weight[k - 1] - wf)
    rise = np.max(np.abs(np.diff(torque[:k])))  # the string's torque grows this much per step
    report(
        f"the bit breaks away at {rows['t'][k]:.4f} s under {weight[k - 1]:.6g} N: string torque "
        f"{torque[k - 1]:.6g} N m, static limit {limit:.6g} N m ({torque[k - 1] / limit - 1:+.2e}), "
        f"rise per step {rise:.3g} N m"
    )
    assert abs(torque[k - 1] - limit) <= 2 * rise
    assert np.all(torque[: k - 1] < limit)


def pick_up_load(well, mu: float, bit_force: float) -> float:
    """The top force (N, compression positive) that holds the string sliding up at the wall's static
    limit with the force ``bit_force`` at the bit: from there up, dw/dx = A rho_bar g cos(theta) +
    mu F_N, F_N = |q_b sin(theta) + w theta'|, by solve_ivp on each stretch of the survey."""
    md, inc = np.array(well.survey.md), np.array(well.survey.inclination)
    edges = sorted({0.0, *well.edges, *md[(md > 0) & (md < well.length)]})
    w = bit_force
    for a, b in reversed(list(zip(edges[:-1], edges[1:]))):
        s = well.sections[well.section_index(0.5 * (a + b))]
        k = int(np.searchsorted(md, 0.5 * (a + b), side="right"))
        slope = 0.0 if k in (0, len(md)) else (inc[k] - inc[k - 1]) / (md[k] - md[k - 1])
        q = s.area * (s.density - well.mud_density) * well.gravity

        def rhs(x, y, q=q, slope=slope):
            theta = float(np.interp(x, md, inc))
            return [q * math.cos(theta) + mu * abs(q * math.sin(theta) + y[0] * slope)]

        w = solve_ivp(rhs, (b, a), [w], rtol=1e-11, atol=1e-6).y[0, -1]
    return w


def pull(fmu_dir, well, cells: int) -> dict[str, np.ndarray]:
    """The string at rest on bottom, then pulled up at 20 kN/s from 2 s on, not turning."""
    slave = open_slave(fmu_dir, at_rest(well, cells))
    rows = columns(run(slave, lambda t: TOP_FORCE - 20e3 * max(t - 2.0, 0.0), 60.0, 1e-2, outputs=TORSION_OUTPUTS))
    slave.fmu.freeInstance()
    return rows


def test_a_string_held_by_the_wall_keeps_its_load_and_lifts_off_at_the_pick_up_load(fmu_dir):
    well = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
    # At rest the string carries w0 + W_g(x); the bit, w0 + W_g(L) + W_bha. The wall first holds the
    # pull off the bit, until the whole string slides: at the top force that keeps w(L) at rest.
    rest_bit_force = TOP_FORCE + well.gravity_load(well.length)[0]
    mobilized = pick_up_load(well, well.friction.static, rest_bit_force)
    lift_off = pick_up_load(well, well.friction.static, -well.bha_weight())  # weight on bit 0
    report(
        f"the pull reaches the bit at {mobilized:.6g} N and lifts it off at {lift_off:.6g} N "
        f"(without friction {pick_up_load(well, 0.0, -well.bha_weight()):.6g} N)"
    )
    errors = []
    for cells in (200, 800):
        rows = pull(fmu_dir, well, cells)
        force, weight = rows["top_force_applied"], rows["weight_on_bit"]
        off = int(np.argmax(rows["bit_on_bottom"] < 0.5))
        moves = int(np.argmax(np.abs(weight - weight[0]) > 1.0))  # by more than 1 N
        inside = force > TOP_FORCE + 0.5 * (mobilized - TOP_FORCE)  # half the static drag: far from the bit
        assert 0 < moves < off and np.all(rows["bit_velocity"][:off] == 0.0)
        assert np.max(np.abs(weight[inside] - weight[0])) <= 1e-9 * weight[0]  # at rest to round-off
        errors.append((force[moves] / mobilized - 1, force[off - 1] / lift_off - 1))
        report(
            f"{cells} cells: the weight on bit first moves at {force[moves]:.6g} N ({errors[-1][0]:+.2e}); "
            f"lift-off at {force[off - 1]:.6g} N ({errors[-1][1]:+.2e})"
        )
    # The held zone's front and the lift-off converge at first order in dx: each error falls at least
    # 3 times from 200 to 800 cells (4 times at first order).
    for coarse, fine in zip(*errors):
        assert abs(fine) <= abs(coarse) / 3 and abs(fine) <= 1e-2


def nudge(t: float) -> float:
    """The top drive's setpoint, rad/s: up to 2 rad/s and back to rest by 2 sin^2(pi t / 1 s) over the first
    second, then at rest."""
    return 2.0 * math.sin(math.pi * min(t, 1.0)) ** 2


@functools.cache
def held_twist(fmu_dir) -> dict[str, np.ndarray]:
    """The paper's well with its side friction, at rest at 200 cells, nudged by the top drive (nudge) and
    left to the wall for 120 s: the torsional outputs and the damping's dissipated energy every 10 ms."""
    well = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
    outputs = (*TORSION_OUTPUTS, "damping_dissipation")
    slave = open_slave(fmu_dir, at_rest(well, 200))
    rows = columns(run(slave, lambda t: TOP_FORCE, 120.0, 1e-2, outputs=outputs, speed=nudge), outputs=outputs)
    slave.fmu.freeInstance()
    return rows


def test_a_twist_the_wall_holds_stays_put(fmu_dir):
    # The top drive nudges the string at rest and stops: the wall's static friction holds the twist it
    # leaves along the string, and the top drive's PI comes to rest against it. The wall's change of a held
    # rotation is no kink of the profile (rotary_contacts in friction.c): with the kinks of the held nodes
    # recorded the quadratic feet of their sliding neighbours read the held jumps as curvature, and the held
    # load crept through the stuck zone: the top torque rose by 1.06 N m (1.4e-3 of it) from 90 to 120 s, the
    # top turning at -3.5e-6 rad/s. Without them it moves by 1.2e-3 N m (1.6e-6 of it), the PI's last decay.
    rows = held_twist(fmu_dir)
    torque = rows["top_torque"]
    late = rows["t"] > 90.0 - 1e-9
    drift = np.max(np.abs(torque[late] - torque[late][0]))
    report(f"held twist: top torque {torque[-1]:.6g} N m, moved {drift:.2e} N m from 90 to 120 s")
    assert np.all(rows["bit_angular_velocity"] == 0.0)  # the rock holds the bit throughout
    assert drift <= 1e-5 * abs(torque[-1])


def test_a_string_the_wall_holds_dissipates_nothing_by_its_damping(fmu_dir):
    # Held still, the string's velocities are 0 and so is its viscous damping's power k v^2. The transport
    # gives a held node a trial velocity (the neighbours' forces differ along a held twist) that the wall's
    # impulse takes back; its damping was booked as dissipated, 0.107 W from 90 to 120 s (3.2 J), while the
    # friction's output fell by as much. A held node's damping is now the one at rest (hold_force in
    # friction.c): 1.7e-10 J in those 30 s, the string's last motion (its kinetic energy 1e-10 J at 90 s).
    rows = held_twist(fmu_dir)
    late = rows["t"] > 90.0 - 1e-9
    damping = rows["damping_dissipation"][late]
    report(f"held twist: the damping dissipated {damping[-1] - damping[0]:.2e} J from 90 to 120 s")
    assert np.all(rows["top_angular_velocity"][late] ** 2 <= 1e-12)  # at rest: |Omega| <= 1e-6 rad/s
    assert damping[-1] - damping[0] <= 1e-6


def test_without_torsion_the_wall_holds_the_axial_string_until_the_mobilization_load(fmu_dir):
    """The axial model with side friction (the paper's 7.1, u = v): the string at rest with the bit in
    balance (w(L) + W_bha = w_f) keeps its bit still, exactly, until the pull has mobilized the string
    down to the bit, at the soft-string model's load."""
    well = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
    rest = well.bit.friction_weight - well.gravity_load(well.length)[0] - well.bha_weight()
    mobilized = pick_up_load(well, well.friction.static, rest + well.gravity_load(well.length)[0])
    errors = []
    for cells in (200, 800):
        values = well_parameters(well) | {
            "cells": cells,
            "top_force": rest,
            "start_at_rest": True,
            "rock_intrinsic_energy": EPS,
            "bit_omega": well.bit.omega,
        }
        slave = open_slave(fmu_dir, values)
        rows = columns(run(slave, lambda t: rest - 20e3 * max(t - 2.0, 0.0), 50.0, 1e-2, outputs=TORSION_OUTPUTS))
        slave.fmu.freeInstance()
        force, velocity = rows["top_force_applied"], rows["bit_velocity"]
        moves = int(np.argmax(velocity != 0.0))
        inside = force > rest + 0.5 * (mobilized - rest)
        assert moves > 0 and np.all(velocity[inside] == 0.0)
        errors.append(force[moves] / mobilized - 1)
        report(
            f"{cells} cells: the bit first moves at {force[moves]:.6g} N, predicted {mobilized:.6g} N "
            f"({errors[-1]:+.2e})"
        )
    assert abs(errors[1]) <= abs(errors[0]) / 3 and abs(errors[1]) <= 1e-2
