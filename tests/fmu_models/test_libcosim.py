"""A second, independent FMI importer (libcosim, the Open Simulation Platform's
co-simulation library) runs the same .fmu and gets the same outputs as fmpy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from figures import report

from fmu_harness import open_slave, run

libcosim = pytest.importorskip("libcosimpy.CosimExecution")

STEP = 1e-3
DURATION = 3.0
OUTPUTS = ("top_velocity", "bit_force", "bit_velocity", "weight_on_bit")


def top_force(t: float) -> float:
    return -855e3 + 10e3 * math.sin(2 * math.pi * 1.0 * t)


def run_libcosim(fmu_path, vr) -> np.ndarray:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    execution = CosimExecution.from_step_size(step_size=int(round(STEP * 1e9)))  # nanoseconds
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="drillstring"))
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    rows = []
    for i in range(int(round(DURATION / STEP))):
        override.slave_real_values(index, [vr["top_force"]], [top_force(i * STEP)])
        assert execution.step(1)
        rows.append(observer.last_real_values(index, [vr[name] for name in OUTPUTS]))
    return np.array(rows)


def test_libcosim_matches_fmpy(fmu_path, fmu_dir):
    slave = open_slave(fmu_dir)
    fmpy_rows = run(slave, top_force, DURATION, STEP, outputs=OUTPUTS)[:, 1:]
    slave.fmu.terminate()
    slave.fmu.freeInstance()
    cosim_rows = run_libcosim(fmu_path, slave.vr)
    scale = np.max(np.abs(fmpy_rows), axis=0)
    difference = np.max(np.abs(cosim_rows - fmpy_rows), axis=0) / scale
    report("libcosim vs fmpy, max relative difference per output:", dict(zip(OUTPUTS, difference)))
    assert np.all(difference <= 1e-9)
