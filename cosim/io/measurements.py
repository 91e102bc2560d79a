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
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_AXIAL, TOP_TORSION
from cosim.io.signals import unit as signal_unit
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


#: A held stretch of a measured top signal (a sensor stuck or at the end of its range, or a gap a logger filled with
#: the last value): one value repeated from after the record's first sample over at least HOLD_MIN_SAMPLES samples
#: standing for at least HOLD_MIN_TRAVEL of the well's axial travel time (samples x sample interval; 50 ms for the
#: paper's well, 0.396 s). In a 30 s SNR 5 record of sandstone at 1 kHz a hold of the top velocity (top force) moved
#: Algorithm 2's eps by 0.9 % (0.0 %) at 50 ms, 3.2 % (0.5 %) at 0.1 s and 57 % (16 %) at 0.4 s, the last hold of the
#: top force with no warning at all. (A run of the first sample on is not one: a gap filled with the last value
#: cannot begin a record, and a noise-free run begins with its steady state, exact until the first change reaches
#: the top: the stick-slip scenario's top drive at 10 rad/s for 0.33 s.)
HOLD_MIN_SAMPLES = 10
HOLD_MIN_TRAVEL = 0.125
#: A pair of top signals (the top force and velocity; the top torque and angular velocity) is judged only where both
#: are live: each carries white noise above its resolution (:func:`estimators.reconstruction.filtering.noise_to_smooth`,
#: the smoother's test) and changes between at least LIVE_FRACTION of its consecutive samples outside its held
#: stretches, counted on at least LIVE_MIN_PAIRS of them. Noisy records are (the simulator's at SNR 5, quantised to
#: 1 % of the swing or not: 0.94-0.99, the longest run of one value in them 4 samples). A noise-free run imposes one
#: signal of a pair, whose constant, steps or PRBS levels repeat by design (0.0-0.26), and in steady drilling the
#: other can stand within a resolution step for seconds (a noise-free hook speed quantised to 16 bits of its swing); a
#: column quantised coarser than its change per sample repeats values anyway (0.02-0.2 at a 16th of the swing). A
#: noise-free signal in its steady state changes by round-off only, and repeats one value by chance: the simulator's
#: noise-free top torque and top-drive speed with torsion held theirs over 59 samples from 0.507 s of the default
#: scenario, while changing at 99 % of their other samples (which the change count alone took for a live sensor).
LIVE_FRACTION = 0.9
LIVE_MIN_PAIRS = 100


def held_stretches(values: np.ndarray, dt: float, min_span: float) -> list[tuple[int, int]]:
    """(first index, samples) of each run of one repeated value of ``values`` sampled every ``dt`` s, after its
    first sample, with at least :data:`HOLD_MIN_SAMPLES` samples standing for at least ``min_span`` s (samples x
    dt)."""
    changed = np.flatnonzero(np.diff(values) != 0.0)
    starts = changed + 1
    lengths = np.diff(np.concatenate((starts, [values.size])))
    return [
        (int(i), int(n)) for i, n in zip(starts, lengths, strict=True) if n >= HOLD_MIN_SAMPLES and n * dt >= min_span
    ]


def hold_warnings(record: dict[str, np.ndarray], well: Well) -> list[str]:
    """One line for each measured top signal of ``record`` (s, SI) that holds one value over a stretch
    (:func:`held_stretches`, at least :data:`HOLD_MIN_TRAVEL` of ``well``'s travel time) where both signals of its
    pair are live, noisy and changing elsewhere (:data:`LIVE_FRACTION`): the column, the value, the longest
    stretch's start and length, and how many more."""
    t = record["t"]
    dt, min_span = float(np.median(np.diff(t))), HOLD_MIN_TRAVEL * well.travel_time
    lines = []
    for pair in (TOP_AXIAL, TOP_TORSION):
        if not all(name in record for name in pair):
            continue
        stretches = {name: held_stretches(record[name], dt, min_span) for name in pair}
        if not any(stretches.values()):  # the common case: no noise test
            continue
        live = {name: live_fraction(record[name], stretches[name]) for name in pair}
        if min(live.values()) < LIVE_FRACTION:
            continue
        for name, held in stretches.items():
            if not held:
                continue
            first, n = max(held, key=lambda run: run[1])
            others = "" if len(held) == 1 else f" (and {len(held) - 1} more stretches of >= {min_span:.3g} s)"
            lines.append(
                f"{name} holds {record[name][first]:.6g} {signal_unit(name)} for {n * dt:.3g} s ({n} samples) from "
                f"t = {t[first]:.6g} s{others}, where it changes at {live[name]:.0%} of its other samples: a sensor "
                "stuck or at the end of its range, or a gap filled with its last value? The estimators take it as "
                "measured: cut the record around it"
            )
    return lines


def live_fraction(values: np.ndarray, held: list[tuple[int, int]]) -> float:
    """The share of a column's consecutive samples outside its ``held`` stretches that differ, where the column
    carries white noise above its resolution (:func:`estimators.reconstruction.filtering.noise_to_smooth`), else 0
    (:data:`LIVE_FRACTION`)."""
    # imported here: reading a record for a run (a scenario's CSV input) needs no SciPy
    from estimators.reconstruction.filtering import MIN_NOISE_SAMPLES, noise_to_smooth

    outside = values.size - 1 - sum(n - 1 for _, n in held)
    noisy = values.size >= MIN_NOISE_SAMPLES and noise_to_smooth(values) > 0.0
    return np.count_nonzero(np.diff(values)) / outside if noisy and outside >= LIVE_MIN_PAIRS else 0.0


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


def read_record(path: str | Path, columns: Sequence[str], well: Well | None = None) -> dict[str, np.ndarray]:
    """The time ``t`` (s, converted from the unit the header declares) and the named ``columns`` of a CSV record
    with a time column (:func:`time_column`); given ``well``, an undeclared ``t`` is checked
    (:func:`check_sample_interval`). The one reader of timed records: measurement files (:func:`read_measurements`)
    and a scenario's CSV signals."""
    path = Path(path)
    header = csv_header(path)
    time, scale = time_column(path, header)
    if time is None:
        raise ValueError(
            f"{path}: header {','.join(header) or '(empty)'} lacks the time column: allowed t (s) or t[UNIT], "
            "t (UNIT), t_UNIT (docs/measurements.md)"
        )
    table = read_csv_columns(path, [time, *columns], time=time)
    t = table.pop(time)
    if scale is not None:
        t = t * scale
    elif well is not None:
        check_sample_interval(f"{path}: t", float(np.median(np.diff(t))), well)
    return {"t": t, **table}


def read_measurements(path: str | Path, well: Well | None = None) -> dict[str, np.ndarray]:
    """Columns by name: ``t`` (s, converted from the unit the header declares), ``top_force`` (N),
    ``top_velocity`` (m/s) and, if present, the truth and the torsion pairs; given ``well``, an undeclared
    ``t`` is checked (:func:`check_sample_interval`)."""
    path = Path(path)
    header = csv_header(path)
    time, _ = time_column(path, header)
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
    return read_record(path, [name for name in REQUIRED[1:] + sum(PAIRS, ()) if name in header], well)
