"""Ctrl-C and SIGTERM on a running sweep: prompt exit, no worker or temporary file left behind, finished runs kept.

A real ``drillcosim sweep`` in its own session (so signals can go to its whole
process group, as a terminal's Ctrl-C does) on 2 local workers. The plan: four short
runs (1 to 4 s of simulated time, a fraction of a second each), then long ones (600 s
at 2000 cells: about a minute each, 10^8 cell updates per second). The signal comes
while the pool starts, while its workers import (a terminal's Ctrl-C reaches them
too), or once the short runs are written and the long ones are in flight. The bound: a
stopped sweep waits for nothing but its own clean-up (its workers are killed, their
temporary folder removed); a sweep that waited for a running task would take tens of
seconds, far beyond it.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from scenario_helpers import small_data, write_scenario

ROOT = Path(__file__).resolve().parents[1]
#: Seconds from the signal to the exit of the driver and all its workers (module docstring).
BOUND = 5.0
SHORT_RUNS = 4
SWEEP = """base = "base.toml"
method = "grid"
[[parameters]]
name = "simulation.duration"
values = [1.0, 2.0, 3.0, 4.0, 600.0, 600.0, 600.0]
"""


def _parts(out: Path) -> list[Path]:
    return sorted((out / "runs").glob("run-*.parquet"))


def _wait_for(condition, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert proc.poll() is None, f"the sweep ended early: {proc.stderr.read()}"
        assert time.monotonic() < deadline, "the sweep did not get there in time"
        time.sleep(0.01)


def _group_gone(pgid: int) -> bool:
    """No live process left in the group (a zombie, ended but not yet reaped by init, does not count)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # ended meanwhile
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return False
    return True


@pytest.mark.parametrize(("signals", "target", "moment"), [
    ((signal.SIGINT,), "group", "pool starting"),
    ((signal.SIGINT,), "group", "workers importing"),
    ((signal.SIGINT, signal.SIGINT, signal.SIGINT), "group", "runs in flight"),
    ((signal.SIGINT,), "driver", "runs in flight"),
    ((signal.SIGTERM,), "group", "runs in flight"),
])
def test_interrupted_sweep_exits_promptly_and_keeps_finished_runs(tmp_path, fmu_path, signals, target, moment):
    data = small_data(duration=1.0, cells=2000, overrides={"simulation.step": 0.01})
    write_scenario(tmp_path / "base.toml", data)
    (tmp_path / "sweep.toml").write_text(SWEEP)
    out = tmp_path / "out"
    # TMPDIR: the workers' temporary folder (their extracted FMUs) goes here, where the test looks for leftovers
    env = {**os.environ, "PYTHONPATH": str(ROOT), "TMPDIR": str(tmp_path)}
    proc = subprocess.Popen([sys.executable, "-m", "cosim", "sweep", "sweep.toml", "-o", str(out), "--workers", "2"],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        if moment != "runs in flight":
            _wait_for(lambda: (out / "sweep.json").exists(), proc)
            # a worker needs a few tenths of a second to start Python and import cosim
            time.sleep(0.1 if moment == "workers importing" else 0.0)
        else:
            _wait_for(lambda: len(_parts(out)) >= SHORT_RUNS, proc)
            time.sleep(0.5)  # the long runs have started
        assert not _group_gone(proc.pid)  # the driver and its workers are seen
        sent = time.monotonic()
        for signum in signals:
            if target == "group":
                os.killpg(proc.pid, signum)
            else:
                proc.send_signal(signum)
            time.sleep(0.05)
        code = proc.wait(timeout=BOUND)
        while not _group_gone(proc.pid) and time.monotonic() - sent < BOUND:
            time.sleep(0.01)
        elapsed = time.monotonic() - sent
        print(f"\n{target} {'+'.join(signal.Signals(s).name for s in signals)} while {moment}: "
              f"exit {code} after {elapsed:.2f} s")
        assert _group_gone(proc.pid), "worker processes outlived the sweep"
    finally:
        if not _group_gone(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    stderr = proc.stderr.read()
    assert code == (143 if signals[0] == signal.SIGTERM else 130), stderr
    assert stderr == ("" if signals[0] == signal.SIGTERM else "drillcosim: interrupted\n"), stderr
    assert elapsed < BOUND
    finished = _parts(out)
    expected = {"pool starting": [0], "workers importing": range(SHORT_RUNS + 1), "runs in flight": [SHORT_RUNS]}
    assert len(finished) in expected[moment]
    assert not list((out / "runs").glob("*.tmp")) and not (out / "results.parquet").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["base.toml", "out", "sweep.toml"]
