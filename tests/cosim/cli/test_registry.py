"""The command line's one registry (cosim.cli.registry): one name once, groups and their actions, sub-parsers in
registration order."""

from __future__ import annotations

import argparse

import pytest

from cosim.cli.registry import COMMANDS, Registry


def _registry() -> Registry:
    registry = Registry("test command")
    registry.register("first", "the first", lambda p: p.add_argument("--x", type=int))(lambda args: 1)
    registry.group("group", "a group")
    registry.register("group second", "the second", lambda p: p.add_argument("--y", type=int))(lambda args: 2)
    return registry


def test_a_name_registered_twice_is_refused_naming_it():
    registry = _registry()
    with pytest.raises(ValueError, match="test command 'first' registered twice"):
        registry.register("first", "again", lambda p: None)(lambda args: 0)


def test_an_action_of_no_registered_group_is_refused_naming_it():
    registry = _registry()
    with pytest.raises(ValueError, match="test command 'first third': 'first' is not a registered group"):
        registry.register("first third", "under a command", lambda p: None)(lambda args: 0)


def test_sub_parsers_in_registration_order_with_their_handlers():
    registry = _registry()
    parser = argparse.ArgumentParser()
    registry.add_parsers(parser)
    args = parser.parse_args(["group", "second", "--y", "3"])
    assert (args.command, args.group, args.y, args.handler(args)) == ("group", "second", 3, 2)
    assert [c.name for c in registry] == ["first", "group", "group second"]
    assert [c.word for c in registry.children("group")] == ["second"]


def test_only_the_configured_command_gets_its_arguments():
    registry = _registry()
    parser = argparse.ArgumentParser()
    registry.add_parsers(parser, configured=("first",))
    assert parser.parse_args(["first", "--x", "4"]).x == 4
    with pytest.raises(SystemExit):
        parser.parse_args(["group", "second", "--y", "3"])


def test_every_command_module_registers_into_the_one_registry():
    from cosim.cli import parser

    parser(["estimate", "ml", "-h"])  # imports the command modules
    assert {"run", "simulate", "sweep", "fmu", "reconstruct", "estimate", "train-ml", "study", "export-ssp"} == {
        c.name for c in COMMANDS.children()
    }
    assert {"direct", "swd", "friction", "ml"} == {c.word for c in COMMANDS.children("estimate")}
    assert {"noise-sensitivity", "rock-table", "mismatch", "calibration-drive", "coulomb"} == {
        c.word for c in COMMANDS.children("study")
    }
