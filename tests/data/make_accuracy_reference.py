"""Record the independent solver's outputs on the accuracy case, which the normal suite reads instead of
solving them again.

    .venv/bin/python tests/data/make_accuracy_reference.py

Writes ``accuracy_reference.npz`` beside this file: the outputs of ``reference_run(h, friction)``
(tests/accuracy_case.py: tests/reference_solver.py on the SHORT case, from its grid's steady state) on the
grids of :data:`STORED`, the ones the normal suite's comparisons and the reference's own convergence test
take (about 27 s of the solver on one core). ``accuracy_reference`` in tests/accuracy_case.py reads them.
The test that guards them (tests/fmu_models/drillstring/test_accuracy_reference.py) solves the coarsest grid
of each again in the normal suite, every grid in the slow one, and requires each output within 1e-9 of its
standard deviation of the stored one: a change of the case or of the solver fails it until this is re-run.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

# the tests' helpers, and the repository before them: tests/ holds folders named like its packages
sys.path[:0] = [str(Path(__file__).resolve().parents[2]), str(Path(__file__).resolve().parents[1])]

from accuracy_case import STORED, reference_key, reference_run  # noqa: E402
from reference_solver import OUTPUTS  # noqa: E402

HERE = Path(__file__).resolve().parent


def main() -> None:
    data = {}
    for h, friction in STORED:
        rows = reference_run(h, friction)
        data |= {reference_key(h, friction, name): rows[name] for name in OUTPUTS}
        print(f"h = {h} m, friction {friction}: {len(rows['t'])} samples", flush=True)
    np.savez_compressed(HERE / "accuracy_reference.npz", **data)
    print(HERE / "accuracy_reference.npz")


if __name__ == "__main__":
    main()
