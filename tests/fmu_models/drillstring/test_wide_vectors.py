"""The FMU's vector paths change no bit. Its binary runs the hot loops compiled for AVX-512 or AVX2
(function multi-versioning) and, on a CPU with AVX-512, the interpolations between the axial and the
torsional grid by windows of consecutive nodes and permutations; a build of the same sources with
DS_BASELINE_ONLY (its unit compiled once and linked with each case's variant data, as the shipped build's)
runs the baseline loops node by node. With torsion and side friction, sliding and
sticking, both give the same outputs to the last bit after a run long enough for any difference of
round-off to grow. The contacts and the interpolations between the grids run over each section's nodes
that can touch the wall only: an S-shaped well (vertical, built up, dropped back to vertical above the
collars) puts both ends of that range inside the drill pipe's blocks of nodes and leaves the collars none.
The contacts of the cells the survey points cut run in vectors of their lanes too: a well surveyed at many
points fills more than one vector of them on each grid."""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from repo_paths import TESTS

from cosim.run.plant import scenario_start_values
from cosim.scenarios.loader import load_scenario
from fmu_models.build import CFLAGS, build_fmu, fmi_headers_dir, link_variant
from fmu_models.drillstring.spec import SPEC as DRILLSTRING

OUTPUTS = (
    "top_velocity",
    "bit_force",
    "bit_velocity",
    "top_torque",
    "top_angular_velocity",
    "bit_torque",
    "bit_angular_velocity",
    "string_kinetic_energy",
    "side_friction_dissipation",
)
STEPS, STEP = 6000, 1e-3  # 6 s: the sliding case settles, the case from rest sticks and slips
#: The stick-slip scenario on 200 cells: turning at 5 rad/s (every node sliding), and from rest at 4 rad/s.
#: The S-shaped well: vertical to 600 m, 30 degrees from 900 to 1100 m, vertical again from 1400 m.
S_WELL = {"survey.md": [0.0, 600.0, 900.0, 1100.0, 1400.0, 2000.0], "survey.inclination_deg": [0, 0, 30, 30, 0, 0]}
#: A well surveyed every 200 m and on both sides of the junction (1750 m), inside its two half cells: more cut cells'
#: contacts than one vector's lanes on either grid (10 axial and 23 torsional interior nodes in the cut cells' lists
#: at 200 cells), the junction's in its body's, and torsional nodes beside it that keep velocity_at (friction.c).
SURVEYED_WELL = {
    "survey.md": [0.0, 300.0, 500.0, 700.0, 900.0, 1100.0, 1300.0, 1500.0, 1747.0, 1754.0, 2000.0],
    "survey.inclination_deg": [0, 5, 10, 20, 30, 30, 40, 45, 50, 55, 60],
}
#: The build of the baseline loops alone.
BASELINE_FLAGS = [*CFLAGS, "-DDS_BASELINE_ONLY"]
CASES = {
    "sliding": {"top_drive.speed": 5.0},
    "from rest": {"top_drive.speed": 4.0, "simulation.start_at_rest": True},
    "S-shaped well, from rest": {"top_drive.speed": 4.0, "simulation.start_at_rest": True, **S_WELL},
    "surveyed every 200 m and at the junction": {"top_drive.speed": 4.0, **SURVEYED_WELL},
}


def cc(*args: str) -> None:
    result = subprocess.run(["cc", *args], capture_output=True, text=True)
    assert result.returncode == 0, f"cc {' '.join(args)}:\n{result.stdout}{result.stderr}"


@pytest.fixture(scope="module")
def host(tmp_path_factory) -> Path:
    binary = tmp_path_factory.mktemp("host") / "fmu_host"
    cc("-std=c99", "-O2", f"-I{fmi_headers_dir()}", str(TESTS / "fmu_host.c"), "-o", str(binary), "-ldl")
    return binary


def outputs_after_run(host: Path, fmu: Path, library: Path) -> np.ndarray:
    md = read_model_description(str(fmu))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    result = subprocess.run(
        [str(host), str(library), md.guid, "-", str(STEPS), repr(STEP), *[str(vrs[name]) for name in OUTPUTS]],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    return np.array([float(line) for line in result.stdout.split()])


@pytest.mark.parametrize("case", CASES)
def test_vector_paths_give_the_baseline_outputs_bit_for_bit(tmp_path, host, case):
    overrides = {"simulation.cells": 200, **CASES[case]}
    fmu = build_fmu(start_values=scenario_start_values(load_scenario("stick_slip").with_overrides(overrides)))
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(tmp_path / "fmu")
    # the baseline's unit compiled once for every case (the cases differ in their variant data only)
    baseline = link_variant(tmp_path / "fmu" / "sources", 2, DRILLSTRING, BASELINE_FLAGS, tmp_path / "baseline.so")
    shipped = outputs_after_run(host, fmu, tmp_path / "fmu" / "binaries" / "linux64" / "DrillString.so")
    assert np.all(np.isfinite(shipped)) and shipped[OUTPUTS.index("side_friction_dissipation")] > 0
    np.testing.assert_array_equal(shipped, outputs_after_run(host, fmu, baseline))
