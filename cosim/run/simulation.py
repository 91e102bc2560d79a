"""One run of a scenario: sources -> DrillString FMU -> sensors -> estimators -> recorder.

Without ``[estimators]`` the master records the FMU's outputs noise-free at every
communication point and the scenario's sensors measure the top signals afterwards, on the
record (:class:`cosim.engine.sensor.Sensor`): the SNR (42) is then exact, a_rms being the
record's own standard deviation.

With ``[estimators]`` (:mod:`cosim.scenarios.estimators`) the estimators run in the
co-simulation: streaming sensors (:class:`cosim.engine.sensor.SensorBlock`) measure the top
signals while the FMU runs and feed the streaming reconstruction
(:mod:`cosim.run.blocks.reconstruction`; with ``component = "fmu"`` the observer FMU built for the
scenario in its place, :mod:`cosim.run.blocks.observer`), the rock tracker (:mod:`cosim.run.blocks.rock_tracking`),
the network on a sliding window (:mod:`cosim.run.blocks.network_tracking`) and the record
estimators (:mod:`cosim.run.blocks.record_estimators`: the batch reconstruction, SWD), whose
results are taken when the run ends. A streaming sensor must know
a_rms before the record exists, so a noise-free pilot run of the plant alone (deterministic,
the same signals) gives it first; the SNR convention is then the same as without estimators.

The top force recorded is the force the FMU applied (``top_force_applied`` at t_n: by
default the source's value and slope at t_(n-1) extrapolated to t_n, the FMI 2 input
interpolation; with held inputs, the value held over the step that ends there, which is
also what a streaming sensor then sees); the rock's intrinsic energy column is the input at
t_n (a step source: held over the step that starts there).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cosim.engine.block import Block, Port
from cosim.engine.fmu_block import FmuImage, fmu_image
from cosim.engine.master import Master, connect
from cosim.engine.recorder import Recorder
from cosim.engine.sensor import SensorBlock
from cosim.io.signals import (
    BIT_TORSION,
    RECORDED_AXIAL,
    RECORDED_DISSIPATION,
    RECORDED_TORSION,
    TOP_TORSION,
    fmu_variables,
)
from cosim.io.signals import unit as signal_unit
from cosim.run import summary
from cosim.run.plant import default_fmu, plant_blocks
from cosim.run.summary import Figures
from cosim.scenarios.estimators import RecordReconstruction
from cosim.scenarios.loader import TOP_SIGNALS, TORSION_SENSED, Scenario, parse_scenario

if TYPE_CHECKING:  # scipy.signal and scikit-learn only where a run estimates (_estimators)
    from estimators.reconstruction.noise import TopNoise
    from estimators.reconstruction.streaming import StreamingReconstructor

#: Recorded signal -> FMU output (:mod:`cosim.io.signals`): always; with torsion (section 7.2: the top signals
#: of the rotation, measured at the top like the axial ones, noise-free, the bit's, and the bit law's); with
#: torsion or side friction (the energies dissipated since the start).
FMU_OUTPUTS = fmu_variables(RECORDED_AXIAL)
TORSION_OUTPUTS = fmu_variables(RECORDED_TORSION)
DISSIPATION_OUTPUTS = fmu_variables(RECORDED_DISSIPATION)


def recorded_outputs(scenario: Scenario) -> dict[str, str]:
    """Recorded signal -> FMU output for a scenario (the section 7 signals when it has them on)."""
    friction = scenario.well.friction.static > 0
    return {
        **FMU_OUTPUTS,
        **(TORSION_OUTPUTS if scenario.torsion else {}),
        **(DISSIPATION_OUTPUTS if scenario.torsion or friction else {}),
    }


#: Streamed estimate -> (block output, unit).
STREAMED = {
    name: (output, signal_unit(name))
    for name, output in {
        "bit_force_estimate": "reconstruction.bit_force_estimate",
        "bit_velocity_estimate": "reconstruction.bit_velocity_estimate",
        "bit_torque_estimate": "reconstruction.bit_torque_estimate",
        "bit_angular_velocity_estimate": "reconstruction.bit_angular_velocity_estimate",
        "intrinsic_energy_estimate": "tracker.intrinsic_energy_estimate",
        "network_intrinsic_energy_estimate": "network.intrinsic_energy_estimate",
        "network_friction_weight_estimate": "network.friction_weight_estimate",
    }.items()
}
#: The reconstruction SWD uses when the scenario has no ``[estimators.record]``: the defaults of that table.
_DEFAULT_RECORD = RecordReconstruction("auto", None, 500)
#: Record estimators: result name -> block name (the calibration first: the others take its well).
RECORD_BLOCKS = {"calibration": "calibration", "record": "record_reconstruction", "swd": "swd"}
#: The record estimators that take the calibrated well.
CALIBRATED = ("record", "swd")
#: A run's peak memory per byte its recorders keep: a bound on the growth of the peak with the record's length,
#: for ``simulate`` and for ``run`` (whose plots hold their points), with and without estimators; the memory
#: check (:func:`check_memory`) takes this bound.
PEAK_PER_RECORDED_BYTE = 16


@dataclass
class SimulationResult:
    """One run. ``signals``: the true signals at the communication points (t in s, the FMU outputs of
    :data:`FMU_OUTPUTS`, the rock's intrinsic energy); ``sampled``: the top signals as a noise-free
    sensor samples them (:func:`point_samples`); ``measured``: as the scenario's sensors give them;
    ``streamed``: the outputs of the online estimators at the communication points (NaN in their
    warm-up), the streamed bit estimate at t being that of the bit at t - ``latency`` (s);
    ``record``: the results of the record estimators by name (``calibration``: a fitted
    :class:`~estimators.calibration.WellCalibrator`, whose ``well_`` the record reconstruction and SWD then
    use; ``record``: a :class:`~estimators.reconstruction.BitEstimate`, ``swd``: a
    :class:`~cosim.run.blocks.record_estimators.SwdOutcome`)."""

    scenario: Scenario
    signals: dict[str, np.ndarray]
    units: dict[str, str]
    sampled: dict[str, np.ndarray]
    measured: dict[str, np.ndarray]
    wall_time: float
    streamed: dict[str, np.ndarray] = field(default_factory=dict)
    latency: float | None = None
    record: dict[str, object] = field(default_factory=dict)

    def columns(self) -> dict[str, np.ndarray]:
        """The results file's columns: a measurement file (t, the top signals as measured, the bit signals
        true) followed by the other true signals, the true top signals (``*_true``) and the streamed
        estimates, so ``drillcosim reconstruct`` and ``estimate`` read it as they read field data."""
        s = self.signals
        axial = {k: self.measured[k] for k in TOP_SIGNALS}
        head = {"t": s["t"], **axial, "bit_force": s["bit_force"], "bit_velocity": s["bit_velocity"]}
        rest = {k: self.measured.get(k, v) for k, v in s.items() if k not in head}
        return {**head, **rest, **{f"{k}_true": s[k] for k in self.measured}, **self.streamed}

    def column_units(self) -> dict[str, str]:
        units = {**self.units, **{f"{k}_true": self.units[k] for k in self.measured}}
        return {**units, **{k: unit for k, (_, unit) in STREAMED.items()}}

    def measurements(self) -> dict[str, np.ndarray]:
        """The measurement file's columns: t, top signals as measured, bit signals true; with torsion
        the top torque and angular velocity (as measured: noise-free without their sensors) and the bit's (true)."""
        s = self.signals
        torsion = {k: self.measured.get(k, s[k]) for k in (*TOP_TORSION, *BIT_TORSION)} if self.scenario.torsion else {}
        return {
            "t": s["t"],
            **{k: self.measured[k] for k in TOP_SIGNALS},
            "bit_force": s["bit_force"],
            "bit_velocity": s["bit_velocity"],
            **torsion,
        }

    def summary(self) -> Figures:
        """Figures of the run: name -> (value, unit) (:func:`cosim.run.summary.run_figures`)."""
        return summary.run_figures(self)

    def lift_off(self) -> int | None:
        """Index of the first communication point where the bit pulls on the rock, or None
        (:func:`cosim.run.summary.lift_off_index`)."""
        return summary.lift_off_index(self.signals)

    def lift_off_warning(self) -> str | None:
        """One line if the bit pulled on the rock during the run, else None
        (:func:`cosim.run.summary.lift_off_warning`)."""
        return summary.lift_off_warning(self.signals)

    def streamed_window(self) -> tuple[np.ndarray, np.ndarray]:
        """(times the streamed bit estimates are of, s; mask of the communication points where they exist)."""
        return summary.streamed_window(self.signals["t"], self.streamed, self.latency)


def build_master(
    scenario: Scenario,
    fmu: str | Path | FmuImage,
    a_rms: dict[str, float] | None = None,
    input_derivatives: int | None = None,
) -> tuple[Master, Recorder, list[Block]]:
    """The master of one run: the plant, and with ``[estimators]`` the streaming sensors (``a_rms``: the
    noise-free std of each noisy top signal, its unit) and the estimator blocks; ``input_derivatives``:
    see :func:`cosim.run.plant.plant_blocks`. Returns the master (the FMU block is
    ``master.blocks["drillstring"]``), the recorder of the true signals, measurements and streamed
    estimates, and the record estimator blocks."""
    outputs = recorded_outputs(scenario)
    blocks, links, plant = plant_blocks(scenario, fmu, list(outputs.values()), input_derivatives)
    units = {p.name: p.unit for p in plant.outputs}
    recorded = {name: (f"drillstring.{out}", units[out]) for name, out in outputs.items()}
    record_blocks: list[Block] = []
    if scenario.estimators.any:
        estimator_blocks, estimator_links, record_blocks, streamed = _estimators(scenario, a_rms or {})
        blocks += estimator_blocks
        links += estimator_links
        recorded.update({f"{name}_measured": (f"{name}_sensor.measured", unit) for name, unit in TOP_SIGNALS.items()})
        recorded.update(streamed)
    recorder = Recorder("recorder", [Port(name, unit) for name, (_, unit) in recorded.items()])
    links += [(source, f"recorder.{name}") for name, (source, _) in recorded.items()]
    master = Master([*blocks, *record_blocks, recorder], connect(*links), scenario.step, scenario.start_time)
    return master, recorder, record_blocks


def _estimators(scenario: Scenario, a_rms: dict[str, float]):
    """Sensor and estimator blocks of ``[estimators]``, their links, the record estimators, the streamed outputs."""
    from cosim.engine.sensor import Sensor
    from cosim.run.blocks import record_estimators
    from cosim.run.blocks.network_tracking import NetworkTracker
    from cosim.run.blocks.observer import ObserverBlock
    from cosim.run.blocks.reconstruction import ReconstructionBlock
    from cosim.run.blocks.rock_tracking import IntrinsicEnergyTracker
    from cosim.run.geophones import GeophoneArray, recorded_rock
    from cosim.run.observer import observer_fmu, observer_reconstructor

    settings, well, step = scenario.estimators, scenario.well, scenario.step
    blocks: list[Block] = []
    links: list[tuple[str, str]] = []
    for name, unit in TOP_SIGNALS.items():
        sensor = scenario.sensors.get(name, Sensor(rate=1.0 / step))
        blocks.append(SensorBlock(f"{name}_sensor", sensor, a_rms.get(name, 0.0), unit))
        links.append((f"drillstring.{FMU_OUTPUTS[name]}", f"{name}_sensor.signal"))
    streamed = {}
    if settings.streaming:
        reconstructor = observer_reconstructor(scenario)
        _check_warm_up(scenario, reconstructor)
        reconstruction = (
            ObserverBlock("reconstruction", observer_fmu(scenario))
            if settings.streaming.component == "fmu"
            else ReconstructionBlock("reconstruction", reconstructor=reconstructor)
        )
        blocks.append(reconstruction)
        links += [(f"{name}_sensor.measured", f"reconstruction.{name}") for name in TOP_SIGNALS]
        if scenario.torsion:  # the top's rotation as the FMU gives it: the sensors model the axial signals only
            links += [(f"drillstring.{name}", f"reconstruction.{name}") for name in TOP_TORSION]
        produced = {f"reconstruction.{p.name}" for p in reconstruction.outputs}
        streamed.update({k: v for k, v in STREAMED.items() if v[0] in produced})
    if settings.tracker:
        noise = reconstructor.noise(_sensor_noise(scenario, a_rms))
        blocks.append(
            IntrinsicEnergyTracker(
                "tracker",
                scenario.well_at_bit_speed("tracker"),
                step,
                settings.tracker.window,
                settings.tracker.band,
                noise,
            )
        )
        links += [
            (f"reconstruction.{name}", f"tracker.{name}") for name in ("bit_force_estimate", "bit_velocity_estimate")
        ]
        streamed["intrinsic_energy_estimate"] = STREAMED["intrinsic_energy_estimate"]
    if settings.network:
        network = settings.network
        blocks.append(NetworkTracker("network", network.model, well, step, network.window, network.interval))
        links += [(f"{name}_sensor.measured", f"network.{name}") for name in TOP_SIGNALS]
        if any(p.name == "top_torque" for p in blocks[-1].inputs):  # as the FMU gives it (no torque sensor)
            links.append(("drillstring.top_torque", "network.top_torque"))
        streamed.update({k: v for k, v in STREAMED.items() if v[0].startswith("network.")})
    record: list[Block] = []
    if settings.calibration:
        source = scenario.top_force_source()
        record.append(
            record_estimators.calibration_estimate(
                RECORD_BLOCKS["calibration"],
                scenario.well_at_bit_speed("calibration"),
                settings.calibration.options(),
                getattr(source, "period", None),
            )
        )
    if settings.record:
        record.append(
            record_estimators.record_reconstruction(
                RECORD_BLOCKS["record"], well, settings.record.options(), scenario.torsion
            )
        )
        if scenario.torsion:  # the top's rotation as the FMU gives it: the sensors model the axial signals only
            links += [
                (f"drillstring.{p.name}", f"{RECORD_BLOCKS['record']}.{p.name}")
                for p in record_estimators.TORSION_PORTS
            ]
    if settings.swd:
        seed = scenario.data.get("sensors", {}).get("seed", 0)
        array = GeophoneArray(snr=settings.swd.snr, seed=np.random.default_rng((seed, 2)))
        rock = recorded_rock(scenario, settings.swd.window)
        record.append(
            record_estimators.swd_estimate(
                RECORD_BLOCKS["swd"],
                well,
                rock,
                settings.swd.window,
                array,
                (settings.record or _DEFAULT_RECORD).options(),
            )
        )
    for block in record:
        links += [(f"{name}_sensor.measured", f"{block.name}.{name}") for name in TOP_SIGNALS]
        if any(p.name == "bit_force" for p in block.inputs):
            links.append(("drillstring.bit_force", f"{block.name}.bit_force"))
    return blocks, links, record, {k: (source, unit) for k, (source, unit) in streamed.items()}


def _check_warm_up(scenario: Scenario, streaming: StreamingReconstructor) -> None:
    """Refuse a run too short for one streamed estimate: the fitted streaming reconstruction ``streaming`` gives
    its first after 2 ``delay_`` samples, of the bit ``latency_`` (s) earlier, so the run needs the longer of the
    two (a ValueError naming the duration and the warm-up)."""
    warm_up = max(2 * streaming.delay_ * scenario.step, streaming.latency_)
    if scenario.duration < warm_up:
        raise ValueError(
            f"{scenario.source}: simulation.duration = {scenario.duration:g} s is out of range with "
            f"[estimators.streaming]: allowed at least {warm_up:.4g} s, the streaming reconstruction's "
            "warm-up before its first estimate"
        )


def _sensor_noise(scenario: Scenario, a_rms: dict[str, float]) -> TopNoise:
    """The white noise the scenario's sensors add to the top signals: sigma = a_rms / sqrt(SNR) and the
    quantization's step^2 / 12, per signal (0 for a noise-free one)."""
    from estimators.reconstruction.noise import TopNoise

    def sigma(name: str) -> tuple[float, float]:
        sensor = scenario.sensors.get(name)
        return (0.0, 0.0) if sensor is None else (sensor.noise_sigma(a_rms.get(name, 0.0)), sensor.quantization)

    (force, force_step), (velocity, velocity_step) = sigma("top_force"), sigma("top_velocity")
    return TopNoise.of_sensors(force, velocity, force_step, velocity_step)


def memory_limit() -> float:
    """The default limit of a run's estimated memory (bytes): half the machine's physical memory (8 GB where the
    system does not tell)."""
    try:
        return 0.5 * os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError):
        return 8e9


def check_memory(master: Master, scenario: Scenario, max_memory: float | None = None) -> float:
    """The memory (bytes) a run of ``scenario`` by ``master`` needs, about: :data:`PEAK_PER_RECORDED_BYTE` times what
    its recorders keep (:meth:`cosim.engine.master.Master.record_bytes`). A ValueError naming the duration, the
    step and the estimate if it exceeds ``max_memory`` (bytes; None: :func:`memory_limit`)."""
    need = PEAK_PER_RECORDED_BYTE * master.record_bytes(scenario.duration)
    limit = memory_limit() if max_memory is None else max_memory
    if need > limit:
        raise ValueError(
            f"{scenario.source}: simulation.duration = {scenario.duration:g} s at simulation.step = "
            f"{scenario.step:g} s needs about {need / 1e9:.4g} GB of memory; allowed {limit / 1e9:.4g} GB "
            "(--max-memory GB; default half the machine's memory): shorten the run or lengthen the step"
        )
    return need


def simulate(
    scenario: Scenario,
    fmu: str | Path | FmuImage | None = None,
    progress: bool | None = None,
    input_derivatives: int | None = None,
    max_memory: float | None = None,
) -> SimulationResult:
    """Run ``scenario`` through the FMU (default: the built DrillString FMU, FMI 2.0; an FMI 3.0 one runs
    the same way), measure it and run its estimators. ``input_derivatives``: see
    :func:`cosim.run.plant.plant_blocks`. A run whose estimated memory (:func:`check_memory`) exceeds
    ``max_memory`` (bytes; None: half the machine's memory; ``math.inf``: no limit) is refused before it starts."""
    image = fmu if isinstance(fmu, FmuImage) else fmu_image(fmu or default_fmu())
    began = time.perf_counter()
    noisy_estimators = scenario.estimators.any and any(s.snr is not None for s in scenario.sensors.values())
    a_rms = _pilot_a_rms(scenario, image, input_derivatives, max_memory) if noisy_estimators else None
    master, recorder, record_blocks = build_master(scenario, image, a_rms, input_derivatives)
    check_memory(master, scenario, max_memory)
    signals, interpolated = _run(master, recorder, scenario, progress)
    units = {**recorder.units(), "intrinsic_energy": signal_unit("intrinsic_energy")}
    sampled = point_samples(signals, interpolated)
    streamed = {name: signals.pop(name) for name in STREAMED if name in signals}
    if scenario.estimators.any:
        measured = {name: signals.pop(f"{name}_measured") for name in TOP_SIGNALS}
    else:
        measured = {
            name: sampled[name].copy()
            if name not in scenario.sensors
            else scenario.sensors[name].measure(signals["t"], sampled[name])[1]
            for name in TOP_SIGNALS
        }
        # the top's rotation through its sensors (the loader allows them with the torsion on, without estimators)
        measured.update(
            {
                name: scenario.sensors[name].measure(signals["t"], signals[name])[1]
                for name in TORSION_SENSED
                if name in scenario.sensors
            }
        )
    record: dict[str, object] = {}
    for key, block in zip(_record_names(record_blocks), record_blocks, strict=True):
        calibrated = {"well": record["calibration"].well_} if "calibration" in record and key in CALIBRATED else {}
        record[key] = block.result(**calibrated)
    latency = getattr(master.blocks.get("reconstruction"), "latency", None)
    return SimulationResult(
        scenario, signals, units, sampled, measured, time.perf_counter() - began, streamed, latency, record
    )


def _pilot_a_rms(
    scenario: Scenario, image: FmuImage, input_derivatives: int | None, max_memory: float | None
) -> dict[str, float]:
    """The noise-free std of each top signal (its unit), from a run of the plant alone (the streaming sensors'
    a_rms; the module docstring)."""
    master, recorder, _ = build_master(_without_estimators(scenario), image, None, input_derivatives)
    check_memory(master, scenario, max_memory)
    pilot, interpolated = _run(master, recorder, scenario, progress=False)
    return {name: float(np.std(values)) for name, values in point_samples(pilot, interpolated).items()}


def _record_names(blocks: list[Block]) -> list[str]:
    names = {block: key for key, block in RECORD_BLOCKS.items()}
    return [names[b.name] for b in blocks]


def _run(
    master: Master, recorder: Recorder, scenario: Scenario, progress: bool | None
) -> tuple[dict[str, np.ndarray], bool]:
    """The recorded signals with the rock's eps, and whether the FMU interpolated its inputs."""
    master.run(scenario.duration, progress=progress)
    signals = recorder.data()
    signals["intrinsic_energy"] = scenario.rock_source().values(signals["t"])
    return signals, master.blocks["drillstring"].interpolates_inputs


def _without_estimators(scenario: Scenario) -> Scenario:
    return parse_scenario({k: v for k, v in scenario.data.items() if k != "estimators"}, scenario.source)


def point_samples(signals: dict[str, np.ndarray], interpolated_inputs: bool) -> dict[str, np.ndarray]:
    """The top signals at the communication points t_n as a noise-free sensor samples them.

    ``interpolated_inputs``: the run passed the input's derivatives to the FMU (FMI 2
    input interpolation). The force the FMU applied is then continuous at t_n up to the
    polynomial's remainder (O(h^2) with first derivatives), so ``top_force_applied`` at
    t_n is its point value. With held inputs it jumps at t_n from the value held over
    the step before (what ``top_force_applied`` reports at t_n) to the value held over
    the step after; its point value there is the mean of the two (the last sample keeps
    its held value). Without that, the recorded force lags the velocity by half a step,
    which biases the estimators (docs/decisions.md, "Inputs and output times"). The top
    velocity is continuous and sampled as it is.
    """
    force = np.array(signals["top_force"], dtype=float)
    if not interpolated_inputs:
        force[:-1] = 0.5 * (force[:-1] + force[1:])
    return {"top_force": force, "top_velocity": np.array(signals["top_velocity"], dtype=float)}
