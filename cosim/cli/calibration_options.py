"""Command-line options of the well's self-calibration, shared by ``reconstruct`` and ``estimate``.

``--calibrate [RECORD]``: before reconstructing, calibrate the scenario's well on a record of the
top signals under a periodic drive (:class:`estimators.calibration.WellCalibrator`): RECORD, a
measurement file, or without it the measurements themselves. ``--calibration-uncertainty U``:
the relative standard deviation of each of the scenario's L, E, rho, A, k and Mb (default 0.05);
``--calibration-period S``: the drive's period (default: found from the top force);
``--calibration-band LOW HIGH``: the frequencies fitted (Hz, default 0.2 20; 0 < LOW < HIGH and LOW at
most min(HIGH, 2 Hz) / 4, checked before any file is read: the calibration's first fits, from the
scenario's well, need two octaves of lines below 2 Hz, :mod:`estimators.calibration.calibrator`).
The report (the calibrated values against the assumed ones) goes to stdout, into ``calibration`` with ``--json``.
"""

from __future__ import annotations

import argparse
import math


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0.0 < value <= 1.0:
        raise argparse.ArgumentTypeError(
            f"--calibration-uncertainty {text}: allowed a relative standard deviation in (0, 1]"
        )
    return value


def add_calibration_arguments(p: argparse.ArgumentParser) -> None:
    """Add --calibrate, --calibration-uncertainty, --calibration-period and --calibration-band."""
    p.add_argument(
        "--calibrate",
        nargs="?",
        const="",
        default=None,
        metavar="RECORD",
        help='calibrate the well first on a record under a periodic drive (e.g. [input] kind = "prbs"): '
        "RECORD, a measurement file, or the measurements themselves; prints the calibrated values",
    )
    p.add_argument(
        "--calibration-uncertainty",
        type=_fraction,
        default=None,
        metavar="U",
        help="relative standard deviation of the scenario's L, E, rho, A, k, Mb (default: 0.05)",
    )
    p.add_argument(
        "--calibration-period",
        type=float,
        default=None,
        metavar="S",
        help="the drive's period, s (default: found from the top force)",
    )
    p.add_argument(
        "--calibration-band",
        type=float,
        nargs=2,
        default=None,
        metavar=("LOW", "HIGH"),
        help="frequencies fitted, Hz (default: 0.2 20; LOW at most min(HIGH, 2) / 4)",
    )


#: The options of the calibration: each, unless given, the calibrator's own default (shown in its help).
OPTIONS = {"uncertainty": "calibration_uncertainty", "period": "calibration_period", "band": "calibration_band"}


def calibration_options(args: argparse.Namespace) -> dict[str, object]:
    """Keyword arguments of :class:`estimators.calibration.WellCalibrator` from the parsed options: those given
    (the calibrator's defaults for the others). ValueError for a ``--calibration-band`` the calibrator would refuse
    whatever the well (:func:`checked_band`)."""
    given = {key: getattr(args, name) for key, name in OPTIONS.items() if getattr(args, name) is not None}
    if "band" in given:
        given["band"] = checked_band(*given["band"])
    return given


def checked_band(low: float, high: float) -> tuple[float, float]:
    """(LOW, HIGH) of ``--calibration-band`` (Hz), or ValueError naming the allowed range: 0 < LOW < HIGH, both
    finite, and LOW at most :func:`estimators.calibration.calibrator.highest_low` (HIGH)."""
    from estimators.calibration.calibrator import FIRST_BAND, FIRST_BAND_OCTAVES, highest_low

    finite = math.isfinite(low) and math.isfinite(high)
    if not (finite and 0.0 < low < high and low <= highest_low(high)):
        limit = f"; here at most {highest_low(high):g} Hz" if finite and high > 0.0 else ""
        raise ValueError(
            f"--calibration-band {low:g} {high:g}: allowed 0 < LOW < HIGH (Hz) with LOW at most min(HIGH, "
            f"{FIRST_BAND:g} Hz) / {2**FIRST_BAND_OCTAVES}{limit} (the first fits, from the scenario's well, need "
            f"{FIRST_BAND_OCTAVES} octaves of lines below {FIRST_BAND:g} Hz)"
        )
    return low, high


def calibration_from_args(args: argparse.Namespace) -> tuple[dict[str, object] | None, str | None]:
    """(the calibrator's keyword arguments, or None without --calibrate; the --calibrate record, or None: the
    measurement file itself), as :mod:`cosim.run.analysis` takes them. ValueError for a calibration option given
    without --calibrate (it would be ignored)."""
    if args.calibrate is None:
        given = [name for name in OPTIONS.values() if getattr(args, name) is not None]
        if given:
            option = "--" + given[0].replace("_", "-")
            raise ValueError(
                f"{option} is given without --calibrate: allowed with --calibrate only (it sets the "
                "well's calibration, which runs only with --calibrate); add --calibrate or leave it out"
            )
        return None, None
    return calibration_options(args), args.calibrate or None
