"""The command line's registries (cosim.cli.registry): one name once, sub-parsers in registration order."""

from __future__ import annotations

import argparse

import pytest

from cosim.cli.registry import COMMANDS, ESTIMATE_ACTIONS, Registry


def _registry() -> Registry:
    registry = Registry("test action")
    registry.register("first", "the first", lambda p: p.add_argument("--x", type=int))(lambda args: 1)
    registry.register("second", "the second", lambda p: p.add_argument("--y", type=int))(lambda args: 2)
    return registry


def test_a_name_registered_twice_is_refused_naming_it():
    registry = _registry()
    with pytest.raises(ValueError, match="test action 'first' registered twice"):
        registry.register("first", "again", lambda p: None)(lambda args: 0)


def test_sub_parsers_in_registration_order_with_their_handlers():
    registry = _registry()
    parser = argparse.ArgumentParser()
    registry.add_parsers(parser, "action", "ACTION", "handler")
    args = parser.parse_args(["second", "--y", "3"])
    assert (args.action, args.y, args.handler(args)) == ("second", 3, 2)
    assert [c.name for c in registry] == ["first", "second"]


def test_only_the_configured_command_gets_its_arguments():
    registry = _registry()
    parser = argparse.ArgumentParser()
    registry.add_parsers(parser, "action", "ACTION", "handler", configured=("first",))
    assert parser.parse_args(["first", "--x", "4"]).x == 4
    with pytest.raises(SystemExit):
        parser.parse_args(["second", "--y", "3"])


def test_every_command_module_registers_into_the_shared_registries():
    from cosim.cli import parser

    parser(["estimate", "ml", "-h"])  # imports the command modules, estimate's actions included
    assert {"run", "simulate", "sweep", "fmu", "reconstruct", "estimate", "train-ml", "study"} <= {
        c.name for c in COMMANDS}
    assert {"direct", "swd", "friction", "ml"} <= {c.name for c in ESTIMATE_ACTIONS}
