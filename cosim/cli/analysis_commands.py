"""Subcommand reconstruct of ``drillcosim``."""

from __future__ import annotations

import argparse

from cosim.cli import command
from cosim.cli.calibration_options import add_calibration_arguments, calibrated_from_args
from cosim.cli.execution_options import add_overwrite_argument
from cosim.cli.reconstruction_options import add_reconstruction_arguments, describe, reconstruction_options
from cosim.output_dir import output_file


def _reconstruct_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML) giving the well, or 'default'")
    p.add_argument("measurements", help="measurement file (CSV): t,top_force,top_velocity[,bit_force,bit_velocity]")
    p.add_argument("-o", "--output", required=True, help="bit estimates to write (CSV: t,bit_force,bit_velocity)")
    add_overwrite_argument(p, "an existing output file")
    add_reconstruction_arguments(p)
    add_calibration_arguments(p)


@command("reconstruct", "bit force and velocity from measured top force and velocity (valid window only); "
         "prints Q and Q_ac when the file has the true bit signals; --calibrate fits the well first", _reconstruct_args)
def reconstruct(args: argparse.Namespace) -> int:
    from cosim.engine.recorder import write_csv
    from cosim.measurements import TRUTH, read_measurements
    from cosim.scenarios.loader import load_well
    from estimators.reconstruction import reconstruct_bit
    from estimators.reconstruction.quality import reconstruction_quality

    options = reconstruction_options(args)
    out = output_file(args.output, args.overwrite, inputs=(args.measurements, args.scenario))
    well = load_well(args.scenario)
    record = read_measurements(args.measurements)
    calibrated, calibrator = calibrated_from_args(args, well, record)
    if calibrator is not None:
        from cosim.calibration_report import report_lines

        print("\n".join(report_lines(calibrator, well)))
        well = calibrated
    try:
        estimate = reconstruct_bit(well, record["t"], record["top_force"], record["top_velocity"], **options)
    except ValueError as e:
        raise ValueError(f"{args.measurements}: {e}") from None
    write_csv(out, {"t": estimate.t, "bit_force": estimate.bit_force, "bit_velocity": estimate.bit_velocity})
    print(f"{out}: {estimate.t.size} samples, t = {estimate.t[0]:g} to {estimate.t[-1]:g} s; {describe(options)}")
    if all(name in record for name in TRUTH):
        q = reconstruction_quality(estimate, record["t"], record["bit_force"], record["bit_velocity"])
        for signal in ("force", "velocity"):
            print(f"bit_{signal}: Q = {q[f'q_{signal}']:.1f} dB, Q_ac = {q[f'q_ac_{signal}']:.1f} dB")
    return 0
