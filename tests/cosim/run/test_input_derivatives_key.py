"""``[simulation] input_derivatives``: true (the default) gives the plant its inputs' slopes over each step (FMI 2
input interpolation), false holds each input over the step, as an FMI master without input derivatives does."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.run.simulation import build_master, simulate
from scenario_helpers import small_scenario

HELD = {"simulation.input_derivatives": False}


@pytest.mark.parametrize("overrides, interpolates", [({}, True), (HELD, False)], ids=["default", "held"])
def test_the_key_sets_whether_the_plant_interpolates_its_inputs(overrides, interpolates, fmu_path):
    master, _, _ = build_master(small_scenario(0.1, 50, overrides), fmu_path)
    assert master.blocks["drillstring"].interpolates_inputs is interpolates


def test_an_explicit_order_overrides_the_key(fmu_path):
    master, _, _ = build_master(small_scenario(0.1, 50, HELD), fmu_path, input_derivatives=1)
    assert master.blocks["drillstring"].interpolates_inputs


def test_the_held_run_is_the_run_of_input_derivatives_0_and_differs_from_the_default(fmu_path):
    held = simulate(small_scenario(1.0, 50, HELD), fmu_path).signals
    reference = simulate(small_scenario(1.0, 50), fmu_path, input_derivatives=0).signals
    interpolated = simulate(small_scenario(1.0, 50), fmu_path).signals
    for name in ("top_force", "top_velocity", "bit_force", "bit_velocity"):
        assert np.array_equal(held[name], reference[name]), name
        assert not np.array_equal(held[name][1:], interpolated[name][1:]), name  # the sine has slopes
