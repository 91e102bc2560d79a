"""Recorder: a block that keeps chosen signals at every communication point and writes them.

Files: CSV (header ``t,<signals>``, SI units, values to a round trip or to the digits asked
for, times to the digits that resolve their interval: see :func:`write_csv`) and Parquet
(full float precision, the unit of each column in its field metadata, key ``unit``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from cosim.engine.block import Block, Port

#: Rows the recorder keeps as tuples (the cheapest to append) before packing them into one float array.
_CHUNK = 4096


class Recorder(Block):
    """Inputs = the recorded signals; no outputs. ``data()`` gives ``{"t": ..., name: ...}`` arrays.

    Memory: 8 bytes a value (:attr:`values_per_step` a step), the rows packed into float arrays every
    :data:`_CHUNK` steps."""

    def __init__(self, name: str, signals: Sequence[Port]) -> None:
        super().__init__(name, inputs=signals)
        self.values_per_step = 1 + len(self.inputs)
        self._chunks: list[np.ndarray] = []
        self._rows: list[tuple[float, ...]] = []

    def initialize(self, t0: float) -> None:
        self._chunks = []
        self._rows = [(t0, *self.u)]

    def step(self, t: float, h: float) -> None:
        self._rows.append((t + h, *self.u))
        if len(self._rows) == _CHUNK:
            self._pack()

    def _pack(self) -> None:
        """The rows kept as tuples -> one (values, rows) array, each signal contiguous."""
        if self._rows:
            rows = np.array(self._rows, dtype=float).reshape(len(self._rows), self.values_per_step)
            self._chunks.append(np.ascontiguousarray(rows.T))
            self._rows = []

    def data(self) -> dict[str, np.ndarray]:
        """The record so far: ``t`` (s) and each signal, rows of one array (copy one before changing it)."""
        self._pack()
        if len(self._chunks) != 1:
            self._chunks = [np.concatenate(self._chunks, axis=1) if self._chunks
                            else np.empty((self.values_per_step, 0))]
        values = self._chunks[0]
        return {"t": values[0], **{p.name: values[i + 1] for i, p in enumerate(self.inputs)}}

    def units(self) -> dict[str, str]:
        return {"t": "s", **{p.name: p.unit for p in self.inputs}}

    def write_csv(self, path: str | Path) -> None:
        write_csv(path, self.data())

    def write_parquet(self, path: str | Path) -> None:
        write_parquet(path, self.data(), self.units())


def to_table(columns: Mapping[str, np.ndarray], units: Mapping[str, str]) -> pa.Table:
    """A pyarrow table of float columns with each column's unit in its field metadata."""
    fields = [pa.field(name, pa.float64(), metadata={"unit": units.get(name, "")}) for name in columns]
    return pa.Table.from_arrays([pa.array(np.asarray(v, dtype=float)) for v in columns.values()],
                                schema=pa.schema(fields))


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
