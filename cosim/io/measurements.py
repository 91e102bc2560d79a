"""Measurement files (CSV, docs/measurements.md): header ``t,top_force,top_velocity``, SI units.

The time column may declare its unit (:data:`TIME_UNITS`): ``t[ms]``, ``t [ms]``, ``t (ms)`` or ``t_ms``;
it is converted to s. An undeclared ``t`` is in s; given the well, a sample interval no record of it can have
(:func:`check_sample_interval`) is refused with the unit it likely is in.

Optional truth columns ``bit_force,bit_velocity`` (both or neither; written by
``drillcosim simulate`` and ``drillcosim run``); with torsion (the paper's section 7.2) the
top's rotation ``top_torque,top_angular_velocity`` (N.m, rad/s) and its truth at the bit
``bit_torque,bit_angular_velocity``, each pair both or neither. Other columns are ignored, as
field files and the main job's ``results.csv`` have them. Time strictly increasing (checked here) and
uniformly sampled (checked by the reconstruction). Errors name the file, the line and the column.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_AXIAL, TOP_TORSION
from cosim.io.tables import csv_header, read_csv_columns
from estimators.checks import MIN_SAMPLE_INTERVAL, plausible_sample_interval

if TYPE_CHECKING:
    from estimators.well import Well

REQUIRED = ("t", *TOP_AXIAL)
#: Optional pairs: the bit's axial truth; with torsion the top's rotation (measured) and the bit's (truth).
PAIRS = (BIT_AXIAL, TOP_TORSION, BIT_TORSION)
#: The units the time column may declare, in s.
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9, "min": 60.0, "h": 3600.0}
_TIME_HEADER = re.compile(r"t\s*(?:\[\s*(?P<bracket>[^\]]*?)\s*\]|\(\s*(?P<paren>[^)]*?)\s*\)|_(?P<suffix>\w+))")
# MIN_SAMPLE_INTERVAL (s, 1 MHz), the shortest sample interval a record is taken to have when its time column
# declares no unit, is the estimators' (:func:`estimators.checks.plausible_sample_interval`): one rule for both.
#: The sample interval (s) a record most likely has: 1 kHz, the usual acquisition and the simulator's default step.
TYPICAL_SAMPLE_INTERVAL = 1e-3


def time_column(path: Path, header: list[str]) -> tuple[str | None, float | None]:
    """The header's time column and its unit (s per unit; None for a bare ``t``), or (None, None) without one;
    ValueError naming the file for an unknown unit or two time columns."""
    found = []
    for name in header:
        match = _TIME_HEADER.fullmatch(name)
        if name == "t" or match:
            unit = None if name == "t" else next(u for u in match.groups() if u is not None)
            if unit is not None and unit not in TIME_UNITS:
                raise ValueError(
                    f"{path}: time column {name!r}: unit {unit!r} unknown; allowed t or t[UNIT], "
                    f"t (UNIT), t_UNIT with UNIT one of {', '.join(TIME_UNITS)}"
                )
            found.append((name, None if unit is None else TIME_UNITS[unit]))
    if len(found) > 1:
        raise ValueError(f"{path}: two time columns ({', '.join(n for n, _ in found)}): allowed one")
    return found[0] if found else (None, None)


def check_sample_interval(source: str, dt: float, well: Well, declared_in: str | None = "the header") -> None:
    """ValueError unless the sample interval ``dt`` (s) of a record whose time declares no unit can be one of
    ``well``: under its axial travel time (a longer interval resolves none of the string's waves) and at least
    :data:`MIN_SAMPLE_INTERVAL`, the rule the estimators apply (:func:`estimators.checks.plausible_sample_interval`).
    The error names the unit the times likely are in (of those that would make the interval plausible, the one
    nearest :data:`TYPICAL_SAMPLE_INTERVAL`), and where to declare it (``declared_in``; None: the record has no
    place for a unit)."""
    travel = well.travel_time
    if plausible_sample_interval(dt, well):
        return
    likely = sorted(
        (u for u, scale in TIME_UNITS.items() if u != "µs" and plausible_sample_interval(dt * scale, well)),
        key=lambda u: abs(math.log(dt * TIME_UNITS[u] / TYPICAL_SAMPLE_INTERVAL)),
    )
    unit = likely[0] if likely else "UNIT"
    guess = (f"in {unit}?" if likely else "in another unit?") + (
        f" declare it in {declared_in} (t[{unit}], see docs/measurements.md)" if declared_in else " allowed s"
    )
    raise ValueError(
        f"{source}: sample interval {dt:.6g} s is implausible for the well: allowed "
        f"{MIN_SAMPLE_INTERVAL:g} s <= dt < {travel:.3g} s (its axial travel time); {guess}"
    )


def read_measurements(path: str | Path, well: Well | None = None) -> dict[str, np.ndarray]:
    """Columns by name: ``t`` (s, converted from the unit the header declares), ``top_force`` (N),
    ``top_velocity`` (m/s) and, if present, the truth and the torsion pairs; given ``well``, an undeclared
    ``t`` is checked (:func:`check_sample_interval`)."""
    path = Path(path)
    header = csv_header(path)
    time, scale = time_column(path, header)
    header = ["t" if name == time else name for name in header]
    optional = "".join("[," + ",".join(pair) + "]" for pair in PAIRS)
    allowed = f"allowed {','.join(REQUIRED)}{optional} (t or t[UNIT]) and any other columns"
    missing = [name for name in REQUIRED if name not in header]
    duplicated = sorted({h for h in header if header.count(h) > 1})
    half = next((p for p in PAIRS if sum(name in header for name in p) == 1), None)
    if missing or duplicated or half:
        problem = (
            f"missing {', '.join(missing)}"
            if missing
            else f"{', '.join(duplicated)} twice"
            if duplicated
            else f"only one of {', '.join(half)}"
        )
        raise ValueError(f"{path}: header {','.join(header) or '(empty)'} ({problem}): {allowed}")
    names = [name for name in REQUIRED + sum(PAIRS, ()) if name in header]
    table = read_csv_columns(path, [time if name == "t" else name for name in names], time=time)
    table = {"t" if name == time else name: values for name, values in table.items()}
    if scale is not None:
        table["t"] = table["t"] * scale
    elif well is not None:
        check_sample_interval(f"{path}: t", float(np.median(np.diff(table["t"]))), well)
    return table
