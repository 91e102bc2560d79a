"""The network's training sweep with a well uncertainty (the user's protocol of ``study mismatch``), and the sweep's
``derived`` values it rests on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.batch.executor import Executor
from cosim.batch.network_training import UNCERTAIN, UNCERTAIN_SECTION, training_set, training_sweep, uncertain_values
from cosim.batch.sweep import Parameter, Sweep, sweep_record
from cosim.run.plant import default_fmu
from cosim.scenarios.schema import SchemaError
from scenario_helpers import small_scenario

SCENARIO = small_scenario(duration=8.0, cells=200)


def _hanging(well) -> float:
    return float(well.gravity_load(well.length)[0]) + well.bha_weight()


def test_each_run_draws_the_whole_well_and_drills_as_the_scenario():
    d = 0.1
    sweep = training_sweep(SCENARIO, 60, seed=2, well_uncertainty=d)
    nominal = uncertain_values(SCENARIO.well)
    sections = len(SCENARIO.well.sections)
    assert len(nominal) == len(UNCERTAIN) + sections * len(UNCERTAIN_SECTION) + 2  # two inclined survey points
    mean = SCENARIO.data["input"]["mean"]
    for row in sweep.plan():
        for path, value in nominal.items():
            assert (1 - d) * value <= row[path] <= (1 + d) * value, path
        run = sweep.base.with_overrides(row)
        # the driller's rule: the mean load on the bit, w0 + W_g(L) + W_bha, is the scenario's
        assert run.data["input"]["mean"] + _hanging(run.well) == pytest.approx(
            mean + _hanging(SCENARIO.well), rel=1e-12
        )
        assert run.well.survey.md[-1] == pytest.approx(run.well.length)
        assert math.degrees(run.well.survey.inclination_at(1700.0)) == pytest.approx(
            row["survey.inclination_deg.3"]
            + (row["survey.inclination_deg.4"] - row["survey.inclination_deg.3"]) * 100.0 / 400.0
        )
        eps = row["rock.intrinsic_energy"]
        assert run.well.steady_velocity(run.data["input"]["mean"], eps) > 0.0


def test_the_uncertainty_is_part_of_the_fingerprint():
    plain = sweep_record(training_sweep(SCENARIO, 20, seed=2), default_fmu())
    uncertain = sweep_record(training_sweep(SCENARIO, 20, seed=2, well_uncertainty=0.1), default_fmu())
    assert plain["fingerprint"] != uncertain["fingerprint"] and uncertain["derived"]
    without = training_sweep(SCENARIO, 20, seed=2, well_uncertainty=0.0)
    assert training_sweep(SCENARIO, 20, seed=2).plan() == without.plan() and not without.derived
    with pytest.raises(ValueError, match="well_uncertainty = 1.5"):
        training_sweep(SCENARIO, 20, well_uncertainty=1.5)


def test_a_short_sweep_of_drawn_wells_runs_and_drills(tmp_path, fmu_path):
    data = training_set(SCENARIO, 8, tmp_path / "train", seed=1, executor=Executor(1), well_uncertainty=0.2)
    assert data.runs == 8 and data.failed == 0 and data.lifting_off == 0
    assert np.isfinite(data.features).all()


def test_a_derived_function_must_exist():
    with pytest.raises(SchemaError, match="derived = 'cosim.nowhere:f': no such function"):
        Sweep(SCENARIO, [Parameter("bit.zeta", values=(0.5, 0.6))], derived="cosim.nowhere:f")
