"""Scenario files: the default, round trip, one test per kind of error, rock changes."""

from __future__ import annotations

import tomllib
import warnings

import numpy as np
import pytest

from cosim.run.simulation import simulate
from cosim.scenarios.loader import (
    UnreachedRockChangeWarning,
    load_scenario,
    paper_case,
    paper_rocks,
    parse_scenario,
    scenario_toml,
)
from cosim.scenarios.schema import SchemaError
from scenario_helpers import paper_well, small_data, write_scenario


def test_default_is_the_papers_case_through_a_drilling_break():
    s = load_scenario()
    assert s.well == paper_well()
    rocks = paper_rocks()
    assert s.intrinsic_energy == rocks["granite"].intrinsic_energy
    assert [(c.time, c.name, c.intrinsic_energy, c.vp) for c in s.rock_changes] == [
        (20.0, "sandstone", rocks["sandstone"].intrinsic_energy, rocks["sandstone"].vp)
    ]
    assert s.data["input"] == {"kind": "sine", "mean": -855e3, "amplitude": 4e3, "frequency": 1.0, "phase": 0.0}
    assert (s.duration, s.cells, s.step) == (60.0, 500, 1e-3)
    assert {k: v.snr for k, v in s.sensors.items()} == {"top_force": 5.0, "top_velocity": 5.0}
    assert s.estimators.streaming and s.estimators.tracker and s.estimators.record
    assert not (s.estimators.network or s.estimators.swd)


def test_paper_case_has_one_rock_and_no_estimators():
    s = paper_case()
    assert s.well == paper_well() and not s.rock_changes and not s.estimators.any
    assert {k: v for k, v in s.data.items() if k not in ("rock", "estimators")} == {
        k: v for k, v in load_scenario().data.items() if k not in ("rock", "estimators")
    }


def test_a_catalogue_rock_takes_its_values_unless_given():
    data = small_data(overrides={"rock": {"name": "sand", "vs": 1000.0}})
    rock = parse_scenario(data).data["rock"]
    assert rock == {"name": "sand", "intrinsic_energy": 11e6, "vp": 2000.0, "vs": 1000.0, "density": 2000.0}
    with pytest.raises(SchemaError, match=r"\[rock\] name = 'basalt' is not a rock of the catalogue: allowed 'sand'"):
        parse_scenario(small_data(overrides={"rock": {"name": "basalt"}}))
    with pytest.raises(SchemaError, match="missing key 'intrinsic_energy'.*or name a rock of the catalogue"):
        parse_scenario(small_data(overrides={"rock": {"vp": 2000.0}}))


def test_default_amplitude_keeps_the_bit_drilling_in_every_rock(fmu_path):
    scenario = paper_case()
    for rock in paper_rocks().values():
        result = simulate(scenario.with_overrides({"rock.intrinsic_energy": rock.intrinsic_energy}), fmu_path)
        assert result.signals["bit_velocity"].min() > 0.2 * result.signals["bit_velocity"].mean() > 0, rock.name


def test_written_scenario_reloads_identically(tmp_path):
    s = load_scenario()
    path = tmp_path / "s.toml"
    path.write_text(scenario_toml(s))
    again = load_scenario(path)
    assert again.data == s.data and again.well == s.well


def check_error(tmp_path, data, *fragments):
    path = write_scenario(tmp_path / "bad.toml", data)
    with pytest.raises(SchemaError) as info:
        load_scenario(path)
    message = str(info.value)
    assert "bad.toml" in message and "\n" not in message
    for fragment in fragments:
        assert fragment in message


def test_missing_key(tmp_path):
    data = small_data()
    del data["bit"]["zeta"]
    check_error(tmp_path, data, "[bit]", "missing key 'zeta'")


def test_missing_section(tmp_path):
    data = small_data()
    del data["bha"]
    check_error(tmp_path, data, "missing section [bha]")


def test_unknown_key(tmp_path):
    data = small_data()
    data["simulation"]["celss"] = 100
    check_error(tmp_path, data, "[simulation]", "unknown key 'celss'", "allowed keys are duration, cells")


def test_unknown_section(tmp_path):
    data = small_data()
    data["drill"] = {}
    check_error(tmp_path, data, "unknown section [drill]")


@pytest.mark.parametrize(
    ("path", "value", "fragments"),
    [
        (("simulation", "cells"), 5, ("[simulation] cells = 5 is out of range", "allowed an integer >= 10")),
        (("bit", "radius"), -0.1, ("[bit] radius = -0.1 is out of range", "> 0 m")),
        (("sensors", "snr_top_force"), 0.0, ("[sensors] snr_top_force = 0.0", "> 0")),
        (("input", "frequency"), "1 Hz", ("frequency = '1 Hz' must be a number",)),
        (("simulation", "duration"), 1.0005, ("duration = 1.0005", "whole number of steps")),
    ],
)
def test_out_of_range(tmp_path, path, value, fragments):
    data = small_data()
    data[path[0]][path[1]] = value
    check_error(tmp_path, data, *fragments)


def test_section_table_error_names_the_section(tmp_path):
    data = small_data()
    data["string"]["sections"][1]["damping"] = -1.0
    check_error(tmp_path, data, "[string] sections #2: damping = -1.0 is out of range", ">= 0 1/s")


@pytest.mark.parametrize(
    ("md", "inclination", "fragment"),
    [
        ([0.0, 1000.0, 900.0], [0.0, 0.0, 30.0], "survey.md[2] = 900.0 is out of range: allowed strictly increasing"),
        ([0.0, 1000.0], [0.0], "survey.inclination = 1 is out of range: allowed 2 values"),
        ([0.0, 1000.0], [0.0, 190.0], "[survey] inclination_deg[1] = 190.0 is out of range"),
    ],
)
def test_bad_survey(tmp_path, md, inclination, fragment):
    data = small_data()
    data["survey"] = {"md": md, "inclination_deg": inclination}
    check_error(tmp_path, data, fragment)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("t,top_force\n0,1\n0.5,x\n", "in.csv:3: expected numbers"),
        ("t,hook_load\n0,1\n1,2\n", "lacks column 'top_force'"),
        ("t,top_force\n0,1\n1,2\n0.5,3\n", "time must be strictly increasing"),
        ("t,top_force\n0,1\n0,2\n", "in.csv:3: t = 0.0 s is not after 0.0 s"),
        ("t,top_force\n0,1\n", "at least 2 data rows"),
        ("t,top_force\n0,1\n1\n", "in.csv:3: 1 fields, the header has 2"),
        ("time,top_force\n0,1\n1,2\n", "lacks the time column: allowed t (s) or t[UNIT]"),
    ],
)
def test_bad_csv(tmp_path, text, fragment):
    (tmp_path / "in.csv").write_text(text)
    data = small_data()
    data["input"] = {"kind": "csv", "path": "in.csv"}
    check_error(tmp_path, data, "[input] path", fragment)


def test_missing_csv_file(tmp_path):
    data = small_data()
    data["input"] = {"kind": "csv", "path": "none.csv"}
    check_error(tmp_path, data, "none.csv: cannot read")


def test_input_kind_keys_are_checked(tmp_path):
    data = small_data()
    data["input"] = {"kind": "chirp", "mean": -855e3, "amplitude": 1e3, "f0": 0.5, "frequency": 2.0}
    check_error(tmp_path, data, "(kind \"chirp\") unknown key 'frequency'")


def test_csv_input_plays_the_file_back(tmp_path):
    (tmp_path / "in.csv").write_text("t,top_force\n0,-855000\n0.1,-850000\n")
    data = small_data()
    data["input"] = {"kind": "csv", "path": "in.csv"}
    s = load_scenario(write_scenario(tmp_path / "s.toml", data))
    assert s.top_force_source().value(0.05) == -852500.0
    assert s.top_force_source().steady_level == -852500.0


@pytest.mark.parametrize("header", ["t[ms]", "t (ms)", "t_ms"])
def test_csv_input_takes_the_time_unit_its_header_declares(tmp_path, header):
    (tmp_path / "in.csv").write_text(f"{header},top_force\n0,-855000\n1,-850000\n2,-845000\n")
    data = small_data()
    data["input"] = {"kind": "csv", "path": "in.csv"}
    source = load_scenario(write_scenario(tmp_path / "s.toml", data)).top_force_source()
    assert source.value(0.0005) == -852500.0 and source.value(0.002) == -845000.0


def test_csv_input_in_ms_without_its_unit_is_refused_naming_it(tmp_path):
    (tmp_path / "in.csv").write_text("t,top_force\n0,-855000\n1,-850000\n2,-845000\n")
    data = small_data()
    data["input"] = {"kind": "csv", "path": "in.csv"}
    check_error(tmp_path, data, "[input] path", "in.csv: t: sample interval 1 s is implausible", "in ms?", "t[ms]")


def test_not_toml(tmp_path):
    (tmp_path / "bad.toml").write_text("[bit\n")
    with pytest.raises(SchemaError, match="bad.toml: not valid TOML"):
        load_scenario(tmp_path / "bad.toml")


def test_rock_change_shows_in_the_bit_law_at_the_switch_time(fmu_path):
    switch, h = 1.0, 1e-3
    change = {"time": switch, "intrinsic_energy": 175e6}
    data = small_data(duration=2.0, cells=100, overrides={"rock.changes": [change]})
    s = parse_scenario(data)
    r = simulate(s, fmu_path)
    t, sig, bit = r.signals["t"], r.signals, s.well.bit
    # eps implied by the bit law (8): w_b = w_f + a zeta eps d
    implied = (sig["weight_on_bit"] - bit.friction_weight) / (bit.radius * bit.zeta * sig["depth_of_cut"])
    before, after = t <= switch + 1e-9, t >= switch + h - 1e-9
    # the FMU holds its inputs over a step: the step starting at the switch time uses the new rock
    np.testing.assert_allclose(implied[before], 57e6, rtol=1e-9)
    np.testing.assert_allclose(implied[after], 175e6, rtol=1e-9)
    assert sig["depth_of_cut"][after][0] < sig["depth_of_cut"][before][-1]  # the harder rock slows the bit
    assert sig["bit_velocity"][-1] < 0.5 * sig["bit_velocity"][0]


def test_rock_changes_must_be_increasing(tmp_path):
    data = small_data(
        overrides={"rock.changes": [{"time": 1.0, "intrinsic_energy": 1e7}, {"time": 0.5, "intrinsic_energy": 2e7}]}
    )
    check_error(tmp_path, data, "[[rock.changes]] time = 0.5", "strictly increasing")


def test_toml_round_trip_of_the_document():
    data = small_data(overrides={"rock.changes": [{"time": 1.0, "intrinsic_energy": 1e8}]})
    s = parse_scenario(data)
    assert tomllib.loads(scenario_toml(s)) == s.data


def test_overrides_set_values_and_create_tables():
    data = small_data()
    del data["sensors"]
    s = parse_scenario(data).with_overrides({"sensors.snr_top_velocity": 2.0, "string.sections.1.damping": 0.1})
    assert s.sensors["top_velocity"].snr == 2.0 and "top_force" not in s.sensors
    assert s.well.sections[0].damping == 0.1
    with pytest.raises(SchemaError, match="parameter 'string.sections.7.damping': no element '7'.*allowed 1 to 2"):
        s.with_overrides({"string.sections.7.damping": 0.1})
    with pytest.raises(SchemaError, match="no element '0'.*numbered from 1"):
        s.with_overrides({"string.sections.0.damping": 0.1})
    with pytest.raises(SchemaError, match=r"\[sensors\] unknown key 'snr'"):
        s.with_overrides({"sensors.snr": 2.0})


def test_an_offset_or_a_resolution_without_an_snr_makes_a_noise_free_sensor(fmu_path):
    sensors = {"offset_top_force": 5e4, "quantization_top_velocity": 1e-3}
    s = parse_scenario(small_data(0.1, overrides={"sensors": sensors}))
    force, velocity = s.sensors["top_force"], s.sensors["top_velocity"]
    assert (force.snr, force.offset, force.quantization) == (None, 5e4, 0.0)
    assert (velocity.snr, velocity.offset, velocity.quantization) == (None, 0.0, 1e-3)
    r = simulate(s, fmu_path)
    np.testing.assert_allclose(r.measured["top_force"], r.sampled["top_force"] + 5e4, rtol=0, atol=1e-6)
    np.testing.assert_allclose(r.measured["top_velocity"], np.round(r.sampled["top_velocity"] / 1e-3) * 1e-3, atol=0)
    # 0, the default, is no sensor: the scenario written back (defaults filled in) reloads to the same
    assert parse_scenario(small_data(overrides={"sensors": {"offset_top_force": 0.0}})).sensors == {}
    assert parse_scenario(s.data).sensors == s.sensors


@pytest.mark.parametrize(("start", "time"), [(0.0, -5.0), (0.0, 0.0), (3.0, 2.5)])
def test_a_rock_change_at_or_before_the_start_is_refused(tmp_path, start, time):
    data = small_data(overrides={"simulation.start_time": start, "rock.changes": [{"time": time, "name": "granite"}]})
    check_error(
        tmp_path, data, f"[[rock.changes]] #1: time = {time!r} is out of range: allowed > {start!r} s", "as [rock]"
    )
    data["rock"]["changes"][0]["time"] = start + 0.5  # just after the start: drilled from the start's state
    assert parse_scenario(data).rock_changes[0].time == start + 0.5


@pytest.mark.parametrize(
    ("start", "duration", "times", "late"),
    [(0.0, 2.0, [2.5], 1), (3.0, 2.0, [4.0, 5.001], 2), (0.0, 2.0, [1.0, 30.0, 40.0], 2)],
)
def test_a_rock_change_after_the_runs_end_is_warned_of_naming_it_and_the_end(start, duration, times, late):
    changes = [{"time": t, "name": "granite" if k % 2 == 0 else "sand"} for k, t in enumerate(times)]
    overrides = {"simulation.start_time": start, "simulation.duration": duration, "rock.changes": changes}
    with pytest.warns(UnreachedRockChangeWarning) as caught:
        scenario = parse_scenario(small_data(overrides=overrides))
    (message,) = [str(w.message) for w in caught]
    assert f"[[rock.changes]] #{late}: time = {times[late - 1]!r} s" in message
    assert f"after the run's end, {start + duration!r} s" in message
    assert f"start_time {start!r} s + duration {duration!r} s" in message
    assert ("1 later" in message) == (len(times) - late == 1)
    assert [c.time for c in scenario.rock_changes] == times  # the scenario as written


@pytest.mark.parametrize(("start", "duration"), [(0.0, 2.0), (3.0, 2.0), (0.7, 0.1)])
def test_a_rock_change_at_the_runs_end_is_reached(start, duration):
    """The end as written (0.7 + 0.1 s is 0.7999999999999999 in floating point: a change at 0.8 is at the end)."""
    end = float(f"{start + duration:.12g}")
    overrides = {"simulation.start_time": start, "simulation.duration": duration}
    data = small_data(overrides={**overrides, "rock.changes": [{"time": end, "name": "granite"}]})
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnreachedRockChangeWarning)
        assert parse_scenario(data).rock_changes[0].time == end


def test_the_default_scenario_shortened_before_its_change_warns_that_it_is_not_drilled():
    with pytest.warns(UnreachedRockChangeWarning, match=r"#1: time = 20.0 s is after the run's end, 10.0 s"):
        assert load_scenario().with_overrides({"simulation.duration": 10.0}).rock_changes[0].time == 20.0
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnreachedRockChangeWarning)
        assert load_scenario().with_overrides({"simulation.duration": 10.0, "rock.changes": []}).rock_changes == ()
        assert load_scenario().with_overrides({"simulation.duration": 20.0}).rock_changes[0].time == 20.0


@pytest.mark.parametrize(("band", "highest"), [([0.6, 20.0], 0.5), ([0.3, 1.0], 0.25)])
def test_a_calibration_band_the_calibrator_would_refuse_is_refused_when_the_file_is_read(tmp_path, band, highest):
    """Before, such a band was refused only when the calibration ran, after the scenario's simulation."""
    data = small_data(overrides={"estimators": {"calibration": {"band": band}}})
    check_error(tmp_path, data, f"[estimators.calibration] band = {band}: allowed a low end at most {highest:g} Hz")
    data["estimators"]["calibration"]["band"] = [highest, band[1]]
    assert parse_scenario(data).estimators.calibration.band == (highest, band[1])
