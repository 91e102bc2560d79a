"""The observer FMU in the co-simulation, in place of the Python streaming reconstruction.

:class:`ObserverBlock` is the :class:`cosim.engine.fmu_block.FMUBlock` of an observer FMU (built for one well
by ``drillcosim fmu build-observer``, :func:`observer_fmu`) with the ports of
:class:`cosim.run.blocks.reconstruction.ReconstructionBlock`: inputs ``top_force`` (N) and ``top_velocity``
(m/s), with torsion ``top_torque`` (N m) and ``top_angular_velocity`` (rad/s); outputs
``bit_force_estimate`` (N), ``bit_velocity_estimate`` (m/s), with torsion ``bit_torque_estimate`` (N m) and
``bit_angular_velocity_estimate`` (rad/s), from the FMU's ``bit_force``, ``bit_velocity``, ``bit_torque``,
``bit_angular_velocity``; beside them the FMU's ``estimate_time`` (s, the instant the estimates are of) and
``valid`` (1 once the window has filled, else 0).

Timing as the Python block's: a Gauss-Seidel block (``delay=False``), it takes each sample the sensors give at
t_n, the first at its initialization. While ``valid`` is 0 its estimates read NaN, as the Python block's in its
warm-up, so the tracker and the recorders behind take either block alike. ``latency`` (s): t - estimate_time
at the last valid output, the observer's own figure of what the Python block calls ``latency_``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

from cosim.engine.fmu_block import FMUBlock, FmuImage, StartValue
from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_AXIAL, TOP_TORSION

#: The observer's outputs beside the estimates: the instant they are of (s), whether they exist (Boolean).
ESTIMATE_TIME, VALID = "estimate_time", "valid"


class ObserverBlock(FMUBlock):
    """The observer FMU ``fmu`` (a path or an image) as the streaming reconstruction's block, with ``torsion``
    (the FMU must have been built with it); ``start_values`` for its parameters, if any."""

    def __init__(
        self,
        name: str,
        fmu: str | Path | FmuImage,
        torsion: bool = False,
        start_values: Mapping[str, StartValue] | None = None,
    ) -> None:
        bit = (*BIT_AXIAL, *BIT_TORSION) if torsion else BIT_AXIAL
        super().__init__(
            name,
            fmu,
            inputs=(*TOP_AXIAL, *TOP_TORSION) if torsion else TOP_AXIAL,
            outputs={**{f"{signal}_estimate": signal for signal in bit}, ESTIMATE_TIME: ESTIMATE_TIME, VALID: VALID},
            start_values=start_values,
            delay=False,
        )
        self._estimates = range(len(bit))
        self._time, self._valid = self.output_index(ESTIMATE_TIME), self.output_index(VALID)
        #: t - estimate_time (s) at the last valid output; None before the first.
        self.latency: float | None = None

    def initialize(self, t0: float) -> None:
        self.latency = None
        super().initialize(t0)
        self._gate(t0)

    def step(self, t: float, h: float) -> None:
        super().step(t, h)
        self._gate(t + h)

    def _gate(self, t: float) -> None:
        """NaN estimates while the FMU says they are not valid; else the latency of the output at ``t`` (s)."""
        y = self.y
        if y[self._valid]:
            self.latency = t - y[self._time]
        else:
            for i in self._estimates:
                y[i] = math.nan


def observer_fmu(scenario) -> Path:
    """The observer FMU (FMI 2.0) for ``scenario``'s well, step and ``[estimators.streaming]`` settings, as
    ``drillcosim fmu build-observer`` builds it (cached)."""
    from cosim.run.plant import build_observer_fmu

    return build_observer_fmu(scenario)
