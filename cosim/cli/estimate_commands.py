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

from cosim.cli.calibration_options import add_calibration_arguments, calibration_from_args
from cosim.cli.estimate_output import print_estimate
from cosim.cli.reconstruction_options import MEASUREMENT_COLUMNS, add_reconstruction_arguments, reconstruction_options
from cosim.cli.registry import command, group

group(
    "estimate",
    "estimate the rock's intrinsic energy, or the wall friction, from measurements (see drillcosim estimate -h)",
)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML) giving the well the estimator assumes, or 'default'")
    p.add_argument(
        "measurements",
        help=f"measurement file (CSV): {MEASUREMENT_COLUMNS}; "
        "t in s, or in the unit its header declares (t[ms], t (ms), t_ms)",
    )


def _options(p: argparse.ArgumentParser, smoother: str = "wiener") -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_reconstruction_arguments(p, smoother)
    add_calibration_arguments(p)


def _print_calibration(args: argparse.Namespace, calibrator) -> None:
    """The calibration's report on stdout (the human form; ``--json`` carries it in its object)."""
    if calibrator is not None and not args.json:
        from cosim.scenarios.loader import load_well
        from estimators.calibration.report import report_lines

        print("\n".join(report_lines(calibrator, load_well(args.scenario))))


def _direct_args(p: argparse.ArgumentParser) -> None:
    _common(p)
    p.add_argument(
        "--bit-signals",
        choices=("reconstructed", "recorded"),
        default="reconstructed",
        help="the bit signals fitted: reconstructed from the top ones (default), or the file's own "
        "bit_force,bit_velocity[,bit_torque,bit_angular_velocity] (a downhole sensor sub's, a "
        "simulation's truth) with the white-noise level each column shows, and its 'valid' "
        "column (0/1) if it has one",
    )
    p.add_argument(
        "--balances",
        choices=("auto", "axial", "joint"),
        default="auto",
        help="the axial bit balance (37)-(40) alone, or joint with the torque balance (section 7.2); "
        "auto: joint when the bit's torque and angular velocity are at hand",
    )
    _options(p, smoother="none")  # Algorithm 2 takes a linear reconstruction's noise out (linear_options)


@command(
    "estimate direct",
    "Algorithm 2: eps and w_f from the bit balance (37)-(40) on the reconstructed bit states "
    "(with torsion jointly with the torque balance), on the valid samples; warns of a formation change "
    "inside the record, a fit that explains little, mostly invalid samples and w_f < 0",
    _direct_args,
)
def direct(args: argparse.Namespace) -> int:
    # imported in the handler: ``drillcosim --help`` imports every command module, and this imports numpy and
    # the estimators (the CLI's start-up budget, benchmarks/bench_cli.py)
    from cosim.run.analysis import estimate_direct_file
    from cosim.scenarios.loader import load_well

    calibration, record = calibration_from_args(args)
    options = reconstruction_options(args, load_well(args.scenario))
    result = estimate_direct_file(
        args.scenario, args.measurements, options, calibration, record, args.bit_signals, args.balances
    )
    _print_calibration(args, result.calibrator)
    print_estimate(result.as_json() if args.json else result.estimate.as_json(), args.json)
    return 0


def _swd_args(p: argparse.ArgumentParser) -> None:
    _common(p)
    p.add_argument("swd_record", help="SWD record (.npz written by drillcosim simulate --swd-out)")
    p.add_argument(
        "--vp-init-from",
        choices=("xcorr", "direct", "ml"),
        default="xcorr",
        help="starting Vp: cross-correlation (default), or (31)^-1 of the direct or network eps",
    )
    p.add_argument(
        "--ml-model",
        default=None,
        metavar="MODEL",
        help="the network (drillcosim train-ml) giving the start with --vp-init-from ml",
    )
    _options(p)


@command(
    "estimate swd",
    "Algorithm 1: Vp, Vs and eps = (31)(Vp) from an SWD record and the reconstructed bit force",
    _swd_args,
)
def swd(args: argparse.Namespace) -> int:
    # imported in the handler: ``drillcosim --help`` imports every command module, and this imports numpy and
    # the estimators (the CLI's start-up budget, benchmarks/bench_cli.py)
    from cosim.run.analysis import estimate_swd_file
    from cosim.scenarios.loader import load_well

    calibration, record = calibration_from_args(args)
    result = estimate_swd_file(
        args.scenario,
        args.measurements,
        args.swd_record,
        reconstruction_options(args, load_well(args.scenario)),
        calibration,
        record,
        args.vp_init_from,
        args.ml_model,
    )
    _print_calibration(args, result.calibrator)
    print_estimate(result.as_json() if args.json else result.estimate.as_json(), args.json)
    return 0


def _friction_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "scenario",
        help="scenario file (TOML) giving the well the estimator assumes, or a name (default, stick_slip, off_bottom)",
    )
    p.add_argument(
        "measurements",
        help="measurement file (CSV) with the top's rotation: t,top_force,top_velocity,top_torque,top_angular_velocity",
    )
    p.add_argument(
        "--window",
        type=float,
        nargs=2,
        action="append",
        required=True,
        metavar=("T0", "T1"),
        help="a window [T0, T1] (s) of steady rotation with the bit off bottom; repeat it for several "
        "(two speeds for --viscous fit)",
    )
    p.add_argument(
        "--viscous",
        choices=("model", "fit"),
        default="model",
        help="the torque besides the wall's: the well's torsional damping (default), or fitted "
        "beside mu_k (needs two or more speeds in the window)",
    )
    p.add_argument(
        "--offset",
        type=float,
        default=0.0,
        metavar="N_M",
        help="a known constant offset of the torque sensor (N m, default 0): steady rotation cannot "
        "tell it from the friction",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


@command(
    "estimate friction",
    "the string's kinetic wall friction mu_k from the top torque of a window of steady "
    "rotation with the bit off bottom",
    _friction_args,
)
def friction(args: argparse.Namespace) -> int:
    # imported in the handler: ``drillcosim --help`` imports every command module, and this imports numpy and
    # the estimators (the CLI's start-up budget, benchmarks/bench_cli.py)
    from cosim.run.analysis import estimate_friction_file

    result = estimate_friction_file(args.scenario, args.measurements, args.window, args.viscous, args.offset)
    print_estimate(result.as_json(), args.json)
    return 0
