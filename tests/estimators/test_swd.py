"""Algorithm 1 (SWD): geometry, forward model, record file, estimator on synthetic gathers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from figures import report
from scipy.integrate import quad
from scipy.signal import butter, sosfiltfilt

from cosim.scenarios.loader import paper_rocks
from estimators.rock_relations import formation_density, intrinsic_energy_from_vp
from estimators.swd import (
    BitPosition,
    SwdEstimator,
    SwdRecord,
    bit_force_wavelet,
    horizontal_departure,
    paper_receivers,
    simulate_record,
)
from scenario_helpers import paper_well

DT = 1e-3
ROCKS = list(paper_rocks().values())


def band_limited_noise(n: int, rng: np.random.Generator, cutoff: float = 30.0) -> np.ndarray:
    """Unit-variance white noise low-passed at cutoff (Hz), 4th-order Butterworth."""
    noise = sosfiltfilt(butter(4, cutoff, fs=1.0 / DT, output="sos"), rng.standard_normal(n))
    return noise / np.std(noise)


def synthetic_bit_force(seed: int = 0, duration: float = 20.0) -> np.ndarray:
    """w(t, L), N: a static -1e5 N, four sines between 0.6 and 2.9 Hz and 5 kN of 30 Hz band noise."""
    t = DT * np.arange(round(duration / DT))
    sines = [(2e4, 0.6, 0.1), (1.5e4, 1.3, 1.0), (1e4, 2.1, 2.0), (8e3, 2.9, 0.5)]
    force = -1e5 + sum(a * np.sin(2 * math.pi * f * t + p) for a, f, p in sines)
    return force + 5e3 * band_limited_noise(t.size, np.random.default_rng(seed))


@pytest.fixture(scope="module")
def bit() -> BitPosition:
    return BitPosition.of_well(paper_well())


def times(force: np.ndarray) -> np.ndarray:
    """The sample times (s) of ``force``, every DT."""
    return DT * np.arange(len(force))


@pytest.fixture(scope="module")
def bit_force() -> np.ndarray:
    return synthetic_bit_force()


def test_horizontal_departure_matches_quadrature() -> None:
    survey = paper_well().survey
    for md in (500.0, 1234.0, 1600.0, 2000.0):
        expected, _ = quad(lambda s: math.sin(float(survey.inclination_at(s))), 0.0, md, points=[1000.0, 1600.0])
        assert horizontal_departure(survey, md) == pytest.approx(expected, rel=1e-10, abs=1e-9)


def test_bit_of_paper_well(bit: BitPosition) -> None:
    # Vertical to 1000 m, build 600 m to 60 deg (radius 600/(pi/3) m), then 400 m tangent.
    radius = 600.0 / (math.pi / 3)
    assert bit.tvd == pytest.approx(1000.0 + radius * math.sin(math.pi / 3) + 400.0 * 0.5)
    assert bit.x == pytest.approx(radius * 0.5 + 400.0 * math.sin(math.pi / 3))
    assert bit.inclination == pytest.approx(math.pi / 3)


def test_paper_receivers() -> None:
    x = paper_receivers()
    assert x.size == 100 and np.all(np.diff(x)[x[:-1] != -25.0] == 25.0)
    assert np.sum(x < 0) == np.sum(x > 0) == 50 and x.min() == -1250.0


def test_wavelet_ignores_static_force(bit_force: np.ndarray) -> None:
    lags, ac = bit_force_wavelet(bit_force, DT)
    _, ac_shifted = bit_force_wavelet(bit_force + 5e5, DT)
    np.testing.assert_allclose(ac, ac_shifted, atol=1e-6 * ac.max())
    assert lags[np.argmax(ac)] == 0.0 and ac.max() == pytest.approx(np.var(bit_force))


def test_forward_model_delays_and_amplitudes(bit: BitPosition, bit_force: np.ndarray) -> None:
    rock = paper_rocks()["sandstone"]
    record = simulate_record(bit_force, DT, bit, rock.vp, rock.vs, receiver_x=np.array([-500.0, 0.0, 800.0]), a1=2.0)
    r, phi = bit.rays(record.receiver_x)
    peak = np.var(bit_force)
    for j in range(3):
        radial, transverse = record.data[0, j], record.data[1, j]
        assert record.time[np.argmax(radial)] == pytest.approx(r[j] / rock.vp, abs=DT)
        assert record.time[np.argmax(transverse)] == pytest.approx(r[j] / rock.vs, abs=DT)
        p_gain = 2.0 * math.cos(phi[j] + bit.inclination) / (formation_density(rock.vp) * rock.vp**2 * r[j])
        s_gain = 2.0 * math.sin(phi[j] + bit.inclination) / (formation_density(rock.vp) * rock.vs**2 * r[j])
        assert radial.max() == pytest.approx(p_gain * peak, rel=1e-3)
        assert transverse.max() == pytest.approx(s_gain * peak, rel=1e-3)


def test_noise_has_the_requested_snr_per_channel(bit: BitPosition, bit_force: np.ndarray) -> None:
    rock = paper_rocks()["sand"]
    clean = simulate_record(bit_force, DT, bit, rock.vp, rock.vs)
    noisy = simulate_record(bit_force, DT, bit, rock.vp, rock.vs, snr=4.0, random_state=3)
    ratio = np.std(noisy.data - clean.data, axis=2) / np.std(clean.data, axis=2)
    np.testing.assert_allclose(ratio, 0.5, rtol=0.05)
    again = simulate_record(bit_force, DT, bit, rock.vp, rock.vs, snr=4.0, random_state=3)
    np.testing.assert_array_equal(noisy.data, again.data)


def test_record_round_trips_through_npz(tmp_path, bit: BitPosition, bit_force: np.ndarray) -> None:
    record = simulate_record(bit_force, DT, bit, 2710.0, 1500.0, duration=0.5, t0=0.1)
    path = tmp_path / "gather.npz"
    record.save(path)
    loaded = SwdRecord.load(path)
    np.testing.assert_array_equal(loaded.data, record.data)
    np.testing.assert_array_equal(loaded.receiver_x, record.receiver_x)
    assert (loaded.t0, loaded.dt, loaded.bit) == (record.t0, record.dt, record.bit)


@pytest.mark.parametrize("rock", ROCKS, ids=lambda r: r.name)
def test_noise_free_recovery(rock, bit: BitPosition, bit_force: np.ndarray) -> None:
    record = simulate_record(bit_force, DT, bit, rock.vp, rock.vs, a1=3.0)
    est = SwdEstimator().fit(times(bit_force), bit_force, record)
    assert est.vp_ == pytest.approx(rock.vp, rel=1e-6)
    assert est.vs_ == pytest.approx(rock.vs, rel=1e-6)
    assert est.a1_ == pytest.approx(3.0, rel=1e-6)
    # (31) at the true Vp, not the paper's quoted eps: (31) is itself a fit (10.4 vs 11 MPa for sand).
    assert est.intrinsic_energy_ == pytest.approx(float(intrinsic_energy_from_vp(rock.vp)), rel=1e-5)
    assert est.vp_vs_ratio_ == pytest.approx(rock.vp / rock.vs, rel=1e-6)
    assert abs(est.vp_init_ - rock.vp) < 0.05 * rock.vp


@pytest.mark.parametrize("rock", ROCKS, ids=lambda r: r.name)
def test_recovery_with_a_wrong_wavelet(rock, bit: BitPosition, bit_force: np.ndarray) -> None:
    """The estimator's bit force as if reconstructed: 3 % gain error plus 5 % rms band-limited error."""
    record = simulate_record(bit_force, DT, bit, rock.vp, rock.vs)
    error = 0.05 * np.std(bit_force) * band_limited_noise(bit_force.size, np.random.default_rng(7))
    force = 1.03 * bit_force + error
    est = SwdEstimator().fit(times(force), force, record)
    assert est.vp_ == pytest.approx(rock.vp, rel=0.01)
    assert est.vs_ == pytest.approx(rock.vs, rel=0.01)
    assert est.intrinsic_energy_ == pytest.approx(float(intrinsic_energy_from_vp(rock.vp)), rel=0.02)


@pytest.mark.parametrize("rock", ROCKS, ids=lambda r: r.name)
def test_narrow_band_wavelet(rock, bit: BitPosition) -> None:
    """A single 1 Hz drive (the simulator's input) gives a cosine-like wavelet: per-receiver
    cross-correlation picks skip cycles there; the stacked scan must not."""
    force = -855e3 + 2e4 * np.sin(2 * math.pi * 1.0 * DT * np.arange(20000))
    record = simulate_record(force, DT, bit, rock.vp, rock.vs, snr=5.0, random_state=0)
    est = SwdEstimator().fit(times(force), force, record)
    assert est.vp_ == pytest.approx(rock.vp, rel=1e-3) and est.vs_ == pytest.approx(rock.vs, rel=1e-3)


def test_snr_5_scatter_is_small(bit: BitPosition, bit_force: np.ndarray) -> None:
    """SNR 5 per channel, 5 seeds on sandstone (the 20-seed figures are in the report)."""
    rock = paper_rocks()["sandstone"]
    records = [simulate_record(bit_force, DT, bit, rock.vp, rock.vs, snr=5.0, random_state=seed) for seed in range(5)]
    eps = [SwdEstimator().fit(times(bit_force), bit_force, record).intrinsic_energy_ for record in records]
    truth = float(intrinsic_energy_from_vp(rock.vp))
    assert abs(np.mean(eps) - truth) < 0.2e6 and np.std(eps) < 0.32e6  # paper, Table 3: std 0.32 MPa


def test_given_initial_velocity(bit: BitPosition, bit_force: np.ndarray) -> None:
    rock = paper_rocks()["granite"]
    record = simulate_record(bit_force, DT, bit, rock.vp, rock.vs)
    est = SwdEstimator(vp_init=4500.0).fit(times(bit_force), bit_force, record)
    assert est.vp_init_ == 4500.0 and est.vp_ == pytest.approx(rock.vp, rel=1e-6)


def test_arrivals_are_the_direct_cross_correlations(bit: BitPosition, bit_force: np.ndarray) -> None:
    """The FFT correlations against sums over the samples, and the splines' coefficients against scipy's
    interpolating prefilter (an independent implementation): at the lattice's own delays the spline gives
    the correlations back."""
    from scipy.ndimage import spline_filter1d

    from estimators import swd_fit
    from estimators.swd import _arrivals

    record = simulate_record(bit_force, DT, bit, 2710.0, 1500.0, snr=5.0, random_state=1)
    r, _ = bit.rays(record.receiver_x)
    arrivals = _arrivals(record, 0, bit_force_wavelet(bit_force, DT), r, (1000.0, 8000.0))
    lags, ac = bit_force_wavelet(bit_force, DT)
    j, m = 17, 900  # receiver 17 at the lattice's delay 900
    delay = arrivals.first_delay + m * DT
    traces = record.data[0] / np.sqrt(np.mean(record.data[0] ** 2))
    wavelet = np.interp(record.time - delay, lags, ac) / np.max(np.abs(ac))
    assert arrivals.correlations[j, m] == pytest.approx(np.dot(traces[j], wavelet), rel=1e-9)
    start, x_coefficients, _ = arrivals.window(np.full(r.size, delay))
    expected = spline_filter1d(arrivals.correlations[j], order=3, mode="mirror")
    np.testing.assert_allclose(
        x_coefficients[:, j],
        expected[start[j] : start[j] + x_coefficients.shape[0]],
        rtol=0.0,
        atol=1e-12 * np.abs(expected).max(),
    )
    x, _ = arrivals.spline_terms(np.full(r.size, delay))
    assert x[j] == pytest.approx(arrivals.correlations[j, m], rel=1e-12)
    assert swd_fit.MARGIN > 30  # the prefilter's taps reach 30 samples


def test_second_estimate_reuses_the_solvers(bit: BitPosition, bit_force: np.ndarray) -> None:
    """The CasADi solvers depend on the receiver count only: another gather of the same geometry (here another
    rock and noise) builds none."""
    from estimators import swd_fit

    SwdEstimator().fit(
        times(bit_force), bit_force, simulate_record(bit_force, DT, bit, 2710.0, 1500.0, snr=5.0, random_state=2)
    )
    built = swd_fit._solver.cache_info().misses
    SwdEstimator().fit(
        times(bit_force), bit_force, simulate_record(bit_force, DT, bit, 4610.0, 2700.0, snr=5.0, random_state=3)
    )
    assert swd_fit._solver.cache_info().misses == built


# ----------------------------------------------------------------------------- bad input


@pytest.fixture(scope="module")
def small_record(bit: BitPosition, bit_force: np.ndarray) -> SwdRecord:
    return simulate_record(bit_force, DT, bit, 2710.0, 1500.0, receiver_x=np.array([-100.0, 0.0, 100.0]), duration=1.0)


def test_too_few_receivers(small_record: SwdRecord) -> None:
    with pytest.raises(ValueError, match=r"record\.receiver_x.*>= 3 receivers"):
        SwdRecord(small_record.data[:, :2], small_record.receiver_x[:2], 0.0, DT, small_record.bit)


def test_receiver_record_of_wrong_length(small_record: SwdRecord) -> None:
    traces = [[trace for trace in component] for component in small_record.data]
    traces[1][2] = traces[1][2][:-5]
    with pytest.raises(ValueError, match=r"record\.data\[1\]\[2\] length.*1000 samples"):
        SwdRecord(traces, small_record.receiver_x, 0.0, DT, small_record.bit)


def test_receivers_not_matching_the_data(small_record: SwdRecord) -> None:
    with pytest.raises(ValueError, match=r"record\.data\.shape.*\(2, 4 receivers"):
        SwdRecord(small_record.data, np.array([-1.0, 0.0, 1.0, 2.0]), 0.0, DT, small_record.bit)


def test_nan_sample(small_record: SwdRecord, bit_force: np.ndarray) -> None:
    data = small_record.data.copy()
    data[0, 1, 17] = np.nan
    with pytest.raises(ValueError, match=r"record\.data\[0, 1, 17\] = nan.*finite"):
        SwdRecord(data, small_record.receiver_x, 0.0, DT, small_record.bit)
    force = bit_force.copy()
    force[5] = np.nan
    with pytest.raises(ValueError, match=r"bit_force\[5\] = nan"):
        SwdEstimator().fit(times(force), force, small_record)


def test_bit_force_shorter_than_the_record(small_record: SwdRecord, bit_force: np.ndarray) -> None:
    with pytest.raises(ValueError, match=r"bit_force duration.*>= the record's 1 s"):
        SwdEstimator().fit(times(bit_force[:900]), bit_force[:900], small_record)


def test_record_shorter_than_the_arrivals(small_record: SwdRecord, bit_force: np.ndarray) -> None:
    """1 s of record, S arrivals (1500 m/s over ~1.8 km) after 1.2 s: the S fit runs into the record's end."""
    with pytest.raises(ValueError, match=r"record duration = 1 s .*S fit stopped at Vs = 18\d\d\.\d m/s, the slowest"):
        SwdEstimator().fit(times(bit_force), bit_force, small_record)
    with pytest.raises(ValueError, match=r"record duration = '0\.3 s' is out of range: allowed > 0\.370 s from t0"):
        SwdEstimator().fit(
            times(bit_force),
            bit_force,
            SwdRecord(small_record.data[:, :, :300], small_record.receiver_x, 0.0, DT, small_record.bit),
        )


def test_initial_velocity_outside_the_bounds(small_record: SwdRecord, bit_force: np.ndarray) -> None:
    with pytest.raises(ValueError, match=r"vp_init.*within vp_bounds"):
        SwdEstimator(vp_init=9000.0).fit(times(bit_force), bit_force, small_record)


@pytest.mark.slow
@pytest.mark.parametrize("rock", ROCKS, ids=lambda r: r.name)
def test_snr_5_study(rock, bit: BitPosition, bit_force: np.ndarray) -> None:
    """SNR 5 per channel, 20 seeds (paper, Table 3: SWD std 0.4, 0.32, 0.5 MPa)."""
    fits = [
        SwdEstimator().fit(
            times(bit_force),
            bit_force,
            simulate_record(bit_force, DT, bit, rock.vp, rock.vs, snr=5.0, random_state=seed),
        )
        for seed in range(20)
    ]
    eps = np.array([f.intrinsic_energy_ for f in fits]) / 1e6
    vp, vs = np.array([f.vp_ for f in fits]), np.array([f.vs_ for f in fits])
    truth = float(intrinsic_energy_from_vp(rock.vp)) / 1e6
    report(
        f"\n{rock.name}: eps {eps.mean():.3f} / {eps.std(ddof=1):.3f} MPa (31 at true Vp: {truth:.3f}), "
        f"Vp {vp.mean():.2f} / {vp.std(ddof=1):.2f}, Vs {vs.mean():.2f} / {vs.std(ddof=1):.2f} m/s"
    )
    assert abs(eps.mean() - truth) < 0.1 and eps.std(ddof=1) < 0.5
