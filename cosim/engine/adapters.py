"""Adapters: estimator objects as blocks, without the estimators knowing about co-simulation.

* :class:`OnlineBlock` wraps a per-sample method (e.g. :meth:`estimators.direct.OnlineDirectEstimator.update`):
  its outputs at each communication point are ``method(*inputs)``.
* :class:`BatchBlock` records its inputs and hands the whole record to a function
  (e.g. ``BitReconstructor.reconstruct``) when asked for the result: estimators
  that need advanced values of the signals can only run on a finished record.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from cosim.engine.block import Block, Port
from cosim.engine.recorder import Recorder


class OnlineBlock(Block):
    """outputs = method(*inputs) at t0 and after every step (direct feedthrough).

    ``method`` returns a float for one output, a sequence of floats for several;
    ``reset`` (optional) is called at every initialization, so runs start afresh.
    """

    def __init__(self, name: str, method: Callable[..., float | Sequence[float]], inputs: Sequence[Port],
                 outputs: Sequence[Port], reset: Callable[[], object] | None = None) -> None:
        super().__init__(name, inputs, outputs)
        self.method = method
        self.reset = reset

    def initialize(self, t0: float) -> None:
        if self.reset is not None:
            self.reset()
        self._apply()

    def step(self, t: float, h: float) -> None:
        self._apply()

    def _apply(self) -> None:
        out = self.method(*self.u)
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
