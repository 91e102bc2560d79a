"""With ``torsion = false`` and no side friction the FMU is the axial model of main, bit for bit:
its outputs and final profiles equal those recorded from the build of main before the torsion
model existed (tests/data/axial_reference.npz, made by tests/data/make_axial_reference.py)."""

from __future__ import annotations

import numpy as np
import pytest
from data.make_axial_reference import CASES
from repo_paths import DATA

from fmu_harness import OUTPUTS, open_slave, run, state_profiles, three_section_well
from scenario_helpers import paper_well


@pytest.fixture(scope="module")
def reference():
    return np.load(DATA / "axial_reference.npz")


@pytest.mark.parametrize("case", ["paper_held", "paper_derivatives", "paper_at_rest", "three_sections"])
def test_axial_outputs_are_bit_identical_to_main(fmu_dir, reference, case):
    values, force, derivatives, duration, step = CASES[case]
    assert tuple(reference["outputs"]) == OUTPUTS
    slave = open_slave(fmu_dir, values | {"torsion": False, "side_friction_static": 0.0, "side_friction_kinetic": 0.0})
    rows = run(slave, force, duration, step, derivatives=derivatives)
    well = three_section_well() if case == "three_sections" else paper_well()
    _, v, w = state_profiles(slave, well)
    slave.fmu.freeInstance()
    differing = np.argwhere(rows != reference[case])
    assert differing.size == 0, f"first differing (row, column): {differing[:5].tolist()}"
    assert np.array_equal(np.vstack([v, w]), reference[f"{case}_profiles"])
