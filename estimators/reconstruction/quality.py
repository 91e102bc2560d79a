"""Quality of a bit-state reconstruction against the true bit states (paper eq. 43, docs/model.md "Noise").

Q and Q_ac (:mod:`estimators.metrics`, dB) of the bit force and of the bit velocity (and, with torsion, of
the bit torque and angular velocity), on the estimate's window and, with side friction, on its valid
samples only (:attr:`estimators.reconstruction.BitEstimate.valid`): the truth is taken at the estimate's
time samples, which are a contiguous part of the record's. No valid sample: the figures are NaN.
"""

from __future__ import annotations

import numpy as np

from estimators.metrics import quality, quality_ac
from estimators.reconstruction.estimate import BitEstimate

#: The figures of :func:`reconstruction_quality`, in order, all in dB.
QUALITY_FIGURES = ("q_force", "q_ac_force", "q_velocity", "q_ac_velocity")
#: The figures it adds with torsion.
TORSION_QUALITY_FIGURES = ("q_torque", "q_ac_torque", "q_angular_velocity", "q_ac_angular_velocity")


def reconstruction_quality(
    estimate: BitEstimate,
    t: np.ndarray,
    bit_force: np.ndarray,
    bit_velocity: np.ndarray,
    bit_torque: np.ndarray | None = None,
    bit_angular_velocity: np.ndarray | None = None,
) -> dict[str, float]:
    """Q and Q_ac (dB) of ``estimate`` against the true bit force (N) and velocity (m/s) sampled at ``t`` (s),
    and against the true bit torque (N m) and angular velocity (rad/s) when given and estimated."""
    t = np.asarray(t, dtype=float)
    start = int(np.searchsorted(t, estimate.t[0]))
    window = slice(start, start + estimate.t.size)
    if start + estimate.t.size > t.size or not np.array_equal(t[window], estimate.t):
        raise ValueError("the estimate's time samples are not a contiguous part of the truth's t")
    valid = estimate.valid_mask
    pairs = [(bit_force, estimate.bit_force), (bit_velocity, estimate.bit_velocity)]
    names = QUALITY_FIGURES
    if bit_torque is not None and estimate.bit_torque is not None:
        pairs += [(bit_torque, estimate.bit_torque), (bit_angular_velocity, estimate.bit_angular_velocity)]
        names += TORSION_QUALITY_FIGURES
    figures = []
    for truth, estimated in pairs:
        truth, estimated = np.asarray(truth, dtype=float)[window][valid], estimated[valid]
        figures += [quality(truth, estimated), quality_ac(truth, estimated)] if valid.any() else [np.nan, np.nan]
    return dict(zip(names, figures, strict=True))
