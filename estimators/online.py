"""The one protocol of the online estimators: one sample in, the estimate so far out.

An online estimator is made as ``Estimator(well, dt, **settings)`` (``dt``: the fixed sample interval, s; the
constructor only stores its arguments) and then used as

* :meth:`~OnlineEstimator.reset` -> the estimator itself: checks the settings, builds what depends on them
  alone (filters, FIR matrices), and starts a new stream (empty windows, filters to be started at the next
  sample);
* :meth:`~OnlineEstimator.update` ``(*sample)`` -> the estimate after this sample (a float or a tuple of
  floats; NaN while there is none yet). The first update of an estimator never reset starts the stream itself.

The state of the stream lives in attributes ending in ``_`` (``intrinsic_energy_``, ``samples_``, ...).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

__all__ = ["OnlineEstimator", "check_reset"]


@runtime_checkable
class OnlineEstimator(Protocol):
    """What every online estimator (and online block) provides: ``reset()`` and ``update(*sample)``."""

    def reset(self) -> OnlineEstimator:
        """Start a new stream; return the estimator."""

    def update(self, *sample: float | None) -> float | tuple[float, ...]:
        """Take the next sample (at ``dt`` s after the previous one); return the estimate so far."""


def check_reset(estimator: object, attribute: str) -> None:
    """NotFittedError (a ValueError) unless ``estimator`` has ``attribute``, which its ``reset()`` sets."""
    if not hasattr(estimator, attribute):
        from sklearn.exceptions import NotFittedError  # scikit-learn only on the error's path

        raise NotFittedError(f"this {type(estimator).__name__} has no stream yet: call reset() first")
