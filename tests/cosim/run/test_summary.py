"""The summary figures as pure functions (cosim.run.summary), on hand-made arrays."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.run.simulation import simulate
from cosim.run.summary import (
    formation_changes,
    largest,
    lift_off_index,
    lift_off_warning,
    reconstruction_figures,
    run_figures,
    severity_samples,
)
from cosim.scenarios.loader import parse_scenario
from estimators.metrics import quality, quality_ac, stick_slip_severity
from estimators.reconstruction import BitEstimate
from scenario_helpers import small_data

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


CONSTANT = {"input": {"kind": "constant", "value": -855e3}}
TWISTING = {"torsion": {"enabled": True}, "top_drive": {"speed": 10.0}}


@pytest.mark.parametrize(
    "overrides",
    [
        {},
        {"top": {"boundary": "velocity", "velocity": 0.02}},
        TWISTING,
        {**TWISTING, "bit.law": "regenerative"},
        {"simulation.start_at_rest": True},
    ],
    ids=["axial", "velocity top", "torsion at 10 rad/s", "regenerative", "at rest"],
)
def test_the_steady_velocity_is_the_runs_own_steady_state(overrides):
    """A run under constant inputs stays in the steady state it starts in: steady_velocity is its bit velocity
    throughout, for the axial model as the paper's formula gives it (an independent second method), at the hook
    speed of a velocity top, at the top drive's speed with torsion (the formula's bit.omega is 5 rad/s) and by the
    regenerative law; none for a run that starts at rest."""
    result = simulate(parse_scenario(small_data(1.0, 100, {**CONSTANT, **overrides})))
    steady = run_figures(result)["steady_velocity"][0]
    if overrides.get("simulation.start_at_rest"):
        assert steady is None
        return
    np.testing.assert_allclose(result.signals["bit_velocity"], steady, rtol=1e-6)
    if not overrides:
        well = result.scenario.well
        assert steady == pytest.approx(well.steady_velocity(-855e3, result.scenario.intrinsic_energy), rel=1e-9)
    if "top" in overrides:
        assert steady == pytest.approx(0.02, rel=1e-9)
