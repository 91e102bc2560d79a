"""Bit-state reconstruction: exact solutions, agreement of the two methods, window, bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from estimators.reconstruction import BitReconstructor, reconstruct_bit, record_step, trim_samples
from estimators.reconstruction.filtering import string_transfer_matrix
from estimators.well import Section, Survey, Well
from fmu_harness import three_section_well
from scenario_helpers import paper_well

METHODS = ("backstepping", "characteristics")
DT = 1e-3
#: A time axis of step DT: what fit reads of the records it will reconstruct.
STEP = np.array([0.0, DT])


def harmonic_record(well: Well, frequency: float, duration: float = 3.0) -> tuple[np.ndarray, ...]:
    """t, top force, top velocity and the exact bit force and velocity of one time-harmonic solution."""
    t = np.arange(round(duration / DT) + 1) * DT
    top = np.array([0.02 - 0.01j, 3e3 + 1e3j])  # (V, W~) at x = 0
    bottom = string_transfer_matrix(well, np.array([frequency]))[:, :, 0] @ top  # checked against expm elsewhere
    phase = np.exp(2j * math.pi * frequency * t)
    gravity = float(well.gravity_load(well.length)[0])
    return (
        t,
        np.real(top[1] * phase),
        np.real(top[0] * phase),
        np.real(bottom[1] * phase) + gravity,
        np.real(bottom[0] * phase),
    )


def short_sub_well() -> Well:
    """The paper's well with a 3 m crossover sub (travel time 0.6 ms, under one sample) between its sections."""
    base = paper_well()
    sub = Section("sub", 3.0, 2.1e11, 7850.0, 1.5e-2, 0.5)
    return dataclasses.replace(base, sections=(base.sections[0], sub, base.sections[1]))


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    "well", [paper_well(), three_section_well(), short_sub_well()], ids=["paper", "three sections", "short sub"]
)
@pytest.mark.parametrize("frequency", [0.0, 0.75, 2.0, 10.0])
def test_exact_time_harmonic_solutions(method: str, well: Well, frequency: float) -> None:
    """Damped, multi-section, directional: errors below 1e-5 of the amplitude up to 10 Hz."""
    t, force, velocity, bit_force, bit_velocity = harmonic_record(well, frequency)
    estimate = reconstruct_bit(well, t, force, velocity, method=method, smoother=None)
    window = slice(trim_samples(well, DT), t.size - trim_samples(well, DT))
    force_amplitude = np.max(np.abs(bit_force - float(well.gravity_load(well.length)[0])))
    assert np.max(np.abs(estimate.bit_force - bit_force[window])) <= 1e-5 * force_amplitude
    assert np.max(np.abs(estimate.bit_velocity - bit_velocity[window])) <= 1e-5 * np.max(np.abs(bit_velocity))


@pytest.mark.parametrize("well", [paper_well(), three_section_well()], ids=["paper", "three sections"])
def test_fir_matrix_response_is_the_string_transfer_matrix(well: Well) -> None:
    """The fitted FIR matrix's frequency response: relative error < 2e-6 up to 10 Hz, 5e-4 up to 50 Hz."""
    fir = BitReconstructor(well).fit(STEP).filter_
    assert fir.lead == fir.delay == trim_samples(well, DT)
    for top, bound in ((10.0, 2e-6), (50.0, 5e-4)):
        frequency = np.linspace(0.0, top, 101)
        exact = string_transfer_matrix(well, frequency)
        error = np.abs(fir.frequency_response(frequency) - exact).max(axis=(0, 1)) / np.abs(exact).max(axis=(0, 1))
        assert error.max() < bound


def vertical_undamped_well(samples: int) -> Well:
    """One vertical section without damping whose travel time is a whole number of samples."""
    c = 5000.0
    section = Section("pipe", samples * c * DT, 2.0e11, 2.0e11 / c**2, 3.5e-3, 0.0)
    base = paper_well()
    return dataclasses.replace(base, sections=(section,), survey=Survey((0.0,), (0.0,)))


@pytest.mark.parametrize("method", METHODS)
def test_dalembert_exact(method: str) -> None:
    """k = 0, vertical: w(t,L) = W_g(L) + (Z/2)[v0(t-tau) - v0(t+tau)] + [w0(t-tau) + w0(t+tau)]/2,
    v(t,L) = [v0(t-tau) + v0(t+tau)]/2 + [w0(t-tau) - w0(t+tau)]/(2Z), to round-off, for any signals."""
    lag = 300
    well = vertical_undamped_well(lag)
    z, weight = well.sections[0].impedance, float(well.gravity_load(well.length)[0])
    rng = np.random.default_rng(0)
    t = np.arange(2000) * DT
    v0 = rng.normal(0.0, 0.1, t.size)
    w0 = rng.normal(-8e5, 1e4, t.size)
    estimate = reconstruct_bit(well, t, w0, v0, method=method, smoother=None)
    n = t.size
    trim = trim_samples(well, DT)
    past, future = slice(trim - lag, n - trim - lag), slice(trim + lag, n - trim + lag)
    force = weight + 0.5 * z * (v0[past] - v0[future]) + 0.5 * (w0[past] + w0[future])
    velocity = 0.5 * (v0[past] + v0[future]) + (w0[past] - w0[future]) / (2.0 * z)
    np.testing.assert_allclose(estimate.bit_force, force, rtol=0.0, atol=1e-12 * np.max(np.abs(force)))
    np.testing.assert_allclose(estimate.bit_velocity, velocity, rtol=0.0, atol=1e-12 * np.max(np.abs(v0)) * 10)


@pytest.mark.parametrize("well", [paper_well(), three_section_well()], ids=["paper", "three sections"])
def test_methods_agree(well: Well) -> None:
    """On a broadband record (white noise low-passed at 20 Hz) the two methods differ by
    less than 2e-5 of the bit force's and bit velocity's standard deviation."""
    rng = np.random.default_rng(1)
    t = np.arange(8000) * DT
    kernel = np.exp(-0.5 * (np.arange(-60, 61) * DT * 2 * math.pi * 20.0) ** 2)
    smooth = lambda x: np.convolve(x, kernel / kernel.sum(), mode="same")  # noqa: E731
    force = -8.5e5 + smooth(rng.normal(0.0, 5e4, t.size))
    velocity = 0.02 + smooth(rng.normal(0.0, 0.5, t.size))
    first = reconstruct_bit(well, t, force, velocity, method="backstepping", smoother=None)
    second = reconstruct_bit(well, t, force, velocity, method="characteristics", smoother=None)
    np.testing.assert_array_equal(first.t, second.t)
    assert np.max(np.abs(first.bit_force - second.bit_force)) <= 2e-5 * np.std(first.bit_force)
    assert np.max(np.abs(first.bit_velocity - second.bit_velocity)) <= 2e-5 * np.std(first.bit_velocity)


@pytest.mark.parametrize("method", METHODS)
def test_steady_state_is_reproduced(method: str) -> None:
    """Constant top force and the steady velocity give the steady bit states (to 1e-9 of w0 and of w0/Z)."""
    well = paper_well()
    top_force, energy = -855e3, 57e6
    t = np.arange(1500) * DT
    vs = well.steady_velocity(top_force, energy)
    estimate = reconstruct_bit(well, t, np.full(t.size, top_force), np.full(t.size, vs), method=method, smoother=None)
    expected = float(well.steady_force(well.length, top_force, energy)[0])
    np.testing.assert_allclose(estimate.bit_force, expected, rtol=0.0, atol=1e-9 * abs(top_force))
    velocity_scale = abs(top_force) / well.sections[0].impedance
    np.testing.assert_allclose(estimate.bit_velocity, vs, rtol=0.0, atol=1e-9 * velocity_scale)


def test_window_is_the_interior_shrunk_by_the_travel_time() -> None:
    well = paper_well()
    t = 5.0 + np.arange(3000) * DT
    estimate = reconstruct_bit(well, t, np.zeros(t.size), np.zeros(t.size), smoother=None)
    trim = trim_samples(well, DT)
    assert well.travel_time <= trim * DT <= well.travel_time + 2 * DT * (len(well.sections) + 1)
    np.testing.assert_array_equal(estimate.t, t[trim:-trim])
    assert estimate.bit_force.shape == estimate.bit_velocity.shape == estimate.t.shape


def test_fitted_object_caches_the_kernels_and_reports_latency() -> None:
    well = paper_well()
    reconstructor = BitReconstructor(well, kernel_cells=100, cutoff="auto").fit(STEP)
    assert len(reconstructor.kernels_) == 2
    assert reconstructor.filter_.taps.shape[:2] == (2, 2)
    assert reconstructor.cutoff_ == pytest.approx(1.0 / well.travel_time)
    assert reconstructor.latency_ > well.travel_time
    assert reconstructor.get_params() == {
        "well": well,
        "kernel_cells": 100,
        "cutoff": "auto",
        "method": "backstepping",
        "smoother": "auto",
        "torsion": False,
        "friction": True,
        "margin": 0.1,
    }
    assert reconstructor.smoother_ is None


# ---- bad input ------------------------------------------------------------------------------------------


def _record(n: int = 2000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.arange(n) * DT
    return t, np.full(n, -8e5), np.zeros(n)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda t, f, v: (np.concatenate([t[:10], t[10:] + 1e-4]), f, v), r"t is not uniformly sampled: t\[10\]"),
        (lambda t, f, v: (t[::-1].copy(), f, v), r"t\[1\] = .* allowed strictly increasing"),
        (lambda t, f, v: (t, np.where(np.arange(t.size) == 7, np.nan, f), v), r"top_force\[7\] = nan .* finite"),
        (lambda t, f, v: (t, f, np.where(np.arange(t.size) == 3, np.inf, v)), r"top_velocity\[3\] = inf"),
        (lambda t, f, v: (t, f[:-1], v), r"top_force has shape \(1999,\): allowed \(2000,\)"),
        (lambda t, f, v: (t[:700], f[:700], v[:700]), r"the record has 700 samples .* allowed at least \d+ samples"),
    ],
    ids=["non-uniform", "non-increasing", "nan force", "inf velocity", "length", "too short"],
)
@pytest.mark.parametrize("method", METHODS)
def test_bad_records_are_rejected(edit, match: str, method: str) -> None:
    t, f, v = edit(*_record())
    with pytest.raises(ValueError, match=match):
        reconstruct_bit(paper_well(), t, f, v, method=method, smoother=None)


@pytest.mark.parametrize("rate", [976.6, 1111.1])
def test_timestamps_rounded_when_written_are_a_uniform_record(rate: float) -> None:
    """A rig's clock at 976.6 Hz (or 1111.1 Hz) has steps no decimal writes exactly: times written to the
    microsecond (as "%.6f" does) are up to 0.5 us, 0.05 % of a sample, off its grid, and the steps between them
    differ by 1 us, 1e-3 of a step (they were refused: "within a relative 1e-06"). They give the record's own
    step (to the endpoints' rounding over the record); a record with a sample missing is still refused."""
    exact = np.arange(30_000) / rate
    written = np.round(exact, 6)
    assert np.ptp(np.diff(written)) / np.mean(np.diff(written)) > 5e-4
    assert record_step(written) == pytest.approx(1.0 / rate, rel=1e-7)
    with pytest.raises(ValueError, match=r"t is not uniformly sampled: t\[\d+\] = .* samples off the uniform grid"):
        record_step(np.delete(written, 15_000))


@pytest.mark.parametrize("cutoff", [0, 0.0, -1.0, math.nan, math.inf, True, False])
def test_a_cutoff_that_is_no_frequency_is_refused_naming_it(cutoff) -> None:
    """cutoff = 0 divided by zero in the latency (ZeroDivisionError), a bool was taken for 1 Hz (or 0): refused as
    the field, with what is allowed."""
    shown = cutoff if isinstance(cutoff, bool) else float(cutoff)
    with pytest.raises(ValueError, match=rf"cutoff = {shown!r} is out of range: allowed a"):
        BitReconstructor(paper_well(), cutoff=cutoff, smoother=None).fit(STEP)


@pytest.mark.parametrize("dt", [0.4, 0.5, 1.0])
def test_a_step_not_under_the_travel_time_is_refused(dt: float) -> None:
    """A step of the travel time (0.3961 s) or more resolves none of the string's waves (Q_ac -45 dB at 1 s, with no
    error before): refused by the measurement files' rule, estimators.checks.sample_interval."""
    well = paper_well()
    assert well.travel_time == pytest.approx(0.39610, abs=1e-5)
    with pytest.raises(ValueError, match=rf"t's step = {dt!r} is out of range: allowed 1e-06 s <= dt < 0.396 s"):
        BitReconstructor(well, smoother=None).fit(np.arange(0.0, 30.0, dt))
    assert BitReconstructor(well, smoother=None).fit(np.arange(0.0, 30.0, 0.2)).dt_ == pytest.approx(0.2)


def test_the_estimators_and_the_measurement_files_share_one_sample_interval_rule() -> None:
    """1 us <= dt < T (0.3961 s): the reader's plausibility check and the estimators' are one function."""
    from cosim.io.measurements import check_sample_interval
    from estimators.checks import plausible_sample_interval, sample_interval

    well = paper_well()
    for dt in (1e-7, 9.99e-7, 1e-6, 1e-3, 0.39, well.travel_time, 0.5, 1.0):
        allowed = 1e-6 <= dt < well.travel_time
        assert plausible_sample_interval(dt, well) is allowed
        if allowed:
            assert sample_interval(dt, well) == dt
            check_sample_interval("m.csv: t", dt, well)
            continue
        with pytest.raises(ValueError, match=rf"dt = {dt!r} is out of range: allowed 1e-06 s <= dt < 0.396 s"):
            sample_interval(dt, well)
        with pytest.raises(ValueError, match=r"m.csv: t: sample interval .* is implausible for the well"):
            check_sample_interval("m.csv: t", dt, well)


def test_bad_parameters_are_rejected() -> None:
    well = paper_well()
    with pytest.raises(ValueError, match=r"method = 'fdtd' is out of range: allowed one of"):
        BitReconstructor(well, method="fdtd").fit(STEP)
    with pytest.raises(ValueError, match=r"cells = 1 is out of range"):
        BitReconstructor(well, kernel_cells=1).fit(STEP)
    with pytest.raises(ValueError, match=r"cutoff = 'low' is out of range"):
        BitReconstructor(well, cutoff="low").fit(STEP)
    with pytest.raises(ValueError, match=r"cutoff = 600.0 Hz is out of range: allowed 0 < cutoff < 500 Hz"):
        BitReconstructor(well, cutoff=600.0).fit(STEP).reconstruct(*_record())
    with pytest.raises(ValueError, match=r"t\[1\] = -0.001 s is out of range: allowed strictly increasing"):
        BitReconstructor(well).fit(-STEP)
    with pytest.raises(ValueError, match=r"t has step 0.002 s: allowed the fitted dt = 0.001 s"):
        t, f, v = _record()
        BitReconstructor(well).fit(STEP).reconstruct(2 * t, f, v)
    with pytest.raises(NotFittedError, match="is not fitted yet"):
        BitReconstructor(well).reconstruct(*_record())
    with pytest.raises(ValueError, match=r"t has shape \(1,\)"):
        record_step(np.zeros(1))
