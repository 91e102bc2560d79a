"""The stored reference runs of the accuracy case (tests/data/accuracy_reference.npz, made by
tests/data/make_accuracy_reference.py) are the independent solver's: solved again here, the coarsest grid
of each (with and without friction) in the normal suite and every stored grid in the slow one, each output
within 1e-9 of its standard deviation of the stored one (the same solver and case give the same numbers to
round-off; a change of either fails here until the file is made again)."""

from __future__ import annotations

import numpy as np
import pytest
from accuracy_case import STORED, accuracy_reference, reference_run
from reference_solver import OUTPUTS

#: The stored runs solved again in the normal suite: the coarsest grid with and without friction.
COARSEST = tuple((max(h for h, f in STORED if f == friction), friction) for friction in (True, False))


@pytest.mark.parametrize(
    "h, friction",
    [pytest.param(h, f, marks=() if (h, f) in COARSEST else pytest.mark.slow, id=f"{h:g} m-{f}") for h, f in STORED],
)
def test_a_stored_reference_run_is_the_solvers(h, friction):
    stored, solved = accuracy_reference(h, friction), reference_run(h, friction)
    assert np.array_equal(stored["t"], solved["t"])
    for name in OUTPUTS:
        assert np.max(np.abs(stored[name] - solved[name])) <= 1e-9 * np.std(solved[name]), name
