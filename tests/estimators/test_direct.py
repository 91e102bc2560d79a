"""Algorithm 2 (direct): regressors, batch least squares and the online estimate on exact synthetic bit trajectories."""

from __future__ import annotations

import math

import numpy as np
import pytest
from figures import report

from cosim.scenarios.loader import paper_rocks
from estimators.direct import DirectEstimator, OnlineDirectEstimator, bit_regressors, fit_bit_balance
from scenario_helpers import paper_well

DT = 1e-3
WELL = paper_well()
TIME = DT * np.arange(20000)
ROCKS = list(paper_rocks().values())
# v_b = 0.02 m/s (72 m/h) plus two sines, amplitude (m/s), frequency (Hz), phase (rad).
SINES = [(0.005, 0.8, 0.0), (0.003, 1.9, 1.0)]


def bit_trajectory(eps: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(w(t, L) (N), v_b (m/s)): a smooth v_b and the bit force that makes the bit balance (7)-(8) exact."""
    velocity = 0.02 + sum(a * np.sin(2 * math.pi * f * TIME + p) for a, f, p in SINES)
    acceleration = sum(a * 2 * math.pi * f * np.cos(2 * math.pi * f * TIME + p) for a, f, p in SINES)
    bit = WELL.bit
    weight_on_bit = bit.friction_weight + bit.radius * bit.zeta * eps * velocity / bit.omega
    return WELL.bha.mass * acceleration + weight_on_bit - WELL.bha_weight(), velocity


def with_noise(signal: np.ndarray, snr: float, rng: np.random.Generator) -> np.ndarray:
    """White Gaussian noise at SNR = var(signal)/sigma^2 (42, docs/model.md "Noise")."""
    return signal + np.std(signal) / math.sqrt(snr) * rng.standard_normal(signal.size)


def test_regressors_satisfy_the_bit_balance() -> None:
    force, velocity = bit_trajectory(57e6)
    phi, psi = bit_regressors(WELL, force, velocity, DT)
    middle = slice(1000, -1000)
    expected = -WELL.bit.radius * WELL.bit.zeta * 57e6 * phi + WELL.bha_weight() - WELL.bit.friction_weight
    np.testing.assert_allclose(psi[middle], expected[middle], atol=1.0)
    np.testing.assert_allclose(phi[middle], velocity[middle] / WELL.bit.omega, rtol=1e-3)


def test_batch_fit_is_exact_on_the_model() -> None:
    rng = np.random.default_rng(0)
    phi = rng.uniform(0.002, 0.006, 50)
    psi = -0.06 * 123e6 * phi + 4.5e4
    eps, constant = fit_bit_balance(WELL, phi, psi)
    assert eps == pytest.approx(123e6, rel=1e-12) and constant == pytest.approx(4.5e4, rel=1e-12)


@pytest.mark.parametrize("rock", ROCKS, ids=lambda r: r.name)
def test_noise_free_recovery(rock) -> None:
    est = DirectEstimator(WELL).fit(TIME, *bit_trajectory(rock.intrinsic_energy))
    assert est.intrinsic_energy_ == pytest.approx(rock.intrinsic_energy, rel=1e-4)
    assert est.friction_weight_ == pytest.approx(WELL.bit.friction_weight, rel=1e-4)
    assert est.constant_ == pytest.approx(WELL.bha_weight() - WELL.bit.friction_weight, rel=1e-4)
    assert est.residual_rms_ < 1.0


@pytest.mark.parametrize("rock", ROCKS, ids=lambda r: r.name)
def test_snr_5_on_the_bit_signals(rock) -> None:
    """SNR 5 on w(t, L) and v_b themselves (no reconstruction), 10 seeds, 5 Hz filter."""
    force, velocity = bit_trajectory(rock.intrinsic_energy)
    eps = []
    for seed in range(10):
        rng = np.random.default_rng(seed)
        eps.append(
            DirectEstimator(WELL, cutoff=5.0)
            .fit(TIME, with_noise(force, 5.0, rng), with_noise(velocity, 5.0, rng))
            .intrinsic_energy_
        )
    assert abs(np.mean(eps) - rock.intrinsic_energy) < 0.02 * rock.intrinsic_energy
    assert np.std(eps) < 0.02 * rock.intrinsic_energy


@pytest.mark.parametrize("rock", ROCKS, ids=lambda r: r.name)
def test_online_estimate_is_exact_noise_free(rock) -> None:
    """Once the band-pass's start has left the window the online eps is the rock's. The band-pass starts at rest
    while the bit already accelerates; that start decays as exp(-2 pi 0.3 Hz t / sqrt(2)) = exp(-1.33 t),
    below 1e-3 after 5 s, so the window is clean from 5 s + its 4 s on."""
    track = OnlineDirectEstimator(WELL, DT, window=4.0).track(TIME, *bit_trajectory(rock.intrinsic_energy))
    assert np.isnan(track[:1999]).all()  # half a window
    assert np.all(np.abs(track[TIME > 9.0] / rock.intrinsic_energy - 1.0) < 1e-3)


def test_online_estimate_ignores_the_constant_and_its_steps() -> None:
    """C = W_bha - w_f drops out of the band-passed balance: a step in the force offset at 5 s (a change of
    w_f, or the bit velocity's offset after a formation change) leaves eps once the band-pass has settled."""
    force, velocity = bit_trajectory(57e6)
    force = force + np.where(TIME < 5.0, 0.0, 2.0e4)
    track = OnlineDirectEstimator(WELL, DT, window=4.0).track(TIME, force, velocity)
    assert np.all(np.abs(track[TIME > 5.0 + 5.0 + 4.0] / 57e6 - 1.0) < 1e-3)  # the step's 5 s, the window


def test_online_estimate_forgets_the_old_rock_after_one_window() -> None:
    """Sandstone to granite at 10 s: the window of 4 s holds granite only from 14 s, and the band-pass's memory
    of sandstone (exp(-1.33 t)) is below 1 % 3.5 s later."""
    switch = 10.0
    rocks = paper_rocks()
    eps = np.where(TIME < switch, rocks["sandstone"].intrinsic_energy, rocks["granite"].intrinsic_energy)
    track = OnlineDirectEstimator(WELL, DT, window=4.0).track(TIME, *bit_trajectory(eps))
    assert abs(track[round(switch / DT) - 1] / 57e6 - 1.0) < 1e-3
    assert np.all(np.abs(track[TIME >= switch + 3.5 + 4.0] / 175e6 - 1.0) < 1e-2)


def test_online_sample_by_sample_equals_track() -> None:
    force, velocity = bit_trajectory(11e6)
    online = OnlineDirectEstimator(WELL, DT, window=2.0).reset()
    last = [online.update(f, v) for f, v in zip(force[:3000], velocity[:3000], strict=True)][-1]
    assert last == OnlineDirectEstimator(WELL, DT, window=2.0).track(TIME[:3000], force[:3000], velocity[:3000])[-1]
    assert online.samples_ == 2000


# ----------------------------------------------------------------------------- bad input


def test_window_shorter_than_the_edges() -> None:
    force, velocity = bit_trajectory(57e6)
    with pytest.raises(ValueError, match=r"len\(bit_force\).*>= 1010 samples"):
        DirectEstimator(WELL, edge=0.5).fit(TIME[:1005], force[:1005], velocity[:1005])


def test_records_of_different_length() -> None:
    force, velocity = bit_trajectory(57e6)
    with pytest.raises(ValueError, match=r"len\(bit_velocity\).*20000, as bit_force"):
        DirectEstimator(WELL).fit(TIME, force, velocity[:-1])


def test_nan_sample() -> None:
    force, velocity = bit_trajectory(57e6)
    velocity[123] = np.nan
    with pytest.raises(ValueError, match=r"bit_velocity\[123\] = nan.*finite"):
        DirectEstimator(WELL).fit(TIME, force, velocity)


def test_cutoff_above_nyquist() -> None:
    with pytest.raises(ValueError, match=r"cutoff.*Nyquist"):
        DirectEstimator(WELL, cutoff=600.0).fit(TIME, *bit_trajectory(57e6))


def test_constant_velocity_cannot_identify_eps() -> None:
    with pytest.raises(ValueError, match=r"bit_velocity.*varies"):
        DirectEstimator(WELL).fit(TIME[:5000], np.full(5000, 1e5), np.full(5000, 0.02))


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"band": (3.0, 0.3)}, "band"),
        ({"band": (0.3, 600.0)}, "Nyquist"),
        ({"window": 0.001}, "window"),
        ({"window": -1.0}, "window"),
    ],
)
def test_bad_online_settings(kwargs, fragment) -> None:
    with pytest.raises(ValueError, match=fragment):
        OnlineDirectEstimator(WELL, DT, **kwargs).reset()


@pytest.mark.parametrize("edge", [-0.5, -1e-9, math.nan, math.inf])
def test_an_edge_that_is_no_length_is_refused_naming_it(edge) -> None:
    """edge < 0 gave an IndexError, NaN "cannot convert float NaN to integer": refused naming the field and range."""
    with pytest.raises(ValueError, match=rf"edge = {edge!r} is out of range: allowed a finite value >= 0"):
        DirectEstimator(WELL, edge=edge).fit(TIME, *bit_trajectory(57e6))
    assert DirectEstimator(WELL, edge=0.0).fit(TIME, *bit_trajectory(57e6)).samples_ == TIME.size


def test_the_standard_error_is_the_spread_over_noise() -> None:
    """``standard_error_`` (Newey-West, the whole fit's) against the spread of eps over 20 noise draws at SNR 5 on
    20 s: the spread is 1.11 of it (a 19-degree-of-freedom std lies within [0.55, 1.5] of the true one with probability
    0.998), and 0 without noise."""
    force, velocity = bit_trajectory(57e6)
    eps, errors = [], []
    for seed in range(20):
        rng = np.random.default_rng(seed)
        fit = DirectEstimator(WELL).fit(TIME, with_noise(force, 5.0, rng), with_noise(velocity, 5.0, rng))
        eps.append(fit.intrinsic_energy_)
        errors.append(fit.standard_error_)
    assert 0.55 < np.std(eps, ddof=1) / np.mean(errors) < 1.5
    clean = DirectEstimator(WELL).fit(TIME, force, velocity)
    assert clean.standard_error_ < 1e-4 * 57e6 and clean.span_ == pytest.approx(19.0, abs=DT)


@pytest.mark.slow
@pytest.mark.parametrize("rock", ROCKS, ids=lambda r: r.name)
def test_snr_5_study(rock) -> None:
    """SNR 5 on w(t, L) and v_b, 20 seeds, batch (5 Hz filter) and the online estimate's final value (paper, Table 3:
    direct 10.2 / 1.1, 53.5 / 2.19, 186 / 24 MPa, with the noise on the top signals before reconstruction).

    The online estimate (no noise model: plain least squares on the 0.3-3 Hz band) measured: mean off by -0.40 %,
    -0.11 %, -0.07 % of eps (sand, sandstone, granite; the noise's bias toward 0), spread 0.99 %, 0.69 %, 0.71 %.
    Bounds: mean within 1 % (2.5 times the worst bias, 2.7 standard errors of the 20-seed mean beyond it; a 20 Hz
    band instead of 3 Hz gives -1.25 % in sand), spread under 1.5 % (a 20-seed std scatters by 16 %: 3 sigma over
    the worst; a 2 s window gives 2.05 %)."""
    force, velocity = bit_trajectory(rock.intrinsic_energy)
    batch, online = [], []
    for seed in range(20):
        rng = np.random.default_rng(seed)
        noisy = with_noise(force, 5.0, rng), with_noise(velocity, 5.0, rng)
        batch.append(DirectEstimator(WELL, cutoff=5.0).fit(TIME, *noisy).intrinsic_energy_ / 1e6)
        online.append(OnlineDirectEstimator(WELL, DT).track(TIME, *noisy)[-1] / 1e6)
    batch, online = np.array(batch), np.array(online)
    report(
        f"\n{rock.name} (true {rock.intrinsic_energy / 1e6:g} MPa): batch {batch.mean():.2f} / "
        f"{batch.std(ddof=1):.2f} MPa, online {online.mean():.2f} / {online.std(ddof=1):.2f} MPa"
    )
    assert abs(batch.mean() - rock.intrinsic_energy / 1e6) < 0.02 * rock.intrinsic_energy / 1e6
    assert abs(online.mean() - rock.intrinsic_energy / 1e6) < 0.01 * rock.intrinsic_energy / 1e6
    assert online.std(ddof=1) < 0.015 * rock.intrinsic_energy / 1e6
