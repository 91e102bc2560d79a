"""Real-time factor (simulated s / wall s) of the Observer FMU at 1 kHz input, the paper's well with torsion.

    python benchmarks/bench_observer.py [--duration 10] [--repeat 5]

The observer of the default scenario with torsion on (four channels, FIR window 1285 samples, the
causal low-pass on). Prints, best of --repeat runs (the machine is shared):
  * the C core: per sample, the commit (low-pass, ring buffer: from one doStep over --duration s) plus
    one evaluation of the estimates (the FIR dot product: a getReal after each setReal, less the time of
    a getReal of a parameter, which is the call's overhead), and the real-time factor they give;
  * fmpy's FMU2Slave with a 1 ms communication step (setReal, getReal, doStep each sample): what a Python
    master sees, the call overhead included.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from cosim.run.observer import observer_fmu
from cosim.scenarios.loader import load_scenario

TOP = ("top_force", "top_velocity", "top_torque", "top_angular_velocity")
BIT = ("bit_force", "bit_velocity", "bit_torque", "bit_angular_velocity")


def _slave(directory: str):
    md = read_model_description(directory)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=directory, modelIdentifier="Observer", instanceName="bench")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    return slave, {v.name: v.valueReference for v in md.modelVariables}


def _best(repeat: int, run) -> float:
    return min(run() for _ in range(repeat))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    scenario = load_scenario().with_overrides({"torsion.enabled": True})
    dt = scenario.step
    directory = extract(str(observer_fmu(scenario)))
    samples = int(round(args.duration / dt))
    top = [1.2e5, 0.01, 8.0e3, 5.0]

    def commit() -> float:
        slave, vr = _slave(directory)
        slave.setReal([vr[n] for n in TOP], top)
        start = time.perf_counter()
        slave.doStep(0.0, samples * dt)
        wall = time.perf_counter() - start
        slave.freeInstance()
        return wall / samples

    def evaluate(names: tuple[str, ...]) -> float:
        slave, vr = _slave(directory)
        inputs, outputs = [vr[n] for n in TOP], [vr[n] for n in names]
        start = time.perf_counter()
        for k in range(2000):
            slave.setReal(inputs, [top[0] + k, *top[1:]])
            slave.getReal(outputs)
        wall = time.perf_counter() - start
        slave.freeInstance()
        return wall / 2000

    def fmpy_loop() -> float:
        slave, vr = _slave(directory)
        inputs, outputs = [vr[n] for n in TOP], [vr[n] for n in BIT]
        values = np.array(top) * (1 + 0.1 * np.sin(np.arange(samples)[:, None] * dt * 2 * np.pi))
        start = time.perf_counter()
        for k in range(samples):
            slave.setReal(inputs, list(values[k]))
            slave.getReal(outputs)
            slave.doStep(k * dt, dt)
        wall = time.perf_counter() - start
        slave.freeInstance()
        return wall / samples

    per_commit = _best(args.repeat, commit)
    per_estimate = _best(args.repeat, lambda: evaluate(BIT)) - _best(args.repeat, lambda: evaluate(("latency",)))
    core = per_commit + max(per_estimate, 0.0)
    loop = _best(args.repeat, fmpy_loop)
    print(f"observer, paper's well with torsion, dt = {dt * 1e3:g} ms, best of {args.repeat}:")
    print(f"  C core per sample: commit {per_commit * 1e6:.2f} us + estimate {per_estimate * 1e6:.2f} us")
    print(f"  C core real-time factor: {dt / core:.0f}")
    print(f"  fmpy FMU2Slave loop (setReal, getReal, doStep per sample): real-time factor {dt / loop:.0f}")


if __name__ == "__main__":
    main()
