"""No silent wrong answers, nothing a user gave overwritten, everything checkable checked before the work
(issue 9's list, in process through ``cosim.cli.main``)."""

from __future__ import annotations

import json

import pytest
from cli_harness import in_process as drillcosim

from estimators.swd import BitPosition, SwdRecord
from scenario_helpers import small_data, write_scenario

CELLS = ("--kernel-cells", "100")


def _fails(result, fragment: str) -> None:
    assert result.returncode != 0, result.stdout
    assert result.stderr.count("\n") == 1 and fragment in result.stderr, result.stderr


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A 10 s noise-free run of the paper's case in sandstone (100 cells), its measurements and SWD record."""
    out = tmp_path_factory.mktemp("bad-input")
    data = small_data(duration=10.0, cells=100)  # the SWD record's default window: 10 s
    del data["sensors"]
    scenario = write_scenario(out / "scenario.toml", data)
    result = drillcosim("simulate", str(scenario), "-o", str(out / "m.csv"), "--swd-out", str(out / "swd.npz"))
    assert result.returncode == 0, result.stderr
    return scenario, out / "m.csv", out / "swd.npz", data


def test_a_well_only_file_serves_reconstruct_and_estimate(files, tmp_path):
    _, measurements, _, data = files
    well_only = write_scenario(tmp_path / "well.toml", {k: data[k] for k in ("string", "survey", "bha", "bit")})
    assert (
        drillcosim("reconstruct", str(well_only), str(measurements), "-o", str(tmp_path / "b.csv"), *CELLS).returncode
        == 0
    )
    result = drillcosim("estimate", "direct", str(well_only), str(measurements), "--json", *CELLS)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["intrinsic_energy_mpa"] == pytest.approx(57.0, rel=0.05)


def test_unused_sections_do_not_matter_to_reconstruct(files, tmp_path):
    """A duration that is not a whole number of steps is a simulation's problem, not the reconstruction's."""
    _, measurements, _, data = files
    odd = write_scenario(tmp_path / "odd.toml", {**data, "simulation": {**data["simulation"], "duration": 30.0003}})
    assert drillcosim("reconstruct", str(odd), str(measurements), "-o", str(tmp_path / "b.csv"), *CELLS).returncode == 0
    _fails(drillcosim("run", str(odd), "-o", str(tmp_path / "run")), "allowed a whole number of steps")


def test_reconstruct_never_overwrites_its_input_nor_an_existing_file(files, tmp_path):
    scenario, measurements, _, _ = files
    before = measurements.read_bytes()
    _fails(
        drillcosim("reconstruct", str(scenario), str(measurements), "-o", str(measurements), *CELLS),
        "is an input of this command",
    )
    assert measurements.read_bytes() == before
    out = tmp_path / "b.csv"
    out.write_text("mine\n")
    _fails(
        drillcosim("reconstruct", str(scenario), str(measurements), "-o", str(out), *CELLS),
        "exists; use --overwrite to replace it",
    )
    assert out.read_text() == "mine\n"
    assert (
        drillcosim("reconstruct", str(scenario), str(measurements), "-o", str(out), "--overwrite", *CELLS).returncode
        == 0
    )


def test_direct_warns_of_a_static_description_off(files, tmp_path):
    """The record of a well in 1200 kg/m^3 mud read as if the mud weighed 1800 kg/m^3: the buoyed weight the
    estimator subtracts is wrong by ~150 kN, and the friction weight it infers comes out negative. eps does not
    depend on it: given, with the warning."""
    scenario, measurements, _, data = files
    wrong = write_scenario(tmp_path / "heavy-mud.toml", {**data, "string": {**data["string"], "mud_density": 1800.0}})
    code, out, err = drillcosim("estimate", "direct", str(wrong), str(measurements), "--json", *CELLS)
    assert code == 0, err
    given = json.loads(out)
    nominal = json.loads(drillcosim("estimate", "direct", str(scenario), str(measurements), "--json", *CELLS).stdout)
    assert given["friction_weight"] < 0.0 < nominal["friction_weight"]
    assert given["intrinsic_energy_mpa"] == pytest.approx(nominal["intrinsic_energy_mpa"], rel=1e-9)
    assert any("static description" in w for w in given["warnings"]) and nominal["warnings"] == []


def test_swd_refuses_a_record_of_another_bit_position(files, tmp_path):
    scenario, measurements, record_path, _ = files
    record = SwdRecord.load(record_path)
    elsewhere = BitPosition(record.bit.x + 50.0, record.bit.tvd, record.bit.inclination)
    moved = tmp_path / "moved.npz"
    with moved.open("wb") as f:
        SwdRecord(record.data, record.receiver_x, record.t0, record.dt, elsewhere).save(f)
    _fails(
        drillcosim("estimate", "swd", str(scenario), str(measurements), str(moved), *CELLS),
        "the SWD record's bit is at departure",
    )


@pytest.mark.parametrize(("end", "side"), [(1900.0, "before"), (2500.0, "past")])
def test_a_survey_must_end_at_the_bit(files, tmp_path, end, side):
    _, measurements, _, data = files
    survey = {**data["survey"], "md": [*data["survey"]["md"][:-1], end]}
    path = write_scenario(tmp_path / "survey.toml", {**data, "survey": survey})
    _fails(
        drillcosim("reconstruct", str(path), str(measurements), "-o", str(tmp_path / "b.csv")),
        f"m {side} the bit at 2000 m",
    )


def test_simulate_checks_the_geophones_before_the_run(files, tmp_path):
    _, _, _, data = files
    no_vp = write_scenario(tmp_path / "novp.toml", {**data, "rock": {"name": "my shale", "intrinsic_energy": 57e6}})
    _fails(
        drillcosim("simulate", str(no_vp), "-o", str(tmp_path / "m.csv"), "--swd-out", str(tmp_path / "r.npz")),
        "[rock] has no vp and vs",
    )
    assert not (tmp_path / "m.csv").exists()


@pytest.mark.parametrize(
    ("edit", "fragment"),
    [
        (lambda lines: [*lines[:5], lines[5] + ",7", *lines[6:]], "m.csv:6: 6 fields, the header has 5"),
        (lambda lines: [*lines[:9], "0.008,nan,0.02,1,2", *lines[10:]], "m.csv:10: top_force = nan: allowed finite"),
    ],
    ids=["extra field", "nan"],
)
def test_measurement_rows_are_checked_with_their_line(files, tmp_path, edit, fragment):
    scenario, measurements, _, _ = files
    path = tmp_path / "m.csv"
    path.write_text("\n".join(edit(measurements.read_text().splitlines())) + "\n")
    _fails(drillcosim("reconstruct", str(scenario), str(path), "-o", str(tmp_path / "b.csv")), fragment)


def test_option_errors_blame_the_option(files, tmp_path):
    scenario, measurements, _, _ = files
    result = drillcosim(
        "reconstruct", str(scenario), str(measurements), "-o", str(tmp_path / "b.csv"), "--kernel-cells", "0"
    )
    assert result.returncode == 2 and "--kernel-cells 0: allowed an integer >= 2" in result.stderr


def test_an_unwritable_output_is_named_plainly(files, tmp_path):
    scenario, measurements, _, _ = files
    blocker = tmp_path / "file"
    blocker.write_text("")
    _fails(
        drillcosim("reconstruct", str(scenario), str(measurements), "-o", str(blocker / "b.csv")),
        f"{blocker}: cannot write results there: it is a file, not a directory",
    )


def test_bit_lift_off_is_reported(tmp_path):
    data = small_data(duration=3.0, cells=100, overrides={"input.amplitude": 60e3})
    scenario = write_scenario(tmp_path / "lift.toml", data)
    result = drillcosim("run", str(scenario), "-o", str(tmp_path / "run"))
    assert result.returncode == 0
    assert "warning: the bit pulls on the rock from t =" in result.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["bit_lift_off"]["value"] is True and summary["bit_lift_off_time"]["value"] > 0.0


@pytest.mark.parametrize(
    ("command", "option"),
    [
        (("reconstruct", "-o", "b.csv"), ("--calibration-band", "0.5", "10")),
        (("reconstruct", "-o", "b.csv"), ("--calibration-period", "2")),
        (("estimate direct",), ("--calibration-uncertainty", "0.1")),
    ],
)
def test_a_calibration_option_without_calibrate_is_refused(files, tmp_path, command, option):
    scenario, measurements, _, _ = files
    action, *rest = command
    args = [
        *action.split(),
        str(scenario),
        str(measurements),
        *(str(tmp_path / r) if r.endswith(".csv") else r for r in rest),
    ]
    _fails(drillcosim(*args, *option, *CELLS), f"{option[0]} is given without --calibrate: allowed with --calibrate")
    assert not (tmp_path / "b.csv").exists()


@pytest.mark.parametrize(
    ("band", "fragment"),
    [
        (
            ("1", "20"),
            "--calibration-band 1 20: allowed 0 < LOW < HIGH (Hz) with LOW at most min(HIGH, 2 Hz) / 4; "
            "here at most 0.5 Hz (the first fits, from the scenario's well, need 2 octaves of lines below 2 Hz)",
        ),
        (
            ("0.3", "1"),
            "--calibration-band 0.3 1: allowed 0 < LOW < HIGH (Hz) with LOW at most min(HIGH, 2 Hz) / 4; "
            "here at most 0.25 Hz",
        ),
        (("5", "1"), "--calibration-band 5 1: allowed 0 < LOW < HIGH (Hz)"),
        (("0", "20"), "--calibration-band 0 20: allowed 0 < LOW < HIGH (Hz)"),
        (("nan", "20"), "--calibration-band nan 20: allowed 0 < LOW < HIGH (Hz)"),
    ],
)
def test_a_calibration_band_the_calibration_cannot_start_in_is_refused_first(files, tmp_path, band, fragment):
    """Before any file is read (the measurements here do not exist): a band whose low end leaves the first fits less
    than two octaves of lines below 2 Hz (or HIGH), and a band that is no band. Such a band used to reach the
    calibrator after the files were read, whose first band then ended a decade above LOW (10 Hz for LOW = 1 Hz), too
    high for the first fits from the given well, or was refused there."""
    scenario, _, _, _ = files
    missing = tmp_path / "missing.csv"
    args = ("reconstruct", str(scenario), str(missing), "-o", str(tmp_path / "b.csv"), "--calibrate")
    _fails(drillcosim(*args, "--calibration-band", *band, *CELLS), fragment)
    assert not (tmp_path / "b.csv").exists()
