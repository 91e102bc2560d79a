"""The generated variable tables of the docs: the README's of the DrillString FMU, with the start values
of the default FMU (:func:`cosim.run.plant.default_start_values`, the paper's case),
docs/observer.md's of the Observer FMU (the start values of its variable table: a build replaces
sample_interval and torsion by its well's) and docs/ssp.md's of the SignalTable FMU. One generator,
:func:`fmu_models.generate.markdown_table`; each table sits between its markers.

    python -m tools.readme_table README.md
    python -m tools.readme_table docs/observer.md
    python -m tools.readme_table docs/ssp.md
"""

from __future__ import annotations

import sys
from pathlib import Path

from cosim.run.plant import default_start_values
from fmu_models.drillstring.spec import SPEC
from fmu_models.generate import markdown_table
from fmu_models.observer.spec import SPEC as OBSERVER
from fmu_models.signal_table.spec import SPEC as SIGNAL_TABLE

BEGIN = "<!-- fmu-variables:begin (generated: python -m tools.readme_table README.md) -->"
END = "<!-- fmu-variables:end -->"
OBSERVER_BEGIN = "<!-- observer-variables:begin (generated: python -m tools.readme_table docs/observer.md) -->"
OBSERVER_END = "<!-- observer-variables:end -->"
SIGNAL_TABLE_BEGIN = "<!-- signal-table-variables:begin (generated: python -m tools.readme_table docs/ssp.md) -->"
SIGNAL_TABLE_END = "<!-- signal-table-variables:end -->"


def variables_table() -> str:
    """The Markdown table of the default FMU's variables."""
    return markdown_table(SPEC, default_start_values())


def observer_table() -> str:
    """The Markdown table of the Observer FMU's variables."""
    return markdown_table(OBSERVER)


def signal_table_table() -> str:
    """The Markdown table of the SignalTable FMU's variables."""
    return markdown_table(SIGNAL_TABLE)


#: Each table by its markers.
TABLES = {
    (BEGIN, END): variables_table,
    (OBSERVER_BEGIN, OBSERVER_END): observer_table,
    (SIGNAL_TABLE_BEGIN, SIGNAL_TABLE_END): signal_table_table,
}


def update_readme(path: str | Path) -> None:
    """Rewrite every table between its markers in the file."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    for (begin, end), table in TABLES.items():
        if begin in text:
            head, rest = text.split(begin, 1)
            _, tail = rest.split(end, 1)
            text = f"{head}{begin}\n{table()}{end}{tail}"
    path.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    update_readme(sys.argv[1] if len(sys.argv) > 1 else "README.md")
