"""Online rock tracking in the co-simulation: streamed bit estimates -> Algorithm 2 (paper section 5.1.2).

:class:`IntrinsicEnergyTracker` is an :class:`cosim.engine.adapters.OnlineBlock` around
:class:`estimators.direct.OnlineDirectEstimator`: inputs ``bit_force_estimate`` (N) and
``bit_velocity_estimate`` (m/s), the outputs of the streaming reconstruction
(:class:`cosim.run.blocks.reconstruction.ReconstructionBlock`, NaN during its warm-up, which the
tracker skips), output ``intrinsic_energy_estimate`` (Pa): the least-squares eps of the
band-passed bit balance (37) over the last ``window`` seconds of streamed estimates, with the
noise the sensors put into them taken out of the fit (the noise model of the streaming
reconstruction for the sensors' noise levels; see the estimator). It lags
the bit by the reconstruction's latency plus one sample (the central difference), and after
a formation change it holds only the new rock once the window has passed; NaN until its
first sample. Every run starts afresh.
"""

from __future__ import annotations

import math

from cosim.engine.adapters import OnlineBlock
from cosim.engine.block import signal_ports
from estimators.direct import OnlineDirectEstimator
from estimators.reconstruction.noise import LinearNoise
from estimators.well import Well


class IntrinsicEnergyTracker(OnlineBlock):
    """Algorithm 2 online for ``well`` at sample interval ``step`` (s), ``window`` (s), ``band`` (Hz) and the
    streamed estimates' ``noise`` model, as in :class:`estimators.direct.OnlineDirectEstimator`."""

    def __init__(
        self,
        name: str,
        well: Well,
        step: float,
        window: float = 10.0,
        band: tuple[float, float] = (0.3, 3.0),
        noise: LinearNoise | None = None,
    ) -> None:
        super().__init__(
            name,
            OnlineDirectEstimator(well, step, window, band, noise).reset(),
            signal_ports(("bit_force_estimate", "bit_velocity_estimate")),
            signal_ports(("intrinsic_energy_estimate",)),
        )

    def update(self, bit_force: float, bit_velocity: float) -> float:
        """eps (Pa) after the streamed estimates' sample; the reconstruction's warm-up (NaN) is skipped."""
        if math.isfinite(bit_force) and math.isfinite(bit_velocity):
            return self.estimator.update(bit_force, bit_velocity)
        return self.estimator.intrinsic_energy_
