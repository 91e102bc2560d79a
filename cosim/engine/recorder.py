"""Recorder: a block that keeps chosen signals at every communication point and writes them.

Files: CSV and Parquet, as :mod:`cosim.io.tables` writes them (:func:`~cosim.io.tables.write_csv`,
:func:`~cosim.io.tables.write_parquet`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from cosim.engine.block import Block, Port
from cosim.io.tables import write_csv, write_parquet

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
            self._chunks = [
                np.concatenate(self._chunks, axis=1) if self._chunks else np.empty((self.values_per_step, 0))
            ]
        values = self._chunks[0]
        return {"t": values[0], **{p.name: values[i + 1] for i, p in enumerate(self.inputs)}}

    def units(self) -> dict[str, str]:
        return {"t": "s", **{p.name: p.unit for p in self.inputs}}

    def write_csv(self, path: str | Path) -> None:
        write_csv(path, self.data())

    def write_parquet(self, path: str | Path) -> None:
        write_parquet(path, self.data(), self.units())
