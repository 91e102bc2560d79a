"""A training sweep's base runs only what its runs need: one rock (the label's), no online estimator."""

from __future__ import annotations

from cosim.batch.network_training import training_base, training_sweep
from cosim.scenarios.loader import load_scenario, paper_case


def test_the_training_runs_of_the_default_drill_one_rock_and_run_no_estimator():
    default = load_scenario()
    assert default.rock_changes and default.estimators.any  # what the base leaves out
    base = training_sweep(default, 20).base
    assert not base.rock_changes and not base.estimators.any
    assert base.well.sections == default.well.sections and (base.sensors, base.duration) == (default.sensors, 60.0)
    notes = training_base(default)[1]
    assert len(notes) == 2 and notes[0].startswith("[[rock.changes]] (1, the first at 20.0 s)")
    assert notes[1].startswith("[estimators]")


def test_a_base_without_changes_or_estimators_is_the_scenario_itself():
    base, notes = training_base(paper_case())
    assert notes == () and base.data == paper_case().data
