"""Fuzzing of the DrillString FMU (FMI 2), meant to run in a subprocess so that a crash is
a failed test, not a dead test runner (tests/fmu_models/test_fuzz.py):

    python fmu_fuzz.py states|calls FMU_DIR SEED CASES

prints one JSON object: the count of each outcome and the violations found, each a
string naming the case. A violation is an fmi2Error without a logged message, or an
output returned with fmi2OK that is not finite; a crash is the process dying.

``states``: random byte flips, truncations and extensions of serialized states, as they
are (the checksum refuses them) and "sealed" with their size and checksum made to fit
(the field checks must refuse them, or they are valid states that then run), and random
fields set to extreme values; each accepted state is restored and stepped.
``calls``: random sequences of FMI calls, in and out of order, with parameters and inputs
drawn from extreme values (NaN, Inf, 0, negative, huge, subnormal) and plausible ones.
"""

from __future__ import annotations

import ctypes
import json
import math
import random
import struct
import sys
from pathlib import Path

# the helpers beside this file, and the repository: tests/ holds folders named like its packages
# (tests/cosim/...), which would otherwise be imported as namespace packages in their place
sys.path[:0] = [str(Path(__file__).resolve().parent), str(Path(__file__).resolve().parents[1])]

from fmpy import read_model_description  # noqa: E402

from fmu_harness import decode_state, encode_state, fnv1a, open_slave, run  # noqa: E402

SIZE_OFFSET = 24  # magic, version, fingerprint (fmu_models/slave_state.c, "Serialized FMU states")
EXTREME_REALS = (math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 5e-324, 1e-300, 1e300, -1e300, 1.7976931348623157e308)
EXTREME_INTS = (-1, 0, 1, 2, 8, 9, 64, 65, 200_000, 200_001, 2**31 - 1, -(2**31))
STEP_SIZES = (1e-4, 1e-3, 0.0, -1e-3, math.nan, math.inf, -math.inf, 1e300, 1e20, 5e-324, 1e-300)
FMI2_LAST_SUCCESSFUL_TIME = 2


class Instance:
    """One FMI 2 instance on the raw functions of the loaded library, counting problems."""

    def __init__(self, slave, md):
        self.fmu, self.dll, self.md = slave.fmu, slave.fmu.dll, md
        self.messages = slave.messages
        self.component = None
        self.violations: list[str] = []
        self.case = ""

    def call(self, name: str, *args) -> int:
        before = len(self.messages)
        status = getattr(self.dll, name)(self.component, *args)
        if status >= 3 and not any(s >= 3 for s, _ in self.messages[before:]):
            self.violations.append(f"{self.case}: {name} returned {status} without a logged message")
        return status

    def reals_finite(self, where: str) -> None:
        vrs = [v.valueReference for v in self.md.modelVariables if v.type == "Real"]
        values = (ctypes.c_double * len(vrs))()
        if self.call("fmi2GetReal", (ctypes.c_uint * len(vrs))(*vrs), len(vrs), values) == 0:
            bad = [
                v.name
                for v, x in zip((v for v in self.md.modelVariables if v.type == "Real"), values)
                if not math.isfinite(x)
            ]
            if bad:
                self.violations.append(f"{self.case} ({where}): fmi2GetReal returned OK with non-finite {bad}")

    def time(self) -> float:
        t = ctypes.c_double(0.0)
        self.call("fmi2GetRealStatus", FMI2_LAST_SUCCESSFUL_TIME, ctypes.byref(t))
        return t.value


def _open(fmu_dir: str, values: dict | None = None):
    md = read_model_description(fmu_dir)
    return open_slave(Path(fmu_dir), values or {}), md


def _seal(data: bytes) -> bytes:
    """data with its size field and checksum made to fit (when it is long enough to have them)."""
    if len(data) < SIZE_OFFSET + 16:
        return data
    data = data[:SIZE_OFFSET] + struct.pack("=Q", len(data)) + data[SIZE_OFFSET + 8 :]
    return data[:-8] + struct.pack("=Q", fnv1a(data[:-8]))


def _mutate(rng: random.Random, md, data: bytes) -> tuple[str, bytes]:
    kind = rng.choice(("flip", "truncate", "extend", "sealed flip", "sealed truncate", "sealed extend", "field"))
    if kind == "field":
        fields = decode_state(md, data)
        name = rng.choice([n for n in fields if n not in ("magic", "size", "checksum")])
        value = fields[name]
        if isinstance(value, tuple):
            if not value:
                return kind, data
            items = list(value)
            i = rng.randrange(len(items))
            items[i] = rng.choice(EXTREME_REALS) if isinstance(items[i], float) else rng.choice(EXTREME_INTS)
            fields[name] = tuple(items) if name != "lengths" else tuple(abs(x) for x in items)
        elif isinstance(value, float):
            fields[name] = rng.choice(EXTREME_REALS)
        elif isinstance(value, bytes):
            fields[name] = bytes(rng.randrange(256) for _ in value)
        else:
            fields[name] = rng.choice(EXTREME_INTS) % 2**32 if name == "version" else rng.choice(EXTREME_INTS)
        try:
            return f"field {name}", encode_state(md, fields)
        except struct.error:  # a length the test cannot pack: not a case
            return kind, data
    mutated = bytearray(data)
    if kind.endswith("flip"):
        for _ in range(rng.randint(1, 8)):
            mutated[rng.randrange(len(mutated))] ^= rng.randint(1, 255)
    elif kind.endswith("truncate"):
        mutated = mutated[: rng.randrange(len(mutated))]
    else:
        mutated += bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))
    return kind, _seal(bytes(mutated)) if kind.startswith("sealed") else bytes(mutated)


def fuzz_states(fmu_dir: str, seed: int, cases: int) -> dict:
    slave, md = _open(fmu_dir, {"cells": 60})
    run(slave, lambda t: -855e3 + 4e3 * math.sin(2 * math.pi * t), 0.2, 1e-3)
    vr = [slave.vr["top_force"]]
    slave.fmu.setRealInputDerivatives(vr, [1], [1e3])
    bases = [bytes(slave.fmu.serializeFMUState(slave.fmu.getFMUState()))]
    slave.fmu.reset()  # instantiated: a state with no model (one slave: fmpy's logger proxy serves the last one)
    bases.append(bytes(slave.fmu.serializeFMUState(slave.fmu.getFMUState())))
    instance = Instance(slave, md)
    instance.component = slave.fmu.component
    rng = random.Random(seed)
    counts: dict[str, int] = {}
    for case in range(cases):
        kind, data = _mutate(rng, md, rng.choice(bases))
        instance.case = f"state case {case} ({kind})"
        state = ctypes.c_void_p()
        buffer = (ctypes.c_char * max(len(data), 1)).from_buffer_copy(data or b"\0")
        outcome = "refused"
        if instance.call("fmi2DeSerializeFMUstate", buffer, len(data), ctypes.byref(state)) == 0:
            outcome = "accepted, set refused"
            if instance.call("fmi2SetFMUstate", state) == 0:
                outcome = "accepted, step refused"
                if instance.call("fmi2DoStep", ctypes.c_double(instance.time()), ctypes.c_double(1e-3), 1) == 0:
                    outcome = "accepted and stepped"
                instance.reals_finite("after restoring")
            instance.call("fmi2FreeFMUstate", ctypes.byref(state))
        counts[outcome] = counts.get(outcome, 0) + 1
    return {"counts": counts, "violations": instance.violations}


def _plausible(rng: random.Random, start: float) -> float:
    return (start if start else 1.0) * rng.uniform(0.5, 2.0) * rng.choice((1, 1, 1, -1))


def fuzz_calls(fmu_dir: str, seed: int, cases: int) -> dict:
    slave, md = _open(fmu_dir)
    slave.fmu.dll.fmi2FreeInstance(slave.fmu.component)  # the library stays loaded; each case makes its own
    instance = Instance(slave, md)
    reals = [v for v in md.modelVariables if v.type == "Real"]
    integers = [v for v in md.modelVariables if v.type == "Integer"]
    booleans = [v for v in md.modelVariables if v.type == "Boolean"]
    rng = random.Random(seed)
    counts: dict[str, int] = {}

    def real_value(v):
        return rng.choice(EXTREME_REALS) if rng.random() < 0.4 or v.start is None else _plausible(rng, float(v.start))

    def vr_of(variables):
        return rng.choice(variables).valueReference if rng.random() < 0.95 else rng.choice((999, 2**32 - 1, 1500))

    def op_set_real():
        v = rng.choice(reals)
        return instance.call("fmi2SetReal", (ctypes.c_uint * 1)(vr_of(reals)), 1, (ctypes.c_double * 1)(real_value(v)))

    def op_set_integer():
        value = rng.choice(EXTREME_INTS) if rng.random() < 0.5 else rng.randint(1, 700)
        return instance.call("fmi2SetInteger", (ctypes.c_uint * 1)(vr_of(integers)), 1, (ctypes.c_int * 1)(value))

    def op_set_boolean():
        return instance.call(
            "fmi2SetBoolean", (ctypes.c_uint * 1)(vr_of(booleans)), 1, (ctypes.c_int * 1)(rng.choice((0, 1, 2, -1)))
        )

    def op_derivative():
        return instance.call(
            "fmi2SetRealInputDerivatives",
            (ctypes.c_uint * 1)(vr_of(reals)),
            1,
            (ctypes.c_int * 1)(rng.choice((-1, 0, 1, 2, 3))),
            (ctypes.c_double * 1)(rng.choice(EXTREME_REALS + (1e3, -1e4))),
        )

    def op_setup():
        times = (0.0, 1.0, -5.0, math.nan, math.inf, 1e300)
        return instance.call(
            "fmi2SetupExperiment",
            rng.randint(0, 1),
            ctypes.c_double(1e-6),
            ctypes.c_double(rng.choice(times)),
            rng.randint(0, 1),
            ctypes.c_double(rng.choice(times + (0.01, 10.0))),
        )

    def op_step():
        t = instance.time() if rng.random() < 0.8 else rng.choice((0.0, -1.0, 1e300, math.nan))
        return instance.call("fmi2DoStep", ctypes.c_double(t), ctypes.c_double(rng.choice(STEP_SIZES)), 1)

    def op_get_real():
        instance.reals_finite("getReal")
        return 0

    def op_get_others():
        values = (ctypes.c_int * 1)()
        instance.call("fmi2GetInteger", (ctypes.c_uint * 1)(vr_of(integers)), 1, values)
        return instance.call("fmi2GetBoolean", (ctypes.c_uint * 1)(vr_of(booleans)), 1, values)

    def op_null_pointer():
        return instance.call(rng.choice(("fmi2GetReal", "fmi2SetReal")), None, 1, None)

    def op_state():
        state = ctypes.c_void_p()
        if instance.call("fmi2GetFMUstate", ctypes.byref(state)) != 0:
            return 3
        size = ctypes.c_size_t()
        instance.call("fmi2SerializedFMUstateSize", state, ctypes.byref(size))
        buffer = (ctypes.c_char * max(size.value, 1))()
        instance.call("fmi2SerializeFMUstate", state, buffer, size)
        copy = ctypes.c_void_p()
        if instance.call("fmi2DeSerializeFMUstate", buffer, size, ctypes.byref(copy)) == 0:
            instance.call("fmi2SetFMUstate", copy)
            instance.call("fmi2FreeFMUstate", ctypes.byref(copy))
        return instance.call("fmi2FreeFMUstate", ctypes.byref(state))

    def plain(name):
        def operation():
            return instance.call(name)

        operation.__name__ = name
        return operation

    operations = (
        [op_set_real] * 6
        + [op_set_integer] * 2
        + [op_set_boolean, op_derivative, op_setup, op_get_others, op_null_pointer, op_state]
        + [op_step] * 4
        + [op_get_real] * 3
        + [
            plain(n)
            for n in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset")
        ]
        + [plain("fmi2EnterInitializationMode"), plain("fmi2ExitInitializationMode")]
    )
    guid = md.guid.encode()
    resources = (Path(fmu_dir) / "resources").as_uri().encode()  # read by a model that has resources
    for case in range(cases):
        instance.case = f"call case {case}"
        component = slave.fmu.dll.fmi2Instantiate(b"fuzz", 1, guid, resources, slave.fmu.callbacks, 0, 0)
        if not component:
            instance.violations.append(f"{instance.case}: fmi2Instantiate failed")
            continue
        instance.component = component
        if rng.random() < 0.7:  # most cases start from a valid initialization, so that steps happen
            instance.call("fmi2SetupExperiment", 0, ctypes.c_double(0), ctypes.c_double(0), 0, ctypes.c_double(0))
            instance.call("fmi2EnterInitializationMode")
        for step in range(rng.randint(5, 30)):
            operation = rng.choice(operations)
            instance.case = f"call case {case} op {step} ({operation.__name__})"
            status = operation()
            key = f"{operation.__name__} {'ok' if status == 0 else 'refused'}"
            counts[key] = counts.get(key, 0) + 1
        instance.reals_finite("end of case")
        slave.fmu.fmi2FreeInstance(component)
    return {"counts": counts, "violations": instance.violations}


if __name__ == "__main__":
    mode, fmu_dir, seed, cases = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    result = (fuzz_states if mode == "states" else fuzz_calls)(fmu_dir, seed, cases)
    print(json.dumps(result))
