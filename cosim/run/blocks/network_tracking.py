"""Algorithm 3 online in the co-simulation: the spectral network on a sliding window of the measured top signals.

:class:`NetworkTracker` is an :class:`cosim.engine.adapters.OnlineBlock` around
:class:`estimators.spectral_online.SlidingSpectralEstimator`: inputs ``top_force`` (N) and
``top_velocity`` (m/s) as the sensors give them, and ``top_torque`` (N m) for a model trained with
the torque's features, outputs ``intrinsic_energy_estimate`` (Pa) and
``friction_weight_estimate`` (N), the network's estimate of the last ``window`` seconds, updated
every ``interval`` seconds and held in between. NaN until the window is full and where the
network refuses a window (outside its training domain); every run starts afresh.
"""

from __future__ import annotations

from cosim.engine.adapters import OnlineBlock
from cosim.engine.block import signal_ports
from cosim.io.signals import TOP_AXIAL
from estimators.well import Well


class NetworkTracker(OnlineBlock):
    """The network in the file ``model`` (``drillcosim train-ml``) on ``well``'s top signals sampled every ``step``
    s, on a sliding ``window`` (s; None: the model's training records' duration) every ``interval`` s."""

    def __init__(
        self, name: str, model: str, well: Well, step: float, window: float | None = None, interval: float = 1.0
    ) -> None:
        from cosim.io.models import network
        from estimators.spectral_online import SlidingSpectralEstimator  # scikit-learn: only where a network runs

        trained = network(model)
        trained.check_well(well)
        estimator = SlidingSpectralEstimator(trained, step, window, interval).reset()
        inputs = signal_ports((*TOP_AXIAL, "top_torque") if trained.torque else TOP_AXIAL)
        super().__init__(
            name, estimator, inputs, signal_ports(("intrinsic_energy_estimate", "friction_weight_estimate"))
        )
