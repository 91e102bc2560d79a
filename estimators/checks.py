"""Argument checks shared by the estimators: every error names the field and what is allowed; a record's time
axis by :func:`record_step`, its sample interval against the well by :func:`sample_interval` (also the
measurement files' plausibility check, :func:`cosim.io.measurements.check_sample_interval`)."""

from __future__ import annotations

import math

import numpy as np

from estimators.well import Well, _finite_nonnegative
from estimators.well import _require as require

__all__ = [
    "require",
    "positive",
    "non_negative",
    "samples",
    "finite_array",
    "record_step",
    "check_step",
    "sample_interval",
    "plausible_sample_interval",
    "MIN_SAMPLE_INTERVAL",
    "TIMESTAMP_JITTER",
    "UNIFORM_TOLERANCE",
]

#: A record is uniformly sampled when every time lies within this fraction of a sample of the uniform grid through
#: its ends: timestamps rounded when written (976.6 Hz written to the microsecond is 0.05 % of a sample) pass, a
#: missing sample or a jump of a tenth of one does not; a jitter this size moves a 20 Hz line's phase by 1.3 mrad.
TIMESTAMP_JITTER = 1e-2
#: Relative tolerance on a record's time step against the step an estimator was made or fitted for.
UNIFORM_TOLERANCE = 1e-6
#: The shortest sample interval (s) a record may have: 1 MHz (a finer step is a time axis in another unit).
MIN_SAMPLE_INTERVAL = 1e-6


def positive(value: float, field_name: str) -> float:
    """value as a float, or ValueError unless it is finite and > 0."""
    value = float(value)
    require(math.isfinite(value) and value > 0.0, field_name, "a finite value > 0", value)
    return value


def non_negative(value: float, field_name: str) -> float:
    """value as a float, or ValueError unless it is finite and >= 0."""
    value = float(value)
    _finite_nonnegative(value, field_name)
    return value


def finite_array(values: np.ndarray, field_name: str) -> np.ndarray:
    """values unchanged, or ValueError naming the first non-finite sample (NaN or inf)."""
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        index, value = ", ".join(str(int(i)) for i in bad[0]), float(values[tuple(bad[0])])
        raise ValueError(f"{field_name}[{index}] = {value!r} is out of range: allowed finite samples")
    return values


def samples(values: object, field_name: str, min_length: int) -> np.ndarray:
    """A 1-D float array of at least min_length finite samples, or ValueError naming the field."""
    array = np.asarray(values, dtype=float)
    require(array.ndim == 1, f"{field_name}.shape", "a 1-D array of samples", array.shape)
    require(array.size >= min_length, f"len({field_name})", f">= {min_length} samples", array.size)
    return finite_array(array, field_name)


def record_step(t: np.ndarray) -> float:
    """The uniform time step of ``t`` (s), (t[-1] - t[0]) / (n - 1); ValueError naming the fault otherwise (a time
    more than :data:`TIMESTAMP_JITTER` of a sample off the uniform grid through the ends)."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t has shape {t.shape}: allowed a 1-D array of at least 2 samples")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise ValueError(f"t[{bad[0]}] = {float(t[bad[0]])!r} is out of range: allowed finite times (s)")
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        i = bad[0] + 1
        raise ValueError(
            f"t[{i}] = {float(t[i])!r} s is out of range: allowed strictly increasing (> {float(t[i - 1])!r} s)"
        )
    step = float((t[-1] - t[0]) / (t.size - 1))
    off = (t - (t[0] + step * np.arange(t.size))) / step
    bad = np.flatnonzero(np.abs(off) > TIMESTAMP_JITTER)
    if bad.size:
        i = bad[0]
        raise ValueError(
            f"t is not uniformly sampled: t[{i}] = {float(t[i])!r} s is {off[i]:+.3g} samples off the uniform grid "
            f"t[0] + k {step!r} s through the record's ends, allowed within {TIMESTAMP_JITTER:g} of a sample "
            "(timestamps rounded when written)"
        )
    return step


def check_step(t: np.ndarray, dt: float, whose: str) -> float:
    """The step of the record ``t`` (:func:`record_step`, s), or ValueError unless it is ``dt`` (s, ``whose``, e.g.
    "the fitted") within :data:`UNIFORM_TOLERANCE`."""
    step = record_step(t)
    if abs(step - dt) > UNIFORM_TOLERANCE * dt:
        raise ValueError(f"t has step {step!r} s: allowed {whose} dt = {dt!r} s")
    return step


def plausible_sample_interval(dt: float, well: Well) -> bool:
    """Whether ``dt`` (s) can be the sample interval of a record of ``well``: :data:`MIN_SAMPLE_INTERVAL` <= dt <
    the well's axial travel time T (s). A step of T or more resolves none of the string's waves: the backstepping
    delays (26)-(27) shift by tau_i < dt, the FIR is a few taps, and the reconstruction's error is as large as the
    signal (Q_ac -45 dB for the paper's well at dt = 1 s)."""
    return bool(MIN_SAMPLE_INTERVAL <= dt < well.travel_time)


def sample_interval(dt: float, well: Well, field_name: str = "dt") -> float:
    """dt (s) as a float, or ValueError naming ``field_name`` unless :func:`plausible_sample_interval`."""
    dt = float(dt)
    require(
        plausible_sample_interval(dt, well),
        field_name,
        f"{MIN_SAMPLE_INTERVAL:g} s <= dt < {well.travel_time:.3g} s (the well's axial travel time: a longer "
        "interval resolves none of the string's waves; times in ms given as s?)",
        dt,
    )
    return dt
