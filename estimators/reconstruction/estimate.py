"""What a reconstruction returns: :class:`BitEstimate`, the bit's states on the estimate's valid window.

Apart from the algorithms (:mod:`estimators.reconstruction.reconstructor`), so that a tool that reads or
scores estimates (a run's summary, :mod:`estimators.reconstruction.quality`) needs numpy only, not the
algorithms' scipy.signal and scikit-learn.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from estimators.reconstruction.noise import LinearNoise


@dataclass(frozen=True)
class BitEstimate:
    """Reconstructed bit states on the valid window: t (s), bit_force w(t, L) (N), bit_velocity v(t, L) (m/s),
    and, from a linear reconstruction (no Wiener smoother), the noise they carry
    (:class:`estimators.reconstruction.noise.LinearNoise`, channels (v, w); None otherwise); with torsion
    bit_torque tau(t, L) (N m) and bit_angular_velocity Omega(t, L) (rad/s), None otherwise; ``valid``: per
    sample, whether the whole string slid faster than v_c (1 + margin) over the estimate's cone (None: no side
    friction, every sample valid); ``joint_noise``: with torsion, the noise of the four estimates (channels
    (v, w, Omega, tau)) from the four top signals, coupled by the wall's friction
    (:meth:`BitReconstructor.joint_noise`), from a linear reconstruction."""

    t: np.ndarray
    bit_force: np.ndarray
    bit_velocity: np.ndarray
    noise: LinearNoise | None = None
    bit_torque: np.ndarray | None = None
    bit_angular_velocity: np.ndarray | None = None
    valid: np.ndarray | None = None
    joint_noise: LinearNoise | None = None

    @property
    def valid_mask(self) -> np.ndarray:
        """``valid``, or all True without side friction."""
        return np.ones(self.t.size, bool) if self.valid is None else self.valid

    @property
    def valid_fraction(self) -> float:
        """The share of the estimate's samples that are valid (0 to 1)."""
        return float(np.mean(self.valid_mask))
