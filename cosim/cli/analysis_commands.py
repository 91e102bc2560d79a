"""Subcommand reconstruct of ``drillcosim``."""

from __future__ import annotations

import argparse

from cosim.cli.calibration_options import add_calibration_arguments, calibrated_from_args
from cosim.cli.execution_options import add_overwrite_argument
from cosim.cli.reconstruction_options import add_reconstruction_arguments, describe, reconstruction_options
from cosim.cli.registry import command
from cosim.io.output_dir import output_file
from estimators.reconstruction.options import DEFAULT_SEVERITY_WINDOW


def _reconstruct_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML) giving the well, or 'default'")
    p.add_argument("measurements", help="measurement file (CSV): t,top_force,top_velocity[,top_torque,"
                   "top_angular_velocity][,bit_force,bit_velocity][,bit_torque,bit_angular_velocity]")
    p.add_argument("-o", "--output", required=True,
                   help="bit estimates to write (CSV: t,bit_force,bit_velocity[,bit_torque,bit_angular_velocity,"
                   "stick_slip_severity],valid)")
    p.add_argument("--severity-window", type=positive_seconds, default=DEFAULT_SEVERITY_WINDOW, metavar="S",
                   help="window of the stick-slip severity, s (default: %(default)g)")
    add_overwrite_argument(p, "an existing output file")
    add_reconstruction_arguments(p)
    add_calibration_arguments(p)


def positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not (value > 0.0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"{text}: allowed a finite duration > 0 s")
    return value


@command("reconstruct", "bit force and velocity (and, with the top torque and angular velocity, bit torque and "
         "angular velocity) from the top measurements (valid window only); the side friction's valid mask; "
         "prints Q and Q_ac on the valid samples when the file has the true bit signals; --calibrate fits the well "
         "first", _reconstruct_args)
def reconstruct(args: argparse.Namespace) -> int:
    import numpy as np

    from cosim.cli.estimate_output import print_warnings
    from cosim.io.measurements import read_measurements
    from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_TORSION
    from cosim.io.tables import write_csv
    from cosim.scenarios.loader import load_well
    from estimators.metrics import stick_slip_severity
    from estimators.pipelines import valid_warnings
    from estimators.reconstruction import reconstruct_bit
    from estimators.reconstruction.quality import reconstruction_quality

    out = output_file(args.output, args.overwrite, inputs=(args.measurements, args.scenario))
    well = load_well(args.scenario)
    options = reconstruction_options(args, well)
    record = read_measurements(args.measurements, well)
    calibrated, calibrator = calibrated_from_args(args, well, record)
    if calibrator is not None:
        from estimators.calibration.report import report_lines

        print("\n".join(report_lines(calibrator, well)))
        well = calibrated
    torsion = all(name in record for name in TOP_TORSION)
    twist = {name: record[name] for name in TOP_TORSION} if torsion else {}
    try:
        estimate = reconstruct_bit(well, record["t"], record["top_force"], record["top_velocity"], **options, **twist)
    except ValueError as e:
        raise ValueError(f"{args.measurements}: {e}") from None
    columns = {"t": estimate.t, "bit_force": estimate.bit_force, "bit_velocity": estimate.bit_velocity}
    severity = None
    if torsion:
        samples = max(1, round(args.severity_window / float(estimate.t[1] - estimate.t[0])))
        severity = stick_slip_severity(estimate.bit_angular_velocity, samples)
        columns |= {"bit_torque": estimate.bit_torque, "bit_angular_velocity": estimate.bit_angular_velocity,
                    "stick_slip_severity": severity}
    columns["valid"] = estimate.valid_mask.astype(float)
    write_csv(out, columns)
    print(f"{out}: {estimate.t.size} samples, t = {estimate.t[0]:g} to {estimate.t[-1]:g} s; {describe(options)}"
          f"{'; with torsion' if torsion else ''}")
    print(f"valid: {estimate.valid_fraction:.1%} of the samples"
          + ("" if estimate.valid is not None else " (no side friction)"))
    print_warnings(valid_warnings(estimate.valid_fraction))
    if severity is not None:
        truth = record["bit_angular_velocity"][np.isin(record["t"], estimate.t)] if "bit_angular_velocity" in record \
            else None
        print(_severity_text(estimate, samples, args.severity_window, truth))
    if all(name in record for name in BIT_AXIAL):
        truth = [record[name] for name in BIT_AXIAL + (BIT_TORSION if all(n in record for n in BIT_TORSION) else ())]
        q = reconstruction_quality(estimate, record["t"], *truth)
        for signal in ("force", "velocity", "torque", "angular_velocity"):
            if f"q_{signal}" in q:
                print(f"bit_{signal}: Q = {q[f'q_{signal}']:.1f} dB, Q_ac = {q[f'q_ac_{signal}']:.1f} dB"
                      f"{' (valid samples)' if estimate.valid is not None else ''}")
    return 0


def _severity_text(estimate, samples: int, window: float, truth) -> str:
    """The stick-slip severity's record figures: its largest value over the windows of the estimate, over the
    windows whose every sample is valid, and of the truth on the same samples when the file has it."""
    import numpy as np

    from estimators.metrics import stick_slip_severity

    omega = estimate.bit_angular_velocity
    every = stick_slip_severity(omega, samples)
    if not np.isfinite(every).any():
        return f"stick-slip severity ({window:g} s window): none (the record is shorter than the window)"
    trusted = stick_slip_severity(np.where(estimate.valid_mask, omega, np.nan), samples)
    text = f"stick-slip severity ({window:g} s window): max {np.nanmax(every):.3f}"
    text += (f", over wholly valid windows {np.nanmax(trusted):.3f}" if np.isfinite(trusted).any()
             else ", no wholly valid window (the string does not slide throughout: not trusted)")
    if truth is not None:
        text += f"; true {np.nanmax(stick_slip_severity(truth, samples)):.3f}"
    return text
