"""The Wiener smoother's noise floor: a record's resolution (round-off, a sensor's quantisation) is not noise.

On the default scenario's clean record (the FMU, 20 s) the smoother must give what no smoothing gives when the
top signals carry only their resolution: one sample off by one round-off step, or values quantised as a 16-bit
(or 12-bit) sensor spanning the record's swing (or 16 times it) would; with white noise at SNR 5 it must keep its
gain. Bit-state quality is Q_ac (estimators.metrics) against the FMU's own bit force and velocity.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import estimators.reconstruction.filtering as filtering
from cosim.engine.sensor import Sensor
from cosim.scenarios.loader import load_scenario
from estimators.metrics import quality_ac
from estimators.reconstruction import BitReconstructor
from estimators.reconstruction.filtering import noise_to_smooth, resolution_floor, white_noise_variance

DT = 1e-3


@pytest.fixture(scope="module")
def record():
    """The default scenario's first 20 s, noise-free: the scenario, t, top force, top velocity and the truth."""
    from cosim.run.simulation import simulate

    scenario = load_scenario().with_overrides({"simulation.duration": 20.0})
    result = simulate(scenario, progress=False)
    return (
        scenario.well,
        result.signals["t"],
        result.sampled["top_force"],
        result.sampled["top_velocity"],
        result.signals["bit_force"],
        result.signals["bit_velocity"],
    )


@pytest.fixture(scope="module")
def reconstructors(record) -> dict[str | None, BitReconstructor]:
    """smoother (None, "wiener") -> the default reconstruction with it, fitted once to the record's step (a fit
    holds what does not depend on the measurements; the floor is read when a record is reconstructed)."""
    well, t = record[:2]
    return {smoother: BitReconstructor(well, smoother=smoother).fit(t) for smoother in (None, "wiener")}


def qualities(record, reconstructors, force, velocity, smoother):
    """Q_ac (dB) of the bit force and bit velocity reconstructed with ``smoother``."""
    _, t, _, _, bit_force, bit_velocity = record
    e = reconstructors[smoother].reconstruct(t, force, velocity)
    return np.array(
        [
            quality_ac(np.interp(e.t, t, bit_force), e.bit_force),
            quality_ac(np.interp(e.t, t, bit_velocity), e.bit_velocity),
        ]
    )


def quantised(signal, bits, headroom):
    """``signal`` rounded to the steps of a ``bits`` converter whose range is ``headroom`` times the signal's
    swing (max - min), centred on it."""
    step = headroom * float(np.ptp(signal)) / 2**bits
    return np.round(signal / step) * step


def one_ulp_off(signal):
    out = np.array(signal, dtype=float)
    out[out.size // 2] = np.nextafter(out[out.size // 2], np.inf)
    return out


def test_the_resolution_of_a_record_is_not_noise_to_smooth():
    """A constant with one sample one round-off step off has a flat periodogram, and so has a sine quantised to 16
    bits over its swing (a uniform error of q^2/12): both show a white level, neither reaches the floor; white
    noise 50 dB below the signal does (the floor is 60 dB below it, or the values' round-off)."""
    t = np.arange(20_000) * DT
    constant = one_ulp_off(np.full(t.size, 6.8e-3))
    assert resolution_floor(constant) == pytest.approx((filtering.VALUE_ROUND_OFF * 6.8e-3) ** 2)
    assert 0.0 < white_noise_variance(constant) < resolution_floor(constant) and noise_to_smooth(constant) == 0.0
    sine = quantised(-855e3 + 4e3 * np.sin(2 * math.pi * t), 16, 1.0)
    step = 8e3 / 2**16
    assert white_noise_variance(sine) == pytest.approx(step**2 / 12.0, rel=0.1) and noise_to_smooth(sine) == 0.0
    noisy = sine + np.random.default_rng(0).normal(0.0, 4e3 / math.sqrt(2e5), t.size)
    assert noise_to_smooth(noisy) == pytest.approx(4e3**2 / 2e5, rel=0.05)


@pytest.mark.parametrize("held", ["top_velocity", "top_force"])
def test_one_round_off_step_changes_nothing(record, reconstructors, held):
    """One top signal held at its mean with one sample one round-off step off (2e-18 m/s, 1e-10 N), the other as
    recorded: the smoother's reconstruction is the unsmoothed one (before the floor the constant's periodogram read
    as white noise and the smoother cut everything above half Nyquist: the bit force 55 dB off the unsmoothed one,
    3.3 kN at the start)."""
    _, t, force, velocity = record[:4]
    signals = {"top_force": force, "top_velocity": velocity}
    signals[held] = one_ulp_off(np.full(t.size, float(np.mean(signals[held]))))
    plain, smoothed = (
        reconstructors[s].reconstruct(t, signals["top_force"], signals["top_velocity"]) for s in (None, "wiener")
    )
    np.testing.assert_allclose(smoothed.bit_force, plain.bit_force, rtol=0.0, atol=1e-9 * np.ptp(plain.bit_force))
    np.testing.assert_allclose(
        smoothed.bit_velocity, plain.bit_velocity, rtol=0.0, atol=1e-9 * np.ptp(plain.bit_velocity)
    )


@pytest.mark.parametrize(("bits", "headroom"), [(16, 1.0), (16, 16.0), (12, 1.0)])
def test_quantised_clean_records_lose_at_most_3_db(record, reconstructors, bits, headroom):
    """Both top signals quantised as a sensor of ``bits`` bits spanning ``headroom`` times the record's swing: the
    default smoother loses at most 3 dB of Q_ac against none on the bit force and velocity (before the floor: 23
    and 27 dB at 16 bits over the swing)."""
    force, velocity = (quantised(x, bits, headroom) for x in record[2:4])
    plain, smoothed = (qualities(record, reconstructors, force, velocity, s) for s in (None, "wiener"))
    assert np.all(smoothed >= plain - 3.0), (plain, smoothed)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_at_snr_5_the_smoother_keeps_its_gain(record, reconstructors, seed, monkeypatch):
    """White noise at SNR 5 on both top signals: the reconstruction with the floor is the one without it (the same
    numbers as before), and gains over none (measured: 32 dB on the bit force, 22 dB on the bit velocity)."""
    t = record[1]
    force, velocity = (
        Sensor(snr=5.0, rate=1.0 / DT, seed=(seed, k)).measure(t, x)[1] for k, x in enumerate(record[2:4])
    )
    with_floor, plain = (qualities(record, reconstructors, force, velocity, s) for s in ("wiener", None))
    monkeypatch.setattr(filtering, "NOISE_FLOOR_SNR", math.inf)
    monkeypatch.setattr(filtering, "VALUE_ROUND_OFF", 0.0)
    np.testing.assert_array_equal(qualities(record, reconstructors, force, velocity, "wiener"), with_floor)
    assert np.all(with_floor > plain + 15.0), (plain, with_floor)
