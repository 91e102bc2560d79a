"""Reconstruction against a simulated drilling string: noise-free accuracy, noise, grid refinement.

The "truth" comes from a small exact-characteristics simulator of the full model
(3)-(9) written here (independent of the estimators' code): CFL = 1 in every
section, so transport is exact and the only discretisation is the trapezoid rule
for the damping and the BHA ODE. CFL = 1 everywhere needs each section's travel
time to be a whole number of steps, so the wells are snapped to the grid (the
paper's collars become 249.47 m instead of 250 m, and the estimators are given the
same snapped well). The FMU comparison lives in test_reconstruction_fmu.py.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from figures import report

from cosim.scenarios.loader import paper_rocks
from estimators.metrics import quality, quality_ac
from estimators.reconstruction import BitReconstructor, reconstruct_bit
from estimators.well import Well
from fmu_harness import three_section_well
from scenario_helpers import paper_well

DT = 1e-3
DURATION = 20.0
SANDSTONE = paper_rocks()["sandstone"].intrinsic_energy


def snap_well(well: Well, step: float) -> Well:
    """The well with each section's length rounded to a whole number of c*step (>= 1)."""
    sections = tuple(
        dataclasses.replace(s, length=max(1, round(s.travel_time / step)) * s.wave_speed * step) for s in well.sections
    )
    return dataclasses.replace(well, sections=sections)


def simulate(well: Well, intrinsic_energy: float, t: np.ndarray, top_force: np.ndarray) -> dict[str, np.ndarray]:
    """Top velocity, bit force w(t,L) and bit velocity of ``well`` (snapped to the step of t) from rest.

    Nodes x_j at c dt spacing in each section; each step moves R+ one node down and
    R- one node up with the trapezoid rule for -k v along the characteristic;
    junctions, the imposed top force and the BHA balance (7)-(8) (trapezoid in
    time) close the nodes. Starts from the steady state of top_force[0].
    """
    h = t[1] - t[0]
    counts = [round(s.travel_time / h) for s in well.sections]
    seg = np.repeat(np.arange(len(counts)), counts)
    z = np.array([well.sections[i].impedance for i in seg])
    k = np.array([well.sections[i].damping for i in seg])
    x = np.concatenate([[0.0], np.cumsum([well.sections[i].wave_speed * h for i in seg])])
    kc = well.bit.cutting_coefficient(intrinsic_energy)
    mb = well.bha.mass
    load = float(well.gravity_load(well.length)[0]) + well.bha_weight() - well.bit.friction_weight
    vs = well.steady_velocity(float(top_force[0]), intrinsic_energy)
    v = np.full(x.size, vs)
    w = float(top_force[0]) - vs * well.damping_load_per_velocity(x)  # w~ = w - W_g
    out = {name: np.empty(t.size) for name in ("top_velocity", "bit_force", "bit_velocity")}
    za, zb, ka, kb = z[:-1], z[1:], k[:-1], k[1:]
    for n in range(t.size):
        if n > 0:
            p = v[:-1] + w[:-1] / z - 0.5 * k * h * v[:-1]  # arriving from above, per node 1..M
            q = v[1:] - w[1:] / z - 0.5 * k * h * v[1:]  # arriving from below, per node 0..M-1
            v_new = np.empty_like(v)
            v_new[1:-1] = (za * p[:-1] + zb * q[1:]) / (za + zb + 0.5 * h * (za * ka + zb * kb))
            v_new[0] = (q[0] + top_force[n] / z[0]) / (1.0 + 0.5 * k[0] * h)
            f_old = load - kc * v[-1] + w[-1]
            v_new[-1] = (mb / h * v[-1] + 0.5 * (load + z[-1] * p[-1] + f_old)) / (
                mb / h + 0.5 * kc + 0.5 * z[-1] * (1.0 + 0.5 * k[-1] * h)
            )
            w_new = np.empty_like(w)
            w_new[1:] = z * (p - (1.0 + 0.5 * k * h) * v_new[1:])
            w_new[0] = top_force[n]
            v, w = v_new, w_new
        out["top_velocity"][n] = v[0]
        out["bit_velocity"][n] = v[-1]
        out["bit_force"][n] = w[-1] + float(well.gravity_load(well.length)[0])
    return out


def drilling_input(well: Well, t: np.ndarray) -> np.ndarray:
    """Top force (N): the paper's -855 kN + 15 kN sin(2 pi 1.0 t) for its well; for another well
    the same sinusoid about the mean that drills sandstone at the paper's rate (0.02 m/s)."""
    mean = -855e3 if well == paper_well() else well.steady_top_force(0.02, SANDSTONE)
    return mean + 15e3 * np.sin(2.0 * math.pi * 1.0 * t)


@pytest.fixture(scope="module", params=["paper", "three sections"])
def case(request: pytest.FixtureRequest) -> dict:
    base = paper_well() if request.param == "paper" else three_section_well()
    well = snap_well(base, DT)
    t = np.arange(round(DURATION / DT) + 1) * DT
    force = drilling_input(base, t)
    return {"name": request.param, "well": well, "t": t, "top_force": force, **simulate(well, SANDSTONE, t, force)}


def scores(truth: dict, estimate) -> dict[str, tuple[float, float]]:
    """(Q, Q_ac) in dB of the bit force and bit velocity on the estimate's window."""
    window = np.searchsorted(truth["t"], estimate.t)
    result = {}
    for name in ("bit_force", "bit_velocity"):
        y0, y = truth[name][window], getattr(estimate, name)
        result[name] = (quality(y0, y), quality_ac(y0, y))
    return result


def describe(label: str, result: dict[str, tuple[float, float]]) -> str:
    return f"{label}: " + ", ".join(f"{k} Q = {q:.1f} dB, Q_ac = {qa:.1f} dB" for k, (q, qa) in result.items())


@pytest.mark.parametrize("method", ["backstepping", "characteristics"])
def test_noise_free_quality(case: dict, method: str) -> None:
    """Unfiltered, both methods, Q_ac >= 100 dB (the simulator is exact up to its trapezoid damping)."""
    estimate = reconstruct_bit(
        case["well"], case["t"], case["top_force"], case["top_velocity"], method=method, smoother=None
    )
    result = scores(case, estimate)
    report("\n" + describe(f"numpy simulator, {case['name']}, {method}", result))
    assert all(qa >= 100.0 for _, qa in result.values())


def test_kernel_grid_refinement_improves_quality(case: dict) -> None:
    """Q_ac grows with the kernel grid until it meets the accuracy of the time-grid quadrature."""
    grids = (4, 8, 16, 32, 64, 128)
    values = []
    for cells in grids:
        estimate = (
            BitReconstructor(case["well"], kernel_cells=cells, smoother=None)
            .fit(case["t"])
            .reconstruct(case["t"], case["top_force"], case["top_velocity"])
        )
        values.append([qa for _, qa in scores(case, estimate).values()])
    values = np.array(values)
    report(f"\n{case['name']}: cells {grids}")
    report(f"  Q_ac bit force {values[:, 0].round(1)} dB, bit velocity {values[:, 1].round(1)} dB")
    assert np.all(np.diff(values, axis=0) > 0.0)
    assert np.all(values[-1] - values[0] > 20.0)


def test_the_default_smoother_passes_a_clean_record(case: dict) -> None:
    """Noise-free records of this independent simulator: the default (Wiener) reconstruction finds no noise
    floor in the top signals and returns the unsmoothed estimate, sample for sample (the smoother used to
    cost such records ~80 dB: 30 / 46 dB against 118 / 129 dB, and drooped their last 0.1 s)."""
    args = (case["well"], case["t"], case["top_force"], case["top_velocity"])
    smoothed, plain = reconstruct_bit(*args), reconstruct_bit(*args, smoother=None)
    np.testing.assert_array_equal(smoothed.bit_force, plain.bit_force)
    np.testing.assert_array_equal(smoothed.bit_velocity, plain.bit_velocity)
