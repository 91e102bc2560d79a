"""Subcommand ``drillcosim estimate ACTION ...``: the rock estimators on measurement files.

Actions: ``direct SCENARIO MEASUREMENTS`` (Algorithm 2; ``--bit-signals recorded`` on the file's bit
columns, ``--balances auto|axial|joint`` with the torque balance), ``swd SCENARIO MEASUREMENTS
SWD_RECORD`` (Algorithm 1, ``--vp-init-from xcorr|direct|ml``) and ``friction SCENARIO MEASUREMENTS
--window T0 T1 ...`` (mu_k from off-bottom rotation, :mod:`estimators.friction`); the scenario gives
the well the estimators assume. ``--json`` prints one JSON object on
stdout: ``intrinsic_energy_mpa``, ``wall_time_s`` (the estimator, reconstruction
excluded), ``reconstruction_time_s``, what the action estimates (``friction_weight``
N, ``vp``, ``vs``, ``vp_init`` m/s), what it checked (``r_squared``, ``explained``, ``valid_fraction``) and
``warnings``: a list of one-line texts, each where the record breaks what the estimator assumes (a formation
change inside the window, mostly invalid samples, a fit that explains little, the static description off,
the bit on bottom for friction); the human form prints each as a ``drillcosim: warning: ...`` line on stderr.

An action is a command of the one registry (:mod:`cosim.cli.registry`) named ``"estimate NAME"``; any
command module may add one (the network's ``estimate ml`` is :mod:`cosim.cli.ml_commands`').
"""

from __future__ import annotations

import argparse

from cosim.cli.calibration_options import add_calibration_arguments, calibrated_from_args
from cosim.cli.estimate_output import print_estimate
from cosim.cli.reconstruction_options import add_reconstruction_arguments, reconstruction_options
from cosim.cli.registry import command, group

group("estimate", "estimate the rock's intrinsic energy, or the wall friction, from measurements "
      "(see drillcosim estimate -h)")


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML) giving the well the estimator assumes, or 'default'")
    p.add_argument("measurements", help="measurement file (CSV): t,top_force,top_velocity[,bit_force,bit_velocity]; "
                   "t in s, or in the unit its header declares (t[ms], t (ms), t_ms)")


def _options(p: argparse.ArgumentParser, smoother: str = "wiener") -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_reconstruction_arguments(p, smoother)
    add_calibration_arguments(p)


def _bit_estimate(args: argparse.Namespace, linear: bool = False, torsion: bool | None = False):
    """(well, bit estimate, reconstruction wall time (s), measurement record, calibration report or None) from
    the two files; the well calibrated first with --calibrate (its report printed unless --json); ``linear``:
    without the Wiener smoother (Algorithm 2's, :func:`estimators.pipelines.linear_options`); ``torsion``: also
    the bit torque and angular velocity from the file's top_torque,top_angular_velocity (None: when the file
    has them and the well its torsion fields)."""
    from cosim.io.measurements import TORSION_TOP, read_measurements
    from cosim.scenarios.loader import load_well
    from estimators.pipelines import linear_options, reconstruct
    from estimators.reconstruction import BitReconstructor

    given = load_well(args.scenario)
    record = read_measurements(args.measurements, given)
    has_top = all(name in record for name in TORSION_TOP)
    if torsion is None:
        torsion = has_top and given.has_torsion
    elif torsion and not has_top:
        raise ValueError(f"{args.measurements}: the torque balance needs the columns {','.join(TORSION_TOP)} (the "
                         "top's rotation, reconstructed to the bit)")
    options = reconstruction_options(args, given)
    if linear:
        if args.smoother == "wiener":
            raise ValueError("estimate direct with --smoother wiener: Algorithm 2 takes the noise of a linear "
                             "reconstruction out of its fit, and the Wiener smoother's is not linear; allowed "
                             "--smoother none (direct's default) or a --cutoff")
        options = linear_options(options)
    well, calibrator = calibrated_from_args(args, given, record)
    calibration = None
    if calibrator is not None:
        from estimators.calibration.report import report_json, report_lines

        calibration = report_json(calibrator)
        if not args.json:
            print("\n".join(report_lines(calibrator, given)))
    twist = (record["top_torque"], record["top_angular_velocity"]) if torsion else ()
    try:
        reconstructor = BitReconstructor(well, **options, torsion=torsion).fit(record["t"])
        bit, elapsed = reconstruct(reconstructor, record["t"], record["top_force"], record["top_velocity"], *twist)
    except ValueError as e:
        raise ValueError(f"{args.measurements}: {e}") from None
    return well, bit, elapsed, record, calibration


def _with_calibration(result: dict, calibration: dict | None, as_json: bool) -> dict:
    """The ``--json`` object with the calibration's report (the human form printed it before)."""
    return result if calibration is None or not as_json else {**result, "calibration": calibration}


def _direct_args(p: argparse.ArgumentParser) -> None:
    _common(p)
    p.add_argument("--bit-signals", choices=("reconstructed", "recorded"), default="reconstructed",
                   help="the bit signals fitted: reconstructed from the top ones (default), or the file's own "
                        "bit_force,bit_velocity[,bit_torque,bit_angular_velocity] (a downhole sensor sub's, a "
                        "simulation's truth) with the white-noise level each column shows, and its 'valid' "
                        "column (0/1) if it has one")
    p.add_argument("--balances", choices=("auto", "axial", "joint"), default="auto",
                   help="the axial bit balance (37)-(40) alone, or joint with the torque balance (section 7.2); "
                        "auto: joint when the bit's torque and angular velocity are at hand")
    _options(p, smoother="none")  # Algorithm 2 takes a linear reconstruction's noise out (linear_options)


@command("estimate direct", "Algorithm 2: eps and w_f from the bit balance (37)-(40) on the reconstructed bit states "
        "(with torsion jointly with the torque balance), on the valid samples; warns of a formation change "
        "inside the record, a fit that explains little, mostly invalid samples and w_f < 0", _direct_args)
def direct(args: argparse.Namespace) -> int:
    from estimators.pipelines import estimate_direct, estimate_reconstructed_joint

    calibration = None
    if args.bit_signals == "recorded":
        result = _recorded_direct(args)
    else:
        # the rotation is reconstructed for the axial fit too when at hand: the wall's friction acts along the
        # sliding direction, and the bit law's omega is the bit's own speed
        well, bit, elapsed, _, calibration = _bit_estimate(args, linear=True,
                                                           torsion=True if args.balances == "joint" else None)
        try:
            joint = bit.bit_torque is not None and args.balances != "axial"
            result = estimate_reconstructed_joint(well, bit, elapsed) if joint else estimate_direct(well, bit, elapsed)
        except ValueError as e:
            raise ValueError(f"{args.measurements}: {e}") from None
    print_estimate(_with_calibration(result.as_json(), calibration, args.json), args.json)
    return 0


def _recorded_direct(args: argparse.Namespace):
    """Algorithm 2 on the measurement file's own bit columns (``--bit-signals recorded``)."""
    import numpy as np

    from cosim.io.measurements import TORSION_TRUTH, TRUTH, read_measurements
    from cosim.io.tables import read_csv_columns
    from cosim.scenarios.loader import load_well
    from estimators.pipelines import estimate_recorded_direct

    well = load_well(args.scenario)
    record = read_measurements(args.measurements, well)
    torsion = all(name in record for name in TORSION_TRUTH)
    missing = [name for name in TRUTH + (TORSION_TRUTH if args.balances == "joint" else ()) if name not in record]
    if missing:
        raise ValueError(f"{args.measurements}: --bit-signals recorded needs the columns {','.join(missing)}")
    with open(args.measurements) as f:
        has_valid = "valid" in [h.strip() for h in f.readline().split(",")]
    valid = read_csv_columns(args.measurements, ["valid"])["valid"] if has_valid else None
    if valid is not None and not np.isin(valid, (0.0, 1.0)).all():
        raise ValueError(f"{args.measurements}: column valid: allowed 0 or 1")
    try:
        return estimate_recorded_direct(well, record, None if valid is None else valid.astype(bool),
                                        joint=torsion and args.balances != "axial")
    except ValueError as e:
        raise ValueError(f"{args.measurements}: {e}") from None


def _swd_args(p: argparse.ArgumentParser) -> None:
    _common(p)
    p.add_argument("swd_record", help="SWD record (.npz written by drillcosim simulate --swd-out)")
    p.add_argument("--vp-init-from", choices=("xcorr", "direct", "ml"), default="xcorr",
                   help="starting Vp: cross-correlation (default), or (31)^-1 of the direct or network eps")
    p.add_argument("--ml-model", default=None, metavar="MODEL",
                   help="the network (drillcosim train-ml) giving the start with --vp-init-from ml")
    _options(p)


@command("estimate swd", "Algorithm 1: Vp, Vs and eps = (31)(Vp) from an SWD record and the reconstructed bit force",
        _swd_args)
def swd(args: argparse.Namespace) -> int:
    from cosim.io.measurements import check_sample_interval
    from cosim.scenarios.loader import load_well
    from estimators.pipelines import check_record_well, estimate_swd
    from estimators.swd import SwdRecord

    if (args.vp_init_from == "ml") != (args.ml_model is not None):
        raise ValueError("--vp-init-from ml and --ml-model MODEL go together")
    record = SwdRecord.load(args.swd_record)
    assumed = load_well(args.scenario)
    check_sample_interval(f"{args.swd_record}: dt", record.dt, assumed, declared_in=None)
    try:
        check_record_well(record, assumed)
    except ValueError as e:
        raise ValueError(f"{args.swd_record} with {args.scenario}: {e}") from None
    well, bit, elapsed, measured, calibration = _bit_estimate(args)
    network = None
    if args.ml_model is not None:
        from cosim.io.models import load_model

        model = load_model(args.ml_model)

        def network() -> float:
            model.check_well(well)
            return model.predict_measurements(measured["t"], measured["top_force"], measured["top_velocity"],
                                              top_torque=measured.get("top_torque"))[0]
    try:
        result = estimate_swd(well, bit, record, args.vp_init_from, network, reconstruction_time=elapsed)
    except ValueError as e:
        raise ValueError(f"{args.measurements} with {args.swd_record}: {e}") from None
    print_estimate(_with_calibration(result.as_json(), calibration, args.json), args.json)
    return 0


def _friction_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML) giving the well the estimator assumes, or a name "
                                    "(default, stick_slip, off_bottom)")
    p.add_argument("measurements", help="measurement file (CSV) with the top's rotation: "
                                        "t,top_force,top_velocity,top_torque,top_angular_velocity")
    p.add_argument("--window", type=float, nargs=2, action="append", required=True, metavar=("T0", "T1"),
                   help="a window [T0, T1] (s) of steady rotation with the bit off bottom; repeat it for several "
                        "(two speeds for --viscous fit)")
    p.add_argument("--viscous", choices=("model", "fit"), default="model",
                   help="the torque besides the wall's: the well's torsional damping (default), or fitted "
                        "beside mu_k (needs two or more speeds in the window)")
    p.add_argument("--offset", type=float, default=0.0, metavar="N_M",
                   help="a known constant offset of the torque sensor (N m, default 0): steady rotation cannot "
                        "tell it from the friction")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


@command("estimate friction", "the string's kinetic wall friction mu_k from the top torque of a window of steady "
         "rotation with the bit off bottom", _friction_args)
def friction(args: argparse.Namespace) -> int:
    import math
    import time

    import numpy as np

    from cosim.io.measurements import TORSION_TOP, read_measurements
    from cosim.scenarios.loader import load_well
    from estimators.friction import FrictionEstimator
    from estimators.pipelines import friction_warnings
    from estimators.reconstruction.filtering import white_noise_variance

    well = load_well(args.scenario)
    record = read_measurements(args.measurements, well)
    if not all(name in record for name in TORSION_TOP):
        raise ValueError(f"{args.measurements}: estimate friction needs the columns {','.join(TORSION_TOP)}")
    t = record["t"]
    window = np.zeros(t.size, dtype=bool)
    for start, end in args.window:
        if not (math.isfinite(start) and math.isfinite(end) and t[0] <= start < end <= t[-1]):
            raise ValueError(f"--window {start:g} {end:g}: allowed {t[0]:g} <= T0 < T1 <= {t[-1]:g} s (the record)")
        window |= (t >= start) & (t <= end)
    began = time.perf_counter()
    try:
        fit = FrictionEstimator(well, args.viscous, args.offset).fit(
            t, record["top_torque"], record["top_angular_velocity"], record["top_force"], record["top_velocity"],
            valid=window, angular_velocity_noise=white_noise_variance(record["top_angular_velocity"][window]))
    except ValueError as e:
        raise ValueError(f"{args.measurements}: {e}") from None
    print_estimate({"kinetic_friction": fit.kinetic_friction_, "viscous_coefficient": fit.viscous_coefficient_,
                    "torque_offset": fit.torque_offset_, "contact_integral": fit.contact_integral_,
                    "bit_force": fit.bit_force_, "residual_rms": fit.residual_rms_,
                    "wall_time_s": time.perf_counter() - began, "warnings": friction_warnings(fit, well)}, args.json)
    return 0
