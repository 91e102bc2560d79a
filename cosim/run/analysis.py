"""The estimators on measurement files: the library behind ``drillcosim reconstruct`` and ``estimate``.

A measurement file is a CSV of t (s), top_force (N), top_velocity (m/s)[, top_torque (N m),
top_angular_velocity (rad/s)][, the bit's true signals] (:func:`cosim.io.measurements.read_measurements`); the
scenario (a file or an embedded name) gives the well the estimators assume. ``options`` are the
reconstruction's keyword arguments (``method``, ``kernel_cells``, ``cutoff`` (Hz or None), ``smoother``:
:class:`estimators.reconstruction.BitReconstructor`); ``calibration`` those of
:class:`estimators.calibration.WellCalibrator` (``uncertainty``, ``period`` s, ``band`` Hz): given, the
well is first calibrated on ``calibration_record`` (None: the measurement file itself). Errors are one
ValueError naming the file.

    from cosim import reconstruct_file, estimate_file
    reconstruct_file("default", "meas.csv", "bit.csv").figures["valid_fraction"]   # (1.0, "")
    estimate_file("direct", "default", "meas.csv", {"smoother": None}).estimate.intrinsic_energy  # Pa
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from cosim.io.measurements import check_sample_interval, hold_warnings, read_measurements
from cosim.io.models import load_model
from cosim.io.output_dir import output_file
from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_TORSION
from cosim.io.tables import read_csv_columns, write_csv
from cosim.run.summary import Figures, reconstruction_figures, severity_samples
from cosim.scenarios.loader import load_well
from estimators.calibration.report import calibrate, report_json
from estimators.friction import MIN_SAMPLES, FrictionEstimator
from estimators.metrics import stick_slip_severity
from estimators.pipelines import (
    RockEstimate,
    at_bit_speed,
    check_record_well,
    estimate_direct,
    estimate_reconstructed_joint,
    estimate_recorded_direct,
    estimate_swd,
    friction_warnings,
    linear_options,
    reconstruct,
    record_change_warnings,
    valid_warnings,
)
from estimators.reconstruction import BitEstimate, BitReconstructor, reconstruct_bit
from estimators.reconstruction.filtering import MIN_NOISE_SAMPLES, white_noise_variance
from estimators.reconstruction.options import DEFAULT_SEVERITY_WINDOW, default_method
from estimators.swd import SwdRecord
from estimators.well import Well

Record = dict[str, np.ndarray]


@dataclass(frozen=True)
class ReconstructionResult:
    """What :func:`reconstruct_file` wrote: the bit estimate file ``path``, the ``estimate``, the
    reconstruction's ``options``, whether it had the rotation (``torsion``), the fitted calibrator (None
    without calibration), the ``figures`` (:func:`cosim.run.summary.reconstruction_figures`: against the
    truth when the file has the bit's columns), the severity's window (s) and the ``warnings``."""

    path: Path
    estimate: BitEstimate
    options: Mapping[str, object]
    torsion: bool
    calibrator: object | None
    figures: Figures
    severity_window: float
    warnings: tuple[str, ...] = ()


@dataclass(frozen=True)
class FrictionEstimate:
    """The kinetic wall friction mu_k of :class:`estimators.friction.FrictionEstimator` on a file's windows:
    mu_k, the viscous coefficient (N m s/rad), the torque offset (N m), the contact integral (N m), the bit
    force (N), the residual's rms (N m), the fit's wall time (s) and the warnings."""

    kinetic_friction: float
    viscous_coefficient: float
    torque_offset: float
    contact_integral: float
    bit_force: float
    residual_rms: float
    wall_time: float
    warnings: tuple[str, ...] = ()

    def as_json(self) -> dict[str, object]:
        """The ``--json`` object (``wall_time_s``, ``warnings`` a list)."""
        return {
            "kinetic_friction": self.kinetic_friction,
            "viscous_coefficient": self.viscous_coefficient,
            "torque_offset": self.torque_offset,
            "contact_integral": self.contact_integral,
            "bit_force": self.bit_force,
            "residual_rms": self.residual_rms,
            "wall_time_s": self.wall_time,
            "warnings": list(self.warnings),
        }


@dataclass(frozen=True)
class FileEstimate:
    """What :func:`estimate_file` found: the ``estimate`` and the fitted calibrator (None without calibration)."""

    estimate: RockEstimate | FrictionEstimate
    calibrator: object | None = None

    def as_json(self) -> dict[str, object]:
        """The estimate's ``--json`` object, with the calibration's report when calibrated."""
        out = self.estimate.as_json()
        return out if self.calibrator is None else {**out, "calibration": report_json(self.calibrator)}


def _measured(path: str | Path, well: Well) -> tuple[Record, tuple[str, ...]]:
    """The measurement file's columns (:func:`cosim.io.measurements.read_measurements`, checked against ``well``)
    and the warnings of its held stretches (:func:`cosim.io.measurements.hold_warnings`)."""
    record = read_measurements(path, well)
    return record, tuple(hold_warnings(record, well))


def _held_note(held: tuple[str, ...]) -> str:
    """What a refusal adds of the record's held stretches (its likely cause): "" without any."""
    return f" (the record: {'; '.join(held)})" if held else ""


def calibrated_well(
    well: Well,
    record: Record,
    calibration: Mapping[str, object] | None,
    calibration_record: str | Path | None,
    measurements: str | Path,
) -> tuple[Well, object | None, tuple[str, ...]]:
    """(the well to use, the fitted calibrator or None, the warnings of the calibration record's held stretches):
    ``well`` calibrated on ``calibration_record`` (None: on ``record``, the columns of the file ``measurements``)
    with the calibrator's keyword arguments ``calibration``; without them the well as it is. A record with the top's
    rotation sets the bit law's omega (8), whose K = a zeta eps / omega the calibration fits, to its mean (the bit
    turns with the string, on average at the top's speed: :func:`estimators.pipelines.at_bit_speed`), not the axial
    model's ``bit.omega``."""
    if calibration is None:
        return well, None, ()
    held: tuple[str, ...] = ()
    if calibration_record:
        fitted, held = _measured(calibration_record, well)
        held = tuple(f"--calibrate {calibration_record}: {line}" for line in held)
    else:
        fitted = record
    if "top_angular_velocity" in fitted:
        well = at_bit_speed(well, fitted["top_angular_velocity"])
    try:
        calibrator = calibrate(well, fitted["t"], fitted["top_force"], fitted["top_velocity"], dict(calibration))
    except ValueError as e:
        raise ValueError(f"--calibrate {calibration_record or measurements}: {e}") from None
    return calibrator.well_, calibrator, held


def with_method(options: Mapping[str, object] | None, well: Well) -> dict[str, object]:
    """The reconstruction's keyword arguments, ``method`` None or left out being the default for ``well``
    (the characteristics with side friction, else backstepping; :mod:`estimators.reconstruction.options`)."""
    options = dict(options or {})
    if options.get("method") is None:
        options["method"] = default_method(well.friction.static > 0.0)
    return options


def _has(record: Record, names: tuple[str, ...]) -> bool:
    return all(name in record for name in names)


def reconstruct_file(
    scenario: str | Path,
    measurements: str | Path,
    output: str | Path,
    options: Mapping[str, object] | None = None,
    calibration: Mapping[str, object] | None = None,
    calibration_record: str | Path | None = None,
    severity_window: float = DEFAULT_SEVERITY_WINDOW,
    overwrite: bool = False,
) -> ReconstructionResult:
    """Reconstruct the bit states of a measurement file and write them to ``output`` (CSV: t, bit_force,
    bit_velocity[, bit_torque, bit_angular_velocity, stick_slip_severity], valid on the valid window), with the
    rotation when the file has the top's; an existing ``output`` only with ``overwrite``. The severity is over
    windows of ``severity_window`` s."""
    out = output_file(output, overwrite, inputs=(measurements, scenario))
    well = load_well(scenario)
    record, held = _measured(measurements, well)
    options = with_method(options, well)
    well, calibrator, calibration_held = calibrated_well(well, record, calibration, calibration_record, measurements)
    torsion = _has(record, TOP_TORSION)
    twist = {name: record[name] for name in TOP_TORSION} if torsion else {}
    try:
        estimate = reconstruct_bit(well, record["t"], record["top_force"], record["top_velocity"], **options, **twist)
    except ValueError as e:
        raise ValueError(f"{measurements}: {e}{_held_note(held)}") from None
    samples = severity_samples(float(estimate.t[1] - estimate.t[0]), severity_window)
    truth = (
        [record[n] for n in BIT_AXIAL + (BIT_TORSION if _has(record, BIT_TORSION) else ())]
        if _has(record, BIT_AXIAL)
        else []
    )
    true_omega = (
        record["bit_angular_velocity"][np.isin(record["t"], estimate.t)]
        if torsion and "bit_angular_velocity" in record
        else None
    )
    figures = reconstruction_figures(estimate, samples, record["t"], truth, true_omega)
    write_csv(out, _estimate_columns(estimate, samples))
    return ReconstructionResult(
        out,
        estimate,
        options,
        torsion,
        calibrator,
        figures,
        severity_window,
        (*held, *calibration_held, *valid_warnings(estimate.valid_fraction)),
    )


def _estimate_columns(estimate: BitEstimate, samples: int) -> Record:
    """The bit estimate file's columns (the severity over windows of ``samples``, with the rotation)."""
    columns = {"t": estimate.t, "bit_force": estimate.bit_force, "bit_velocity": estimate.bit_velocity}
    if estimate.bit_angular_velocity is not None:
        columns |= {
            "bit_torque": estimate.bit_torque,
            "bit_angular_velocity": estimate.bit_angular_velocity,
            "stick_slip_severity": stick_slip_severity(estimate.bit_angular_velocity, samples),
        }
    columns["valid"] = estimate.valid_mask.astype(float)
    return columns


def reconstructed(
    scenario: str | Path,
    measurements: str | Path,
    options: Mapping[str, object],
    calibration: Mapping[str, object] | None = None,
    calibration_record: str | Path | None = None,
    torsion: bool | None = False,
):
    """(well, bit estimate, reconstruction wall time (s), measurement record, calibrator or None, the warnings of
    the held stretches of the file and the calibration record) of a file;
    ``torsion``: also the bit torque and angular velocity from the file's top_torque,top_angular_velocity (None:
    when the file has them and the well its torsion fields)."""
    given = load_well(scenario)
    record, held = _measured(measurements, given)
    has_top = _has(record, TOP_TORSION)
    if torsion is None:
        torsion = has_top and given.has_torsion
    elif torsion and not has_top:
        raise ValueError(
            f"{measurements}: the torque balance needs the columns {','.join(TOP_TORSION)} (the "
            "top's rotation, reconstructed to the bit)"
        )
    well, calibrator, calibration_held = calibrated_well(given, record, calibration, calibration_record, measurements)
    twist = (record["top_torque"], record["top_angular_velocity"]) if torsion else ()
    try:
        reconstructor = BitReconstructor(well, **with_method(options, given), torsion=torsion).fit(record["t"])
        bit, elapsed = reconstruct(reconstructor, record["t"], record["top_force"], record["top_velocity"], *twist)
    except ValueError as e:
        raise ValueError(f"{measurements}: {e}{_held_note(held)}") from None
    return well, bit, elapsed, record, calibrator, (*held, *calibration_held)


def _with_warnings(estimate: RockEstimate, warnings: tuple[str, ...]) -> RockEstimate:
    """``estimate`` with ``warnings`` (the record's) before its own."""
    return replace(estimate, warnings=(*warnings, *estimate.warnings)) if warnings else estimate


def estimate_direct_file(
    scenario: str | Path,
    measurements: str | Path,
    options: Mapping[str, object],
    calibration: Mapping[str, object] | None = None,
    calibration_record: str | Path | None = None,
    bit_signals: str = "reconstructed",
    balances: str = "auto",
) -> FileEstimate:
    """Algorithm 2 (eps, w_f from the bit balance (37)-(40)) on a file: on the bit states reconstructed from the
    top ones (``options``: a linear reconstruction, no Wiener smoother) or, ``bit_signals="recorded"``, on the
    file's own bit columns; ``balances`` ``"axial"``, ``"joint"`` (with the torque balance) or ``"auto"``
    (joint when the bit's rotation is at hand)."""
    if bit_signals == "recorded":
        return FileEstimate(_recorded_direct(scenario, measurements, balances))
    if options.get("smoother") == "wiener":
        raise ValueError(
            "estimate direct with --smoother wiener: Algorithm 2 takes the noise of a linear "
            "reconstruction out of its fit, and the Wiener smoother's is not linear; allowed "
            "--smoother none (direct's default) or a --cutoff"
        )
    # the rotation is reconstructed for the axial fit too when at hand: the wall's friction acts along the
    # sliding direction, and the bit law's omega is the bit's own speed
    well, bit, elapsed, _, calibrator, held = reconstructed(
        scenario,
        measurements,
        linear_options(dict(options)),
        calibration,
        calibration_record,
        torsion=True if balances == "joint" else None,
    )
    try:
        joint = bit.bit_torque is not None and balances != "axial"
        result = estimate_reconstructed_joint(well, bit, elapsed) if joint else estimate_direct(well, bit, elapsed)
    except ValueError as e:
        raise ValueError(f"{measurements}: {e}{_held_note(held)}") from None
    return FileEstimate(_with_warnings(result, held), calibrator)


def _recorded_direct(scenario: str | Path, measurements: str | Path, balances: str) -> RockEstimate:
    """Algorithm 2 on the measurement file's own bit columns, and its 'valid' column (0/1) if it has one."""
    well = load_well(scenario)
    record, held = _measured(measurements, well)
    missing = [name for name in BIT_AXIAL + (BIT_TORSION if balances == "joint" else ()) if name not in record]
    if missing:
        raise ValueError(f"{measurements}: --bit-signals recorded needs the columns {','.join(missing)}")
    with open(measurements) as f:
        has_valid = "valid" in [h.strip() for h in f.readline().split(",")]
    valid = read_csv_columns(measurements, ["valid"])["valid"] if has_valid else None
    if valid is not None and not np.isin(valid, (0.0, 1.0)).all():
        raise ValueError(f"{measurements}: column valid: allowed 0 or 1")
    try:
        estimate = estimate_recorded_direct(
            well,
            record,
            None if valid is None else valid.astype(bool),
            joint=_has(record, BIT_TORSION) and balances != "axial",
        )
    except ValueError as e:
        raise ValueError(f"{measurements}: {e}{_held_note(held)}") from None
    return _with_warnings(estimate, held)


def estimate_swd_file(
    scenario: str | Path,
    measurements: str | Path,
    swd_record: str | Path,
    options: Mapping[str, object],
    calibration: Mapping[str, object] | None = None,
    calibration_record: str | Path | None = None,
    vp_init_from: str = "xcorr",
    ml_model: str | Path | None = None,
) -> FileEstimate:
    """Algorithm 1 (Vp, Vs, eps = (31)(Vp)) from an SWD record (.npz of ``drillcosim simulate --swd-out``) and
    the bit force reconstructed from the file; the starting Vp from ``vp_init_from`` ``"xcorr"``, ``"direct"``
    or ``"ml"`` (the network ``ml_model``, which goes with it)."""
    if (vp_init_from == "ml") != (ml_model is not None):
        raise ValueError("--vp-init-from ml and --ml-model MODEL go together")
    record = SwdRecord.load(swd_record)
    assumed = load_well(scenario)
    check_sample_interval(f"{swd_record}: dt", record.dt, assumed, declared_in=None)
    try:
        check_record_well(record, assumed)
    except ValueError as e:
        raise ValueError(f"{swd_record} with {scenario}: {e}") from None
    well, bit, elapsed, record_columns, calibrator, held = reconstructed(
        scenario, measurements, options, calibration, calibration_record
    )
    network = None
    if ml_model is not None:
        model = load_model(ml_model)

        def network() -> float:
            model.check_well(well)
            return model.predict_measurements(
                record_columns["t"],
                record_columns["top_force"],
                record_columns["top_velocity"],
                top_torque=record_columns.get("top_torque"),
            )[0]

    try:
        result = estimate_swd(well, bit, record, vp_init_from, network, reconstruction_time=elapsed)
    except ValueError as e:
        raise ValueError(f"{measurements} with {swd_record}: {e}{_held_note(held)}") from None
    return FileEstimate(_with_warnings(result, held), calibrator)


def estimate_ml_file(model: str | Path, measurements: str | Path, scenario: str | Path | None = None) -> FileEstimate:
    """Algorithm 3: eps and w_f from a file's top signals by a network of ``drillcosim train-ml``; ``scenario``
    the well the file comes from (None: the model's own; the model refuses another)."""
    network = load_model(model)
    well = load_well(scenario) if scenario else network.well
    record, held = _measured(measurements, well)
    began = time.perf_counter()
    try:
        network.check_well(well)
        eps, friction_weight = network.predict_measurements(
            record["t"], record["top_force"], record["top_velocity"], record.get("top_torque")
        )
        elapsed = time.perf_counter() - began
        changes = record_change_warnings(well, record["t"], record["top_force"], record["top_velocity"])
    except ValueError as e:
        raise ValueError(f"{measurements}: {e}{_held_note(held)}") from None
    warnings = held + tuple(
        f"the network's features are the whole record's, one rock assumed; Algorithm 2's segments say {w}"
        for w in changes
    )
    return FileEstimate(RockEstimate(eps, elapsed, 0.0, friction_weight=friction_weight, warnings=warnings))


def estimate_friction_file(
    scenario: str | Path,
    measurements: str | Path,
    windows: list[tuple[float, float]],
    viscous: str = "model",
    offset: float = 0.0,
) -> FileEstimate:
    """The kinetic wall friction mu_k from the top torque (N m) of ``windows`` [T0, T1] (s) of steady rotation
    with the bit off bottom; ``viscous`` ``"model"`` (the well's torsional damping) or ``"fit"``; ``offset``: a
    known torque sensor offset (N m)."""
    well = load_well(scenario)
    record, held = _measured(measurements, well)
    if not _has(record, TOP_TORSION):
        raise ValueError(f"{measurements}: estimate friction needs the columns {','.join(TOP_TORSION)}")
    t = record["t"]
    window = np.zeros(t.size, dtype=bool)
    for start, end in windows:
        if not (math.isfinite(start) and math.isfinite(end) and t[0] <= start < end <= t[-1]):
            raise ValueError(f"--window {start:g} {end:g}: allowed {t[0]:g} <= T0 < T1 <= {t[-1]:g} s (the record)")
        inside = (t >= start) & (t <= end)
        if int(inside.sum()) < MIN_SAMPLES:
            raise ValueError(
                f"--window {start:g} {end:g} holds {int(inside.sum())} samples: allowed at least {MIN_SAMPLES}, the "
                f"samples the fit needs (T1 - T0 >= {(MIN_SAMPLES - 1) * float(np.median(np.diff(t))):g} s at the "
                "record's sample interval)"
            )
        window |= inside
    if int(window.sum()) < MIN_NOISE_SAMPLES:
        raise ValueError(
            f"--window holds {int(window.sum())} samples in all: allowed at least {MIN_NOISE_SAMPLES}, what the "
            "white-noise level of top_angular_velocity is measured on"
        )
    began = time.perf_counter()
    try:
        fit = FrictionEstimator(well, viscous, offset).fit(
            t,
            record["top_torque"],
            record["top_angular_velocity"],
            record["top_force"],
            record["top_velocity"],
            valid=window,
            angular_velocity_noise=white_noise_variance(record["top_angular_velocity"][window]),
        )
    except ValueError as e:
        raise ValueError(f"{measurements}: {e}{_held_note(held)}") from None
    return FileEstimate(
        FrictionEstimate(
            fit.kinetic_friction_,
            fit.viscous_coefficient_,
            fit.torque_offset_,
            fit.contact_integral_,
            fit.bit_force_,
            fit.residual_rms_,
            time.perf_counter() - began,
            (*held, *friction_warnings(fit, well)),
        )
    )


#: The estimators of :func:`estimate_file` by kind.
ESTIMATORS = {
    "direct": estimate_direct_file,
    "swd": estimate_swd_file,
    "ml": estimate_ml_file,
    "friction": estimate_friction_file,
}


def estimate_file(kind: str, *args, **kwargs) -> FileEstimate:
    """The estimator ``kind`` (a key of :data:`ESTIMATORS`: direct, swd, ml, friction) on a measurement file;
    the arguments are that function's."""
    if kind not in ESTIMATORS:
        raise ValueError(f"estimate kind '{kind}': allowed {', '.join(ESTIMATORS)}")
    return ESTIMATORS[kind](*args, **kwargs)
