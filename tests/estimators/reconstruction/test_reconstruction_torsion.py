"""Torsional reconstruction and reconstruction with side friction (paper section 7) against the FMU.

Truth: the FMU's bit outputs. With friction the reference is the second-order Richardson record
(4 y(2n) - y(n)) / 3 of two grids (top and bit signals: cosim.studies.coulomb.richardson_record), the
grid-converged check the reconstruction cannot fake; the FMU's own bit torque is checked beside it. The
drive: the paper's top force (mean and a 4 kN sinusoid at 1 Hz) and the top drive's setpoint at 10 rad/s.
"""

from __future__ import annotations

import dataclasses

import fmpy
import numpy as np
import pytest
from figures import report
from repo_paths import ROOT

from cosim.studies.coulomb import richardson_record
from estimators.reconstruction import BitReconstructor, reconstruct_bit
from estimators.reconstruction.quality import reconstruction_quality
from estimators.well import SideFriction
from fmu_harness import torsion_start_values
from scenario_helpers import paper_well

DT = 1e-3
SANDSTONE = 57e6
PAPER_FRICTION = SideFriction(0.45, 0.28, 0.25)
OUTPUTS = (
    "top_velocity",
    "top_force_applied",
    "top_torque",
    "top_angular_velocity",
    "bit_force",
    "bit_velocity",
    "bit_torque",
    "bit_angular_velocity",
)
NAMES = ("force", "velocity", "torque", "angular_velocity")


def simulate(fmu_path, well, cells: int, duration: float, speed: float = 10.0) -> dict:
    """The FMU's record of ``well`` with torsion (rows every DT), by name; top_force is the applied one."""
    t = np.arange(round(duration / DT) + 1) * DT
    signal = np.zeros(
        t.size,
        dtype=[("time", float), ("top_force", float), ("rock_intrinsic_energy", float), ("top_drive_speed", float)],
    )
    signal["time"], signal["rock_intrinsic_energy"] = t, SANDSTONE
    signal["top_force"] = -855e3 + 4e3 * np.sin(2 * np.pi * t)
    signal["top_drive_speed"] = speed
    result = fmpy.simulate_fmu(
        str(fmu_path),
        stop_time=duration,
        output_interval=DT,
        input=signal,
        start_values=torsion_start_values(well, speed=speed) | {"cells": cells},
        output=list(OUTPUTS),
    )
    record = {name: result[name] for name in OUTPUTS}
    return record | {"t": result["time"], "top_force": record["top_force_applied"]}


#: The four top signals a torsional reconstruction takes, in its order.
TOP_SIGNALS = ("top_force", "top_velocity", "top_torque", "top_angular_velocity")


def estimate(well, record: dict, method: str = "characteristics"):
    return reconstruct_bit(
        well,
        record["t"],
        record["top_force"],
        record["top_velocity"],
        method=method,
        smoother=None,
        top_torque=record["top_torque"],
        top_angular_velocity=record["top_angular_velocity"],
    )


def scores(result, truth: dict) -> dict[str, float]:
    return reconstruction_quality(result, truth["t"], *(truth[f"bit_{n}"] for n in NAMES))


def describe(label: str, q: dict[str, float]) -> str:
    return f"{label}: " + ", ".join(f"{n} Q {q[f'q_{n}']:.1f} / Q_ac {q[f'q_ac_{n}']:.1f} dB" for n in NAMES)


@pytest.fixture(scope="module")
def frictionless(fmu_path) -> dict:
    return simulate(fmu_path, paper_well(), 500, 6.0)


@pytest.mark.parametrize("method", ["backstepping", "characteristics"])
def test_torsion_without_friction_reaches_25_db(frictionless: dict, method: str) -> None:
    """Noise-free, no friction: Q_ac >= 25 dB on the four bit signals (the FMU's own accuracy at 500 cells
    is about 35-40 dB, test_reconstruction_fmu)."""
    q = scores(estimate(paper_well(), frictionless, method), frictionless)
    report("\n" + describe(f"torsion, no friction, {method}", q))
    assert all(q[f"q_ac_{n}"] >= 25.0 for n in NAMES)


def test_the_two_methods_agree_on_the_torsion(frictionless: dict) -> None:
    first, second = (estimate(paper_well(), frictionless, m) for m in ("backstepping", "characteristics"))
    for name in ("bit_torque", "bit_angular_velocity"):
        a, b = getattr(first, name), getattr(second, name)
        difference = np.max(np.abs(a - b)) / np.std(a)
        report(f"{name}: methods differ by {difference:.2e} of its std")
        assert difference < 1e-3


@pytest.mark.parametrize("method", ["backstepping", "characteristics"])
def test_a_top_disturbance_reaches_the_torsional_estimate_within_the_torsional_travel_time(method: str) -> None:
    """An impulse on the top angular velocity at sample k changes the bit estimate on exactly the samples
    k -+ T_t / dt (the direct waves, T_t = sum L_i / sqrt(G_i / rho_i) = 0.639 s) and nowhere beyond them
    (plus the fractional delays' stencils); the axial estimate does not move."""
    well = paper_well()
    travel = sum(s.length / np.sqrt(s.shear_modulus / s.density) for s in well.sections)
    n, k = 4001, 2000
    t = np.arange(n) * DT
    zeros, omega = np.zeros(n), np.zeros(n)
    omega[k] = 1.0
    base = dict(method=method, smoother=None, top_torque=zeros)
    moved = reconstruct_bit(well, t, zeros, zeros, top_angular_velocity=omega, **base)
    response = np.abs(moved.bit_angular_velocity) + np.abs(moved.bit_torque) / well.sections[0].torsional_impedance
    lags = np.round(moved.t / DT).astype(int) - k
    reached = lags[response > 1e-12]
    stencil = 2 * len(well.sections)
    report(
        f"{method}: the impulse reaches lags {reached.min()} .. {reached.max()} samples, T_t / dt = {travel / DT:.1f}"
    )
    assert travel / DT - stencil <= -reached.min() <= travel / DT + stencil
    assert travel / DT - stencil <= reached.max() <= travel / DT + stencil
    # the direct waves carry most of the response, at the travel time
    assert np.max(response[np.abs(np.abs(lags) - travel / DT) <= stencil]) > 0.1
    assert not np.any(moved.bit_velocity) and not np.any(moved.bit_force - moved.bit_force[0])


def test_torsion_needs_both_top_signals_and_the_wells_torsion_fields() -> None:
    well = paper_well()
    t = np.arange(2000) * DT
    reconstructor = BitReconstructor(well, torsion=True, smoother=None).fit(t)
    with pytest.raises(ValueError, match="top_torque = None"):
        reconstructor.reconstruct(t, np.zeros(t.size), np.zeros(t.size), top_angular_velocity=np.zeros(t.size))
    bare = dataclasses.replace(
        well, sections=tuple(dataclasses.replace(s, outer_radius=None, polar_moment=None) for s in well.sections)
    )
    with pytest.raises(ValueError, match="outer_radius"):
        BitReconstructor(bare, torsion=True).fit(t)


def test_backstepping_refuses_a_well_with_side_friction() -> None:
    well = dataclasses.replace(paper_well(), friction=PAPER_FRICTION)
    t = np.arange(2) * DT
    with pytest.raises(ValueError, match="allowed 'characteristics'"):
        BitReconstructor(well).fit(t)
    assert BitReconstructor(well, friction=False).fit(t).friction_ is False


def friction_case(fmu_path, duration: float, cells: int = 1000) -> None:
    """Friction on, fully sliding: Q_ac >= 25 dB on the valid samples of the reconstruction of the Richardson
    record (every signal, top and bit, of ``cells`` and twice that), valid fraction >= 90 %; against the FMU's
    own bit torque, the string's at x = L, the mean error under 0.1 % of its mean at both grids (when that
    output carried the bit node's half cell of wall friction, the error was that, first order: -130 N m at
    1000 cells, -64 at 2000)."""
    well = dataclasses.replace(paper_well(), friction=PAPER_FRICTION)
    coarse, fine = (simulate(fmu_path, well, c, duration) for c in (cells, 2 * cells))
    reference = richardson_record(coarse, fine, (*OUTPUTS, "top_force")) | {"t": fine["t"]}
    result = estimate(well, reference)
    q = scores(result, reference)
    report(
        "\n"
        + describe(f"friction, {duration:g} s, Richardson {cells}/{2 * cells} cells", q)
        + f"; valid {result.valid_fraction:.1%}"
    )
    offsets = []
    for record in (coarse, fine):
        reconstructed = estimate(well, record)
        window = np.isin(record["t"], reconstructed.t)
        offsets.append(float(np.mean(reconstructed.bit_torque - record["bit_torque"][window])))
    report(
        f"mean bit torque error against the FMU itself: {offsets[0]:.1f} N m at {cells} cells, "
        f"{offsets[1]:.1f} at {2 * cells}"
    )
    assert max(abs(o) for o in offsets) <= 1e-3 * np.mean(fine["bit_torque"])
    assert result.valid_fraction >= 0.9
    assert all(q[f"q_ac_{n}"] >= 25.0 for n in NAMES)


def test_friction_sliding_string_reaches_25_db_reduced(fmu_path) -> None:
    friction_case(fmu_path, 8.0)


@pytest.mark.slow
def test_friction_sliding_string_reaches_25_db(fmu_path) -> None:
    friction_case(fmu_path, 30.0)


def test_the_streaming_block_reconstructs_the_rotation_in_the_main_job(tmp_path) -> None:
    """A torsion scenario without friction (the stick-slip one's well, 12 rad/s, no [friction], 1 ms) with
    [estimators.streaming]: the block streams the four bit signals, and the summary's severity of the streamed
    bit angular velocity is the true one's within 5 % (a steady string, severity about 0.15)."""

    from cosim.run.simulation import simulate
    from cosim.scenarios.loader import load_scenario

    text = (ROOT / "cosim" / "scenarios" / "stick_slip.toml").read_text()
    head, _, rest = text.partition("[friction]")
    text = head + rest[rest.index("[simulation]") :]
    text = (
        text.replace("duration = 110.0", "duration = 34.0")
        .replace("step = 1.0e-2", "step = 1.0e-3")
        .replace("values = [4.0, 20.0]", "values = [12.0, 20.0]")
        + "\n[estimators.streaming]\n"
    )
    path = tmp_path / "s.toml"
    path.write_text(text)
    result = simulate(load_scenario(path))
    figures = result.summary()
    report({k: v[0] for k, v in figures.items() if k.startswith("bit_") and k.endswith("_q_ac")})
    assert result.latency == pytest.approx(figures["reconstruction_latency"][0])
    assert figures["bit_angular_velocity_q_ac"][0] > 25.0 and figures["bit_velocity_q_ac"][0] > 25.0
    true, streamed = figures["stick_slip_severity"][0], figures["streamed_stick_slip_severity"][0]
    report(f"severity: true {true:.4f}, streamed {streamed:.4f}")
    assert 0.05 < true < 0.5 and abs(streamed / true - 1.0) < 0.05


def test_the_wiener_smoother_carries_the_torsional_noise_too(frictionless: dict) -> None:
    """The Wiener smoother on the torsion (its noise carried to the bit by the torsional waves' transfer
    matrix): a noise-free record passes unchanged, and at SNR 5 on the four top signals (3 seeds) its error is
    below the unsmoothed estimate's, as a Wiener filter's must be when its noise model holds (figures printed:
    the torsional noise study is issue 11's item 6)."""
    from estimators.metrics import add_noise

    well = paper_well()
    # fitted once per smoother: a fit holds what does not depend on the measurements, for any record of its step
    reconstructors = {
        smoother: BitReconstructor(well, smoother=smoother, torsion=True).fit(frictionless["t"])
        for smoother in ("wiener", None)
    }
    clean = [estimate_with(reconstructors[smoother], frictionless) for smoother in ("wiener", None)]
    for name in ("bit_torque", "bit_angular_velocity"):
        np.testing.assert_array_equal(getattr(clean[0], name), getattr(clean[1], name))
    figures = {smoother: [] for smoother in ("wiener", None)}
    for seed in range(3):
        noisy = frictionless | {n: add_noise(frictionless[n], 5.0, (seed, k)) for k, n in enumerate(TOP_SIGNALS)}
        for smoother in figures:
            q = scores(estimate_with(reconstructors[smoother], noisy), frictionless)
            figures[smoother].append([q["q_ac_torque"], q["q_ac_angular_velocity"]])
    wiener, plain = (np.mean(figures[s], axis=0) for s in ("wiener", None))
    report(
        f"\nSNR 5, Q_ac of bit torque / angular velocity: Wiener {wiener[0]:.1f} / {wiener[1]:.1f} dB, "
        f"unsmoothed {plain[0]:.1f} / {plain[1]:.1f} dB"
    )
    assert np.all(np.array(figures["wiener"]) > np.array(figures[None]))


def estimate_with(reconstructor: BitReconstructor, record: dict):
    """The four bit signals ``reconstructor`` (fitted, with torsion) estimates from the record's four top ones."""
    return reconstructor.reconstruct(record["t"], *(record[n] for n in TOP_SIGNALS))
