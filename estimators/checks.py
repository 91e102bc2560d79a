"""Argument checks shared by the rock estimators: every error names the field and what is allowed."""

from __future__ import annotations

import math

import numpy as np

from estimators.well import _require as require

__all__ = ["require", "positive", "samples", "finite_array"]


def positive(value: float, field_name: str) -> float:
    """value as a float, or ValueError unless it is finite and > 0."""
    value = float(value)
    require(math.isfinite(value) and value > 0.0, field_name, "a finite value > 0", value)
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
