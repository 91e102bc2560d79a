"""The command line's one registry: every subcommand of ``drillcosim``, and the actions of its groups.

A command module registers its commands with :func:`command` when imported (``cosim.cli`` imports the
modules of its :data:`~cosim.cli.COMMAND_MODULES`); a command's name is its path of words: ``"run"``, or
``"estimate direct"`` for the action ``direct`` of the group ``estimate``, which :func:`group` registers
(a group has actions and no handler of its own). This module imports no command module, so a command
module may register here, into any group, without importing another.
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
    """A subcommand or a group's action: its path of words (``"estimate direct"``), one-line help,
    ``configure(parser)`` adding its arguments, and ``handler(args) -> exit code`` (None: a group, whose
    actions are the commands whose path starts with its own, shown in the usage as ``metavar``)."""

    name: str
    help: str
    configure: Configure | None = None
    handler: Handler | None = None
    metavar: str = "ACTION"

    @property
    def word(self) -> str:
        """The last word of the path: what the user types after the group's name."""
        return self.name.rsplit(" ", 1)[-1]


class Registry:
    """Commands by path, in the order they were registered; ``kind`` names them in errors ("command")."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._commands: dict[str, Command] = {}

    def _add(self, entry: Command) -> None:
        parent = entry.name.rpartition(" ")[0]
        if entry.name in self._commands:
            raise ValueError(f"{self.kind} '{entry.name}' registered twice")
        if parent and (parent not in self._commands or self._commands[parent].handler is not None):
            raise ValueError(f"{self.kind} '{entry.name}': '{parent}' is not a registered group")
        self._commands[entry.name] = entry

    def group(self, name: str, help: str, metavar: str = "ACTION") -> None:
        """Register the group ``name``; its actions are registered as ``"name action"``."""
        self._add(Command(name, help, metavar=metavar))

    def register(self, name: str, help: str, configure: Configure) -> Callable[[Handler], Handler]:
        """Register ``handler(args) -> exit code`` as ``name``; ``configure`` adds its arguments."""

        def register(handler: Handler) -> Handler:
            self._add(Command(name, help, configure, handler))
            return handler

        return register

    def children(self, parent: str = "") -> list[Command]:
        """The commands directly under ``parent`` ("": the top-level ones), in registration order."""
        return [c for c in self._commands.values() if c.name.rpartition(" ")[0] == parent]

    def __iter__(self) -> Iterator[Command]:
        return iter(self._commands.values())

    def __contains__(self, name: object) -> bool:
        return name in self._commands

    def add_parsers(
        self,
        parser: argparse.ArgumentParser,
        configured: Collection[str] | None = None,
        parent: str = "",
        metavar: str = "COMMAND",
    ) -> None:
        """One sub-parser of ``parser`` per command under ``parent`` (its handler in ``args.handler``; a group's
        actions in sub-parsers of its own). Only the top-level commands named in ``configured`` get their
        arguments and actions (None: all), so ``drillcosim --help`` configures none."""
        dest = parent.replace(" ", "_").replace("-", "_") or "command"
        sub = parser.add_subparsers(dest=dest, required=True, metavar=metavar)
        for c in self.children(parent):
            sp = sub.add_parser(c.word, help=c.help, description=c.help)
            if configured is not None and c.name not in configured:
                continue
            if c.handler is None:
                self.add_parsers(sp, None, c.name, c.metavar)
            else:
                c.configure(sp)
                sp.set_defaults(handler=c.handler)


#: Every command of ``drillcosim``, the groups' actions included.
COMMANDS = Registry("command")

command = COMMANDS.register
group = COMMANDS.group
