"""The SignalTable FMU plays its resources/table.csv: linear or held, rows reached to round-off, bad tables refused."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract

from fmu_harness import open_slave
from fmu_models.build import build_fmu, validate_fmu_file
from fmu_models.signal_table.spec import SPEC
from fmu_models.signal_table.table import TABLE_FILE, build_signal_table, table_text

TIMES = [0.0, 1.0, 2.0]
VALUES = [1.0, 3.0, 2.0]


def played(fmu, times):
    """The FMU's value at each of ``times`` (the first the start), stepping from one to the next."""
    slave = open_slave(extract(str(fmu)), start_time=times[0])
    out = [slave.get("value")[0]]
    for t, t_next in zip(times[:-1], times[1:]):
        slave.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        out.append(slave.get("value")[0])
    slave.fmu.terminate()
    slave.fmu.freeInstance()
    return np.array(out)


@pytest.mark.parametrize("held", [False, True])
def test_the_table_is_played_linear_or_held_with_its_end_values_outside(held):
    times = np.arange(0.0, 3.01, 0.25)
    expected = (
        np.array(VALUES)[np.searchsorted(TIMES, times, side="right") - 1] if held else np.interp(times, TIMES, VALUES)
    )
    assert np.array_equal(played(build_signal_table(TIMES, VALUES, held), times), expected)


def test_before_the_first_row_the_first_value_is_held():
    assert list(played(build_signal_table([1.0, 2.0], [5.0, 7.0]), [0.0, 0.5, 1.0, 1.5])) == [5.0, 5.0, 5.0, 6.0]


@pytest.mark.parametrize("held", [False, True])
def test_a_communication_point_that_is_a_row_to_round_off_gets_that_row_exactly(held):
    """Rows at n / 10 s; a master's points n 0.1 (3 * 0.1 = 0.30000000000000004 > 0.3) are the rows' to round-off."""
    n = np.arange(11)
    values = 1.0 + n**2
    points = n * 0.1
    assert not np.array_equal(points, n / 10)  # the case: some points differ from their row's time by an ulp
    assert np.array_equal(played(build_signal_table(n / 10, values, held), points), values)


def test_the_calculated_parameters_give_the_table_read():
    slave = open_slave(extract(str(build_signal_table(TIMES, VALUES))))
    assert slave.fmu.getInteger([slave.vr["rows"]]) == [3]
    assert slave.get("first_time", "last_time") == [0.0, 2.0]


def _refused(table: bytes) -> str:
    """The error messages of an FMU whose resources/table.csv is ``table``, at its initialization."""
    fmu = build_fmu(model=SPEC, resources={TABLE_FILE: table})
    slave = open_slave(extract(str(fmu)), initialize=False)
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        slave.fmu.exitInitializationMode()
    return slave.errors()


@pytest.mark.parametrize(
    "table, message",
    [
        (b"t,value\n0,1\n2,3\n1,4\n", "resources/table.csv line 4: t = 1 s (allowed: more than 2e-09 s after 2 s"),
        # rows 1e-10 s apart: the value at the first row's time was the second's (a row is reached 1e-9 s early)
        (b"t,value\n0,5\n0.5,5\n0.5000000001,100\n", "line 4: t = 0.50000000010000001 s (allowed: more than 2e-09"),
        (b"t,value\n0,1\n1,nan\n", "resources/table.csv line 3: expected two finite numbers"),
        (b"t,value\n0,1\n1\n", "resources/table.csv line 3: expected two finite numbers"),
        (b"time,value\n0,1\n", "resources/table.csv line 1: expected the header 't,value'"),
        (b"t,values_wrong\n0,1\n", "resources/table.csv line 1: expected the header 't,value' alone"),
        (b"t,value\n0," + b"1" * 600 + b"\n", "resources/table.csv line 2: longer than 511 characters"),
        (b"t,value\n", "resources/table.csv: no rows"),
    ],
    ids=["decreasing", "too close", "nan", "one number", "header", "header prefix", "long line", "empty"],
)
def test_a_bad_table_is_an_error_naming_its_line(table, message):
    assert message in _refused(table)


def test_blank_lines_and_a_line_of_511_characters_are_read():
    """An editor's trailing blank line is skipped (it was refused as 'expected two finite numbers'), and a row of
    exactly the 511 characters allowed is read whole."""
    row = b"1," + b"0" * 507 + b"2"  # 511 characters: the value 2
    fmu = build_fmu(model=SPEC, resources={TABLE_FILE: b"t,value\n0,1\n\n" + row + b"\n\n"})
    slave = open_slave(extract(str(fmu)))
    slave.fmu.doStep(0.0, 1.0)
    assert slave.fmu.getReal([slave.vr["value"]]) == [2.0]


@pytest.mark.parametrize(
    "times, values, message",
    [
        ([0.0, 1.0, 1.0], [1.0, 2.0, 3.0], "signal table row 3: t = 1.0 s"),
        ([0.0, 0.5, 0.5000000001], [5.0, 5.0, 100.0], "signal table row 3: t = 0.5000000001 s"),
        ([0.0, float("inf")], [1.0, 2.0], "signal table row 2"),
        ([0.0, 1.0], [1.0], "2 times and 1 values"),
    ],
)
def test_table_text_refuses_what_the_fmu_would(times, values, message):
    with pytest.raises(ValueError, match=message):
        table_text(times, values)


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_the_fmu_validates(fmi_version):
    fmu = build_fmu(fmi_version=fmi_version, model=SPEC, resources={TABLE_FILE: table_text(TIMES, VALUES)})
    assert validate_fmu_file(fmu, fmi_version) == []


def test_an_fmu_state_restores_the_time_and_so_the_value():
    slave = open_slave(extract(str(build_signal_table(TIMES, VALUES))))
    slave.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)
    state = slave.fmu.getFMUState()
    slave.fmu.doStep(currentCommunicationPoint=0.5, communicationStepSize=1.0)
    assert slave.get("value") == [2.5]
    slave.fmu.setFMUState(state)
    assert slave.get("value") == [2.0]
    slave.fmu.doStep(currentCommunicationPoint=0.5, communicationStepSize=0.5)
    assert slave.get("value") == [3.0]
    slave.fmu.freeFMUState(state)
