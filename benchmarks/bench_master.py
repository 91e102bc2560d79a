"""Master overhead: cosim's Master against a bare fmpy setReal/doStep/getReal loop.

Both drive the DrillString FMU over the same sine top force and read the same
eight outputs at every communication step; the bare loop keeps them in a list,
the master in its Recorder. The master runs with held inputs (as the bare loop) and
with its default, the sources' first derivatives passed to the FMU (one more FMI
call a step). Prints seconds per step and the ratio (target <= 2).

    python benchmarks/bench_master.py [--duration 20] [--cells 500] [--repeat 3]
"""

from __future__ import annotations

import argparse
import math
import time

from fmpy.fmi2 import FMU2Slave

from cosim.engine.fmu_block import fmu_image
from cosim.run.plant import default_fmu, fmu_start_values
from cosim.run.simulation import FMU_OUTPUTS, build_master
from cosim.scenarios.loader import load_scenario


def bare_loop(image, start: dict, mean: float, amplitude: float, frequency: float, h: float, n: int) -> float:
    """Seconds for initialization and n steps of the plain fmpy loop (instantiation excluded)."""
    md, variables = image.model_description, image.variables
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=image.unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="bare",
    )
    slave.instantiate()
    began = time.perf_counter()
    slave.setupExperiment(startTime=0.0)
    for name, value in start.items():
        v = variables[name]
        {"Real": slave.setReal, "Integer": slave.setInteger, "Boolean": slave.setBoolean}[v.type](
            [v.valueReference], [value]
        )
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    vr_in = [variables["top_force"].valueReference]
    vr_out = [variables[o].valueReference for o in FMU_OUTPUTS.values()]
    rows = [slave.getReal(vr_out)]
    w = 2.0 * math.pi * frequency
    for k in range(n):
        t = k * h
        slave.setReal(vr_in, [mean + amplitude * math.sin(w * t)])
        slave.doStep(t, h)
        rows.append(slave.getReal(vr_out))
    elapsed = time.perf_counter() - began
    slave.terminate()
    slave.freeInstance()
    return elapsed


def master_loop(scenario, image, input_derivatives: int | None) -> float:
    """Seconds for Master.run (initialization, steps, finalization; the instance is reused)."""
    master, _, _ = build_master(scenario, image, input_derivatives=input_derivatives)
    began = time.perf_counter()
    master.run(scenario.duration, progress=False)
    return time.perf_counter() - began


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=20.0, help="s")
    ap.add_argument("--cells", type=int, default=500)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    scenario = load_scenario().with_overrides(
        {"simulation.duration": args.duration, "simulation.cells": args.cells, "estimators": {}}
    )  # the plant and its recorder only
    image = fmu_image(default_fmu())
    p = scenario.data["input"]
    start = fmu_start_values(
        scenario.well, cells=scenario.cells, top_force=p["mean"], intrinsic_energy=scenario.intrinsic_energy
    )
    n = round(scenario.duration / scenario.step)
    bare = min(
        bare_loop(image, start, p["mean"], p["amplitude"], p["frequency"], scenario.step, n) for _ in range(args.repeat)
    )
    held = min(master_loop(scenario, image, 0) for _ in range(args.repeat))
    cosim = min(master_loop(scenario, image, None) for _ in range(args.repeat))
    print(
        f"steps per run                   : {n} ({scenario.duration:g} s at {scenario.step:g} s, "
        f"{scenario.cells} cells)"
    )
    print(f"bare fmpy loop                  : {1e6 * bare / n:8.2f} us/step")
    print(f"cosim Master, held inputs       : {1e6 * held / n:8.2f} us/step")
    print(f"cosim Master, input derivatives : {1e6 * cosim / n:8.2f} us/step (the default)")
    print(f"ratio master / bare             : {cosim / bare:8.2f} (target <= 2)")


if __name__ == "__main__":
    main()
