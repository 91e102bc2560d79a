"""The streaming reconstruction in the master: the Python block against the observer FMU (``component``).

Two figures each way, best of --repeat runs (the machine is shared):

* the block alone: a master of the measured top signals played back, the streaming block and a recorder,
  microseconds per step and the block's real-time factor at the scenario's 1 kHz;
* the main job: ``simulate`` of the default scenario (the plant, the SNR 5 sensors and their pilot run,
  the streaming reconstruction and the tracker on it) with ``component = "python"`` and ``"fmu"``.

Prints the ratios fmu / python in the same run.

    python benchmarks/bench_observer_component.py [--duration 20] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

from cosim.engine.block import Port
from cosim.engine.master import Master, connect
from cosim.engine.recorder import Recorder
from cosim.engine.sources import Playback
from cosim.io.signals import BIT_AXIAL, TOP_AXIAL
from cosim.io.signals import unit as signal_unit
from cosim.run.blocks.observer import ObserverBlock
from cosim.run.blocks.reconstruction import ReconstructionBlock
from cosim.run.observer import observer_fmu, observer_reconstructor
from cosim.run.simulation import simulate
from cosim.scenarios.loader import load_scenario

COMPONENTS = ("python", "fmu")


def streaming_block(scenario, component: str):
    """The scenario's streaming block of ``component``, named ``reconstruction``."""
    if component == "fmu":
        return ObserverBlock("reconstruction", observer_fmu(scenario))
    return ReconstructionBlock("reconstruction", reconstructor=observer_reconstructor(scenario))


def block_alone(scenario, record, component: str) -> float:
    """Seconds of a master run of the measured record through the streaming block into a recorder."""
    t = record.signals["t"]
    sources = [Playback(name, t, record.measured[name], signal_unit(name)) for name in TOP_AXIAL]
    block = streaming_block(scenario, component)
    estimates = [f"{name}_estimate" for name in BIT_AXIAL]
    recorder = Recorder("recorder", [Port(name, signal_unit(name)) for name in estimates])
    links = [(f"{name}.value", f"reconstruction.{name}") for name in TOP_AXIAL]
    links += [(f"reconstruction.{name}", f"recorder.{name}") for name in estimates]
    master = Master([*sources, block, recorder], connect(*links), scenario.step)
    began = time.perf_counter()
    master.run(scenario.duration, progress=False)
    return time.perf_counter() - began


def main_job(scenario, component: str) -> float:
    """Seconds of ``simulate`` with ``component`` (the observer FMU built and cached before)."""
    variant = scenario.with_overrides({"estimators.streaming.component": component})
    began = time.perf_counter()
    simulate(variant, progress=False)
    return time.perf_counter() - began


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=20.0, help="simulated s (default 20)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    base = load_scenario().with_overrides({"simulation.duration": args.duration})
    scenario = base.with_overrides(
        {"estimators": {key: base.data["estimators"][key] for key in ("streaming", "tracker")}}
    )
    record = simulate(scenario.with_overrides({"estimators": {}}), progress=False)
    observer_fmu(scenario)  # built once, outside the timings
    n = round(scenario.duration / scenario.step)
    alone = {c: min(block_alone(scenario, record, c) for _ in range(args.repeat)) for c in COMPONENTS}
    job = {c: min(main_job(scenario, c) for _ in range(args.repeat)) for c in COMPONENTS}
    print(f"default scenario, {scenario.duration:g} s at {scenario.step:g} s ({n} steps), best of {args.repeat}")
    for c in COMPONENTS:
        print(
            f"record -> streaming block -> recorder, {c:6s}: {1e6 * alone[c] / n:7.2f} us/step, real-time factor "
            f"{scenario.duration / alone[c]:7.0f}"
        )
    print(f"record -> streaming block -> recorder, ratio fmu / python: {alone['fmu'] / alone['python']:.2f}")
    for c in COMPONENTS:
        print(f"main job (simulate), {c:6s}: {job[c]:7.2f} s")
    print(f"main job, ratio fmu / python: {job['fmu'] / job['python']:.2f}")


if __name__ == "__main__":
    main()
