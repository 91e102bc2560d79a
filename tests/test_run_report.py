"""What a run reports and writes: the terminal lines say when an estimate does not exist and why."""

from __future__ import annotations

import json

from cli_harness import in_process

from cosim.testing import small_data, write_scenario


def test_a_run_shorter_than_the_tracker_window_says_so(tmp_path):
    estimators = {"streaming": {"kernel_cells": 100}, "tracker": {"window": 4.0}}
    scenario = write_scenario(tmp_path / "s.toml", small_data(duration=1.0, overrides={"estimators": estimators}))
    code, out, err = in_process("run", str(scenario), "-o", str(tmp_path / "run"))
    assert code == 0, err
    line = next(x for x in out.splitlines() if x.startswith("tracker eps"))
    assert "nan" not in line
    assert "never got half full" in line and "needs 2 s of its [estimators.tracker] window = 4 s" in line
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["intrinsic_energy_estimate"]["value"] is None
