"""Real-time factor (simulated s / wall s) of the Observer FMU at 1 kHz input, the paper's well with torsion.

    python benchmarks/bench_observer.py [--duration 10] [--repeat 5]

The observer of the default scenario with torsion on (four channels, an FIR window of 1285 samples, the
causal low-pass on), driven per sample (set the four inputs, get the four estimates, doStep of 1 ms):
  * from C (benchmarks/observer_host.c, compiled here with cc against fmpy's FMI headers): the FMU itself,
    what a C master (libcosim, FMI Library) sees, by the wall clock and by the processor time the process
    used (on a shared machine the wall clock also counts the waits for a core);
  * from Python through fmpy's FMU2Slave: the Python call overhead included.
Best of --repeat runs (the machine is shared; the best is the least disturbed).
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from cosim.run.observer import observer_fmu
from cosim.scenarios.loader import load_scenario
from fmu_models.build import fmi_headers_dir

TOP = ("top_force", "top_velocity", "top_torque", "top_angular_velocity")
BIT = ("bit_force", "bit_velocity", "bit_torque", "bit_angular_velocity")
HOST = Path(__file__).resolve().parent / "observer_host.c"


def c_host_per_sample(directory: str, samples: int, dt: float, repeat: int) -> tuple[float, float]:
    """Best wall time and best processor time per sample (s) of observer_host.c driving the FMU."""
    md = read_model_description(directory)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    with tempfile.TemporaryDirectory() as tmp:
        host = Path(tmp) / "observer_host"
        subprocess.run(
            ["cc", "-std=c99", "-O2", f"-I{fmi_headers_dir()}", str(HOST), "-o", str(host), "-ldl"], check=True
        )
        library = Path(directory) / "binaries" / "linux64" / "Observer.so"
        command = [str(host), str(library), md.guid, (Path(directory) / "resources").as_uri(), str(samples), repr(dt)]
        command += [str(vr[n]) for n in (*TOP, *BIT)]
        runs = [subprocess.run(command, check=True, capture_output=True, text=True).stdout for _ in range(repeat)]
    return min(float(out.split()[0]) for out in runs), min(float(out.split()[1]) for out in runs)


def fmpy_per_sample(directory: str, samples: int, dt: float, repeat: int) -> float:
    """Best wall time per sample (s) of fmpy's FMU2Slave driving the FMU."""
    md = read_model_description(directory)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    values = np.array([1.2e5, 0.01, 8.0e3, 5.0]) * (1 + 0.1 * np.sin(np.arange(samples)[:, None] * dt * 2 * np.pi))
    best = float("inf")
    for _ in range(repeat):
        slave = FMU2Slave(guid=md.guid, unzipDirectory=directory, modelIdentifier="Observer", instanceName="bench")
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        inputs, outputs = [vr[n] for n in TOP], [vr[n] for n in BIT]
        start = time.perf_counter()
        for k in range(samples):
            slave.setReal(inputs, list(values[k]))
            slave.getReal(outputs)
            slave.doStep(k * dt, dt)
        best = min(best, (time.perf_counter() - start) / samples)
        slave.freeInstance()
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    scenario = load_scenario().with_overrides({"torsion.enabled": True})
    dt = scenario.step
    directory = extract(str(observer_fmu(scenario)))
    samples = int(round(args.duration / dt))
    in_c, cpu_c = c_host_per_sample(directory, samples, dt, args.repeat)
    in_fmpy = fmpy_per_sample(directory, samples, dt, args.repeat)
    print(f"observer, paper's well with torsion, {1 / dt:g} Hz input, {args.duration:g} s, best of {args.repeat}:")
    print(f"  from C (observer_host.c): {in_c * 1e6:.2f} us per sample, real-time factor {dt / in_c:.0f}")
    print(f"    by processor time:      {cpu_c * 1e6:.2f} us per sample, real-time factor {dt / cpu_c:.0f}")
    print(f"  from fmpy's FMU2Slave:    {in_fmpy * 1e6:.2f} us per sample, real-time factor {dt / in_fmpy:.0f}")


if __name__ == "__main__":
    main()
