"""Space marching along the characteristics: the second, independent reconstruction, and the one that
carries the wall's friction (paper section 7.1) and the torsion (7.2).

The roles of t and x are swapped: knowing the state at depth x for all t (the record), march to
x + dx. For each wave system (:mod:`estimators.reconstruction.waves`: the axial (v, w~), w~ = w - W_g(x),
and the torsional (Omega, tau)) with speed c, impedance Z and h = dx / c, the invariants R+ = V + F/Z
(down at +c) and R- = V - F/Z (up) change along their characteristics by the source S, V_t + F_x/(m)
= -S (m the mass or inertia per length), so by the trapezoid rule on each characteristic

    R+(t, x+dx) = R+(t - h, x) - (h/2) (S(t - h, x) + S(t, x+dx)),
    R-(t, x+dx) = R-(t + h, x) + (h/2) (S(t + h, x) + S(t, x+dx)).

The new point's source cancels in V = (R+ + R-)/2, which is explicit; F = Z (R+ - R-)/2 then takes it.

Sources (docs/model.md, section 7): the damping, S = k v (k_t Omega), and, with side friction, the
kinetic Coulomb force of the wall against the sliding velocity u = (v, r_o Omega) of each point, as the
simulator applies it: S_axial += mu_k F_N v / (A rho |u|), S_torsion += mu_k F_N r_o^2 Omega /
(rho J |u|), with the soft-string contact force F_N = |q_b sin(theta) + w theta'| (w = w~ + W_g, compression
positive, from the state itself) and |u| = sqrt(v^2 + (r_o Omega)^2) (|v| without torsion). The friction
couples the two systems (|u|, and F_N through w), so with it they march together on one depth grid, and
the new point's F_N, which depends on its own w~, is found by two fixed-point steps (each contracts by
dx mu theta' / 2, ~1e-2). Only the kinetic law is used: where a point slides at or below v_c (the
static band, where the wall's force is set-valued) the estimate is not trusted (below).

Grid. Without friction each system marches alone, section by section, in floor(tau_i / dt) steps of
h = dt (exact shifts) and one last step of the remaining fraction of a sample (cubic Lagrange in time):
the record shrinks by floor(tau_i / dt) + 2 samples per section at each end. With friction the contact
is smooth only between the survey's points, which join the junctions as the ends of the marching's
stretches, and both systems share the depth steps: each step is N samples of the slower (torsional)
wave, N the least whole number whose faster (axial, fractional) shifts, with their stencils, reach no
further (3 for steel); a record too coarsely sampled for ``depth_step`` is first interpolated in time
(cubic Lagrange, ``upsampling_`` times finer) and the result decimated back. Every array keeps the
record's length, NaN where the marching's stencils have left the record.

Validity (7.1, "these estimations only hold if we have |u| > v_c for all drill-string points"): the
estimate at the bit at time t depends on the state at depth x over |s - t| <= (the slower travel time
from x to the bit) (plus the stencils), so it is valid only if every point of that cone slides faster
than v_c (1 + ``margin``). A point of the static band there would be marched with a wrong (kinetic)
force; the first such point in any cone is itself reconstructed right (the cone above it slides), so
checking the reconstructed speeds over the cones finds every one, as far as the record resolves it. A
front shorter than the distance a wave travels in one sample (a stuck stretch's release sends such
fronts) is smoothed over that distance, and behind it the string can slide slower than any sample
shows; so a point counts by the least speed it can have between samples, its reconstructed speed less
its largest change within one record sample either side (docs/decisions.md, "The validity mask").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import maximum_filter1d, minimum_filter1d

from estimators.reconstruction.filtering import wave_transfer_matrix
from estimators.reconstruction.fir import reach, shifted, split_lag
from estimators.reconstruction.waves import WaveSection, axial_sections, torsional_sections
from estimators.well import Section, Well

#: The marching's depth step with side friction is at most this long (m) (docs/decisions.md, "Depth step").
DEFAULT_DEPTH_STEP = 10.0
#: Largest number of samples of the slower wave per depth step.
MAX_STEP_SAMPLES = 8
#: A point counts as sliding when |u| > v_c (1 + margin) (docs/decisions.md, "The validity mask").
DEFAULT_SLIDING_MARGIN = 0.1
#: Fixed-point steps of the new point's contact force.
CONTACT_ITERATIONS = 2


@dataclass(frozen=True)
class TopRecord:
    """The measured top signals on a uniform grid: velocity (m/s), force (N, compression positive) and, with
    torsion, angular velocity (rad/s) and torque (N m)."""

    velocity: np.ndarray
    force: np.ndarray
    angular_velocity: np.ndarray | None = None
    torque: np.ndarray | None = None

    @property
    def torsion(self) -> bool:
        return self.angular_velocity is not None


@dataclass(frozen=True)
class StringState:
    """The reconstructed state at some depths: ``depth`` (m, shape (m,)), and per depth and sample (m, n):
    ``velocity`` v (m/s), ``force`` w (N), ``angular_velocity`` Omega (rad/s) and ``torque`` tau (N m) (None
    without torsion), ``sliding_speed`` |u| (m/s); NaN where the marching has not reached."""

    depth: np.ndarray
    velocity: np.ndarray
    force: np.ndarray
    angular_velocity: np.ndarray | None
    torque: np.ndarray | None
    sliding_speed: np.ndarray


@dataclass(frozen=True)
class MarchedString:
    """The marching's result on the record's samples (NaN where it has not reached): at the bit (x = L) the
    string force w (N), velocity v (m/s), torque tau and angular velocity Omega (N m, rad/s; None without
    torsion); ``sliding``: whether every point of the estimate's cone slides faster than v_c (1 + margin)
    (all True without side friction); ``slowest``: the least |u| / v_c over the string at each sample (inf
    without friction); ``profiles``: the state at the requested depths (or None)."""

    bit_force: np.ndarray
    bit_velocity: np.ndarray
    bit_torque: np.ndarray | None
    bit_angular_velocity: np.ndarray | None
    sliding: np.ndarray
    slowest: np.ndarray
    profiles: StringState | None = None


@dataclass(frozen=True)
class _Stretch:
    """A part [start, end] of section ``index`` along which the wall's contact is smooth (theta' = ``slope``)."""

    index: int
    start: float
    end: float
    slope: float


def _stretches(well: Well, breaks: list[float]) -> list[_Stretch]:
    """The string cut at the junctions and at ``breaks`` (m, inside it)."""
    md, inc = np.array(well.survey.md), np.array(well.survey.inclination)
    points = sorted({*well.edges, *(b for b in breaks if 0.0 < b < well.length)})
    out = []
    for a, b in zip(points[:-1], points[1:]):
        middle = 0.5 * (a + b)
        k = int(np.searchsorted(md, middle, side="right"))
        slope = 0.0 if k in (0, len(md)) else float((inc[k] - inc[k - 1]) / (md[k] - md[k - 1]))
        out.append(_Stretch(well.section_index(middle), a, b, slope))
    return out


class _Contact:
    """The wall's kinetic friction on the points of one stretch (docs/model.md, section 7.1)."""

    def __init__(self, well: Well, stretch: _Stretch, torsion: bool) -> None:
        s: Section = well.sections[stretch.index]
        self.well, self.slope, self.torsion = well, stretch.slope, torsion
        self.mu = well.friction.kinetic
        self.damping, self.mass = s.damping, s.mass_per_length
        self.weight = s.area * (s.density - well.mud_density) * well.gravity  # q_b, N/m
        self.radius = s.outer_radius if torsion else 0.0
        self.t_damping = s.torsional_damping if torsion else 0.0
        self.inertia = s.inertia_per_length if torsion else 1.0

    def base(self, x: float) -> float:
        """q_b sin(theta) + W_g theta' at depth x (N/m): F_N = |base + w~ theta'|."""
        theta = float(self.well.survey.inclination_at(x))
        return self.weight * math.sin(theta) + float(self.well.gravity_load(x)[0]) * self.slope

    def speed(self, v: np.ndarray, omega: np.ndarray | None) -> np.ndarray:
        """|u| = sqrt(v^2 + (r_o Omega)^2) (|v| without torsion), m/s."""
        return np.abs(v) if omega is None else np.hypot(v, self.radius * omega)

    def wall(
        self, base: float, v: np.ndarray, shifted_force: np.ndarray, omega: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """mu_k F_N / |u| (N s/m^2) and |u| (m/s): the wall's force per length is that times -u."""
        speed = self.speed(v, omega)
        if self.mu == 0.0:
            return np.zeros_like(v), speed
        normal = np.abs(base + shifted_force * self.slope)
        return np.divide(self.mu * normal, speed, out=np.zeros_like(speed), where=speed > 0.0), speed

    def sources(
        self, base: float, v: np.ndarray, shifted_force: np.ndarray, omega: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """S of the axial and the torsional systems (1/s times the velocity): damping and kinetic friction."""
        wall, _ = self.wall(base, v, shifted_force, omega)
        axial = self.damping * v + wall * v / self.mass
        if omega is None:
            return axial, None
        return axial, self.t_damping * omega + wall * self.radius**2 * omega / self.inertia


def _half_step(
    waves: WaveSection, h: float, dt: float, velocity: np.ndarray, force: np.ndarray, source: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One depth step c h of one wave system: the new velocity (explicit) and the new force before its own
    point's source, F0; the new force is F0 - (Z h / 2) S_new."""
    lag, z = h / dt, waves.impedance
    plus = shifted(velocity + force / z, lag)
    minus = shifted(velocity - force / z, -lag)
    s_a, s_b = shifted(source, lag), shifted(source, -lag)
    new_velocity = 0.5 * (plus + minus) + 0.25 * h * (s_b - s_a)
    return new_velocity, 0.5 * z * (plus - minus - 0.5 * h * (s_a + s_b))


def march_waves(
    sections: tuple[WaveSection, ...], dt: float, velocity: np.ndarray, force: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(V, F) at the string's end from (V, F) at its top of one wave system with damping only (no friction):
    per section floor(tau/dt) steps of dt and one of the rest; the record's length, NaN over at most
    sum(floor(tau_i/dt) + 2) samples at each end."""
    v, f = np.asarray(velocity, dtype=float), np.asarray(force, dtype=float)
    for waves in sections:
        whole, fraction = split_lag(waves.travel_time / dt)
        for h in [dt] * whole + ([fraction * dt] if fraction > 0.0 else []):
            v, f0 = _half_step(waves, h, dt, v, f, waves.damping * v)
            f = f0 - 0.5 * waves.impedance * h * waves.damping * v
    return v, f


def step_samples(well: Well) -> int:
    """N: samples of the torsional wave per shared depth step, the least whose axial shifts reach no further
    (:func:`estimators.reconstruction.fir.reach`), at most :data:`MAX_STEP_SAMPLES`."""
    ratio = max(s.torsional_wave_speed / s.wave_speed for s in well.sections)
    return next((n for n in range(1, MAX_STEP_SAMPLES) if math.floor(n * ratio + 1e-9) + 2 <= n), MAX_STEP_SAMPLES)


def upsample(signal: np.ndarray, factor: int) -> np.ndarray:
    """``signal`` on a grid ``factor`` times finer (cubic Lagrange between samples, NaN past the last whole
    stencil), ending at the last sample."""
    if factor == 1:
        return np.asarray(signal, dtype=float)
    fine = np.full((signal.size, factor), np.nan)
    for q in range(factor):
        fine[:, q] = shifted(signal, -q / factor)
    return fine.ravel()[: (signal.size - 1) * factor + 1]


def march_string(
    well: Well,
    dt: float,
    top: TopRecord,
    *,
    friction: bool = True,
    margin: float = DEFAULT_SLIDING_MARGIN,
    depth_step: float = DEFAULT_DEPTH_STEP,
    depths: tuple[float, ...] = (),
) -> MarchedString:
    """The state at the bit from the top record (module docstring), with the well's kinetic side friction
    (``friction``, when the well has any), the torsion when ``top`` has it, the validity mask for ``margin``
    and the state at ``depths`` (m)."""
    friction = friction and well.friction.static > 0.0
    if not friction:
        return _march_free(well, dt, top, depths)
    return _march_coupled(well, dt, top, margin, depth_step, depths)


def _march_free(well: Well, dt: float, top: TopRecord, depths: tuple[float, ...]) -> MarchedString:
    """Without friction the systems are independent: each marches alone on its own exact grid."""
    if depths:
        raise ValueError("depths: the state along the string is kept by the marching with side friction only")
    v, w = march_waves(axial_sections(well), dt, top.velocity, top.force)
    omega = torque = None
    if top.torsion:
        omega, torque = march_waves(torsional_sections(well), dt, top.angular_velocity, top.torque)
    n = v.size
    return MarchedString(
        w + float(well.gravity_load(well.length)[0]), v, torque, omega, np.ones(n, bool), np.full(n, np.inf)
    )


def _depth_steps(stretch: _Stretch, length: float) -> list[float]:
    """The steps across a stretch: whole steps of ``length`` (m) and the rest, in (0, length]."""
    count = max(1, math.ceil((stretch.end - stretch.start) / length - 1e-9))
    return [length] * (count - 1) + [stretch.end - stretch.start - (count - 1) * length]


@dataclass(frozen=True)
class _Plan:
    """The shared depth grid of the marching with friction: ``factor`` (the record's upsampling), the depth
    steps of each stretch, and the samples each step's stencils reach (on the fine grid)."""

    factor: int
    steps: list[tuple[_Stretch, list[float]]]
    reaches: list[int]

    def lost(self) -> int:
        """Samples of the record lost at each end (a bound, exact or one over): the stencils' reach, plus the
        upsampling's first (last) interval."""
        fine = sum(self.reaches) + (self.factor if self.factor > 1 else 0)
        return math.ceil(fine / self.factor - 1e-9)


def _coupled_plan(well: Well, dt: float, torsion: bool, depth_step: float, depths: tuple[float, ...]) -> _Plan:
    axial = axial_sections(well)
    slow = torsional_sections(well) if torsion else axial
    samples = step_samples(well) if torsion else 1
    factor = max(1, math.ceil(samples * max(s.wave_speed for s in slow) * dt / depth_step - 1e-9))
    fine = dt / factor
    steps = [
        (st, _depth_steps(st, samples * slow[st.index].wave_speed * fine))
        for st in _stretches(well, [*well.survey.md, *depths])
    ]
    reaches = [
        max(reach(d / axial[st.index].wave_speed / fine), reach(d / slow[st.index].wave_speed / fine))
        for st, lengths in steps
        for d in lengths
    ]
    return _Plan(factor, steps, reaches)


def lost_samples(
    well: Well, dt: float, *, torsion: bool, friction: bool = True, depth_step: float = DEFAULT_DEPTH_STEP
) -> int:
    """Samples of a record of step dt (s) that :func:`march_string` leaves NaN at each end."""
    if friction and well.friction.static > 0.0:
        return _coupled_plan(well, dt, torsion, depth_step, ()).lost()
    systems = [axial_sections(well), *([torsional_sections(well)] if torsion else [])]
    return max(sum(reach(w.travel_time / dt) for w in waves) for waves in systems)


def _march_coupled(
    well: Well, dt: float, top: TopRecord, margin: float, depth_step: float, depths: tuple[float, ...]
) -> MarchedString:
    torsion = top.torsion
    axial = axial_sections(well)
    slow = torsional_sections(well) if torsion else axial
    plan = _coupled_plan(well, dt, torsion, depth_step, depths)
    factor = plan.factor
    fine = dt / factor
    state = _State(
        upsample(top.velocity, factor),
        upsample(top.force, factor),
        upsample(top.angular_velocity, factor) if torsion else None,
        upsample(top.torque, factor) if torsion else None,
    )
    reaches = plan.reaches
    below = np.concatenate((np.cumsum(reaches[::-1])[::-1], [0]))  # samples of the cone below each node
    threshold = well.friction.velocity * (1.0 + margin)
    invalid = np.zeros(state.v.size, bool)
    slowest = np.full(state.v.size, np.inf)
    kept: dict[float, tuple] = {}
    node = 0
    for st, lengths in plan.steps:
        contact = _Contact(well, st, torsion)
        x, base = st.start, contact.base(st.start)
        speed = contact.speed(state.v, state.omega)
        if node == 0 or st.start in depths:
            kept[st.start] = (*state, speed)
        for k, d in enumerate(lengths):
            _mark(speed, threshold, int(below[node]), factor, invalid, slowest, well.friction.velocity)
            x = st.end if k == len(lengths) - 1 else x + d
            new_base = contact.base(x)
            state = _step(contact, axial[st.index], slow[st.index], d, fine, state, base, new_base)
            base = new_base
            speed = contact.speed(state.v, state.omega)
            node += 1
    _mark(speed, threshold, 0, factor, invalid, slowest, well.friction.velocity)
    kept[well.length] = (*state, speed)
    decimate = slice(0, None, factor)
    profiles = _profiles(well, kept, depths, decimate) if depths else None
    v, w, omega, tau = state
    gravity = float(well.gravity_load(well.length)[0])
    finite = np.isfinite(v) & np.isfinite(w) & (True if omega is None else np.isfinite(omega) & np.isfinite(tau))
    sliding = (~invalid & finite)[decimate]
    return MarchedString(
        (w + gravity)[decimate],
        v[decimate],
        tau[decimate] if torsion else None,
        omega[decimate] if torsion else None,
        sliding,
        slowest[decimate],
        profiles,
    )


@dataclass(frozen=True)
class _State:
    """The marching's state at one depth: v, w~, Omega, tau (None without torsion) on the fine samples."""

    v: np.ndarray
    w: np.ndarray
    omega: np.ndarray | None
    tau: np.ndarray | None

    def __iter__(self):
        return iter((self.v, self.w, self.omega, self.tau))


def _unresolved_lower_bound(speed: np.ndarray, reach: int) -> np.ndarray:
    """The least speed (m/s) a point may have at each sample: its speed less the largest change of it within
    ``reach`` samples (one record sample) either side, min(low, 2 speed - high) with low and high the least
    and largest speed there; NaN where the speed is NaN."""
    finite = np.isfinite(speed)
    low = minimum_filter1d(np.where(finite, speed, np.inf), 2 * reach + 1)
    high = maximum_filter1d(np.where(finite, speed, -np.inf), 2 * reach + 1)
    return np.minimum(low, 2.0 * speed - high)


def _mark(
    speed: np.ndarray,
    threshold: float,
    cone: int,
    reach: int,
    invalid: np.ndarray,
    slowest: np.ndarray,
    velocity: float,
) -> None:
    """Mark invalid the bit's samples whose cone (``cone`` samples either side) holds a point that may be at or
    below the threshold speed: its speed's lower bound over one record sample (``reach`` samples) either side
    (:func:`_unresolved_lower_bound`); keep the least |u| / v_c."""
    invalid |= maximum_filter1d(_unresolved_lower_bound(speed, reach) <= threshold, 2 * cone + 1)
    np.fmin(slowest, speed / velocity, out=slowest)


def _step(
    contact: _Contact,
    axial: WaveSection,
    twist: WaveSection,
    d: float,
    dt: float,
    state: _State,
    base: float,
    new_base: float,
) -> _State:
    """One depth step d (m) of both systems with the wall's friction (module docstring)."""
    v, w, omega, tau = state
    s_axial, s_twist = contact.sources(base, v, w, omega)
    h_a, h_t = d / axial.wave_speed, d / twist.wave_speed
    v_new, w0 = _half_step(axial, h_a, dt, v, w, s_axial)
    omega_new, tau0 = (None, None) if omega is None else _half_step(twist, h_t, dt, omega, tau, s_twist)
    z_h = 0.5 * axial.impedance * h_a
    w_new = w0 - z_h * contact.damping * v_new
    for _ in range(CONTACT_ITERATIONS):
        s_axial, s_twist = contact.sources(new_base, v_new, w_new, omega_new)
        w_new = w0 - z_h * s_axial
    tau_new = None if omega is None else tau0 - 0.5 * twist.impedance * h_t * s_twist
    return _State(v_new, w_new, omega_new, tau_new)


def _profiles(well: Well, kept: dict[float, tuple], depths: tuple[float, ...], decimate: slice) -> StringState:
    for d in depths:
        if not (0.0 <= d <= well.length):
            raise ValueError(f"depths: {d!r} m is out of range: allowed 0 to {well.length:g} m")
    depth = np.array(sorted({float(d) for d in depths}))
    rows = [kept[d] for d in depth]
    gravity = well.gravity_load(depth)

    def stack(k: int) -> np.ndarray | None:
        return None if rows[0][k] is None else np.array([r[k][decimate] for r in rows])

    return StringState(depth, stack(0), stack(1) + gravity[:, None], stack(2), stack(3), stack(4))


@dataclass(frozen=True)
class SlidingStep:
    """One depth step of the marching linearized about steady sliding (:func:`sliding_steps`): the axial and
    torsional waves with the friction's damping, and ``coupling`` (4, 4), the rest of the linearization's
    d(V, W~, Omega, tau)/dx per unit of each (1/m, in the units of the channels)."""

    axial: WaveSection
    torsional: WaveSection | None
    coupling: np.ndarray


def sliding_steps(
    well: Well,
    velocity: float,
    force: float,
    angular_velocity: float | None = None,
    depth_step: float = DEFAULT_DEPTH_STEP,
) -> list[SlidingStep]:
    """The marching linearized about the string sliding steadily at the top's mean velocity (m/s), force (N) and
    angular velocity (rad/s; None without torsion): the linear map it applies to small perturbations (noise) of
    the top signals, in steps of at most ``depth_step`` m along the contact's smooth stretches.

    Steady sliding: v and Omega are uniform and w~' = -m S_axial (the marching's equation without time
    dependence) with F_N = |base + w~ theta'| along the way. With g = mu_k F_N / |u| the sources are
    m S_axial = m k v + g v and I S_torsion = I k_t Omega + g r_o^2 Omega, and the perturbations obey
    W~' = -m (i omega V) - d(m S_axial), tau' = -I (i omega Omega) - d(I S_torsion) with

        d(m S_axial) = (m k + g (1 - v^2/|u|^2)) dv + (mu_k s theta' v / |u|) dw~ - (g v r_o^2 Omega / |u|^2) dOmega
        d(I S_torsion) = (I k_t + g r_o^2 v^2/|u|^2) dOmega + (mu_k s theta' r_o^2 Omega / |u|) dw~
                         - (g r_o^2 Omega v / |u|^2) dv,

    s = sign(base + w~ theta') (F_N's derivative in w~ is s theta'). The first terms are each system's damping
    (its :class:`WaveSection`), the others the ``coupling``: chiefly F_N(w~), which puts the force's noise into
    the wall torque."""
    torsion = angular_velocity is not None
    axial = axial_sections(well)
    twist = torsional_sections(well) if torsion else axial
    omega = float(angular_velocity) if torsion else 0.0
    shifted = float(force)
    steps: list[SlidingStep] = []
    for st in _stretches(well, list(well.survey.md)):
        contact = _Contact(well, st, torsion)
        speed = float(contact.speed(np.array([velocity]), np.array([omega]) if torsion else None)[0])
        r2 = contact.radius**2
        share = (velocity / speed) ** 2 if speed > 0.0 else 0.0
        x = st.start
        for d in _depth_steps(st, depth_step):
            middle = shifted + 0.5 * d * _steady_slope(contact, x, shifted, velocity, omega)  # midpoint rule
            g = _steady_wall(contact, x + 0.5 * d, middle, velocity, omega)
            sign = math.copysign(1.0, contact.base(x + 0.5 * d) + middle * contact.slope)
            shifted += d * _steady_slope(contact, x + 0.5 * d, middle, velocity, omega)
            x += d
            a, t = axial[st.index], twist[st.index]
            coupling = np.zeros((4, 4))
            if speed > 0.0:
                normal = contact.mu * sign * contact.slope / speed  # d(mu_k F_N)/dw~ / |u|
                coupling[1, 1] = -normal * velocity
                coupling[1, 2] = g * velocity * r2 * omega / speed**2
                coupling[3, 1] = -normal * r2 * omega
                coupling[3, 0] = g * r2 * omega * velocity / speed**2
            steps.append(
                SlidingStep(
                    WaveSection(d, a.wave_speed, a.impedance, a.damping + g * (1.0 - share) / contact.mass),
                    WaveSection(d, t.wave_speed, t.impedance, t.damping + g * r2 * share / contact.inertia)
                    if torsion
                    else None,
                    coupling,
                )
            )
    return steps


def sliding_transfer_matrix(steps: list[SlidingStep], frequency: np.ndarray) -> np.ndarray:
    """T[a, b, f]: (V, W~, Omega, tau)(L) = T (V, W~, Omega, tau)(0) of the linearized marching
    (:func:`sliding_steps`, with torsion), f in Hz: per step the two systems' exact transfer matrices with their damping
    (:func:`~estimators.reconstruction.filtering.wave_transfer_matrix`), then the coupling to first order
    (I + C d): its terms are weak over a step (mu_k theta' r_o^2 Omega / |u| d ~ 3e-4 N m of torque per N of
    force in the paper's build, the others carry v / |u| ~ 0.03), and the Monte Carlo check bounds the rest."""
    n = np.size(frequency)
    total = np.broadcast_to(np.eye(4, dtype=complex)[:, :, None], (4, 4, n)).copy()
    for step in steps:
        block = np.zeros((4, 4, n), dtype=complex)
        block[:2, :2] = wave_transfer_matrix((step.axial,), frequency)
        block[2:, 2:] = wave_transfer_matrix((step.torsional,), frequency)
        block = np.einsum("ab,bcf->acf", np.eye(4) + step.coupling * step.axial.length, block)
        total = np.einsum("abf,bcf->acf", block, total)
    return total


def sliding_sections(
    well: Well,
    velocity: float,
    force: float,
    angular_velocity: float | None = None,
    depth_step: float = DEFAULT_DEPTH_STEP,
) -> tuple[tuple[WaveSection, ...], ...]:
    """Each system's waves of :func:`sliding_steps` (axial, and torsional with torsion), the coupling left out:
    the noise of each pair alone to the extent the other's does not leak into it."""
    steps = sliding_steps(well, velocity, force, angular_velocity, depth_step)
    axial = tuple(s.axial for s in steps)
    return (axial, tuple(s.torsional for s in steps)) if angular_velocity is not None else (axial,)


def _steady_wall(contact: _Contact, x: float, shifted_force: float, velocity: float, omega: float) -> float:
    """g = mu_k F_N / |u| (N s/m^2) at depth x of a string sliding steadily (:func:`sliding_sections`)."""
    twist = np.array([omega]) if contact.torsion else None
    return float(contact.wall(contact.base(x), np.array([velocity]), np.array([shifted_force]), twist)[0][0])


def _steady_slope(contact: _Contact, x: float, shifted_force: float, velocity: float, omega: float) -> float:
    """dw~/dx = -m S_axial (N/m) of steady sliding at depth x."""
    return -(contact.mass * contact.damping + _steady_wall(contact, x, shifted_force, velocity, omega)) * velocity
