"""Reconstruction against the DrillString FMU: noise-free and noisy top measurements.

The FMU is an independent simulator (first-order upwind where CFL < 1, output
interpolated between its internal steps, top force held over each 1 ms
communication step), so its bit outputs are the truth up to its own accuracy,
about 35-40 dB Q_ac here whatever the reconstruction's resolution. The measured
top force is ``top_force_applied`` (the held value the FMU actually used).
"""

from __future__ import annotations

import fmpy
import numpy as np
import pytest
from figures import report
from test_reconstruction_simulated import DT, DURATION, SANDSTONE, describe, drilling_input, scores

from cosim.run.plant import well_parameters
from estimators.metrics import add_noise
from estimators.reconstruction import BitReconstructor, reconstruct_bit
from fmu_harness import three_section_well
from scenario_helpers import paper_well

SEEDS = 20
SNR = 5.0


@pytest.fixture(scope="module", params=["paper", "three sections"])
def fmu_case(request: pytest.FixtureRequest, fmu_path) -> dict:
    well = paper_well() if request.param == "paper" else three_section_well()
    t = np.arange(round(DURATION / DT) + 1) * DT
    signal = np.zeros(t.size, dtype=[("time", float), ("top_force", float), ("rock_intrinsic_energy", float)])
    signal["time"], signal["top_force"], signal["rock_intrinsic_energy"] = t, drilling_input(well, t), SANDSTONE
    result = fmpy.simulate_fmu(
        str(fmu_path),
        stop_time=DURATION,
        output_interval=DT,
        input=signal,
        start_values=well_parameters(well),
        output=["top_velocity", "top_force_applied", "bit_force", "bit_velocity"],
    )
    return {
        "name": request.param,
        "well": well,
        "t": result["time"],
        "top_force": result["top_force_applied"],
        **{name: result[name] for name in ("top_velocity", "bit_force", "bit_velocity")},
    }


@pytest.mark.parametrize("method", ["backstepping", "characteristics"])
def test_fmu_noise_free_quality(fmu_case: dict, method: str) -> None:
    """Unfiltered, Q_ac >= 25 dB on bit force and bit velocity."""
    case = fmu_case
    estimate = reconstruct_bit(
        case["well"], case["t"], case["top_force"], case["top_velocity"], method=method, smoother=None
    )
    result = scores(case, estimate)
    report("\n" + describe(f"FMU, {case['name']}, {method}", result))
    assert all(qa >= 25.0 for _, qa in result.values())


def test_fmu_methods_agree(fmu_case: dict) -> None:
    """On the FMU's record the two methods differ by < 1e-4 of the bit signals' standard deviation."""
    case = fmu_case
    first, second = (
        reconstruct_bit(case["well"], case["t"], case["top_force"], case["top_velocity"], method=m, smoother=None)
        for m in ("backstepping", "characteristics")
    )
    for name in ("bit_force", "bit_velocity"):
        a, b = getattr(first, name), getattr(second, name)
        difference = np.max(np.abs(a - b)) / np.std(a)
        report(f"\nFMU, {case['name']}: max |backstepping - characteristics| {name} = {difference:.1e} std")
        assert difference < 1e-4


@pytest.mark.parametrize(
    "settings", [{"cutoff": "auto"}, {"smoother": "wiener"}], ids=["butterworth auto cut-off", "wiener"]
)
def test_fmu_noisy_quality(fmu_case: dict, settings: dict) -> None:
    """SNR 5 on both top signals, 20 seeds: mean Q_ac >= 10 dB (the paper's line) on both bit signals."""
    case = fmu_case
    reconstructor = BitReconstructor(case["well"], **settings).fit(case["t"])
    values = []
    for seed in range(SEEDS):
        rng = np.random.default_rng(seed)
        force = add_noise(case["top_force"], SNR, rng)
        velocity = add_noise(case["top_velocity"], SNR, rng)
        values.append([qa for _, qa in scores(case, reconstructor.reconstruct(case["t"], force, velocity)).values()])
    values = np.array(values)
    mean, std = values.mean(axis=0), values.std(axis=0)
    report(
        f"\nFMU, {case['name']}, {settings}, SNR {SNR:g}, {SEEDS} seeds: Q_ac "
        f"bit force {mean[0]:.1f} ± {std[0]:.1f} dB, bit velocity {mean[1]:.1f} ± {std[1]:.1f} dB"
    )
    assert np.all(mean >= 10.0)
