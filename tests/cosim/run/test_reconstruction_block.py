"""The Python streaming block from a well and a step, or from a streaming reconstruction made already (the run's,
which also gives the warm-up check and the tracker's noise model)."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.run.blocks.reconstruction import ReconstructionBlock
from estimators.reconstruction.streaming import StreamingReconstructor
from scenario_helpers import paper_well

DT = 1e-3


def test_a_block_of_a_reconstruction_is_the_block_of_its_settings():
    reconstructor = StreamingReconstructor(paper_well(), DT, kernel_cells=50, cutoff="auto", torsion=False)
    given = ReconstructionBlock("b", reconstructor=reconstructor)
    made = ReconstructionBlock("b", paper_well(), DT, cutoff="auto", kernel_cells=50)
    assert given.reconstructor is reconstructor
    assert given.inputs == made.inputs and given.outputs == made.outputs
    assert given.latency == made.latency == reconstructor.latency_
    samples = np.random.default_rng(1).normal([-855e3, 0.01], [5e3, 0.005], (1200, 2))
    for block in (given, made):
        block.initialize(0.0)
    for u in samples:
        outputs = []
        for block in (given, made):
            block.u[:] = list(u)
            block.step(0.0, DT)
            outputs.append(list(block.y))
        np.testing.assert_array_equal(*outputs)
    assert np.isfinite(outputs[0]).all()


@pytest.mark.parametrize(("well", "step", "missing"), [(None, DT, "no well"), ("paper", None, "no step")])
def test_a_block_without_a_well_or_a_step_is_refused(well, step, missing):
    with pytest.raises(ValueError, match=rf"block 'b': {missing}: allowed a well and a step \(s\), or a reconstructor"):
        ReconstructionBlock("b", paper_well() if well else None, step)
