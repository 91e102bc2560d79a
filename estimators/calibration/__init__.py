"""Self-calibration of the well from the top signals: travel times, impedances and damping per section, the BHA mass.

* :mod:`~estimators.calibration.admittance`: the top admittance Y(s) = V(0)/W(0) of the string and the bit
  (exact transfer matrices; what the top signals can and cannot see);
* :mod:`~estimators.calibration.spectra`: a periodic drive's averaged spectra, their excited lines and noise;
* :mod:`~estimators.calibration.fit`: the errors-in-variables least squares (CasADi/Ipopt), the Fisher
  information, the string's slowest mode;
* :mod:`~estimators.calibration.calibrator`: :class:`WellCalibrator`, the estimator (prior, continuation,
  identifiability, the calibrated :class:`~estimators.well.Well`).
"""

from estimators.calibration.calibrator import NOT_SEEN, CalibratedValue, WellCalibrator, calibrated_well

__all__ = ["NOT_SEEN", "CalibratedValue", "WellCalibrator", "calibrated_well"]
