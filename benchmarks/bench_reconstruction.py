"""Benchmark of the bit-state reconstruction on the paper's case: prints figures, asserts nothing.

* one-off cost of ``fit`` (kernels, inverse row, FIR matrix) at 500 cells;
* real-time factor (window length / compute time) of ``reconstruct`` on a 20 s window
  at 1 kHz with the kernels precomputed, for both methods and the noise options;
* latency of a streamed estimate (travel time, plus the causal filter's delay).

Run: python benchmarks/bench_reconstruction.py
"""

from __future__ import annotations

import time

import numpy as np

from estimators.filtering import default_cutoff, latency
from estimators.reconstruction import BitReconstructor
from estimators.well import paper_well

DT = 1e-3
WINDOW = 20.0
CELLS = 500
REPEATS = 20


def best_time(function, repeats: int = REPEATS) -> float:
    """Shortest wall time of ``repeats`` calls, s."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    well = paper_well()
    t = np.arange(round(WINDOW / DT) + 1) * DT
    rng = np.random.default_rng(0)
    force = -855e3 + 15e3 * np.sin(2 * np.pi * t) + rng.normal(0.0, 5e3, t.size)
    velocity = 0.02 + 0.1 * np.sin(2 * np.pi * t) + rng.normal(0.0, 0.05, t.size)
    fit_time = best_time(lambda: BitReconstructor(cells=CELLS).fit(well, DT), repeats=3)
    print(f"paper's case, {CELLS} kernel cells, dt = {DT * 1e3:g} ms, window {WINDOW:g} s")
    print(f"one-off fit (kernels + FIR matrix): {fit_time:.3f} s")
    settings = {
        "backstepping": {},
        "backstepping + Butterworth (auto)": {"cutoff": "auto"},
        "backstepping + Wiener": {"smoother": "wiener"},
        "characteristics": {"method": "characteristics"},
    }
    for label, kwargs in settings.items():
        reconstructor = BitReconstructor(cells=CELLS, **kwargs).fit(well, DT)
        seconds = best_time(lambda r=reconstructor: r.reconstruct(t, force, velocity))
        print(f"{label:36s} reconstruct {seconds * 1e3:7.2f} ms  real-time factor {WINDOW / seconds:8.0f}")
    cutoff = default_cutoff(well)
    print(f"latency: travel time {latency(well, None):.3f} s; with the causal Butterworth at {cutoff:.2f} Hz "
          f"{latency(well, cutoff):.3f} s")


if __name__ == "__main__":
    main()
