"""Steady state: with a constant top force the string keeps the analytic steady state
v(x) = v_s, w(x) = w0 + W_g(x) - v_s D(x) (docs/model.md, "Steady state") to round-off."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from figures import report
from fmpy import read_model_description, simulate_fmu

from cosim.run.plant import well_parameters
from fmu_harness import open_slave, run, state_profiles, three_section_well
from scenario_helpers import paper_well

TOP_FORCE = -855e3  # paper's case: about 72 m/h in sandstone
EPS = 57e6


@pytest.mark.parametrize("well", [paper_well(), three_section_well()], ids=["paper", "three-section"])
def test_constant_top_force_keeps_the_analytic_steady_state(fmu_dir, well):
    cells = 500
    top_force = well.steady_top_force(0.02, EPS)
    values = well_parameters(well) | {
        "top_force": top_force,
        "rock_intrinsic_energy": EPS,
        "bit_omega": well.bit.omega,
        "cells": cells,
    }
    slave = open_slave(fmu_dir, values)
    run(slave, lambda t: top_force, duration=2.0, step=1e-3)
    x, v, w = state_profiles(slave, well)
    vs = well.steady_velocity(top_force, EPS)
    assert vs == pytest.approx(0.02, rel=1e-12)
    w_exact = well.steady_force(x, top_force, EPS)
    report(
        f"top force {top_force:.6g} N, v_s = {vs:.6g} m/s; max |v - v_s|/v_s = {np.max(np.abs(v - vs)) / vs:.3g}; "
        f"max |w - w_s|/max|w_s| = {np.max(np.abs(w - w_exact)) / np.max(np.abs(w_exact)):.3g}"
    )
    # kept to round-off (measured after 2 s: 1.6e-12 and 8.7e-13 of v_s, 1.9e-14 and 9.8e-15 of the force)
    assert np.max(np.abs(v - vs)) <= 1e-10 * abs(vs)
    assert np.max(np.abs(w - w_exact)) <= 1e-12 * np.max(np.abs(w_exact))
    top_velocity, bit_force = slave.get("top_velocity", "bit_force")
    assert top_velocity == pytest.approx(vs, rel=1e-10)
    assert bit_force == pytest.approx(w_exact[-1], rel=1e-10)


def test_start_at_rest_starts_with_zero_velocity_and_static_force(fmu_dir):
    well = paper_well()
    slave = open_slave(fmu_dir, {"start_at_rest": True, "top_force": TOP_FORCE})
    x, v, w = state_profiles(slave, well)
    assert np.all(v == 0.0)
    np.testing.assert_allclose(w, TOP_FORCE + well.gravity_load(x), rtol=1e-12, atol=1e-6)


def test_default_fmu_runs_the_papers_case_with_no_settings(fmu_path):
    """The paper's Table 2 case, computed here from its numbers alone (not from the FMU's
    variable table nor from the scenario): steady velocity and bit force of the default FMU,
    which drills the default scenario's first rock, granite (the paper's section 6.2: 175 MPa)."""
    g, rho_mud, w0, eps = 9.81, 1200.0, -855e3, 175e6  # m/s2, kg/m3, N (input), Pa (granite)
    pipe, collars = (1750.0, 8000.0, 3.5e-3, 0.23), (250.0, 8500.0, 5.0e-2, 0.30)  # L m, rho, A m2, k 1/s
    mass, omega, radius, zeta, friction = 30000.0, 5.0, 0.1, 0.6, 71280.0
    # Survey: vertical to 1000 m, 0 to 60 deg linearly to 1600 m, 60 deg to the bit at 2000 m:
    # true vertical depth of the pipe (to 1750 m) and of the collars (1750 to 2000 m).
    tvd_pipe = 1000.0 + 600.0 / (math.pi / 3) * math.sin(math.pi / 3) + 150.0 * 0.5
    tvd_collars = 250.0 * 0.5
    weight = (pipe[2] * (pipe[1] - rho_mud) * tvd_pipe + collars[2] * (collars[1] - rho_mud) * tvd_collars) * g
    bha_weight = (1 - rho_mud / collars[1]) * mass * g * 0.5
    damping = sum(length * rho * area * k for length, rho, area, k in (pipe, collars))
    v_s = (w0 + weight + bha_weight - friction) / (radius * zeta * eps / omega + damping)
    bit_force = w0 + weight - v_s * damping
    report(f"paper's case: v_s = {v_s:.9g} m/s ({v_s * 3600:.4g} m/h), bit force {bit_force:.9g} N")
    result = simulate_fmu(
        str(fmu_path),
        stop_time=2.0,
        output_interval=1e-3,
        output=["top_velocity", "bit_velocity", "bit_force", "top_force_applied"],
    )
    assert np.all(result["top_force_applied"] == w0)
    np.testing.assert_allclose(result["top_velocity"], v_s, rtol=1e-9)
    np.testing.assert_allclose(result["bit_velocity"], v_s, rtol=1e-9)
    np.testing.assert_allclose(result["bit_force"], bit_force, rtol=1e-9)


def test_every_start_value_of_the_default_fmu_is_the_papers_case(fmu_path):
    """Each start value of the default FMU against the paper's Table 2 case as docs/model.md
    reads it (numbers written here, not taken from the scenario or the variable table); the
    table slots the case does not use are the only ones left, and n_sections / n_survey say so."""
    deg = math.pi / 180

    def polar(area: float, outer: float) -> float:
        """J of a round tube of steel area A and outer radius r_o: pi/2 (r_o^4 - r_i^4) = A (r_o^2 - A / (2 pi))."""
        return area * (outer**2 - area / (2 * math.pi))

    paper = {
        "n_sections": 2,
        "n_survey": 4,
        "cells": 500,
        "start_at_rest": False,
        "section[1].length": 1750.0,
        "section[1].youngs_modulus": 2.0e11,
        "section[1].density": 8000.0,
        "section[1].area": 3.5e-3,
        "section[1].damping": 0.23,
        "section[2].length": 250.0,
        "section[2].youngs_modulus": 2.5e11,
        "section[2].density": 8500.0,
        "section[2].area": 5.0e-2,
        "section[2].damping": 0.30,
        # vertical to 1000 m, build 3 deg/30 m to 60 deg at 1600 m, tangent to the bit at 2000 m
        "survey[1].md": 0.0,
        "survey[2].md": 1000.0,
        "survey[3].md": 1600.0,
        "survey[4].md": 2000.0,
        "survey[1].inclination": 0.0,
        "survey[2].inclination": 0.0,
        "survey[3].inclination": 60 * deg,
        "survey[4].inclination": 60 * deg,
        "mud_density": 1200.0,
        "gravity": 9.81,
        "bha_mass": 30000.0,
        "bit_radius": 0.1,
        "bit_zeta": 0.6,
        "bit_friction_weight": 71280.0,
        "top_force": -855e3,
        "bit_omega": 5.0,
        "rock_intrinsic_energy": 175e6,  # granite, the default's first rock
        # section 7 as docs/model.md reads it: G = E / 2.6, 5 in pipe (r_o 63.5 mm) and 10.38 in collars (r_o
        # 131.8 mm) of the paper's areas, J of those tubes, torsional damping = axial damping, the BHA's rotary
        # inertia 282.4 kg m^2, mu_gamma 0.6, no side friction, the paper's v_c
        "section[1].shear_modulus": 2.0e11 / 2.6,
        "section[2].shear_modulus": 2.5e11 / 2.6,
        "section[1].outer_radius": 0.0635,
        "section[2].outer_radius": 0.1318,
        "section[1].polar_moment": polar(3.5e-3, 0.0635),
        "section[2].polar_moment": polar(5.0e-2, 0.1318),
        "section[1].torsional_damping": 0.23,
        "section[2].torsional_damping": 0.30,
        "bha_inertia": 282.4,
        "bit_mu_gamma": 0.6,
        "side_friction_static": 0.0,
        "side_friction_kinetic": 0.0,
        "side_friction_velocity": 0.25,
        "torsion": False,
        # the top drive of docs/model.md (used only when a tool turns the torsion on): setpoint 5 rad/s,
        # I_td 2000 kg m^2, kp 10 kN m s/rad, ki 10 kN m/rad
        "top_drive_speed": 5.0,
        "top_drive_inertia": 2000.0,
        "top_drive_kp": 1.0e4,
        "top_drive_ki": 1.0e4,
        # the linear bit law (the regenerative law's constants Aarsnes and van de Wouw's: docs/model.md, "The
        # regenerative bit law"), the force top, the PI top drive without limits, no BHA wall contact
        "bit_law": 0,
        "bit_blades": 4,
        "bit_contact_stress": 60e6,
        "bit_wear_flat_length": 11e-3,
        "bit_friction_coefficient": 0.6,
        "bit_geometry": 1.0,
        "top_boundary": 0,
        "top_velocity_setpoint": 0.0,
        "top_drive_mode": 0,
        "top_drive_torque_max": 0.0,
        "top_drive_power_max": 0.0,
        "bha_wall_contact": False,
        "drawworks_stiffness": 0.0,
        "drawworks_mass": 0.0,
    }
    md = read_model_description(str(fmu_path))
    starts = {v.name: v.start for v in md.modelVariables if v.causality in ("parameter", "input")}
    unused = {
        name
        for name in starts
        if (m := re.match(r"(section|survey)\[(\d+)\]", name))
        and int(m.group(2)) > paper["n_sections" if m.group(1) == "section" else "n_survey"]
    }
    assert set(starts) == set(paper) | unused
    for name, expected in paper.items():
        value = starts[name]
        if isinstance(expected, bool):
            assert value == ("true" if expected else "false"), name
        else:
            assert float(value) == pytest.approx(expected, rel=1e-14), name
