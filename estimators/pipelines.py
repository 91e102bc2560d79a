"""Rock estimation from measurements: reconstruction -> Algorithm 2 (direct) or Algorithm 1 (SWD).

Shared by ``drillcosim estimate`` and the studies. Inputs: the well the estimators
assume, the measured top force (N) and top velocity (m/s) on a uniform grid, and for
SWD the record of :mod:`cosim.run.geophones`. eps in Pa at the API (MPa only on screen).

Fusion (paper section 6.2.4): Algorithm 1 is an alternating minimization that needs
a starting Vp. ``vp_init_from``:

* ``"xcorr"``: the paper's start from the cross-correlation delays (our stacked
  version, :func:`estimators.swd_fit.scan`);
* ``"direct"``: Vp0 = (31)^-1 of Algorithm 2's eps on the same reconstruction;
* ``"ml"``: Vp0 = (31)^-1 of the network's eps (a callable supplied by the caller,
  since the trained model is a file of its own).

Vp0 is clipped into the SWD search range: (31)^-1 of a poor eps can fall outside it.

What each estimate assumed and where the record breaks it (:class:`RockEstimate`'s ``warnings``, printed
as ``warning:`` lines and given in ``--json``): a number is given with a warning where it is still the
best estimate, refused (ValueError) only where no number is meaningful (eps <= 0). The checks:

* a formation change inside the window (Algorithm 2's segments disagree, :mod:`estimators.direct`; for the
  joint fit on its axial balance);
* a fit that explains little (``explained`` under :data:`MIN_EXPLAINED`);
* an eps the record holds too little of: fitted on under :data:`MIN_FIT_SPAN` s, or with a standard error
  over :data:`MAX_RELATIVE_ERROR` of it (:func:`precision_warnings`);
* a mostly invalid record (valid samples under :data:`MIN_VALID_FRACTION`);
* w_f < 0 (the static description off; eps unaffected, w_f absorbs the static load);
* Algorithm 1's start clipped into its search range;
* for the wall friction (:func:`friction_warnings`): the bit on bottom, rotation that is not steady.

Point values. The measurement files and the studies sample the top force at its point
values (:func:`cosim.run.simulation.point_samples`): a held value taken as the point value lags
the force half a step against the velocity, which biases Algorithm 2.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from estimators.checks import record_step
from estimators.direct import MIN_SEGMENT, DirectEstimator, Segment
from estimators.friction import FrictionEstimator
from estimators.joint_direct import BIT_SIGNALS, JointDirectEstimator, white_bit_noise
from estimators.reconstruction import BitEstimate, BitReconstructor
from estimators.reconstruction.noise import LinearNoise, stack_noises
from estimators.reconstruction.options import default_method
from estimators.rock_relations import vp_from_intrinsic_energy
from estimators.swd import BitPosition, SwdEstimator, SwdRecord
from estimators.well import Well

VP_INIT_SOURCES = ("xcorr", "direct", "ml")
#: Below this share of valid samples (the string sliding) a record is mostly invalid: warned.
MIN_VALID_FRACTION = 0.5
#: Below this share of the bit balance's signal explained (noise taken out, :mod:`estimators.direct`) the fit
#: explains little: warned. One rock explains about all of it, a record across a formation change much less.
MIN_EXPLAINED = 0.5
#: The formation-change test's level: the segments disagree when X^2's p-value is under it and the largest
#: segment eps exceeds the smallest by this factor (the paper's rocks differ by 3 or more; noise and model
#: error alone stay well under it).
CHANGE_P_VALUE = 1e-3
CHANGE_RATIO = 1.25
#: Algorithm 2's eps is warned of when its Newey-West standard error (``DirectEstimator.standard_error_``) exceeds
#: this share of it: two standard errors then exceed the CHANGE_RATIO - 1 = 25 % by which the formation-change
#: test tells two rocks apart, so the record cannot tell eps from a rock 25 % off. (SNR 5, 30 s: 3 % in
#: sandstone, 5-6 % in granite, 8-11 % in sand; 5 s of sand up to 20 %.)
MAX_RELATIVE_ERROR = (CHANGE_RATIO - 1.0) / 2.0
#: ... and when the fitted span (s, edges dropped; the valid runs' sum) is under this: the shortest segment the
#: formation-change test fits alone (:data:`estimators.direct.MIN_SEGMENT`), 4 Bartlett windows of
#: :data:`estimators.direct.HAC_LAG` s, about 4 periods of the paper's 1 Hz drive and 2.5 of the string's lowest
#: quarter-wave mode (0.63 Hz). On a shorter span the standard error understates the error (its window covers
#: much of the record, whose residual the fit makes orthogonal to the regressor; by 12 % in sigma at a quarter of
#: it, Kiefer and Vogelsang's fixed-b mean 1 - b + b^2/3 for b = 1/4): at SNR 5 in sandstone (57 MPa) a 2 s record
#: (0.2 s fitted) gives eps from 1 to 195 MPa, or <= 0, over five seeds, a 2.5 s one (0.7 s fitted) 57 to 79.5 MPa at
#: standard errors of 7 to 11 MPa, a 5 s one (3.2 s fitted) 58 to 65 MPa at 4 to 5 MPa.
MIN_FIT_SPAN = MIN_SEGMENT
#: The friction window's bit is taken as on bottom when the weight on bit its marched force implies,
#: w(L) + W_bha, exceeds this share of W_bha: off bottom it is 0 up to the static description's error
#: (off_bottom.toml's window), on bottom the weight on bit (stick_slip.toml's).
ON_BOTTOM_SHARE = 0.2
#: The friction fit explains little when the top torque's rms misfit exceeds this share of the wall's torque
#: mu_k S (a steady window is far under it, stick-slip far over it).
MAX_TORQUE_MISFIT = 0.1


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
    r_squared: float | None = None
    explained: float | None = None
    valid_fraction: float | None = None
    warnings: tuple[str, ...] = ()

    def as_json(self) -> dict[str, object]:
        """The ``--json`` object: ``intrinsic_energy_mpa``, ``wall_time_s``, the fields estimated or checked and
        ``warnings`` (a list, empty when the record breaks none of the estimator's assumptions)."""
        out: dict[str, object] = {
            "intrinsic_energy_mpa": self.intrinsic_energy / 1e6,
            "wall_time_s": self.wall_time,
            "reconstruction_time_s": self.reconstruction_time,
        }
        optional = {
            "friction_weight": self.friction_weight,
            "vp": self.vp,
            "vs": self.vs,
            "vp_init": self.vp_init,
            "noise_compensated": self.noise_compensated,
            "r_squared": self.r_squared,
            "explained": self.explained,
            "valid_fraction": self.valid_fraction,
        }
        out.update({key: value for key, value in optional.items() if value is not None})
        out["warnings"] = list(self.warnings)
        return out


def reconstruct(
    reconstructor: BitReconstructor,
    t: np.ndarray,
    top_force: np.ndarray,
    top_velocity: np.ndarray,
    top_torque: np.ndarray | None = None,
    top_angular_velocity: np.ndarray | None = None,
) -> tuple[BitEstimate, float]:
    """The bit estimate on the valid window and the reconstruction's wall time (s); the top torque (N m) and
    angular velocity (rad/s) for a reconstructor with torsion."""
    began = time.perf_counter()
    estimate = reconstructor.reconstruct(t, top_force, top_velocity, top_torque, top_angular_velocity)
    return estimate, time.perf_counter() - began


class ImplausibleEstimate(ValueError):
    """An estimate no rock can have (eps <= 0): most often the well the estimator assumes is not the one the
    measurements come from. (w_f < 0 is a warning: it says the static description is off, not the rock.)"""


def linear_options(options: Mapping[str, object] | None) -> dict[str, object]:
    """Algorithm 2's reconstruction: ``options`` (BitReconstructor keywords) without the Wiener smoother. Its
    gain depends on the record, so the noise it leaves cannot be taken out of the fit, while a linear
    reconstruction's can (docs/decisions.md, "Errors in variables")."""
    return {**(options or {}), "smoother": None}


def at_bit_speed(well: Well, bit_angular_velocity: np.ndarray) -> Well:
    """``well`` with the bit law's omega (8) the mean of the bit's angular velocity (rad/s): with torsion the bit
    turns with the string, not at the scenario's ``bit.omega`` (:meth:`estimators.well.Well.at_bit_speed`)."""
    return well.at_bit_speed(float(np.mean(bit_angular_velocity)))


def estimate_direct(well: Well, bit: BitEstimate, reconstruction_time: float = 0.0) -> RockEstimate:
    """Algorithm 2 (batch, (40)) on a bit estimate: eps and w_f = W_bha - C, the noise of the estimate taken
    out of the fit when the estimate carries its noise model (a linear reconstruction, :func:`linear_options`);
    with the bit's angular velocity reconstructed, the law's omega is its mean on the valid samples
    (:func:`at_bit_speed`). Fitted on the samples the estimate marks valid (each run alone), with the checks of
    the module docstring.

    Raises :class:`ImplausibleEstimate` when eps <= 0: the bit law (8) has a rock that resists cutting.
    """
    if bit.bit_angular_velocity is not None:
        well = at_bit_speed(well, bit.bit_angular_velocity[bit.valid_mask])
    return _axial_fit(well, bit.t, bit.bit_force, bit.bit_velocity, bit.noise, bit.valid, reconstruction_time)


def _axial_fit(
    well: Well,
    t: np.ndarray,
    bit_force: np.ndarray,
    bit_velocity: np.ndarray,
    noise: LinearNoise | None,
    valid: np.ndarray | None,
    reconstruction_time: float,
) -> RockEstimate:
    """:class:`DirectEstimator` on the valid samples of the record at the times t (s), as a :class:`RockEstimate`
    with its warnings."""
    began = time.perf_counter()
    fit = DirectEstimator(well).fit(t, bit_force, bit_velocity, noise, valid)
    valid_fraction = 1.0 if valid is None else float(np.mean(valid))
    warnings = (
        _plausible(fit.intrinsic_energy_, fit.friction_weight_)
        + valid_warnings(valid_fraction)
        + fit_warnings(fit, float(t[0]))
    )
    return RockEstimate(
        fit.intrinsic_energy_,
        time.perf_counter() - began,
        reconstruction_time,
        friction_weight=fit.friction_weight_,
        noise_compensated=fit.noise_compensated_,
        r_squared=fit.r_squared_,
        explained=fit.explained_ if np.isfinite(fit.explained_) else None,
        valid_fraction=valid_fraction,
        warnings=tuple(warnings),
    )


def _plausible(intrinsic_energy: float, friction_weight: float) -> list[str]:
    """:class:`ImplausibleEstimate` when eps <= 0 (no rock; no number is meaningful); the warning when w_f < 0,
    where eps still is the best estimate: w_f = W_bha - C takes whatever static load the top signals cannot see
    (the survey's, the mud's, the BHA weight's errors), and eps does not depend on it."""
    if not intrinsic_energy > 0:
        raise ImplausibleEstimate(
            f"Algorithm 2 gives eps = {intrinsic_energy / 1e6:.4g} MPa (allowed > 0): "
            "physically impossible; check that the well description matches the well the "
            "measurements come from"
        )
    if friction_weight >= 0.0:
        return []
    return [
        f"w_f = {friction_weight:.6g} N (allowed >= 0): the static description (survey, mud density, BHA weight) "
        "is off by at least that load; eps does not depend on it (w_f takes the static load the top signals "
        "cannot see), w_f is not the bit's"
    ]


def valid_warnings(valid_fraction: float) -> list[str]:
    """The warning on a mostly invalid record: under :data:`MIN_VALID_FRACTION` of its samples valid."""
    if valid_fraction >= MIN_VALID_FRACTION:
        return []
    return [
        f"only {valid_fraction:.0%} of the samples are valid (the string sliding; warned under "
        f"{MIN_VALID_FRACTION:.0%}): the estimate rests on the minority of the record"
    ]


def fit_warnings(fit: DirectEstimator, t0: float = 0.0) -> list[str]:
    """The warnings of Algorithm 2's own checks (:mod:`estimators.direct`): a formation change inside the window
    (:func:`change_warnings`), a fit that explains little (under :data:`MIN_EXPLAINED`) and an eps the record holds
    too little of (:func:`precision_warnings`); ``t0``: the time (s) of the fit's first sample."""
    warnings = change_warnings(fit, t0) + precision_warnings(fit)
    if fit.explained_ < MIN_EXPLAINED:  # NaN (not determined under the noise) warns of nothing
        warnings.append(
            f"the bit law explains {fit.explained_:.0%} of the bit balance's signal (noise taken out; "
            f"warned under {MIN_EXPLAINED:.0%}): the record breaks the fit's assumptions (one rock, the "
            "well as described)"
        )
    return warnings


def precision_warnings(fit: DirectEstimator) -> list[str]:
    """The warnings of an eps the record holds too little of: a fitted span under :data:`MIN_FIT_SPAN` s (its
    standard error understates the error there), else a standard error over :data:`MAX_RELATIVE_ERROR` of eps."""
    span = fit.span_
    eps, error = fit.intrinsic_energy_, fit.standard_error_
    if span < MIN_FIT_SPAN:
        return [
            f"eps = {eps / 1e6:.4g} MPa rests on {span:.3g} s of record (edges dropped; warned under "
            f"{MIN_FIT_SPAN:g} s): too short for its standard error ({error / 1e6:.2g} MPa) to say how far off it "
            "is (with noise at SNR 5, spans under 1 s give eps off by 30 % and more): fit a longer record"
        ]
    if not error > MAX_RELATIVE_ERROR * abs(eps):
        return []
    return [
        f"eps = {eps / 1e6:.4g} +- {error / 1e6:.2g} MPa (Newey-West standard error, {error / abs(eps):.0%} of it; "
        f"warned over {MAX_RELATIVE_ERROR:.1%}): the record is too short or too noisy to tell eps from a rock "
        f"{CHANGE_RATIO - 1:.0%} off: fit a longer record"
    ]


def change_warnings(fit: DirectEstimator, t0: float = 0.0) -> list[str]:
    """The warning of a formation change inside the window: the axial fit's segments disagree (p-value under
    :data:`CHANGE_P_VALUE`, eps apart by :data:`CHANGE_RATIO`); it lists them, at ``t0`` (s) + their times."""
    if not formation_change(fit.segments_, fit.change_p_value_):
        return []
    pieces = ", ".join(
        f"{s.intrinsic_energy / 1e6:.3g} +- {s.standard_error / 1e6:.2g} MPa at t = "
        f"{t0 + s.start:.1f}-{t0 + s.end:.1f} s"
        for s in fit.segments_
    )
    return [
        f"eps changes along the record beyond its noise ({pieces}; p = {fit.change_p_value_:.1g}): a formation "
        "change inside the window? The fit assumes one rock, so its eps is none of them: cut the record at the "
        "change and fit each part alone"
    ]


def bit_change_warnings(well: Well, bit: BitEstimate) -> list[str]:
    """:func:`change_warnings` of Algorithm 2 fitted on a bit estimate (its valid samples, its noise taken out when
    it carries its model): the check of one rock for the estimators that assume it without a test of their own."""
    fit = DirectEstimator(well).fit(bit.t, bit.bit_force, bit.bit_velocity, bit.noise, bit.valid)
    return change_warnings(fit, float(bit.t[0]))


def record_change_warnings(well: Well, t: np.ndarray, top_force: np.ndarray, top_velocity: np.ndarray) -> list[str]:
    """:func:`bit_change_warnings` on the linear reconstruction of a record (t s, top force N, top velocity m/s;
    the characteristics for a well with side friction): for Algorithm 3, whose features are the whole record's."""
    options = linear_options({"method": default_method(well.friction.static > 0.0)})
    bit = BitReconstructor(well, **options).fit(t).reconstruct(t, top_force, top_velocity)
    return bit_change_warnings(well, bit)


def _joint_change_warnings(
    well: Well, signals: Mapping[str, np.ndarray], valid: np.ndarray | None, axial_noise: LinearNoise | None
) -> list[str]:
    """The formation-change test of the joint fit, on its axial balance (:class:`DirectEstimator` on the same
    valid samples, omega their mean bit speed, the axial noise model): the joint fit shares eps between both
    balances, so a change shows in the axial one. Nothing where the axial balance alone cannot be fitted (too
    noisy: the joint fit's means carry it)."""
    omega = np.asarray(signals["bit_angular_velocity"])
    mask = np.ones(omega.size, bool) if valid is None else np.asarray(valid, bool)
    try:
        fit = DirectEstimator(at_bit_speed(well, omega[mask])).fit(
            signals["t"], signals["bit_force"], signals["bit_velocity"], axial_noise, mask
        )
    except ValueError:
        return []
    return change_warnings(fit, float(signals["t"][0]))


def friction_warnings(fit: FrictionEstimator, well: Well) -> list[str]:
    """The warnings of a wall-friction fit (:class:`estimators.friction.FrictionEstimator`): the bit on bottom
    (the weight on bit w(L) + W_bha over :data:`ON_BOTTOM_SHARE` of W_bha: mu_k then takes the bit's torque, or
    the static description is off), and a top torque the steady model does not explain (rms misfit over
    :data:`MAX_TORQUE_MISFIT` of mu_k S: no steady rotation in the window)."""
    warnings = []
    weight = well.bha_weight()
    on_bit = fit.bit_force_ + weight
    if on_bit > ON_BOTTOM_SHARE * weight:
        warnings.append(
            f"the window's bit force w(L) = {fit.bit_force_:.4g} N puts {on_bit:.4g} N on the bit (off "
            f"bottom it hangs free, w(L) = -W_bha = {-weight:.4g} N; warned over {ON_BOTTOM_SHARE:.0%} of "
            "W_bha): the bit on bottom? mu_k then takes the bit's torque and is not the wall's (or the "
            "static description, survey, mud, BHA weight, is off)"
        )
    wall = abs(fit.kinetic_friction_ * fit.contact_integral_)
    if fit.residual_rms_ > MAX_TORQUE_MISFIT * wall:
        warnings.append(
            f"the top torque departs from the steady fit by {fit.residual_rms_:.4g} N m rms "
            f"({fit.residual_rms_ / wall:.0%} of the wall's torque, warned over {MAX_TORQUE_MISFIT:.0%}): "
            "the string does not rotate steadily in the window (stick-slip?)"
        )
    return warnings


def formation_change(segments: tuple[Segment, ...], p_value: float) -> bool:
    """Whether the segments' eps disagree beyond their noise and by more than :data:`CHANGE_RATIO`."""
    if not p_value < CHANGE_P_VALUE:
        return False
    eps = [s.intrinsic_energy for s in segments]
    return min(eps) <= 0.0 or max(eps) > CHANGE_RATIO * min(eps)


def _white_levels(signals: Mapping[str, np.ndarray], names: tuple[str, ...]) -> dict[str, float]:
    """The white-noise variance each column shows in the upper half of its band
    (:func:`estimators.reconstruction.filtering.white_noise_variance`, 0 for a clean record)."""
    from estimators.reconstruction.filtering import white_noise_variance

    return {name: white_noise_variance(np.asarray(signals[name], dtype=float)) for name in names}


def estimate_joint_direct(
    well: Well,
    signals: Mapping[str, np.ndarray],
    valid: np.ndarray | None = None,
    noise: LinearNoise | None = None,
    reconstruction_time: float = 0.0,
    axial_noise: LinearNoise | None = None,
) -> RockEstimate:
    """Algorithm 2 on both bit balances (:class:`estimators.JointDirectEstimator`): eps and w_f from the bit
    force, velocity, torque and angular velocity (``signals`` by the names of
    :data:`estimators.joint_direct.BIT_SIGNALS`, at the times ``t`` s) on the ``valid`` samples;
    ``noise``: the noise model of the four bit signals (channels (v, w, Omega, tau)), or None; ``axial_noise``:
    that of (v, w) alone, for the formation-change test on the axial balance (:func:`_joint_change_warnings`).
    :class:`ImplausibleEstimate` and the w_f, valid-fraction and formation-change warnings as
    :func:`estimate_direct`."""
    began = time.perf_counter()
    fit = JointDirectEstimator(well).fit(
        signals["t"], *(signals[name] for name in BIT_SIGNALS), valid=valid, noise=noise
    )
    valid_fraction = 1.0 if valid is None else float(np.mean(valid))
    warnings = (
        _plausible(fit.intrinsic_energy_, fit.friction_weight_)
        + valid_warnings(valid_fraction)
        + _joint_change_warnings(well, signals, valid, axial_noise)
    )
    return RockEstimate(
        fit.intrinsic_energy_,
        time.perf_counter() - began,
        reconstruction_time,
        friction_weight=fit.friction_weight_,
        noise_compensated=fit.noise_compensated_,
        valid_fraction=valid_fraction,
        warnings=tuple(warnings),
    )


def estimate_reconstructed_joint(well: Well, bit: BitEstimate, reconstruction_time: float = 0.0) -> RockEstimate:
    """Algorithm 2 on both bit balances (:func:`estimate_joint_direct`) on a reconstruction with torsion: its
    four bit signals on its valid samples, with the noise model of a linear reconstruction (``joint_noise``,
    :func:`linear_options`; the fit is not compensated without it)."""
    if bit.bit_torque is None:
        raise ValueError("the bit estimate has no bit torque: allowed a reconstruction with torsion = True")
    signals = {"t": bit.t, **{name: getattr(bit, name) for name in BIT_SIGNALS}}
    return estimate_joint_direct(well, signals, bit.valid_mask, bit.joint_noise, reconstruction_time, bit.noise)


def estimate_recorded_direct(
    well: Well, signals: Mapping[str, np.ndarray], valid: np.ndarray | None = None, joint: bool = True
) -> RockEstimate:
    """Algorithm 2 on recorded bit signals (a downhole sensor sub's, or a simulation's truth with noise added),
    their noise white at the level each shows (:func:`_white_levels`): jointly with the torque balance
    (:func:`estimate_joint_direct`), or the axial balance alone (as :func:`estimate_direct`; with the bit's
    angular velocity recorded, the law's omega is its mean); both on the ``valid`` samples of ``signals`` (with
    their times ``t``, s)."""
    dt = record_step(signals["t"])
    if joint:
        level = _white_levels(signals, BIT_SIGNALS)
        axial = white_bit_noise(dt, level["bit_velocity"], level["bit_force"])
        noise = stack_noises(axial, white_bit_noise(dt, level["bit_angular_velocity"], level["bit_torque"]))
        return estimate_joint_direct(well, signals, valid, noise, axial_noise=axial)
    if "bit_angular_velocity" in signals:
        omega = np.asarray(signals["bit_angular_velocity"])
        well = at_bit_speed(well, omega if valid is None else omega[valid])
    level = _white_levels(signals, ("bit_force", "bit_velocity"))
    return _axial_fit(
        well,
        signals["t"],
        signals["bit_force"],
        signals["bit_velocity"],
        white_bit_noise(dt, level["bit_velocity"], level["bit_force"]),
        valid,
        0.0,
    )


def estimate_swd(
    well: Well,
    bit: BitEstimate,
    record: SwdRecord,
    vp_init_from: str = "xcorr",
    ml_intrinsic_energy: Callable[[], float] | None = None,
    reconstruction_time: float = 0.0,
) -> RockEstimate:
    """Algorithm 1 on a bit estimate and a record, started as ``vp_init_from`` says (module docstring).

    The wall time includes the start's own estimate (Algorithm 2 or the network) when fused.
    """
    if vp_init_from not in VP_INIT_SOURCES:
        raise ValueError(f"vp_init_from = {vp_init_from!r} is out of range: allowed one of {VP_INIT_SOURCES}")
    bit, warnings = record_span(well, bit, record)
    began = time.perf_counter()
    estimator = SwdEstimator()
    if vp_init_from != "xcorr":
        if vp_init_from == "ml" and ml_intrinsic_energy is None:
            raise ValueError("vp_init_from = 'ml' needs the network's estimate (a trained model)")
        start = estimate_direct(well, bit).intrinsic_energy if vp_init_from == "direct" else ml_intrinsic_energy()
        estimator.vp_init, clipped = _vp_start(start, estimator)
        warnings += [clipped] if clipped else []
    estimator.fit(bit.t, bit.bit_force, record)
    if not estimator.intrinsic_energy_ > 0.0:
        raise ImplausibleEstimate(
            f"Algorithm 1 gives Vp = {estimator.vp_:.6g} m/s, so eps = (31)(Vp) = "
            f"{estimator.intrinsic_energy_ / 1e6:.4g} MPa (allowed > 0: (31) needs Vp > "
            f"{vp_from_intrinsic_energy(0.0):.0f} m/s): physically impossible"
        )
    return RockEstimate(
        estimator.intrinsic_energy_,
        time.perf_counter() - began,
        reconstruction_time,
        vp=estimator.vp_,
        vs=estimator.vs_,
        vp_init=estimator.vp_init_,
        warnings=tuple(warnings),
    )


def record_span(well: Well, bit: BitEstimate, record: SwdRecord) -> tuple[BitEstimate, list[str]]:
    """The bit estimate over the seconds the SWD record was made from (its ``span``), and the warnings: the
    estimate covers less of the span than the reconstruction's travel time at each end takes from it (a
    ValueError when it covers none of it); or, for a record that
    states no span, a formation change inside the estimate (Algorithm 2's segments disagree), whose bit
    force then mixes two rocks' into the wavelet of a gather made in one."""
    if record.span is None:
        return bit, [
            f"the SWD record states no span and the measurements change rock: Algorithm 1's wavelet is "
            f"the bit force of the whole record ({w})"
            for w in bit_change_warnings(well, bit)
        ]
    first, last = record.span
    half = record_step(bit.t) / 2.0
    inside = (bit.t >= first - half) & (bit.t <= last + half)
    if not inside.any():
        raise ValueError(
            f"the SWD record's span {first:g} to {last:g} s lies outside the reconstructed bit force "
            f"({bit.t[0]:g} to {bit.t[-1]:g} s): the measurements of another time or run?"
        )
    cut = dataclasses.replace(
        bit,
        **{
            f.name: getattr(bit, f.name)[inside]
            for f in dataclasses.fields(bit)
            if isinstance(getattr(bit, f.name), np.ndarray)
        },
    )
    covered = float(cut.t[-1]) - float(cut.t[0])
    if covered >= last - first - 2.0 * well.travel_time - 2.0 * half:  # what a record ending with the span loses
        return cut, []
    return cut, [
        f"the reconstructed bit force covers {covered:g} s of the SWD record's span ({first:g} to {last:g} "
        f"s): the measurements end or begin inside it"
    ]


#: How far the bit position of an SWD record may lie from the well's (m, and rad of inclination): the record
#: and the survey describe the same bit to well within a survey station's spacing.
BIT_POSITION_TOLERANCE = (1.0, np.radians(0.5))


def check_record_well(record: SwdRecord, well: Well) -> None:
    """ValueError unless the SWD record's bit is where ``well`` puts it (departure, true vertical depth,
    inclination within :data:`BIT_POSITION_TOLERANCE`): a record of another well, or of another depth."""
    mine = BitPosition.of_well(well)
    distance, angle = BIT_POSITION_TOLERANCE
    if (
        abs(record.bit.x - mine.x) > distance
        or abs(record.bit.tvd - mine.tvd) > distance
        or abs(record.bit.inclination - mine.inclination) > angle
    ):
        raise ValueError(
            f"the SWD record's bit is at departure {record.bit.x:.1f} m, TVD {record.bit.tvd:.1f} m, "
            f"inclination {np.degrees(record.bit.inclination):.2f} deg; the well puts it at "
            f"{mine.x:.1f} m, {mine.tvd:.1f} m, {np.degrees(mine.inclination):.2f} deg: allowed within "
            f"{distance:g} m and {np.degrees(angle):g} deg (a record of another well or depth?)"
        )


def _vp_start(intrinsic_energy: float, estimator: SwdEstimator) -> tuple[float, str | None]:
    """(31)^-1 of eps (Pa), clipped into the estimator's Vp range (m/s), and the warning when clipped."""
    low, high = estimator.vp_bounds
    vp = vp_from_intrinsic_energy(intrinsic_energy)
    start = float(np.clip(vp, low, high))
    if start == vp:
        return start, None
    return start, (
        f"the starting Vp (31)^-1(eps = {intrinsic_energy / 1e6:.4g} MPa) = {vp:.6g} m/s is outside "
        f"Algorithm 1's search range {low:g} to {high:g} m/s: started at {start:g} m/s"
    )
