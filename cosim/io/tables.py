"""Column files: CSV and Parquet tables of float columns, the time column ``t`` (s) first.

CSV: a header line of the column names, SI units, values to a round trip or to the digits asked for,
times to the digits that resolve their interval (:func:`write_csv`); read back by name, every error
naming the file, the line and the column (:func:`read_csv_columns`). Parquet: full float precision,
the unit of each column in its field metadata, key ``unit`` (:func:`write_parquet`).
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq


def to_table(columns: Mapping[str, np.ndarray], units: Mapping[str, str]) -> pa.Table:
    """A pyarrow table of float columns with each column's unit in its field metadata."""
    fields = [pa.field(name, pa.float64(), metadata={"unit": units.get(name, "")}) for name in columns]
    return pa.Table.from_arrays(
        [pa.array(np.asarray(v, dtype=float)) for v in columns.values()], schema=pa.schema(fields)
    )


def write_parquet(path: str | Path, columns: Mapping[str, np.ndarray], units: Mapping[str, str]) -> None:
    pq.write_table(to_table(columns, units), path)


#: Significant digits of the values in the main job's ``results.csv``: a relative rounding error of at most 5e-9,
#: far below any sensor's resolution (a 24-bit converter resolves 6e-8 of its range) and the model's accuracy.
VALUE_DIGITS = 9
#: The time column's digits resolve its smallest sample interval dt to this fraction of it, so that every interval
#: read back is dt to 1e-8 of it (the reconstruction takes a record as uniform to 1e-6).
TIME_RESOLUTION = 1e-9
#: Significant digits that write any float so that it reads back the same.
EXACT_DIGITS = 17


def write_csv(path: str | Path, columns: Mapping[str, np.ndarray], digits: int = EXACT_DIGITS) -> None:
    """CSV with a header line of the column names; values with ``digits`` significant digits (default: exact
    round trip), the time column ``t`` (s) with the digits that resolve its sample interval (:func:`time_digits`)."""
    names = list(columns)
    matrix = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    formats = [f"%.{time_digits(matrix[:, k]) if n == 't' else digits}g" for k, n in enumerate(names)]
    np.savetxt(path, matrix, delimiter=",", header=",".join(names), comments="", fmt=formats)


def time_digits(t: np.ndarray) -> int:
    """Significant digits that write the times ``t`` (s) to :data:`TIME_RESOLUTION` of their smallest interval
    dt: log10(max |t| / dt) + 9 rounded up, at least :data:`VALUE_DIGITS`, at most :data:`EXACT_DIGITS` (0.003, not
    0.0030000000000000001, for t = 3 x 1 ms). The last digit is then at most 10 :data:`TIME_RESOLUTION` dt."""
    intervals = np.diff(t)
    span = float(np.max(np.abs(t))) if t.size else 0.0
    if not (intervals.size and np.min(intervals) > 0.0 and span > 0.0):
        return EXACT_DIGITS
    resolved = np.ceil(np.log10(span / (TIME_RESOLUTION * np.min(intervals))))
    return int(np.clip(resolved, VALUE_DIGITS, EXACT_DIGITS))


def csv_header(path: str | Path) -> list[str]:
    """The column names of a CSV file's header line (stripped); ValueError naming the file if it cannot be read."""
    path = Path(path)
    try:
        with path.open(newline="") as f:
            return [h.strip() for h in next(csv.reader(f), [])]
    except OSError as e:
        raise ValueError(f"{path}: cannot read ({e.strerror})") from None


def read_csv_columns(path: str | Path, columns: Sequence[str], time: str = "t") -> dict[str, np.ndarray]:
    """The named columns of a CSV file with a header line, as float arrays; the file is read once.

    Every row must have as many fields as the header; the named columns must hold finite numbers;
    the ``time`` column, when named, must be strictly increasing. Errors name the file, the line and the column
    (line 1 is the header).
    """
    path = Path(path)
    try:
        with path.open(newline="") as f:
            reader = csv.reader(f)
            header = [h.strip() for h in next(reader, [])]
            for needed in columns:
                if needed not in header:
                    raise ValueError(f"{path}: header {','.join(header) or '(empty)'} lacks column '{needed}'")
            index = [header.index(name) for name in columns]
            rows = []
            for line, row in enumerate(reader, start=2):
                if len(row) != len(header):
                    raise ValueError(f"{path}:{line}: {len(row)} fields, the header has {len(header)}")
                try:
                    rows.append([float(row[i]) for i in index])
                except ValueError:
                    raise ValueError(
                        f"{path}:{line}: expected numbers in columns {', '.join(columns)}, got {row}"
                    ) from None
    except OSError as e:
        raise ValueError(f"{path}: cannot read ({e.strerror})") from None
    if len(rows) < 2:
        raise ValueError(f"{path}: needs at least 2 data rows, has {len(rows)}")
    values = np.array(rows)
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        row, col = bad[0]
        raise ValueError(f"{path}:{row + 2}: {columns[col]} = {float(values[row, col])!r}: allowed finite numbers")
    table = {name: values[:, k] for k, name in enumerate(columns)}
    if time in table:
        wrong = np.flatnonzero(np.diff(table[time]) <= 0.0)
        if wrong.size:
            k = wrong[0]
            unit = " s" if time == "t" else ""
            raise ValueError(
                f"{path}:{k + 3}: {time} = {table[time][k + 1]}{unit} is not after {table[time][k]}{unit} "
                "(time must be strictly increasing)"
            )
    return table
