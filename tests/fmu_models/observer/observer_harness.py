"""Test helpers for the Observer FMU: its builds for the default scenario's well, an fmpy slave of
either FMI version, and the Python StreamingReconstructor's outputs on the same inputs."""

from __future__ import annotations

import copy
import functools
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

from cosim.run.observer import observer_fmu, observer_reconstructor, observer_tracker
from cosim.scenarios.loader import Scenario, load_scenario
from fmu_harness import open_slave

TOP = ("top_force", "top_velocity", "top_torque", "top_angular_velocity")
BIT = ("bit_force", "bit_velocity", "bit_torque", "bit_angular_velocity")


#: The rock tracker's window in the tests (s): short, so that a short run crosses several windows.
TRACKER_WINDOW = 1.0
#: The default scenario's step: the sample interval (s).
DT = 1e-3


@functools.cache
def scenario(torsion: bool, cutoff: str | float = "auto") -> Scenario:
    """The default scenario (the paper's well at 1 kHz) with or without torsion and low-pass, the tracker's
    window TRACKER_WINDOW."""
    return load_scenario().with_overrides(
        {"torsion.enabled": torsion, "estimators.streaming.cutoff": cutoff, "estimators.tracker.window": TRACKER_WINDOW}
    )


@functools.cache
def built(torsion: bool, cutoff: str | float = "auto", fmi_version: int = 2, rock_tracker: bool = False) -> Path:
    return observer_fmu(scenario(torsion, cutoff), fmi_version=fmi_version, rock_tracker=rock_tracker)


def unzipped(fmu: Path, tmp_path: Path) -> Path:
    target = tmp_path / fmu.stem
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(target)
    return target


def top_signals(n: int, dt: float, seed: int = 3) -> np.ndarray:
    """n samples (rows) of (top force N, top velocity m/s, top torque N m, top angular velocity rad/s):
    a drilling-like level, two tones and white noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    level = np.array([1.2e5, 0.01, 8.0e3, 5.0])
    swing = np.array([3.0e4, 0.02, 2.0e3, 1.5])
    tones = np.sin(2 * np.pi * 1.7 * t)[:, None] + 0.5 * np.sin(2 * np.pi * 13.0 * t + 0.3)[:, None]
    return level + swing * tones + 0.05 * swing * rng.standard_normal((n, 4))


@functools.cache
def reconstructor(torsion: bool, cutoff: str | float = "auto"):
    """The scenario's fitted StreamingReconstructor, built once (read it; :func:`python_estimates` steps a copy)."""
    return observer_reconstructor(scenario(torsion, cutoff))


def window(torsion: bool, cutoff: str | float = "auto") -> int:
    """The reconstruction's window (samples): 2 delay + 1."""
    return 2 * reconstructor(torsion, cutoff).delay_ + 1


def python_estimates(torsion: bool, cutoff: str | float, inputs: np.ndarray) -> np.ndarray:
    """StreamingReconstructor.update on each row: (bit force, velocity[, torque, angular velocity])."""
    fresh = copy.deepcopy(reconstructor(torsion, cutoff))
    columns = 4 if torsion else 2
    return np.array([fresh.update(*row[:columns]) for row in inputs])


def _read_only(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    for array in arrays:
        array.setflags(write=False)
    return arrays


@functools.cache
def reference_estimates(torsion: bool, cutoff: str | float, extra: int) -> tuple[np.ndarray, np.ndarray]:
    """(inputs: :func:`top_signals` of the window plus ``extra`` samples at DT; the Python estimates on them),
    computed once for both FMI versions' tests (read-only)."""
    inputs = top_signals(window(torsion, cutoff) + extra, DT)
    return _read_only(inputs, python_estimates(torsion, cutoff, inputs))


@functools.cache
def reference_intrinsic_energy(extra: int) -> tuple[np.ndarray, np.ndarray]:
    """(inputs as :func:`reference_estimates` axial with the low-pass; the Python tracker's eps on its estimates),
    computed once for both FMI versions' tests (read-only)."""
    inputs, estimates = reference_estimates(False, "auto", extra)
    return _read_only(inputs, python_intrinsic_energy(estimates))


def python_intrinsic_energy(estimates: np.ndarray) -> np.ndarray:
    """OnlineDirectEstimator.update on each valid row of (bit force, bit velocity, ...), as the run's tracker block
    (its estimate held over the reconstruction's warm-up): eps (Pa) after each row, NaN until ready."""
    tracker = observer_tracker(scenario(False))
    out = []
    for force, velocity in estimates[:, :2]:
        ok = np.isfinite(force) and np.isfinite(velocity)
        out.append(tracker.update(force, velocity) if ok else tracker.intrinsic_energy_)
    return np.array(out)


@dataclass
class Fmi3Slave:
    """An FMI 3 Observer instance (fmpy's FMU3Slave) and the messages it logged."""

    fmu: FMU3Slave
    vr: dict[str, int]
    messages: list[tuple[int, str]] = field(default_factory=list)

    def errors(self) -> str:
        return "\n".join(text for status, text in self.messages if status >= 3)


def open_fmi3(fmu: Path, unzip: Path | None = None) -> Fmi3Slave:
    directory = str(unzip) if unzip is not None else extract(str(fmu))
    md = read_model_description(directory)
    messages: list[tuple[int, str]] = []

    def log(env, status, category, message):
        messages.append((status, message.decode(errors="replace")))

    slave = FMU3Slave(
        guid=md.guid, unzipDirectory=directory, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="t"
    )
    slave.instantiate(loggingOn=True, logMessage=log)
    return Fmi3Slave(slave, {v.name: v.valueReference for v in md.modelVariables}, messages)


def run_observer(
    fmu: Path, fmi_version: int, inputs: np.ndarray, dt: float, tmp_path: Path, read_after_step: bool = False
) -> dict[str, np.ndarray]:
    """The FMU's outputs after setting each row of inputs at its sample time (one doStep of dt between rows):
    the bit estimates (rows x 4), valid and estimate_time; read at the row's time, or with ``read_after_step``
    after the step (as a master that reads outputs after stepping: the held input then is the newest sample too).
    """
    directory = unzipped(fmu, tmp_path)
    if fmi_version == 2:
        slave = open_slave(directory, initialize=False)
        fmu_, vr = slave.fmu, slave.vr
        fmu_.setupExperiment(startTime=0.0)
        fmu_.enterInitializationMode()
        fmu_.exitInitializationMode()
        get_real, get_bool, set_real = fmu_.getReal, fmu_.getBoolean, fmu_.setReal
    else:
        slave = open_fmi3(fmu, directory)
        fmu_, vr = slave.fmu, slave.vr
        fmu_.enterInitializationMode(startTime=0.0)
        fmu_.exitInitializationMode()
        get_real, get_bool, set_real = fmu_.getFloat64, fmu_.getBoolean, fmu_.setFloat64
    top, bit = [vr[n] for n in TOP], [vr[n] for n in BIT]
    energy = [vr[n] for n in ("intrinsic_energy_estimate", "intrinsic_energy_valid")]
    estimates, valid, times, rock = [], [], [], []
    for k, row in enumerate(inputs):
        set_real(top, list(map(float, row)))
        if read_after_step:
            fmu_.doStep(k * dt, dt)
        estimates.append(get_real(bit))
        valid.append(get_bool([vr["valid"]])[0])
        times.append(get_real([vr["estimate_time"]])[0])
        rock.append((get_real(energy[:1])[0], get_bool(energy[1:])[0]))
        if not read_after_step:
            fmu_.doStep(k * dt, dt)
    fmu_.terminate()
    fmu_.freeInstance()
    return {
        "estimates": np.array(estimates),
        "valid": np.array(valid, bool),
        "estimate_time": np.array(times),
        "intrinsic_energy": np.array([e for e, _ in rock]),
        "intrinsic_energy_valid": np.array([ok for _, ok in rock], bool),
    }


def max_relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / max |b| per column, the largest over the columns."""
    return float(np.max(np.max(np.abs(a - b), axis=0) / np.max(np.abs(b), axis=0)))
