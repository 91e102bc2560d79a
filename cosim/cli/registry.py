"""The command line's registries: its subcommands, and the actions of ``drillcosim estimate``.

A command module registers its subcommands with :func:`command` when imported (``cosim.cli`` imports the
modules of its :data:`~cosim.cli.COMMAND_MODULES`); an estimate action is registered with :func:`action`,
from any command module (``estimate ml`` is the network's, in :mod:`cosim.cli.ml_commands`). This module
imports no command module, so a command module may register here without importing another.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Collection, Iterator
from dataclasses import dataclass

PROG = "drillcosim"

Handler = Callable[[argparse.Namespace], int]
Configure = Callable[[argparse.ArgumentParser], None]


@dataclass(frozen=True)
class Command:
    """A subcommand or action: its name, one-line help, ``configure(parser)`` adding its arguments, and
    ``handler(args) -> exit code``."""

    name: str
    help: str
    configure: Configure
    handler: Handler


class Registry:
    """Commands by name, in the order they were registered; ``kind`` names them in errors ("subcommand")."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._commands: dict[str, Command] = {}

    def register(self, name: str, help: str, configure: Configure) -> Callable[[Handler], Handler]:
        """Register ``handler(args) -> exit code`` as ``name``; ``configure`` adds its arguments."""

        def register(handler: Handler) -> Handler:
            if name in self._commands:
                raise ValueError(f"{self.kind} '{name}' registered twice")
            self._commands[name] = Command(name, help, configure, handler)
            return handler

        return register

    def __iter__(self) -> Iterator[Command]:
        return iter(self._commands.values())

    def __contains__(self, name: object) -> bool:
        return name in self._commands

    def add_parsers(self, parser: argparse.ArgumentParser, dest: str, metavar: str, handler: str,
                    configured: Collection[str] | None = None) -> None:
        """One sub-parser of ``parser`` per command (the chosen name in ``args.<dest>``, its handler in
        ``args.<handler>``); only the commands in ``configured`` get their arguments (None: all)."""
        sub = parser.add_subparsers(dest=dest, required=True, metavar=metavar)
        for c in self:
            sp = sub.add_parser(c.name, help=c.help, description=c.help)
            if configured is None or c.name in configured:
                c.configure(sp)
            sp.set_defaults(**{handler: c.handler})


#: The subcommands of ``drillcosim``.
COMMANDS = Registry("subcommand")
#: The actions of ``drillcosim estimate``.
ESTIMATE_ACTIONS = Registry("estimate action")

command = COMMANDS.register
action = ESTIMATE_ACTIONS.register
