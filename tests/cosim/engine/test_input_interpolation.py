"""Input interpolation through the master, on the paper's case (40 s, 1 ms steps).

The sources give their derivatives analytically; the master passes them to the FMU,
which extrapolates its input over each step (tests/fmu_models/drillstring/test_input_derivatives.py has
the FMU's side and the convergence orders). Reference: the scheme driven by the
continuous input (one communication step per internal step, the input of each step its
value at the step's end, ``lookahead_run``), so that the difference is the input error
alone. Figures (printed): the bit force error as a fraction of its standard deviation
and its step-to-step jitter (rms of the second difference of the error), held against
interpolated.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from figures import report

from cosim.run.simulation import simulate
from cosim.scenarios.loader import paper_case
from fmu_harness import lookahead_run, open_slave


@pytest.fixture(scope="module")
def figures(fmu_path, fmu_dir):
    scenario = paper_case()  # one rock: the reference runs the FMU with its start values
    source = scenario.top_force_source()
    reference = lookahead_run(open_slave(fmu_dir), source.value, scenario.duration, outputs=("bit_force",))
    out = {}
    for order in (0, 1, 2):
        result = simulate(scenario, fmu_path, progress=False, input_derivatives=order)
        t, bit = result.signals["t"], result.signals["bit_force"]
        truth = np.interp(t, reference[:, 0], reference[:, 1])
        error = bit - truth
        out[order] = {
            "relative": np.sqrt(np.mean(error**2)) / np.std(truth),
            "max": np.max(np.abs(error)),
            "jitter": np.sqrt(np.mean(np.diff(error, 2) ** 2)),
        }
        report(
            f"input derivatives {order}: bit force error {out[order]['relative']:.3e} of its std "
            f"(max {out[order]['max']:.3g} N), jitter {out[order]['jitter']:.3g} N"
        )
    return scenario, out


def test_derivatives_bring_the_1_ms_error_and_jitter_down(figures):
    scenario, out = figures
    held, first, second = out[0], out[1], out[2]
    # input error u' delta -> u'' delta^2 / 2 (delta <= h): smaller by about omega h / 2 for
    # the default sine, then by omega h / 3 again; a factor 5 of margin for the sampling pattern
    omega_h = 2 * math.pi * scenario.data["input"]["frequency"] * scenario.step
    for key in ("relative", "jitter"):
        assert first[key] < 5 * omega_h / 2 * held[key]
        assert second[key] < 5 * omega_h / 3 * first[key]
