"""The SignalTable model as the generator and the builder see it (:class:`fmu_models.spec.ModelSpec`)."""

from __future__ import annotations

from pathlib import Path

from fmu_models.signal_table import variables
from fmu_models.spec import ModelSpec


def capabilities() -> list[str]:
    """The documentation's "Capabilities" paragraphs."""
    return [
        "Plays a table of (time, value) rows from its resources/table.csv as its one output, value: linear "
        "between rows or held (parameter held), the first row's value before the table and the last row's "
        "after it. It has no inputs: a co-simulation that carries its input signals as FMUs (an SSP "
        "package) connects value to the input it drives.",
        "The output at a communication point that is a row's time to within 1e-9 s is that row's value "
        "exactly, so a master stepping at the table's own spacing gets the rows as written.",
    ]


def limits() -> list[tuple[str, list[str]]]:
    """The documentation's "Limits" parts."""
    return [
        (
            "Table",
            [
                f"1 to {variables.MAX_ROWS} rows, times strictly increasing by more than "
                f"{variables.ROW_SPACING:g} s, in s of the simulation's time; lines of at most 511 characters "
                "(blank lines are skipped). The table is read when the FMU is initialized: a file edited in resources/ "
                "before then is the table played.",
                "The output has no unit of its own: it is the table's.",
            ],
        )
    ]


SPEC = ModelSpec(
    identifier=variables.MODEL_IDENTIFIER,
    directory=Path(__file__).resolve().parent,
    model_files=("model.c", "model.h"),
    variables=variables.VARIABLES,
    units=variables.UNITS,
    description=(
        "A table player: its one output is a table of (time, value) rows from resources/table.csv, linear "
        "between rows or held; the source of an input signal in an SSP package of a drillcosim scenario."
    ),
    c_prefix="ST",
    c_constants=(
        ("MAX_ROWS", variables.MAX_ROWS, "the most rows of a table"),
        ("TIME_TOLERANCE", variables.TIME_TOLERANCE, "s: a row is reached this long before its time"),
        ("ROW_SPACING", variables.ROW_SPACING, "s: the least spacing of two rows' times"),
    ),
    default_experiment=(0.0, 1.0, 0.001),
    variables_note="The output has the unit of the table; time in s, the simulation's.",
    capabilities=capabilities,
    limits=limits,
    resources=(variables.TABLE_FILE,),
)
