"""Trained network files (:class:`estimators.spectral_ml.SpectralModel`, joblib), loaded once per process.

A run's network block and the studies' tasks name a model by its path (picklable, so the same
code runs in this process, in a local pool and on Dask); the first use in a process loads it.
"""

from __future__ import annotations

import os
from functools import lru_cache


def load_model(path: str):
    """The network saved by ``train-ml`` in the file at ``path`` (:meth:`estimators.spectral_ml.SpectralModel.load`),
    or a one-line error."""
    from estimators.spectral_ml import SpectralModel  # scikit-learn: only where a network is loaded

    return SpectralModel.load(path)


def network(path: str):
    """The trained network (:class:`estimators.spectral_ml.SpectralModel`) in the file at ``path``, loaded once
    per process and again if the file changes."""
    return _network(path, os.stat(path).st_mtime_ns)


@lru_cache(maxsize=2)
def _network(path: str, mtime_ns: int):
    return load_model(path)
