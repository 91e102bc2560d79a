"""The README's table of the DrillString FMU's variables, with the start values of the
default FMU (:func:`cosim.run.plant.default_start_values`, the paper's case).

    python -m tools.readme_table README.md
"""

from __future__ import annotations

import sys
from pathlib import Path

from cosim.run.plant import default_start_values
from fmu_models.drillstring.spec import SPEC
from fmu_models.generate import markdown_table

BEGIN = "<!-- fmu-variables:begin (generated: python -m tools.readme_table README.md) -->"
END = "<!-- fmu-variables:end -->"


def variables_table() -> str:
    """The Markdown table of the default FMU's variables."""
    return markdown_table(SPEC, default_start_values())


def update_readme(path: str | Path) -> None:
    """Rewrite the table between the README's markers."""
    path = Path(path)
    head, rest = path.read_text(encoding="utf-8").split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    path.write_text(f"{head}{BEGIN}\n{variables_table()}{END}{tail}", encoding="utf-8")


if __name__ == "__main__":
    update_readme(sys.argv[1] if len(sys.argv) > 1 else "README.md")
