"""FMI 3.0 FMUs in the master (fmpy's FMU3Slave): the same block interface, pooling, fast
path and error reporting as FMI 2.0; the project's FMI 3 FMU gives the FMI 2 run (held
inputs: FMI 3.0 co-simulation has no input derivatives) to round-off. Error reporting:
tests/cosim/engine/test_fmu_block.py, for both versions."""

from __future__ import annotations

import numpy as np
import pytest
from figures import report

from cosim.engine.fmu_block import FMUBlock, FmuImage
from cosim.run.plant import default_fmu
from cosim.run.simulation import FMU_OUTPUTS, simulate
from scenario_helpers import small_scenario

CHANGE = {"rock.changes": [{"time": 0.6, "intrinsic_energy": 175e6}]}  # a second input, stepped


@pytest.fixture(scope="module")
def fmu3_image():
    image = FmuImage(default_fmu(fmi_version=3))
    yield image
    image.close()


def test_fmi3_image_reads_its_version_and_holds_inputs(fmu3_image):
    assert fmu3_image.fmi_version == 3
    assert not fmu3_image.can_interpolate_inputs
    block = FMUBlock("plant", fmu3_image, inputs=["top_force"], outputs=["bit_force"])
    assert not block.interpolates_inputs
    assert [p.unit for p in block.inputs + block.outputs] == ["N", "N"]
    with pytest.raises(ValueError, match="FMI 3.0 co-simulation has no input derivatives"):
        FMUBlock("plant", fmu3_image, inputs=["top_force"], input_derivatives=1)


def test_simulate_with_the_fmi3_fmu_matches_fmi2_to_round_off(fmu_path, fmu3_image):
    scenario = small_scenario(duration=1.2, cells=200, overrides=CHANGE)
    fmi2 = simulate(scenario, fmu_path, input_derivatives=0)
    fmi3 = simulate(scenario, fmu3_image)
    np.testing.assert_array_equal(fmi3.signals["t"], fmi2.signals["t"])
    worst = 0.0
    for name in FMU_OUTPUTS:
        a, b = fmi3.signals[name], fmi2.signals[name]
        worst = max(worst, float(np.max(np.abs(a - b)) / np.max(np.abs(b))))
    report(f"FMI 3 against FMI 2 (held inputs): max relative difference {worst:.3g}")
    assert worst <= 1e-12
    for name in ("top_force", "top_velocity"):
        np.testing.assert_allclose(fmi3.sampled[name], fmi2.sampled[name], rtol=1e-12)


def test_fmi3_instances_are_reused_and_give_the_same_run(fmu3_image):
    scenario = small_scenario(duration=0.3, cells=50)
    created = fmu3_image._created
    first = simulate(scenario, fmu3_image)
    second = simulate(scenario, fmu3_image)
    assert fmu3_image._created <= created + 1
    for name in FMU_OUTPUTS:
        np.testing.assert_array_equal(first.signals[name], second.signals[name])
