"""Bit-state reconstruction while the co-simulation runs (streaming; paper section 4 online).

:class:`ReconstructionBlock` wraps :class:`estimators.reconstruction.streaming.StreamingReconstructor`
as an :class:`cosim.engine.adapters.OnlineBlock`: inputs ``top_force`` (N) and
``top_velocity`` (m/s), one sample per communication step (the step is the
reconstruction's sample interval); outputs ``bit_force_estimate`` (N) and
``bit_velocity_estimate`` (m/s). At communication point t_n they hold the estimate
of the bit state at t_n - latency: exactly ``delay_`` steps back (the FIR's advance,
0.400 s for the paper's case at 1 ms), plus the causal low-pass's group delay
sqrt(2)/(2 pi f_c) when filtering. They are NaN during the warm-up, the first
2 ``delay_`` steps of a run (0.8 s for the paper's case), and every run starts afresh.

With ``torsion`` it also takes ``top_torque`` (N m) and ``top_angular_velocity`` (rad/s) and gives
``bit_torque_estimate`` and ``bit_angular_velocity_estimate``, all four outputs of one instant (the
torsional waves, slower, set the delay: 0.642 s for the paper's case at 1 ms). No side friction: the
streaming FIR is linear (a well with some is refused).

:func:`cosim.run.simulation.simulate` puts it behind the FMU and the streaming sensors when the
scenario has ``[estimators.streaming]``.
"""

from __future__ import annotations

from cosim.engine.adapters import OnlineBlock
from cosim.engine.block import signal_ports
from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_AXIAL, TOP_TORSION
from estimators.reconstruction.streaming import StreamingReconstructor
from estimators.well import Well


class ReconstructionBlock(OnlineBlock):
    """The streaming reconstruction of ``well`` at communication step ``step`` (s); ``cutoff`` in Hz,
    ``"auto"`` or None, ``kernel_cells`` the kernel grid (see
    :class:`estimators.reconstruction.streaming.StreamingReconstructor`, reset here:
    ``reconstructor.delay_``, ``reconstructor.latency_``); or ``reconstructor``, one made already (the others
    are then its own)."""

    def __init__(
        self,
        name: str,
        well: Well | None = None,
        step: float | None = None,
        cutoff: float | str | None = None,
        kernel_cells: int = 500,
        torsion: bool = False,
        reconstructor: StreamingReconstructor | None = None,
    ) -> None:
        if reconstructor is None:
            missing = [key for key, value in (("well", well), ("step", step)) if value is None]
            if missing:
                raise ValueError(
                    f"block '{name}': no {' and no '.join(missing)}: allowed a well and a step (s), or a reconstructor"
                )
            reconstructor = StreamingReconstructor(
                well, step, kernel_cells=kernel_cells, cutoff=cutoff, torsion=torsion
            )
        self.reconstructor = reconstructor.reset()
        bit = (*BIT_AXIAL, *BIT_TORSION) if reconstructor.torsion else BIT_AXIAL
        super().__init__(
            name,
            self.reconstructor,
            signal_ports((*TOP_AXIAL, *TOP_TORSION) if reconstructor.torsion else TOP_AXIAL),
            signal_ports([f"{name}_estimate" for name in bit]),
        )

    @property
    def latency(self) -> float:
        """The streamed estimate at t is of the bit at t - latency (s): ``reconstructor.latency_``."""
        return self.reconstructor.latency_
