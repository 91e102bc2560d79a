"""Steady rotation (paper section 7): without side friction the top torque is the torque on bit plus
the torsional damping, sum rho_i J_i k_t,i L_i Omega, to round-off; with it, the axial force and the
torque change along the string by the integral of the friction terms (44) along the survey, which
the test integrates itself (an ODE for the soft-string tension, scipy's solve_ivp)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from figures import report
from scipy.integrate import solve_ivp

from estimators.well import SideFriction
from fmu_harness import (
    TORSION_OUTPUTS,
    columns,
    open_slave,
    run,
    state_profiles,
    torsion_profiles,
    torsion_start_values,
)
from scenario_helpers import paper_well

TOP_FORCE, SPEED, EPS = -855e3, 5.0, 175e6  # N, rad/s, Pa (granite)
PAPER_FRICTION = SideFriction(0.45, 0.28, 0.25)


def steady_slave(fmu_dir, well, cells: int, duration: float):
    """The slave after ``duration`` s of steady rotation from the steady start, and its outputs."""
    values = torsion_start_values(well, speed=SPEED) | {
        "cells": cells,
        "top_force": TOP_FORCE,
        "rock_intrinsic_energy": EPS,
    }
    slave = open_slave(fmu_dir, values)
    return slave, columns(run(slave, lambda t: TOP_FORCE, duration, 1e-2, outputs=TORSION_OUTPUTS))


def steady_run(fmu_dir, well, cells: int, duration: float) -> dict[str, np.ndarray]:
    slave, rows = steady_slave(fmu_dir, well, cells, duration)
    slave.fmu.freeInstance()
    return rows


def law_torque(well, v: float, omega: float) -> float:
    """Detournay and Defourny's torque on bit while cutting, T_b = a^2 eps d / 2 + mu gamma a w_f / 2, d = v/Omega."""
    a, bit = well.bit.radius, well.bit
    return 0.5 * a * a * EPS * v / omega + 0.5 * bit.mu_gamma * a * bit.friction_weight


def test_without_friction_the_top_torque_is_the_torque_on_bit_plus_the_damping(fmu_dir):
    well = paper_well()
    rows = steady_run(fmu_dir, well, 500, 3.0)
    # rho J k_t L Omega of each section, J of its round tube of radius r_o (the paper's case: k_t = k).
    damping = sum(
        s.density * s.area * (s.outer_radius**2 - s.area / (2 * math.pi)) * s.damping * s.length * SPEED
        for s in well.sections
    )
    top, bit, tob = rows["top_torque"], rows["bit_torque"], rows["torque_on_bit"]
    law = law_torque(well, rows["bit_velocity"], rows["bit_angular_velocity"])
    report(
        f"top torque {top[-1]:.10g} N m = torque on bit {tob[-1]:.10g} + damping {damping:.10g}: "
        f"max relative misfit {np.max(np.abs(top - tob - damping)) / top[-1]:.2e}; "
        f"law {np.max(np.abs(tob - law)) / tob[-1]:.2e}"
    )
    np.testing.assert_allclose(top, tob + damping, rtol=1e-11)
    np.testing.assert_allclose(bit, tob, rtol=1e-11)  # the BHA in balance: no friction on it
    np.testing.assert_allclose(tob, law, rtol=1e-11)
    np.testing.assert_allclose(rows["top_angular_velocity"], SPEED, rtol=1e-12)
    np.testing.assert_allclose(rows["bit_angular_velocity"], SPEED, rtol=1e-11)


def soft_string_profiles(well, top_force: float, v: float, omega: float, x: np.ndarray) -> np.ndarray:
    """The axial wall force and the wall torque integrated from the top to each depth of ``x``
    (ascending), rows (2, len(x)), in steady sliding at (v, Omega): the tension follows dw/dx =
    A rho (h - k v) + f (w compression positive) from w(0) = top_force, with f = -mu F_N v / |u| and
    the torque per length s = mu F_N r_o (r_o Omega) / |u|, F_N = |q_b sin(theta) + w theta'| and
    |u| = sqrt(v^2 + (r_o Omega)^2) (kinetic above v_c)."""
    md, inc = np.array(well.survey.md), np.array(well.survey.inclination)
    g, mud, fr = well.gravity, well.mud_density, well.friction
    edges = sorted({0.0, *well.edges, *md[(md > 0) & (md < well.length)]})

    def rhs(x, y, s, slope):
        theta = float(np.interp(x, md, inc))
        q = s.area * (s.density - mud) * g
        speed = math.hypot(v, s.outer_radius * omega)
        mu = fr.static if speed <= fr.velocity else fr.kinetic
        normal = abs(q * math.sin(theta) + y[0] * slope)
        drag = s.area * s.density * ((1 - mud / s.density) * g * math.cos(theta) - s.damping * v)
        f = -mu * normal * v / speed
        return [drag + f, f, mu * normal * s.outer_radius * s.outer_radius * omega / speed]

    out = np.empty((2, len(x)))
    y = np.array([top_force, 0.0, 0.0])
    for a, b in zip(edges[:-1], edges[1:]):
        s = well.sections[well.section_index(0.5 * (a + b))]
        k = int(np.searchsorted(md, 0.5 * (a + b), side="right"))
        slope = 0.0 if k in (0, len(md)) else (inc[k] - inc[k - 1]) / (md[k] - md[k - 1])
        # A node exactly at a stretch's end belongs to the stretch it ends (the same values at a kink).
        inside = (x >= a) & (x <= b)
        solution = solve_ivp(rhs, (a, b), y, args=(s, slope), rtol=1e-11, atol=1e-9, dense_output=True)
        out[:, inside] = solution.sol(x[inside])[1:]
        y = solution.y[:, -1]
    return out


def friction_misfits(fmu_dir, well, cells: int) -> tuple[float, ...]:
    """The FMU's axial wall force and wall torque, integrated over the string, against the soft-string
    integrals, relative; the torque integral (N m); the largest misfits of the two integrated from the
    top to each node, relative to the whole integrals. After 150 s of steady rotation from the steady
    start."""
    # The FMU starts from the steady profiles marched by the trapezoidal rule, a little off the grid's
    # own steady state, to which the damping brings it: the physical damping only, as the torsional
    # grid runs at a Courant number of nearly 1 (about 0.6 of the transient's amplitude is left after
    # each 10 s).
    slave, rows = steady_slave(fmu_dir, well, cells, 150.0)
    last = rows["t"] > 145.0
    for name in ("bit_velocity", "bit_angular_velocity", "top_torque", "weight_on_bit"):
        assert np.ptp(rows[name][last]) <= 1e-5 * abs(rows[name][-1]), name  # steady
    v, omega = rows["bit_velocity"][-1], rows["bit_angular_velocity"][-1]
    x, _, w = state_profiles(slave, well)
    xt, _, tau = torsion_profiles(slave, well)
    slave.fmu.freeInstance()
    wall = soft_string_profiles(well, TOP_FORCE, v, omega, x)
    wall_t = soft_string_profiles(well, TOP_FORCE, v, omega, xt)[1]
    axial, torque = wall[:, -1]
    # The FMU's: the BHA carries the weight on bit less its weight; the top, the torque on bit plus the
    # string's damping and friction.
    weight = well.gravity_load(well.length)[0] + well.bha_weight()
    damping_axial = float(well.damping_load_per_velocity(well.length)[0]) * v
    fmu_axial = rows["weight_on_bit"][-1] - rows["top_force_applied"][-1] - weight + damping_axial
    damping_torque = sum(s.inertia_per_length * s.torsional_damping * s.length for s in well.sections) * omega
    fmu_torque = rows["top_torque"][-1] - rows["torque_on_bit"][-1] - damping_torque
    # Along the string: w(x) less its weight and drag above x, tau(0) less tau(x) and its damping above x.
    damping_above = (
        np.array(
            [
                sum(
                    s.inertia_per_length * s.torsional_damping * max(0.0, min(xx, x1) - x0)
                    for s, x0, x1 in zip(well.sections, well.edges[:-1], well.edges[1:])
                )
                for xx in xt
            ]
        )
        * omega
    )
    fmu_wall_axial = w - TOP_FORCE - well.gravity_load(x) + well.damping_load_per_velocity(x) * v
    fmu_wall_torque = tau[0] - tau - damping_above
    profile = (
        float(np.max(np.abs(fmu_wall_axial - wall[0])) / abs(axial)),
        float(np.max(np.abs(fmu_wall_torque - wall_t)) / abs(torque)),
    )
    report(
        f"{cells} cells: v = {v:.6g} m/s, bit speed {omega:.6g} rad/s; axial wall force {fmu_axial:.6g} N vs "
        f"{axial:.6g} N ({fmu_axial / axial - 1:+.2e}); wall torque {fmu_torque:.6g} N m vs {torque:.6g} N m "
        f"({fmu_torque / torque - 1:+.2e}); along the string, at most {profile[0]:.2e} and {profile[1]:.2e}"
    )
    return fmu_axial / axial - 1, fmu_torque / torque - 1, torque, *profile


def test_steady_sliding_follows_the_integral_of_the_friction_along_the_survey(fmu_dir):
    well = dataclasses.replace(paper_well(), friction=PAPER_FRICTION)
    coarse, fine = friction_misfits(fmu_dir, well, 250), friction_misfits(fmu_dir, well, 1000)
    # The wall's impulse is split from the transport (first order in dt, so in dx), but the integral of the axial
    # wall force converges at second order in the steady state: -1.21e-5 at 250 cells, -8.27e-7 at 1000, 14.6 times
    # less (16 at second order, 4 at first).
    assert abs(fine[0]) <= abs(coarse[0]) / 10
    # The torque's: each node's wall contact is the mean over its cell, cut at the survey points (each piece
    # with its own curvature and sign inside |.|), and each half cell of the junction touches at its own
    # section's radius: second order, below 1e-5 of the torque (it was 2.4e-4 at 250 cells with the curvature
    # averaged inside |.| and the junction at the collars' radius over the pipe's half cell).
    assert abs(coarse[1]) <= 1e-5 and abs(fine[1]) <= abs(coarse[1]) / 10
    assert abs(fine[0]) <= 5e-3
    # Along the string, w(x) and tau(x) follow the integrals at first order (6.4e-3 and 7.5e-3 at 250 cells, 1.8e-3
    # and 2.0e-3 at 1000: 3.6 times less).
    assert fine[3] <= coarse[3] / 3 and fine[4] <= coarse[4] / 3 and max(fine[3:]) <= 5e-3


def test_the_wall_torque_of_a_cell_cut_by_a_survey_point_converges_at_second_order(fmu_dir):
    """The paper's survey on one 2000 m pipe section, pulled out at 1 cm/s while turning at 10 rad/s (the
    velocity top, the bit off bottom): the contact force changes sign at the end of the build (1600 m),
    where the tension's q_b sin(theta) - T theta' < 0 above and q_b sin(theta) > 0 below, and the axial
    grid has a node on each survey point. The steady start's top torque is the wall torque plus the
    damping; against the soft-string integral it converges at second order (it was -3.6, -2.6, -0.43 N m
    at 250, 500, 1000 cells with the curvature averaged inside |.| over each cell)."""
    well = dataclasses.replace(paper_well(), friction=PAPER_FRICTION)
    pipe = dataclasses.replace(well.sections[0], length=2000.0)
    well = dataclasses.replace(well, sections=(pipe,))
    misfits = []
    for cells in (250, 500, 1000):
        values = torsion_start_values(well, speed=10.0) | {
            "cells": cells,
            "top_boundary": 1,
            "top_velocity_setpoint": -0.01,
        }
        slave = open_slave(fmu_dir, values)
        top, hook, tob, v, omega = slave.get(
            "top_torque", "hook_force", "torque_on_bit", "bit_velocity", "bit_angular_velocity"
        )
        slave.fmu.freeInstance()
        damping = pipe.inertia_per_length * pipe.torsional_damping * pipe.length * omega
        torque = soft_string_profiles(well, hook, v, omega, np.array([500.0, 1300.0, 2000.0]))[1, -1]
        misfits.append((top - tob - damping - torque) / torque)
    report(f"wall torque misfit at 250, 500, 1000 cells: {', '.join(f'{m:+.2e}' for m in misfits)} (relative)")
    assert abs(misfits[0]) <= 1e-5
    assert abs(misfits[1]) <= abs(misfits[0]) / 3.5 and abs(misfits[2]) <= abs(misfits[1]) / 3.5
