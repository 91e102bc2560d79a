"""One BLAS thread for the estimators' small matrix products and their long dot products.

On a machine whose cores are busy, a second BLAS thread spinning after each small product costs more
than it saves (``python benchmarks/bench_swd.py`` gives an estimate's CPU time). The controller is made once
per process: scanning the loaded libraries on each call would cost more than a small estimate.

A long dot product (OpenBLAS splits one of some 10^4 terms or more between its threads) also rounds by the
split, so its last bits depend on the machine's number of cores: :func:`dot` takes one thread, the same bits
on every machine, and leaves no thread spinning after it (0.1 s of processor time after each record's
features, beside their 7 ms of work: docs/decisions.md, "Long dot products on one BLAS thread").
"""

from __future__ import annotations

from contextlib import AbstractContextManager
from functools import lru_cache

import numpy as np
from threadpoolctl import ThreadpoolController


@lru_cache(maxsize=1)
def _controller() -> ThreadpoolController:
    return ThreadpoolController()


def one_blas_thread() -> AbstractContextManager:
    """A context in which BLAS uses one thread."""
    return _controller().limit(limits=1, user_api="blas")


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.dot(a, b)`` on one BLAS thread (the module's docstring)."""
    with one_blas_thread():
        return np.dot(a, b)
