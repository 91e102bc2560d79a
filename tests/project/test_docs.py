"""The documentation a user's clone carries: the README's Python example runs, every scenario key and
summary figure is documented, and nothing points outside the repository."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
from repo_paths import ROOT

from cosim.scenarios.estimators import SCHEMA as ESTIMATORS
from cosim.scenarios.loader import CHANGE, INPUT_KINDS, SCHEMA, SECTION

DOCS = ROOT / "docs"


def python_blocks(markdown: str) -> list[str]:
    """The fenced ``python`` blocks under headings whose title says Python."""
    blocks, heading, block = [], "", None
    for line in markdown.splitlines():
        if block is not None:
            if line.startswith("```"):
                blocks.append("\n".join(block))
                block = None
            else:
                block.append(line)
        elif line.startswith("```python") and "python" in heading.lower():
            block = []
        elif line.startswith("#"):
            heading = line
    return blocks


def test_readme_python_example_runs(tmp_path):
    blocks = python_blocks((ROOT / "README.md").read_text())
    assert blocks, "the README has no Python example under a Python heading"
    for code in blocks:
        done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr


def test_every_scenario_key_is_in_the_scenario_docs():
    text = (DOCS / "scenarios.md").read_text()
    keys = {k for table in SCHEMA.values() for k in table} | set(SECTION) | set(CHANGE)
    keys |= set(INPUT_KINDS) | {k for kind in INPUT_KINDS.values() for k in kind}
    keys |= {k for table in ESTIMATORS.values() for k in table}
    missing = sorted(k for k in keys if not re.search(rf"`[^`]*\b{re.escape(k)}\b[^`]*`", text))
    assert not missing, f"docs/scenarios.md does not document {missing}"
    for name in (*SCHEMA, *(f"estimators.{e}" for e in ESTIMATORS)):
        if SCHEMA.get(name) != {}:
            assert f"[{name}]" in text or f"[[{name}" in text, name


def test_the_scenario_docs_state_the_variable_tables_limits():
    from fmu_models.drillstring.variables import MAX_SECTIONS, MAX_SURVEY_POINTS

    text = (DOCS / "scenarios.md").read_text()
    assert f"(1 to {MAX_SECTIONS} sections)" in text and f"1 to {MAX_SURVEY_POINTS} points" in text


def test_every_main_job_figure_is_in_the_outputs_docs(fmu_path):
    from cosim.run.simulation import simulate
    from cosim.scenarios.loader import parse_scenario
    from scenario_helpers import small_data

    data = small_data(
        duration=6.0,
        overrides={
            "rock.changes": [{"time": 2.0, "name": "granite"}],
            "estimators": {
                "streaming": {"kernel_cells": 100},
                "tracker": {"window": 1.0},
                "record": {"kernel_cells": 100},
                "swd": {"window": 3.9},
            },
        },
    )
    figures = simulate(parse_scenario(data), fmu_path).summary()
    text = (DOCS / "outputs.md").read_text()
    missing = [k for k in figures if f"`{k}`" not in text]
    assert not missing, f"docs/outputs.md does not document {missing}"


@pytest.mark.parametrize("pattern", [r"\.\./shared", r"DESIGN\.md", r"STYLE\.md"])
def test_nothing_points_outside_the_repository(pattern):
    files = [
        ROOT / "README.md",
        *DOCS.glob("*.md"),
        *ROOT.glob("cosim/**/*.py"),
        *ROOT.glob("estimators/**/*.py"),
        *ROOT.glob("fmu_models/**/*.py"),
        *ROOT.glob("fmu_models/**/*.[ch]"),
        *ROOT.glob("cosim/**/*.toml"),
    ]
    hits = [
        f"{p.relative_to(ROOT)}:{n}"
        for p in files
        for n, line in enumerate(p.read_text().splitlines(), 1)
        if re.search(pattern, line)
    ]
    assert not hits, hits
