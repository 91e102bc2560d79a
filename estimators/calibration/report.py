"""The well calibrated from its top signals, for the user: run, report as text lines and as JSON.

Shared by ``drillcosim reconstruct --calibrate``, ``drillcosim estimate ... --calibrate`` and
the main job's ``[estimators.calibration]`` (:mod:`cosim.run.simulation`). The calibration itself is
:class:`estimators.calibration.WellCalibrator`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from estimators.calibration import NOT_SEEN, WellCalibrator
from estimators.well import Well

#: The physical section values reported beside the model's (name, unit).
SECTION_VALUES = (("length", "m"), ("youngs_modulus", "Pa"), ("density", "kg/m^3"), ("area", "m^2"))


def calibrate(
    well: Well,
    t: np.ndarray,
    top_force: np.ndarray,
    top_velocity: np.ndarray,
    options: Mapping[str, object] | None = None,
) -> WellCalibrator:
    """``WellCalibrator(well, **options).fit(t, top_force, top_velocity)``: the fitted calibrator."""
    return WellCalibrator(well, **(options or {})).fit(t, top_force, top_velocity)


def _percent(value: float) -> str:
    return "inf" if not math.isfinite(value) else f"{100.0 * value:.3g} %"


def report_lines(calibrator: WellCalibrator, assumed: Well) -> list[str]:
    """The calibration as text: what was used, each parameter assumed -> calibrated with its uncertainty, the
    physical values of each section, the calibrator's warnings (``warnings_``), what the top signals cannot see
    or tell apart."""
    c = calibrator
    lines = [
        f"calibration: {c.periods_} periods of {c.period_:g} s after {c.settle_:.1f} s (the start-up "
        f"transient; slowest mode decays at {c.decay_rate_:.3g}/s), {c.lines_.size} lines "
        f"{c.lines_[0]:.3g} to {c.lines_[-1]:.3g} Hz, data cost {c.cost_ratio_:.3g} per line (about 1: the "
        "model fits to the noise)"
    ]
    for v in c.values_:
        if not v.fitted and v.prior_std == 0.0:
            lines.append(f"  {v.name:20s} {v.assumed:.6g} {v.unit}: held, as given")
            continue
        start = "scan" if v.name == "cutting_coefficient" else "given"
        if not v.fitted and start == "scan":  # no prior: held at the scan's best point, not at a given value
            lines.append(
                f"  {v.name:20s} {v.assumed:.6g} {v.unit}: not identified, kept at the scan's best point "
                f"(no prior; posterior +- {_percent(v.std)})"
            )
            continue
        if not v.fitted:
            lines.append(
                f"  {v.name:20s} {v.assumed:.6g} {v.unit}: not identified, kept as given (prior "
                f"+- {_percent(v.prior_std)}, posterior +- {_percent(v.std)})"
            )
            continue
        if v.at_bound:  # a constrained value: no standard deviation describes it
            lines.append(
                f"  {v.name:20s} {v.assumed:.6g} -> {v.calibrated:.6g} {v.unit} ({100 * v.change:+.3f} % from the "
                f"{start} value; on the fit's bound: no standard deviation)"
            )
            continue
        lines.append(
            f"  {v.name:20s} {v.assumed:.6g} -> {v.calibrated:.6g} {v.unit} ({100 * v.change:+.3f} % from the "
            f"{start} value; +- {_percent(v.std)}, the data alone +- {_percent(v.crb_std)})"
        )
    lines.append(f"  eps = K omega / (a zeta) = {c.intrinsic_energy_ / 1e6:.4g} MPa with the given bit")
    for before, after in zip(assumed.sections, c.well_.sections, strict=True):
        values = ", ".join(
            f"{name} {getattr(before, name):.6g} -> {getattr(after, name):.6g} {unit}" for name, unit in SECTION_VALUES
        )
        lines.append(f"  section '{before.name}': {values}")
    lines.append(
        f"  bit depth {assumed.length:.6g} -> {c.well_.length:.6g} m, total travel time "
        f"{assumed.travel_time:.6g} -> {c.well_.travel_time:.6g} s"
    )
    lines += [f"  warning: {text}" for text in c.warnings_]
    lines += [f"  not seen by the top signals: {text}" for text in NOT_SEEN]
    lines += [f"  cannot be told apart: {text}" for text in c.weak_combinations_]
    return lines


def report_json(calibrator: WellCalibrator) -> dict:
    """The calibration as a JSON object: per parameter assumed, calibrated, relative std (null: infinite, or none
    for a value on the fit's bound), identified, fitted, on the bound; the calibration's eps (MPa), its figures,
    Ipopt's status and whether the fits converged, and its warnings."""
    c = calibrator
    values = {
        v.name: {
            "assumed": v.assumed,
            "calibrated": v.calibrated,
            "unit": v.unit,
            "std": v.std if math.isfinite(v.std) else None,
            "crb_std": v.crb_std if math.isfinite(v.crb_std) else None,
            "identified": v.identified,
            "fitted": v.fitted,
            "at_bound": v.at_bound,
        }
        for v in c.values_
    }
    return {
        "parameters": values,
        "intrinsic_energy_mpa": c.intrinsic_energy_ / 1e6,
        "period_s": c.period_,
        "periods": c.periods_,
        "settle_s": c.settle_,
        "lines": int(c.lines_.size),
        "cost_ratio": c.cost_ratio_,
        "converged": c.converged_,
        "status": c.status_,
        "not_identified": list(c.not_identified_),
        "weak_combinations": list(c.weak_combinations_),
        "warnings": list(c.warnings_),
    }
