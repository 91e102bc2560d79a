"""The observer FMU in the co-simulation, in place of the Python streaming reconstruction.

:class:`ObserverBlock` is the :class:`cosim.engine.fmu_block.FMUBlock` of an observer FMU (built for one well
by ``drillcosim fmu build-observer``, :func:`cosim.run.observer.observer_fmu`) with the ports of
:class:`cosim.run.blocks.reconstruction.ReconstructionBlock`: inputs ``top_force`` (N) and ``top_velocity``
(m/s), with torsion ``top_torque`` (N m) and ``top_angular_velocity`` (rad/s); outputs
``bit_force_estimate`` (N), ``bit_velocity_estimate`` (m/s), with torsion ``bit_torque_estimate`` (N m) and
``bit_angular_velocity_estimate`` (rad/s), from the FMU's ``bit_force``, ``bit_velocity``, ``bit_torque``,
``bit_angular_velocity``; beside them the FMU's ``estimate_time`` (s, the sample the estimates are of),
``valid`` (1 once the window has filled, else 0) and ``latency`` (s, a calculated parameter: the FIR's
advance plus the low-pass's group delay, the Python block's ``latency``).

Timing as the Python block's: a feedthrough block (``FMUBlock(feedthrough=True)``: the observer's outputs at a
communication point take the inputs set there as that point's sample), it steps after the sensors and its
outputs at t_n are the estimates once the sample the sensors give at t_n is in, the first at its
initialization. While ``valid`` is 0 its estimates read NaN, as the Python block's in its
warm-up, so the tracker and the recorders behind take either block alike.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

from cosim.engine.fmu_block import FMUBlock, FmuImage, StartValue, fmu_image
from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_AXIAL, TOP_TORSION

#: The observer's variables read beside the estimates: the sample they are of (s), whether they exist (Boolean),
#: their latency (s).
ESTIMATE_TIME, VALID, LATENCY = "estimate_time", "valid", "latency"


class ObserverBlock(FMUBlock):
    """The observer FMU ``fmu`` (a path or an image) as the streaming reconstruction's block, with the torsional
    ports when the FMU was built with torsion (``torsion``); ``start_values`` for its parameters, if any."""

    def __init__(
        self, name: str, fmu: str | Path | FmuImage, start_values: Mapping[str, StartValue] | None = None
    ) -> None:
        image = fmu if isinstance(fmu, FmuImage) else fmu_image(fmu)
        #: The FMU was built with torsion: four inputs and four estimates, else two.
        self.torsion = str(image.variable("torsion", ("parameter",)).start).lower() in ("true", "1")
        bit = (*BIT_AXIAL, *BIT_TORSION) if self.torsion else BIT_AXIAL
        super().__init__(
            name,
            image,
            inputs=(*TOP_AXIAL, *TOP_TORSION) if self.torsion else TOP_AXIAL,
            outputs={
                **{f"{signal}_estimate": signal for signal in bit},
                **{v: v for v in (ESTIMATE_TIME, VALID, LATENCY)},
            },
            start_values=start_values,
            feedthrough=True,
        )
        self._estimates = range(len(bit))
        self._valid = self.output_index(VALID)

    @property
    def latency(self) -> float:
        """The streamed estimate at t is of the bit at t - latency (s): the FMU's ``latency`` (once initialized)."""
        return self.y[self.output_index(LATENCY)]

    def initialize(self, t0: float) -> None:
        super().initialize(t0)
        self._gate()

    def step(self, t: float, h: float) -> None:
        super().step(t, h)
        self._gate()

    def _gate(self) -> None:
        """NaN estimates while the FMU says they are not valid."""
        if not self.y[self._valid]:
            for i in self._estimates:
                self.y[i] = math.nan
