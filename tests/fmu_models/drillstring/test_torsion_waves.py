"""Torsional waves (paper section 7.2): a pulse of the top drive's speed reaches the bit after the
torsional travel time sum L_i / sqrt(G_i / rho_i), and rings in the collars with their round trip."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from figures import report
from scipy.signal import find_peaks

from estimators.well import Bha
from fmu_harness import TORSION_OUTPUTS, columns, open_slave, run, torsion_start_values
from scenario_helpers import paper_well

SPEED, PULSE, CENTRE, WIDTH = 6.0, 0.5, 0.2, 0.01  # rad/s, rad/s, s, s
BHA_INERTIA = 10.0  # kg m^2: a light BHA, so that its own delay I_b / Zt is small


def test_a_speed_pulse_reaches_the_bit_after_the_torsional_travel_time(fmu_dir):
    well = paper_well()
    well = dataclasses.replace(
        well,
        sections=tuple(dataclasses.replace(s, torsional_damping=0.0) for s in well.sections),
        bha=Bha(well.bha.mass, BHA_INERTIA),
    )
    # From the paper's numbers alone: G = E / 2.6, c_t = sqrt(G / rho); J of the collars' tube.
    pipe_speed, collar_speed = math.sqrt(2.0e11 / 2.6 / 8000.0), math.sqrt(2.5e11 / 2.6 / 8500.0)
    travel = 1750.0 / pipe_speed + 250.0 / collar_speed
    collar_impedance = well.sections[1].polar_moment * math.sqrt(2.5e11 / 2.6 * 8500.0)
    values = torsion_start_values(well, speed=SPEED, inertia=10.0, kp=1e5, ki=1e3) | {"cells": 2000}
    slave = open_slave(fmu_dir, values)
    (dt,) = slave.get("time_step")
    (reported,) = slave.get("torsional_travel_time")
    rows = columns(
        run(
            slave,
            lambda t: -855e3,
            2.0,
            dt,
            outputs=TORSION_OUTPUTS,
            speed=lambda t: SPEED + PULSE * math.exp(-(((t - CENTRE) / WIDTH) ** 2)),
        )
    )
    slave.fmu.freeInstance()
    t, top, bit = rows["t"], rows["top_angular_velocity"] - SPEED, rows["bit_angular_velocity"] - SPEED
    top_peak = t[np.argmax(top)]
    peaks, _ = find_peaks(bit, height=0.2 * np.max(bit))
    arrival, echo = t[peaks[0]] - top_peak, t[peaks[1]] - t[peaks[0]]
    # The BHA's inertia on the collars' impedance delays the bit by about tau = I_b / Zt (a first-order
    # lag, 2 Zt / (Zt + s I_b)) and its reflection by about 2 tau ((Zt - s I_b) / (Zt + s I_b)).
    lag = BHA_INERTIA / collar_impedance
    report(
        f"torsional travel time {travel:.6f} s (FMU {reported:.6f} s); pulse arrival {arrival:.6f} s, "
        f"lag of the BHA {lag:.2e} s, dt {dt:.2e} s; collar echo {echo:.6f} s vs {500.0 / collar_speed:.6f} s"
    )
    assert reported == travel
    assert abs(arrival - travel) <= lag + 2 * dt
    assert abs(echo - 500.0 / collar_speed) <= 2 * lag + 2 * dt
    assert np.max(bit) == bit[peaks[0]]  # the first arrival is the strongest: no earlier, faster wave
