"""``export-ssp``: libcosim runs the exported SSP package of a scenario and gets our master's plant outputs.

The SSP's players give the plant its inputs at the communication points, held over each step (an FMI
master passes no input derivatives); the reference is therefore our master with held inputs
(``simulate(..., input_derivatives=0)``), which must agree to round-off. The default run passes the
sources' slopes to the FMU (FMI 2 input interpolation): its difference is reported, not asserted.
"""

from __future__ import annotations

import re
import zipfile

import numpy as np
import pytest
from figures import report
from repo_paths import ROOT
from ssp_harness import run_ssp, schema_errors

from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_TORSION
from cosim.io.ssp import SSD_NAME
from cosim.run.observer import observer_reconstructor
from cosim.run.plant import input_sources
from cosim.run.simulation import recorded_outputs, simulate
from cosim.run.ssp_export import OBSERVER, PLANT, PLANT_FMU, PLANT_PARAMETERS, export_ssp, signal_table
from cosim.scenarios.loader import load_scenario, parse_scenario
from scenario_helpers import small_data

pytest.importorskip("libcosimpy.CosimExecution")

#: Round-off: the largest difference allowed, relative to the output's largest magnitude over the run.
ROUND_OFF = 1e-12


def noise_free(overrides=None, duration=2.0):
    """The paper's case drilling sandstone, shortened, without its sensors (the SSP carries no noise)."""
    data = small_data(duration, 100, overrides)
    data.pop("sensors")
    return parse_scenario(data, "noise-free small scenario")


def rock_change():
    """:func:`noise_free` entering granite at 1 s (the rock's eps an input of the plant, a held table)."""
    return noise_free({"rock.changes": [{"time": 1.0, "name": "granite"}]})


def late_start():
    """:func:`noise_free` starting at t = 1 s (the tables' times are the simulation's)."""
    return noise_free({"simulation.start_time": 1.0}, duration=1.0)


def with_observer(torsion=False):
    """:func:`noise_free` with the default scenario's [estimators.streaming] (the Observer FMU in the package);
    with ``torsion`` the top drive turns the string too."""
    chosen = noise_free({"torsion.enabled": torsion} if torsion else None)
    data = {**chosen.data, "estimators": {"streaming": load_scenario().data["estimators"]["streaming"]}}
    return parse_scenario(data, "small scenario with the observer")


def stick_slip(duration=2.0):
    """The embedded stick-slip scenario (torsion, side friction, a stepped top-drive speed), shortened,
    its speed steps moved into the run."""
    return load_scenario("stick_slip").with_overrides(
        {"simulation.duration": duration, "simulation.cells": 100, "top_drive.speed.times": [0.5, 1.5]}
    )


def relative_differences(scenario, package, input_derivatives):
    """Output -> max |libcosim - master| / max |master| over steps 1 .. n, and the two runs."""
    outputs = recorded_outputs(scenario)
    steps = round(scenario.duration / scenario.step)
    ssp_run = run_ssp(package, {PLANT: list(dict.fromkeys(outputs.values()))}, steps)
    ours = simulate(scenario, input_derivatives=input_derivatives)
    differences = {}
    for name, variable in outputs.items():
        reference = ours.signals[name][1:]
        differences[name] = float(np.max(np.abs(ssp_run[PLANT][variable] - reference)) / np.max(np.abs(reference)))
    return differences, ssp_run, ours


@pytest.mark.parametrize(
    "scenario", [noise_free, rock_change, late_start, stick_slip], ids=["axial", "rock change", "late start", "torsion"]
)
def test_libcosim_runs_the_package_and_matches_the_master_to_round_off(scenario, tmp_path):
    chosen = scenario()
    package = export_ssp(chosen, tmp_path / "scenario.ssp")
    held, ssp_run, ours = relative_differences(chosen, package, input_derivatives=0)
    interpolated, _, _ = relative_differences(chosen, package, input_derivatives=None)
    report(f"{scenario.__name__}: libcosim {ssp_run.seconds:.3f} s, our master {ours.wall_time:.3f} s")
    report("max relative difference to the master with held inputs:", held)
    report("to the default run (input derivatives):", interpolated)
    assert set(held) >= {"top_force", "top_velocity", "bit_force", "bit_velocity"}
    assert max(held.values()) <= ROUND_OFF, held


def term_scales(scenario, signals):
    """Per bit estimate, the scale of the terms the streaming reconstruction sums (its round-off's scale):
    sum over channels of sum_k |W_ck| times the channel's largest top signal (the FIR matrix ``weights_``:
    channels (v, w~, Omega, tau) by channels x window)."""
    weights = observer_reconstructor(scenario).weights_
    channels = weights.shape[0]
    window = weights.shape[1] // channels
    tops = [np.max(np.abs(signals[name])) for name in ("top_velocity", "top_force", *TOP_TORSION[::-1])[:channels]]
    outputs = ("bit_velocity", "bit_force", "bit_angular_velocity", "bit_torque")[:channels]
    blocks = np.abs(weights).reshape(channels, channels, window).sum(axis=2)
    return dict(zip(outputs, blocks @ tops))


#: The observer's estimates against the streaming block's, relative to the terms the reconstruction sums: the
#: causal low-pass (poles near 1) and the FIR's dot product over 2 delay + 1 samples of each channel round off
#: at that scale (measured up to 1.5e-12, on the torsional estimates), not at the estimates' own.
ESTIMATE_ROUND_OFF = 1e-11


@pytest.mark.parametrize("torsion", [False, True], ids=["axial", "torsion"])
def test_the_observer_in_the_package_gives_the_streamed_estimates_of_the_run(torsion, tmp_path):
    chosen = with_observer(torsion)
    package = export_ssp(chosen, tmp_path / "scenario.ssp")
    estimates = [*BIT_AXIAL, *(BIT_TORSION if torsion else ())]
    steps = round(chosen.duration / chosen.step)
    ssp_run = run_ssp(package, {OBSERVER: estimates}, steps)[OBSERVER]
    ours = simulate(chosen, input_derivatives=0)
    scales = term_scales(chosen, ours.signals)
    differences = {}
    for name in estimates:
        streamed = ours.streamed[f"{name}_estimate"][1:]
        valid = np.isfinite(streamed)  # the observer gives 0 while its window fills, the block NaN
        assert np.all(ssp_run[name][~valid] == 0.0) and valid.sum() > steps // 4
        differences[name] = float(np.max(np.abs(ssp_run[name][valid] - streamed[valid])) / scales[name])
    report(f"observer in libcosim against the streaming block, relative to the terms' scale ({torsion=}):", differences)
    assert max(differences.values()) <= ESTIMATE_ROUND_OFF, differences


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
        (lambda: load_scenario().with_overrides({"simulation.duration": 2.0}), "[sensors]"),
        (lambda: parse_scenario({k: v for k, v in load_scenario().data.items() if k != "sensors"}, "s"), "tracker]"),
        (lambda: noise_free({"input.phase": 0.5}), "[input]"),
    ],
    ids=["sensors", "default scenario", "estimators", "input not at its level"],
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
