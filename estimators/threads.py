"""One BLAS thread for the estimators' small matrix products.

On a machine whose cores are busy, a second BLAS thread spinning after each small product costs more
than it saves (``python benchmarks/bench_swd.py`` gives an estimate's CPU time). The controller is made once
per process: scanning the loaded libraries on each call would cost more than a small estimate.
"""

from __future__ import annotations

from contextlib import AbstractContextManager
from functools import lru_cache

from threadpoolctl import ThreadpoolController


@lru_cache(maxsize=1)
def _controller() -> ThreadpoolController:
    return ThreadpoolController()


def one_blas_thread() -> AbstractContextManager:
    """A context in which BLAS uses one thread."""
    return _controller().limit(limits=1, user_api="blas")
