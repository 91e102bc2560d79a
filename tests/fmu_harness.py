"""Test helpers that drive the DrillString FMU through fmpy's FMU2Slave.

Kept apart from the tests so each test file reads as the behaviour it checks.
"""

from __future__ import annotations

import ctypes
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

from cosim.run.plant import default_fmu, well_parameters

_libc = ctypes.CDLL(None)
_calloc = _libc.calloc
_calloc.restype = ctypes.c_void_p
_calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_free = _libc.free
_free.argtypes = [ctypes.c_void_p]


def build_cached_fmu() -> Path:
    """The default FMU: the paper's case as its start values (cosim.run.plant.default_fmu)."""
    return default_fmu()


@dataclass
class Slave:
    """An instantiated DrillString slave plus the messages its logger received."""

    fmu: FMU2Slave
    vr: dict[str, int]
    messages: list[tuple[int, str]] = field(default_factory=list)
    types: dict[str, str] = field(default_factory=dict)
    _callbacks: object = None  # kept alive as long as the instance

    def set_values(self, values: dict[str, float | int | bool]) -> None:
        for name, value in values.items():
            kind = self.types[name]
            if kind == "Real":
                self.fmu.setReal([self.vr[name]], [float(value)])
            elif kind == "Integer":
                self.fmu.setInteger([self.vr[name]], [int(value)])
            else:
                self.fmu.setBoolean([self.vr[name]], [bool(value)])

    def get(self, *names: str) -> list[float]:
        return self.fmu.getReal([self.vr[n] for n in names])

    def errors(self) -> str:
        """Every message logged with status fmi2Error or worse."""
        return "\n".join(text for status, text in self.messages if status >= 3)


def open_slave(
    fmu_dir: Path,
    start_values: dict | None = None,
    initialize: bool = True,
    start_time: float = 0.0,
    stop_time: float | None = None,
    logging_on: bool = False,
) -> Slave:
    md = read_model_description(str(fmu_dir))
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=str(fmu_dir), modelIdentifier=md.coSimulation.modelIdentifier, instanceName="test"
    )
    messages: list[tuple[int, str]] = []

    def logger(env, instance, status, category, message):
        messages.append((status, message.decode(errors="replace")))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_free)
    addLoggerProxy(ctypes.byref(callbacks))
    fmu.instantiate(callbacks=callbacks, loggingOn=logging_on)
    slave = Slave(
        fmu,
        {v.name: v.valueReference for v in md.modelVariables},
        messages,
        {v.name: v.type for v in md.modelVariables},
        callbacks,
    )
    if initialize:
        fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        fmu.enterInitializationMode()
        slave.set_values(start_values or {})
        fmu.exitInitializationMode()
    elif start_values:
        slave.set_values(start_values)
    return slave


OUTPUTS = (
    "top_velocity",
    "top_force_applied",
    "bit_force",
    "bit_velocity",
    "weight_on_bit",
    "depth_of_cut",
    "string_kinetic_energy",
    "string_strain_energy",
)


def run(
    slave: Slave,
    top_force,
    duration: float,
    step: float,
    outputs=OUTPUTS,
    t0: float = 0.0,
    derivatives=None,
    speed=None,
) -> np.ndarray:
    """Step the slave with top_force(t) (and, given, the top drive's speed(t)) set at each
    communication point, held over the step or, with ``derivatives`` (t -> [d top_force/dt,
    d2 top_force/dt2, ...]), extrapolated with them (fmi2SetRealInputDerivatives); rows of
    (t, outputs...) from t0 + step on."""
    n = int(round(duration / step))
    vr_out = [slave.vr[o] for o in outputs]
    vr_in = [slave.vr["top_force"]]
    rows = np.empty((n, 1 + len(outputs)))
    for i in range(n):
        t = t0 + i * step
        slave.fmu.setReal(vr_in, [float(top_force(t))])
        if speed is not None:
            slave.fmu.setReal([slave.vr["top_drive_speed"]], [float(speed(t))])
        if derivatives is not None:
            values = [float(d) for d in derivatives(t)]
            slave.fmu.setRealInputDerivatives(vr_in * len(values), list(range(1, len(values) + 1)), values)
        slave.fmu.doStep(t, step)
        rows[i, 0] = t0 + (i + 1) * step
        rows[i, 1:] = slave.fmu.getReal(vr_out)
    return rows


def lookahead_run(slave: Slave, top_force, duration: float, outputs=OUTPUTS) -> np.ndarray:
    """The scheme driven by the continuous input: one communication step per internal step dt
    (the FMU's time_step), the input of the step from t_k set to top_force(t_k + dt), the time
    at which the internal step applies it (model.c). Rows of (t_k, outputs...) from t = 0 on."""
    (dt,) = slave.get("time_step")
    n = int(np.ceil(duration / dt)) + 1
    vr_out = [slave.vr[o] for o in outputs]
    vr_in = [slave.vr["top_force"]]
    rows = np.empty((n + 1, 1 + len(outputs)))
    rows[0, 0], rows[0, 1:] = 0.0, slave.fmu.getReal(vr_out)
    for k in range(n):
        slave.fmu.setReal(vr_in, [float(top_force((k + 1) * dt))])
        slave.fmu.doStep(k * dt, dt)
        rows[k + 1, 0] = (k + 1) * dt
        rows[k + 1, 1:] = slave.fmu.getReal(vr_out)
    return rows


def grid_nodes(slave: Slave, well, cells: str = "cells") -> tuple[np.ndarray, np.ndarray]:
    """Node depths (m) and section index of each node, from the FMU's section[i].cells (the axial
    grid; ``cells="torsional_cells"``: the torsional grid's section[i].torsional_cells): uniform
    cells in each section, a junction node once per side."""
    xs, owner = [], []
    for i, (section, x0) in enumerate(zip(well.sections, well.edges[:-1])):
        (n,) = slave.fmu.getInteger([slave.vr[f"section[{i + 1}].{cells}"]])
        xs.append(x0 + section.length * np.arange(n + 1) / n)
        owner.append(np.full(n + 1, i))
    return np.concatenate(xs), np.concatenate(owner)


def state_profiles(slave: Slave, well) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x (m), v (m/s), w (N) along the string, decoded from the FMU's serialized state.

    The serialized layout (fmu_models/slave_state.c) ends with the invariants P and M of w~ = w - W_g,
    n_nodes doubles each (v = (P + M)/2, w = Z (P - M)/2 + W_g(x)), and an 8-byte checksum.
    """
    x, owner = grid_nodes(slave, well)
    state = slave.fmu.getFMUState()
    data = bytes(slave.fmu.serializeFMUState(state))
    slave.fmu.freeFMUState(state)
    invariants = np.frombuffer(data[len(data) - 8 - 16 * len(x) : len(data) - 8], dtype=np.float64)
    P, M = invariants[: len(x)], invariants[len(x) :]
    Z = np.array([s.impedance for s in well.sections])[owner]
    return x, 0.5 * (P + M), 0.5 * Z * (P - M) + well.gravity_load(x)


def torsion_profiles(slave: Slave, well) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x (m) of the torsional grid's nodes, Omega (rad/s), tau (N m) there, from the serialized state:
    its model arrays end with the torsional invariants Pt, Mt (at the torsional nodes) before P, M (at
    the axial nodes; fmu_models/drillstring/model.h), then the 8-byte checksum; Omega = (Pt + Mt)/2,
    tau = Zt (Pt - Mt)/2."""
    x, owner = grid_nodes(slave, well, "torsional_cells")
    axial = 16 * len(grid_nodes(slave, well)[0])
    state = slave.fmu.getFMUState()
    data = bytes(slave.fmu.serializeFMUState(state))
    slave.fmu.freeFMUState(state)
    invariants = np.frombuffer(data[len(data) - 8 - axial - 16 * len(x) : len(data) - 8 - axial], dtype=np.float64)
    Pt, Mt = invariants[: len(x)], invariants[len(x) :]
    Zt = np.array([s.torsional_impedance for s in well.sections])[owner]
    return x, 0.5 * (Pt + Mt), 0.5 * Zt * (Pt - Mt)


def three_section_well():
    """A second well unlike the paper's: three sections, a different survey, BHA and bit."""
    from estimators.well import Bha, Bit, Section, Survey, Well

    return Well(
        sections=(
            Section("pipe", 2200.0, 2.1e11, 7850.0, 3.2e-3, 0.2),
            Section("heavy weight", 300.0, 2.1e11, 7850.0, 9.0e-3, 0.25),
            Section("collars", 150.0, 2.1e11, 7850.0, 3.5e-2, 0.3),
        ),
        survey=Survey.from_degrees([0, 500, 1400, 1900, 2650], [0, 0, 35, 48, 52]),
        bha=Bha(20000.0),
        bit=Bit(0.108, 0.7, 50e3, 6.0),
        mud_density=1300.0,
    )


# ---- The serialized FMU state, decoded independently of the C code (fmu_models/slave_state.c,
# "Serialized FMU states"): fields in native byte order, no padding, FNV-1a checksum last.

ST_INSTANTIATED, ST_INIT_MODE, ST_STEP, ST_TERMINATED, ST_ERROR = 1, 2, 4, 8, 16


def fnv1a(data: bytes) -> int:
    value = 14695981039346656037
    for byte in data:
        value = ((value ^ byte) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return value


def state_fields(md) -> list[tuple[str, str]]:
    """(name, struct format) of every field of the DrillString FMU's serialized state but the
    arrays and the checksum, for the FMU whose model description is ``md``."""
    kinds = [v.type for v in md.modelVariables if v.name != "time"]
    counts = {k: kinds.count(k) for k in ("Real", "Integer", "Boolean")}
    real_inputs = sum(v.type == "Real" and v.causality == "input" for v in md.modelVariables)
    return [
        ("magic", "I"),
        ("version", "I"),
        ("fingerprint", "16s"),
        ("size", "Q"),
        ("state", "i"),
        ("reals", f"{counts['Real']}d"),
        ("integers", f"{counts['Integer']}i"),
        ("booleans", f"{counts['Boolean']}i"),
        ("inputs", f"{5 * real_inputs}d"),  # per input: slope, curvature, anchor, since, carried
        ("start_time", "d"),
        ("stop_time", "d"),
        ("time", "d"),
        ("stop_time_defined", "i"),
        ("steps", "q"),
        ("initialized", "i"),
        ("lengths", f"{state_array_count()}Q"),
    ]


def state_array_count() -> int:
    """How many state arrays the model has: the entries of model.h's enum before MODEL_STATE_ARRAYS."""
    header = (Path(__file__).parents[1] / "fmu_models" / "drillstring" / "model.h").read_text()
    body = header[header.index("MODEL_STATE_SCALARS") : header.index("MODEL_STATE_ARRAYS\n")]
    return body.count("MODEL_STATE_")


def _is_array(fmt: str) -> bool:
    return fmt[0].isdigit() and not fmt.endswith("s")


def decode_state(md, data: bytes) -> dict:
    """The fields of a serialized state (tuples for arrays), its model arrays ("values") and checksum."""
    out, at = {}, 0
    for name, fmt in state_fields(md):
        values = struct.unpack_from("=" + fmt, data, at)
        out[name] = values if _is_array(fmt) else values[0]
        at += struct.calcsize("=" + fmt)
    n = sum(out["lengths"])
    out["values"] = struct.unpack_from(f"={n}d", data, at)
    out["checksum"] = struct.unpack_from("=Q", data, at + 8 * n)[0]
    return out


def encode_state(md, fields: dict, seal: bool = True) -> bytes:
    """The bytes of ``fields`` (as decode_state gives them); ``seal``: with the size and the
    checksum made to fit, so that only the checks of the fields themselves can refuse it."""
    fields = dict(fields)
    layout = state_fields(md)
    if seal:
        fixed = sum(struct.calcsize("=" + fmt) for _, fmt in layout)
        fields["size"] = fixed + 8 * len(fields["values"]) + 8
    data = b"".join(
        struct.pack("=" + fmt, *(fields[name] if _is_array(fmt) else (fields[name],))) for name, fmt in layout
    )
    data += struct.pack(f"={len(fields['values'])}d", *fields["values"])
    return data + struct.pack("=Q", fnv1a(data) if seal else fields["checksum"])


#: The outputs of the torsion tests.
TORSION_OUTPUTS = (
    "top_velocity",
    "top_force_applied",
    "bit_force",
    "bit_velocity",
    "weight_on_bit",
    "top_torque",
    "top_angular_velocity",
    "bit_torque",
    "bit_angular_velocity",
    "torque_on_bit",
    "bit_on_bottom",
    "string_kinetic_energy",
    "string_strain_energy",
    "damping_dissipation",
    "side_friction_dissipation",
    "bit_dissipation",
)


def torsion_start_values(well, *, speed: float, inertia: float = 2000.0, kp: float = 1e4, ki: float = 1e4) -> dict:
    """Start values of a Well with torsion on: a top drive (inertia kg m^2, PI gains kp N m s/rad,
    ki N m/rad) and its setpoint speed (rad/s)."""
    return well_parameters(well) | {
        "torsion": True,
        "top_drive_speed": speed,
        "top_drive_inertia": inertia,
        "top_drive_kp": kp,
        "top_drive_ki": ki,
    }


def columns(rows: np.ndarray, outputs=TORSION_OUTPUTS) -> dict[str, np.ndarray]:
    """The rows of :func:`run` by name: t and each output."""
    return {name: rows[:, k] for k, name in enumerate(("t", *outputs))}
