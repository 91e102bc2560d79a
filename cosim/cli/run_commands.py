"""Subcommands run, simulate, sweep and fmu of ``drillcosim``."""

from __future__ import annotations

import argparse
import contextlib
import sys
import tomllib
from typing import TYPE_CHECKING

from cosim.cli.execution_options import add_execution_arguments, add_overwrite_argument, executor_from_args
from cosim.cli.reconstruction_options import MEASUREMENT_COLUMNS
from cosim.cli.registry import PROG, command

if TYPE_CHECKING:
    from cosim.scenarios.loader import Scenario


def add_set_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="override a scenario value, VALUE in TOML syntax, e.g. --set rock.intrinsic_energy=175e6; "
        "the same as writing it into the file (--set rock.name='\"sand\"' takes sand's values from the "
        "catalogue) (repeatable)",
    )


def _override(item: str) -> tuple[str, object]:
    """``PATH=VALUE`` -> (path, value parsed as TOML)."""
    path, sep, text = item.partition("=")
    with contextlib.suppress(tomllib.TOMLDecodeError):
        if sep:
            return path.strip(), tomllib.loads(f"value = {text}")["value"]
    raise ValueError(f'--set {item}: expected PATH=VALUE with a TOML value (a number, true, "text", [...])')


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """The scenario named on the command line, with the --set overrides applied."""
    from cosim.scenarios.loader import load_scenario  # here: the loader imports numpy (--help's start-up)

    scenario = load_scenario(args.scenario)
    return scenario.with_overrides(dict(map(_override, args.set))) if args.set else scenario


def add_memory_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--max-memory",
        type=float,
        default=None,
        metavar="GB",
        help="refuse a run whose estimated memory exceeds GB gigabytes, before it starts (default: half "
        "the machine's memory)",
    )


def max_memory_from_args(args: argparse.Namespace) -> float | None:
    """--max-memory in bytes (None: the default limit); a one-line error for a value that is not > 0."""
    if args.max_memory is None:
        return None
    if not args.max_memory > 0.0:
        raise ValueError(f"--max-memory = {args.max_memory:g} GB: allowed > 0")
    return 1e9 * args.max_memory


def _run_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", nargs="?", default=None, help="scenario file (TOML); default: the embedded paper case")
    p.add_argument("-o", "--output", default="out", help="output directory (default: out)")
    add_overwrite_argument(
        p,
        "the results of an earlier run in the directory (the earlier run's files this "
        "run does not write are removed; other files are kept)",
    )
    add_set_argument(p)
    add_memory_argument(p)


@command("run", "run a scenario and write results, the scenario as run, a summary and plots", _run_args)
def run(args: argparse.Namespace) -> int:
    # imported in the handler: ``drillcosim --help`` imports every command module, and this imports numpy, the
    # FMU host and the plots (the CLI's start-up budget, benchmarks/bench_cli.py)
    from cosim.run.files import run_scenario

    files = run_scenario(
        scenario_from_args(args), args.output, args.overwrite, sys.stderr.isatty(), max_memory_from_args(args)
    )
    for line in files.lines:
        print(line)
    _warn(files.warning)
    for path in files.paths:
        print(path)
    return 0


def _warn(warning: str | None) -> None:
    """A run's lift-off warning on stderr, if it has one."""
    if warning:
        print(f"{PROG}: {warning}", file=sys.stderr)


def _simulate_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML), or 'default'")
    p.add_argument("-o", "--output", required=True, help="measurement file to write (CSV)")
    p.add_argument(
        "--swd-out",
        default=None,
        metavar="FILE",
        help="also write the SWD record of the true bit force of the run's last [estimators.swd] window "
        "(default 10 s) through the rock at the bit then (.npz: data (2, receivers, samples) m, "
        "receiver_x m, t0 s, dt s, bit (departure m, TVD m, inclination rad); see cosim.run.geophones)",
    )
    p.add_argument(
        "--swd-snr",
        type=float,
        default=None,
        metavar="SNR",
        help="per-channel SNR of the SWD record (default: noise-free; seeded by [sensors] seed)",
    )
    add_overwrite_argument(p, "existing output files")
    add_set_argument(p)
    add_memory_argument(p)


@command(
    "simulate",
    f"write a measurement file {MEASUREMENT_COLUMNS} (the top as measured, the bit true; the bit's axial columns "
    "always, the torsion columns with [torsion] enabled)",
    _simulate_args,
)
def simulate_command(args: argparse.Namespace) -> int:
    # imported in the handler: ``drillcosim --help`` imports every command module, and this imports numpy, the
    # FMU host and the plots (the CLI's start-up budget, benchmarks/bench_cli.py)
    from cosim.run.files import simulate_file

    files = simulate_file(
        scenario_from_args(args),
        args.output,
        args.swd_out,
        args.swd_snr,
        args.overwrite,
        (args.scenario,),
        sys.stderr.isatty(),
        max_memory_from_args(args),
    )
    print(files.measurements)
    _warn(files.warning)
    if files.swd_record is not None:
        print(files.swd_record)
    return 0


def _sweep_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("sweep", help="sweep file (TOML)")
    p.add_argument("-o", "--output", default="out/sweep", help="output directory (default: out/sweep)")
    add_execution_arguments(p)
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the same sweep in the output directory, skipping its finished runs",
    )
    add_overwrite_argument(p, "a sweep the output directory holds (with --resume: only if it is another sweep)")


@command("sweep", "run a parameter sweep (grid, random, Latin hypercube) in parallel", _sweep_args)
def sweep(args: argparse.Namespace) -> int:
    from cosim.batch.sweep import load_sweep, run_sweep, sweep_status  # here: numpy, pyarrow, the executor

    executor = executor_from_args(args)
    path = run_sweep(
        load_sweep(args.sweep),
        args.output,
        executor,
        resume=args.resume,
        overwrite=args.overwrite,
        progress=sys.stderr.isatty(),
    )
    status = sweep_status(path)
    lifting = f", {status.lifting_off} not physical (the bit pulls on the rock)" if status.lifting_off else ""
    print(f"{path}: {status.runs} runs, {status.failed} failed{lifting}")
    return 0


def _fmu_args(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="fmu_command", required=True, metavar="ACTION")
    b = sub.add_parser(
        "build", help="build the DrillString FMU (its start values: the default scenario's, the paper's case)"
    )
    b.add_argument(
        "-o", "--output", default=None, help="also copy the FMU to this file, or into this directory (which must exist)"
    )
    add_overwrite_argument(b, "an existing file of that name")
    o = sub.add_parser(
        "build-observer",
        help="build the Observer FMU of a scenario: its [estimators.streaming] reconstruction of its well "
        "(docs/observer.md); a well with side friction is refused",
    )
    o.add_argument("scenario", help="scenario file (TOML), or 'default'")
    o.add_argument("-o", "--output", required=True, help="the FMU file to write, or a directory (which must exist)")
    o.add_argument(
        "--fmi-version", type=int, choices=(2, 3), default=2, help="FMI 2.0 (default) or FMI 3.0 Co-Simulation"
    )
    o.add_argument(
        "--rock-tracker",
        action="store_true",
        help="also Algorithm 2's online rock tracker inside the FMU (the scenario's [estimators.tracker] window "
        "and band, or their defaults; plain least squares): output intrinsic_energy_estimate",
    )
    add_set_argument(o)
    add_overwrite_argument(o, "an existing file of that name")
    v = sub.add_parser("validate", help="check an FMU (default: the built one); non-zero exit on any problem")
    v.add_argument("path", nargs="?", default=None)
    b.add_argument(
        "--fmi-version", type=int, choices=(2, 3), default=2, help="FMI 2.0 (default) or FMI 3.0 Co-Simulation"
    )
    v.add_argument(
        "--fmi-version",
        type=int,
        choices=(2, 3),
        default=None,
        help="the FMI version the FMU must have (default: the one it declares; without a path the built FMI 2.0 FMU)",
    )


@command("fmu", "build or validate the DrillString FMU, build a scenario's Observer FMU", _fmu_args)
def fmu(args: argparse.Namespace) -> int:
    from cosim.run.plant import build_default_fmu, validate_fmu  # here: the FMU builder is not --help's

    if args.fmu_command == "build":
        print(build_default_fmu(args.output, args.fmi_version, args.overwrite))
        return 0
    if args.fmu_command == "build-observer":
        return _build_observer(args)
    path, problems = validate_fmu(args.path, args.fmi_version)
    for problem in problems:
        print(f"{path}: {problem}", file=sys.stderr)
    if not problems:
        print(f"{path}: ok")
    return 1 if problems else 0


def _build_observer(args: argparse.Namespace) -> int:
    from cosim.run.observer import build_observer_fmu

    scenario = scenario_from_args(args)
    print(build_observer_fmu(scenario, args.output, args.fmi_version, args.overwrite, args.rock_tracker))
    return 0
