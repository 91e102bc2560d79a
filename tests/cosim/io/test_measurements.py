"""Measurement files and timed records (cosim.io.measurements): the one reader of timed CSV records, and the
warning of a measured top signal that holds one value over a stretch."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.io.measurements import HOLD_MIN_SAMPLES, HOLD_MIN_TRAVEL, hold_warnings, read_measurements, read_record
from scenario_helpers import paper_well

DT = 1e-3
TOP = ("top_force", "top_velocity")


def test_a_timed_record_is_read_with_its_declared_unit_and_its_interval_checked(tmp_path):
    """The checks a scenario's CSV signal gets are the measurement file's: the unit the header declares, the
    sample interval of an undeclared t against the well, the time column named."""
    (tmp_path / "ms.csv").write_text("t[ms],top_force\n0,1\n1,2\n2,3\n")
    record = read_record(tmp_path / "ms.csv", ("top_force",), paper_well())
    assert record["t"].tolist() == [0.0, 1e-3, 2e-3] and record["top_force"].tolist() == [1.0, 2.0, 3.0]
    (tmp_path / "bare.csv").write_text("t,top_force\n0,1\n1,2\n2,3\n")
    with pytest.raises(ValueError, match=r"bare.csv: t: sample interval 1 s is implausible .* in ms\?"):
        read_record(tmp_path / "bare.csv", ("top_force",), paper_well())
    (tmp_path / "no_time.csv").write_text("time,top_force\n0,1\n1,2\n")
    with pytest.raises(ValueError, match="no_time.csv: header time,top_force lacks the time column"):
        read_record(tmp_path / "no_time.csv", ("top_force",))


def test_a_measurement_file_reads_as_the_timed_record_of_its_columns(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("t (ms),top_force,top_velocity,other\n0,1,0.1,9\n1,2,0.2,9\n")
    assert {k: v.tolist() for k, v in read_measurements(path).items()} == {
        "t": [0.0, 1e-3],
        "top_force": [1.0, 2.0],
        "top_velocity": [0.1, 0.2],
    }


def noisy_record(seconds: float = 6.0, seed: int = 0) -> dict[str, np.ndarray]:
    """Hook load and hook speed as a rig measures them: a 1 Hz drive and white noise, at 1 kHz."""
    rng = np.random.default_rng(seed)
    t = np.arange(round(seconds / DT) + 1) * DT
    drive = np.sin(2.0 * math.pi * t)
    return {
        "t": t,
        "top_force": -855e3 + 4e3 * drive + 1.5e3 * rng.standard_normal(t.size),
        "top_velocity": 0.02 + 0.01 * drive + 5e-3 * rng.standard_normal(t.size),
    }


def held(record: dict[str, np.ndarray], names: tuple[str, ...], start: float, samples: int) -> dict:
    """``record`` with ``names`` stuck at their value at ``start`` (s) for ``samples`` samples."""
    out = {k: v.copy() for k, v in record.items()}
    first = round(start / DT)
    for name in names:
        out[name][first : first + samples] = out[name][first]
    return out


#: The shortest hold warned of on the paper's well at 1 kHz (HOLD_MIN_TRAVEL of its travel time, in samples).
SHORTEST = max(HOLD_MIN_SAMPLES, math.ceil(HOLD_MIN_TRAVEL * paper_well().travel_time / DT - 1e-9))


@pytest.mark.parametrize("name", ["top_force", "top_velocity"])
def test_a_stuck_top_signal_is_warned_naming_the_column_its_start_and_length(name):
    record = noisy_record()
    assert hold_warnings(record, paper_well()) == []
    (line,) = hold_warnings(held(record, (name,), 2.5, 400), paper_well())
    value = record[name][round(2.5 / DT)]
    assert line.startswith(f"{name} holds {value:.6g} ") and "for 0.4 s (400 samples) from t = 2.5 s," in line
    assert "stuck" in line and "\n" not in line
    assert hold_warnings(held(record, (name,), 2.5, SHORTEST), paper_well())
    assert hold_warnings(held(record, (name,), 2.5, SHORTEST - 1), paper_well()) == []


def test_a_gap_filled_in_every_column_is_warned_for_each_and_the_longest_stretch_named():
    record = held(held(noisy_record(), TOP, 1.0, 300), TOP, 4.0, 800)
    lines = hold_warnings(record, paper_well())
    assert [line.split()[0] for line in lines] == list(TOP)
    shortest = HOLD_MIN_TRAVEL * paper_well().travel_time
    assert all(
        f"for 0.8 s (800 samples) from t = 4 s (and 1 more stretches of >= {shortest:.3g} s)" in line for line in lines
    )


def round_off_steady(t: np.ndarray, value: float, swing: float) -> np.ndarray:
    """A noise-free signal as a simulator writes it: ``value`` in a steady state to 3 s, off by a few ulp at each
    sample (round-off) and, by chance, one value over 60 samples from 0.5 s; then moving (a 1 Hz sine of
    ``swing``)."""
    rng = np.random.default_rng(1)
    signal = value + np.spacing(value) * rng.integers(-2, 3, t.size)
    signal[500:560] = signal[500]
    return np.where(t < 3.0, signal, value + swing * np.sin(2.0 * math.pi * (t - 3.0)))


def test_signals_that_repeat_values_by_design_are_not_judged():
    """A noise-free run's imposed constant or stepped top force (the other signal then stands within its 16-bit
    step in steady drilling), a PRBS's levels, a column quantised coarser than its change per sample; a record that
    begins with its steady state (no earlier value to hold); a noise-free pair whose steady state changes by
    round-off only, one value repeated by chance (no white noise above its resolution: no sensor to stick)."""
    well, record = paper_well(), noisy_record()
    t = record["t"]
    steady = 0.02 + 1e-4 * np.where(t < 3.0, 0.0, np.sin(2.0 * math.pi * t))  # steady, then moving
    step = np.ptp(steady) / 2**16
    cases = {
        "constant force": {
            "t": t,
            "top_force": np.full(t.size, -855e3),
            "top_velocity": np.round(steady / step) * step,
        },
        "stepped force": {"t": t, "top_force": np.where(t < 3.0, -855e3, -845e3), "top_velocity": steady},
        "prbs": {"t": t, "top_force": -855e3 + 2.5e3 * np.sign(np.sin(7.3 * t) + 0.2), "top_velocity": steady},
        "coarse": {"t": t, "top_force": np.round(record["top_force"] / 2e4) * 2e4, "top_velocity": steady},
        "steady start": held(record, ("top_velocity",), 0.0, 330),
        "noise-free, round-off": {
            "t": t,
            "top_torque": round_off_steady(t, 5019.8855352006658, 200.0),
            "top_angular_velocity": round_off_steady(t, 5.0, 0.3),
        },
    }
    for case, columns in cases.items():
        assert hold_warnings(columns, well) == [], case
