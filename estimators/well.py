"""The well description shared by the simulator, the scenarios and the estimators.

Plain frozen dataclasses with SI fields (docs/model.md). Conventions, stated
once for the whole project:

* x is measured depth along the string: x = 0 at the top drive, x = L at the bit.
* w is the axial force, positive in compression; v the axial velocity, positive
  downward (into the hole).
* Inclination theta is measured from the vertical, in radians.

Physics of the paper (Auriol, Kazemi, Niculescu, MSSP 2021), section 3:

* wave speed c = sqrt(E/rho), impedance Z = A sqrt(E rho);
* gravity source h(x) = (rho_bar/rho) g cos(theta(x)) with rho_bar = rho - rho_mud
  (the buoyed weight per unit mass, eq. 4);
* BHA weight along the axis (rho_bar/rho) Mb g cos(theta(L)), with the density of
  the last section (eq. 7, with the axial part of the weight);
* bit law w_b = w_f + a zeta eps v_b / omega_bit (eq. 8).

Section 7 (docs/model.md): torsion per section (shear modulus G, polar moment J,
torsional damping k_t, outer radius r_o; wave speed sqrt(G/rho), impedance
J sqrt(G rho)), the Coulomb side friction of the string on the borehole wall
(:class:`SideFriction`), the BHA's rotary inertia and the bit's friction number of the
torque on bit (Detournay and Defourny 1992). Angular velocity Omega is positive in the
drilling direction, torque tau positive when the string above drives the string below.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

# The sizes of the FMU's tables, which a well must fit (the scenario loader checks them too).
from fmu_models.drillstring.variables import MAX_SECTIONS, MAX_SURVEY_POINTS

#: Standard gravity, m/s^2 (the project's default constant).
STANDARD_GRAVITY = 9.81

#: The bit laws (:class:`Bit`): the paper's linear law (8) and the regenerative one, in the order of the simulator's
#: ``bit_law`` values (0, 1).
BIT_LAWS = ("linear", "regenerative")

#: The estimators that fit the linear law (8), by key, as :meth:`Bit.require_linear_law` names them in a refusal.
LINEAR_LAW_FITS = {
    "direct": "Algorithm 2 (the bit balance (37)-(40))",
    "tracker": "Algorithm 2 online (the rock tracker)",
    "joint": "Algorithm 2 on both bit balances",
    "calibration": "the well's calibration (the bit's admittance K = a zeta eps / omega)",
    "network": "the spectral network (Algorithm 3, trained on the linear law)",
    "training": "Algorithm 3's training (it varies the linear law's eps and w_f)",
}

#: Poisson's ratio of drill-string steel: the default shear modulus is G = E / (2 (1 + nu)).
STEEL_POISSON_RATIO = 0.3


def _require(condition: bool, field_name: str, allowed: str, value: object) -> None:
    if not condition:
        raise ValueError(f"{field_name} = {value!r} is out of range: allowed {allowed}")


def _finite_positive(value: float, field_name: str) -> None:
    _require(math.isfinite(value) and value > 0.0, field_name, "a finite value > 0", value)


def _finite_nonnegative(value: float, field_name: str) -> None:
    _require(math.isfinite(value) and value >= 0.0, field_name, "a finite value >= 0", value)


@dataclass(frozen=True)
class Section:
    """One uniform section of the string.

    Fields (SI): length (m), youngs_modulus E (Pa), density rho (kg/m^3),
    area A (m^2), damping k (1/s, the viscous term -k v of eq. 4); for torsion
    (section 7.2): shear_modulus G (Pa, default E / (2 (1 + 0.3))), outer_radius r_o
    (m, where the string touches the wall; None: not given), polar_moment J (m^4,
    default that of a round tube of radius r_o and area A, A (r_o^2 - A / (2 pi))),
    torsional_damping k_t (1/s, the term -k_t Omega; default k).
    """

    name: str
    length: float
    youngs_modulus: float
    density: float
    area: float
    damping: float
    shear_modulus: float | None = None
    polar_moment: float | None = None
    torsional_damping: float | None = None
    outer_radius: float | None = None

    def __post_init__(self) -> None:
        prefix = f"section '{self.name}'"
        _finite_positive(self.length, f"{prefix}.length")
        _finite_positive(self.youngs_modulus, f"{prefix}.youngs_modulus")
        _finite_positive(self.density, f"{prefix}.density")
        _finite_positive(self.area, f"{prefix}.area")
        _finite_nonnegative(self.damping, f"{prefix}.damping")
        if self.shear_modulus is None:
            object.__setattr__(self, "shear_modulus", self.youngs_modulus / (2.0 * (1.0 + STEEL_POISSON_RATIO)))
        _finite_positive(self.shear_modulus, f"{prefix}.shear_modulus")
        _require(
            self.shear_modulus <= self.youngs_modulus,
            f"{prefix}.shear_modulus",
            f"<= youngs_modulus = {self.youngs_modulus} Pa (torsional waves no faster than axial ones)",
            self.shear_modulus,
        )
        if self.torsional_damping is None:
            object.__setattr__(self, "torsional_damping", self.damping)
        _finite_nonnegative(self.torsional_damping, f"{prefix}.torsional_damping")
        if self.outer_radius is not None:
            _finite_positive(self.outer_radius, f"{prefix}.outer_radius")
            if self.polar_moment is None and self.area <= math.pi * self.outer_radius**2:
                object.__setattr__(self, "polar_moment", tube_polar_moment(self.area, self.outer_radius))
        if self.polar_moment is not None:
            _finite_positive(self.polar_moment, f"{prefix}.polar_moment")

    @property
    def wave_speed(self) -> float:
        """c = sqrt(E/rho), m/s."""
        return math.sqrt(self.youngs_modulus / self.density)

    @property
    def impedance(self) -> float:
        """Z = A sqrt(E rho) = A E / c, N s/m."""
        return self.area * math.sqrt(self.youngs_modulus * self.density)

    @property
    def travel_time(self) -> float:
        """length / c, s."""
        return self.length / self.wave_speed

    @property
    def mass_per_length(self) -> float:
        """A rho, kg/m."""
        return self.area * self.density

    @property
    def has_torsion(self) -> bool:
        """Whether the torsion fields are known (outer radius and polar moment)."""
        return self.outer_radius is not None and self.polar_moment is not None

    @property
    def torsional_wave_speed(self) -> float:
        """sqrt(G/rho), m/s."""
        return math.sqrt(self.shear_modulus / self.density)

    @property
    def torsional_impedance(self) -> float:
        """Zt = J sqrt(G rho) = G J / c_t, N m s/rad."""
        return self._polar_moment() * math.sqrt(self.shear_modulus * self.density)

    @property
    def torsional_travel_time(self) -> float:
        """length / sqrt(G/rho), s."""
        return self.length / self.torsional_wave_speed

    @property
    def inertia_per_length(self) -> float:
        """rho J, kg m (rotary inertia per unit length)."""
        return self.density * self._polar_moment()

    def _polar_moment(self) -> float:
        if self.polar_moment is None:
            raise ValueError(f"section '{self.name}'.polar_moment is not given (nor outer_radius, which sets it)")
        return self.polar_moment


def tube_polar_moment(area: float, outer_radius: float) -> float:
    """J = pi (r_o^4 - r_i^4) / 2 = A (r_o^2 - A / (2 pi)) of a round tube of steel area A (m^2) and
    outer radius r_o (m), m^4."""
    return area * (outer_radius**2 - area / (2.0 * math.pi))


@dataclass(frozen=True)
class Survey:
    """Well survey: inclination (rad, from vertical) against measured depth (m).

    Inclination is linear in measured depth between points and constant before the
    first and after the last point, so the integral of cos(theta) is piecewise
    analytic (see :meth:`cos_integral`).
    """

    md: tuple[float, ...]
    inclination: tuple[float, ...]

    def __post_init__(self) -> None:
        md = tuple(float(m) for m in self.md)
        inc = tuple(float(i) for i in self.inclination)
        object.__setattr__(self, "md", md)
        object.__setattr__(self, "inclination", inc)
        _require(len(md) == len(inc), "survey.inclination", f"{len(md)} values, one per md", len(inc))
        _require(1 <= len(md) <= MAX_SURVEY_POINTS, "survey.md", f"1 to {MAX_SURVEY_POINTS} points", len(md))
        for i, (m, t) in enumerate(zip(md, inc)):
            _require(math.isfinite(m) and m >= 0.0, f"survey.md[{i}]", "a finite value >= 0 m", m)
            _require(math.isfinite(t) and 0.0 <= t <= math.pi, f"survey.inclination[{i}]", "0 to pi rad", t)
        for i in range(1, len(md)):
            _require(md[i] > md[i - 1], f"survey.md[{i}]", f"strictly increasing (> {md[i - 1]} m)", md[i])

    @classmethod
    def from_degrees(
        cls, md: list[float] | tuple[float, ...], inclination_deg: list[float] | tuple[float, ...]
    ) -> Survey:
        return cls(tuple(md), tuple(math.radians(d) for d in inclination_deg))

    def ending_at(self, length: float) -> Survey:
        """The same trajectory described to measured depth ``length`` (m) exactly: points past it dropped and
        the inclination there, by the survey's own interpolation, as the last point (a survey that ended
        before it is extended at its last inclination, as :meth:`inclination_at` does)."""
        kept = [(m, i) for m, i in zip(self.md, self.inclination, strict=True) if m < length]
        if not kept:
            return Survey((length,), (float(self.inclination_at(length)),))
        return Survey((*(m for m, _ in kept), length), (*(i for _, i in kept), float(self.inclination_at(length))))

    def inclination_at(self, x: float | np.ndarray) -> np.ndarray:
        """theta(x), rad (linear interpolation, constant outside the table)."""
        return np.interp(x, self.md, self.inclination)

    def cos_integral(self, x: float | np.ndarray) -> np.ndarray:
        """I(x) = integral_0^x cos(theta(s)) ds, m: the true vertical depth at x.

        Exact: on a segment with theta = t0 + b (s - s0), the integral of cos is
        (sin(theta(s1)) - sin(theta(s0))) / b, and (s1 - s0) cos(t0) where b = 0.
        """
        x = np.asarray(x, dtype=float)
        knots = [float(m) for m in self.md]
        theta = [float(t) for t in self.inclination]
        # Cumulative integral at each knot, starting from 0 with theta = theta[0] before md[0].
        cum = [knots[0] * math.cos(theta[0])]
        for i in range(1, len(knots)):
            cum.append(cum[-1] + _segment_cos_integral(knots[i - 1], knots[i], theta[i - 1], theta[i], knots[i]))
        result = np.empty_like(x)
        flat_r = result.reshape(-1)
        # Python floats, a point at a time: the same operations as on numpy scalars, without their per-call cost.
        for n, xn in enumerate(x.reshape(-1).tolist()):
            if xn <= knots[0]:
                flat_r[n] = xn * math.cos(theta[0])
            elif xn >= knots[-1]:
                flat_r[n] = cum[-1] + (xn - knots[-1]) * math.cos(theta[-1])
            else:
                i = bisect.bisect_right(knots, xn)  # knots[i-1] <= xn < knots[i]
                flat_r[n] = cum[i - 1] + _segment_cos_integral(knots[i - 1], knots[i], theta[i - 1], theta[i], xn)
        return result


def _segment_cos_integral(s0: float, s1: float, t0: float, t1: float, s: float) -> float:
    """integral_{s0}^{s} cos(t0 + (t1 - t0)(u - s0)/(s1 - s0)) du for s in [s0, s1]."""
    b = (t1 - t0) / (s1 - s0)
    if abs(b) * (s - s0) < 1e-9:
        return (s - s0) * math.cos(t0 + 0.5 * b * (s - s0))
    return (math.sin(t0 + b * (s - s0)) - math.sin(t0)) / b


@dataclass(frozen=True)
class Bha:
    """Lumped bottom-hole assembly: mass Mb (kg); rotary inertia I_b about the string axis (kg m^2,
    torsion; None: not given)."""

    mass: float
    inertia: float | None = None

    def __post_init__(self) -> None:
        _finite_positive(self.mass, "bha.mass")
        if self.inertia is not None:
            _finite_positive(self.inertia, "bha.inertia")


#: The bit's friction number mu gamma of Detournay and Defourny (1992) when none is given: the
#: mu = 0.6, gamma = 1 of Richard, Germay and Detournay (2007).
DEFAULT_MU_GAMMA = 0.6


@dataclass(frozen=True)
class Bit:
    """Bit law (8): w_b = w_f + a zeta eps v_b / omega.

    radius a (m), zeta (-), friction_weight w_f (N), omega (rad/s, the bit's
    angular velocity, constant in the axial model); mu_gamma (-): the friction number of
    the torque on bit T_b = a^2 eps d / 2 + mu_gamma a w_f / 2 (Detournay and Defourny 1992).
    ``law``: how the bit cuts, one of :data:`BIT_LAWS` (docs/model.md): ``"linear"``, the paper's law (8), its
    depth of cut d = v_b / omega; or ``"regenerative"`` (Richard, Germay and Detournay 2007, as Aarsnes and van
    de Wouw 2019 use it: the simulator's ``bit_law = 1``), each of the ``blades`` N blades cutting the depth the
    blade before it left, d = N d_n from the bit's own trajectory, with its own wear-flat constants (the
    scenario's [bit] contact_stress, wear_flat_length, friction_coefficient, geometry).
    """

    radius: float
    zeta: float
    friction_weight: float
    omega: float
    mu_gamma: float = DEFAULT_MU_GAMMA
    # not in the repr, which fingerprints a trained network's well (estimators.spectral_ml.well_fingerprint) as it
    # did before the law was the Bit's; the network refuses any law but the linear one itself
    law: str = field(default="linear", repr=False)
    blades: int = field(default=4, repr=False)

    def __post_init__(self) -> None:
        _finite_positive(self.radius, "bit.radius")
        _finite_positive(self.zeta, "bit.zeta")
        _finite_nonnegative(self.friction_weight, "bit.friction_weight")
        _finite_positive(self.omega, "bit.omega")
        _finite_nonnegative(self.mu_gamma, "bit.mu_gamma")
        _require(self.law in BIT_LAWS, "bit.law", " or ".join(repr(law) for law in BIT_LAWS), self.law)
        _require(
            isinstance(self.blades, int) and not isinstance(self.blades, bool) and self.blades >= 1,
            "bit.blades",
            "an integer >= 1",
            self.blades,
        )

    def require_linear_law(self, fit: str) -> None:
        """ValueError unless the bit cuts by the paper's linear law (8), which the estimator ``fit`` (a key of
        :data:`LINEAR_LAW_FITS`) assumes.

        Measured on the default scenario with torsion and the regenerative law (docs/decisions.md, "The rock
        estimators take the linear bit law only"): the streamed tracker ended at +81 % of the rock's eps with
        no warning, and the batch fit at -54 MPa: the law's v_b / omega is not the depth the blades
        cut, which their delayed trajectory sets."""
        _require(
            self.law == "linear",
            "bit.law",
            f"'linear' for {LINEAR_LAW_FITS[fit]}, which fits the paper's linear bit law (8), w_b = w_f + a zeta "
            "eps v_b / omega; a regenerative bit cuts the depth its blades' own trajectory leaves, and the eps of "
            "that fit would not be the rock's",
            self.law,
        )

    def cutting_coefficient(self, intrinsic_energy: float) -> float:
        """K/omega = a zeta eps / omega, N s/m: weight on bit per unit bit velocity."""
        return self.radius * self.zeta * intrinsic_energy / self.omega

    def static_torque(self, weight: float) -> float:
        """The torque (N m) the bit holds while it sticks under a contact force ``weight`` (N, >= 0),
        and transmits while it cuts under it, whatever its speed: T_s = mu_gamma a min(W, w_f) / 2
        + a (W - w_f)^+ / (2 zeta) (the torque-weight line of Detournay and Defourny 1992)."""
        friction = 0.5 * self.mu_gamma * self.radius * min(weight, self.friction_weight)
        return friction + 0.5 * self.radius / self.zeta * max(weight - self.friction_weight, 0.0)


@dataclass(frozen=True)
class SideFriction:
    """Coulomb friction of the string on the borehole wall (eqs. 44-45): static coefficient
    ``static`` mu_s, kinetic ``kinetic`` mu_k (<= mu_s), the sliding speed ``velocity`` v_c (m/s)
    at and below which mu_s applies. No friction by default; the paper's values are 0.45, 0.28,
    0.25 m/s."""

    static: float = 0.0
    kinetic: float = 0.0
    velocity: float = 0.25

    def __post_init__(self) -> None:
        _finite_nonnegative(self.static, "friction.static")
        _finite_nonnegative(self.kinetic, "friction.kinetic")
        _require(self.kinetic <= self.static, "friction.kinetic", f"<= friction.static = {self.static}", self.kinetic)
        _finite_nonnegative(self.velocity, "friction.velocity")


@dataclass(frozen=True)
class Well:
    """Sections from top to bit, survey, BHA, bit, mud density (kg/m^3), g (m/s^2), the side
    friction of the string on the wall."""

    sections: tuple[Section, ...]
    survey: Survey
    bha: Bha
    bit: Bit
    mud_density: float
    gravity: float = STANDARD_GRAVITY
    friction: SideFriction = field(default_factory=SideFriction)
    _edges: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "sections", tuple(self.sections))
        _require(
            1 <= len(self.sections) <= MAX_SECTIONS,
            "string.sections",
            f"1 to {MAX_SECTIONS} sections",
            len(self.sections),
        )
        _finite_nonnegative(self.mud_density, "string.mud_density")
        _finite_nonnegative(self.gravity, "string.gravity")
        for s in self.sections:
            _require(
                self.mud_density < s.density,
                "string.mud_density",
                f"below the density of section '{s.name}' ({s.density} kg/m^3)",
                self.mud_density,
            )
        edges = [0.0]
        for s in self.sections:
            edges.append(edges[-1] + s.length)
        object.__setattr__(self, "_edges", tuple(edges))

    @property
    def edges(self) -> tuple[float, ...]:
        """Junction depths x_1 = 0 < x_2 < ... < x_{N+1} = L, m."""
        return self._edges

    @property
    def length(self) -> float:
        """L, m."""
        return self._edges[-1]

    @property
    def travel_time(self) -> float:
        """sum(length_i / c_i), s: the one-way axial travel time from top to bit."""
        return sum(s.travel_time for s in self.sections)

    @property
    def torsional_travel_time(self) -> float:
        """sum(length_i / sqrt(G_i / rho_i)), s: the one-way torsional travel time from top to bit."""
        return sum(s.torsional_travel_time for s in self.sections)

    @property
    def has_torsion(self) -> bool:
        """Whether every section has its torsion fields and the BHA its inertia."""
        return all(s.has_torsion for s in self.sections) and self.bha.inertia is not None

    def at_bit_speed(self, omega: float) -> Well:
        """This well with the bit law's omega (8) ``omega`` (rad/s): with torsion the bit turns with the string, not
        at ``bit.omega``, the axial model's bit speed."""
        return dataclasses.replace(self, bit=dataclasses.replace(self.bit, omega=float(omega)))

    def check_torsion(self) -> None:
        """ValueError naming the first missing torsion field, if any."""
        for s in self.sections:
            _require(s.outer_radius is not None, f"section '{s.name}'.outer_radius", "a value for torsion", None)
            enclosing = math.sqrt(s.area / math.pi)
            _require(
                s.polar_moment is not None,
                f"section '{s.name}'.outer_radius",
                f">= sqrt(area / pi) = {enclosing:.6g} m for a round tube of the area, or a polar_moment",
                s.outer_radius,
            )
        _require(self.bha.inertia is not None, "bha.inertia", "a value for torsion", None)

    def section_index(self, x: float) -> int:
        """Index of the section holding depth x (the upper one at a junction)."""
        i = int(np.searchsorted(self._edges, x, side="left")) - 1
        return min(max(i, 0), len(self.sections) - 1)

    def buoyancy_factor(self, section: Section) -> float:
        """rho_bar / rho = 1 - rho_mud / rho."""
        return 1.0 - self.mud_density / section.density

    def gravity_load(self, x: float | np.ndarray) -> np.ndarray:
        """W_g(x) = integral_0^x A rho_bar g cos(theta) ds, N: buoyed string weight above x.

        A steady string with no damping carries w(x) = w0 + W_g(x).
        """
        x = np.atleast_1d(np.asarray(x, dtype=float))
        result = np.zeros_like(x)
        tvd = self.survey.cos_integral
        for s, x0, x1 in zip(self.sections, self._edges[:-1], self._edges[1:]):
            weight = s.area * (s.density - self.mud_density) * self.gravity
            upper = np.clip(x, x0, x1)
            result += weight * (tvd(upper) - tvd(np.full_like(x, x0)))
        return result

    def bha_weight(self) -> float:
        """(rho_bar/rho) Mb g cos(theta(L)), N: axial buoyed BHA weight (eq. 7)."""
        last = self.sections[-1]
        inclination = float(self.survey.inclination_at(self.length))
        return self.buoyancy_factor(last) * self.bha.mass * self.gravity * math.cos(inclination)

    def damping_load_per_velocity(self, x: float | np.ndarray) -> np.ndarray:
        """D(x) = integral_0^x A rho k ds, N s/m: drag above x per unit string velocity."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        result = np.zeros_like(x)
        for s, x0, x1 in zip(self.sections, self._edges[:-1], self._edges[1:]):
            result += s.mass_per_length * s.damping * (np.clip(x, x0, x1) - x0)
        return result

    def _drilling_load(self) -> float:
        """W_g(L) + W_bha - w_f, N: the static load on the bit balance (7) beside w0."""
        return float(self.gravity_load(self.length)[0]) + self.bha_weight() - self.bit.friction_weight

    def _drilling_stiffness(self, intrinsic_energy: float) -> float:
        """a zeta eps/omega + D(L), N s/m: resistance of the bit and the string to steady motion."""
        return self.bit.cutting_coefficient(intrinsic_energy) + float(self.damping_load_per_velocity(self.length)[0])

    def steady_velocity(self, top_force: float, intrinsic_energy: float) -> float:
        """Steady drilling velocity v_s (m/s) for a constant top force w0 (N) and rock eps (Pa).

        With v = v_s everywhere, w(x) = w0 + W_g(x) - v_s D(x) and the bit balance (7)
        0 = -w_f - (a zeta eps/omega) v_s + w(L) + W_bha give
        v_s = (w0 + W_g(L) + W_bha - w_f) / (a zeta eps/omega + D(L)).
        """
        return (top_force + self._drilling_load()) / self._drilling_stiffness(intrinsic_energy)

    def steady_top_force(self, velocity: float, intrinsic_energy: float) -> float:
        """The constant top force w0 (N) at which the well drills steadily at `velocity` (m/s).

        The inverse of :meth:`steady_velocity`.
        """
        return velocity * self._drilling_stiffness(intrinsic_energy) - self._drilling_load()

    def steady_force(self, x: float | np.ndarray, top_force: float, intrinsic_energy: float) -> np.ndarray:
        """Steady axial force w(x) = w0 + W_g(x) - v_s D(x), N."""
        vs = self.steady_velocity(top_force, intrinsic_energy)
        return top_force + self.gravity_load(x) - vs * self.damping_load_per_velocity(x)


@dataclass(frozen=True)
class Rock:
    """A rock at the bit: intrinsic specific energy eps (Pa, eq. 8), P and S velocities vp, vs (m/s), density
    (kg/m^3). The paper's three rocks are the catalogue of :func:`cosim.scenarios.loader.paper_rocks`."""

    name: str
    intrinsic_energy: float
    vp: float
    vs: float
    density: float
