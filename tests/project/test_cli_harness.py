"""The test helpers' ``drillcosim``: the working tree's command line, never one installed elsewhere."""

from __future__ import annotations

import os

from cli_harness import drillcosim, in_process


def test_drillcosim_runs_the_working_tree_not_the_console_script_on_path(tmp_path, monkeypatch):
    """A ``drillcosim`` first on PATH (an older install, say) is not what the tests run."""
    installed = tmp_path / "drillcosim"
    installed.write_text("#!/bin/sh\necho installed elsewhere\nexit 3\n")
    installed.chmod(0o755)
    monkeypatch.setenv("PATH", f"{tmp_path}{os.pathsep}{os.environ['PATH']}")
    code, out, err = drillcosim("--help")
    assert code == 0, err
    assert out == in_process("--help").stdout
