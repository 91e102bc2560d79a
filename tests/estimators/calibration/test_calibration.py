"""Self-calibration of the well from the top signals (estimators.calibration) against the FMU.

References it cannot fake: the string's transfer matrix of the reconstruction's filtering
module (another implementation), the steady state of ``Well.steady_velocity`` (s -> 0), the
decay rate k/2 of a clamped lossy line's modes, the FMU's periodic response, and the truth of
simulations started from wrong wells. Tolerances are derived in :func:`model_error_bound`
(the FMU's own accuracy, carried to the parameters by the fit's Fisher information) and from
the fit's posterior standard deviations (noise).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re

import numpy as np
import pytest

from cosim.engine.sensor import Sensor
from cosim.scenarios.loader import paper_case, paper_rocks
from cosim.studies.mismatch.user import calibration_scenario
from cosim.studies.mismatch.wells import perturbed_well
from cosim.studies.noisy_trials import rock_scenario
from estimators.calibration import CalibratedValue, WellCalibrator, calibrated_well
from estimators.calibration.admittance import admittance, well_parameters
from estimators.calibration.calibrator import MISFIT, not_identified
from estimators.calibration.fit import MAX_FACTOR, fisher_information, fit, slowest_decay
from estimators.calibration.report import report_json, report_lines
from estimators.calibration.spectra import detect_period, periodic_spectra, record_noise
from estimators.reconstruction.filtering import string_transfer_matrix
from fmu_harness import three_section_well

SANDSTONE = paper_rocks()["sandstone"]
#: The FMU's relative error in the top admittance up to 20 Hz: its input interpolation (first derivatives
#: over a 1 ms communication step) errs by u'' h^2 / 2 = (omega h)^2 / 2 of the drive at most, 0.8 % at
#: 20 Hz (the grid at CFL 1 transports exactly); test_fmu_admittance checks the FMU keeps within it.
FMU_ERROR = 1e-2
BAND = (0.2, 20.0)


def _truth(well=None):
    well = well or paper_case().well
    return well_parameters(well, well.bit.cutting_coefficient(SANDSTONE.intrinsic_energy))


@pytest.fixture(scope="module")
def prbs_record():
    """t, top force, top velocity (noise-free) of the paper's well drilling sandstone under the calibration PRBS
    of the user's Table 4 (10 periods of 10.22 s), one FMU run."""
    from cosim.run.simulation import simulate

    result = simulate(calibration_scenario(rock_scenario(paper_case(), SANDSTONE)), progress=False)
    assert result.signals["bit_velocity"].min() > 0.0  # the bit drills throughout: the model is linear
    return result.signals["t"], result.sampled["top_force"], result.sampled["top_velocity"]


@pytest.fixture(scope="module")
def noise_free_fit(prbs_record):
    """(seed, period) -> the calibration on the noise-free record from the well off by up to 10 % (drawn by seed),
    the period found (None) or given (s): each made once (the recovery from a wrong well and the reference of the
    resampled records share the fit from seed 3 with the period found)."""

    @functools.cache
    def fit(seed: int, period: float | None) -> WellCalibrator:
        assumed = perturbed_well(paper_case().well, 0.1, np.random.default_rng(seed))
        return WellCalibrator(assumed, uncertainty=0.1 / math.sqrt(3), period=period).fit(*prbs_record)

    return fit


@pytest.fixture(scope="module")
def sine_record():
    """t, top force, top velocity (noise-free) of the paper's well drilling sandstone under Table 3's 1 Hz sine
    (80 s), one FMU run."""
    from cosim.run.simulation import simulate

    base = rock_scenario(paper_case(), SANDSTONE).with_overrides({"simulation.duration": 80.0})
    result = simulate(base, progress=False)
    return result.signals["t"], result.sampled["top_force"], result.sampled["top_velocity"]


def noisy(record, snr, seed):
    t, force, velocity = record
    return t, *(Sensor(snr=snr, rate=1e3, seed=(seed, k)).measure(t, x)[1] for k, x in enumerate((force, velocity)))


@pytest.mark.parametrize("well", [paper_case().well, three_section_well()], ids=["paper", "three sections"])
def test_admittance_is_the_transfer_matrix_closed_by_the_bit(well):
    f = np.linspace(0.01, 40.0, 1500)
    k = well.bit.cutting_coefficient(SANDSTONE.intrinsic_energy)
    t = string_transfer_matrix(well, f)
    bit = well.bha.mass * 2j * math.pi * f + k
    expected = (bit * t[0, 1] - t[1, 1]) / (t[1, 0] - bit * t[0, 0])
    np.testing.assert_allclose(admittance(_truth(well), 2j * math.pi * f), expected, rtol=1e-9)
    # s -> 0: the steady state, v_s = (w0 + load) / (K + D): one newton more on top, 1/(K + D) faster
    top = -855e3
    slope = well.steady_velocity(top + 1.0, SANDSTONE.intrinsic_energy) - well.steady_velocity(
        top, SANDSTONE.intrinsic_energy
    )
    assert admittance(_truth(well), np.array([1e-7j]))[0].real == pytest.approx(slope, rel=1e-6)


def test_a_clamped_lossy_line_rings_down_at_half_its_damping():
    """One section, bit clamped (huge K, no mass): the modes of s (s + k) = -omega_n^2 decay at exactly k/2."""
    well = paper_case().well
    section = dataclasses.replace(well.sections[0], damping=0.4)
    parameters = np.array([section.travel_time, section.impedance, section.damping, 1e-6, 1e15])
    assert slowest_decay(parameters, (0.2, 10.0)) == pytest.approx(0.2, rel=1e-6)


def test_fmu_admittance(prbs_record):
    """The FMU's periodic response obeys V = Y W within FMU_ERROR (rms over the lines up to 20 Hz)."""
    t, force, velocity = prbs_record
    truth = _truth()
    settle = math.log(1e3) / slowest_decay(truth, BAND)
    period = detect_period(force, 1e-3)
    data = periodic_spectra(t, force, velocity, period, settle, BAND, record_noise(force, velocity, 1e-3, period))
    model = admittance(truth, 2j * math.pi * data.frequency) * data.force
    error = np.sqrt(np.mean(np.abs(data.velocity - model) ** 2) / np.mean(np.abs(model) ** 2))
    assert error < FMU_ERROR
    assert data.frequency.size > 150 and data.periods >= 4


@pytest.mark.parametrize("dt", [1e-3, 1.024e-3, 1.3e-3], ids=["1 ms", "1.024 ms", "1.3 ms"])
def test_period_of_the_drives(dt):
    """In seconds, to a small fraction of a sample also where the period is no whole number of samples (10.22 s
    is 9980.47 samples of 1.024 ms, 7861.54 of 1.3 ms): noise-free to 1e-6 (measured 2.7e-7), noisy to a quarter
    of a sample (measured 0.09, 0.04, 0.02 of one; the whole-sample answer is off by up to half a sample)."""
    t = np.arange(0.0, 40.0, dt)
    rng = np.random.default_rng(0)
    sine = np.sin(2 * math.pi * t) + 0.3 * rng.standard_normal(t.size)
    assert detect_period(sine, dt) == pytest.approx(1.0, rel=0.5 * dt)
    from cosim.engine.sources import Chirp, Prbs

    prbs = Prbs("p", 0.0, 1.0, 0.02, 9, 0.01).values(t)
    assert detect_period(prbs, dt) == pytest.approx(10.22, rel=1e-6)
    assert detect_period(prbs + 0.3 * rng.standard_normal(t.size), dt) == pytest.approx(10.22, abs=0.25 * dt)
    with pytest.raises(ValueError, match="does not repeat"):
        detect_period(Chirp("c", 0.0, 1.0, 0.2, 20.0, 40.0).values(t), dt)
    with pytest.raises(ValueError, match="constant"):
        detect_period(np.ones(t.size), dt)


@pytest.mark.parametrize("dt", [1e-3, 1.024e-3, 1.3e-3], ids=["1 ms", "1.024 ms", "1.3 ms"])
def test_the_lines_of_a_period_that_is_no_whole_number_of_samples(dt):
    """Two signals of period P = 10.22 s made of its first 204 harmonics w_k (random amplitudes and phases, on
    -855 kN), the second the first through a known response Y(f) = e^(-i 2 pi f 0.35 s) / (1 + i f / 5 Hz): the
    averaged period's lines are at the harmonics and V / W = Y at each, whatever the sample interval (10220,
    9980.47 or 7861.54 samples per period). Bound: a window of N samples misses M whole periods by |d| <= 1/2 a
    sample, and each harmonic j leaks about d c_j into line k (the Dirichlet kernel off its peak, the harmonics far
    below Nyquist), so line k errs by at most sum_j |c_j| / (M P / dt |c_k| / 2) relative, per signal; exact (to
    round-off) on whole samples. Measured: 4e-4 at most, a tenth of the bound."""
    period, harmonics = 10.22, np.arange(1, 205)
    rng = np.random.default_rng(5)
    t = np.arange(round(5 * period / dt) + 1) * dt
    f = harmonics / period
    w_k = rng.uniform(0.5, 1.5, f.size) * np.exp(2j * math.pi * rng.uniform(size=f.size))
    y = np.exp(-2j * math.pi * f * 0.35) / (1.0 + 1j * f / 5.0)
    harmonic = np.exp(2j * math.pi * np.outer(t, f))
    force, velocity = -855e3 + 1e3 * np.real(harmonic @ w_k), 1e-3 * np.real(harmonic @ (w_k * y))
    data = periodic_spectra(t, force, velocity, period, 0.0, (0.05, 20.0), (1e-6, 1e-18))
    assert data.periods == 5
    np.testing.assert_allclose(data.frequency, f, rtol=1e-12)
    samples = data.periods * period / dt
    whole = abs(samples - round(samples)) < 1e-6
    bound = sum(np.sum(np.abs(c)) / (samples * np.abs(c) / 2.0) for c in (w_k, w_k * y)) if not whole else 1e-9
    assert np.all(np.abs(data.velocity / data.force / (1e-6 * y) - 1.0) <= bound)


def model_error_bound(calibrator: WellCalibrator, record, band: tuple[float, float] = BAND) -> np.ndarray:
    """Per parameter, the largest error (relative) a model error of FMU_ERROR of |V| on every line of ``band`` (Hz)
    can cause in the fit: linearised, the least-squares error is (J^T J)^-1 J^T e, so
    |d theta_j| <= sqrt((J^T J)^-1_jj) ||e|| (Cauchy-Schwarz) with J^T J = F / 2 (F the data's Fisher information)
    and ||e||^2 = FMU_ERROR^2 sum |V_k|^2 / s_k^2, s_k^2 the lines' noise variance."""
    t, force, velocity = record
    dt = float(t[1] - t[0])
    data = periodic_spectra(
        t,
        force,
        velocity,
        calibrator.period_,
        calibrator.settle_,
        band,
        record_noise(force, velocity, dt, calibrator.period_),
    )
    fitted = np.array([v.calibrated for v in calibrator.values_])
    y = admittance(fitted, 2j * math.pi * data.frequency)
    noise = data.velocity_noise + np.abs(y) ** 2 * data.force_noise
    free = np.array([v.fitted for v in calibrator.values_])
    information = fisher_information(fitted, data)[np.ix_(free, free)]
    bound = np.full(free.size, math.inf)
    bound[free] = (
        np.sqrt(2.0 * np.diag(np.linalg.inv(information)))
        * FMU_ERROR
        * math.sqrt(np.sum(np.abs(data.velocity) ** 2 / noise))
    )
    return bound


@pytest.mark.parametrize("seed", [3, 11])
def test_wrong_well_recovered_noise_free(prbs_record, noise_free_fit, seed):
    """From every parameter off by up to 10 %, noise-free: each fitted one within the model-error bound of the
    truth. The check can fail: at least five parameters start further off than their bound, and the bound of
    what Algorithm 2 needs most (the top section's travel time and impedance) is below 2 % (the impedance's is
    about FMU_ERROR itself: a relative error of |Y| is one of the impedances' common scale)."""
    c = noise_free_fit(seed, None)
    bound = model_error_bound(c, prbs_record)
    informative = 0
    for value, true, limit in zip(c.values_, _truth(), bound, strict=True):
        if value.fitted:
            assert abs(math.log(value.calibrated / true)) <= limit, value.name
            informative += abs(math.log(value.assumed / true)) > limit
    assert informative >= 5
    assert bound[0] < 1e-3 and bound[1] < 2e-2


def resampled(record, rate):
    """The record as an acquisition clock of ``rate`` Hz samples it (linear interpolation, no noise)."""
    t, force, velocity = record
    sensor = Sensor(rate=rate)
    return sensor.sample_times(t[0], t[-1]), *(sensor.measure(t, x)[1] for x in (force, velocity))


@pytest.mark.parametrize("rate", [1e3 / 1.024, 1e3 / 1.3], ids=["1.024 ms", "1.3 ms"])
@pytest.mark.parametrize("period", [None, 10.22], ids=["period found", "period given"])
def test_the_same_drive_calibrates_alike_at_a_rate_that_does_not_divide_its_period(
    prbs_record, noise_free_fit, rate, period
):
    """A rig's clock is not synchronised with its drive: the 10.22 s PRBS is 9980.47 samples of 1.024 ms and
    7861.54 of 1.3 ms. The noise-free record sampled at those rates calibrates, from the same wrong well, to the
    values of the 1 ms record within 3 of their combined posterior standard deviations (which, noise-free, measure
    how far each record repeats itself: a few 1e-7 of the travel times), the period to 1e-6."""
    from sklearn.base import clone

    reference = noise_free_fit(3, period)
    fit = clone(reference).fit(*resampled(prbs_record, rate))  # the same wrong well, uncertainty and period
    assert fit.period_ == pytest.approx(10.22, rel=1e-6)
    for ours, theirs in zip(fit.values_, reference.values_, strict=True):
        assert ours.fitted == theirs.fitted, ours.name
        if ours.fitted:
            assert abs(math.log(ours.calibrated / theirs.calibrated)) <= 3.0 * math.hypot(ours.std, theirs.std), (
                ours.name
            )


@pytest.mark.parametrize("seed", [3, 11])
def test_wrong_well_recovered_at_snr_10(prbs_record, seed):
    """SNR 10 on both signals: each fitted parameter within 4 posterior standard deviations plus the model-error
    bound; the travel times to 0.5 %, the top section's impedance to 3 %; the data cost per line near 1."""
    assumed = perturbed_well(paper_case().well, 0.1, np.random.default_rng(seed))
    record = noisy(prbs_record, 10.0, seed)
    c = WellCalibrator(assumed, uncertainty=0.1 / math.sqrt(3)).fit(*record)
    bound = model_error_bound(c, record)
    for value, true, limit in zip(c.values_, _truth(), bound, strict=True):
        if value.fitted:
            assert abs(math.log(value.calibrated / true)) <= 4.0 * value.std + limit, value.name
    by_name = {v.name: v for v in c.values_}
    assert by_name["travel_time[1]"].std < 5e-3 and by_name["travel_time[2]"].std < 5e-3
    assert by_name["impedance[1]"].std < 0.03
    # 202 lines: the cost per line of a model that fits is 1 +- a few 1/sqrt(202)
    assert abs(c.cost_ratio_ - 1.0) < 0.4
    assert c.warnings_ == []  # the right period: no misfit warning
    assert not any("warning" in line for line in report_lines(c, assumed))


@pytest.mark.parametrize("seed", [3, 11])
def test_a_band_from_half_a_hertz_calibrates(prbs_record, seed):
    """--calibration-band 0.5 20, the wrong wells and records of the SNR 10 test: its first band ended a decade above
    0.5 Hz, at 5 Hz, where from these wells the scan put K 20 to 40 times off and the fit was refused with a data
    cost of 23 and 31 per line; it now ends where the default band's does (2 Hz), and every fitted parameter is
    within 4 posterior standard deviations plus the model-error bound of the truth, the cost per line near 1."""
    assumed = perturbed_well(paper_case().well, 0.1, np.random.default_rng(seed))
    record = noisy(prbs_record, 10.0, seed)
    band = (0.5, 20.0)
    c = WellCalibrator(assumed, uncertainty=0.1 / math.sqrt(3), band=band).fit(*record)
    assert c.lines_[0] >= band[0] and c.converged_ and c.warnings_ == []
    bound = model_error_bound(c, record, band)
    for value, true, limit in zip(c.values_, _truth(), bound, strict=True):
        if value.fitted:
            assert abs(math.log(value.calibrated / true)) <= 4.0 * value.std + limit, value.name
    assert abs(c.cost_ratio_ - 1.0) < 0.4


def test_a_wrong_period_is_warned_of(prbs_record):
    """The period given 0.2 % short (10.2 s for the PRBS's 10.22 s) at SNR 10: a cost per line of about 6, below the
    refusal's 10 but far above 1 + 5 sqrt(2 / lines); the calibration is returned, with a warning in its report
    that its standard deviations understate the errors."""
    assumed = perturbed_well(paper_case().well, 0.1, np.random.default_rng(3))
    c = WellCalibrator(assumed, uncertainty=0.1 / math.sqrt(3), period=10.2).fit(*noisy(prbs_record, 10.0, 1))
    assert 1.0 + 5.0 * math.sqrt(2.0 / c.lines_.size) < c.cost_ratio_ < MISFIT
    message = f"the model does not fit the record to its noise (cost per line {c.cost_ratio_:.3g} over {c.lines_.size}"
    assert len(c.warnings_) == 1 and c.warnings_[0].startswith(message)
    assert "the standard deviations understate the errors" in c.warnings_[0]
    assert f"  warning: {c.warnings_[0]}" in report_lines(c, assumed)
    assert report_json(c)["warnings"] == c.warnings_


def test_a_clean_record_is_not_warned_of_its_model_errors(noise_free_fit):
    """Noise-free: the cost per line is the model's own error over the round-off level (a few), not chi-square."""
    c = noise_free_fit(3, None)
    assert c.warnings_ == []
    assert c.converged_ and c.status_ in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert not any(v.at_bound for v in c.values_)


def _admittance_data(record, snr: float = 10.0, seed: int = 1):
    """The lines up to 20 Hz of a noisy copy of ``record``, after the true well's start-up transient."""
    t, force, velocity = noisy(record, snr, seed)
    period = detect_period(force, 1e-3)
    settle = math.log(1e3) / slowest_decay(_truth(), BAND)
    return periodic_spectra(t, force, velocity, period, settle, BAND, record_noise(force, velocity, 1e-3, period))


def test_a_fit_says_when_it_ends_on_its_bound(prbs_record):
    """The BHA mass alone fitted (no prior: the data, which fix it to 2 %), started ten times too heavy: a fit moves
    it a factor MAX_FACTOR at most, so it ends on that bound, a third of its start, and says so, having converged
    there (the bound is a constraint Ipopt meets). Started at the truth, it ends inside."""
    from estimators.calibration.fit import ON_BOUND

    data, truth = _admittance_data(prbs_record), _truth()
    mass = truth.size - 2
    free = np.arange(truth.size) == mass
    no_prior = np.zeros(truth.size)
    heavy = truth.copy()
    heavy[mass] *= 10.0
    result = fit(data, heavy, heavy, no_prior, free)
    assert result.success
    assert result.at_bound.tolist() == free.tolist()
    assert math.log(heavy[mass] / result.parameters[mass]) == pytest.approx(math.log(MAX_FACTOR), abs=ON_BOUND)
    inside = fit(data, truth, truth, no_prior, free)
    assert inside.success and not inside.at_bound.any()
    assert abs(math.log(inside.parameters[mass] / truth[mass])) < 0.1


def test_a_fit_stopped_by_the_iteration_limit_says_it_did_not_converge(prbs_record, monkeypatch):
    """Ipopt stopped after 3 iterations (the limit lowered) from a well 10 % off: the result says so (CasADi's
    success false, the status, the iterations) instead of passing for a converged fit."""
    import estimators.calibration.fit as fit_module

    monkeypatch.setitem(fit_module._IPOPT_OPTIONS, "ipopt.max_iter", 3)
    data = _admittance_data(prbs_record)
    start = well_parameters(perturbed_well(paper_case().well, 0.1, np.random.default_rng(3)), _truth()[-1])
    prior = np.full(start.size, 0.1)
    result = fit(data, start, start, prior, np.ones(start.size, dtype=bool))
    assert not result.success
    assert (result.status, result.iterations) == ("Maximum_Iterations_Exceeded", 3)


def test_a_parameter_left_on_its_bound_is_reported_without_a_standard_deviation(prbs_record):
    """The BHA mass given five times too heavy, a 100 % prior, the band to 5 Hz (SNR 10): the refit leaves a
    parameter on its bound (its value is the bound's, not the best fit's). It is marked, its standard deviations are
    NaN (none describes a constrained value), and the warning, the report and the JSON say so."""
    well = paper_case().well
    heavy = dataclasses.replace(well, bha=dataclasses.replace(well.bha, mass=5.0 * well.bha.mass))
    c = WellCalibrator(heavy, uncertainty=1.0, band=(0.2, 5.0)).fit(*noisy(prbs_record, 10.0, 1))
    on_bound = [v for v in c.values_ if v.at_bound]
    assert on_bound and all(v.fitted for v in on_bound)
    lines, json_values = report_lines(c, heavy), report_json(c)["parameters"]
    for v in on_bound:
        assert math.isnan(v.std) and math.isnan(v.crb_std)
        (warning,) = [w for w in c.warnings_ if w.startswith(f"{v.name} = ")]
        assert "ended on the fit's bound" in warning and "has no standard deviation" in warning
        assert f"  warning: {warning}" in lines
        (line,) = [line for line in lines if line.strip().startswith(v.name)]
        assert "on the fit's bound: no standard deviation" in line and "+-" not in line
        assert json_values[v.name]["at_bound"] is True and json_values[v.name]["std"] is None
    assert not any(json_values[v.name]["at_bound"] for v in c.values_ if not v.at_bound)


def test_a_fit_that_did_not_converge_is_warned_of(sine_record):
    """Table 3's sine, noise-free: one line for eight parameters, a flat posterior along six directions on which
    Ipopt reaches its iteration limit. The calibration is returned (the refit of the two identified parameters
    converges), but it says that the fit its identification and standard deviations rest on did not converge."""
    assumed = perturbed_well(paper_case().well, 0.1, np.random.default_rng(3))
    c = WellCalibrator(assumed, uncertainty=0.1 / math.sqrt(3)).fit(*sine_record)
    assert not c.converged_
    (warning,) = [w for w in c.warnings_ if "did not converge" in w]
    assert warning.startswith("the fit with every parameter free did not converge (Ipopt: Maximum_Iterations_Exceeded")
    assert f"  warning: {warning}" in report_lines(c, assumed)
    assert report_json(c)["converged"] is False


def test_what_a_sine_cannot_tell_is_reported_and_not_fitted(sine_record):
    """Table 3's 1 Hz drive: one complex line for eight parameters. The data alone fix none (every Cramer-Rao
    bound infinite); those whose prior the data do not halve are held exactly at the given values and named,
    with the combinations the data cannot tell apart; those fitted are within 3 of their stds of the truth."""
    assumed = perturbed_well(paper_case().well, 0.1, np.random.default_rng(3))
    c = WellCalibrator(assumed, uncertainty=0.1 / math.sqrt(3)).fit(*sine_record)
    assert c.lines_.tolist() == [pytest.approx(1.0, rel=1e-6)]
    assert all(math.isinf(v.crb_std) for v in c.values_)
    held = [v for v in c.values_ if not v.fitted]
    assert len(c.not_identified_) >= 5 and [v.name for v in held] == c.not_identified_
    assert all(v.calibrated == v.assumed for v in held)
    assert len(c.weak_combinations_) >= 5
    fitted = [(v, true) for v, true in zip(c.values_, _truth(), strict=True) if v.fitted]
    assert fitted  # the travel time of the top section and K: within 3 of their posterior stds of the truth
    assert all(abs(math.log(v.calibrated / true)) <= 3.0 * v.std for v, true in fitted), fitted


def test_an_unidentified_cutting_coefficient_is_listed_and_not_said_to_be_given(sine_record, monkeypatch):
    """The sine with a 15 % prior (the audit's case; refused, the held values spoiling the refit: the test below;
    the refusal lifted here): K, which has no prior (NaN), is not identified and held at the scan's best point; it
    is listed with the others held, and the report says where its value comes from, not "kept as given"."""
    import estimators.calibration.calibrator as calibrator

    monkeypatch.setattr(calibrator, "MISFIT", math.inf)
    assumed = perturbed_well(paper_case().well, 0.1, np.random.default_rng(3))
    c = WellCalibrator(assumed, uncertainty=0.15).fit(*sine_record)
    k = c.values_[-1]
    assert k.name == "cutting_coefficient" and not k.fitted and math.isnan(k.prior_std)
    assert "cutting_coefficient" in c.not_identified_ and report_json(c)["not_identified"] == c.not_identified_
    assert c.not_identified_ == [v.name for v in c.values_ if not v.fitted]
    (line,) = [line for line in report_lines(c, assumed) if line.strip().startswith("cutting_coefficient")]
    assert "kept at the scan's best point" in line and "given" not in line


def test_a_refit_the_held_values_spoil_is_refused_saying_so(sine_record, monkeypatch):
    """The sine with a 15 % prior: with every parameter free the model fits the one line far below the refusal's
    cost, but seven parameters (K among them) are not identified and held, at the given values and K at the scan's
    best point, and the one left free cannot fit the line. Refused, as the calibrated well would not reproduce the
    record, but naming what is held and both costs (it said the model did not fit the record: "the bit lifting off,
    a drive not periodic..."); the names are those the calibration lists when the refusal is lifted."""
    import estimators.calibration.calibrator as calibrator

    assumed = perturbed_well(paper_case().well, 0.1, np.random.default_rng(3))
    with pytest.raises(ValueError) as error:
        WellCalibrator(assumed, uncertainty=0.15).fit(*sine_record)
    text = str(error.value)
    found = re.match(
        r"with (.+) held at the given values, cutting_coefficient at the scan's best point \(the data do not identify "
        r"them\), the string's model does not fit the record: its data cost is (\S+) times the noise's \(allowed <= "
        r"10\), against (\S+) with every parameter free: the record is not at fault",
        text,
    )
    assert found, text
    assert float(found.group(2)) > MISFIT >= float(found.group(3))
    assert text.endswith('allowed a record whose drive identifies them, e.g. [input] kind = "prbs"')
    monkeypatch.setattr(calibrator, "MISFIT", math.inf)
    assert found.group(1).split(", ") == WellCalibrator(assumed, uncertainty=0.15).fit(*sine_record).not_identified_


def test_a_misfit_the_held_values_cause_is_warned_of_as_theirs():
    """On a record with white noise (202 lines: the warning's threshold 1.5 per line), a cost per line of 3 after the
    refit with damping[2] held, 1.1 with every parameter free: the warning names the held values, not the drive's
    period or the model; with 3 also free, it is the model's misfit; below the threshold, none."""
    from estimators.calibration.calibrator import _misfit_warnings

    (held,) = _misfit_warnings(3.0, 202, (1.0, 1.0), 1.1, ["damping[2]"])
    assert held.startswith("holding damping[2] at the given values (the data do not identify them) raises the cost")
    assert "from 1.1 to 3 over 202 lines" in held and "the standard deviations understate the errors" in held
    (model,) = _misfit_warnings(3.0, 202, (1.0, 1.0), 3.0, ["damping[2]"])
    assert model.startswith("the model does not fit the record to its noise (cost per line 3 over 202 lines)")
    assert _misfit_warnings(1.2, 202, (1.0, 1.0), 1.1, ["damping[2]"]) == []
    assert _misfit_warnings(3.0, 202, (0.0, 1.0), 1.1, ["damping[2]"]) == []  # a clean top force: not judged


def test_not_identified_lists_every_parameter_not_fitted_but_those_held_without_a_prior():
    """A prior std of 0 (a damping given as 0) is held as given, not "not identified"; NaN (K) and > 0 are listed."""

    def value(name, prior_std, fitted):
        return CalibratedValue(name, "-", 1.0, 1.0, prior_std, math.inf, 1.0, False, fitted)

    values = [value("damping[1]", 0.0, False), value("bha_mass", 0.05, False), value("travel_time[1]", 0.07, True)]
    values.append(value("cutting_coefficient", math.nan, False))
    assert not_identified(values) == ["bha_mass", "cutting_coefficient"]


def test_calibrated_well_has_the_fitted_values_and_moves_the_physical_ones_by_the_prior():
    well = paper_case().well
    p = _truth(well) * np.array([1.03, 0.98, 1.1, 1.0, 1.0, 1.0, 0.95, 1.0])
    out = calibrated_well(well, p)
    np.testing.assert_allclose(well_parameters(out, p[-1]), p, rtol=1e-12)
    pipe, given = out.sections[0], well.sections[0]
    d_tau, d_z = math.log(1.03), math.log(0.98)
    assert math.log(pipe.length / given.length) == pytest.approx(d_tau / 1.5)
    assert math.log(pipe.area / given.area) == pytest.approx(d_z / 1.5)
    assert out.sections[1] == well.sections[1]
    assert out.survey.md[-1] == pytest.approx(out.length)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"uncertainty": 0.0}, "uncertainty"),
        ({"band": (5.0, 1.0)}, "band"),
        ({"band": (0.2, 300.0)}, "half the Nyquist"),
        ({"band": (0.6, 20.0)}, r"allowed a low end at most 0.5 Hz for an upper end of 20 Hz \(2 octaves below"),
        ({"band": (0.3, 1.0)}, r"allowed a low end at most 0.25 Hz for an upper end of 1 Hz"),
        ({"period": 1.5e-3}, r"period = 0.0015 is out of range: allowed at least 2 samples"),
        ({"period": -10.22}, "period"),
        ({"settle": -1.0}, "settle"),
    ],
)
def test_bad_options_name_the_field(prbs_record, change, message):
    with pytest.raises(ValueError, match=message):
        WellCalibrator(paper_case().well, **change).fit(*prbs_record)


def test_a_short_record_says_how_long_it_must_be(prbs_record):
    t, force, velocity = (x[:30000] for x in noisy(prbs_record, 10.0, 2))
    with pytest.raises(ValueError, match=r"the record is 29.999 s long: allowed at least .* the start-up transient"):
        WellCalibrator(paper_case().well).fit(t, force, velocity)


def test_a_clean_record_needs_two_periods_to_say_what_it_resolves(prbs_record):
    t, force, velocity = (x[:30000] for x in prbs_record)
    with pytest.raises(ValueError, match="top_force shows no white noise .* allowed at least 2"):
        WellCalibrator(paper_case().well).fit(t, force, velocity)


def test_a_record_the_string_cannot_have_made_is_refused(prbs_record):
    """The velocity of the wrong sign (a sensor wired backwards): no string has Y < 0, so no parameter values fit;
    the calibrator says so instead of returning a well."""
    t, force, velocity = noisy(prbs_record, 10.0, 1)
    with pytest.raises(ValueError, match="the string's model does not fit the record"):
        WellCalibrator(paper_case().well).fit(t, force, -velocity)


@pytest.mark.slow
def test_posterior_std_is_the_spread_over_noise(prbs_record):
    """Monte Carlo: over 20 noise draws at SNR 10 the spread of every fitted parameter matches the fit's own
    standard deviation (the ratio of a 19-degree-of-freedom sample std to the true one lies in [0.55, 1.5] with
    probability 0.998 each)."""
    assumed = perturbed_well(paper_case().well, 0.1, np.random.default_rng(3))
    fits = [
        WellCalibrator(assumed, uncertainty=0.1 / math.sqrt(3)).fit(*noisy(prbs_record, 10.0, 100 + k))
        for k in range(20)
    ]
    checked = []
    for index, value in enumerate(fits[0].values_):
        if not all(c.values_[index].fitted for c in fits):
            continue
        values = np.log([c.values_[index].calibrated for c in fits])
        predicted = np.mean([c.values_[index].std for c in fits])
        assert 0.55 < np.std(values, ddof=1) / predicted < 1.5, value.name
        checked.append(value.name)
    assert checked, "no parameter was fitted in all 20 draws: nothing was checked"


def test_which_drive_makes_the_calibration_well_posed(tmp_path):
    """``study calibration-drive``, 30 s records: Table 3's sine leaves every parameter to the data unfixed (one
    line: a singular information, no bound below 10 %); a step in the hook load fixes the top section's travel
    time but not its impedance well; the PRBS fixes both, to what costs Algorithm 2 less than 3 % (its
    sensitivity to the top section's travel time is -22)."""
    from cosim.cli import main
    from cosim.studies.calibration_drives import FILES

    assert main(["study", "calibration-drive", "-o", str(tmp_path), "--duration", "30"]) == 0
    import csv

    with (tmp_path / FILES[0]).open() as f:
        rows = {r["drive"]: r for r in csv.DictReader(f)}
    sine, step, prbs = (
        rows[k] for k in ("sine 1 Hz (Table 3's drive)", "step (a start-up transient)", "PRBS, 20 ms clock")
    )
    assert math.isinf(float(sine["condition"]))
    assert all(float(v) > 10.0 for k, v in sine.items() if k.endswith("_crb_pct"))
    assert float(prbs["travel_time[1]_crb_pct"]) < 0.01 and float(prbs["impedance[1]_crb_pct"]) < 1.0
    assert float(prbs["direct_intrinsic_energy_std_pct"]) < 3.0 < float(step["direct_intrinsic_energy_std_pct"])
    assert float(sine["direct_intrinsic_energy_std_pct"]) > 30.0
