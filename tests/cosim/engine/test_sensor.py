"""Sensors: SNR convention (paper eq. 42 with a_rms = std of the clean signal), seeds, offset, quantization."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.engine.block import Port
from cosim.engine.master import Master, connect
from cosim.engine.recorder import Recorder
from cosim.engine.sensor import Sensor, SensorBlock
from cosim.engine.sources import Sine

N = 200_000
RATE = 1000.0


def clean_record(mean: float = -855e3, amplitude: float = 3e3) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(N) / RATE
    return t, mean + amplitude * np.sin(2 * np.pi * 1.3 * t) + 0.3 * amplitude * np.sin(2 * np.pi * 7.1 * t)


@pytest.mark.parametrize("snr", [1.0, 5.0, 15.0])
def test_noise_matches_requested_snr(snr):
    t, clean = clean_record()
    ts, measured = Sensor(snr=snr, rate=RATE, seed=1).measure(t, clean)
    np.testing.assert_array_equal(ts, t)
    noise = measured - clean
    # the static level does not count: a_rms is the std of the clean signal
    expected_sigma = np.std(clean) / math.sqrt(snr)
    # the sample variance of N Gaussian samples has relative std sqrt(2/N); allow 5 of them
    assert np.var(noise) / expected_sigma**2 == pytest.approx(1.0, abs=5 * math.sqrt(2 / N))
    assert abs(np.mean(noise)) < 5 * expected_sigma / math.sqrt(N)
    lag1 = np.corrcoef(noise[:-1], noise[1:])[0, 1]
    assert abs(lag1) < 5 / math.sqrt(N)  # white


def test_seeded_and_independent_streams():
    t, clean = clean_record()
    a = Sensor(snr=5.0, seed=(0, 0)).measure(t, clean)[1]
    assert np.array_equal(a, Sensor(snr=5.0, seed=(0, 0)).measure(t, clean)[1])
    b = Sensor(snr=5.0, seed=(0, 1)).measure(t, clean)[1]
    assert abs(np.corrcoef(a - clean, b - clean)[0, 1]) < 5 / math.sqrt(N)


def test_resampling_offset_and_quantization():
    t = np.linspace(0.0, 1.0, 11)
    ts, y = Sensor(rate=20.0, offset=0.1, quantization=0.5).measure(t, 10.0 * t)
    assert len(ts) == 21
    np.testing.assert_allclose(y, np.round((10.0 * ts + 0.1) / 0.5) * 0.5)


def test_no_snr_means_no_noise():
    t, clean = clean_record()
    np.testing.assert_array_equal(Sensor().measure(t, clean)[1], clean)


@pytest.mark.parametrize(
    ("kwargs", "message"), [({"snr": 0.0}, "snr"), ({"rate": -1.0}, "rate"), ({"quantization": -1.0}, "quantization")]
)
def test_invalid_sensor(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Sensor(**kwargs)


def test_streaming_sensor_uses_the_given_a_rms_and_holds_between_samples():
    source = Sine("s", 0.0, 1.0, 2.0, unit="N")
    a_rms = 1 / math.sqrt(2)
    sensor = SensorBlock("sensor", Sensor(snr=4.0, rate=500.0, seed=3), a_rms=a_rms, unit="N")
    rec = Recorder("rec", [Port("clean", "N"), Port("measured", "N")])
    Master(
        [source, sensor, rec],
        connect(("s.value", "sensor.signal"), ("s.value", "rec.clean"), ("sensor.measured", "rec.measured")),
        step=1e-3,
    ).run(100.0)
    d = rec.data()
    held = d["measured"][1::2]  # samples at every second communication point, held at the next
    np.testing.assert_array_equal(held, d["measured"][0::2][: len(held)])
    noise = (d["measured"] - d["clean"])[::2]
    assert np.std(noise) == pytest.approx(a_rms / 2.0, rel=5 * math.sqrt(2 / len(noise)))
