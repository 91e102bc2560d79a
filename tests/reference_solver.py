"""An independent solver of the coupled axial-torsional string (docs/model.md, sections 3, 7.1 and 7.2) for
the FMU's tests: the method of lines on a staggered grid, second order in space, RK4 in time, written from
the equations and sharing no code with the FMU.

In each section (w the axial force, compression positive; tau the torque)

    A rho dv/dt     = -dw/dx   + A rho_bar g cos(theta) - A rho k v     - mu_k F_N v / |u|
    rho J dOmega/dt = -dtau/dx                          - rho J k_t Omega - mu_k F_N r_o^2 Omega / |u|
    dw/dt = -A E dv/dx,        dtau/dt = -G J dOmega/dx,

with the soft-string contact force per length F_N = |q_b sin(theta) + w theta'| (7.1), q_b = A (rho -
rho_mud) g, and the sliding speed |u| = sqrt(v^2 + (r_o Omega)^2). The wall's law is the kinetic one only:
the solver checks at every stage that every contact point slides faster than v_c (where the law is
smooth) and raises otherwise.

Grid. v, Omega (m/s, rad/s) at the nodes x_i = i h, w, tau (N, N m) at the midpoints; h divides every
section and puts a node on every survey point (the curvature's jumps). A node carries its cell: half a cell
on each side (one half in each section at a junction), each half with its own section's mass, inertia,
damping, weight (exact integral of cos(theta)) and wall friction, the latter by the midpoint rule on the
half cell with w interpolated linearly between the neighbouring midpoints (extrapolated in the bit's half
cell) and the half cell's own radius in |u|: second order.

Ends. The top force w0(t) acts on the top node (`top_force`, the FMU's force top); the top drive, an
inertia I_td turned by the PI controller T_m = kp (setpoint - Omega(0)) + ki e, de/dt = setpoint -
Omega(0), adds its inertia to the top node. The BHA (mass Mb, inertia I_b, buoyed axial weight W_bha =
(1 - rho_mud / rho) Mb g cos(theta(L)) with the last section's rho, eq. 7) adds its own to the bit node,
on which the rock acts with the FMU's default bit law while the bit drills (docs/model.md, "The bit
(7.2)"): W_b = w_f + a zeta eps d, T_b = a^2 eps d / 2 + mu gamma a w_f / 2, d = v_b / Omega_b. The solver
raises if the bit stops drilling (v_b <= 0 or Omega_b <= 0); off bottom (`bit_on_bottom=False`) W_b = T_b =
0 and nothing is checked.

Outputs, the FMU's: top_velocity v(0), top_angular_velocity Omega(0), bit_velocity v(L),
bit_angular_velocity Omega(L), top_torque tau(0) = T_m - I_td dOmega(0)/dt, bit_force w(L) = Mb
dv(L)/dt + W_b - W_bha, bit_torque tau(L) = I_b dOmega(L)/dt + T_b (the end nodes' half-cell balances
carry these to x = 0 and x = L at second order), weight_on_bit W_b. The inputs (top force and setpoint)
follow an FMU's input semantics (fmu_models/slave.h, "Inputs"): on each communication step the polynomial
of the value and the derivatives set at its start, held without derivatives; each communication step is
taken in RK4 sub-steps at axial Courant number <= 1.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

OUTPUTS = (
    "top_velocity",
    "top_angular_velocity",
    "top_torque",
    "bit_velocity",
    "bit_angular_velocity",
    "bit_force",
    "bit_torque",
    "weight_on_bit",
)


@dataclass(frozen=True)
class TopDrive:
    """The top drive: rotary inertia (kg m^2) and the PI gains kp (N m s/rad), ki (N m/rad)."""

    inertia: float = 2000.0
    kp: float = 1e4
    ki: float = 1e4


@dataclass(frozen=True)
class Rock:
    """The rock under the bit: intrinsic specific energy eps (Pa)."""

    intrinsic_energy: float


class OutOfRegime(ValueError):
    """The case left the smooth regime the solver models: a contact point slides at v_c or slower, or the bit
    does not drill."""


class Grid:
    """The staggered grid of spacing h (m) on a well and every per-node and per-half-cell constant (the BHA's
    mass and inertia in the bit node's).

    Half cells: ``below[i]`` is the half cell [x_i, x_i + h/2] of node i (i = 0 .. n-1), ``above[i]`` the
    half cell [x_{i+1} - h/2, x_{i+1}] of node i + 1.
    """

    def __init__(self, well, h: float):
        cells = []
        for section in well.sections:
            n = round(section.length / h)
            if n < 1 or abs(n * h - section.length) > 1e-9 * section.length:
                raise ValueError(f"h = {h} m does not divide the section length {section.length} m")
            cells.append(n)
        for md in well.survey.md:
            if 0.0 < md < well.length and abs(md / h - round(md / h)) > 1e-9:
                raise ValueError(f"h = {h} m puts no node on the survey point at {md} m (a curvature jump)")
        self.well, self.h, self.n = well, h, sum(cells)
        self.x = h * np.arange(self.n + 1)
        owner = np.concatenate([np.full(c, k) for k, c in enumerate(cells)])  # section of each cell
        sections = [well.sections[k] for k in owner]

        def per_cell(value: Callable) -> np.ndarray:
            return np.array([value(s) for s in sections])

        self.axial_stiffness = per_cell(lambda s: s.area * s.youngs_modulus / h)  # N/m: A E / h
        self.torsional_stiffness = per_cell(lambda s: s.shear_modulus * s.polar_moment / h)  # N m/rad
        self.mass = self._lumped(per_cell(lambda s: s.mass_per_length))
        self.inertia = self._lumped(per_cell(lambda s: s.inertia_per_length))
        self.damping = self._lumped(per_cell(lambda s: s.mass_per_length * s.damping))  # N s/m
        self.torsional_damping = self._lumped(per_cell(lambda s: s.inertia_per_length * s.torsional_damping))
        buoyed = per_cell(lambda s: s.area * (s.density - well.mud_density) * well.gravity)  # q_b, N/m
        tvd = well.survey.cos_integral
        weight_below = buoyed * (tvd(self.x[:-1] + h / 2) - tvd(self.x[:-1]))
        weight_above = buoyed * (tvd(self.x[1:]) - tvd(self.x[1:] - h / 2))
        self.weight = np.zeros(self.n + 1)  # N: the buoyed weight of each node's cell along the axis
        self.weight[:-1] += weight_below
        self.weight[1:] += weight_above
        self.radius = per_cell(lambda s: s.outer_radius if s.has_torsion else 0.0)
        self.below = self._half_cells(self.x[:-1] + h / 4, buoyed)
        self.above = self._half_cells(self.x[1:] - h / 4, buoyed)
        last = well.sections[-1]
        self.bha_weight = (1 - well.mud_density / last.density) * well.bha.mass * well.gravity
        self.bha_weight *= math.cos(float(well.survey.inclination_at(well.length)))
        self.mass[-1] += well.bha.mass
        self.inertia[-1] += well.bha.inertia or 0.0
        self.fastest = max(s.wave_speed for s in well.sections)

    def _lumped(self, per_length: np.ndarray) -> np.ndarray:
        """A node's share (half of each adjacent cell) of a quantity per length."""
        nodes = np.zeros(self.n + 1)
        nodes[:-1] += 0.5 * self.h * per_length
        nodes[1:] += 0.5 * self.h * per_length
        return nodes

    def _half_cells(self, midpoints: np.ndarray, buoyed: np.ndarray) -> dict[str, np.ndarray]:
        """The contact force's terms on half cells of midpoints x_q, integrated by the midpoint rule:
        (h/2) q_b sin(theta(x_q)) and (h/2) theta'(x_q), so that their F_N (h/2) = |first + w(x_q) second|."""
        md, inclination = np.array(self.well.survey.md), np.array(self.well.survey.inclination)
        slopes = np.concatenate(([0.0], np.diff(inclination) / np.diff(md), [0.0]))  # 0 outside the table
        curvature = slopes[np.searchsorted(md, midpoints)]  # the slope of the segment holding each x_q
        theta = self.well.survey.inclination_at(midpoints)
        return {
            "weight": 0.5 * self.h * buoyed * np.sin(theta),
            "curvature": 0.5 * self.h * curvature,
        }


class Solver:
    """The string's right-hand side, its steady state and its time stepping on a :class:`Grid`.

    The state is one array: v (n + 1 nodes), w (n midpoints), Omega (n + 1), tau (n), e (the PI integral).
    """

    def __init__(self, grid: Grid, top_drive: TopDrive, rock: Rock, bit_on_bottom: bool = True):
        self.grid, self.top_drive, self.rock, self.bit_on_bottom = grid, top_drive, rock, bit_on_bottom
        n = grid.n
        self.slices = (
            slice(0, n + 1),
            slice(n + 1, 2 * n + 1),
            slice(2 * n + 1, 3 * n + 2),
            slice(3 * n + 2, 4 * n + 2),
        )
        friction = grid.well.friction
        self.kinetic, self.sliding_speed = friction.kinetic, friction.velocity
        self.mass = grid.mass  # kg, the BHA's in the bit node's
        self.inertia = grid.inertia.copy()  # kg m^2, the BHA's in the bit node's, the top drive's in the top's
        self.inertia[0] += top_drive.inertia
        # Every half cell's constants in one array, the nodes' lower halves (grid.below) then their upper ones
        # (grid.above), so that the wall's terms take one numpy operation each (the same per element).
        self.halves = {key: np.concatenate((grid.below[key], grid.above[key])) for key in ("weight", "curvature")} | {
            "radius": np.concatenate((grid.radius, grid.radius)),
            "x": np.concatenate((grid.x[:-1], grid.x[1:])),
        }

    # --- the wall, the bit, the top drive -------------------------------------------------------------
    def wall(self, v: np.ndarray, w: np.ndarray, omega: np.ndarray, w0: float) -> tuple[np.ndarray, np.ndarray]:
        """The wall's axial force (N) and torque (N m) on each node's cell: sum over its half cells of
        mu_k F_N (h/2) (v, r_o^2 Omega) / |u|, with |u| of the half cell's radius (7.1, kinetic)."""
        n = self.grid.n
        if self.kinetic == 0.0:
            return np.zeros(n + 1), np.zeros(n + 1)
        halves = self.halves
        # w at the half cells' midpoints: below node i (between w0 or w_{i-1/2} and w_{i+1/2}), then above
        # node i + 1 (the bit's extrapolated)
        w_q = np.concatenate(
            (
                [0.5 * (w0 + w[0])],
                0.25 * w[:-1] + 0.75 * w[1:],
                0.75 * w[:-1] + 0.25 * w[1:],
                [1.25 * w[-1] - 0.25 * w[-2]],
            )
        )
        v_q, omega_q, r = np.concatenate((v[:-1], v[1:])), np.concatenate((omega[:-1], omega[1:])), halves["radius"]
        sliding = np.hypot(v_q, r * omega_q)  # |u|, m/s
        if sliding.min() <= self.sliding_speed:
            slowest = int(np.argmin(sliding))
            raise OutOfRegime(
                f"the string slides at {sliding[slowest]:.4g} m/s <= v_c = {self.sliding_speed} m/s near "
                f"x = {halves['x'][slowest]:.1f} m: outside the kinetic law this solver models"
            )
        g = self.kinetic * np.abs(halves["weight"] + w_q * halves["curvature"]) / sliding
        along, around = g * v_q, g * r * r * omega_q
        force, torque = np.zeros(n + 1), np.zeros(n + 1)
        force[:-1] += along[:n]
        force[1:] += along[n:]
        torque[:-1] += around[:n]
        torque[1:] += around[n:]
        return force, torque

    def bit(self, v_b: float, omega_b: float) -> tuple[float, float]:
        """Weight (N) and torque (N m) on bit: none off bottom, else the drilling bit's law (raises if the bit
        does not drill)."""
        if not self.bit_on_bottom:
            return 0.0, 0.0
        if v_b <= 0.0 or omega_b <= 0.0:
            raise OutOfRegime(f"the bit stopped drilling (v_b = {v_b:.4g} m/s, Omega_b = {omega_b:.4g} rad/s)")
        return self.bit_law(v_b, omega_b)

    def bit_law(self, v_b: float, omega_b: float) -> tuple[float, float]:
        """W_b = w_f + a zeta eps d (8), T_b = a^2 eps d / 2 + mu gamma a w_f / 2 (Detournay and Defourny),
        d = v_b / Omega_b (m/rad): N and N m (docs/model.md, "The bit (7.2)")."""
        b = self.grid.well.bit
        eps = self.rock.intrinsic_energy
        depth = v_b / omega_b  # m/rad
        return (
            b.friction_weight + b.radius * b.zeta * eps * depth,
            0.5 * b.radius**2 * eps * depth + 0.5 * b.mu_gamma * b.radius * b.friction_weight,
        )

    def motor(self, omega_top: float, e: float, setpoint: float) -> float:
        """The PI top drive's torque, N m."""
        return self.top_drive.kp * (setpoint - omega_top) + self.top_drive.ki * e

    # --- the right-hand side ------------------------------------------------------------------------
    def _balance(self, y: np.ndarray, w0: float, setpoint: float) -> tuple[np.ndarray, float, float, float]:
        """dy/dt, the motor's torque (N m), the weight (N) and the torque (N m) on bit."""
        g = self.grid
        sv, sw, so, st = self.slices
        v, w, omega, tau, e = y[sv], y[sw], y[so], y[st], y[-1]
        force = g.weight - g.damping * v
        torque = -g.torsional_damping * omega
        if self.kinetic != 0.0:  # x - 0 is x: without friction the wall's zeros change nothing
            wall_force, wall_torque = self.wall(v, w, omega, w0)
            force -= wall_force
            torque -= wall_torque
        weight_on_bit, torque_on_bit = self.bit(v[-1], omega[-1])
        motor = self.motor(omega[0], e, setpoint)
        force[0] += w0
        force[:-1] -= w
        force[1:] += w
        force[-1] += g.bha_weight - weight_on_bit
        torque[0] += motor
        torque[:-1] -= tau
        torque[1:] += tau
        torque[-1] -= torque_on_bit
        dy = np.empty_like(y)
        dy[sv] = force / self.mass
        dy[sw] = g.axial_stiffness * (v[:-1] - v[1:])
        dy[so] = torque / self.inertia
        dy[st] = g.torsional_stiffness * (omega[:-1] - omega[1:])
        dy[-1] = setpoint - omega[0]
        return dy, motor, weight_on_bit, torque_on_bit

    def derivative(self, y: np.ndarray, w0: float, setpoint: float) -> np.ndarray:
        """dy/dt under the top force w0 (N) and the setpoint (rad/s)."""
        return self._balance(y, w0, setpoint)[0]

    def rates(self, y: np.ndarray, w0: float, setpoint: float) -> tuple[np.ndarray, dict[str, float]]:
        """dy/dt and the end values the outputs need."""
        dy, motor, weight_on_bit, torque_on_bit = self._balance(y, w0, setpoint)
        sv, _, so, _ = self.slices
        bha = self.grid.well.bha
        ends = {
            "top_velocity": y[sv][0],
            "top_angular_velocity": y[so][0],
            "top_torque": motor - self.top_drive.inertia * dy[so][0],
            "bit_velocity": y[sv][-1],
            "bit_angular_velocity": y[so][-1],
            "bit_force": bha.mass * dy[sv][-1] + weight_on_bit - self.grid.bha_weight,
            "bit_torque": (bha.inertia or 0.0) * dy[so][-1] + torque_on_bit,
            "weight_on_bit": weight_on_bit,
        }
        return dy, ends

    # --- the steady state ---------------------------------------------------------------------------
    def steady_state(self, w0: float, speed: float) -> np.ndarray:
        """The grid's own steady state under the top force w0 (N) and the setpoint ``speed`` (rad/s): v and
        Omega uniform, every node's balance at rest (the axial force marched down node by node, each node's
        implicit wall friction solved by fixed-point iteration; the bit velocity the root of the bit node's
        balance), the torque marched up from the torque on bit; the PI integral at the top torque over ki."""
        g = self.grid
        if not self.bit_on_bottom:
            raise ValueError("the steady state needs the bit on bottom")

        def residual(v_s: float) -> tuple[float, np.ndarray]:
            """The bit node's net force (N) at v_s, and the profile that holds the others at rest."""
            w = self._axial_profile(w0, v_s, speed)
            wall = self.wall(np.full(g.n + 1, v_s), w, np.full(g.n + 1, speed), w0)[0][-1]
            weight_on_bit = self.bit_law(v_s, speed)[0]
            return w[-1] - weight_on_bit + g.bha_weight + g.weight[-1] - g.damping[-1] * v_s - wall, w

        if residual(0.0)[0] <= 0.0:
            raise OutOfRegime(f"the bit does not drill under the top force {w0} N")
        b = g.well.bit
        upper = 2 * residual(0.0)[0] * speed / (b.radius * b.zeta * self.rock.intrinsic_energy)
        v_s = brentq(lambda s: residual(s)[0], 0.0, upper, xtol=1e-15, rtol=1e-14)
        w = residual(v_s)[1]
        v, omega = np.full(g.n + 1, v_s), np.full(g.n + 1, speed)
        node_torque = g.torsional_damping * omega + self.wall(v, w, omega, w0)[1]  # what each node's cell loses
        tau = self.bit(v_s, speed)[1] + np.cumsum(node_torque[:0:-1])[::-1]  # tau_{i+1/2} = T_b + sum_{j > i}
        motor = tau[0] + node_torque[0]
        return np.concatenate((v, w, omega, tau, [motor / self.top_drive.ki]))

    def _axial_profile(self, w0: float, v_s: float, speed: float) -> np.ndarray:
        """The midpoint forces w_{i+1/2} (N) that hold nodes 0 .. n-1 at rest at v_s (m/s), Omega = speed:
        w_{i+1/2} = w_{i-1/2} + weight_i - damping_i v_s - wall_i, the wall's force on node i's two half cells
        depending on w_{i+1/2} through their contact force (solved by fixed-point iteration, to round-off)."""
        g = self.grid
        if self.kinetic == 0.0:
            return w0 + np.cumsum(g.weight[:-1] - g.damping[:-1] * v_s)
        # Per cell: mu_k v / |u|. The march is sequential: Python floats (lists), not numpy scalars, in its loop
        # (the same IEEE operations, 2.2 times as fast).
        share = (self.kinetic * v_s / np.hypot(v_s, g.radius * speed)).tolist()
        below_weight, below_curvature = g.below["weight"].tolist(), g.below["curvature"].tolist()
        above_weight, above_curvature = g.above["weight"].tolist(), g.above["curvature"].tolist()
        weight, damping = g.weight.tolist(), (g.damping * v_s).tolist()

        def wall(i: int, upper: float, lower: float) -> float:
            w_below = 0.5 * (upper + lower) if i == 0 else 0.25 * upper + 0.75 * lower
            force = share[i] * abs(below_weight[i] + w_below * below_curvature[i])
            if i > 0:
                w_above = 0.75 * upper + 0.25 * lower
                force += share[i - 1] * abs(above_weight[i - 1] + w_above * above_curvature[i - 1])
            return force

        w = np.empty(g.n)
        upper = w0  # w_{i-1/2}: the top force at node 0
        for i in range(g.n):
            base = upper + weight[i] - damping[i]
            lower = base
            for _ in range(50):
                new = base - wall(i, upper, lower)
                converged = abs(new - lower) <= 1e-13 * max(abs(new), 1.0)
                lower = new
                if converged:
                    break
            w[i] = upper = lower
        return w


@dataclass(frozen=True)
class Input:
    """An FMU input as the FMU takes it (fmu_models/slave.h, "Inputs"): over each communication step from
    t_a the polynomial u(t_a) + u'(t_a) (t - t_a) + u''(t_a) (t - t_a)^2 / 2, of the Taylor coefficients
    ``taylor(t_a)`` (value, then the derivatives the master sets with fmi2SetRealInputDerivatives; the value
    alone: the input is held)."""

    taylor: Callable[[float], tuple[float, ...]]

    def polynomial(self, anchor: float) -> Callable[[float], float]:
        """u(t) on the step from ``anchor`` (s)."""
        coefficients = [c / math.factorial(j) for j, c in enumerate(self.taylor(anchor))]
        return lambda t: sum(c * (t - anchor) ** j for j, c in enumerate(coefficients))


def held(signal: Callable[[float], float]) -> Input:
    """``signal`` held over each communication step from its start."""
    return Input(lambda t: (signal(t),))


def simulate(
    solver: Solver, start: np.ndarray, *, top_force: Input, speed: Input, step: float, samples: int
) -> dict[str, np.ndarray]:
    """The string from the state ``start`` under the top force (N) and the top drive's setpoint (rad/s), each
    an :class:`Input` anchored at every ``step`` (s); the outputs at t = k ``step``, k = 0 .. samples (each
    with the inputs of the step that ends there, the first with the first step's), each step taken in RK4
    sub-steps at axial Courant number <= 1."""
    substeps = max(1, math.ceil(step * solver.grid.fastest / solver.grid.h))
    dt = step / substeps
    out = {name: np.empty(samples + 1) for name in OUTPUTS}
    out["t"] = step * np.arange(samples + 1)

    def record(k: int, y: np.ndarray, w0: float, setpoint: float) -> None:
        ends = solver.rates(y, w0, setpoint)[1]
        for name in OUTPUTS:
            out[name][k] = ends[name]

    y = start.copy()
    record(0, y, top_force.polynomial(0.0)(0.0), speed.polynomial(0.0)(0.0))
    for k in range(1, samples + 1):
        anchor = (k - 1) * step
        force, setpoint = top_force.polynomial(anchor), speed.polynomial(anchor)
        for j in range(substeps):
            t = anchor + j * dt
            inputs = [(force(t + f * dt), setpoint(t + f * dt)) for f in (0.0, 0.5, 1.0)]
            a = solver.derivative(y, *inputs[0])
            b = solver.derivative(y + 0.5 * dt * a, *inputs[1])
            c = solver.derivative(y + 0.5 * dt * b, *inputs[1])
            d = solver.derivative(y + dt * c, *inputs[2])
            y = y + dt / 6 * (a + 2 * b + 2 * c + d)
        record(k, y, force(k * step), setpoint(k * step))
    return out


def torsion_off_bottom(
    well, *, speed, inertia: float, kp: float, ki: float, h: float, step: float, samples: int
) -> dict[str, np.ndarray]:
    """The torsion from rest on a grid of spacing ``h`` (m), the bit off bottom (free of weight and torque)
    and no side friction, the setpoint ``speed`` (rad/s: a function of t held over each ``step`` (s), or an
    :class:`Input`); the outputs at t = k ``step``, k = 0 .. samples. Without friction the torsion does not
    feel the axial motion (here the string falling from rest under no top force), so this is the FMU's
    torsion whenever the bit hangs off bottom."""
    if well.friction.kinetic != 0.0:
        raise ValueError(f"friction.kinetic = {well.friction.kinetic}: the torsion off bottom is without friction")
    solver = Solver(Grid(well, h), TopDrive(inertia, kp, ki), Rock(0.0), bit_on_bottom=False)
    start = np.zeros(4 * solver.grid.n + 3)
    setpoint = speed if isinstance(speed, Input) else held(speed)
    return simulate(solver, start, top_force=held(lambda t: 0.0), speed=setpoint, step=step, samples=samples)
