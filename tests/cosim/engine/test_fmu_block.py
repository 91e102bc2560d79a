"""The DrillString FMU through the master: against fmpy's simulate_fmu, instance reuse, cleanup."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from cosim.engine.block import Port
from cosim.engine.fmu_block import FMUBlock, FmuImage, fmu_image
from cosim.engine.master import Master, UnconnectedInputWarning, connect
from cosim.engine.recorder import Recorder
from cosim.engine.sources import Constant, Sine
from cosim.run.plant import default_fmu, fmu_start_values
from cosim.run.simulation import FMU_OUTPUTS, build_master, simulate
from cosim.scenarios.loader import parse_scenario
from scenario_helpers import small_scenario


def test_master_with_held_inputs_matches_simulate_fmu(fmu_path):
    scenario = small_scenario(duration=1.5, cells=100)
    ours = simulate(scenario, fmu_path, input_derivatives=0)
    t = ours.signals["t"]
    source = scenario.top_force_source()
    table = np.rec.fromarrays([t, source.values(t)], names=["time", "top_force"])
    start = fmu_start_values(
        scenario.well, cells=scenario.cells, top_force=source.steady_level, intrinsic_energy=scenario.intrinsic_energy
    )
    theirs = simulate_fmu(
        str(fmu_path),
        fmi_type="CoSimulation",
        start_time=0.0,
        stop_time=scenario.duration,
        output_interval=scenario.step,
        start_values=start,
        input=table,
        output=list(FMU_OUTPUTS.values()),
    )
    assert len(theirs) == len(t)
    np.testing.assert_allclose(theirs["time"], t, rtol=0, atol=1e-12)
    for name, out in FMU_OUTPUTS.items():
        scale = max(1.0, float(np.max(np.abs(theirs[out]))))
        np.testing.assert_allclose(ours.signals[name], theirs[out], rtol=1e-9, atol=1e-9 * scale, err_msg=name)


def test_reused_instance_gives_the_same_run(fmu_path):
    image = FmuImage(fmu_path)
    try:
        scenario = small_scenario(duration=0.5, cells=50)
        first = simulate(scenario, image)
        second = simulate(scenario, image)
        assert image._created == 1
        for name in FMU_OUTPUTS:
            np.testing.assert_array_equal(first.signals[name], second.signals[name])
    finally:
        image.close()


def test_close_frees_and_removes_the_extracted_folder(fmu_path):
    image = FmuImage(fmu_path)
    simulate(small_scenario(duration=0.1, cells=50), image)
    folder = Path(image.unzipdir)
    assert folder.is_dir()
    image.close()
    assert not folder.exists()


def test_unknown_start_value_is_named(fmu_path):
    with pytest.raises(ValueError, match="no variable 'nope'"):
        FMUBlock("plant", fmu_path, outputs=["bit_velocity"], start_values={"nope": 1.0})


def test_outputs_are_not_inputs(fmu_path):
    with pytest.raises(ValueError, match="causality output, allowed input"):
        FMUBlock("plant", fmu_path, inputs=["bit_velocity"])


def test_ports_carry_the_fmu_units(fmu_path):
    block = FMUBlock("plant", fmu_path, inputs=["top_force"], outputs=["bit_velocity", "depth_of_cut"])
    assert [p.unit for p in block.inputs + block.outputs] == ["N", "m/s", "m/rad"]


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_an_fmu_error_stops_the_run_and_discards_the_instance(fmi_version):
    image = FmuImage(default_fmu(fmi_version=fmi_version))
    try:
        scenario = small_scenario(
            duration=0.2, cells=50, overrides={"rock.changes": [{"time": 0.1, "intrinsic_energy": 1e6}]}
        )
        master, _, _ = build_master(scenario, image)
        master.blocks["rock"].value = lambda t: -1.0  # out of the range the FMU accepts
        with pytest.raises(RuntimeError, match=r"'drillstring': status 3 in the step from t = 0.0 s: .*energy = -1"):
            master.run(scenario.duration)
        assert image._idle == []
        assert simulate(scenario, image).signals["t"][-1] == pytest.approx(0.2)
    finally:
        image.close()


def test_one_image_per_fmu_file_and_process(fmu_path):
    assert fmu_image(fmu_path) is fmu_image(str(fmu_path))


def test_measurements_are_noise_free_without_sensors(fmu_path):
    data = small_scenario(duration=1.0, cells=50).data
    quiet = parse_scenario({k: v for k, v in data.items() if k != "sensors"})
    clean = simulate(quiet, fmu_path).measurements()
    noisy = simulate(parse_scenario(data), fmu_path).measurements()
    assert list(clean) == ["t", "top_force", "top_velocity", "bit_force", "bit_velocity"]
    for name in ("top_force", "top_velocity"):
        noise = noisy[name] - clean[name]
        assert np.var(clean[name]) / np.var(noise) == pytest.approx(5.0, rel=0.15)  # 1001 samples
    np.testing.assert_array_equal(noisy["bit_velocity"], clean["bit_velocity"])


@pytest.mark.parametrize(("delay", "lag"), [(True, 1), (False, 0)])
def test_delay_chooses_between_held_and_gauss_seidel_inputs(fmu_path, delay, lag):
    source = Sine("top", -855e3, 4e3, 1.0, unit="N")
    plant = FMUBlock(
        "plant",
        fmu_path,
        inputs=["top_force"],
        outputs=["top_force_applied"],
        delay=delay,
        start_values={"cells": 50},
        input_derivatives=0,
    )
    rec = Recorder("rec", [Port("applied", "N")])
    Master(
        [source, plant, rec],
        connect(("top.value", "plant.top_force"), ("plant.top_force_applied", "rec.applied")),
        step=1e-3,
    ).run(0.5)
    d = rec.data()
    # the force applied during the step that ends at t_n is the source's value at t_(n - lag)
    np.testing.assert_allclose(d["applied"][1:], source.values(d["t"][1 - lag : len(d["t"]) - lag]), rtol=1e-12)


def test_sources_derivatives_reach_the_fmu_by_default(fmu_path):
    source = Sine("top", -855e3, 4e3, 1.0, unit="N")
    plant = FMUBlock("plant", fmu_path, inputs=["top_force"], outputs=["top_force_applied"], start_values={"cells": 50})
    assert plant.interpolates_inputs
    rec = Recorder("rec", [Port("applied", "N")])
    h = 1e-3
    Master(
        [source, plant, rec],
        connect(("top.value", "plant.top_force"), ("plant.top_force_applied", "rec.applied")),
        step=h,
    ).run(0.5)
    d = rec.data()
    # the force applied at t_n is the source's value and slope at t_(n-1) carried to t_n
    t = d["t"][:-1]
    expected = source.values(t) + h * np.array([source.derivatives(x)[0] for x in t])
    np.testing.assert_allclose(d["applied"][1:], expected, rtol=1e-15)


def test_input_derivatives_are_refused_where_they_cannot_apply(fmu_path):
    with pytest.raises(ValueError, match="input_derivatives = 1 needs delay = True"):
        FMUBlock("plant", fmu_path, inputs=["top_force"], delay=False, input_derivatives=1)
    with pytest.raises(ValueError, match="input_derivatives = -1: allowed an integer >= 0"):
        FMUBlock("plant", fmu_path, inputs=["top_force"], input_derivatives=-1)
    assert not FMUBlock("plant", fmu_path, inputs=["top_force"], delay=False).interpolates_inputs


@pytest.mark.parametrize("input_derivatives", [0, 1])
def test_top_force_is_sampled_at_its_point_values(fmu_path, input_derivatives):
    scenario = small_scenario(duration=0.2, cells=50)
    result = simulate(scenario, fmu_path, input_derivatives=input_derivatives)
    applied, sampled = result.signals["top_force"], result.sampled["top_force"]
    if input_derivatives:  # the applied force is continuous at t_n: it is the point value
        np.testing.assert_array_equal(sampled, applied)
        truth = scenario.top_force_source().values(result.signals["t"])
        h, w = scenario.step, 2 * np.pi * scenario.data["input"]["frequency"]
        # first-order Taylor remainder of the sine: at most A (w h)^2 / 2
        assert np.max(np.abs(sampled - truth)) <= scenario.data["input"]["amplitude"] * (w * h) ** 2 / 2
    else:  # held: the mean of the values held on both sides of t_n
        np.testing.assert_allclose(sampled[:-1], 0.5 * (applied[:-1] + applied[1:]), rtol=1e-15)
        assert sampled[-1] == applied[-1]
    np.testing.assert_array_equal(result.sampled["top_velocity"], result.signals["top_velocity"])


def test_an_unconnected_fmu_input_keeps_its_start_value(fmu_path):
    """Nothing drives top_force: the FMU keeps its start value (the steady state's level), the bit drills on."""
    start = fmu_image(fmu_path).variables["top_force"].start
    plant = FMUBlock(
        "plant",
        fmu_path,
        inputs=["top_force"],
        outputs=["top_force_applied", "bit_velocity"],
        start_values={"cells": 50},
    )
    rec = Recorder("rec", [Port("applied", "N"), Port("v", "m/s")])
    with pytest.warns(UnconnectedInputWarning, match=rf"plant\.top_force = {float(start):g} N"):
        master = Master(
            [plant, rec],
            connect(("plant.top_force_applied", "rec.applied"), ("plant.bit_velocity", "rec.v")),
            step=1e-3,
        )
    master.run(0.2)
    d = rec.data()
    np.testing.assert_array_equal(d["applied"], float(start))
    np.testing.assert_allclose(d["v"], d["v"][0], rtol=1e-6)


def _run_plant(plant: FMUBlock, force: str, outputs: dict[str, str], source=None, duration: float = 0.2) -> dict:
    """Run ``plant`` driven at its input port ``force`` by ``source`` (default a 1 Hz sine) at 1 ms; the record of
    its output ports ``outputs`` (recorder port -> plant port)."""
    source = source or Sine("top", -855e3, 4e3, 1.0, unit="N")
    rec = Recorder("rec", [Port(name, plant.outputs[plant.output_index(port)].unit) for name, port in outputs.items()])
    links = [("top.value", f"plant.{force}"), *((f"plant.{port}", f"rec.{name}") for name, port in outputs.items())]
    Master([source, plant, rec], connect(*links), step=1e-3).run(duration)
    return rec.data()


def test_ports_may_be_named_apart_from_their_fmu_variables(fmu_path):
    """A mapping port -> variable: ports named as the blocks around expect, the FMU's units, the same run."""
    renamed = FMUBlock(
        "plant",
        fmu_path,
        inputs={"hook": "top_force"},
        outputs={"v_bit": "bit_velocity", "f_bit": "bit_force"},
        start_values={"cells": 50},
    )
    assert [(p.name, p.unit) for p in renamed.inputs + renamed.outputs] == [
        ("hook", "N"),
        ("v_bit", "m/s"),
        ("f_bit", "N"),
    ]
    assert renamed.input_variables == ("top_force",)
    assert renamed.output_variables == ("bit_velocity", "bit_force")
    assert renamed.input_default(0) == float(fmu_image(fmu_path).variables["top_force"].start)
    named = FMUBlock(
        "plant", fmu_path, inputs=["top_force"], outputs=["bit_velocity", "bit_force"], start_values={"cells": 50}
    )
    ours = _run_plant(renamed, "hook", {"v": "v_bit", "f": "f_bit"})
    theirs = _run_plant(named, "top_force", {"v": "bit_velocity", "f": "bit_force"})
    for name in ("v", "f"):
        np.testing.assert_array_equal(ours[name], theirs[name])


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_integer_and_boolean_variables_are_read_as_floats(fmi_version):
    """Outputs of every type in one block: an Integer and a Boolean parameter among Real outputs, each at its port."""
    image = fmu_image(default_fmu(fmi_version=fmi_version))
    start = {"cells": 50, "start_at_rest": True}
    mixed = FMUBlock(
        "plant",
        image,
        inputs=["top_force"],
        outputs={"f": "bit_force", "cells": "cells", "rest": "start_at_rest", "v": "bit_velocity"},
        start_values=start,
    )
    real = FMUBlock("plant", image, inputs=["top_force"], outputs=["bit_force", "bit_velocity"], start_values=start)
    ours = _run_plant(mixed, "top_force", {"f": "f", "cells": "cells", "rest": "rest", "v": "v"})
    theirs = _run_plant(real, "top_force", {"f": "bit_force", "v": "bit_velocity"})
    np.testing.assert_array_equal(ours["cells"], 50.0)
    np.testing.assert_array_equal(ours["rest"], 1.0)
    for name in ("f", "v"):
        np.testing.assert_array_equal(ours[name], theirs[name])
    assert np.ptp(ours["v"]) > 0.0  # started at rest, the bit moves


def test_a_gauss_seidel_block_is_initialized_with_its_inputs_at_t0(fmu_path):
    """delay = False: the FMU's inputs at initialization are the sources' values at t0, not its start values."""
    start = float(fmu_image(fmu_path).variables["top_force"].start)
    source = Constant("top", start + 5e3, unit="N")
    for delay, applied in ((False, source.level), (True, start)):
        plant = FMUBlock(
            "plant",
            fmu_path,
            inputs=["top_force"],
            outputs=["top_force_applied"],
            delay=delay,
            start_values={"cells": 50},
        )
        assert _run_plant(plant, "top_force", {"applied": "top_force_applied"}, source)["applied"][0] == applied


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_a_feedthrough_block_steps_on_the_inputs_of_t_then_holds_those_of_t_plus_h(fmi_version):
    """feedthrough: doStep(t, h) on the inputs of t (the bit moves as under held inputs, a delay block's), then
    the inputs of t + h set before the outputs are read (the FMU holds the source's value at t_n)."""
    source = Sine("top", -855e3, 4e3, 1.0, unit="N")
    image = fmu_image(default_fmu(fmi_version=fmi_version))
    runs = {}
    for feedthrough in (True, False):
        plant = FMUBlock(
            "plant",
            image,
            inputs=["top_force"],
            outputs={"v": "bit_velocity", "held": "top_force"},
            start_values={"cells": 50},
            input_derivatives=None if feedthrough else 0,
            feedthrough=feedthrough,
        )
        assert plant.delay is not feedthrough and not plant.interpolates_inputs
        runs[feedthrough] = _run_plant(plant, "top_force", {"v": "v", "held": "held"}, source, duration=0.5)
    t = runs[True]["t"]
    np.testing.assert_array_equal(runs[True]["v"], runs[False]["v"])
    np.testing.assert_allclose(runs[True]["held"], source.values(t), rtol=1e-15)
    np.testing.assert_allclose(runs[False]["held"][1:], source.values(t[:-1]), rtol=1e-15)
