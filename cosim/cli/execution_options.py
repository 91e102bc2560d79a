"""Command-line options of where the work runs and what it may replace, shared by sweep, study and train-ml.

``--workers N`` local processes (default: the CPU count; 1 runs in the command's own
process), ``--scheduler ADDRESS`` a dask.distributed cluster instead
(:class:`cosim.batch.executor.Executor`); ``--overwrite`` lets a command replace the results
of an earlier one (:mod:`cosim.io.output_dir`).
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from cosim.batch.executor import Executor


def add_execution_arguments(p: argparse.ArgumentParser) -> None:
    """Add --workers and --scheduler."""
    p.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: CPU count; 1 = in this process)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="dask.distributed scheduler address, e.g. tcp://host:8786 (instead of --workers)",
    )


def add_overwrite_argument(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--overwrite", action="store_true", help=f"replace {what}")


def executor_from_args(args: argparse.Namespace) -> Executor:
    """The executor the options name; one-line errors naming the option."""
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers = {args.workers}: allowed >= 1")
    if args.workers is not None and args.scheduler:
        raise ValueError(
            f"--workers {args.workers} with --scheduler {args.scheduler}: allowed one of them "
            "(a Dask cluster has its own workers)"
        )
    from cosim.batch.executor import Executor  # here: the executor's import is not --help's

    return Executor(args.workers, args.scheduler)
