"""``export-ssp``: libcosim runs the exported SSP package of a scenario and gets ``drillcosim run``'s results.

The SSP's players give the plant its inputs at the communication points, held over each step (an FMI
master passes no input derivatives); ``drillcosim run`` of the same scenario with ``[simulation]
input_derivatives = false`` holds them too, and its results (``results.parquet``, every digit) must agree
with the package's run to round-off: the plant outputs and the Observer FMU's estimates. A scenario that
interpolates its inputs (the default) is exported with a warning naming that key.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ElementTree
import zipfile

import numpy as np
import pyarrow.parquet as pq
import pytest
from figures import report
from repo_paths import ROOT
from ssp_harness import run_ssp, schema_errors

from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_TORSION
from cosim.io.ssp import SSD_NAME, SSD_NAMESPACE
from cosim.run.files import run_scenario
from cosim.run.observer import observer_reconstructor
from cosim.run.plant import input_sources
from cosim.run.simulation import recorded_outputs
from cosim.run.ssp_export import (
    OBSERVER,
    PLANT,
    PLANT_FMU,
    PLANT_PARAMETERS,
    communication_times,
    export_ssp,
    held_input_warning,
    signal_table,
)
from cosim.scenarios.loader import load_scenario, parse_scenario
from scenario_helpers import small_data

pytest.importorskip("libcosimpy.CosimExecution")

#: Round-off: the largest difference allowed, relative to the output's largest magnitude over the run.
ROUND_OFF = 1e-12
#: The scenario key that makes ``drillcosim run`` hold the plant's inputs over each step, as the package does.
HELD = {"simulation.input_derivatives": False}


def noise_free(overrides=None, duration=2.0):
    """The paper's case drilling sandstone (a sine top force), shortened, without its sensors (the SSP carries
    no noise); its inputs held (:data:`HELD`) unless ``overrides`` say otherwise."""
    data = small_data(duration, 100, {**HELD, **(overrides or {})})
    data.pop("sensors")
    return parse_scenario(data, "noise-free small scenario")


def late_start_rock_change():
    """:func:`noise_free` starting at t = 1 s (the tables' times are the simulation's) and entering granite at
    1.5 s (the rock's eps an input of the plant, a held table)."""
    return noise_free({"simulation.start_time": 1.0, "rock.changes": [{"time": 1.5, "name": "granite"}]}, 1.0)


def with_observer(torsion=False):
    """:func:`noise_free` with the default scenario's [estimators.streaming] (the Observer FMU in the package);
    with ``torsion`` the top drive turns the string too."""
    chosen = noise_free({"torsion.enabled": torsion} if torsion else None)
    data = {**chosen.data, "estimators": {"streaming": load_scenario().data["estimators"]["streaming"]}}
    return parse_scenario(data, "small scenario with the observer")


def stick_slip(duration=2.0):
    """The embedded stick-slip scenario (torsion, side friction, a constant top force and a stepped top-drive
    speed), shortened, its speed steps moved into the run."""
    return load_scenario("stick_slip").with_overrides(
        {"simulation.duration": duration, "simulation.cells": 100, "top_drive.speed.times": [0.5, 1.5], **HELD}
    )


CASES = {
    "axial": with_observer,
    "torsion": lambda: with_observer(torsion=True),
    "late start, rock change": late_start_rock_change,
    "stick slip": stick_slip,
}


def run_columns(scenario, out_dir) -> dict[str, np.ndarray]:
    """``drillcosim run`` of ``scenario`` (:func:`cosim.run.files.run_scenario`): its ``results.parquet``'s columns."""
    run_scenario(scenario, out_dir)
    table = pq.read_table(out_dir / "results.parquet")
    return {name: table[name].to_numpy() for name in table.column_names}


@pytest.fixture(scope="module", params=list(CASES))
def case(request, tmp_path_factory):
    """(scenario, libcosim's run of its package: the plant's outputs and the observer's bit estimates after
    each step, ``drillcosim run``'s results columns) of one case."""
    chosen = CASES[request.param]()
    tmp = tmp_path_factory.mktemp("ssp")
    package = export_ssp(chosen, tmp / "scenario.ssp")
    read = {PLANT: list(dict.fromkeys(recorded_outputs(chosen).values()))}
    if chosen.estimators.streaming:
        read[OBSERVER] = [*BIT_AXIAL, *(BIT_TORSION if chosen.torsion else ())]
    ssp_run = run_ssp(package, read, round(chosen.duration / chosen.step))
    return chosen, ssp_run, run_columns(chosen, tmp / "run")


def results_column(name: str, columns: dict[str, np.ndarray]) -> np.ndarray:
    """The results' column of the plant's true signal ``name``: a top signal's ``*_true`` (the top signals are
    sampled as a sensor samples them), any other its own."""
    return columns.get(f"{name}_true", columns[name])


def relative_difference(value: np.ndarray, reference: np.ndarray) -> float:
    """max |value - reference| / max |reference|; the largest |value| where the reference is 0 throughout."""
    scale = np.max(np.abs(reference))
    return float(np.max(np.abs(value - reference)) / scale) if scale > 0 else float(np.max(np.abs(value)))


def test_libcosim_runs_the_package_and_gives_drillcosim_runs_plant_outputs_to_round_off(case):
    chosen, ssp_run, columns = case
    differences = {
        name: relative_difference(ssp_run[PLANT][variable], results_column(name, columns)[1:])
        for name, variable in recorded_outputs(chosen).items()
    }
    report(f"{chosen.source}: libcosim {ssp_run.seconds:.3f} s; max relative difference to the run:", differences)
    assert set(differences) >= {"top_force", "top_velocity", "bit_force", "bit_velocity"}
    assert max(differences.values()) <= ROUND_OFF, differences


def term_scales(scenario, columns):
    """Per bit estimate, the scale of the terms the streaming reconstruction sums (its round-off's scale):
    sum over channels of sum_k |W_ck| times the channel's largest top signal (the FIR matrix ``weights_``:
    channels (v, w~, Omega, tau) by channels x window)."""
    weights = observer_reconstructor(scenario).weights_
    channels = weights.shape[0]
    window = weights.shape[1] // channels
    tops = [
        np.max(np.abs(results_column(name, columns)))
        for name in ("top_velocity", "top_force", *TOP_TORSION[::-1])[:channels]
    ]
    outputs = ("bit_velocity", "bit_force", "bit_angular_velocity", "bit_torque")[:channels]
    blocks = np.abs(weights).reshape(channels, channels, window).sum(axis=2)
    return dict(zip(outputs, blocks @ tops))


#: The observer's estimates against the streaming block's, relative to the terms the reconstruction sums: axially
#: the round-off of the causal low-pass (poles near 1) and of the FIR's dot product over 2 delay + 1 samples of
#: each channel, at that scale (1.4e-15); the torsional estimates also differ by the sample libcosim holds while it
#: reads the observer, which the torsional FIR weighs as the newest (docs/ssp.md; measured 1.5e-12 on this
#: noise-free case, 4e-14 against a reference fed the held sample).
ESTIMATE_ROUND_OFF = 1e-11


@pytest.mark.parametrize("case", ["axial", "torsion"], indirect=True)  # the cases with [estimators.streaming]
def test_the_observer_in_the_package_gives_drillcosim_runs_streamed_estimates(case):
    chosen, ssp_run, columns = case
    scales = term_scales(chosen, columns)
    steps = round(chosen.duration / chosen.step)
    differences = {}
    for name, estimate in ssp_run[OBSERVER].items():
        streamed = columns[f"{name}_estimate"][1:]
        valid = np.isfinite(streamed)  # the observer gives 0 while its window fills, the block NaN
        assert np.all(estimate[~valid] == 0.0) and valid.sum() > steps // 4
        differences[name] = float(np.max(np.abs(estimate[valid] - streamed[valid])) / scales[name])
    report(f"observer in libcosim against the run, relative to the terms' scale ({chosen.torsion=}):", differences)
    assert len(differences) == (4 if chosen.torsion else 2)
    assert max(differences.values()) <= ESTIMATE_ROUND_OFF, differences


def test_an_interpolating_scenario_is_exported_with_a_warning_naming_the_key(tmp_path):
    interpolating = noise_free({"simulation.input_derivatives": True})
    warning = held_input_warning(interpolating)
    assert "[input]" in warning and "[simulation] input_derivatives = false" in warning and "\n" not in warning
    assert export_ssp(interpolating, tmp_path / "scenario.ssp").exists()
    assert held_input_warning(noise_free()) is None  # held: the package is the run
    # piecewise-constant inputs (a constant force, a stepped speed): held and interpolated are the same
    assert held_input_warning(stick_slip().with_overrides({"simulation.input_derivatives": True})) is None


def test_the_package_holds_the_plant_its_players_and_the_scenario_as_parameters(tmp_path):
    chosen = stick_slip()
    package = export_ssp(chosen, tmp_path / "scenario.ssp")
    with zipfile.ZipFile(package) as archive:
        names = set(archive.namelist())
        parameters = archive.read(PLANT_PARAMETERS).decode()
        ssd = archive.read(SSD_NAME).decode()
    assert names == {
        SSD_NAME,
        PLANT_FMU,
        PLANT_PARAMETERS,
        "resources/top_force.fmu",
        "resources/top_drive_speed.fmu",
    }
    assert '<ssv:Parameter name="torsion"><ssv:Boolean value="true"/>' in parameters
    assert f'<ssv:Parameter name="side_friction_static"><ssv:Real value="{chosen.well.friction.static!r}"/>' in (
        parameters
    )
    assert (
        '<ssd:Connection startElement="top_drive_speed" startConnector="value" endElement="drillstring" '
        'endConnector="top_drive_speed"/>'
    ) in ssd
    assert f'baseStepSize="{chosen.step!r}"' in ssd and f'stopTime="{chosen.duration!r}"' in ssd
    assert schema_errors("SystemStructureDescription", ssd) == ""
    assert schema_errors("SystemStructureParameterValues", parameters) == ""


def test_a_stepped_source_is_held_at_its_changes_and_a_smooth_one_linear_at_every_point():
    chosen = stick_slip()
    _, (speed, _) = input_sources(chosen)
    times, values, held = signal_table(speed, chosen)
    assert held and list(times) == [0.0, 0.5, 1.5] and list(values) == [10.0, 4.0, 20.0]
    sine = noise_free()
    ((source, _),) = input_sources(sine)
    times, values, held = signal_table(source, sine)
    n = round(sine.duration / sine.step)
    assert not held and len(times) == n + 1
    assert np.array_equal(values, [source.value(sine.start_time + k * sine.step) for k in range(n + 1)])


@pytest.mark.parametrize(
    "make, key",
    [
        (lambda: parse_scenario(small_data(2.0, 100), "s"), "[sensors]"),
        (lambda: parse_scenario(small_data(2.0, 100, {"sensors": {"offset_top_force": 5e4}}), "s"), "[sensors]"),
        (lambda: load_scenario().with_overrides({"simulation.duration": 2.0}), "[sensors]"),
        (lambda: parse_scenario({k: v for k, v in load_scenario().data.items() if k != "sensors"}, "s"), "tracker]"),
        (lambda: noise_free({"input.phase": 0.5}), "[input]"),
    ],
    ids=["sensors", "an offset without an snr", "default scenario", "estimators", "input not at its level"],
)
def test_what_the_package_cannot_carry_is_refused_in_one_line_naming_the_key(make, key, tmp_path):
    with pytest.raises(ValueError) as refused:
        export_ssp(make(), tmp_path / "scenario.ssp")
    message = str(refused.value)
    assert key in message and "\n" not in message
    assert not (tmp_path / "scenario.ssp").exists()


def test_the_libcosim_example_of_the_docs_runs(tmp_path, monkeypatch, capsys):
    text = (ROOT / "docs" / "ssp.md").read_text()
    (example,) = re.findall(r"```python\n(.*?)```", text, re.S)
    monkeypatch.chdir(tmp_path)
    export_ssp(load_scenario("stick_slip"), "stick_slip.ssp")
    exec(compile(example, "docs/ssp.md", "exec"), {})
    assert capsys.readouterr().out.startswith("bit angular velocity after 1000 steps: ")


def default_experiment(package) -> tuple[float, float]:
    """(startTime, stopTime) of the package's ssd:DefaultExperiment, s."""
    with zipfile.ZipFile(package) as archive:
        root = ElementTree.fromstring(archive.read(SSD_NAME))
    (experiment,) = root.findall(f"{{{SSD_NAMESPACE}}}DefaultExperiment")
    return float(experiment.get("startTime")), float(experiment.get("stopTime"))


def held_late_start(start: float, duration: float, step: float):
    """:func:`noise_free` with a constant top force (at its level whenever the run starts), starting at ``start``."""
    timing = {"simulation.start_time": start, "simulation.duration": duration, "simulation.step": step}
    return noise_free({**timing, "input": {"kind": "constant", "value": -855e3}}, duration)


@pytest.mark.parametrize(
    "make",
    [
        noise_free,
        late_start_rock_change,
        lambda: held_late_start(0.7, 0.1, 1e-3),
        lambda: held_late_start(2.9, 0.5, 1e-3),
        lambda: held_late_start(1.1, 0.3, 0.1),
    ],
    ids=["start 0", "start 1 s", "start 0.7 s", "start 2.9 s", "start 1.1 s, step 0.1 s"],
)
def test_the_default_experiment_is_the_scenarios_start_and_end(make, tmp_path):
    """startTime the scenario's start_time, stopTime its end (start_time + duration): the run's last communication
    point to round-off, a whole number of the package's steps after its start."""
    chosen = make()
    start, stop = default_experiment(export_ssp(chosen, tmp_path / "scenario.ssp"))
    assert start == chosen.start_time and stop == chosen.start_time + chosen.duration
    assert stop == pytest.approx(communication_times(chosen)[-1], rel=0.0, abs=1e-9 * chosen.step)
    assert round((stop - start) / chosen.step) == round(chosen.duration / chosen.step)


@pytest.mark.parametrize("case", ["late start, rock change"], indirect=True)
def test_libcosim_runs_a_late_start_package_from_its_start_time_to_its_stop_time(case, tmp_path):
    """libcosim starts the package at its startTime (1 s), and run until its stopTime (2 s, not the duration's
    1 s) it ends there, with the plant's outputs of drillcosim run's last sample."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    chosen, _, columns = case
    package = export_ssp(chosen, tmp_path / "scenario.ssp")
    start, stop = default_experiment(package)
    assert (start, stop) == (1.0, 2.0) == (chosen.start_time, chosen.start_time + chosen.duration)
    execution = CosimExecution.from_ssp_file(str(package))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    assert execution.status().current_time == round(start * 1e9)
    assert execution.simulate_until(round(stop * 1e9))
    assert execution.status().current_time == round(stop * 1e9)
    plant = execution.slave_index_from_instance_name(PLANT)
    references = {v.name.decode(): v.reference for v in execution.slave_variables(plant)}
    outputs = recorded_outputs(chosen)
    last = observer.last_real_values(plant, [references[variable] for variable in outputs.values()])
    assert columns["t"][-1] == pytest.approx(stop, rel=0.0, abs=1e-9 * chosen.step)
    differences = {
        name: relative_difference(np.array([value]), results_column(name, columns)[-1:])
        for name, value in zip(outputs, last, strict=True)
    }
    assert max(differences.values()) <= ROUND_OFF, differences
