"""The regenerative bit law (bit_law = 1), the velocity top (top_boundary = 1), the imposed top-drive
speed (top_drive_mode = 1), the top drive's torque and power limits and the BHA's wall contact, against
what the FMU cannot fake: the analytic steady states of the written laws, the depth of cut rebuilt
from the bit's own trajectory (its velocity and angular velocity integrated here), the force top's
steady state reproduced by the velocity top, and the energy balance (docs/model.md, "The regenerative
bit law", "The top")."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from figures import report

from cosim.run.plant import well_parameters
from fmu_harness import TORSION_OUTPUTS, columns, open_slave, torsion_start_values

# The JSV 2019 model's drill pipe (Aarsnes and van de Wouw, Coupled/parameters.m): 2000 m, no gravity.
RO, RI = 0.0635, 0.0540
AREA, POLAR = math.pi * (RO**2 - RI**2), math.pi / 2 * (RO**4 - RI**4)
LENGTH, E, G, RHO, DAMPING = 2000.0, 200e9, 77e9, 8e3, 2.0
A, ZETA, EPS, SIGMA, FLAT, MU, GAMMA, BLADES = 0.108, 0.6, 60e6, 60e6, 11e-3, 0.6, 1.0, 4
V0 = 30 / 3600  # m/s

OUTPUTS = (
    "bit_velocity",
    "bit_angular_velocity",
    "weight_on_bit",
    "torque_on_bit",
    "depth_of_cut",
    "hook_force",
    "top_torque",
    "top_velocity",
    "top_angular_velocity",
    "bit_on_bottom",
)


def jsv_values(rpm: float, *, cells: int = 500, shear_modulus: float = G, **extra) -> dict:
    """The JSV pipe with the regenerative law, the hook speed V0 and the top-drive speed imposed."""
    return {
        "n_sections": 1,
        "n_survey": 1,
        "section[1].length": LENGTH,
        "section[1].youngs_modulus": E,
        "section[1].density": RHO,
        "section[1].area": AREA,
        "section[1].damping": DAMPING,
        "section[1].shear_modulus": shear_modulus,
        "section[1].polar_moment": POLAR,
        "section[1].torsional_damping": DAMPING,
        "section[1].outer_radius": RO,
        "survey[1].md": 0.0,
        "survey[1].inclination": 0.0,
        "gravity": 0.0,
        "mud_density": 0.0,
        "bha_mass": 100.0,
        "bha_inertia": 1.0,
        "bit_radius": A,
        "bit_zeta": ZETA,
        "rock_intrinsic_energy": EPS,
        "bit_law": 1,
        "bit_blades": BLADES,
        "bit_contact_stress": SIGMA,
        "bit_wear_flat_length": FLAT,
        "bit_friction_coefficient": MU,
        "bit_geometry": GAMMA,
        "torsion": True,
        "top_boundary": 1,
        "top_velocity_setpoint": V0,
        "top_drive_mode": 1,
        "top_drive_speed": rpm * 2 * math.pi / 60,
        "cells": cells,
    } | extra


def record(slave, duration: float, step: float, outputs=OUTPUTS, t0: float = 0.0) -> dict[str, np.ndarray]:
    """Outputs every `step` s from t0, the initial ones included; the inputs as set at the start."""
    first = [t0, *slave.get(*outputs)]
    n = int(round(duration / step))
    rows = np.empty((n + 1, 1 + len(outputs)))
    rows[0] = first
    for i in range(n):
        slave.fmu.doStep(t0 + i * step, step)
        rows[i + 1, 0] = t0 + (i + 1) * step
        rows[i + 1, 1:] = slave.get(*outputs)
    return columns(rows, outputs)


@pytest.mark.parametrize("rpm", [20.0, 60.0])
def test_regenerative_steady_drilling_is_the_analytic_one(fmu_dir, rpm):
    # One blade cuts d_n = 2 pi V0 / (N Omega); W = a zeta eps N d_n + a l sigma, T = a^2 eps N d_n / 2 +
    # mu gamma a (a l sigma) / 2; the top carries them plus the string's damping (no gravity).
    omega = rpm * 2 * math.pi / 60
    slave = open_slave(fmu_dir, jsv_values(rpm))
    r = record(slave, 1.0, 0.01)
    slave.fmu.freeInstance()
    d_n = 2 * math.pi * V0 / (BLADES * omega)
    wf = A * FLAT * SIGMA
    weight = A * ZETA * EPS * BLADES * d_n + wf
    torque = 0.5 * A * A * EPS * BLADES * d_n + 0.5 * MU * GAMMA * A * wf
    np.testing.assert_allclose(r["bit_velocity"], V0, rtol=1e-11)
    np.testing.assert_allclose(r["bit_angular_velocity"], omega, rtol=1e-11)
    np.testing.assert_allclose(r["weight_on_bit"], weight, rtol=1e-11)
    np.testing.assert_allclose(r["torque_on_bit"], torque, rtol=1e-11)
    np.testing.assert_allclose(r["depth_of_cut"], BLADES * d_n / (2 * math.pi), rtol=1e-11)
    np.testing.assert_allclose(r["hook_force"], weight + DAMPING * RHO * AREA * LENGTH * V0, rtol=1e-11)
    np.testing.assert_allclose(r["top_torque"], torque + DAMPING * RHO * POLAR * LENGTH * omega, rtol=1e-11)


def test_regenerative_depth_of_cut_is_the_bits_trajectory_one_blade_angle_back(fmu_dir):
    # From rest the 60 rpm case grows into a limit cycle with bit bounce. Integrated here from the
    # outputs at every internal step (trapezoidal, as the FMU integrates them): the bit's depth z and
    # forward angle phi; the depth of cut per radian is N (z - z(phi - 2 pi / N)) / (2 pi) while it cuts.
    slave = open_slave(fmu_dir, jsv_values(60.0, start_at_rest=True))
    (dt,) = slave.get("time_step")
    r = record(slave, 8.0, dt)
    slave.fmu.freeInstance()
    z = np.concatenate([[0.0], np.cumsum(0.5 * dt * (r["bit_velocity"][1:] + r["bit_velocity"][:-1]))])
    forward = np.maximum(r["bit_angular_velocity"], 0)
    phi = np.concatenate([[0.0], np.cumsum(0.5 * dt * (forward[1:] + forward[:-1]))])
    back = phi - 2 * math.pi / BLADES
    cutting = (r["bit_velocity"] > 0) & (r["bit_angular_velocity"] > 0) & (back > 0)
    # Where the bit moves axially while it (almost) does not turn - stuck, or before the torsional wave
    # first reaches it - z(phi) jumps, which the FMU's history resolves to its angle step 2 pi/(1024 N)
    # only, and two interpolations of a jump differ by the jump. Interpolate on the strictly increasing
    # samples, and leave out the cuts whose back angle is within two steps (or two history samples) of a
    # jump (a slope dz/dphi above 0.1 m/rad, 75 times the steady depth of cut).
    keep = np.concatenate([[True], np.diff(phi) > 0])
    expected = BLADES * (z - np.interp(back, phi[keep], z[keep])) / (2 * math.pi)
    jumps = phi[1:][np.abs(np.diff(z)) > 0.1 * np.diff(phi)]
    near = max(2 * np.max(forward) * dt, 2 * 2 * math.pi / (BLADES * 1024))
    if len(jumps):
        cutting &= np.min(np.abs(back[:, None] - jumps[None, :]), axis=1) > near
    bounced = np.mean(r["bit_velocity"][len(z) // 2 :] == 0.0)
    error = np.max(np.abs(r["depth_of_cut"][cutting] - expected[cutting])) / np.max(expected[cutting])
    report(
        f"{np.mean(cutting):.0%} of the steps cutting, {bounced:.0%} of the second half at rest axially; "
        f"depth of cut {np.max(expected[cutting]):.4g} m/rad at most, max error {error:.2e} of it"
    )
    assert bounced > 0.05 and np.mean(cutting) > 0.3  # the regenerative limit cycle, with bit bounce
    assert error < 1e-4


def test_the_regenerative_history_is_part_of_the_fmu_state(fmu_dir):
    # In the limit cycle from rest: a serialized state restored into a fresh instance (of the linear law's
    # parameters: the state carries the run's own) continues exactly as the run itself, and an instance set
    # back to an earlier state replays it: the depth history one blade angle back moves with the state.
    values = jsv_values(60.0, start_at_rest=True)
    slave = open_slave(fmu_dir, values)
    record(slave, 3.0, 0.01)
    state = slave.fmu.getFMUState()
    data = slave.fmu.serializeFMUState(state)
    first = record(slave, 1.0, 0.01, t0=3.0)
    slave.fmu.setFMUState(state)
    slave.fmu.freeFMUState(state)
    replay = record(slave, 1.0, 0.01, t0=3.0)
    slave.fmu.freeInstance()
    other = open_slave(fmu_dir, values | {"start_at_rest": False})
    restored = other.fmu.deserializeFMUState(data)
    other.fmu.setFMUState(restored)
    other.fmu.freeFMUState(restored)
    second = record(other, 1.0, 0.01, t0=3.0)
    other.fmu.freeInstance()
    assert np.ptp(first["depth_of_cut"]) > 0.1 * np.max(first["depth_of_cut"])  # the cycle, not a steady state
    for name in OUTPUTS:
        np.testing.assert_array_equal(replay[name][1:], first[name][1:], err_msg=name)
        np.testing.assert_array_equal(second[name][1:], first[name][1:], err_msg=name)


def test_regenerative_law_conserves_energy_to_round_off_on_an_exact_grid(fmu_dir):
    # G = E: both waves at CFL = 1, so that the scheme itself dissipates nothing; the transient from rest
    # of the 60 rpm case, with bit bounce. Work at the top (the hook force times the hook speed, the top
    # torque times the top speed) = change of the string's and the BHA's energy + damping + bit work.
    from test_torsion_energy import balances

    slave = open_slave(fmu_dir, jsv_values(60.0, shear_modulus=E, start_at_rest=True))
    (dt,) = slave.get("time_step")
    r = record(slave, 4.0, dt, outputs=TORSION_OUTPUTS)
    slave.fmu.freeInstance()
    bha = dataclasses.make_dataclass("Bha", ["mass", "inertia"])(100.0, 1.0)
    e = balances(r, dataclasses.make_dataclass("W", ["bha"])(bha))
    string = e["string change"] + e["damping"] + e["friction"]
    full = string + e["bha change"] + e["bit"] + e["coupling"]
    report(
        f"top work {e['top work']:.10g} J, bit {e['bit']:.4g} J, damping {e['damping']:.4g} J: "
        f"balance {full / e['top work'] - 1:+.1e}; off bottom {e['off']:.0%}"
    )
    assert e["bit"] > 0.1 * e["top work"]
    assert string == pytest.approx(e["string work"], rel=1e-10)
    assert full == pytest.approx(e["top work"], rel=1e-10)


def test_turning_backward_the_bit_does_not_cut_and_its_wear_flats_rub(fmu_dir):
    # A soft rock (eps and sigma 1 MPa): when the top drive stops at once, the torsional wave swings the bit
    # backward. Turning backward it neither cuts nor advances (v_b = 0, the depth of cut frozen) and the
    # torque on bit is the wear flats' friction on the whole weight, -mu gamma a W / 2, opposing the motion.
    slave = open_slave(fmu_dir, jsv_values(60.0) | {"rock_intrinsic_energy": 1e6, "bit_contact_stress": 1e6})
    (dt,) = slave.get("time_step")
    slave.fmu.setReal([slave.vr["top_drive_speed"]], [0.0])
    r = record(slave, 3.0, dt)
    slave.fmu.freeInstance()
    back = r["bit_angular_velocity"] < 0
    report(f"backward {np.mean(back):.0%} of the time, down to {np.min(r['bit_angular_velocity']):.3g} rad/s")
    assert np.mean(back) > 0.1 and np.all(r["bit_on_bottom"][back] == 1)
    np.testing.assert_array_equal(r["bit_velocity"][back], 0.0)
    np.testing.assert_allclose(r["torque_on_bit"][back], -0.5 * MU * GAMMA * A * r["weight_on_bit"][back], rtol=1e-12)
    runs = np.flatnonzero(np.diff(back.astype(int)) == 1) + 1  # the first step of each backward swing
    for start in runs:
        stop = start + np.argmin(back[start:]) if not back[start:].all() else len(back)
        assert np.ptp(r["depth_of_cut"][start:stop]) == 0.0


@pytest.mark.parametrize("block_mass", [10e3, 0.0])
def test_the_drawworks_line_and_block_ring_as_a_damped_oscillator(fmu_dir, block_mass):
    # The hook speed steps V0 -> 2 V0 at t = 0 on the undamped JSV pipe (axial). Until the bit's echo returns
    # (2 L / c = 0.8 s) the string top is a dashpot of its impedance Z, so with the line's stiffness k and the
    # block's mass m, u = v(t,0) - 2 V0 obeys m u'' + Z u' + k u = 0, u(0) = -V0, u'(0) = 0 (m = 0: Z u' = -k u).
    k = 2e6
    values = jsv_values(
        60.0, bit_law=0, torsion=False, top_drive_mode=0, bit_omega=2 * math.pi, bit_friction_weight=10e3
    ) | {"section[1].damping": 0.0, "drawworks_stiffness": k, "drawworks_mass": block_mass}
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.get("time_step")
    slave.fmu.setReal([slave.vr["top_velocity_setpoint"]], [2 * V0])
    r = record(slave, 0.75, dt, ("top_velocity", "hook_force"))
    slave.fmu.freeInstance()
    t, z = r["t"], AREA * math.sqrt(E * RHO)
    if block_mass > 0:
        w0, zeta = math.sqrt(k / block_mass), z / (2 * math.sqrt(k * block_mass))
        wd = w0 * math.sqrt(1 - zeta**2)
        u = -V0 * np.exp(-zeta * w0 * t) * (np.cos(wd * t) + zeta * w0 / wd * np.sin(wd * t))
    else:
        u = -V0 * np.exp(-k * t / z)
    error = np.max(np.abs(r["top_velocity"] - 2 * V0 - u)) / V0
    report(f"block {block_mass:g} kg: top velocity within {error:.2e} V0 of the oscillator")
    assert error < 1e-4
    np.testing.assert_allclose(np.diff(r["hook_force"]), z * np.diff(r["top_velocity"]), rtol=1e-9, atol=1e-6)


def paper_torsion_values(well, **extra) -> dict:
    return torsion_start_values(well, speed=6.0) | {"cells": 300, "rock_intrinsic_energy": 57e6} | extra


def test_the_velocity_top_at_the_force_tops_steady_speed_needs_the_same_force(fmu_dir):
    # The paper's well with torsion and its side friction: the force top's steady state drills at some
    # V; the velocity top's steady state at that V must need the same top force and leave the same bit
    # (the initial states, which solve the steady balance; the scheme keeps it only to its order with
    # friction).
    from estimators.well import SideFriction
    from scenario_helpers import paper_well

    well = dataclasses.replace(paper_well(), friction=SideFriction(0.45, 0.28, 0.25))
    outputs = ("hook_force", "top_velocity", "weight_on_bit", "torque_on_bit", "top_torque")
    forced = open_slave(fmu_dir, paper_torsion_values(well, top_force=-855e3))
    f = forced.get(*outputs)
    forced.fmu.freeInstance()
    imposed = open_slave(fmu_dir, paper_torsion_values(well, top_boundary=1, top_velocity_setpoint=f[1]))
    v = imposed.get(*outputs)
    imposed.fmu.freeInstance()
    report(f"force top: {f[0]:.10g} N at {f[1]:.6g} m/s; velocity top: {v[0]:.10g} N")
    assert f[1] > 0 and f[0] == pytest.approx(-855e3, rel=1e-12)
    np.testing.assert_allclose(v, f, rtol=1e-10)


def test_the_velocity_tops_hook_load_is_the_strings_weight_balance(fmu_dir):
    # The paper's inclined well, axial model, no friction: hook force w(0) = W(V) - W_g(L) - W_bha cos
    # theta(L) + V D(L), W(V) = w_f + a zeta eps V / omega, D(L) = sum A rho k L.
    from scenario_helpers import paper_well

    well = paper_well()
    speed = 0.01
    values = well_parameters(well) | {
        "cells": 300,
        "top_boundary": 1,
        "top_velocity_setpoint": speed,
        "rock_intrinsic_energy": 57e6,
        "bit_omega": well.bit.omega,
    }
    slave = open_slave(fmu_dir, values)
    r = record(slave, 0.5, 0.05, ("hook_force", "top_force_applied", "bit_velocity", "weight_on_bit"))
    slave.fmu.freeInstance()
    bit = well.bit
    weight = bit.friction_weight + bit.radius * bit.zeta * 57e6 * speed / bit.omega
    last = well.sections[-1]
    theta = np.interp(well.length, well.survey.md, well.survey.inclination)
    bha = (1 - well.mud_density / last.density) * well.bha.mass * well.gravity * math.cos(theta)
    drag = sum(s.area * s.density * s.damping * s.length for s in well.sections)
    hook = weight - float(well.gravity_load(np.array([well.length]))[0]) - bha + speed * drag
    report(f"hook force {r['hook_force'][-1]:.10g} N, balance {hook:.10g} N")
    np.testing.assert_allclose(r["bit_velocity"], speed, rtol=1e-11)
    np.testing.assert_allclose(r["weight_on_bit"], weight, rtol=1e-11)
    np.testing.assert_allclose(r["hook_force"], hook, rtol=1e-9)
    np.testing.assert_allclose(r["top_force_applied"], r["hook_force"], rtol=0, atol=0)


@pytest.mark.parametrize("limit", ["torque", "power"])
def test_the_top_drive_saturates_at_its_limit(fmu_dir, limit):
    # Linear law with torsion and the force top, the torsional damping ten times the JSV pipe's (the
    # torque on bit falls as the speed rises, which a torque-limited drive does not hold down alone). A
    # motor limit below the setpoint's demand: the speed
    # falls until the string's steady torque, torque on bit + c Omega (c = rho J k_t L), is the limit:
    # T_max, or P_max / Omega; the integral stops (no wind-up), so the speed stays there, below the setpoint.
    set_speed = 6.0
    base = jsv_values(60.0) | {
        "bit_law": 0,
        "top_boundary": 0,
        "top_drive_mode": 0,
        "top_force": 80e3,
        "top_drive_speed": set_speed,
        "top_drive_inertia": 500.0,
        "top_drive_kp": 5e3,
        "top_drive_ki": 5e3,
        "bit_mu_gamma": 0.6,
        "bit_friction_weight": 10e3,
        "section[1].torsional_damping": 10 * DAMPING,
    }
    free = open_slave(fmu_dir, base)
    (demand,) = free.get("top_torque")
    free.fmu.freeInstance()
    extra = (
        {"top_drive_torque_max": 0.97 * demand}
        if limit == "torque"
        else {"top_drive_power_max": 0.97 * demand * set_speed}
    )
    slave = open_slave(fmu_dir, base | extra)
    r = record(slave, 30.0, 0.1, ("top_torque", "top_angular_velocity", "bit_angular_velocity", "torque_on_bit"))
    slave.fmu.freeInstance()
    top, speed = r["top_torque"][-1], r["top_angular_velocity"][-1]
    report(
        f"{limit} limit: demand {demand:.6g} N m at {set_speed} rad/s; settles at {speed:.8g} rad/s, "
        f"top torque {top:.8g} N m"
    )
    assert speed < set_speed - 0.1
    # settled to about 1e-5 after 30 s (the slowest torsional mode decays over seconds)
    np.testing.assert_allclose(r["bit_angular_velocity"][-1], speed, rtol=1e-4)
    np.testing.assert_allclose(r["torque_on_bit"][-1] + RHO * POLAR * 10 * DAMPING * LENGTH * speed, top, rtol=1e-4)
    if limit == "torque":
        np.testing.assert_allclose(top, 0.97 * demand, rtol=1e-4)
    else:
        np.testing.assert_allclose(top * speed, 0.97 * demand * set_speed, rtol=1e-4)


def test_the_bhas_wall_contact_adds_its_coulomb_friction(fmu_dir):
    # A straight well at 30 degrees (no curvature: the wall forces do not depend on the tension), hook and
    # top-drive speeds imposed: the BHA's contact N = (1 - rho_mud/rho) Mb g sin(30 deg) slides at
    # u = (V, r_o Omega) with mu_k, so the hook force grows by mu_k N V/|u| and the top torque by
    # mu_k N r_o (r_o Omega)/|u|; nothing else changes (the steady states the FMU starts from: the scheme
    # keeps them with side friction only to its order).
    theta, mu_k, mass, rpm, mud = math.radians(30.0), 0.28, 20e3, 60.0, 1200.0
    omega = rpm * 2 * math.pi / 60
    values = jsv_values(rpm) | {
        "bit_law": 0,
        "bit_friction_weight": 10e3,
        "gravity": 9.81,
        "mud_density": mud,
        "survey[1].inclination": theta,
        "bha_mass": mass,
        "side_friction_static": 0.45,
        "side_friction_kinetic": mu_k,
        "side_friction_velocity": 0.05,
    }
    outputs = ("hook_force", "top_torque", "weight_on_bit", "torque_on_bit")
    results = []
    for contact in (False, True):
        slave = open_slave(fmu_dir, values | {"bha_wall_contact": contact})
        results.append(dict(zip(outputs, np.array(slave.get(*outputs)), strict=True)))
        slave.fmu.freeInstance()
    normal = (1 - mud / RHO) * mass * 9.81 * math.sin(theta)
    speed = math.hypot(V0, RO * omega)
    off, on = results
    report(
        f"BHA contact {normal:.6g} N: hook force +{on['hook_force'] - off['hook_force']:.8g} N, "
        f"top torque +{on['top_torque'] - off['top_torque']:.8g} N m"
    )
    np.testing.assert_allclose(on["hook_force"] - off["hook_force"], mu_k * normal * V0 / speed, rtol=1e-7)
    np.testing.assert_allclose(on["top_torque"] - off["top_torque"], mu_k * normal * RO * RO * omega / speed, rtol=1e-7)
    np.testing.assert_allclose(on["weight_on_bit"], off["weight_on_bit"], rtol=1e-12)
