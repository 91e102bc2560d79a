"""Bit force and bit velocity from the top force and top velocity (paper section 4), and bit torque and
angular velocity from the top torque and angular velocity (section 7.2).

One package, one module per concern:

* :mod:`~estimators.reconstruction.reconstructor`: :class:`BitReconstructor` (batch, on a record);
* :mod:`~estimators.reconstruction.estimate`: :class:`BitEstimate`, what both return on the valid window;
* :mod:`~estimators.reconstruction.streaming`: :class:`StreamingReconstructor` (one sample at a time);
* :mod:`~estimators.reconstruction.kernels`: the backstepping kernels of one section (eqs. 20-25);
* :mod:`~estimators.reconstruction.backstepping`: the kernels folded into one FIR matrix per well (26)-(28);
* :mod:`~estimators.reconstruction.fir`: FIR matrices and fractional delays;
* :mod:`~estimators.reconstruction.characteristics`: the independent second method (space marching), and
  the one that carries the wall's kinetic friction (section 7.1) with the validity mask;
* :mod:`~estimators.reconstruction.waves`: the axial and torsional wave systems in one form (section 7.2);
* :mod:`~estimators.reconstruction.filtering`: Butterworth pre-filter and the spectral Wiener smoother;
* :mod:`~estimators.reconstruction.quality`: Q and Q_ac (43) of an estimate against the truth.
"""

from estimators.lazy import lazy_exports

_EXPORTS = {
    "reconstruction_quality": "estimators.reconstruction.quality",
    "BitEstimate": "estimators.reconstruction.estimate",
    "BitReconstructor": "estimators.reconstruction.reconstructor",
    "reconstruct_bit": "estimators.reconstruction.reconstructor",
    "record_step": "estimators.checks",
    "trim_samples": "estimators.reconstruction.reconstructor",
    "StreamingReconstructor": "estimators.reconstruction.streaming",
    "METHODS": "estimators.reconstruction.options",
    "SMOOTHERS": "estimators.reconstruction.options",
    "DEFAULT_SMOOTHER": "estimators.reconstruction.options",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports("estimators.reconstruction", _EXPORTS, globals())
