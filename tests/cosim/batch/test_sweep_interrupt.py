"""Ctrl-C and SIGTERM on a running sweep: exit, no worker or temporary file left behind, finished runs kept.

The sweep and its plan: tests/sweep_signals.py. A stopped sweep waits for nothing but its
own clean-up (its workers are killed, their temporary folder removed): one that waited for
a running task would write the long runs, which the checks of the finished runs catch.
How long the exit takes: ``python benchmarks/bench_sweep_interrupt.py``.
"""

from __future__ import annotations

import signal

import pytest
from sweep_signals import SHORT_RUNS, parts, stop_sweep


@pytest.mark.parametrize(
    ("signals", "target", "moment"),
    [
        ((signal.SIGINT,), "group", "pool starting"),
        ((signal.SIGINT,), "group", "workers importing"),
        ((signal.SIGINT, signal.SIGINT, signal.SIGINT), "group", "runs in flight"),
        ((signal.SIGINT,), "driver", "runs in flight"),
        ((signal.SIGTERM,), "group", "runs in flight"),
    ],
)
def test_stopped_sweep_waits_for_no_running_task_and_keeps_finished_runs(tmp_path, fmu_path, signals, target, moment):
    stopped = stop_sweep(tmp_path, signals, target, moment)
    assert stopped.group_gone, "worker processes outlived the sweep"
    stderr = stopped.stderr
    assert stopped.returncode == (143 if signals[0] == signal.SIGTERM else 130), stderr
    assert stderr == ("" if signals[0] == signal.SIGTERM else "drillcosim: interrupted\n"), stderr
    out = tmp_path / "out"
    finished = parts(out)
    expected = {"pool starting": [0], "workers importing": range(SHORT_RUNS + 1), "runs in flight": [SHORT_RUNS]}
    assert len(finished) in expected[moment]
    assert not list((out / "runs").glob("*.tmp")) and not (out / "results.parquet").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["base.toml", "out", "sweep.toml"]
