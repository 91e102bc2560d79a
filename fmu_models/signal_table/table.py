"""The SignalTable FMU's table: its resource file ``resources/table.csv`` and the FMU built with it.

The file is text: the header ``t,value``, then one row per line, ``t``, the simulation's time in
s (strictly increasing, rows more than ``ROW_SPACING`` apart), and the value, each written as Python's
``repr`` of the float (the shortest text that reads back as the same double), so the C code's ``strtod``
reads the exact values.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

from fmu_models.build import build_fmu
from fmu_models.signal_table.spec import SPEC
from fmu_models.signal_table.variables import MAX_ROWS, ROW_SPACING, TABLE_FILE

__all__ = ["TABLE_FILE", "build_signal_table", "table_text"]

HEADER = "t,value"


def table_text(times: Sequence[float], values: Sequence[float]) -> bytes:
    """The text of ``resources/table.csv`` for the rows (``times`` in s, each more than :data:`ROW_SPACING`
    after the one before; ``values``, finite); ValueError naming the first bad row otherwise."""
    if not 1 <= len(times) <= MAX_ROWS or len(times) != len(values):
        raise ValueError(
            f"signal table: {len(times)} times and {len(values)} values (allowed: as many of each, 1 to {MAX_ROWS})"
        )
    lines = [HEADER]
    previous = -math.inf
    for row, (t, v) in enumerate(zip(times, values), start=1):
        t, v = float(t), float(v)
        if not (math.isfinite(t) and math.isfinite(v) and t - previous > ROW_SPACING):
            raise ValueError(
                f"signal table row {row}: t = {t!r} s, value = {v!r} (allowed: finite numbers, t more than "
                f"{ROW_SPACING:g} s after the previous row's {previous!r} s)"
            )
        lines.append(f"{t!r},{v!r}")
        previous = t
    return ("\n".join(lines) + "\n").encode()


def build_signal_table(
    times: Sequence[float],
    values: Sequence[float],
    held: bool = False,
    output: str | os.PathLike | None = None,
) -> Path:
    """The SignalTable FMU (FMI 2.0) playing the rows (:func:`table_text`), linear between them or
    ``held``; built and cached by :func:`fmu_models.build.build_fmu`, copied to ``output`` when given."""
    return build_fmu(
        output,
        start_values={"held": bool(held)},
        model=SPEC,
        resources={TABLE_FILE: table_text(times, values)},
    )
