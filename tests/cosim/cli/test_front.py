"""The command line's front: --version, --traceback anywhere before '--'."""

from __future__ import annotations

import importlib.metadata

import pytest
from cli_harness import in_process

from cosim.cli import main
from cosim.scenarios.schema import SchemaError


def test_version_is_the_installed_packages(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"drillcosim {importlib.metadata.version('drillcosim')}"


@pytest.mark.parametrize(
    "argv",
    [
        ["--traceback", "run", "missing.toml"],
        ["run", "--traceback", "missing.toml"],
        ["run", "missing.toml", "--traceback"],
    ],
)
def test_traceback_shows_the_error_wherever_it_is_given(argv, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SchemaError, match="missing.toml: cannot read scenario"):
        main(argv)


def test_without_traceback_an_error_is_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = in_process("run", "missing.toml")
    assert code == 1
    assert err.strip() == "drillcosim: error: missing.toml: cannot read scenario (No such file or directory)"
