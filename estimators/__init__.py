"""The estimators of Auriol, Kazemi, Niculescu (MSSP 2021) on plain arrays and a well description.

* the well: :class:`Well`, :class:`Section`, :class:`Survey`, :class:`Bha`, :class:`Bit`, :class:`Rock`;
* bit-state reconstruction from the top signals (section 4): :class:`BitReconstructor` (a record),
  :class:`StreamingReconstructor` (one sample at a time), :func:`reconstruct_bit`,
  :func:`reconstruction_quality`;
* rock estimation (section 5): :class:`DirectEstimator` and :class:`OnlineDirectEstimator`
  (Algorithm 2), :class:`SwdEstimator` with :class:`SwdRecord` (Algorithm 1),
  :class:`SpectralModel` (Algorithm 3); the rock relations (29)-(31);
* the noise model and quality figures (42)-(43): :func:`add_noise`, :func:`quality`, :func:`quality_ac`;
* the well's self-calibration from the top signals (beyond the paper): :class:`WellCalibrator`.

SI units everywhere: forces in N (positive in compression), velocities in m/s (positive
downward), eps in Pa. Nothing here knows of the FMU or of co-simulation. Names are imported
on first use (scikit-learn and CasADi only where needed).
"""

from __future__ import annotations

from estimators._lazy import lazy_exports

_EXPORTS = {
    "Well": "estimators.well",
    "Section": "estimators.well",
    "Survey": "estimators.well",
    "Bha": "estimators.well",
    "Bit": "estimators.well",
    "Rock": "estimators.well",
    "BitEstimate": "estimators.reconstruction",
    "BitReconstructor": "estimators.reconstruction",
    "StreamingReconstructor": "estimators.reconstruction",
    "reconstruct_bit": "estimators.reconstruction",
    "reconstruction_quality": "estimators.reconstruction",
    "DirectEstimator": "estimators.direct",
    "OnlineDirectEstimator": "estimators.direct",
    "SwdEstimator": "estimators.swd",
    "SwdRecord": "estimators.swd",
    "BitPosition": "estimators.swd",
    "SpectralModel": "estimators.spectral_ml",
    "WellCalibrator": "estimators.calibration",
    "intrinsic_energy_from_vp": "estimators.rock_relations",
    "vp_from_intrinsic_energy": "estimators.rock_relations",
    "add_noise": "estimators.metrics",
    "quality": "estimators.metrics",
    "quality_ac": "estimators.metrics",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports("estimators", _EXPORTS, globals())
