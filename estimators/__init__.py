"""The estimators of Auriol, Kazemi, Niculescu (MSSP 2021) on plain arrays and a well description.

One API, scikit-learn's (every estimator subclasses ``sklearn.base.BaseEstimator``, so ``get_params``,
``set_params`` and ``sklearn.base.clone`` work on all of them):

* ``Estimator(well, **settings)``: the constructor only stores the well and the settings; they are checked
  when used. :class:`SwdEstimator` takes no well: the geometry it needs comes with its :class:`SwdRecord`.
* A record is given as its time axis ``t`` (s, uniformly sampled: :func:`estimators.checks.record_step`) and
  its signals sampled at those times: ``fit(t, *signals, **options)`` returns the estimator,
  ``reconstruct(t, ...)`` and ``predict_measurements(t, ...)`` read another record.
  :class:`BitReconstructor` fits to the step of ``t`` only. The signal-processing functions under the
  estimators (filters, spectra, regressors) take that step, ``dt`` (s).
* What is learned ends in ``_`` (``intrinsic_energy_``, ``dt_``, ...); using an estimator before ``fit`` is a
  ValueError (``sklearn.exceptions.NotFittedError``, or the estimator's own naming the field).
  ``predict`` never asks for the well again: a model serves the well it was made for
  (:meth:`SpectralModel.check_well` says whether a record of another well may be given to it).
* Online estimators (:class:`StreamingReconstructor`, :class:`OnlineDirectEstimator`,
  :class:`OnlineJointDirectEstimator`, :class:`SlidingSpectralEstimator`): ``Estimator(well, dt, **settings)``
  (the network's well is its model's), then ``reset()`` and one ``update(*sample)`` per sample, the protocol
  :class:`OnlineEstimator`.

What the package holds:

* the well: :class:`Well`, :class:`Section`, :class:`Survey`, :class:`Bha`, :class:`Bit`, :class:`Rock`;
* bit-state reconstruction from the top signals (section 4): :class:`BitReconstructor` (a record),
  :class:`StreamingReconstructor` (one sample at a time), :func:`reconstruct_bit`,
  :func:`reconstruction_quality`;
* rock estimation (section 5): :class:`DirectEstimator` and :class:`OnlineDirectEstimator`
  (Algorithm 2), :class:`JointDirectEstimator` and :class:`OnlineJointDirectEstimator` (Algorithm 2 on the
  axial and the torque balance, section 7.2), :class:`SwdEstimator` with :class:`SwdRecord` (Algorithm 1),
  :class:`SpectralModel` and :class:`SlidingSpectralEstimator` (Algorithm 3, on a record and online);
  the rock relations (29)-(31);
* the wall friction mu_k from off-bottom rotation (section 7.1): :class:`FrictionEstimator`;
* the noise model and quality figures (42)-(43): :func:`add_noise`, :func:`quality`, :func:`quality_ac`;
  an online estimate's latency after a change: :func:`settling_time`.
* the well's self-calibration from the top signals (beyond the paper): :class:`WellCalibrator`.

SI units everywhere: forces in N (positive in compression), velocities in m/s (positive
downward), eps in Pa. Nothing here knows of the FMU or of co-simulation. Names are imported
on first use (scikit-learn's model selection and networks, and CasADi, only where needed).
"""

from __future__ import annotations

from estimators.lazy import lazy_exports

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
    "JointDirectEstimator": "estimators.joint_direct",
    "OnlineJointDirectEstimator": "estimators.joint_direct",
    "FrictionEstimator": "estimators.friction",
    "SwdEstimator": "estimators.swd",
    "SwdRecord": "estimators.swd",
    "BitPosition": "estimators.swd",
    "SpectralModel": "estimators.spectral_ml",
    "SlidingSpectralEstimator": "estimators.spectral_online",
    "OnlineEstimator": "estimators.online",
    "record_step": "estimators.checks",
    "WellCalibrator": "estimators.calibration",
    "intrinsic_energy_from_vp": "estimators.rock_relations",
    "vp_from_intrinsic_energy": "estimators.rock_relations",
    "add_noise": "estimators.metrics",
    "quality": "estimators.metrics",
    "quality_ac": "estimators.metrics",
    "settling_time": "estimators.metrics",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports("estimators", _EXPORTS, globals())
