"""An independent solver of the string's torsion (docs/model.md, section 7.2) for the FMU's tests: the
method of lines on a staggered grid, second order in space, RK4 in time, written from the equations and
sharing no code with the FMU.

    rho J dOmega/dt = -dtau/dx - rho J k_t Omega,    dtau/dt = -G J dOmega/dx,

Omega (rad/s) at the nodes x_i = i h, tau (N m) at the midpoints; a node's rotary inertia and damping
are those of its cell (half cells at the ends, one half in each section at a junction). The top drive,
an inertia I_td turned by the PI controller T_m = kp (setpoint - Omega(0)) + ki e, de/dt = setpoint -
Omega(0), adds its inertia to the top node (the setpoint held over each output step, as an FMU's input);
the BHA (inertia I_b) its own to the bit node, free of torque (the bit off bottom). Without side
friction the torsion does not feel the axial motion, so this is the FMU's torsion exactly whenever the
bit hangs off bottom.

The outputs are the FMU's: top_torque = tau(0) = T_m - I_td dOmega(0)/dt, bit_torque = tau(L) = I_b
dOmega(L)/dt, top_angular_velocity and bit_angular_velocity.
"""

from __future__ import annotations

import math

import numpy as np


def _cells(well, h: float) -> list[int]:
    cells = [round(s.length / h) for s in well.sections]
    for section, n in zip(well.sections, cells):
        if n < 1 or abs(n * h - section.length) > 1e-9 * section.length:
            raise ValueError(f"h = {h} m does not divide the section length {section.length} m")
    return cells


def torsion_off_bottom(
    well, *, speed, inertia: float, kp: float, ki: float, h: float, step: float, samples: int
) -> dict[str, np.ndarray]:
    """The torsion from rest on a grid of spacing ``h`` (m), the setpoint ``speed(t)`` (rad/s) held over each
    ``step`` (s) from its start, as an FMU's held input; the outputs at t = k ``step``, k = 0 .. samples
    (each with the setpoint of the step that starts there), each ``step`` taken in RK4 sub-steps at Courant
    number <= 0.5."""
    cells = _cells(well, h)
    n = sum(cells)
    segment_inertia = np.concatenate([np.full(c, s.inertia_per_length) for s, c in zip(well.sections, cells)])
    segment_damping = np.concatenate(
        [np.full(c, s.inertia_per_length * s.torsional_damping) for s, c in zip(well.sections, cells)]
    )
    stiffness = np.concatenate([np.full(c, s.shear_modulus * s.polar_moment / h) for s, c in zip(well.sections, cells)])
    node_inertia = np.zeros(n + 1)
    node_inertia[:-1] += 0.5 * h * segment_inertia
    node_inertia[1:] += 0.5 * h * segment_inertia
    node_damping = np.zeros(n + 1)
    node_damping[:-1] += 0.5 * h * segment_damping
    node_damping[1:] += 0.5 * h * segment_damping
    bha = well.bha.inertia
    node_inertia[0] += inertia
    node_inertia[-1] += bha
    fastest = max(math.sqrt(s.shear_modulus / s.density) for s in well.sections)
    substeps = max(1, math.ceil(step / (0.5 * h / fastest)))
    dt = step / substeps

    def rates(omega, tau, e, setpoint):
        motor = kp * (setpoint - omega[0]) + ki * e
        load = np.zeros(n + 1)
        load[:-1] -= tau
        load[1:] += tau
        load[0] += motor
        domega = (load - node_damping * omega) / node_inertia
        return domega, stiffness * (omega[:-1] - omega[1:]), setpoint - omega[0], motor

    omega, tau, e = np.zeros(n + 1), np.zeros(n), 0.0
    out = {
        k: np.empty(samples + 1) for k in ("top_torque", "top_angular_velocity", "bit_angular_velocity", "bit_torque")
    }

    def record(k, omega, tau, e):
        domega, _, _, motor = rates(omega, tau, e, speed(k * step))
        out["top_torque"][k] = motor - inertia * domega[0]
        out["bit_torque"][k] = bha * domega[-1]
        out["top_angular_velocity"][k] = omega[0]
        out["bit_angular_velocity"][k] = omega[-1]

    record(0, omega, tau, e)
    for k in range(1, samples + 1):
        setpoint = speed((k - 1) * step)
        for _ in range(substeps):
            a = rates(omega, tau, e, setpoint)
            b = rates(omega + 0.5 * dt * a[0], tau + 0.5 * dt * a[1], e + 0.5 * dt * a[2], setpoint)
            c = rates(omega + 0.5 * dt * b[0], tau + 0.5 * dt * b[1], e + 0.5 * dt * b[2], setpoint)
            d = rates(omega + dt * c[0], tau + dt * c[1], e + dt * c[2], setpoint)
            omega = omega + dt / 6 * (a[0] + 2 * b[0] + 2 * c[0] + d[0])
            tau = tau + dt / 6 * (a[1] + 2 * b[1] + 2 * c[1] + d[1])
            e = e + dt / 6 * (a[2] + 2 * b[2] + 2 * c[2] + d[2])
        record(k, omega, tau, e)
    return out
