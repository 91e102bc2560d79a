"""Record the axial FMU's outputs for the regression test of ``torsion = false``.

    .venv/bin/python tests/data/make_axial_reference.py

Writes ``axial_reference.npz`` beside this file: the outputs (and the final v, w profiles)
of the axial FMU in the runs of :data:`CASES`. The stored file was recorded from the build
of main at commit d1871e4, the axial model before the torsion model existed, with the FMU's
portable math (fmu_math.h; the start values it lacks, of the torsion, left out); the test
(tests/fmu_models/drillstring/test_torsion_axial_unchanged.py) requires the current FMU, with torsion off and no
friction, to reproduce it bit for bit. Re-run it only to re-record on purpose.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

# the tests' helpers, and the repository before them: tests/ holds folders named like its packages
sys.path[:0] = [str(Path(__file__).resolve().parents[2]), str(Path(__file__).resolve().parents[1])]

from cosim.run.plant import well_parameters  # noqa: E402
from fmu_harness import OUTPUTS, open_slave, run, state_profiles, three_section_well  # noqa: E402

HERE = Path(__file__).resolve().parent
GRANITE = 175e6


def sine(t: float) -> float:
    return -855e3 + 4e3 * math.sin(2 * math.pi * t)


def sine_slope(t: float) -> list[float]:
    return [4e3 * 2 * math.pi * math.cos(2 * math.pi * t)]


def three_section_values() -> dict:
    return well_parameters(three_section_well()) | {
        "cells": 800,
        "rock_intrinsic_energy": GRANITE,
        "bit_omega": 6.0,
        "top_force": -1.02e6,
    }


#: name -> (start values, top force, derivatives, duration s, communication step s).
CASES = {
    "paper_held": ({}, sine, None, 2.0, 2e-3),
    "paper_derivatives": ({}, sine, sine_slope, 2.0, 5e-3),
    "paper_at_rest": ({"start_at_rest": True, "top_force": -855e3}, lambda t: -855e3, None, 2.0, 2e-3),
    "three_sections": (
        three_section_values(),
        lambda t: -1.02e6 + 6e3 * math.sin(2 * math.pi * 1.3 * t),
        None,
        2.0,
        4e-3,
    ),
}


def record(fmu_dir: Path, well_of_case) -> dict[str, np.ndarray]:
    out = {}
    for name, (values, force, derivatives, duration, step) in CASES.items():
        slave = open_slave(fmu_dir, values)
        out[name] = run(slave, force, duration, step, derivatives=derivatives)
        _, v, w = state_profiles(slave, well_of_case(name))
        out[f"{name}_profiles"] = np.vstack([v, w])
        slave.fmu.freeInstance()
    return out


def main() -> None:
    from fmpy import extract

    from cosim.run.plant import default_fmu
    from scenario_helpers import paper_well

    fmu_dir = Path(extract(str(default_fmu())))
    data = record(fmu_dir, lambda name: three_section_well() if name == "three_sections" else paper_well())
    data["outputs"] = np.array(OUTPUTS)
    np.savez(HERE / "axial_reference.npz", **data)
    print(HERE / "axial_reference.npz", {k: v.shape for k, v in data.items()})


if __name__ == "__main__":
    main()
