"""docs/observer.md's examples of the observer in another tool: the files under docs/examples/ run (each in a
fresh directory, as a user runs them), and the page shows each of them verbatim as a Python code block."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
from repo_paths import ROOT

PAGE = ROOT / "docs" / "observer.md"
EXAMPLES = sorted((ROOT / "docs" / "examples").glob("observer_*.py"))


def code_blocks(markdown: str) -> list[str]:
    """The text of every fenced ``python`` block of ``markdown``."""
    blocks, block = [], None
    for line in markdown.splitlines():
        if block is not None:
            if line.startswith("```"):
                blocks.append("\n".join(block) + "\n")
                block = None
            else:
                block.append(line)
        elif line.startswith("```python"):
            block = []
    return blocks


def test_there_are_an_fmpy_and_a_libcosim_example():
    assert {path.stem for path in EXAMPLES} >= {"observer_fmpy", "observer_libcosim"}


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda path: path.stem)
def test_the_page_shows_the_example_verbatim(example):
    assert example.read_text() in code_blocks(PAGE.read_text()), f"docs/observer.md does not show {example.name}"
    assert f"docs/examples/{example.name}" in PAGE.read_text()


@pytest.fixture(scope="module")
def printed(tmp_path_factory, fmu_path) -> dict[str, str]:
    """What each example prints, run as a user runs it: a fresh directory, its own process (the built plant FMU
    cached first)."""
    out = {}
    for example in EXAMPLES:
        done = subprocess.run(
            [sys.executable, str(example)],
            cwd=tmp_path_factory.mktemp(example.stem),
            capture_output=True,
            text=True,
            timeout=600,
            check=False,
        )
        assert done.returncode == 0, done.stderr
        out[example.stem] = done.stdout.strip()
    return out


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda path: path.stem)
def test_the_example_runs_and_prints_its_figures(example, printed):
    assert re.fullmatch(r"\d+ estimates from t = .* s, each of the bit .* s earlier; Q_ac .* dB", printed[example.stem])


def test_fmpy_and_libcosim_give_the_same_estimates(printed):
    """The page says so: libcosim reads the outputs while the step's first sample is held, which the axial FIR
    gives no weight."""
    assert printed["observer_fmpy"] == printed["observer_libcosim"]
