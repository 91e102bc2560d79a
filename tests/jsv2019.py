"""The JSV 2019 model (Aarsnes and van de Wouw, "Axial and torsional self-excited vibrations of a
distributed drill-string", J. Sound Vib. 2019) in our FMU, its stored records, and the limit-cycle
figures both are compared by.

The records in ``tests/data/jsv2019/`` come from their MIT-licensed MATLAB code (ulfjakob/
AxialTorsionalDrillString, ``Coupled/``) run in Octave by ``benchmarks/jsv2019_driver.m``
(``benchmarks/jsv2019_records.py`` regenerates them; the README there gives the provenance). Both
sides run the same case: their ``Coupled/parameters.m`` (one 2000 m pipe section, no gravity, a
massless bit, their damping, their bit law with N = 4 blades), imposed top speeds V0 = 30 m/h and
omega0 = 20 or 60 rpm, starting in the steady drilling state and kicked by the top drive turning 10 %
faster for the first 0.3 s. Sign conventions as in the FMU: velocities positive downward and in the
drilling direction, forces positive in compression.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

RECORDS = Path(__file__).resolve().parent / "data" / "jsv2019" / "records.npz"

#: Their Coupled/parameters.m, SI units: pipe radii (m), moduli (Pa), density (kg/m3), length (m).
OUTER_RADIUS, INNER_RADIUS = 0.0635, 0.0540
YOUNGS_MODULUS, SHEAR_MODULUS, DENSITY, LENGTH = 200e9, 77e9, 8e3, 2000.0
AREA = math.pi * (OUTER_RADIUS**2 - INNER_RADIUS**2)
POLAR_MOMENT = math.pi / 2 * (OUTER_RADIUS**4 - INNER_RADIUS**4)
#: Their ka = kt = 1 1/s: their invariants lose dt ka (alpha + beta) = 2 ka v dt per step, so our
#: viscous damping k (term -k v of the momentum equation) is 2 ka.
DAMPING = 2 * 1.0
#: Bit: radius a (m), zeta, intrinsic specific energy eps (Pa), contact stress sigma (Pa), wear-flat
#: length l (m), geometry gamma, friction mu, blades N. Their wear-flat torque is gamma mu a W_f g, our
#: FMU's mu gamma a W_f g / 2 (Detournay's): our bit_geometry is twice their gamma.
BIT_RADIUS, BIT_ZETA, ROCK_ENERGY = 0.108, 0.6, 60e6
CONTACT_STRESS, WEAR_FLAT_LENGTH, BIT_GEOMETRY, BIT_FRICTION, BLADES = 60e6, 11e-3, 1.0, 0.6, 4
#: Their bit is massless (Mb = 0, and their transport step has no BHA inertia); our FMU needs a BHA mass
#: (kg) and inertia (kg m2) above 0: these, whose time constants against the pipe's impedances (M/Z =
#: 0.007 ms, I/Z_t = 0.03 ms) are far below any period of the case.
BHA_MASS, BHA_INERTIA = 1.0, 0.01
#: Imposed hook speed V0 (m/s): their 30 m/h.
HOOK_SPEED = 30 / 3600
#: The kick that starts the vibration: the top drive at (1 + KICK) omega0 for the first KICK_TIME s.
KICK, KICK_TIME = 0.1, 0.3
#: Their communication step p.dt (s): the records' sampling interval before decimation.
STEP = 3e-3
#: Their stick threshold: the bit counts as stuck below this angular velocity (rad/s).
STICK_SPEED = 0.1


def top_drive_speed(rpm: float) -> float:
    """omega0 (rad/s) of a top-drive speed in rpm."""
    return rpm / 60 * 2 * math.pi


def kicked_speed(rpm: float, t: float) -> float:
    """The imposed top-drive speed (rad/s) over the communication step that starts at t (s)."""
    return top_drive_speed(rpm) * (1 + KICK * (t < KICK_TIME - 1e-9))


def start_values(rpm: float, cells: int) -> dict:
    """Start values of our FMU for their case at ``rpm`` on ``cells`` cells (the variable names of
    docs/fmu.md: the regenerative bit law, a velocity top, an imposed top-drive speed)."""
    return {
        "n_sections": 1,
        "n_survey": 1,
        "cells": cells,
        "gravity": 0.0,
        "mud_density": 0.0,
        "section[1].length": LENGTH,
        "section[1].youngs_modulus": YOUNGS_MODULUS,
        "section[1].density": DENSITY,
        "section[1].area": AREA,
        "section[1].damping": DAMPING,
        "section[1].shear_modulus": SHEAR_MODULUS,
        "section[1].polar_moment": POLAR_MOMENT,
        "section[1].torsional_damping": DAMPING,
        "section[1].outer_radius": OUTER_RADIUS,
        "bha_mass": BHA_MASS,
        "bha_inertia": BHA_INERTIA,
        "torsion": True,
        "side_friction_static": 0.0,
        "side_friction_kinetic": 0.0,
        "bit_radius": BIT_RADIUS,
        "bit_zeta": BIT_ZETA,
        "rock_intrinsic_energy": ROCK_ENERGY,
        "bit_law": 1,
        "bit_blades": BLADES,
        "bit_contact_stress": CONTACT_STRESS,
        "bit_wear_flat_length": WEAR_FLAT_LENGTH,
        "bit_friction_coefficient": BIT_FRICTION,
        "bit_geometry": 2 * BIT_GEOMETRY,
        "top_boundary": 1,
        "top_velocity_setpoint": HOOK_SPEED,
        "top_drive_mode": 1,
        "top_drive_speed": top_drive_speed(rpm),
    }


def recorded_top_speeds(rpm: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The top speeds their run imposed at the record's sample times ``t`` (s): the hook speed V0 (m/s) and the
    top-drive speed (rad/s) of the communication step that ends at each sample (kicked_speed)."""
    return np.full(t.size, HOOK_SPEED), np.array([kicked_speed(rpm, time - STEP) for time in t])


def reconstruction_well(rpm: float):
    """Their case as the estimators' Well (estimators.well): one pipe section, no gravity, no mud, their damping,
    our BHA's stand-ins (BHA_MASS, BHA_INERTIA), their bit (the wear-flat weight W_f = a l sigma, mu gamma of
    Detournay's form, our bit_geometry) turning at omega0."""
    from estimators.well import Bha, Bit, Section, Survey, Well

    pipe = Section(
        "pipe",
        LENGTH,
        YOUNGS_MODULUS,
        DENSITY,
        AREA,
        DAMPING,
        shear_modulus=SHEAR_MODULUS,
        polar_moment=POLAR_MOMENT,
        torsional_damping=DAMPING,
        outer_radius=OUTER_RADIUS,
    )
    bit = Bit(
        BIT_RADIUS,
        BIT_ZETA,
        BIT_RADIUS * WEAR_FLAT_LENGTH * CONTACT_STRESS,
        top_drive_speed(rpm),
        mu_gamma=BIT_FRICTION * 2 * BIT_GEOMETRY,
    )
    return Well((pipe,), Survey((0.0,), (0.0,)), Bha(BHA_MASS, BHA_INERTIA), bit, mud_density=0.0, gravity=0.0)


#: The variables our comparison needs beyond today's FMU (the bitlaw work's agreed names).
NEW_VARIABLES = (
    "bit_law",
    "bit_blades",
    "bit_contact_stress",
    "bit_wear_flat_length",
    "bit_friction_coefficient",
    "bit_geometry",
    "top_boundary",
    "top_velocity_setpoint",
    "top_drive_mode",
)


@dataclass(frozen=True)
class Cycle:
    """Figures of one signal over a window: the dominant period (s, the autocorrelation's), the
    amplitude (max - min)/2 and the mean (the signal's unit), and the growth rate (1/s) of the
    amplitude, ln(second half's / first half's)/(half the window): 0 on a limit cycle, negative while
    the vibration decays."""

    period: float
    amplitude: float
    mean: float
    growth_rate: float


def dominant_period(t: np.ndarray, signal: np.ndarray, longest: float) -> float:
    """The lag (s) of the highest autocorrelation peak of the mean-free signal beyond its first zero,
    up to ``longest`` s, refined by a parabola through the peak and its neighbours; nan if none."""
    step = float(t[1] - t[0])
    s = signal - signal.mean()
    n = len(s)
    spectrum = np.fft.rfft(s, 2 * n)
    ac = np.fft.irfft(spectrum * np.conj(spectrum))[: min(n, int(longest / step) + 2)]
    negative = np.flatnonzero(ac < 0)
    if ac[0] <= 0 or len(negative) == 0:
        return math.nan
    k = negative[0] + int(np.argmax(ac[negative[0] : -1]))
    if k + 1 >= len(ac) or ac[k] <= 0:
        return math.nan
    left, mid, right = ac[k - 1], ac[k], ac[k + 1]
    shift = 0.5 * (left - right) / (left - 2 * mid + right) if left - 2 * mid + right != 0 else 0.0
    return (k + shift) * step


def cycle(t: np.ndarray, signal: np.ndarray, start: float, stop: float = math.inf, longest: float = 5.0) -> Cycle:
    """The :class:`Cycle` of ``signal`` over start <= t < stop (s)."""
    keep = (t >= start) & (t < stop)
    tw, sw = t[keep], signal[keep]
    half = len(sw) // 2
    first, second = np.ptp(sw[:half]) / 2, np.ptp(sw[half:]) / 2
    rate = math.log(second / first) / (tw[half] - tw[0]) if first > 0 and second > 0 else math.nan
    return Cycle(dominant_period(tw, sw, longest), float(np.ptp(sw) / 2), float(sw.mean()), rate)


def stuck_share(t: np.ndarray, omega: np.ndarray, start: float) -> float:
    """Share of the time from ``start`` (s) the bit turns slower than STICK_SPEED (their stick test)."""
    return float(np.mean(omega[t >= start] < STICK_SPEED))


def load_records() -> dict[tuple[int, int], dict[str, np.ndarray]]:
    """The stored JSV 2019 runs by (rpm, cells): t (s) and their columns (tests/data/jsv2019/README.md)."""
    with np.load(RECORDS) as data:
        names = [str(n) for n in data["columns"]]
        runs = {}
        for key in data.files:
            if key.startswith("rpm"):
                rpm, cells = (int(part) for part in key[3:].split("_cells"))
                values = data[key].astype(np.float64)
                run = {name: values[:, k] for k, name in enumerate(names)}
                run["t"] = float(data["interval"]) * np.arange(1, len(values) + 1)
                runs[(rpm, cells)] = run
    return runs


#: The outputs of our FMU the comparison records (names of docs/fmu.md).
OUTPUTS = ("bit_velocity", "bit_angular_velocity", "weight_on_bit", "torque_on_bit", "top_torque")


def missing_variables(fmu_dir: Path) -> list[str]:
    """The NEW_VARIABLES the FMU in ``fmu_dir`` lacks (none once it has the bitlaw work's features)."""
    from fmpy import read_model_description

    names = {v.name for v in read_model_description(str(fmu_dir)).modelVariables}
    return [name for name in NEW_VARIABLES if name not in names]


def simulate(fmu_dir: Path, rpm: int, cells: int, duration: float) -> dict[str, np.ndarray]:
    """Our FMU on their case: t (s) at their 3 ms communication steps and the OUTPUTS."""
    from fmu_harness import columns, open_slave, run

    slave = open_slave(fmu_dir, start_values(rpm, cells))
    rows = run(slave, lambda t: 0.0, duration, STEP, outputs=OUTPUTS, speed=lambda t: kicked_speed(rpm, t))
    slave.fmu.freeInstance()
    return columns(rows, OUTPUTS)
