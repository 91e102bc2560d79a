"""Command-line options of the bit-state reconstruction, shared by ``reconstruct`` and ``study``.

``--method backstepping|characteristics`` (default backstepping, the paper's; characteristics for a well with
side friction, the only method that carries it);
``--kernel-cells N`` (backstepping kernel grid, default 500 as in the paper);
``--cutoff HZ|auto``: the paper's 2nd-order Butterworth low-pass of the top signals
(zero phase), ``auto`` = 1/T (2.52 Hz for the paper's case), 0 = off (the default);
``--smoother none|wiener``: the spectral Wiener smoother of the bit estimates
(:mod:`estimators.reconstruction.filtering`). Default: the command's (``wiener`` unless it says
otherwise: ``estimate direct``'s is ``none``), or ``none`` when a cut-off is given (the two do not
combine). The help text states the default :func:`reconstruction_options` applies.

Why the Wiener smoother by default: it measures the noise level of each top signal
itself, so one default serves clean and noisy records (a level 60 dB or more below the
signal is the record's resolution, round-off or quantisation, and passes unsmoothed): a clean record keeps
the unsmoothed quality and a noisy one gains where the Butterworth loses the clean record's
(``python benchmarks/bench_reconstruction.py --noise`` compares the three).

Its assumptions: additive white noise on the top signals and bit signals with
negligible power above half the Nyquist frequency (true at 1 kHz; not for records
sampled near the string's frequencies), records only (not for streaming).
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from estimators.reconstruction.options import METHODS, default_method

if TYPE_CHECKING:
    from estimators.well import Well


SMOOTHERS = ("none", "wiener")
#: The columns of a measurement file (docs/measurements.md), as the commands' help lists them: the top's axial
#: signals, with torsion the top's rotation, the bit's truth (axial, and with torsion its rotation).
MEASUREMENT_COLUMNS = (
    "t,top_force,top_velocity[,top_torque,top_angular_velocity][,bit_force,bit_velocity]"
    "[,bit_torque,bit_angular_velocity]"
)


def _cutoff(text: str) -> float | str:
    if text == "auto":
        return text
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value >= 0.0:  # also rejects nan
        raise argparse.ArgumentTypeError(f"--cutoff {text}: allowed a frequency >= 0 Hz (0 = off) or 'auto'")
    return value


def _kernel_cells(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 2:
        raise argparse.ArgumentTypeError(f"--kernel-cells {text}: allowed an integer >= 2")
    return value


def add_reconstruction_arguments(p: argparse.ArgumentParser, smoother: str = "wiener") -> None:
    """Add --method, --kernel-cells, --cutoff and --smoother to a subcommand; ``smoother`` ("wiener" or
    "none") is its default without a cut-off."""
    p.add_argument(
        "--method",
        choices=METHODS,
        default=None,
        help="reconstruction (default: backstepping; characteristics for a well with side friction, the "
        "method that carries it)",
    )
    p.add_argument(
        "--kernel-cells",
        type=_kernel_cells,
        default=500,
        help="cells of the backstepping kernel grid over the string (default: 500); not the FMU's grid",
    )
    p.add_argument(
        "--cutoff",
        type=_cutoff,
        default=0.0,
        metavar="HZ",
        help="Butterworth low-pass of the top signals, Hz, or 'auto' (1/travel time); 0 = off (default)",
    )
    p.add_argument(
        "--smoother",
        choices=SMOOTHERS,
        default=None,
        help=f"Wiener smoother of the bit estimates (default: {smoother}"
        + (", none when --cutoff is given)" if smoother != "none" else ")"),
    )
    p.set_defaults(default_smoother=smoother)


def reconstruction_options(args: argparse.Namespace, well: Well | None = None) -> dict[str, object]:
    """Keyword arguments of :class:`estimators.reconstruction.BitReconstructor` from the parsed options; the
    default method is the characteristics for a ``well`` with side friction, else backstepping."""
    cutoff = None if args.cutoff == 0.0 else args.cutoff
    if cutoff is not None and args.smoother == "wiener":
        raise ValueError(f"--cutoff {args.cutoff} with --smoother wiener: allowed one of them")
    smoother = args.smoother or (args.default_smoother if cutoff is None else "none")
    method = args.method or default_method(well is not None and well.friction.static > 0.0)
    return {
        "method": method,
        "kernel_cells": args.kernel_cells,
        "cutoff": cutoff,
        "smoother": None if smoother == "none" else smoother,
    }


def describe(options: dict[str, object]) -> str:
    """One-line description of the reconstruction options, for reports."""
    cutoff = options["cutoff"]
    if options["smoother"]:
        filtering = "Wiener smoother"
    elif cutoff is None:
        filtering = "no filter"
    else:
        filtering = f"Butterworth low-pass {cutoff}{'' if cutoff == 'auto' else ' Hz'}"
    return f"{options['method']} ({options['kernel_cells']} kernel cells), {filtering}"
