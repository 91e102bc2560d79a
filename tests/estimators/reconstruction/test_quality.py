"""Q and Q_ac of a reconstruction on its valid window."""

from __future__ import annotations

import numpy as np
import pytest

from estimators.metrics import quality, quality_ac
from estimators.reconstruction import BitEstimate
from estimators.reconstruction.quality import QUALITY_FIGURES, reconstruction_quality


def test_truth_is_taken_on_the_estimate_window():
    t = np.arange(100) * 1e-3
    force, velocity = -4e4 + np.sin(t * 50), 0.02 + 0.01 * np.cos(t * 30)
    window = slice(10, 90)
    estimate = BitEstimate(t[window], force[window] + 0.1, velocity[window] * 1.01)
    q = reconstruction_quality(estimate, t, force, velocity)
    assert tuple(q) == QUALITY_FIGURES
    assert q["q_force"] == pytest.approx(quality(force[window], force[window] + 0.1))
    assert q["q_ac_velocity"] == pytest.approx(quality_ac(velocity[window], velocity[window] * 1.01))


def test_estimate_off_the_truth_grid_is_an_error():
    t = np.arange(100) * 1e-3
    estimate = BitEstimate(t[10:20] + 1e-4, np.zeros(10), np.zeros(10))
    with pytest.raises(ValueError, match="not a contiguous part"):
        reconstruction_quality(estimate, t, np.ones(100), np.ones(100))
