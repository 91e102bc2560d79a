"""Subcommand reconstruct of ``drillcosim``."""

from __future__ import annotations

import argparse

from cosim.cli.calibration_options import add_calibration_arguments, calibration_from_args
from cosim.cli.estimate_output import print_warnings
from cosim.cli.execution_options import add_overwrite_argument
from cosim.cli.reconstruction_options import (
    MEASUREMENT_COLUMNS,
    add_reconstruction_arguments,
    describe,
    reconstruction_options,
)
from cosim.cli.registry import command
from estimators.reconstruction.options import DEFAULT_SEVERITY_WINDOW


def _reconstruct_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML) giving the well, or 'default'")
    p.add_argument(
        "measurements",
        help=f"measurement file (CSV): {MEASUREMENT_COLUMNS}",
    )
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="bit estimates to write (CSV: t,bit_force,bit_velocity[,bit_torque,bit_angular_velocity,"
        "stick_slip_severity],valid)",
    )
    p.add_argument(
        "--severity-window",
        type=positive_seconds,
        default=DEFAULT_SEVERITY_WINDOW,
        metavar="S",
        help="window of the stick-slip severity, s (default: %(default)g)",
    )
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


@command(
    "reconstruct",
    "bit force and velocity (and, with the top torque and angular velocity, bit torque and "
    "angular velocity) from the top measurements (valid window only); the side friction's valid mask; "
    "prints Q and Q_ac on the valid samples when the file has the true bit signals; --calibrate fits the well "
    "first",
    _reconstruct_args,
)
def reconstruct(args: argparse.Namespace) -> int:
    # imported in the handler: ``drillcosim --help`` imports every command module, and this imports numpy and
    # the estimators (the CLI's start-up budget, benchmarks/bench_cli.py)
    from cosim.run.analysis import reconstruct_file
    from cosim.scenarios.loader import load_well

    calibration, record = calibration_from_args(args)
    well = load_well(args.scenario)
    result = reconstruct_file(
        args.scenario,
        args.measurements,
        args.output,
        reconstruction_options(args, well),
        calibration,
        record,
        args.severity_window,
        args.overwrite,
    )
    if result.calibrator is not None:
        from estimators.calibration.report import report_lines

        print("\n".join(report_lines(result.calibrator, well)))
    for line in _result_lines(result):
        print(line)
    print_warnings(list(result.warnings))
    return 0


def _result_lines(result) -> list[str]:
    """What ``reconstruct`` prints of a :class:`~cosim.run.analysis.ReconstructionResult`: the file and its
    samples, the valid share, the stick-slip severity, Q and Q_ac per bit signal."""
    estimate, figures = result.estimate, result.figures
    lines = [
        f"{result.path}: {estimate.t.size} samples, t = {estimate.t[0]:g} to {estimate.t[-1]:g} s; "
        f"{describe(result.options)}{'; with torsion' if result.torsion else ''}",
        f"valid: {estimate.valid_fraction:.1%} of the samples"
        + ("" if estimate.valid is not None else " (no side friction)"),
    ]
    if "stick_slip_severity" in figures:
        lines.append(_severity_text(figures, result.severity_window))
    for signal in ("force", "velocity", "torque", "angular_velocity"):
        if f"bit_{signal}_q" in figures:
            lines.append(
                f"bit_{signal}: Q = {figures[f'bit_{signal}_q'][0]:.1f} dB, Q_ac = "
                f"{figures[f'bit_{signal}_q_ac'][0]:.1f} dB"
                f"{' (valid samples)' if estimate.valid is not None else ''}"
            )
    return lines


def _severity_text(figures, window: float) -> str:
    """The stick-slip severity's figures: its largest value over the windows of the estimate, over the windows
    whose every sample is valid, and of the truth on the same samples when the file has it."""
    every, trusted = figures["stick_slip_severity"][0], figures["stick_slip_severity_valid"][0]
    if every is None:
        return f"stick-slip severity ({window:g} s window): none (the record is shorter than the window)"
    text = f"stick-slip severity ({window:g} s window): max {every:.3f}"
    text += (
        f", over wholly valid windows {trusted:.3f}"
        if trusted is not None
        else ", no wholly valid window (the string does not slide throughout: not trusted)"
    )
    if "stick_slip_severity_true" in figures:
        text += f"; true {figures['stick_slip_severity_true'][0]:.3f}"
    return text
