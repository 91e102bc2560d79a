"""The calibration where a user meets it: the ``prbs`` input, ``--calibrate`` on ``reconstruct`` and ``estimate``,
``[estimators.calibration]`` in a scenario. Noise-free records of the FMU; the well given is off by up to 10 %."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from cli_harness import in_process as drillcosim

from cosim.run.analysis import calibrated_well
from cosim.run.simulation import simulate
from cosim.scenarios.loader import paper_case, paper_rocks, parse_scenario
from cosim.scenarios.schema import SchemaError
from cosim.studies.mismatch.paper import scenario_with_well
from cosim.studies.mismatch.user import CALIBRATION_DRIVE, calibration_scenario
from cosim.studies.mismatch.wells import perturbed_well
from estimators.reconstruction import BitReconstructor
from scenario_helpers import small_data, write_scenario

SANDSTONE = paper_rocks()["sandstone"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A wrong well's scenario file; the true well's calibration record (the PRBS, 102 s) and drilling record
    (Table 3's 1 Hz drive, 20 s), noise-free, written by ``drillcosim simulate``."""
    out = tmp_path_factory.mktemp("calibrate")
    truth = small_data(duration=20.0, cells=500)
    del truth["sensors"]
    drilling = write_scenario(out / "truth.toml", truth)
    calibration = write_scenario(out / "prbs.toml", calibration_scenario(parse_scenario(truth)).data)
    for scenario, name in ((drilling, "sine.csv"), (calibration, "prbs.csv")):
        result = drillcosim("simulate", str(scenario), "-o", str(out / name))
        assert result.returncode == 0, result.stderr
    wrong = perturbed_well(paper_case().well, 0.1, np.random.default_rng(4))
    given = write_scenario(out / "given.toml", scenario_with_well(paper_case(), wrong).data)
    return given, out / "sine.csv", out / "prbs.csv", wrong


def _bit_factor(well) -> float:
    """Algorithm 2's eps of a well whose bit is ``well``'s, relative to the truth's: eps = K omega / (a zeta)."""
    true = paper_case().well.bit
    return (well.bit.omega / true.omega) / (well.bit.radius * well.bit.zeta / (true.radius * true.zeta))


def test_estimate_direct_with_a_calibrated_well(files):
    """Given a well 10 % off, Algorithm 2 is ruined; calibrated on the PRBS record it gives the truth up to the
    bit's a, zeta, omega (which no top signal sees), within 2 %."""
    given, sine, prbs, wrong = files
    plain = drillcosim("estimate", "direct", str(given), str(sine), "--json")
    assert plain.returncode == 0, plain.stderr
    assert abs(json.loads(plain.stdout)["intrinsic_energy_mpa"] / 57.0 - 1.0) > 0.3
    calibrated = drillcosim(
        "estimate",
        "direct",
        str(given),
        str(sine),
        "--json",
        "--calibrate",
        str(prbs),
        "--calibration-uncertainty",
        str(0.1 / math.sqrt(3)),
    )
    assert calibrated.returncode == 0, calibrated.stderr
    out = json.loads(calibrated.stdout)
    assert out["intrinsic_energy_mpa"] == pytest.approx(57.0 * _bit_factor(wrong), rel=0.02)
    travel = out["calibration"]["parameters"]["travel_time[1]"]
    assert travel["calibrated"] == pytest.approx(paper_case().well.sections[0].travel_time, rel=1e-3)
    assert travel["identified"] and out["calibration"]["cost_ratio"] < 3.0


def test_reconstruct_calibrates_on_the_measurements_themselves(files, tmp_path):
    given, _, prbs, _ = files
    result = drillcosim("reconstruct", str(given), str(prbs), "-o", str(tmp_path / "bit.csv"), "--calibrate")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert re.match(r"calibration: \d periods of 10.22 s after \d+\.\d s \(the start-up transient", lines[0])
    travel = next(re.match(r"\s+travel_time\[1\]\s+\S+ -> (\S+) s", line) for line in lines if "travel_time[1]" in line)
    assert float(travel.group(1)) == pytest.approx(paper_case().well.sections[0].travel_time, rel=1e-3)
    assert any(line.startswith("  not seen by the top signals: the bit's radius, zeta, omega") for line in lines)
    assert any("Q_ac" in line for line in lines) and (tmp_path / "bit.csv").exists()


def test_a_record_too_short_or_not_periodic_is_a_one_line_error(files, tmp_path):
    given, sine, _, _ = files
    result = drillcosim("estimate", "direct", str(given), str(sine), "--calibrate")
    assert result.returncode == 1
    assert result.stderr.startswith(f"drillcosim: error: --calibrate {sine}: the record is 20 s long: allowed at least")
    assert "start-up transient" in result.stderr


def test_with_torsion_the_calibrations_eps_is_at_the_bits_own_speed(fmu_path):
    """The calibration fits K = a zeta eps / omega; with torsion the bit turns with the string (here at the top
    drive's 20 rad/s, the axial model's bit.omega being 5), so its eps is K times that speed: within 2 % of
    sandstone's (measured -1.4 %), where bit.omega gave a quarter of it. The same in the main job, from the top
    drive's setpoint; on its record (``--calibrate``), from the top's measured rotation. (At 5 and 10 rad/s the
    bit's rotation couples into the axial motion enough that the axial calibration's model does not fit a
    noise-free record: refused, data cost 95.7 and 10.7 times the noise's.)"""
    truth = small_data(duration=20.0, cells=500, overrides={"torsion": {"enabled": True}, "top_drive": {"speed": 20.0}})
    del truth["sensors"]
    job = parse_scenario({**calibration_scenario(parse_scenario(truth)).data, "estimators": {"calibration": {}}})
    result = simulate(job, fmu_path)
    assert result.record["calibration"].intrinsic_energy_ == pytest.approx(57e6, rel=0.02)
    record = result.measurements()
    assert "top_angular_velocity" in record
    _, calibrator, _ = calibrated_well(job.well, record, {}, None, "the run's record")
    assert calibrator.intrinsic_energy_ == pytest.approx(57e6, rel=0.02)


def test_the_main_job_calibrates_before_its_record_estimators(fmu_path):
    data = calibration_scenario(parse_scenario(small_data(cells=500))).data
    data = {
        **{k: v for k, v in data.items() if k != "sensors"},
        "estimators": {"calibration": {"uncertainty": 0.05}, "record": {}},
    }
    result = simulate(parse_scenario(data, "calibrated job"), fmu_path)
    calibrator = result.record["calibration"]
    figures = result.summary()
    assert figures["calibration_travel_time[1]"][0] == pytest.approx(0.35, rel=1e-3)
    assert figures["calibration_not_identified"][0] == calibrator.not_identified_
    assert calibrator.period_ == pytest.approx((2 ** CALIBRATION_DRIVE["register"] - 1) * CALIBRATION_DRIVE["clock"])
    t, measured = result.signals["t"], result.measured
    expected = BitReconstructor(calibrator.well_).fit(t).reconstruct(t, measured["top_force"], measured["top_velocity"])
    np.testing.assert_array_equal(result.record["record"].bit_force, expected.bit_force)


def test_the_main_job_calibrates_at_a_step_that_does_not_divide_the_drive(fmu_path):
    """At a 1.024 ms communication step the PRBS's 10.22 s are 9980.47 samples: the job gives the calibrator that
    period and it calibrates (it was refused: "allowed a whole number of samples"), the top section's travel time
    to 1e-3 as at 1 ms."""
    step = 1.024e-3
    data = calibration_scenario(parse_scenario(small_data(cells=500))).data
    data = {
        **{k: v for k, v in data.items() if k != "sensors"},
        "estimators": {"calibration": {"uncertainty": 0.05}},
        "simulation": {**data["simulation"], "step": step, "duration": round(102.2 / step) * step},
    }
    result = simulate(parse_scenario(data, "calibrated job"), fmu_path)
    calibrator = result.record["calibration"]
    assert calibrator.period_ == pytest.approx((2 ** CALIBRATION_DRIVE["register"] - 1) * CALIBRATION_DRIVE["clock"])
    assert result.summary()["calibration_travel_time[1]"][0] == pytest.approx(0.35, rel=1e-3)


@pytest.mark.parametrize(
    ("table", "fragment"),
    [
        ({"band": [20.0, 1.0]}, "band = [20.0, 1.0]"),
        ({"uncertainty": 2.0}, "uncertainty = 2.0 is out of range"),
        ({"period": 10.0}, "unknown key 'period'"),
    ],
)
def test_bad_calibration_tables_name_the_key(table, fragment):
    with pytest.raises(SchemaError) as error:
        parse_scenario(small_data(overrides={"estimators": {"calibration": table}}))
    assert fragment in str(error.value)


@pytest.mark.parametrize(
    ("drive", "fragment"),
    [
        ({"ramp": 0.05}, "ramp = 0.05 is out of range: allowed 0 to the clock"),
        ({"register": 30}, "register = 30 is out of range"),
        ({"clock": 0.0}, "clock = 0.0 is out of range"),
    ],
)
def test_bad_prbs_inputs_name_the_key(drive, fragment):
    inp = {**CALIBRATION_DRIVE, "mean": -855e3, **drive}
    with pytest.raises(SchemaError) as error:
        parse_scenario(small_data(overrides={"input": inp}))
    assert fragment in str(error.value)
