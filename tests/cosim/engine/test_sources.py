"""Sources: values over time, steady levels, playback of a table."""

from __future__ import annotations

import math

import pytest

from cosim.engine.sources import Chirp, Constant, Playback, Prbs, Sine, Steps, SumOfSines


def test_constant_and_sine():
    assert Constant("c", 4.0).value(123.0) == 4.0
    s = Sine("s", -855e3, 4e3, 1.0)
    assert s.value(0.25) == pytest.approx(-851e3)
    assert s.steady_level == -855e3


def test_sum_of_sines():
    s = SumOfSines("s", 1.0, [2.0, 3.0], [1.0, 2.0], [0.0, math.pi / 2])
    assert s.value(0.125) == pytest.approx(1.0 + 2.0 * math.sin(math.pi / 4) + 3.0 * math.cos(math.pi / 2))


def test_chirp_frequency_sweeps_then_holds():
    c = Chirp("c", 0.0, 1.0, 1.0, 3.0, duration=2.0)
    # instantaneous frequency = phase rate / 2 pi: f0 + (f1 - f0) t / T, then f1; measured
    # where the phase is near a multiple of 2 pi, so that asin recovers it
    dt = 1e-6

    def freq(t):
        return (math.asin(c.value(t + dt)) - math.asin(c.value(t))) / dt / (2 * math.pi)

    assert freq(0.01) == pytest.approx(1.01, rel=1e-3)
    assert freq(3.01) == pytest.approx(3.0, rel=1e-3)


def test_steps_are_right_continuous():
    s = Steps("s", 1.0, [1.0, 2.0], [5.0, 7.0])
    times = [0.0, 0.999, 1.0, 1.5, 2.0, 9.0]
    assert [s.value(t) for t in times] == [1.0, 1.0, 5.0, 5.0, 7.0, 7.0]
    assert s.values(times).tolist() == [1.0, 1.0, 5.0, 5.0, 7.0, 7.0]
    assert s.steady_level == 1.0
    with pytest.raises(ValueError, match="strictly increasing"):
        Steps("s", 0.0, [2.0, 1.0], [0.0, 0.0])


def test_prbs_is_a_periodic_maximum_length_sequence_with_smooth_ramps():
    p = Prbs("p", -855e3, 2.5e3, clock=0.02, register=5, ramp=0.01)
    assert p.period == pytest.approx(31 * 0.02) and p.steady_level == -855e3
    assert p.value(-1.0) == -855e3 and p.value(0.0) == -855e3  # before the start, and the first ramp's start
    held = [p.value(0.015 + 0.02 * j) for j in range(31)]  # each bit after its ramp
    assert {round(v - p.mean) for v in held} == {-2500, 2500}
    # an m-sequence of 2^5 - 1 bits has 16 ones and 15 zeros: its mean is amplitude / 31
    assert sum(v - p.mean for v in held) / 31 == pytest.approx(2500 / 31)
    assert [p.value(t + p.period) for t in (0.3, 0.513, 0.6)] == pytest.approx([p.value(t) for t in (0.3, 0.513, 0.6)])
    # continuous across a change of level, with zero slope at both ends of the ramp
    change = next(j for j in range(1, 31) if held[j] != held[j - 1])
    for t in (0.02 * change, 0.02 * change + 0.01):
        assert p.value(t - 1e-9) == pytest.approx(p.value(t + 1e-9), abs=1e-3)
        assert abs(p.derivatives(t + 1e-9)[0]) < 1e-6 * math.pi * 2.5e3 / 0.01  # of the ramp's steepest slope
    with pytest.raises(ValueError, match="ramp"):
        Prbs("p", 0.0, 1.0, clock=0.02, register=5, ramp=0.03)


def test_playback_interpolates_linearly_and_holds_its_end_values():
    """A scenario's CSV record reaches Playback through the measurement reader (tests/cosim/scenarios/test_loader.py:
    its time unit, columns and rows checked there); the source plays the table it is given."""
    p = Playback("p", [0.0, 1.0, 3.0], [0.0, 10.0, 30.0], "N")
    assert [p.value(t) for t in (-1.0, 0.5, 2.0, 3.0, 4.0)] == [0.0, 5.0, 20.0, 30.0, 30.0]
    assert p.outputs[0].unit == "N" and p.steady_level == pytest.approx(40.0 / 3.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        Playback("p", [0.0, 0.0], [1.0, 2.0])


DERIVATIVE_SOURCES = {
    "constant": Constant("c", 4.0),
    "sine": Sine("s", -855e3, 4e3, 1.3, phase=0.4),
    "sines": SumOfSines("s", 1.0, [2.0, 3.0], [1.0, 2.5], [0.0, 1.0]),
    "chirp": Chirp("c", 0.0, 5.0, 0.5, 3.0, duration=2.0),
    "steps": Steps("s", 1.0, [0.5, 1.5], [2.0, -1.0]),
    "prbs": Prbs("p", 3.0, 2.0, clock=0.25, register=4, ramp=0.12),
    "playback": Playback("p", [0.0, 1.0, 2.5, 3.0], [0.0, 2.0, -1.0, 4.0]),
}


@pytest.mark.parametrize("name", list(DERIVATIVE_SOURCES))
@pytest.mark.parametrize("t", [0.2, 0.9, 1.7, 2.6, 3.4])
def test_derivatives_are_those_of_the_value_from_the_right(name, t):
    """Against one-sided differences of value(t) forward of t (the right derivative, which the
    input polynomial over the next step needs), away from the sources' breakpoints."""
    source = DERIVATIVE_SOURCES[name]
    d = 1e-4
    v0, v1, v2, v3 = (source.value(t + k * d) for k in range(4))
    first = (-11 * v0 + 18 * v1 - 9 * v2 + 2 * v3) / (6 * d)  # O(d^3)
    second = (2 * v0 - 5 * v1 + 4 * v2 - v3) / d**2  # O(d^2)
    # truncation: about d^3 u/4 and d^2 u; relative to u' and u'' of a sine at up to
    # 3 Hz, (omega d)^3 and (omega d)^2, below 1e-8 and 4e-6; round-off of values to 1e-13 |u|
    # (interpolation; at least 1e-13 of the unit) grows by 1/d and 1/d^2
    scale = max(1.0, *(abs(v) for v in (v0, v1, v2, v3)))
    assert source.derivatives(t)[0] == pytest.approx(first, rel=1e-7, abs=1e-9 * scale)
    assert source.derivatives(t)[1] == pytest.approx(second, rel=1e-5, abs=1e-5 * scale)


def test_derivatives_at_breakpoints_look_forward():
    playback = DERIVATIVE_SOURCES["playback"]
    assert playback.derivatives(1.0) == (-2.0, 0.0)  # the segment from 1.0 on
    assert playback.derivatives(3.0) == (0.0, 0.0)  # the end value is held
    chirp = Chirp("c", 0.0, 1.0, 1.0, 3.0, duration=2.0)
    assert chirp.derivatives(2.0)[0] == pytest.approx(2 * math.pi * 3.0 * math.cos(chirp._phase(2.0)))


def test_source_block_keeps_value_and_derivatives_together_when_the_master_reads_them():
    s = Sine("s", -855e3, 4e3, 1.3)
    s.initialize(0.0)
    s.step(0.0, 0.25)
    assert s.y[0] == s.value(0.25)
    assert s.dy == [[0.0], [0.0]]  # no master reads them: not computed
    s.output_derivatives_used = 1  # what the master sets when a delay block takes them
    s.step(0.25, 0.25)
    assert s.y[0] == s.value(0.5)
    assert (s.dy[0][0], s.dy[1][0]) == s.derivatives(0.5)
