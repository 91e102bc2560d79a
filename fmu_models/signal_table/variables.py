"""The SignalTable FMU's variables: the single source of truth (the generator makes the C header and
the model descriptions of them, as for every model: :mod:`fmu_models.generate`).

A table player with one output, ``value``: the table of its resource file at the current time
(:mod:`fmu_models.signal_table.table`). The output has no unit of its own: it is the table's, which
the SSP export writes in the connector it feeds (docs/ssp.md).
"""

from __future__ import annotations

from fmu_models.variable_table import Variable

MODEL_IDENTIFIER = "SignalTable"
#: The most rows a table may have (the generated header's ST_MAX_ROWS): 10^8 rows are 1.6 GB of doubles.
MAX_ROWS = 100_000_000
#: A row counts as reached this long (s) before its time (the generated header's ST_TIME_TOLERANCE), so that a
#: communication point that is a row's time to round-off gets that row's value; rows must lie more than twice
#: this apart (:data:`ROW_SPACING`), or a point at one row's time would already reach the next.
TIME_TOLERANCE = 1e-9
#: The least spacing (s) of two rows' times: 2 :data:`TIME_TOLERANCE` (the generated header's ST_ROW_SPACING).
ROW_SPACING = 2 * TIME_TOLERANCE
#: The table's name in the FMU's ``resources/`` (model.c's ST_TABLE_FILE), written by :mod:`.table`.
TABLE_FILE = "table.csv"
#: The units of the variables (as :data:`fmu_models.drillstring.variables.UNITS`): the table's times.
UNITS = {"s": ({"s": 1}, None)}

VARIABLES: tuple[Variable, ...] = (
    Variable(
        "value",
        "Real",
        "output",
        "continuous",
        None,
        "The table's value at the current time: linear between rows, or held when held is true; the "
        "first row's value before the table, the last row's after it",
        "VALUE",
    ),
    Variable(
        "held",
        "Boolean",
        "parameter",
        "fixed",
        False,
        "Between rows: false linear, true held (each row's value from its time until the next row's)",
        "HELD",
        initial="exact",
    ),
    Variable(
        "rows",
        "Integer",
        "calculatedParameter",
        "fixed",
        None,
        "Rows of the table read from resources/table.csv",
        "ROWS",
        initial="calculated",
    ),
    Variable(
        "first_time",
        "Real",
        "calculatedParameter",
        "fixed",
        None,
        "Time of the table's first row, the simulation's time",
        "FIRST_TIME",
        unit="s",
        initial="calculated",
    ),
    Variable(
        "last_time",
        "Real",
        "calculatedParameter",
        "fixed",
        None,
        "Time of the table's last row, the simulation's time",
        "LAST_TIME",
        unit="s",
        initial="calculated",
    ),
)
