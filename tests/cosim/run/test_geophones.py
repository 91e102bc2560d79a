"""One rule for the geophones' record of a run (``[estimators.swd]`` and ``simulate --swd-out``): the true bit
force of the run's last window, through the rock at the bit then; a formation change inside the window refused."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from cosim.cli import main
from cosim.run.geophones import GeophoneArray, recorded_rock, swd_window
from cosim.run.report import write_scenario_record
from cosim.run.simulation import simulate
from cosim.scenarios.loader import load_scenario, paper_rocks
from estimators.rock_relations import intrinsic_energy_from_vp
from estimators.swd import BitPosition, SwdRecord

#: The default scenario shortened: granite, sandstone from 2 s, 14 s at 100 cells, noise-free, no estimators.
SHORT = {
    "simulation.duration": 14.0,
    "simulation.cells": 100,
    "rock.changes.1.time": 2.0,
    "estimators": {},
    "sensors": {},
}


def test_the_record_carries_the_rock_at_the_bit_over_its_window():
    sandstone, granite = paper_rocks()["sandstone"], paper_rocks()["granite"]
    scenario = load_scenario().with_overrides(SHORT)
    assert swd_window(scenario) == 10.0
    assert recorded_rock(scenario, 10.0) == (sandstone.vp, sandstone.vs)
    later = scenario.with_overrides({"rock.changes.1.time": 100.0})  # after the run's end: the bit never gets there
    assert recorded_rock(later, 10.0) == (granite.vp, granite.vs)
    with pytest.raises(
        ValueError,
        match=r"the last 13 s of the run \(1 to 14 s\), holds the formation change at "
        r"2 s \(\[\[rock.changes\]\]\): allowed a span in one rock: "
        r"\[estimators.swd\] window <= 12 s",
    ):
        recorded_rock(scenario, 13.0)


def test_simulate_writes_the_record_of_the_last_window_through_the_rock_there(fmu_path, tmp_path, capsys):
    settings = (
        "simulation.duration=14.0",
        "simulation.cells=100",
        "rock.changes.1.time=2.0",
        "estimators={}",
        "sensors={}",
    )  # SHORT
    assert (
        main(
            [
                "simulate",
                "default",
                "-o",
                str(tmp_path / "m.csv"),
                "--swd-out",
                str(tmp_path / "swd.npz"),
                *[arg for setting in settings for arg in ("--set", setting)],
            ]
        )
        == 0
    )
    written = SwdRecord.load(tmp_path / "swd.npz")
    scenario = load_scenario().with_overrides(SHORT)
    result = simulate(scenario, fmu_path)
    sandstone = paper_rocks()["sandstone"]
    last = result.signals["bit_force"][-10001:]  # the last 10 s at 1 ms
    expected = GeophoneArray().record(BitPosition.of_well(scenario.well), sandstone.vp, sandstone.vs, last, 1e-3)
    np.testing.assert_allclose(written.data, expected.data, rtol=1e-12, atol=1e-12 * np.abs(expected.data).max())


def test_the_runs_geophones_follow_the_same_rule(fmu_path):
    granite = paper_rocks()["granite"]
    scenario = load_scenario().with_overrides(
        {**SHORT, "rock.changes.1.time": 100.0, "estimators": {"swd": {"window": 5.0}}}
    )
    assert simulate(scenario, fmu_path).record["swd"].vp == granite.vp


def test_a_formation_change_inside_the_window_is_refused_before_the_run(tmp_path, capsys):
    assert (
        main(
            [
                "simulate",
                "default",
                "-o",
                str(tmp_path / "m.csv"),
                "--swd-out",
                str(tmp_path / "swd.npz"),
                "--set",
                "simulation.duration=14.0",
                "--set",
                "rock.changes.1.time=8.0",
            ]
        )
        == 1
    )
    assert "holds the formation change at 8 s" in capsys.readouterr().err
    assert not (tmp_path / "m.csv").exists()
    with pytest.raises(ValueError, match="holds the formation change at 8 s"):
        simulate(
            load_scenario().with_overrides(
                {**SHORT, "rock.changes.1.time": 8.0, "estimators": {"swd": {"window": 10.0}}}
            )
        )


def test_the_record_states_its_span_in_the_runs_clock(fmu_path, tmp_path):
    """The span (first, last time of the bit force recorded) is written and read back; a record without one
    (another tool's) reads as None."""
    scenario = load_scenario().with_overrides(SHORT)
    result = simulate(scenario, fmu_path)
    path = write_scenario_record(result, tmp_path / "swd.npz", snr=None)
    record = SwdRecord.load(path)
    assert record.span == (4.0, 14.0)
    bare = tmp_path / "bare.npz"
    replace(record, span=None).save(bare)
    assert SwdRecord.load(bare).span is None
    with pytest.raises(ValueError, match=r"record.span"):
        replace(record, span=(14.0, 4.0))


def _swd(tmp_path, capsys, *argv: str) -> tuple[int, dict, str]:
    code = main(["estimate", "swd", "--json", *argv])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if code == 0 else {}), err


def test_estimate_swd_takes_the_bit_force_of_the_records_span(tmp_path, capsys):
    """A 24 s record, granite then sandstone at 12 s: the gather of the last 10 s (sandstone) and the gather of
    the first 11 s' run (granite: the same run until then) each get their own rock's Vp from the same file; a
    span outside the file is refused; a record without a span over a file that changes rock is warned of."""
    settings = [
        arg
        for s in ("simulation.cells=100", "rock.changes.1.time=12.0", "estimators={}", "sensors={}")
        for arg in ("--set", s)
    ]
    assert (
        main(
            [
                "simulate",
                "default",
                "-o",
                str(tmp_path / "m.csv"),
                "--swd-out",
                str(tmp_path / "last.npz"),
                "--set",
                "simulation.duration=24.0",
                *settings,
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "simulate",
                "default",
                "-o",
                str(tmp_path / "first.csv"),
                "--swd-out",
                str(tmp_path / "first.npz"),
                "--set",
                "simulation.duration=11.0",
                *settings,
            ]
        )
        == 0
    )
    capsys.readouterr()
    rocks = paper_rocks()
    measured = str(tmp_path / "m.csv")
    for name, rock in (("last", rocks["sandstone"]), ("first", rocks["granite"])):
        code, estimate, err = _swd(tmp_path, capsys, "default", measured, str(tmp_path / f"{name}.npz"))
        assert code == 0, err
        # noise-free: (31) of the rock's Vp within 0.15 % (the whole file's bit force as wavelet: 0.25 %, 2.1 %)
        assert estimate["intrinsic_energy_mpa"] == pytest.approx(intrinsic_energy_from_vp(rock.vp) / 1e6, rel=1.5e-3)
        assert estimate["warnings"] == []
    record = SwdRecord.load(tmp_path / "last.npz")
    replace(record, span=(100.0, 110.0)).save(tmp_path / "later.npz")
    code, _, err = _swd(tmp_path, capsys, "default", measured, str(tmp_path / "later.npz"))
    assert code == 1 and "span 100 to 110 s lies outside the reconstructed bit force" in err
    replace(record, span=None).save(tmp_path / "bare.npz")
    code, estimate, err = _swd(tmp_path, capsys, "default", measured, str(tmp_path / "bare.npz"))
    assert code == 0 and len(estimate["warnings"]) == 1
    assert "states no span and the measurements change rock" in estimate["warnings"][0]


def test_simulate_refuses_an_swd_window_longer_than_the_run_before_it(tmp_path):
    from cosim.run.files import simulate_file

    short = load_scenario().with_overrides({**SHORT, "simulation.duration": 6.0, "rock.changes": []})
    with pytest.raises(
        ValueError,
        match=r"\[estimators.swd\] window = 10 s \(its default\) is out of range: allowed "
        r"at most the run's 6 s",
    ):
        simulate_file(short, tmp_path / "m.csv", swd_out=tmp_path / "swd.npz")
    assert not (tmp_path / "m.csv").exists() and not (tmp_path / "swd.npz").exists()
