"""Running ``drillcosim`` from tests: the working tree's ``python -m cosim`` in a subprocess, or in this process."""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from cosim.cli import main

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Outcome:
    """Exit code and output of one command; unpacks as (returncode, stdout, stderr)."""

    returncode: int
    stdout: str
    stderr: str

    def __iter__(self) -> Iterator:
        return iter((self.returncode, self.stdout, self.stderr))


def drillcosim(*args: str, cwd: Path = ROOT) -> Outcome:
    """``python -m cosim ARGS`` of this working tree in a subprocess, whatever ``drillcosim`` is on PATH."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-m", "cosim", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )
    return Outcome(done.returncode, done.stdout, done.stderr)


def in_process(*args: str, cwd: Path | None = None) -> Outcome:
    """``drillcosim ARGS`` run by :func:`cosim.cli.main` in this process (usage errors included), in ``cwd``."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.chdir(cwd or Path.cwd()), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as e:
            code = e.code
    return Outcome(int(code or 0), out.getvalue(), err.getvalue())
