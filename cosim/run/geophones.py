"""The geophone array: surface SWD records radiated by the simulator's true bit force (paper section 6.2.1).

The block between the simulator and Algorithm 1: as in the paper ("using the
simulated weight-on-bit and the (known) value of Vp, we compute the radiation
patterns for each sensor to which we add noise"), the forward model (32)-(34) of
:func:`estimators.swd.simulate_record` turns the TRUE bit force w(t, L) (N, the
FMU's ``bit_force``) into a source-compensated gather at surface receivers, with the
rock's own Vp and Vs (m/s) from the scenario's ``[rock] vp, vs``. Noise (42) per
channel: white Gaussian, variance var(noise-free trace)/SNR, seeded.

One rule for the run's ``[estimators.swd]`` and ``drillcosim simulate --swd-out``: the geophones record
the true bit force of the last ``window`` seconds of the run (``[estimators.swd] window``, default
10 s: :func:`swd_window`), through the rock at the bit over those seconds (:func:`recorded_rock`); a
formation change inside them is refused (the gather would hold two rocks' arrivals).

Record file (``drillcosim simulate --swd-out FILE``, :func:`cosim.run.report.write_scenario_record`): the
.npz of :meth:`estimators.swd.SwdRecord.save`, arrays

* ``data`` (2, n_receivers, n_samples), m: [0] radial (P, eq. 33), [1] transverse (S, eq. 34);
* ``receiver_x`` (n_receivers,), m: surface positions in the well's vertical plane,
  origin at the well head, positive toward the well's departure;
* ``t0``, ``dt`` (s): sample i at t0 + i dt, time zero = source time;
* ``bit`` (3,): the bit's departure (m), true vertical depth (m), inclination (rad);
* ``components``: ("radial", "transverse");
* ``span`` (2,), s: the first and last time of the bit force recorded, in the run's clock (the
  measurement file's ``t``): ``estimate swd`` takes the reconstructed bit force of those seconds.

Eq. (31) is a regression: it maps the rock's Vp to an eps that is not the simulated
one (10.41 / 55.99 / 177.97 MPa for the paper's sand, sandstone, granite against the
simulated 11 / 57 / 175 MPa). The geophones use the rock's true Vp (the physics), so
Algorithm 1 recovers (31) of the true Vp, and its error against the simulated eps has
that floor (docs/decisions.md, "SWD's truth").
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from cosim.scenarios.estimators import SCHEMA as ESTIMATOR_SCHEMA
from cosim.scenarios.loader import Scenario
from estimators.reconstruction import record_step
from estimators.swd import DEFAULT_DT, BitPosition, SwdRecord, paper_receivers, simulate_record

#: Seed stream of the SWD noise beside the top sensors' (SeedSequence entropy [seed, 2]; the sensors use 0 and 1).
SWD_SEED_STREAM = 2
#: Default record length, s: holds the S arrival at the farthest paper receiver (2534 m) for Vs >= 850 m/s.
DEFAULT_DURATION = 3.0


@dataclass(frozen=True)
class GeophoneArray:
    """Surface receivers at ``receiver_x`` (m; default the paper's 2 x 50 at 25 m), records of
    ``duration`` s every ``dt`` s, noise at ``snr`` per channel (None: noise-free), seeded by ``seed``."""

    receiver_x: np.ndarray = field(default_factory=paper_receivers)
    duration: float = DEFAULT_DURATION
    dt: float = DEFAULT_DT
    snr: float | None = None
    seed: int | np.random.Generator | None = 0

    def record(self, bit: BitPosition, vp: float, vs: float, bit_force: np.ndarray, force_dt: float) -> SwdRecord:
        """The gather of the bit force w(t, L) (N, sampled every force_dt s) radiated from ``bit``
        through a rock of velocities vp, vs (m/s)."""
        return simulate_record(
            bit_force,
            force_dt,
            bit,
            vp,
            vs,
            receiver_x=self.receiver_x,
            duration=self.duration,
            dt=self.dt,
            snr=self.snr,
            random_state=self.seed,
        )


def swd_window(scenario: Scenario) -> float:
    """The seconds of bit force the geophones record (s): the scenario's ``[estimators.swd] window``, or its
    default (10 s)."""
    swd = scenario.estimators.swd
    return swd.window if swd is not None else ESTIMATOR_SCHEMA["swd"]["window"].default


def recorded_rock(scenario: Scenario, window: float) -> tuple[float, float]:
    """(vp, vs) in m/s of the rock the geophones record through: the rock at the bit over the last ``window``
    seconds of the run, the record's span (:func:`window_start`): ``[rock]``, or the last ``[[rock.changes]]``
    before the span. ValueError when a formation change falls inside the span (its gather would hold the
    arrivals of two rocks, which no one pair of velocities describes), when that rock has no vp, vs, or when the
    window is longer than the run (the record would be shorter than the window it is labelled with)."""
    end = scenario.start_time + scenario.duration
    start = end - window
    inside = [c for c in scenario.rock_changes if start < c.time < end]
    if inside:
        raise ValueError(
            f"{scenario.source}: the SWD record's span, the last {window:g} s of the run ({start:g} to "
            f"{end:g} s), holds the formation change at {inside[0].time:g} s ([[rock.changes]]): "
            f"allowed a span in one rock: [estimators.swd] window <= {end - inside[-1].time:g} s, or a "
            "run that ends later"
        )
    before = [c for c in scenario.rock_changes if c.time <= start]
    if before:
        rock, where = before[-1], f"the [[rock.changes]] at {before[-1].time:g} s"
        velocities = {"vp": rock.vp, "vs": rock.vs}
    else:
        where, velocities = "[rock]", {key: scenario.data["rock"].get(key) for key in ("vp", "vs")}
    missing = [key for key, value in velocities.items() if value is None]
    if missing:
        raise ValueError(
            f"{scenario.source}: {where} has no {' and '.join(missing)}: the geophones need the P and S "
            "velocities (m/s) of the rock they record through, or a catalogue name"
        )
    if window > scenario.duration:
        default = " (its default)" if scenario.estimators.swd is None else ""
        raise ValueError(
            f"{scenario.source}: [estimators.swd] window = {window:g} s{default} is out of range: allowed at most "
            f"the run's {scenario.duration:g} s ([simulation] duration)"
        )
    return float(velocities["vp"]), float(velocities["vs"])


def window_start(t: np.ndarray, window: float) -> int:
    """The index of the first sample of the last ``window`` s of a record sampled at times t (s)."""
    return max(0, t.size - round(window / record_step(t)) - 1)


def scenario_record(
    scenario: Scenario, t: np.ndarray, bit_force: np.ndarray, array: GeophoneArray, window: float | None = None
) -> SwdRecord:
    """The SWD record of one simulated run: the true bit force (N) at times t (s) over the last ``window`` s
    (default :func:`swd_window`), radiated from the scenario's bit through the rock there (:func:`recorded_rock`)."""
    window = swd_window(scenario) if window is None else window
    vp, vs = recorded_rock(scenario, window)
    first = window_start(t, window)
    record = array.record(BitPosition.of_well(scenario.well), vp, vs, bit_force[first:], record_step(t))
    return replace(record, span=(float(t[first]), float(t[-1])))
