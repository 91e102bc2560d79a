"""Rock estimation from measurements: reconstruction -> Algorithm 2 (direct) or Algorithm 1 (SWD).

Shared by ``drillcosim estimate`` and the studies. Inputs: the well the estimators
assume, the measured top force (N) and top velocity (m/s) on a uniform grid, and for
SWD the record of :mod:`cosim.geophones`. eps in Pa at the API (MPa only on screen).

Fusion (paper section 6.2.4): Algorithm 1 is an alternating minimization that needs
a starting Vp. ``vp_init_from``:

* ``"xcorr"``: the paper's start from the cross-correlation delays (our stacked
  version, :func:`estimators._swd_fit.scan`);
* ``"direct"``: Vp0 = (31)^-1 of Algorithm 2's eps on the same reconstruction;
* ``"ml"``: Vp0 = (31)^-1 of the network's eps (a callable supplied by the caller,
  since the trained model is a file of its own).

Vp0 is clipped into the SWD search range: (31)^-1 of a poor eps can fall outside it.

Point values. The measurement files and the studies sample the top force at its point
values (:func:`cosim.simulation.point_samples`). Noise-free Algorithm 2 is then off by
+0.02 / +0.01 / +0.00 % in sand, sandstone, granite with the simulator's interpolated
input (the default), -1.5 / -0.9 / -0.7 % with held inputs, and +2.5 / -0.8 / -2.3 %
when the held value is taken as the point value (half a step of lag against the
velocity); measured.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from estimators.direct import DirectEstimator
from estimators.joint_direct import BIT_SIGNALS, JointDirectEstimator, white_bit_noise
from estimators.reconstruction import BitEstimate, BitReconstructor
from estimators.reconstruction.noise import LinearNoise, stack_noises
from estimators.rock_relations import vp_from_intrinsic_energy
from estimators.swd import BitPosition, SwdEstimator, SwdRecord
from estimators.well import Well

VP_INIT_SOURCES = ("xcorr", "direct", "ml")


@dataclass(frozen=True)
class RockEstimate:
    """One estimate: eps (Pa), and where estimated w_f (N), Vp, Vs, the starting Vp (m/s); wall time (s)
    of the estimator alone (reconstruction excluded: ``reconstruction_time_s``)."""

    intrinsic_energy: float
    wall_time: float
    reconstruction_time: float
    friction_weight: float | None = None
    vp: float | None = None
    vs: float | None = None
    vp_init: float | None = None
    noise_compensated: bool | None = None

    def as_json(self) -> dict[str, float]:
        """The ``--json`` object: ``intrinsic_energy_mpa``, ``wall_time_s`` and the fields estimated."""
        out = {"intrinsic_energy_mpa": self.intrinsic_energy / 1e6, "wall_time_s": self.wall_time,
               "reconstruction_time_s": self.reconstruction_time}
        optional = {"friction_weight": self.friction_weight, "vp": self.vp, "vs": self.vs, "vp_init": self.vp_init,
                    "noise_compensated": self.noise_compensated}
        out.update({key: value for key, value in optional.items() if value is not None})
        return out


def reconstruct(reconstructor: BitReconstructor, t: np.ndarray, top_force: np.ndarray,
                top_velocity: np.ndarray, top_torque: np.ndarray | None = None,
                top_angular_velocity: np.ndarray | None = None) -> tuple[BitEstimate, float]:
    """The bit estimate on the valid window and the reconstruction's wall time (s); the top torque (N m) and
    angular velocity (rad/s) for a reconstructor with torsion."""
    began = time.perf_counter()
    estimate = reconstructor.reconstruct(t, top_force, top_velocity, top_torque, top_angular_velocity)
    return estimate, time.perf_counter() - began


class ImplausibleEstimate(ValueError):
    """An estimate no rock and no bit can have (e.g. eps <= 0 or w_f < 0): most often the well the estimator
    assumes is not the one the measurements come from."""


def linear_options(options: Mapping[str, object] | None) -> dict[str, object]:
    """Algorithm 2's reconstruction: ``options`` (BitReconstructor keywords) without the Wiener smoother. Its
    gain depends on the record, so the noise it leaves cannot be taken out of the fit, while a linear
    reconstruction's can (measured at SNR 5, paper's case, 20 s: plain least squares on the Wiener estimate
    -7.8 / -0.5 / +4.6 % in sand, sandstone, granite; compensated on the linear one +0.3 / +0.7 / +1.6 %)."""
    return {**(options or {}), "smoother": None}


def at_bit_speed(well: Well, bit_angular_velocity: np.ndarray) -> Well:
    """``well`` with the bit law's omega (8) the mean of the bit's angular velocity (rad/s): with torsion the bit
    turns with the string, not at the scenario's ``bit.omega``."""
    omega = float(np.mean(bit_angular_velocity))
    return dataclasses.replace(well, bit=dataclasses.replace(well.bit, omega=omega))


def estimate_direct(well: Well, bit: BitEstimate, reconstruction_time: float = 0.0) -> RockEstimate:
    """Algorithm 2 (batch, (40)) on a bit estimate: eps and w_f = W_bha - C, the noise of the estimate taken
    out of the fit when the estimate carries its noise model (a linear reconstruction, :func:`linear_options`);
    with the bit's angular velocity reconstructed, the law's omega is its mean (:func:`at_bit_speed`). Every
    sample is fitted: ValueError when the estimate marks some invalid.

    Raises :class:`ImplausibleEstimate` when eps <= 0 or w_f < 0: the bit law (8) has w_b >= w_f >= 0
    and a rock that resists cutting, so such numbers say the assumed well (its travel times, impedances,
    weights) or the record does not fit, not something about the rock.
    """
    if bit.valid is not None and not np.all(bit.valid):
        invalid = 100 * (1 - bit.valid_fraction)
        raise ValueError(f"the axial fit uses every sample, and the reconstruction marks {invalid:.1f} % of them "
                         "invalid (the string not sliding); allowed the joint fit (with the bit's torque and "
                         "angular velocity) or a record where the string slides throughout")
    if bit.bit_angular_velocity is not None:
        well = at_bit_speed(well, bit.bit_angular_velocity)
    began = time.perf_counter()
    fit = DirectEstimator(well).fit(bit.bit_force, bit.bit_velocity, _step(bit), bit.noise)
    _plausible(fit.intrinsic_energy_, fit.friction_weight_)
    return RockEstimate(fit.intrinsic_energy_, time.perf_counter() - began, reconstruction_time,
                        friction_weight=fit.friction_weight_, noise_compensated=fit.noise_compensated_)


def _plausible(intrinsic_energy: float, friction_weight: float) -> None:
    """:class:`ImplausibleEstimate` when eps <= 0 or w_f < 0 (:func:`estimate_direct`)."""
    problems = [f"eps = {intrinsic_energy / 1e6:.4g} MPa (allowed > 0)"] if not intrinsic_energy > 0 else []
    if not friction_weight >= 0.0:
        problems.append(f"w_f = {friction_weight:.6g} N (allowed >= 0)")
    if problems:
        raise ImplausibleEstimate(f"Algorithm 2 gives {' and '.join(problems)}: physically impossible; check that the "
                                  "well description matches the well the measurements come from")


def _white_levels(signals: Mapping[str, np.ndarray], names: tuple[str, ...]) -> dict[str, float]:
    """The white-noise variance each column shows in the upper half of its band
    (:func:`estimators.reconstruction.filtering.white_noise_variance`, 0 for a clean record)."""
    from estimators.reconstruction.filtering import white_noise_variance

    return {name: white_noise_variance(np.asarray(signals[name], dtype=float)) for name in names}


def estimate_joint_direct(well: Well, signals: Mapping[str, np.ndarray], dt: float, valid: np.ndarray | None = None,
                          noise: LinearNoise | None = None, reconstruction_time: float = 0.0) -> RockEstimate:
    """Algorithm 2 on both bit balances (:class:`estimators.JointDirectEstimator`): eps and w_f from the bit
    force, velocity, torque and angular velocity (``signals`` by the names of
    :data:`estimators.joint_direct.BIT_SIGNALS`, every ``dt`` s) on the ``valid`` samples; ``noise``: the
    noise model of the four bit signals (channels (v, w, Omega, tau)), or None. :class:`ImplausibleEstimate` as
    :func:`estimate_direct`."""
    began = time.perf_counter()
    fit = JointDirectEstimator(well).fit(*(signals[name] for name in BIT_SIGNALS), dt, valid=valid, noise=noise)
    _plausible(fit.intrinsic_energy_, fit.friction_weight_)
    return RockEstimate(fit.intrinsic_energy_, time.perf_counter() - began, reconstruction_time,
                        friction_weight=fit.friction_weight_, noise_compensated=fit.noise_compensated_)


def estimate_reconstructed_joint(well: Well, bit: BitEstimate, reconstruction_time: float = 0.0) -> RockEstimate:
    """Algorithm 2 on both bit balances (:func:`estimate_joint_direct`) on a reconstruction with torsion: its
    four bit signals on its valid samples, with the noise model of a linear reconstruction (``joint_noise``,
    :func:`linear_options`; the fit is not compensated without it)."""
    if bit.bit_torque is None:
        raise ValueError("the bit estimate has no bit torque: allowed a reconstruction with torsion = True")
    signals = {name: getattr(bit, name) for name in BIT_SIGNALS}
    return estimate_joint_direct(well, signals, _step(bit), bit.valid_mask, bit.joint_noise, reconstruction_time)


def estimate_recorded_direct(well: Well, signals: Mapping[str, np.ndarray], dt: float,
                             valid: np.ndarray | None = None, joint: bool = True) -> RockEstimate:
    """Algorithm 2 on recorded bit signals (a downhole sensor sub's, or a simulation's truth with noise added),
    their noise white at the level each shows (:func:`_white_levels`): jointly with the torque balance
    (:func:`estimate_joint_direct`), or the axial balance alone (:class:`DirectEstimator`; with the bit's
    angular velocity recorded, the law's omega is its mean), which uses every sample (``valid`` all true)."""
    if joint:
        level = _white_levels(signals, BIT_SIGNALS)
        noise = stack_noises(white_bit_noise(dt, level["bit_velocity"], level["bit_force"]),
                             white_bit_noise(dt, level["bit_angular_velocity"], level["bit_torque"]))
        return estimate_joint_direct(well, signals, dt, valid, noise)
    if valid is not None and not np.all(valid):
        raise ValueError("valid: the axial fit uses every sample, and some are marked invalid; allowed the joint fit "
                         "(with the bit's torque and angular velocity) or no invalid samples")
    if "bit_angular_velocity" in signals:
        well = at_bit_speed(well, signals["bit_angular_velocity"])
    began = time.perf_counter()
    level = _white_levels(signals, ("bit_force", "bit_velocity"))
    fit = DirectEstimator(well).fit(signals["bit_force"], signals["bit_velocity"], dt,
                                    white_bit_noise(dt, level["bit_velocity"], level["bit_force"]))
    _plausible(fit.intrinsic_energy_, fit.friction_weight_)
    return RockEstimate(fit.intrinsic_energy_, time.perf_counter() - began, 0.0, friction_weight=fit.friction_weight_,
                        noise_compensated=fit.noise_compensated_)


def estimate_swd(well: Well, bit: BitEstimate, record: SwdRecord, vp_init_from: str = "xcorr",
                 ml_intrinsic_energy: Callable[[], float] | None = None,
                 reconstruction_time: float = 0.0) -> RockEstimate:
    """Algorithm 1 on a bit estimate and a record, started as ``vp_init_from`` says (module docstring).

    The wall time includes the start's own estimate (Algorithm 2 or the network) when fused.
    """
    if vp_init_from not in VP_INIT_SOURCES:
        raise ValueError(f"vp_init_from = {vp_init_from!r} is out of range: allowed one of {VP_INIT_SOURCES}")
    began = time.perf_counter()
    estimator = SwdEstimator()
    if vp_init_from == "direct":
        estimator.vp_init = _vp_start(estimate_direct(well, bit).intrinsic_energy, estimator)
    elif vp_init_from == "ml":
        if ml_intrinsic_energy is None:
            raise ValueError("vp_init_from = 'ml' needs the network's estimate (a trained model)")
        estimator.vp_init = _vp_start(ml_intrinsic_energy(), estimator)
    estimator.fit(record, bit.bit_force, _step(bit))
    if not estimator.intrinsic_energy_ > 0.0:
        raise ImplausibleEstimate(f"Algorithm 1 gives Vp = {estimator.vp_:.6g} m/s, so eps = (31)(Vp) = "
                                  f"{estimator.intrinsic_energy_ / 1e6:.4g} MPa (allowed > 0: (31) needs Vp > "
                                  f"{vp_from_intrinsic_energy(0.0):.0f} m/s): physically impossible")
    return RockEstimate(estimator.intrinsic_energy_, time.perf_counter() - began, reconstruction_time,
                        vp=estimator.vp_, vs=estimator.vs_, vp_init=estimator.vp_init_)


#: How far the bit position of an SWD record may lie from the well's (m, and rad of inclination): the record
#: and the survey describe the same bit to well within a survey station's spacing.
BIT_POSITION_TOLERANCE = (1.0, np.radians(0.5))


def check_record_well(record: SwdRecord, well: Well) -> None:
    """ValueError unless the SWD record's bit is where ``well`` puts it (departure, true vertical depth,
    inclination within :data:`BIT_POSITION_TOLERANCE`): a record of another well, or of another depth."""
    mine = BitPosition.of_well(well)
    distance, angle = BIT_POSITION_TOLERANCE
    if (abs(record.bit.x - mine.x) > distance or abs(record.bit.tvd - mine.tvd) > distance
            or abs(record.bit.inclination - mine.inclination) > angle):
        raise ValueError(f"the SWD record's bit is at departure {record.bit.x:.1f} m, TVD {record.bit.tvd:.1f} m, "
                         f"inclination {np.degrees(record.bit.inclination):.2f} deg; the well puts it at "
                         f"{mine.x:.1f} m, {mine.tvd:.1f} m, {np.degrees(mine.inclination):.2f} deg: allowed within "
                         f"{distance:g} m and {np.degrees(angle):g} deg (a record of another well or depth?)")


def _vp_start(intrinsic_energy: float, estimator: SwdEstimator) -> float:
    """(31)^-1 of eps (Pa), clipped into the estimator's Vp range (m/s)."""
    low, high = estimator.vp_bounds
    return float(np.clip(vp_from_intrinsic_energy(intrinsic_energy), low, high))


def _step(bit: BitEstimate) -> float:
    return float(bit.t[1] - bit.t[0])
