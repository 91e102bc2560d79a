"""A run's summary figures, as pure functions of its arrays and its record estimators' results.

Every figure is ``name -> (value, unit)`` (:data:`Figures`, SI units; a list for per-change values, None where
there is nothing to measure). :func:`run_figures` assembles those of a
:class:`~cosim.run.simulation.SimulationResult` (its ``summary()``, the run's ``summary.json``, a sweep's
row); :func:`reconstruction_figures` are those of a bit estimate against the truth, which the run (prefixed
``record_``) and ``drillcosim reconstruct`` share. Q and Q_ac are (41) of the paper in dB
(:func:`estimators.metrics.quality`); the stick-slip severity is (max - min) / (2 mean) of the bit's angular
velocity over a sliding window (:func:`estimators.metrics.stick_slip_severity`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from cosim.io.signals import BIT_AXIAL, BIT_TORSION
from cosim.io.signals import unit as signal_unit
from cosim.io.signals import units as signal_units
from cosim.scenarios.loader import TOP_SIGNALS
from estimators.metrics import quality, quality_ac, settling_time, stick_slip_severity
from estimators.reconstruction import BitEstimate, reconstruction_quality
from estimators.reconstruction.options import DEFAULT_SEVERITY_WINDOW

Figures = dict[str, tuple[object, str]]
Signals = Mapping[str, np.ndarray]

#: The online eps estimates (streamed): Algorithm 2's tracker and the network.
ONLINE_EPS = ("intrinsic_energy_estimate", "network_intrinsic_energy_estimate")
#: An online eps estimate has settled after a formation change once it stays within this of the new rock's.
SETTLED = 0.05
#: The bit signals whose estimates are scored: name -> unit (:mod:`cosim.io.signals`).
BIT_SIGNALS = signal_units((*BIT_AXIAL, *BIT_TORSION))


def largest(values: np.ndarray) -> float | None:
    """The largest finite value, or None (none: no full window)."""
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else None


def severity_samples(step: float, window: float = DEFAULT_SEVERITY_WINDOW) -> int:
    """The stick-slip severity's window of ``window`` s in samples of ``step`` s (at least one)."""
    return max(1, round(window / step))


def lift_off_index(signals: Signals) -> int | None:
    """Index of the first sample where the bit pulls on the rock (v_b < 0 m/s or a weight on bit < 0 N), or
    None. The axial model's linear bit law (8) has no lift-off: from there on the run is not physical. With
    torsion on (a ``bit_on_bottom`` signal) the FMU lets the bit leave the bottom: nothing to flag."""
    if "bit_on_bottom" in signals:
        return None
    pulling = (signals["bit_velocity"] < 0.0) | (signals["weight_on_bit"] < 0.0)
    return int(np.argmax(pulling)) if pulling.any() else None


def lift_off_warning(signals: Signals) -> str | None:
    """One line if the bit pulled on the rock (:func:`lift_off_index`), else None."""
    first = lift_off_index(signals)
    if first is None:
        return None
    return (
        f"warning: the bit pulls on the rock from t = {signals['t'][first]:g} s (bit velocity down to "
        f"{1e3 * float(np.min(signals['bit_velocity'])):.1f} mm/s, weight on bit down to "
        f"{1e-3 * float(np.min(signals['weight_on_bit'])):.1f} kN): the linear bit law has no lift-off, so the "
        "run is not physical from there on; lower the input's amplitude or raise the weight on bit"
    )


def lift_off_figures(signals: Signals) -> Figures:
    """Whether and when (s) the bit pulled on the rock, and the least weight on bit (N)."""
    first = lift_off_index(signals)
    return {
        "bit_lift_off": (first is not None, ""),
        "bit_lift_off_time": (None if first is None else float(signals["t"][first]), "s"),
        "weight_on_bit_min": (float(np.min(signals["weight_on_bit"])), "N"),
    }


def top_signal_figures(
    signals: Signals, sampled: Signals, measured: Signals, units: Mapping[str, str], sensed: Sequence[str]
) -> Figures:
    """Mean and standard deviation of each top signal in ``units`` (its unit), and for those in ``sensed`` with
    noise its SNR (42): var(sampled) / var(measured - sampled)."""
    figures: Figures = {}
    for name, unit in units.items():
        figures[f"{name}_mean"] = (float(np.mean(signals[name])), unit)
        figures[f"{name}_std"] = (float(np.std(signals[name])), unit)
        noise = measured[name] - sampled[name]
        if name in sensed and np.var(noise) > 0.0:
            figures[f"{name}_snr"] = (float(np.var(sampled[name]) / np.var(noise)), "")
    return figures


def torsion_figures(signals: Signals, speed: np.ndarray, samples: int) -> Figures:
    """The rotation's figures: the bit's angular velocity range (rad/s) and over the top drive's setpoint
    ``speed`` (rad/s, at ``signals["t"]``), the time the bit stuck (Omega_b = 0 on bottom) and spent off bottom
    (s), the top torque's mean and std (N m), the largest stick-slip severity over windows of ``samples``."""
    t, omega, on_bottom = signals["t"], signals["bit_angular_velocity"], signals["bit_on_bottom"]
    ratio = np.divide(omega, speed, out=np.full_like(omega, np.nan), where=speed > 0)
    turning = bool(np.any(speed > 0))
    step = np.diff(t, prepend=t[0])
    return {
        "bit_angular_velocity_min": (float(np.min(omega)), "rad/s"),
        "bit_angular_velocity_max": (float(np.max(omega)), "rad/s"),
        "bit_speed_ratio_min": (float(np.nanmin(ratio)) if turning else None, ""),
        "bit_speed_ratio_max": (float(np.nanmax(ratio)) if turning else None, ""),
        "bit_stuck_time": (float(np.sum(step[(omega == 0.0) & (on_bottom > 0.5)])), "s"),
        "bit_off_bottom_time": (float(np.sum(step[on_bottom < 0.5])), "s"),
        "top_torque_mean": (float(np.mean(signals["top_torque"])), signal_unit("top_torque")),
        "top_torque_std": (float(np.std(signals["top_torque"])), signal_unit("top_torque")),
        "stick_slip_severity": (largest(stick_slip_severity(omega, samples)), ""),
    }


def streamed_window(t: np.ndarray, streamed: Signals, latency: float | None) -> tuple[np.ndarray, np.ndarray]:
    """(times the streamed bit estimates at ``t`` are of: t - ``latency``, s; mask of the samples where they
    exist)."""
    estimated = t - (latency or 0.0)
    return estimated, np.isfinite(streamed["bit_force_estimate"]) & (estimated >= t[0])


def formation_changes(t: np.ndarray, change_times: Sequence[float]) -> list[tuple[int, float, float]]:
    """Per formation change at a time of ``change_times`` (s) inside ``t``: the index of the last sample before
    it, its time (s), the time of the next change or inf (s)."""
    times = [c for c in change_times if t[0] < c <= t[-1]]
    ends = [*times[1:], np.inf][: len(times)]
    return [(int(np.searchsorted(t, c)) - 1, c, end) for c, end in zip(times, ends, strict=True)]


def streamed_figures(
    signals: Signals, streamed: Signals, latency: float | None, samples: int, change_times: Sequence[float]
) -> Figures:
    """The online estimators' figures: the streamed bit estimates' latency (s), start (s), Q and Q_ac (dB)
    against the truth ``latency`` earlier and their stick-slip severity; the online eps estimates against the
    rock (:func:`online_eps_figures`); the network's last friction weight (N)."""
    figures: Figures = {}
    t = signals["t"]
    if "bit_force_estimate" in streamed:
        estimated, valid = streamed_window(t, streamed, latency)
        figures["reconstruction_latency"] = (latency, "s")
        figures["streamed_valid_from"] = (float(estimated[valid][0]), "s")
        for name in (n for n in BIT_SIGNALS if f"{n}_estimate" in streamed):
            truth = np.interp(estimated[valid], t, signals[name])
            estimate = streamed[f"{name}_estimate"][valid]
            figures[f"{name}_q"] = (quality(truth, estimate), "dB")
            figures[f"{name}_q_ac"] = (quality_ac(truth, estimate), "dB")
        if "bit_angular_velocity_estimate" in streamed:
            omega = streamed["bit_angular_velocity_estimate"][valid]
            figures["streamed_stick_slip_severity"] = (largest(stick_slip_severity(omega, samples)), "")
    online = [name for name in ONLINE_EPS if name in streamed]
    changes = formation_changes(t, change_times)
    if online:
        true = signals["intrinsic_energy"]
        figures["intrinsic_energy_true"] = (float(true[-1]), "Pa")
        figures["intrinsic_energy_true_before_changes"] = ([float(true[i]) for i, _, _ in changes], "Pa")
    for name in online:
        figures.update(online_eps_figures(name, t, streamed[name], signals["intrinsic_energy"], changes))
    if "network_friction_weight_estimate" in streamed:
        figures["network_friction_weight"] = (float(streamed["network_friction_weight_estimate"][-1]), "N")
    return figures


def online_eps_figures(
    name: str, t: np.ndarray, eps: np.ndarray, true: np.ndarray, changes: list[tuple[int, float, float]]
) -> Figures:
    """An online eps estimate ``name`` (Pa at ``t``, s) against the rock's ``true`` eps (Pa): its last value and
    error (%), its value just before each formation change of ``changes`` (:func:`formation_changes`), and the
    time (s) it takes after each to settle within :data:`SETTLED` of the new rock (NaN: never)."""
    return {
        name: (float(eps[-1]), "Pa"),
        f"{name}_error": (100.0 * (float(eps[-1]) / float(true[-1]) - 1.0), "%"),
        f"{name}_before_changes": ([float(eps[i]) for i, _, _ in changes], "Pa"),
        f"{name}_latency_after_changes": (
            [settling_time(t, eps, float(true[i + 1]), c, end, SETTLED) for i, c, end in changes],
            "s",
        ),
    }


def reconstruction_figures(
    estimate: BitEstimate,
    samples: int,
    t: np.ndarray | None = None,
    truth: Sequence[np.ndarray] = (),
    true_angular_velocity: np.ndarray | None = None,
) -> Figures:
    """A bit estimate's figures: the fraction of valid samples; with ``truth`` (the true bit force, velocity
    and optionally torque and angular velocity at ``t``, s) Q and Q_ac (dB) of each estimated signal on the
    valid samples; with the angular velocity estimated, the largest stick-slip severity over windows of
    ``samples``, over the windows wholly valid (None: none) and, given ``true_angular_velocity`` (rad/s at the
    estimate's samples), the truth's."""
    figures: Figures = {}
    if truth:
        q = reconstruction_quality(estimate, t, *truth)
        for name in (n.removeprefix("bit_") for n in BIT_SIGNALS):
            if f"q_{name}" in q:
                figures[f"bit_{name}_q"] = (q[f"q_{name}"], "dB")
                figures[f"bit_{name}_q_ac"] = (q[f"q_ac_{name}"], "dB")
    figures["valid_fraction"] = (estimate.valid_fraction, "")
    omega = estimate.bit_angular_velocity
    if omega is not None:
        trusted = np.where(estimate.valid_mask, omega, np.nan)
        figures["stick_slip_severity"] = (largest(stick_slip_severity(omega, samples)), "")
        figures["stick_slip_severity_valid"] = (largest(stick_slip_severity(trusted, samples)), "")
        if true_angular_velocity is not None:
            figures["stick_slip_severity_true"] = (largest(stick_slip_severity(true_angular_velocity, samples)), "")
    return figures


def calibration_figures(calibrator) -> Figures:
    """A fitted :class:`~estimators.calibration.WellCalibrator`'s figures: its cost ratio, the values it could
    not identify, eps (Pa), each calibrated value beside the assumed one and its std, the calibrated bit depth
    (m)."""
    figures: Figures = {
        "calibration_cost_ratio": (calibrator.cost_ratio_, ""),
        "calibration_not_identified": (list(calibrator.not_identified_), ""),
        "calibration_intrinsic_energy": (calibrator.intrinsic_energy_, "Pa"),
    }
    for value in calibrator.values_:
        figures[f"calibration_{value.name}"] = (value.calibrated, value.unit)
        figures[f"calibration_{value.name}_assumed"] = (value.assumed, value.unit)
        figures[f"calibration_{value.name}_std"] = (value.std if np.isfinite(value.std) else None, "")
    figures["calibration_bit_depth"] = (calibrator.well_.length, "m")
    return figures


def swd_figures(outcome) -> Figures:
    """An SWD outcome's (:class:`~cosim.run.blocks.record_estimators.SwdOutcome`) eps (Pa), Vp and Vs (m/s)
    beside the rock's true velocities."""
    return {
        "swd_intrinsic_energy": (outcome.estimate.intrinsic_energy, "Pa"),
        "swd_vp": (outcome.estimate.vp, "m/s"),
        "swd_vs": (outcome.estimate.vs, "m/s"),
        "swd_vp_true": (outcome.vp, "m/s"),
        "swd_vs_true": (outcome.vs, "m/s"),
    }


def record_figures(record: Mapping[str, object], signals: Signals, samples: int) -> Figures:
    """The record estimators' figures: the record reconstruction's (:func:`reconstruction_figures` against the
    true bit signals, prefixed ``record_``), the calibration's and SWD's."""
    figures: Figures = {}
    bit = record.get("record")
    if isinstance(bit, BitEstimate):
        names = BIT_AXIAL + (BIT_TORSION if bit.bit_torque is not None else ())
        own = reconstruction_figures(bit, samples, signals["t"], [signals[n] for n in names])
        figures.update({f"record_{name}": figure for name, figure in own.items()})
    if record.get("calibration") is not None:
        figures.update(calibration_figures(record["calibration"]))
    if record.get("swd") is not None:
        figures.update(swd_figures(record["swd"]))
    return figures


def run_figures(result) -> Figures:
    """The summary of a run (a :class:`~cosim.run.simulation.SimulationResult`): name -> (value, unit)."""
    s, sc = result.signals, result.scenario
    v_bit = s["bit_velocity"]
    samples = severity_samples(sc.step)
    figures: Figures = {
        "scenario": (sc.source, ""),
        "duration": (sc.duration, "s"),
        "steps": (len(s["t"]) - 1, ""),
        "cells": (sc.cells, ""),
        "wall_time": (result.wall_time, "s"),
        "travel_time": (sc.well.travel_time, "s"),
        # the model's own: the run starts in its steady state at the inputs' start values (whatever the bit law, the
        # top and the torsion: the paper's axial formula, Well.steady_velocity, is the linear law's at bit.omega)
        "steady_velocity": (None if sc.start_at_rest else float(v_bit[0]), "m/s"),
        "rate_of_penetration": (float(np.mean(v_bit)), "m/s"),
        "bit_velocity_min": (float(np.min(v_bit)), "m/s"),
        "bit_velocity_max": (float(np.max(v_bit)), "m/s"),
        "bit_drilling": (bool(np.min(v_bit) > 0.0), ""),
        **lift_off_figures(s),
        "weight_on_bit_mean": (float(np.mean(s["weight_on_bit"])), "N"),
        "bit_force_mean": (float(np.mean(s["bit_force"])), "N"),
    }
    figures.update(top_signal_figures(s, result.sampled, result.measured, TOP_SIGNALS, list(sc.sensors)))
    if sc.torsion:
        figures.update(torsion_figures(s, sc.top_drive_speed_source().values(s["t"]), samples))
    figures.update(streamed_figures(s, result.streamed, result.latency, samples, [c.time for c in sc.rock_changes]))
    figures.update(record_figures(result.record, s, samples))
    return figures
