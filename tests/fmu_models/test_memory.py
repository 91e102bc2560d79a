"""No memory growth: 1000 instantiate/initialize/free cycles, 10^6 doSteps, and 10^4
FMU-state save/free cycles leave the process's resident memory where it was, and every
call in them returns fmi2OK. (Under AddressSanitizer, which keeps freed memory in
quarantine, resident memory says nothing: ASan checks the memory itself there.)"""

from __future__ import annotations

import math
import os

import pytest
from figures import report

from fmu_harness import open_slave

pytestmark = pytest.mark.skipif(
    os.environ.get("DRILLCOSIM_SANITIZE") == "1",
    reason="ASan's quarantine holds freed memory: resident memory is not a measure there",
)

PAGE = os.sysconf("SC_PAGE_SIZE")
FMI2_OK = 0
ALLOWED_GROWTH = 1 << 20  # bytes; one leaked 500-cell grid per cycle would be ~16 kB x 1000


def resident_bytes() -> int:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * PAGE


def cycle(slave) -> None:
    """One fmi2Instantiate ... fmi2FreeInstance cycle with a grid allocated, on the loaded library."""
    dll = slave.fmu.dll  # the raw functions: their status is returned, not turned into exceptions
    component = dll.fmi2Instantiate(b"cycle", 1, slave.fmu.guid.encode(), b"", slave.fmu.callbacks, 0, 0)
    assert component
    assert dll.fmi2SetupExperiment(component, 0, 0.0, 0.0, 0, 0.0) == FMI2_OK
    assert dll.fmi2EnterInitializationMode(component) == FMI2_OK
    assert dll.fmi2ExitInitializationMode(component) == FMI2_OK
    assert dll.fmi2DoStep(component, 0.0, 1e-3, 1) == FMI2_OK
    dll.fmi2FreeInstance(component)


def test_instantiate_free_cycles_do_not_grow_memory(fmu_dir):
    slave = open_slave(fmu_dir)  # keeps the library loaded and its callbacks alive
    for _ in range(100):
        cycle(slave)
    before = resident_bytes()
    for _ in range(1000):
        cycle(slave)
    growth = resident_bytes() - before
    report(f"resident memory growth over 1000 cycles: {growth / 1024:.0f} kB")
    assert growth < ALLOWED_GROWTH


def test_a_million_steps_do_not_grow_memory(fmu_dir):
    slave = open_slave(fmu_dir, {"cells": 50})
    do_step, component = slave.fmu.dll.fmi2DoStep, slave.fmu.component
    vr = [slave.vr["bit_force"]]
    h = 1e-3
    failed = sum(do_step(component, i * h, h, 1) != FMI2_OK for i in range(100_000))
    before = resident_bytes()
    for i in range(100_000, 1_000_000):
        failed += do_step(component, i * h, h, 1) != FMI2_OK
        if i % 1000 == 0:
            slave.fmu.getReal(vr)
    growth = resident_bytes() - before
    assert failed == 0
    report(f"resident memory growth over 900000 steps: {growth / 1024:.0f} kB")
    assert growth < ALLOWED_GROWTH
    assert math.isfinite(slave.fmu.getReal(vr)[0])


def test_state_save_free_cycles_do_not_grow_memory(fmu_dir):
    slave = open_slave(fmu_dir)
    for _ in range(1000):
        slave.fmu.freeFMUState(slave.fmu.getFMUState())
    before = resident_bytes()
    for _ in range(10_000):
        state = slave.fmu.getFMUState()
        slave.fmu.setFMUState(state)
        slave.fmu.freeFMUState(state)
    growth = resident_bytes() - before
    report(f"resident memory growth over 10000 state cycles: {growth / 1024:.0f} kB")
    assert growth < ALLOWED_GROWTH
