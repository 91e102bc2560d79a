"""A real ``drillcosim sweep`` stopped by signals: what the interrupt tests check and the benchmark times.

The sweep runs in its own session (so signals can go to its whole process group, as a
terminal's Ctrl-C does) on 2 local workers. Its plan: four short runs (1 to 4 s of
simulated time, a fraction of a second each), then long ones (600 s at 2000 cells:
about a minute each). The signal comes while the pool starts, while its workers import
(a terminal's Ctrl-C reaches them too), or once the short runs are written and the long
ones are in flight.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from scenario_helpers import small_data, write_scenario

ROOT = Path(__file__).resolve().parents[1]
SHORT_RUNS = 4
#: Seconds a stopped sweep may take before it counts as hung: a guard, not a measure (a sweep that waited
#: for its long runs would take a minute).
HANG = 30.0
SWEEP = """base = "base.toml"
method = "grid"
[[parameters]]
name = "simulation.duration"
values = [1.0, 2.0, 3.0, 4.0, 600.0, 600.0, 600.0]
"""
MOMENTS = ("pool starting", "workers importing", "runs in flight")


@dataclass(frozen=True)
class Stopped:
    """What a stopped sweep left: exit code, stderr, seconds from the first signal to the last process gone."""

    returncode: int
    stderr: str
    elapsed: float
    group_gone: bool


def parts(out: Path) -> list[Path]:
    """The sweep's finished runs under ``out``."""
    return sorted((out / "runs").glob("run-*.parquet"))


def group_gone(pgid: int) -> bool:
    """No live process left in the group (a zombie, ended but not yet reaped by init, does not count)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # ended meanwhile
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return False
    return True


def _wait_for(condition, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if proc.poll() is not None:
            raise RuntimeError(f"the sweep ended early: {proc.stderr.read()}")
        if time.monotonic() > deadline:
            raise RuntimeError("the sweep did not get there in time")
        time.sleep(0.01)


def start_sweep(folder: Path) -> subprocess.Popen:
    """``drillcosim sweep`` of the plan above in ``folder`` (its temporary files there too), in its own session."""
    data = small_data(duration=1.0, cells=2000, overrides={"simulation.step": 0.01})
    write_scenario(folder / "base.toml", data)
    (folder / "sweep.toml").write_text(SWEEP)
    # TMPDIR: the workers' temporary folder (their extracted FMUs) goes here, where the test looks for leftovers
    env = {**os.environ, "PYTHONPATH": str(ROOT), "TMPDIR": str(folder)}
    return subprocess.Popen(
        [sys.executable, "-m", "cosim", "sweep", "sweep.toml", "-o", "out", "--workers", "2"],
        cwd=folder,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def stop_sweep(folder: Path, signals: tuple[int, ...], target: str, moment: str) -> Stopped:
    """Start the sweep in ``folder``, wait for ``moment``, send ``signals`` to its "group" or its "driver"."""
    proc = start_sweep(folder)
    out = folder / "out"
    try:
        if moment != "runs in flight":
            _wait_for(lambda: (out / "sweep.json").exists(), proc)
            # a worker needs a few tenths of a second to start Python and import cosim
            time.sleep(0.1 if moment == "workers importing" else 0.0)
        else:
            _wait_for(lambda: len(parts(out)) >= SHORT_RUNS, proc)
            time.sleep(0.5)  # the long runs have started
        if group_gone(proc.pid):
            raise RuntimeError("the driver and its workers are not seen")
        sent = time.monotonic()
        for signum in signals:
            if target == "group":
                os.killpg(proc.pid, signum)
            else:
                proc.send_signal(signum)
            time.sleep(0.05)
        code = proc.wait(timeout=HANG)
        while not group_gone(proc.pid) and time.monotonic() - sent < HANG:
            time.sleep(0.01)
        elapsed = time.monotonic() - sent
        gone = group_gone(proc.pid)
    finally:
        if not group_gone(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    return Stopped(code, proc.stderr.read(), elapsed, gone)
