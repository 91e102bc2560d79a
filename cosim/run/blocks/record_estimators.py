"""Estimators that need the whole record: blocks that record during the run and estimate at its end.

Each is a :class:`cosim.engine.adapters.BatchBlock` on the measured top signals (``top_force``
N, ``top_velocity`` m/s, as the sensors give them); ``result()`` runs the estimator on what it
recorded. They exist because the paper's reconstruction needs advanced values of the top
signals (up to the travel time ahead) and Algorithm 1 a record, not a sample (Algorithm 3 runs
online on a sliding window: :mod:`cosim.run.blocks.network_tracking`).

* :func:`calibration_estimate`: the well calibrated from the record (its result, a fitted
  :class:`estimators.calibration.WellCalibrator`, gives the others their well when it runs);
* :func:`record_reconstruction`: the bit states on the valid window (batch, paper section 4);
* :func:`swd_estimate`: Algorithm 1 on the geophones' record of the true bit force (it also
  records ``bit_force``, the FMU's true w(t, L), as the geophones see it) over the last ``window``
  seconds, through the rock there (:func:`cosim.run.geophones.recorded_rock`, the rule of ``simulate
  --swd-out`` too), with the bit force reconstructed from the measured top signals over those seconds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from cosim.engine.adapters import BatchBlock
from cosim.engine.block import signal_ports
from cosim.io.signals import TOP_AXIAL, TOP_TORSION
from cosim.run.geophones import GeophoneArray, window_start
from estimators.checks import require
from estimators.pipelines import RockEstimate, estimate_swd
from estimators.reconstruction import BitEstimate, BitReconstructor, record_step
from estimators.reconstruction.options import default_method
from estimators.swd import BitPosition, SwdRecord
from estimators.well import Well

#: The measured top signals the record estimators take.
TOP_PORTS = tuple(signal_ports(TOP_AXIAL))
#: The top's rotation, which the record reconstruction also takes with torsion.
TORSION_PORTS = tuple(signal_ports(TOP_TORSION))


def calibration_estimate(name: str, well: Well, options: dict[str, object], period: float | None) -> BatchBlock:
    """Block whose ``result()`` is a :class:`estimators.calibration.WellCalibrator` (``options``: its keywords but
    the period; ``period``: the drive's, s, or None to find it) fitted on the record from ``well``."""
    from estimators.calibration import WellCalibrator

    def run(t: np.ndarray, top_force: np.ndarray, top_velocity: np.ndarray) -> WellCalibrator:
        return WellCalibrator(well, **options, period=period).fit(t, top_force, top_velocity)

    return BatchBlock(name, run, TOP_PORTS)


def record_reconstruction(name: str, well: Well, options: dict[str, object], torsion: bool = False) -> BatchBlock:
    """Block whose ``result(well=...)`` is the :class:`estimators.reconstruction.BitEstimate` of the record
    (``options``: :class:`estimators.reconstruction.BitReconstructor` keywords; the method, unless given, the
    characteristics for a well with side friction, section 7.1) with ``well`` (default: the one given here),
    with the bit's rotation when ``torsion``."""
    options = {"method": default_method(well.friction.static > 0.0), **options, "torsion": torsion}
    given = well

    def run(
        t: np.ndarray,
        top_force: np.ndarray,
        top_velocity: np.ndarray,
        top_torque: np.ndarray | None = None,
        top_angular_velocity: np.ndarray | None = None,
        well: Well = given,
    ) -> BitEstimate:
        return (
            BitReconstructor(well, **options)
            .fit(t)
            .reconstruct(t, top_force, top_velocity, top_torque, top_angular_velocity)
        )

    return BatchBlock(name, run, TOP_PORTS + (TORSION_PORTS if torsion else ()))


@dataclass(frozen=True)
class SwdOutcome:
    """Algorithm 1's estimate and the rock the geophone record was made with (vp, vs in m/s)."""

    estimate: RockEstimate
    vp: float
    vs: float


def swd_window_needed(well: Well, array: GeophoneArray) -> float:
    """The shortest bit-force window (s) Algorithm 1 can use: the gather and the reconstruction's travel time at
    each end (the reconstructed bit force exists only on the record shrunk by it)."""
    return array.duration + 2.0 * well.travel_time


def swd_estimate(
    name: str,
    well: Well,
    velocities: tuple[float, float],
    window: float,
    array: GeophoneArray,
    options: dict[str, object],
) -> BatchBlock:
    """Block whose ``result(well=...)`` is Algorithm 1's :class:`SwdOutcome` on the last ``window`` s of the
    record (at least :func:`swd_window_needed`) with ``well`` (default: the one given here, which the geophones'
    record is made with). velocities: (vp, vs), m/s, of the rock the geophones' record is made through
    (:func:`cosim.run.geophones.recorded_rock`); array: the geophones; options: the reconstruction's keywords."""
    require(
        window >= swd_window_needed(well, array),
        "[estimators.swd] window",
        f">= {swd_window_needed(well, array):.3f} s (the {array.duration:g} s gather and the reconstruction's "
        "travel time at each end)",
        window,
    )
    vp, vs = velocities
    given = well

    def run(
        t: np.ndarray, top_force: np.ndarray, top_velocity: np.ndarray, bit_force: np.ndarray, well: Well = given
    ) -> SwdOutcome:
        dt = record_step(t)
        first = window_start(t, window)
        # the geophones record the true bit (the scenario's well); the processing places it with ``well``
        true = array.record(BitPosition.of_well(given), vp, vs, bit_force[first:], dt)
        record = SwdRecord(
            true.data, true.receiver_x, true.t0, true.dt, BitPosition.of_well(well), (float(t[first]), float(t[-1]))
        )
        reconstructor = BitReconstructor(well, **options).fit(t)
        began = time.perf_counter()
        bit = reconstructor.reconstruct(t[first:], top_force[first:], top_velocity[first:])
        elapsed = time.perf_counter() - began
        return SwdOutcome(estimate_swd(well, bit, record, reconstruction_time=elapsed), vp, vs)

    return BatchBlock(name, run, (*TOP_PORTS, *signal_ports(("bit_force",))))
