"""Per-process caches of the studies' tasks: set-up done once per worker, keyed by picklable values.

A task names what it needs (the well, the sample step and the reconstruction options;
a model file: :func:`cosim.io.models.network`); the first task in a process builds it, the next ones reuse it. The
same code runs in this process, in a local pool and on Dask (:mod:`cosim.batch.executor`).
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

import numpy as np

from estimators.reconstruction import BitReconstructor
from estimators.well import Well


def frozen_options(options: Mapping[str, object] | None) -> tuple[tuple[str, object], ...]:
    """Reconstruction keywords as a sorted tuple, hashable: a task's field and a cache key."""
    return tuple(sorted((options or {}).items()))


@lru_cache(maxsize=4)
def fitted_reconstructor(well: Well, step: float, options: tuple[tuple[str, object], ...]) -> BitReconstructor:
    """The reconstruction of ``well`` at sample step ``step`` (s) with ``options`` (sorted
    :class:`~estimators.reconstruction.BitReconstructor` keywords), fitted (the kernels take about a second)."""
    return BitReconstructor(well, **dict(options)).fit(np.arange(2) * step)  # fit reads only the records' step
