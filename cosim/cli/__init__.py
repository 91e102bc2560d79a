"""The ``drillcosim`` command line: one registry of commands (:mod:`cosim.cli.registry`), filled by command modules.

A command module registers its commands with :func:`cosim.cli.registry.command` when imported;
:data:`COMMAND_MODULES` lists the modules ``main`` imports. A handler parses its arguments, calls the
library function behind the command and prints what it returns. Any error becomes one line on stderr and
exit code 1 (``--traceback``, anywhere on the command line, shows the traceback
instead); a usage error is one line too, with exit code 2. ``--version`` gives the
installed package's version.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.metadata
import os
import signal
import sys
import warnings
from collections.abc import Callable, Sequence
from typing import NoReturn

from cosim.cli.registry import COMMANDS, PROG

DESCRIPTION = (
    "Drill-string co-simulation: a drill-string FMU, a co-simulation master and the estimators of "
    "Auriol, Kazemi, Niculescu (MSSP 2021). Start with 'drillcosim run'. The model, the scenario and "
    "file formats and the studies are described in the docs/ folder of the repository."
)
#: The modules whose import registers the commands (:mod:`cosim.cli.registry`), in ``--help``'s order.
COMMAND_MODULES = (
    "cosim.cli.run_commands",
    "cosim.cli.analysis_commands",
    "cosim.cli.estimate_commands",
    "cosim.cli.ml_commands",
    "cosim.cli.study_commands",
    "cosim.cli.ssp_commands",
)

#: The option that shows an error's traceback; taken anywhere before a ``--``.
TRACEBACK = "--traceback"


class _Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors (``-h`` still shows the usage)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} -h)\n")


def parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The command line's parser. Only the subcommand ``argv`` names (its first word that is one) gets its
    arguments: configuring one may import what its defaults come from, and ``drillcosim --help`` needs none."""
    for module in COMMAND_MODULES:
        importlib.import_module(module)
    words = sys.argv[1:] if argv is None else argv
    top = {c.name for c in COMMANDS.children()}
    chosen = next((w for w in words if w in top), None)
    p = _Parser(prog=PROG, description=DESCRIPTION)
    p.add_argument("--version", action="version", version=f"{PROG} {importlib.metadata.version(PROG)}")
    p.add_argument(
        TRACEBACK,
        action="store_true",
        help="show the traceback of an error (anywhere on the command line: drillcosim run --traceback)",
    )
    COMMANDS.add_parsers(p, configured=(chosen,))
    return p


def _stop(signum: int, frame: object) -> None:
    """The first SIGINT or SIGTERM stops the command, which unwinds (workers stopped, FMU instances freed,
    temporary folders removed); later ones are ignored meanwhile, so a second Ctrl-C cannot cut that short."""
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, signal.SIG_IGN)
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    sys.exit(128 + signum)


def _without_traceback(argv: Sequence[str]) -> tuple[list[str], bool]:
    """``argv`` without the ``--traceback`` options before a ``--`` (after the subcommand too, where argparse
    would not take a main option), and whether there was one."""
    words = list(argv)
    end = words.index("--") if "--" in words else len(words)
    kept = [w for w in words[:end] if w != TRACEBACK] + words[end:]
    return kept, len(kept) < len(words)


def main(argv: Sequence[str] | None = None) -> int:
    argv, traceback = _without_traceback(sys.argv[1:] if argv is None else argv)
    args = parser(argv).parse_args(argv)
    args.traceback = traceback
    previous = {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _run(args)
    finally:
        if signal.getsignal(signal.SIGINT) is _stop:  # not stopped by a signal: the caller's handlers back
            for s, handler in previous.items():
                signal.signal(s, handler)


def _show_warning(shown: set[str]) -> Callable[..., None]:
    """A ``warnings.showwarning`` that prints each distinct warning once, as one line on stderr (the library's
    warnings, e.g. a formation change after the run's end, reach the user as its errors do)."""

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        text = " ".join(str(message).split())
        if text not in shown:
            shown.add(text)
            print(f"{PROG}: warning: {text}", file=sys.stderr)

    return show


def _run(args: argparse.Namespace) -> int:
    with warnings.catch_warnings():
        if not args.traceback:
            warnings.showwarning = _show_warning(set())
        return _handled(args)


def _handled(args: argparse.Namespace) -> int:
    try:
        return args.handler(args)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of our output went away (e.g. `| head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except Exception as e:  # every failure reaches the user as one line
        if args.traceback:
            raise
        reason = " ".join(str(e).split()) or type(e).__name__
        print(f"{PROG}: error: {reason}", file=sys.stderr)
        return 1
