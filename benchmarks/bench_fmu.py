"""Real-time factor (simulated s / wall s) of the DrillString FMU, default case, 500 cells.

    python benchmarks/bench_fmu.py [--duration 20] [--repeat 5] [--against REVISION]

Prints, for 20 s of the paper's case with a sine top force:
  * one doStep of 20 s (the C core alone): the axial model, the model with torsion and the
    paper's side friction (turning at 5 rad/s, sliding), and the stick_slip scenario's well
    sticking and slipping at 4 rad/s from rest,
  * fmpy's FMU2Slave with a 1 ms communication step (setReal, doStep, getReal each step),
  * fmpy's simulate_fmu with a 1 ms output interval and an input table.
Best of --repeat runs (the machine is shared; the best is the least disturbed). With --against
(a git revision, e.g. main) the same figures of the FMU built from that revision's fmu_models/
(in a temporary directory) are measured in the same run, each run of one beside a run of the
other, and the ratio of the real-time factors printed. simulate_fmu
runs the inputs the table does not give at their start values, as the other figures do; its
notice of each ("Warning: missing input for variable ...", on stdout) is filtered out, any
other message of fmpy goes to stderr, so stdout holds the figures only.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from cosim.run.plant import default_fmu, default_start_values, scenario_start_values
from cosim.scenarios.loader import load_scenario

ROOT = Path(__file__).resolve().parents[1]
STEP = 1e-3
#: fmpy's notice of an input the table leaves at its start value (the known, expected message).
MISSING_INPUT = 'Warning: missing input for variable "'
#: Start values on top of the default FMU's: torsion and the paper's friction, turning at 5 rad/s;
#: the stick-slip scenario at 4 rad/s from rest.
TORSION = {
    name: value
    for name, value in scenario_start_values(
        load_scenario("stick_slip").with_overrides({"top_drive.speed": 5.0, "simulation.cells": 500})
    ).items()
    if name != "top_force"
}
STICK_SLIP = TORSION | {"top_drive_speed": 4.0, "start_at_rest": True}


def top_force(t: float) -> float:
    return -855e3 + 10e3 * math.sin(2 * math.pi * t)


def new_slave(unzipped: str, values: dict | None = None) -> tuple[FMU2Slave, dict[str, int]]:
    md = read_model_description(unzipped)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="DrillString", instanceName="bench")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    variables = {v.name: v for v in md.modelVariables}
    for name, value in (values or {}).items():
        setter = {"Real": slave.setReal, "Integer": slave.setInteger, "Boolean": slave.setBoolean}
        setter[variables[name].type]([variables[name].valueReference], [value])
    slave.exitInitializationMode()
    return slave, {v.name: v.valueReference for v in md.modelVariables}


def one_step(unzipped: str, duration: float, values: dict | None = None, clock=time.perf_counter) -> float:
    """The time of one doStep of `duration` s, by `clock` (wall time unless told)."""
    slave, _ = new_slave(unzipped, values)
    start = clock()
    slave.doStep(0.0, duration)
    elapsed = clock() - start
    slave.terminate()
    slave.freeInstance()
    return elapsed


def fmpy_loop(unzipped: str, duration: float) -> float:
    slave, vr = new_slave(unzipped)
    vr_in = [vr["top_force"]]
    vr_out = [vr[n] for n in ("top_velocity", "top_force_applied", "bit_force", "bit_velocity")]
    n = int(round(duration / STEP))
    forces = [top_force(i * STEP) for i in range(n)]
    start = time.perf_counter()
    for i in range(n):
        slave.setReal(vr_in, [forces[i]])
        slave.doStep(i * STEP, STEP)
        slave.getReal(vr_out)
    elapsed = time.perf_counter() - start
    slave.terminate()
    slave.freeInstance()
    return elapsed


def fmpy_simulate(unzipped: str, duration: float) -> float:
    t = np.arange(0.0, duration + STEP / 2, STEP)
    signal = np.zeros(len(t), dtype=[("time", float), ("top_force", float)])
    signal["time"], signal["top_force"] = t, [top_force(x) for x in t]
    printed = io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stdout(printed):
        simulate_fmu(
            unzipped,
            stop_time=duration,
            output_interval=STEP,
            input=signal,
            output=["top_velocity", "top_force_applied", "bit_force", "bit_velocity"],
        )
    elapsed = time.perf_counter() - start
    for line in printed.getvalue().splitlines():
        if not line.startswith(MISSING_INPUT):
            print(line, file=sys.stderr)
    return elapsed


def revision_fmu(revision: str, workspace: Path) -> str:
    """The default FMU built by the fmu_models/ of git `revision` (its sources and build, with this
    tree's default start values), unzipped in `workspace`."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", revision, "fmu_models"], capture_output=True)
    if archive.returncode != 0:
        sys.exit(f"--against {revision}: git archive failed: {archive.stderr.decode().strip()}")
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(workspace, filter="data")
    build = (
        "import json, sys; from fmu_models.build import build_fmu; print(build_fmu(start_values=json.load(sys.stdin)))"
    )
    built = subprocess.run(
        [sys.executable, "-c", build],
        input=json.dumps(default_start_values()),
        capture_output=True,
        text=True,
        cwd=workspace,
        env={**os.environ, "PYTHONPATH": str(workspace)},
    )
    if built.returncode != 0:
        sys.exit(f"--against {revision}: building its FMU failed:\n{built.stderr}")
    return extract(built.stdout.strip(), unzipdir=str(workspace / "unzipped"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds (default 20)")
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure, best taken (default 5)")
    parser.add_argument(
        "--against", metavar="REVISION", help="also time the FMU of this git revision (e.g. main), run by run"
    )
    args = parser.parse_args()
    unzipped = extract(str(default_fmu()))
    print(f"DrillString FMU, paper's case, 500 cells, {args.duration:g} s simulated, best of {args.repeat}")
    with tempfile.TemporaryDirectory(prefix="bench-fmu-") as workspace:
        other = revision_fmu(args.against, Path(workspace)) if args.against else None
        for label, bench in (
            ("one doStep (C core)", one_step),
            ("  with torsion and side friction", lambda u, d: one_step(u, d, TORSION)),
            ("  stick-slip at 4 rad/s from rest", lambda u, d: one_step(u, d, STICK_SLIP)),
            ("fmpy FMU2Slave loop, 1 ms step", fmpy_loop),
            ("fmpy simulate_fmu, 1 ms output", fmpy_simulate),
        ):
            runs = [
                (bench(unzipped, args.duration), bench(other, args.duration) if other else None)
                for _ in range(args.repeat)
            ]
            best = min(run[0] for run in runs)
            line = f"  {label:34s} {best * 1e3:9.2f} ms wall   real-time factor {args.duration / best:10.0f}"
            if other:
                best_other = min(run[1] for run in runs)
                line += f"   {args.against} {args.duration / best_other:8.0f}   ratio {best_other / best:6.2f}"
            print(line)


if __name__ == "__main__":
    main()
