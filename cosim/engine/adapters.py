"""Adapters: estimator objects as blocks, without the estimators knowing about co-simulation.

* :class:`OnlineBlock` wraps an online estimator (:class:`estimators.online.OnlineEstimator`, e.g.
  :class:`estimators.direct.OnlineDirectEstimator`): its outputs at each communication point are
  ``estimator.update(*inputs)``, and every run starts with ``estimator.reset()``.
* :class:`BatchBlock` records its inputs and hands the whole record to a function
  (e.g. ``BitReconstructor.reconstruct``) when asked for the result: estimators
  that need advanced values of the signals can only run on a finished record.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from cosim.engine.block import Block, Port
from cosim.engine.recorder import Recorder
from estimators.online import OnlineEstimator


class OnlineBlock(Block):
    """outputs = estimator.update(*inputs) at t0 and after every step (direct feedthrough), the estimator reset at
    every initialization, so runs start afresh.

    The block follows the estimator's protocol itself (:class:`estimators.online.OnlineEstimator`):
    :meth:`reset` and :meth:`update`, which a subclass may override (to skip samples, say). ``update`` returns
    a float for one output, a sequence of floats for several.
    """

    def __init__(self, name: str, estimator: OnlineEstimator, inputs: Sequence[Port], outputs: Sequence[Port]) -> None:
        super().__init__(name, inputs, outputs)
        self.estimator = estimator

    def reset(self) -> OnlineBlock:
        """Start a new stream of the estimator."""
        self.estimator.reset()
        return self

    def update(self, *sample: float) -> float | Sequence[float]:
        """The estimator's estimate after ``sample`` (the inputs' values)."""
        return self.estimator.update(*sample)

    def initialize(self, t0: float) -> None:
        self.reset()
        self._apply()

    def step(self, t: float, h: float) -> None:
        self._apply()

    def _apply(self) -> None:
        out = self.update(*self.u)
        if len(self.y) == 1:
            self.y[0] = float(out)
        else:
            self.y[:] = [float(v) for v in out]


class BatchBlock(Recorder):
    """Records ``signals``; ``result(**extra)`` = function(t=..., <signal>=..., **extra) on the record so far
    (arrays; ``extra``: what another record estimator found first, e.g. a calibrated well)."""

    def __init__(self, name: str, function: Callable[..., object], signals: Sequence[Port]) -> None:
        super().__init__(name, signals)
        self.function = function

    def result(self, **extra: object) -> object:
        return self.function(**self.data(), **extra)
