"""Subcommand ``drillcosim study ACTION ...``: the paper's studies (:mod:`cosim.studies`) on the command line.

Actions: ``noise-sensitivity`` (Figures 7-10; ``--pair torsion`` their torsional analogues), ``rock-table``
(Table 3), ``mismatch`` (Table 4, both protocols), ``calibration-drive`` (the calibration's Cramer-Rao
bounds per drive), ``coulomb`` (Figures 13-14: one noise-free record, so only ``-o DIR``, ``--overwrite``,
``--duration`` and ``--cells``). Every action takes ``-o DIR`` (created; refused if it holds the study's earlier files,
unless ``--overwrite``); the paper's three also ``--workers N`` or ``--scheduler ADDRESS``
(:mod:`cosim.cli.execution_options`), ``--seed`` and the reconstruction options
(:mod:`cosim.cli.reconstruction_options`). To add one: a library function in
:mod:`cosim.studies`, and here its arguments and handler, registered as the command ``"study NAME"``.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import TYPE_CHECKING

from cosim.cli.execution_options import add_execution_arguments, add_overwrite_argument, executor_from_args
from cosim.cli.reconstruction_options import add_reconstruction_arguments, describe, reconstruction_options
from cosim.cli.registry import command, group
from cosim.studies import sizes

# The studies themselves are imported in their handlers: ``drillcosim --help`` imports every command module, and
# they import numpy, scipy, scikit-learn and the FMU's tooling (the CLI's start-up budget, benchmarks/bench_cli.py);
# their defaults come from cosim.studies.sizes, which imports nothing.

if TYPE_CHECKING:
    import numpy as np

group("study", "reproducible studies of the estimators (see drillcosim study -h)", "STUDY")


def _common(p: argparse.ArgumentParser, output: str, seed_help: str) -> None:
    p.add_argument("-o", "--output", default=output, help=f"output directory (default: {output})")
    p.add_argument("--seed", type=int, default=0, help=f"{seed_help} (default: 0)")
    add_execution_arguments(p)
    add_overwrite_argument(p, "the study's earlier files in the output directory")
    add_reconstruction_arguments(p)


def _print_files(files) -> None:
    for path in files:
        print(path)


def _report(result) -> int:
    """Print a study's table and its files; exit code 0."""
    sys.stdout.write(result.text)
    _print_files(result.files)
    return 0


def _noise_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--pair",
        choices=sizes.NOISE_PAIRS,
        default="axial",
        help="the signals: axial (top force x top velocity SNR, bit force and velocity: the paper's) or "
        "torsion (top torque x top angular velocity SNR, bit torque and angular velocity; the default "
        f"case with the torsion on at {sizes.NOISE_TORSION_SPEED:g} rad/s, no side friction, the axial top "
        "signals noise-free) (default: axial)",
    )
    p.add_argument(
        "--runs",
        type=int,
        default=sizes.NOISE_RUNS,
        help=f"noise realizations per grid cell (default: {sizes.NOISE_RUNS})",
    )
    p.add_argument(
        "--snr-values",
        type=float,
        nargs="+",
        default=None,
        metavar="SNR",
        help="SNR values of both top signals (default: 1 to 15)",
    )
    p.add_argument(
        "--scenario",
        default=None,
        help="scenario file (default: the embedded paper case in unconsolidated sand); with --pair "
        "torsion its torsion on, and with side friction --method characteristics (slower)",
    )
    _common(p, "out/noise-sensitivity", "base seed of the noise")


def _format_grid(table: dict[str, np.ndarray], column: str, top: tuple[str, str]) -> str:
    import numpy as np

    from cosim.studies.noise_sensitivity import grid, label

    first, second = (label(name) for name in top)
    snr = np.unique(table[f"snr_{top[0]}"])
    lines = [f"{column} (dB); rows: {second} SNR, columns: {first} SNR", "        " + "".join(f"{s:7g}" for s in snr)]
    lines += [f"{s:7g} " + "".join(f"{v:7.1f}" for v in row) for s, row in zip(snr, grid(table, column), strict=True)]
    return "\n".join(lines)


@command(
    "study noise-sensitivity",
    "Q of the bit force and velocity over a grid of top-force x top-velocity SNR "
    "(paper Figures 7-10), or with --pair torsion of the bit torque and angular velocity over top-torque x "
    "top-angular-velocity SNR",
    _noise_args,
)
def noise_sensitivity(args: argparse.Namespace) -> int:
    from cosim.studies.noise_sensitivity import PAIRS, SNR_VALUES, run_noise_sensitivity, study_scenario

    pair = PAIRS[args.pair]
    options = reconstruction_options(args)
    executor = executor_from_args(args)
    scenario = study_scenario(args.scenario, pair) if args.scenario else None
    snr_values = args.snr_values or SNR_VALUES
    result = run_noise_sensitivity(
        args.output,
        scenario,
        options,
        snr_values,
        args.runs,
        args.seed,
        executor,
        args.overwrite,
        progress=sys.stderr.isatty(),
        pair=pair,
    )
    print(
        f"reconstruction: {describe(options)}; {args.runs} runs x {len(set(snr_values))}^2 cells on "
        f"{executor.describe()}"
    )
    bit_velocity = result.record.signals["bit_velocity"]
    print(
        f"{result.scenario.source}: eps {result.scenario.intrinsic_energy / 1e6:g} MPa, "
        f"{result.scenario.duration:g} s, bit velocity min {bit_velocity.min():.4f} m/s, "
        f"mean {bit_velocity.mean():.4f} m/s"
        + ("" if bit_velocity.min() > 0.0 else " (the bit lifts off: the linear bit law does not model it)")
    )
    if pair.torsion:
        spin = result.record.signals["bit_angular_velocity"]
        print(
            f"bit angular velocity min {spin.min():.3f} rad/s, mean {spin.mean():.3f} rad/s"
            + ("" if spin.min() > 0.0 else " (the bit stops: stick-slip)")
        )
    for column in pair.figures:
        print(_format_grid(result.table, f"{column}_mean", pair.top))
    _print_files(result.files)
    return 0


def _table_args(p: argparse.ArgumentParser, output: str, runs: int, snr: float, snr_note: str, ml_runs: int) -> None:
    p.add_argument("--runs", type=int, default=runs, help=f"noisy runs per group (default: {runs}, the paper's)")
    p.add_argument(
        "--snr",
        type=float,
        default=snr,
        help=f"SNR (42) of every signal, finite and > 0; the network is trained on records at this SNR too "
        f"(default: {snr:g}{snr_note})",
    )
    p.add_argument(
        "--ml-runs",
        type=int,
        default=ml_runs,
        help=f"simulations to train the network on (default: {ml_runs}; the paper's 10000; "
        "0 = no network column; cached)",
    )
    _common(p, output, "seed of the noise (and of the perturbations)")


def _table3_args(p: argparse.ArgumentParser) -> None:
    _table_args(p, "out/rock-table", sizes.TABLE3_RUNS, sizes.TABLE3_SNR, ", the paper's", sizes.ML_RUNS)


def _table4_args(p: argparse.ArgumentParser) -> None:
    _table_args(
        p, "out/mismatch", sizes.TABLE4_RUNS, sizes.TABLE4_SNR, ", the paper's text; its caption says 5", sizes.ML_RUNS
    )
    p.add_argument(
        "--protocol",
        choices=(*sizes.TABLE4_PROTOCOLS, "both"),
        default="both",
        help="paper: the truth perturbed, the estimators given the nominal well (today's); user: the "
        "truth nominal, the estimators given a perturbed well, with and without calibration, and "
        "networks trained with the same uncertainty (default: both)",
    )


@command(
    "study rock-table",
    "eps of sand, sandstone, granite by SWD, direct and network estimation at SNR 5 (paper Table 3)",
    _table3_args,
)
def rock_table(args: argparse.Namespace) -> int:
    from cosim.studies.table3_rocks import run_table3

    result = run_table3(
        args.output,
        args.runs,
        args.snr,
        reconstruction_options(args),
        args.seed,
        args.ml_runs,
        executor_from_args(args),
        args.overwrite,
        progress=sys.stderr.isatty(),
    )
    return _report(result)


@command(
    "study mismatch",
    "eps of sandstone with every assumed parameter perturbed by up to 10, 20, 30 per cent "
    "(paper Table 4), in the paper's protocol and the user's (with and without calibration)",
    _table4_args,
)
def mismatch(args: argparse.Namespace) -> int:
    from cosim.studies.mismatch import PROTOCOLS, run_mismatch

    protocols = PROTOCOLS if args.protocol == "both" else (args.protocol,)
    result = run_mismatch(
        args.output,
        args.runs,
        args.snr,
        reconstruction_options(args),
        args.seed,
        args.ml_runs,
        executor_from_args(args),
        args.overwrite,
        progress=sys.stderr.isatty(),
        protocols=protocols,
    )
    return _report(result)


def _drive_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "-o", "--output", default="out/calibration-drive", help="output directory (default: out/calibration-drive)"
    )
    p.add_argument(
        "--duration",
        type=float,
        default=sizes.DRIVE_DURATION,
        help=f"record length, s (default: {sizes.DRIVE_DURATION:g})",
    )
    p.add_argument(
        "--snr",
        type=float,
        default=sizes.DRIVE_SNR,
        help=f"SNR (42) of the Table 3 record's sensors (default: {sizes.DRIVE_SNR:g})",
    )
    add_overwrite_argument(p, "the study's earlier files in the output directory")


@command(
    "study calibration-drive",
    "what the hook-load drive must contain for the well's calibration: Cramer-Rao "
    "bounds of travel times, impedances, damping, Mb under a sine, a step, a chirp and PRBS drives",
    _drive_args,
)
def calibration_drive(args: argparse.Namespace) -> int:
    from cosim.studies.calibration_drives import run_calibration_drives

    result = run_calibration_drives(args.output, args.duration, args.snr, args.overwrite)
    return _report(result)


def _coulomb_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("-o", "--output", default="out/coulomb", help="output directory (default: out/coulomb)")
    p.add_argument(
        "--duration",
        type=float,
        default=sizes.COULOMB_DURATION,
        help=f"record, s (default: {sizes.COULOMB_DURATION:g})",
    )
    p.add_argument(
        "--cells",
        type=int,
        default=sizes.COULOMB_CELLS,
        help=f"the FMU's cells (default: {sizes.COULOMB_CELLS}; the Richardson reference runs twice as many)",
    )
    add_overwrite_argument(p, "the study's earlier files in the output directory")


@command(
    "study coulomb",
    "bit force and velocity (and torque and angular velocity), true against reconstructed with "
    "the wall's Coulomb friction, noise-free (paper Figures 13-14)",
    _coulomb_args,
)
def coulomb(args: argparse.Namespace) -> int:
    from cosim.studies.coulomb import run_coulomb

    if not (args.duration > 0.0 and math.isfinite(args.duration)):
        raise ValueError(f"--duration {args.duration}: allowed a finite duration > 0 s")
    if args.cells < 10:
        raise ValueError(f"--cells {args.cells}: allowed an integer >= 10")
    result = run_coulomb(args.output, args.duration, args.cells, args.overwrite)
    return _report(result)
