"""One run of a scenario: sources -> DrillString FMU -> sensors -> estimators -> recorder.

Without ``[estimators]`` the master records the FMU's outputs noise-free at every
communication point and the scenario's sensors measure the top signals afterwards, on the
record (:class:`cosim.engine.sensor.Sensor`): the SNR (42) is then exact, a_rms being the
record's own standard deviation.

With ``[estimators]`` (:mod:`cosim.scenarios.estimators`) the estimators run in the
co-simulation: streaming sensors (:class:`cosim.engine.sensor.SensorBlock`) measure the top
signals while the FMU runs and feed the streaming reconstruction
(:mod:`cosim.blocks.reconstruction`), the rock tracker (:mod:`cosim.blocks.rock_tracking`)
and the record estimators (:mod:`cosim.blocks.record_estimators`: the batch reconstruction,
the network, SWD), whose results are taken when the run ends. A streaming sensor must know
a_rms before the record exists, so a noise-free pilot run of the plant alone (deterministic,
the same signals) gives it first; the SNR convention is then the same as without estimators.

The top force recorded is the force the FMU applied (``top_force_applied`` at t_n: by
default the source's value and slope at t_(n-1) extrapolated to t_n, the FMI 2 input
interpolation; with held inputs, the value held over the step that ends there, which is
also what a streaming sensor then sees); the rock's intrinsic energy column is the input at
t_n (a step source: held over the step that starts there).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosim.engine.block import Block, Port
from cosim.engine.fmu_block import FmuImage, fmu_image
from cosim.engine.master import Master, connect
from cosim.engine.recorder import Recorder
from cosim.engine.sensor import SensorBlock
from cosim.plant import default_fmu, plant_blocks
from cosim.scenarios.estimators import RecordReconstruction
from cosim.scenarios.loader import TOP_SIGNALS, Scenario, parse_scenario
from estimators.metrics import quality, quality_ac
from estimators.reconstruction import BitEstimate, reconstruction_quality
from estimators.reconstruction.noise import TopNoise

#: Recorded signal -> FMU output.
FMU_OUTPUTS = {
    "top_force": "top_force_applied",
    "top_velocity": "top_velocity",
    "bit_force": "bit_force",
    "bit_velocity": "bit_velocity",
    "weight_on_bit": "weight_on_bit",
    "depth_of_cut": "depth_of_cut",
    "kinetic_energy": "string_kinetic_energy",
    "strain_energy": "string_strain_energy",
}
#: Streamed estimate -> (block output, unit).
STREAMED = {
    "bit_force_estimate": ("reconstruction.bit_force_estimate", "N"),
    "bit_velocity_estimate": ("reconstruction.bit_velocity_estimate", "m/s"),
    "intrinsic_energy_estimate": ("tracker.intrinsic_energy_estimate", "Pa"),
}
#: The reconstruction SWD uses when the scenario has no ``[estimators.record]``: the defaults of that table.
_DEFAULT_RECORD = RecordReconstruction("auto", None, 500)
#: Record estimators: result name -> block name (the calibration first: the others take its well).
RECORD_BLOCKS = {"calibration": "calibration", "record": "record_reconstruction", "network": "network", "swd": "swd"}
#: The record estimators that take the calibrated well.
CALIBRATED = ("record", "swd")

Figures = dict[str, tuple[object, str]]


@dataclass
class SimulationResult:
    """One run. ``signals``: the true signals at the communication points (t in s, the FMU outputs of
    :data:`FMU_OUTPUTS`, the rock's intrinsic energy); ``sampled``: the top signals as a noise-free
    sensor samples them (:func:`point_samples`); ``measured``: as the scenario's sensors give them;
    ``streamed``: the outputs of the online estimators at the communication points (NaN in their
    warm-up), the streamed bit estimate at t being that of the bit at t - ``latency`` (s);
    ``record``: the results of the record estimators by name (``calibration``: a fitted
    :class:`~estimators.calibration.WellCalibrator`, whose ``well_`` the record reconstruction and SWD then
    use; ``record``: a :class:`~estimators.reconstruction.BitEstimate`, ``network``: a
    :class:`~cosim.rock_estimation.RockEstimate`, ``swd``: a
    :class:`~cosim.blocks.record_estimators.SwdOutcome`)."""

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
        head = {"t": s["t"], **self.measured, "bit_force": s["bit_force"], "bit_velocity": s["bit_velocity"]}
        rest = {k: v for k, v in s.items() if k not in head and k not in TOP_SIGNALS}
        return {**head, **rest, **{f"{k}_true": s[k] for k in TOP_SIGNALS}, **self.streamed}

    def column_units(self) -> dict[str, str]:
        units = {**self.units, **{f"{k}_true": self.units[k] for k in TOP_SIGNALS}}
        return {**units, **{k: unit for k, (_, unit) in STREAMED.items()}}

    def measurements(self) -> dict[str, np.ndarray]:
        """The measurement file's columns: t, top signals as measured, bit signals true."""
        s = self.signals
        return {"t": s["t"], **self.measured, "bit_force": s["bit_force"], "bit_velocity": s["bit_velocity"]}

    def summary(self) -> Figures:
        """Figures of the run: name -> (value, unit)."""
        s, sc = self.signals, self.scenario
        v_bit = s["bit_velocity"]
        level = sc.top_force_source().steady_level
        figures: Figures = {
            "scenario": (sc.source, ""),
            "duration": (sc.duration, "s"),
            "steps": (len(s["t"]) - 1, ""),
            "cells": (sc.cells, ""),
            "wall_time": (self.wall_time, "s"),
            "travel_time": (sc.well.travel_time, "s"),
            "steady_velocity": (sc.well.steady_velocity(level, sc.intrinsic_energy), "m/s"),
            "rate_of_penetration": (float(np.mean(v_bit)), "m/s"),
            "bit_velocity_min": (float(np.min(v_bit)), "m/s"),
            "bit_velocity_max": (float(np.max(v_bit)), "m/s"),
            "bit_drilling": (bool(np.min(v_bit) > 0.0), ""),
            **self._lift_off_figures(),
            "weight_on_bit_mean": (float(np.mean(s["weight_on_bit"])), "N"),
            "bit_force_mean": (float(np.mean(s["bit_force"])), "N"),
        }
        for name, unit in TOP_SIGNALS.items():
            figures[f"{name}_mean"] = (float(np.mean(s[name])), unit)
            figures[f"{name}_std"] = (float(np.std(s[name])), unit)
            noise = self.measured[name] - self.sampled[name]
            if name in sc.sensors and np.var(noise) > 0.0:
                figures[f"{name}_snr"] = (float(np.var(self.sampled[name]) / np.var(noise)), "")
        figures.update(self._streamed_figures())
        figures.update(self._record_figures())
        return figures

    def lift_off(self) -> int | None:
        """Index of the first communication point where the bit pulls on the rock (v_b < 0 or a negative
        weight on bit), or None. The linear bit law (8) has no lift-off: from there on the run is not
        physical."""
        pulling = (self.signals["bit_velocity"] < 0.0) | (self.signals["weight_on_bit"] < 0.0)
        return int(np.argmax(pulling)) if pulling.any() else None

    def _lift_off_figures(self) -> Figures:
        first = self.lift_off()
        s = self.signals
        return {"bit_lift_off": (first is not None, ""),
                "bit_lift_off_time": (None if first is None else float(s["t"][first]), "s"),
                "weight_on_bit_min": (float(np.min(s["weight_on_bit"])), "N")}

    def streamed_window(self) -> tuple[np.ndarray, np.ndarray]:
        """(times the streamed bit estimates are of, s; mask of the communication points where they exist)."""
        t = self.signals["t"]
        estimated = t - (self.latency or 0.0)
        return estimated, np.isfinite(self.streamed["bit_force_estimate"]) & (estimated >= t[0])

    def _streamed_figures(self) -> Figures:
        figures: Figures = {}
        t = self.signals["t"]
        if "bit_force_estimate" in self.streamed:
            estimated, valid = self.streamed_window()
            figures["reconstruction_latency"] = (self.latency, "s")
            figures["streamed_valid_from"] = (float(estimated[valid][0]), "s")
            for name in ("bit_force", "bit_velocity"):
                truth = np.interp(estimated[valid], t, self.signals[name])
                estimate = self.streamed[f"{name}_estimate"][valid]
                figures[f"{name}_q"] = (quality(truth, estimate), "dB")
                figures[f"{name}_q_ac"] = (quality_ac(truth, estimate), "dB")
        if "intrinsic_energy_estimate" in self.streamed:
            eps, true = self.streamed["intrinsic_energy_estimate"], self.signals["rock_intrinsic_energy"]
            figures["intrinsic_energy_estimate"] = (float(eps[-1]), "Pa")
            figures["intrinsic_energy_true"] = (float(true[-1]), "Pa")
            figures["intrinsic_energy_estimate_error"] = (100.0 * (float(eps[-1]) / float(true[-1]) - 1.0), "%")
            before = [int(np.searchsorted(t, c.time)) - 1 for c in self.scenario.rock_changes if t[0] < c.time <= t[-1]]
            figures["intrinsic_energy_estimate_before_changes"] = ([float(eps[i]) for i in before], "Pa")
            figures["intrinsic_energy_true_before_changes"] = ([float(true[i]) for i in before], "Pa")
        return figures

    def _record_figures(self) -> Figures:
        figures: Figures = {}
        s = self.signals
        bit = self.record.get("record")
        if isinstance(bit, BitEstimate):
            q = reconstruction_quality(bit, s["t"], s["bit_force"], s["bit_velocity"])
            for name in ("force", "velocity"):
                figures[f"record_bit_{name}_q"] = (q[f"q_{name}"], "dB")
                figures[f"record_bit_{name}_q_ac"] = (q[f"q_ac_{name}"], "dB")
        calibration = self.record.get("calibration")
        if calibration is not None:
            figures["calibration_cost_ratio"] = (calibration.cost_ratio_, "")
            figures["calibration_not_identified"] = (list(calibration.not_identified_), "")
            figures["calibration_intrinsic_energy"] = (calibration.intrinsic_energy_, "Pa")
            for value in calibration.values_:
                figures[f"calibration_{value.name}"] = (value.calibrated, value.unit)
                figures[f"calibration_{value.name}_assumed"] = (value.assumed, value.unit)
                figures[f"calibration_{value.name}_std"] = (value.std if np.isfinite(value.std) else None, "")
            figures["calibration_bit_depth"] = (calibration.well_.length, "m")
        network = self.record.get("network")
        if network is not None:
            figures["network_intrinsic_energy"] = (network.intrinsic_energy, "Pa")
            figures["network_friction_weight"] = (network.friction_weight, "N")
        swd = self.record.get("swd")
        if swd is not None:
            figures["swd_intrinsic_energy"] = (swd.estimate.intrinsic_energy, "Pa")
            figures["swd_vp"] = (swd.estimate.vp, "m/s")
            figures["swd_vs"] = (swd.estimate.vs, "m/s")
            figures["swd_vp_true"] = (swd.vp, "m/s")
            figures["swd_vs_true"] = (swd.vs, "m/s")
        return figures


def build_master(scenario: Scenario, fmu: str | Path | FmuImage, a_rms: dict[str, float] | None = None,
                 input_derivatives: int | None = None) -> tuple[Master, Recorder, list[Block]]:
    """The master of one run: the plant, and with ``[estimators]`` the streaming sensors (``a_rms``: the
    noise-free std of each noisy top signal, its unit) and the estimator blocks; ``input_derivatives``:
    see :func:`cosim.plant.plant_blocks`. Returns the master (the FMU block is
    ``master.blocks["drillstring"]``), the recorder of the true signals, measurements and streamed
    estimates, and the record estimator blocks."""
    blocks, links, plant = plant_blocks(scenario, fmu, list(FMU_OUTPUTS.values()), input_derivatives)
    units = {p.name: p.unit for p in plant.outputs}
    recorded = {name: (f"drillstring.{out}", units[out]) for name, out in FMU_OUTPUTS.items()}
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
    from cosim.blocks import record_estimators
    from cosim.blocks.reconstruction import ReconstructionBlock
    from cosim.blocks.rock_tracking import IntrinsicEnergyTracker
    from cosim.engine.sensor import Sensor
    from cosim.geophones import GeophoneArray, final_rock_velocities

    settings, well, step = scenario.estimators, scenario.well, scenario.step
    blocks: list[Block] = []
    links: list[tuple[str, str]] = []
    for name, unit in TOP_SIGNALS.items():
        sensor = scenario.sensors.get(name, Sensor(rate=1.0 / step))
        blocks.append(SensorBlock(f"{name}_sensor", sensor, a_rms.get(name, 0.0), unit))
        links.append((f"drillstring.{FMU_OUTPUTS[name]}", f"{name}_sensor.signal"))
    streamed = {}
    if settings.streaming:
        reconstruction = ReconstructionBlock("reconstruction", well, step, settings.streaming.cutoff,
                                             settings.streaming.kernel_cells)
        blocks.append(reconstruction)
        links += [(f"{name}_sensor.measured", f"reconstruction.{name}") for name in TOP_SIGNALS]
        streamed.update({k: v for k, v in STREAMED.items() if v[0].startswith("reconstruction.")})
    if settings.tracker:
        noise = reconstruction.reconstructor.noise(_sensor_noise(scenario, a_rms))
        blocks.append(IntrinsicEnergyTracker("tracker", well, step, settings.tracker.window, settings.tracker.band,
                                             noise))
        links += [(f"reconstruction.{name}", f"tracker.{name}") for name in ("bit_force_estimate",
                                                                            "bit_velocity_estimate")]
        streamed["intrinsic_energy_estimate"] = STREAMED["intrinsic_energy_estimate"]
    record: list[Block] = []
    if settings.calibration:
        source = scenario.top_force_source()
        record.append(record_estimators.calibration_estimate(RECORD_BLOCKS["calibration"], well,
                                                             settings.calibration.options(),
                                                             getattr(source, "period", None)))
    if settings.record:
        record.append(record_estimators.record_reconstruction(RECORD_BLOCKS["record"], well,
                                                              settings.record.options()))
    if settings.network:
        record.append(record_estimators.network_estimate(RECORD_BLOCKS["network"], well, settings.network.model))
    if settings.swd:
        seed = scenario.data.get("sensors", {}).get("seed", 0)
        array = GeophoneArray(snr=settings.swd.snr, seed=np.random.default_rng((seed, 2)))
        if settings.swd.window > scenario.duration:
            raise ValueError(f"{scenario.source}: [estimators.swd] window = {settings.swd.window:g} s is out of range: "
                             f"allowed at most the run's {scenario.duration:g} s")
        record.append(record_estimators.swd_estimate(RECORD_BLOCKS["swd"], well, final_rock_velocities(scenario),
                                                     settings.swd.window, array,
                                                     (settings.record or _DEFAULT_RECORD).options()))
    for block in record:
        links += [(f"{name}_sensor.measured", f"{block.name}.{name}") for name in TOP_SIGNALS]
        if any(p.name == "bit_force" for p in block.inputs):
            links.append(("drillstring.bit_force", f"{block.name}.bit_force"))
    return blocks, links, record, {k: (source, unit) for k, (source, unit) in streamed.items()}


def _sensor_noise(scenario: Scenario, a_rms: dict[str, float]) -> TopNoise:
    """The white noise the scenario's sensors add to the top signals: sigma = a_rms / sqrt(SNR) and the
    quantization's step^2 / 12, per signal (0 for a noise-free one)."""
    def sigma(name: str) -> tuple[float, float]:
        sensor = scenario.sensors.get(name)
        return (0.0, 0.0) if sensor is None else (sensor.noise_sigma(a_rms.get(name, 0.0)), sensor.quantization)

    (force, force_step), (velocity, velocity_step) = sigma("top_force"), sigma("top_velocity")
    return TopNoise.of_sensors(force, velocity, force_step, velocity_step)


def simulate(scenario: Scenario, fmu: str | Path | FmuImage | None = None,
             progress: bool | None = None, input_derivatives: int | None = None) -> SimulationResult:
    """Run ``scenario`` through the FMU (default: the built DrillString FMU, FMI 2.0; an FMI 3.0 one runs
    the same way), measure it and run its estimators. ``input_derivatives``: see
    :func:`cosim.plant.plant_blocks`."""
    image = fmu if isinstance(fmu, FmuImage) else fmu_image(fmu or default_fmu())
    began = time.perf_counter()
    a_rms = None
    if scenario.estimators.any and scenario.sensors:
        pilot, interpolated = _run(*build_master(_without_estimators(scenario), image, None, input_derivatives)[:2],
                                   scenario, progress=False)
        a_rms = {name: float(np.std(values)) for name, values in point_samples(pilot, interpolated).items()}
    master, recorder, record_blocks = build_master(scenario, image, a_rms, input_derivatives)
    signals, interpolated = _run(master, recorder, scenario, progress)
    units = {**recorder.units(), "rock_intrinsic_energy": "Pa"}
    sampled = point_samples(signals, interpolated)
    streamed = {name: signals.pop(name) for name in STREAMED if name in signals}
    if scenario.estimators.any:
        measured = {name: signals.pop(f"{name}_measured") for name in TOP_SIGNALS}
    else:
        measured = {name: sampled[name].copy() if name not in scenario.sensors
                    else scenario.sensors[name].measure(signals["t"], sampled[name])[1] for name in TOP_SIGNALS}
    record: dict[str, object] = {}
    for key, block in zip(_record_names(record_blocks), record_blocks, strict=True):
        calibrated = {"well": record["calibration"].well_} if "calibration" in record and key in CALIBRATED else {}
        record[key] = block.result(**calibrated)
    latency = next((b.reconstructor.latency_ for b in master.blocks.values() if hasattr(b, "reconstructor")), None)
    return SimulationResult(scenario, signals, units, sampled, measured, time.perf_counter() - began, streamed,
                            latency, record)


def _record_names(blocks: list[Block]) -> list[str]:
    names = {block: key for key, block in RECORD_BLOCKS.items()}
    return [names[b.name] for b in blocks]


def _run(master: Master, recorder: Recorder, scenario: Scenario,
         progress: bool | None) -> tuple[dict[str, np.ndarray], bool]:
    """The recorded signals with the rock's eps, and whether the FMU interpolated its inputs."""
    master.run(scenario.duration, progress=progress)
    signals = recorder.data()
    signals["rock_intrinsic_energy"] = scenario.rock_source().values(signals["t"])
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

