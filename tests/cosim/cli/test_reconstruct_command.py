"""``drillcosim reconstruct`` end to end on the output of ``drillcosim simulate``; the measurement file."""

from __future__ import annotations

import numpy as np
import pytest
from cli_harness import in_process
from repo_paths import ROOT

from cosim.io.measurements import read_measurements
from cosim.io.tables import write_csv
from cosim.scenarios.loader import load_scenario
from estimators.reconstruction import reconstruct_bit, trim_samples
from estimators.reconstruction.quality import reconstruction_quality
from scenario_helpers import small_data, write_scenario


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """A scenario file and its measurement file (2 s, SNR 5 on both top signals), written by the command line."""
    folder = tmp_path_factory.mktemp("reconstruct")
    scenario = write_scenario(folder / "s.toml", small_data(duration=2.0, cells=100))
    result = in_process("simulate", str(scenario), "-o", str(folder / "m.csv"))
    assert result.returncode == 0, result.stderr
    return scenario, folder / "m.csv"


@pytest.mark.parametrize(
    ("options", "expected"),
    [
        ((), {"smoother": "wiener", "cutoff": None}),
        (("--cutoff", "auto"), {"smoother": None, "cutoff": "auto"}),
        (
            ("--cutoff", "0", "--smoother", "none", "--method", "characteristics"),
            {"smoother": None, "cutoff": None, "method": "characteristics"},
        ),
    ],
    ids=["default wiener", "butterworth", "unfiltered characteristics"],
)
def test_reconstruct_writes_the_valid_window_and_prints_the_quality(simulated, tmp_path, options, expected):
    scenario, measurements = simulated
    out = tmp_path / "bit.csv"
    code, stdout, stderr = in_process(
        "reconstruct", str(scenario), str(measurements), "-o", str(out), "--kernel-cells", "100", *options
    )
    assert code == 0, stderr
    assert out.read_text().split("\n", 1)[0] == "t,bit_force,bit_velocity,valid"
    written = np.loadtxt(out, delimiter=",", skiprows=1)
    record = read_measurements(measurements)
    well = load_scenario(scenario).well
    trim = trim_samples(well, 1e-3)
    np.testing.assert_array_equal(written[:, 0], record["t"][trim:-trim])
    kwargs = {"method": "backstepping", **expected}
    estimate = reconstruct_bit(
        well, record["t"], record["top_force"], record["top_velocity"], kernel_cells=100, **kwargs
    )
    np.testing.assert_allclose(written[:, 1], estimate.bit_force, rtol=1e-12)
    np.testing.assert_allclose(written[:, 2], estimate.bit_velocity, rtol=1e-12)
    assert np.all(written[:, 3] == 1.0) and "valid: 100.0% of the samples (no side friction)" in stdout
    q = reconstruction_quality(estimate, record["t"], record["bit_force"], record["bit_velocity"])
    assert f"bit_force: Q = {q['q_force']:.1f} dB, Q_ac = {q['q_ac_force']:.1f} dB" in stdout
    assert f"bit_velocity: Q = {q['q_velocity']:.1f} dB, Q_ac = {q['q_ac_velocity']:.1f} dB" in stdout


def test_without_truth_columns_no_quality_is_printed(simulated, tmp_path):
    scenario, measurements = simulated
    record = read_measurements(measurements)
    write_csv(tmp_path / "top.csv", {k: record[k] for k in ("t", "top_force", "top_velocity")})
    code, stdout, stderr = in_process(
        "reconstruct", str(scenario), str(tmp_path / "top.csv"), "-o", str(tmp_path / "b.csv"), "--kernel-cells", "100"
    )
    assert code == 0, stderr
    assert "Q =" not in stdout and (tmp_path / "b.csv").is_file()


def _edit_csv(path, lines):
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize(
    ("edit", "args", "fragment"),
    [
        (None, ("--cutoff", "3", "--smoother", "wiener"), "--cutoff 3.0 with --smoother wiener: allowed one of them"),
        (None, ("--cutoff", "fast"), "--cutoff fast: allowed a frequency >= 0 Hz"),
        (lambda ls: ["t,top_force,hook_speed", *ls[1:]], (), "header t,top_force,hook_speed (missing top_velocity)"),
        (lambda ls: ["t,top_force,top_velocity,bit_force", *ls[1:]], (), "header t,top_force,top_velocity,bit_force"),
        (lambda ls: [*ls[:5], "0.004,x,1,2,3", *ls[6:]], (), "m.csv:6: expected numbers"),
        (lambda ls: [ls[0], *ls[1:500], *ls[501:]], (), "m.csv: t is not uniformly sampled"),
        (lambda ls: ls[:100], (), "m.csv: the record has 99 samples"),
    ],
    ids=["cutoff and wiener", "bad cutoff", "missing column", "half the truth", "not a number", "gap", "too short"],
)
def test_bad_input_gives_one_line_and_a_nonzero_exit(simulated, tmp_path, edit, args, fragment):
    scenario, measurements = simulated
    path = tmp_path / "m.csv"
    lines = measurements.read_text().splitlines()
    _edit_csv(path, edit(lines) if edit else lines)
    code, _, err = in_process(
        "reconstruct", str(scenario), str(path), "-o", str(tmp_path / "b.csv"), "--kernel-cells", "20", *args
    )
    assert code != 0
    assert len(err.strip().splitlines()) == 1 and fragment in err, err


def test_reconstruct_with_torsion_and_friction_writes_the_mask_and_the_severity(tmp_path):
    """The stick-slip scenario cut to 30 s (10 s at 10 rad/s, then sticking at 4 rad/s): the torsion's columns,
    the mask (the characteristics by default, as the well has side friction) and the severity, as the library
    gives them; the sliding start valid, the stick-slip not."""
    from estimators.metrics import stick_slip_severity

    scenario = tmp_path / "s.toml"
    text = (ROOT / "cosim" / "scenarios" / "stick_slip.toml").read_text()
    scenario.write_text(text.replace("duration = 110.0", "duration = 30.0"))
    code, _, err = in_process("simulate", str(scenario), "-o", str(tmp_path / "m.csv"))
    assert code == 0, err
    out = tmp_path / "b.csv"
    code, stdout, err = in_process(
        "reconstruct",
        str(scenario),
        str(tmp_path / "m.csv"),
        "-o",
        str(out),
        "--smoother",
        "none",
        "--severity-window",
        "5",
    )
    assert code == 0, err
    header = out.read_text().split("\n", 1)[0]
    assert header == "t,bit_force,bit_velocity,bit_torque,bit_angular_velocity,stick_slip_severity,valid"
    written = np.genfromtxt(out, delimiter=",", names=True)
    record = read_measurements(tmp_path / "m.csv")
    estimate = reconstruct_bit(
        load_scenario(scenario).well,
        record["t"],
        record["top_force"],
        record["top_velocity"],
        method="characteristics",
        smoother=None,
        top_torque=record["top_torque"],
        top_angular_velocity=record["top_angular_velocity"],
    )
    np.testing.assert_array_equal(written["valid"], estimate.valid)
    np.testing.assert_allclose(written["bit_angular_velocity"], estimate.bit_angular_velocity, rtol=1e-12)
    np.testing.assert_allclose(
        written["stick_slip_severity"], stick_slip_severity(estimate.bit_angular_velocity, 500), rtol=1e-12
    )
    t = written["t"]
    assert written["valid"][t < 9.0].all() and not written["valid"][t > 12.0].any()
    assert f"valid: {estimate.valid_fraction:.1%} of the samples" in stdout
    assert "stick-slip severity (5 s window)" in stdout and "; true " in stdout
    assert "bit_torque: Q = " in stdout and "(valid samples)" in stdout
