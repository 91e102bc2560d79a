"""The library behind ``drillcosim reconstruct`` and ``estimate`` (cosim.run.analysis): what a script gets is what
the command prints."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_harness import in_process

from cosim.io.measurements import read_measurements
from cosim.io.tables import write_csv
from cosim.run.analysis import ReconstructionResult, estimate_file, reconstruct_file
from cosim.run.simulation import simulate
from cosim.scenarios.loader import load_scenario, load_well
from estimators.reconstruction import reconstruct_bit
from estimators.reconstruction.quality import reconstruction_quality
from scenario_helpers import small_data, write_scenario

OPTIONS = {"kernel_cells": 100, "smoother": None, "cutoff": None}


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    """A scenario file and its measurement file (2 s, 100 cells, SNR 5 on both top signals)."""
    folder = tmp_path_factory.mktemp("analysis")
    scenario = write_scenario(folder / "s.toml", small_data(duration=2.0, cells=100))
    write_csv(folder / "m.csv", simulate(load_scenario(scenario)).measurements())
    return scenario, folder / "m.csv"


def test_reconstruct_file_writes_the_estimate_and_scores_it_against_the_file_truth(measured, tmp_path):
    """The estimate written, its method the well's default, and Q the estimate's against the file's bit columns
    (as reconstruct_bit and reconstruction_quality give them directly)."""
    scenario, measurements = measured
    result = reconstruct_file(scenario, measurements, tmp_path / "bit.csv", OPTIONS)
    assert isinstance(result, ReconstructionResult) and result.options["method"] == "backstepping"
    written = np.loadtxt(result.path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(written[:, 1], result.estimate.bit_force)
    record = read_measurements(measurements)
    direct = reconstruct_bit(
        load_well(scenario), record["t"], record["top_force"], record["top_velocity"], method="backstepping", **OPTIONS
    )
    q = reconstruction_quality(direct, record["t"], record["bit_force"], record["bit_velocity"])
    assert result.figures["bit_force_q"] == (q["q_force"], "dB")
    assert result.figures["bit_velocity_q_ac"] == (q["q_ac_velocity"], "dB")
    assert result.figures["valid_fraction"] == (1.0, "")


def test_the_reconstruct_command_prints_the_library_figures(measured, tmp_path):
    scenario, measurements = measured
    result = reconstruct_file(scenario, measurements, tmp_path / "lib.csv", OPTIONS)
    code, stdout, stderr = in_process(
        "reconstruct",
        str(scenario),
        str(measurements),
        "-o",
        str(tmp_path / "cli.csv"),
        "--kernel-cells",
        "100",
        "--smoother",
        "none",
    )
    assert code == 0, stderr
    q, q_ac = result.figures["bit_force_q"][0], result.figures["bit_force_q_ac"][0]
    assert f"bit_force: Q = {q:.1f} dB, Q_ac = {q_ac:.1f} dB" in stdout
    assert (tmp_path / "cli.csv").read_text() == (tmp_path / "lib.csv").read_text()


def test_estimate_file_direct_is_what_the_command_prints(measured):
    scenario, measurements = measured
    estimate = estimate_file("direct", scenario, measurements, OPTIONS).estimate
    code, stdout, stderr = in_process(
        "estimate", "direct", str(scenario), str(measurements), "--kernel-cells", "100", "--json"
    )
    assert code == 0, stderr
    printed = json.loads(stdout)
    assert printed["intrinsic_energy_mpa"] == estimate.intrinsic_energy / 1e6
    assert printed["friction_weight"] == estimate.friction_weight
    assert printed["warnings"] == list(estimate.warnings)


def test_estimate_file_refuses_an_unknown_kind_naming_the_allowed(measured):
    scenario, measurements = measured
    with pytest.raises(ValueError, match="estimate kind 'bayes': allowed direct, swd, ml, friction"):
        estimate_file("bayes", scenario, measurements)


def test_estimate_file_friction_needs_the_top_rotation(measured):
    scenario, measurements = measured
    with pytest.raises(ValueError, match="m.csv: estimate friction needs the columns top_torque,top_angular_velocity"):
        estimate_file("friction", scenario, measurements, [(0.5, 1.5)])


def stuck_file(measurements, path, samples: int) -> tuple[object, str]:
    """The measurement file with the hook speed stuck at its value at 0.5 s for ``samples`` samples; the start of
    the warning naming it (cosim.io.measurements.hold_warnings)."""
    record = read_measurements(measurements)
    first = int(np.searchsorted(record["t"], 0.5))
    record["top_velocity"][first : first + samples] = record["top_velocity"][first]
    write_csv(path, record)
    value, span = record["top_velocity"][first], samples * 1e-3
    return path, f"top_velocity holds {value:.6g} m/s for {span:g} s ({samples} samples) from t = 0.5 s"


def test_a_held_top_signal_is_warned_by_the_commands_that_read_the_file(measured, tmp_path):
    """The hook speed stuck for 0.1 s: reconstruct and estimate direct (on the reconstruction or on the file's bit
    columns) warn of it, naming the column, its start and length, and the command prints the warning on stderr; the
    file as measured has no such warning."""
    scenario, measurements = measured
    stuck, warning = stuck_file(measurements, tmp_path / "stuck.csv", 100)
    results = {
        "reconstruct": reconstruct_file(scenario, stuck, tmp_path / "bit.csv", OPTIONS),
        "direct": estimate_file("direct", scenario, stuck, OPTIONS).estimate,
        "recorded": estimate_file("direct", scenario, stuck, OPTIONS, bit_signals="recorded").estimate,
    }
    for kind, result in results.items():
        assert [w for w in result.warnings if "holds" in w] == [w for w in result.warnings if w.startswith(warning)]
        assert any(w.startswith(warning) for w in result.warnings), kind
    code, _, stderr = in_process("estimate", "direct", str(scenario), str(stuck), "--kernel-cells", "100")
    assert code == 0 and f"drillcosim: warning: {warning}" in stderr
    clean = estimate_file("direct", scenario, measurements, OPTIONS).estimate
    assert not [w for w in clean.warnings if "holds" in w]


def test_a_refusal_names_the_held_stretch_it_likely_comes_from(measured, tmp_path):
    """Held for 0.3 s of the 2 s record, the hook speed makes Algorithm 2's eps negative: the refusal says so, and
    names the hold."""
    scenario, measurements = measured
    stuck, warning = stuck_file(measurements, tmp_path / "stuck.csv", 300)
    with pytest.raises(ValueError, match="physically impossible") as refused:
        estimate_file("direct", scenario, stuck, OPTIONS)
    assert f"(the record: {warning}" in str(refused.value) and "\n" not in str(refused.value)
