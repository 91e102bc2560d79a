"""docs/observer.md's examples of the observer in another tool: the files under docs/examples/ run (each in a
fresh directory, as a user runs them), and the page shows each of them verbatim as a Python code block."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest
from figures import report
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from repo_paths import ROOT

from cosim.io.signals import BIT_AXIAL, BIT_TORSION, TOP_AXIAL, TOP_TORSION
from cosim.run.observer import observer_fmu, observer_reconstructor
from cosim.scenarios.loader import load_scenario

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


@pytest.mark.parametrize("torsion", [False, True])
def test_outputs_read_after_the_step_as_libcosim_reads_them(torsion, tmp_path):
    """The page's figures: read after each doStep while the step's first sample is held (libcosim's order), the
    estimates of t_(k+1) are the Python block's after sample k + 1 to round-off without torsion (the axial FIR
    gives the newest sample no weight), within 1e-7 of their scale with torsion."""
    scenario = load_scenario().with_overrides({"torsion.enabled": torsion})
    top, bit = ((*TOP_AXIAL, *TOP_TORSION), (*BIT_AXIAL, *BIT_TORSION)) if torsion else (TOP_AXIAL, BIT_AXIAL)
    dt, n = scenario.step, 3000
    t = dt * np.arange(n)
    level, swing = np.array([-855e3, 0.01, 8e3, 5.0]), np.array([3e4, 0.02, 2e3, 1.5])
    samples = (level + swing * np.sin(2 * np.pi * np.outer(t, [1.7, 2.3, 0.9, 3.1])))[:, : len(top)]
    fmu = str(observer_fmu(scenario))
    description = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in description.modelVariables}
    slave = FMU2Slave(
        guid=description.guid, unzipDirectory=extract(fmu, str(tmp_path)), modelIdentifier="Observer", instanceName="o"
    )
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    read = []
    for k in range(n - 1):
        slave.setReal([vr[name] for name in top], list(samples[k]))
        slave.doStep(t[k], dt)
        read.append(slave.getReal([vr[name] for name in bit]))
    slave.terminate()
    slave.freeInstance()
    reconstructor = observer_reconstructor(scenario)
    python = np.array([reconstructor.update(*row) for row in samples])[1:]
    valid = np.isfinite(python[:, 0])
    difference = np.max(np.abs(np.array(read)[valid] - python[valid]), axis=0) / np.max(np.abs(python[valid]), axis=0)
    report(f"libcosim's order, torsion {torsion}: max |difference| / scale per bit signal", list(difference))
    assert np.all(difference[:2] < 1e-13)
    assert np.all(difference < 1e-7)
