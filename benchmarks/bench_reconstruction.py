"""Benchmark of the bit-state reconstruction on the paper's case: prints figures, asserts nothing.

* one-off cost of ``fit`` (kernels, inverse row, FIR matrix) at 500 cells;
* real-time factor (window length / compute time) of ``reconstruct`` on a 20 s window
  at 1 kHz with the kernels precomputed, for both methods and the noise options;
* latency of a streamed estimate (travel time, plus the causal filter's delay);
* with ``--noise``: Q_ac (43) of the bit force and bit velocity against the FMU for
  SNR 10, 5, 2, 1 (42) on both top signals, mean +- std over 20 seeds, for the
  unfiltered, Butterworth (auto cut-off) and Wiener settings.

Run: python benchmarks/bench_reconstruction.py [--noise]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from cosim.scenarios.loader import load_scenario, paper_rocks
from estimators.metrics import add_noise, quality_ac
from estimators.reconstruction import BitReconstructor
from estimators.reconstruction.filtering import default_cutoff, latency

DT = 1e-3
WINDOW = 20.0
CELLS = 500
REPEATS = 20
SEEDS = 20
SNRS = (10.0, 5.0, 2.0, 1.0)
NOISE_SETTINGS = {"unfiltered": {}, "Butterworth (auto)": {"cutoff": "auto"}, "Wiener": {"smoother": "wiener"}}


def best_time(function, repeats: int = REPEATS) -> float:
    """Shortest wall time of ``repeats`` calls, s."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    well = load_scenario().well
    t = np.arange(round(WINDOW / DT) + 1) * DT
    rng = np.random.default_rng(0)
    force = -855e3 + 15e3 * np.sin(2 * np.pi * t) + rng.normal(0.0, 5e3, t.size)
    velocity = 0.02 + 0.1 * np.sin(2 * np.pi * t) + rng.normal(0.0, 0.05, t.size)
    fit_time = best_time(lambda: BitReconstructor(well, kernel_cells=CELLS).fit(t), repeats=3)
    print(f"paper's case, {CELLS} kernel cells, dt = {DT * 1e3:g} ms, window {WINDOW:g} s")
    print(f"one-off fit (kernels + FIR matrix): {fit_time:.3f} s")
    settings = {
        "backstepping": {},
        "backstepping + Butterworth (auto)": {"cutoff": "auto"},
        "backstepping + Wiener": {"smoother": "wiener"},
        "characteristics": {"method": "characteristics"},
    }
    for label, kwargs in settings.items():
        reconstructor = BitReconstructor(well, kernel_cells=CELLS, **kwargs).fit(t)
        seconds = best_time(lambda r=reconstructor: r.reconstruct(t, force, velocity))
        print(f"{label:36s} reconstruct {seconds * 1e3:7.2f} ms  real-time factor {WINDOW / seconds:8.0f}")
    cutoff = default_cutoff(well)
    print(
        f"latency: travel time {latency(well, None):.3f} s; with the causal Butterworth at {cutoff:.2f} Hz "
        f"{latency(well, cutoff):.3f} s"
    )


def fmu_record() -> dict[str, np.ndarray]:
    """The paper's case simulated by the FMU: 20 s at 1 kHz, sandstone, -855 kN + 15 kN sin(2 pi t)."""
    import fmpy

    from cosim.run.plant import default_fmu, well_parameters

    t = np.arange(round(WINDOW / DT) + 1) * DT
    signal = np.zeros(t.size, dtype=[("time", float), ("top_force", float), ("rock_intrinsic_energy", float)])
    signal["time"], signal["top_force"] = t, -855e3 + 15e3 * np.sin(2 * np.pi * t)
    signal["rock_intrinsic_energy"] = paper_rocks()["sandstone"].intrinsic_energy
    result = fmpy.simulate_fmu(
        str(default_fmu()),
        stop_time=WINDOW,
        output_interval=DT,
        input=signal,
        start_values=well_parameters(load_scenario().well),
        output=["top_velocity", "top_force_applied", "bit_force", "bit_velocity"],
    )
    return {name: result[name] for name in result.dtype.names}


def noise_study() -> None:
    record = fmu_record()
    t, well = record["time"], load_scenario().well
    print(f"\nQ_ac against the FMU, paper's case, {SEEDS} seeds, mean ± std (dB)")
    for label, settings in NOISE_SETTINGS.items():
        reconstructor = BitReconstructor(well, **settings).fit(t)
        for snr in SNRS:
            values = []
            for seed in range(SEEDS):
                rng = np.random.default_rng(seed)
                estimate = reconstructor.reconstruct(
                    t, add_noise(record["top_force_applied"], snr, rng), add_noise(record["top_velocity"], snr, rng)
                )
                window = np.searchsorted(t, estimate.t)
                values.append(
                    [
                        quality_ac(record["bit_force"][window], estimate.bit_force),
                        quality_ac(record["bit_velocity"][window], estimate.bit_velocity),
                    ]
                )
            mean, std = np.mean(values, axis=0), np.std(values, axis=0)
            print(
                f"{label:20s} SNR {snr:4g}: bit force {mean[0]:6.1f} ± {std[0]:.1f}, "
                f"bit velocity {mean[1]:6.1f} ± {std[1]:.1f}"
            )


if __name__ == "__main__":
    main()
    if "--noise" in sys.argv[1:]:
        noise_study()
