"""``[estimators.streaming] component = "fmu"``: the observer FMU in the master in place of the Python block.

The same short scenario runs both ways; the streamed estimates, the tracker's eps on them and the main job's
summary figures agree to round-off (the FMU's arithmetic is the Python FIR's in another order)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from figures import report

from cosim.engine.block import Port
from cosim.engine.master import Master, connect
from cosim.engine.recorder import Recorder
from cosim.engine.sources import Playback
from cosim.io.signals import TOP_AXIAL, TOP_TORSION
from cosim.io.signals import unit as signal_unit
from cosim.run.blocks.observer import ObserverBlock
from cosim.run.observer import observer_fmu, observer_reconstructor
from cosim.run.report import describe_run
from cosim.run.simulation import build_master, simulate
from cosim.scenarios.loader import parse_scenario
from cosim.scenarios.schema import SchemaError
from scenario_helpers import small_data

CELLS = 100
#: Round-off of the FIR's dot product over its 2 delay + 1 taps, relative to the estimates' scale.
ROUND_OFF = 1e-10


def runs(duration: float, overrides: dict, fmu_path) -> tuple:
    """The scenario (``overrides`` beside a streaming reconstruction of ``CELLS`` kernel cells, SNR 5 sensors) run
    with the Python block, then with the observer FMU."""
    results = []
    for component in ("python", "fmu"):
        streaming = {"kernel_cells": CELLS, "component": component}
        data = small_data(duration, CELLS, {**overrides, "estimators.streaming": streaming})
        results.append(simulate(parse_scenario(data, "scenario"), fmu_path))
    return tuple(results)


def assert_same_streams(python, fmu) -> None:
    assert python.streamed.keys() == fmu.streamed.keys()
    for name, ours in python.streamed.items():
        theirs = fmu.streamed[name]
        np.testing.assert_array_equal(np.isnan(theirs), np.isnan(ours), err_msg=name)
        finite = np.isfinite(ours)
        assert finite.any(), name
        scale = float(np.max(np.abs(ours[finite])))
        np.testing.assert_allclose(theirs[finite], ours[finite], rtol=0.0, atol=ROUND_OFF * scale, err_msg=name)


#: The summary's figures of the machine, not of the run.
MACHINE = ("wall_time",)


def assert_same_figures(python, fmu) -> None:
    ours, theirs = python.summary(), fmu.summary()
    assert ours.keys() == theirs.keys()
    for name, (value, unit) in ours.items():
        if name in MACHINE:
            continue
        other, other_unit = theirs[name]
        assert unit == other_unit, name
        if isinstance(value, float) and math.isfinite(value):
            assert other == pytest.approx(value, rel=ROUND_OFF, abs=ROUND_OFF), name
        elif isinstance(value, list):
            assert other == pytest.approx(value, rel=ROUND_OFF, abs=ROUND_OFF, nan_ok=True), name
        else:
            assert other == value, name


def test_the_observer_fmu_streams_the_python_blocks_estimates_and_the_same_summary(fmu_path):
    """Axial, SNR 5 sensors, the auto low-pass and Algorithm 2 on the streamed estimates."""
    python, fmu = runs(4.0, {"estimators.tracker": {"window": 1.0}}, fmu_path)
    master, _, _ = build_master(fmu.scenario, fmu_path, {})
    assert isinstance(master.blocks["reconstruction"], ObserverBlock)
    assert fmu.latency == pytest.approx(python.latency, rel=1e-12)
    assert_same_streams(python, fmu)
    assert_same_figures(python, fmu)
    assert "bit_force_q_ac" in fmu.summary() and "intrinsic_energy_estimate" in fmu.streamed
    ours, theirs = (next(line for line in describe_run(r) if line.startswith("streamed")) for r in (python, fmu))
    assert theirs.endswith(" s, the observer FMU)") and ours.endswith(" s)")
    scale = np.max(np.abs(python.streamed["bit_force_estimate"][np.isfinite(python.streamed["bit_force_estimate"])]))
    difference = np.nanmax(np.abs(fmu.streamed["bit_force_estimate"] - python.streamed["bit_force_estimate"]))
    report(f"observer FMU vs Python block, bit force: max |difference| / max |estimate| = {difference / scale:.2e}")


def test_the_observer_fmu_with_torsion_streams_the_four_bit_signals(fmu_path):
    """Torsion on, no side friction (the streaming reconstruction is linear): the four estimates agree."""
    python, fmu = runs(3.0, {"torsion": {"enabled": True}, "top_drive": {"speed": 10.0}}, fmu_path)
    assert {"bit_torque_estimate", "bit_angular_velocity_estimate"} <= fmu.streamed.keys()
    assert fmu.latency == pytest.approx(python.latency, rel=1e-12)
    assert_same_streams(python, fmu)
    assert_same_figures(python, fmu)


def test_a_component_outside_the_choices_is_refused():
    data = small_data(2.0, CELLS, {"estimators.streaming": {"component": "simulink"}})
    with pytest.raises(
        SchemaError,
        match=r"\[estimators.streaming\] component = 'simulink' is not allowed: allowed \"python\", \"fmu\"",
    ):
        parse_scenario(data, "scenario")


@pytest.mark.parametrize("torsion", [False, True])
def test_the_fmi3_observer_streams_what_the_fmi2_observer_streams(torsion):
    """The block reads either FMI version alike (FMI 3's Boolean valid, its doStep): a record of 1.5 s played into
    the observer of each version gives the same estimates, NaN in the same warm-up."""
    scenario = parse_scenario(
        small_data(1.5, CELLS, {"torsion.enabled": torsion, "estimators.streaming.kernel_cells": CELLS}), "scenario"
    )
    top = (*TOP_AXIAL, *TOP_TORSION) if torsion else TOP_AXIAL
    t = scenario.step * np.arange(round(scenario.duration / scenario.step) + 1)
    record = {name: np.sin(2 * np.pi * (k + 1) * t) + 0.01 * k for k, name in enumerate(top)}
    streams = []
    for version in (2, 3):
        block = ObserverBlock("reconstruction", observer_fmu(scenario, fmi_version=version))
        assert block.torsion is torsion and [p.name for p in block.inputs] == list(top)
        estimates = [p.name for p in block.outputs if p.name.endswith("_estimate")]
        recorder = Recorder("recorder", [Port(p.name, p.unit) for p in block.outputs if p.name in estimates])
        sources = [Playback(name, t, record[name], signal_unit(name)) for name in top]
        links = [(f"{name}.value", f"reconstruction.{name}") for name in top]
        links += [(f"reconstruction.{name}", f"recorder.{name}") for name in estimates]
        Master([*sources, block, recorder], connect(*links), scenario.step).run(scenario.duration)
        streams.append(recorder.data())
        assert block.latency == pytest.approx(observer_reconstructor(scenario).latency_, rel=1e-12)
    fmi2, fmi3 = streams
    assert fmi2.keys() == fmi3.keys() and len(fmi2) == 1 + (4 if torsion else 2)
    for name in fmi2:
        np.testing.assert_array_equal(fmi3[name], fmi2[name], err_msg=name)
    assert np.isnan(fmi2["bit_force_estimate"][0]) and np.isfinite(fmi2["bit_force_estimate"][-1])
