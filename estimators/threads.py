"""One BLAS thread for the estimators' small matrix products.

On a machine whose cores are busy, a second BLAS thread spinning after each small product costs more
than it saves (measured: an SWD estimate at 41 ms of CPU with one thread against 73 ms with two; a
150-run network fit 13 s against 121 s). The controller is made once per process: scanning the loaded
libraries each call cost 2.6 ms an SWD estimate.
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
