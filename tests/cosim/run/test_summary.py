"""The summary figures as pure functions (cosim.run.summary), on hand-made arrays."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.run.summary import (
    formation_changes,
    largest,
    lift_off_index,
    lift_off_warning,
    reconstruction_figures,
    severity_samples,
)
from estimators.metrics import quality, quality_ac, stick_slip_severity
from estimators.reconstruction import BitEstimate

T = np.linspace(0.0, 1.0, 101)


def test_formation_changes_inside_the_record_with_the_next_change_as_end():
    assert formation_changes(T, []) == []
    assert formation_changes(T, [0.0, 0.5, 0.8, 2.0]) == [(49, 0.5, 0.8), (79, 0.8, np.inf)]


def test_lift_off_is_the_first_sample_pulling_on_the_rock():
    velocity = np.full(T.size, 0.01)
    weight = np.full(T.size, 1e5)
    weight[40:] = -1.0
    velocity[60] = -0.002
    signals = {"t": T, "bit_velocity": velocity, "weight_on_bit": weight}
    assert lift_off_index(signals) == 40
    assert lift_off_warning(signals).startswith(
        "warning: the bit pulls on the rock from t = 0.4 s (bit velocity "
        "down to -2.0 mm/s, weight on bit down to -0.0 kN)"
    )
    assert lift_off_index({**signals, "bit_on_bottom": np.ones(T.size)}) is None  # torsion: the FMU lifts off
    assert lift_off_warning({**signals, "weight_on_bit": np.full(T.size, 1e5), "bit_velocity": np.ones(T.size)}) is None


def test_reconstruction_figures_score_each_estimated_signal_on_the_valid_samples():
    rng = np.random.default_rng(1)
    force, velocity, omega = 1e5 + np.sin(9 * T), 0.01 + 1e-3 * np.cos(7 * T), 10 + np.sin(5 * T)
    valid = T < 0.7
    estimate = BitEstimate(
        T,
        force + rng.normal(0, 0.1, T.size),
        velocity + rng.normal(0, 1e-4, T.size),
        bit_torque=np.ones(T.size),
        bit_angular_velocity=omega,
        valid=valid,
    )
    figures = reconstruction_figures(estimate, 10, T, [force, velocity], true_angular_velocity=2 * omega)
    assert figures["bit_force_q"] == (quality(force[valid], estimate.bit_force[valid]), "dB")
    assert figures["bit_velocity_q_ac"] == (quality_ac(velocity[valid], estimate.bit_velocity[valid]), "dB")
    assert "bit_torque_q" not in figures  # no true torque given
    assert figures["valid_fraction"] == (70 / 101, "")
    assert figures["stick_slip_severity"][0] == np.nanmax(stick_slip_severity(omega, 10))
    assert figures["stick_slip_severity_valid"][0] == np.nanmax(stick_slip_severity(omega[:70], 10))
    assert figures["stick_slip_severity_true"][0] == pytest.approx(figures["stick_slip_severity"][0])


def test_largest_and_the_severity_window():
    assert largest(np.array([np.nan, 2.0, 1.0])) == 2.0 and largest(np.full(3, np.nan)) is None
    assert severity_samples(1e-3, 2.0) == 2000 and severity_samples(1.0, 0.1) == 1
