"""Signal sources: blocks with no inputs and one output, a known function of time.

Every source has ``value(t)`` (t in s, value in the source's SI unit),
``derivatives(t)``: its first and second time derivatives there, from the right
(unit/s, unit/s^2; the block keeps them in ``dy`` for the blocks that interpolate their
inputs: 0 for constants and steps, analytic for sines and chirps, the segment's slope
for playback), and ``steady_level``: the constant level whose steady state a
simulation starts from (docs/model.md, "Steady state and start"): the mean for
periodic sources, the initial value for steps, the record's mean for CSV playback.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from itertools import pairwise

import numpy as np

from cosim.engine.block import Block, Port

TWO_PI = 2.0 * math.pi


class Source(Block):
    """Base class: output ``value`` (or the given name) = ``value(t)``, its derivatives in ``dy``."""

    output_derivative_order = 2

    def __init__(self, name: str, unit: str = "", output: str = "value") -> None:
        super().__init__(name, outputs=[Port(output, unit)])
        self.dy = [[0.0], [0.0]]

    @property
    def steady_level(self) -> float:
        raise NotImplementedError

    def value(self, t: float) -> float:
        raise NotImplementedError

    def derivatives(self, t: float) -> tuple[float, float]:
        """(d value/dt, d^2 value/dt^2) at t (s), from the right."""
        raise NotImplementedError

    def values(self, t: np.ndarray) -> np.ndarray:
        """value(t) at each time of an array."""
        return np.array([self.value(float(x)) for x in np.asarray(t)])

    def initialize(self, t0: float) -> None:
        self._output(t0)

    def step(self, t: float, h: float) -> None:
        self._output(t + h)

    def _output(self, t: float) -> None:
        self.y[0] = self.value(t)
        if self.output_derivatives_used:
            self.dy[0][0], self.dy[1][0] = self.derivatives(t)


class Constant(Source):
    def __init__(self, name: str, value: float, unit: str = "", output: str = "value") -> None:
        super().__init__(name, unit, output)
        self.level = float(value)

    @property
    def steady_level(self) -> float:
        return self.level

    def value(self, t: float) -> float:
        return self.level

    def derivatives(self, t: float) -> tuple[float, float]:
        return 0.0, 0.0


class SumOfSines(Source):
    """mean + sum_k amplitude_k sin(2 pi frequency_k t + phase_k); frequencies in Hz, phases in rad."""

    def __init__(
        self,
        name: str,
        mean: float,
        amplitudes: Sequence[float],
        frequencies: Sequence[float],
        phases: Sequence[float] | None = None,
        unit: str = "",
        output: str = "value",
    ) -> None:
        super().__init__(name, unit, output)
        phases = [0.0] * len(amplitudes) if phases is None else list(phases)
        if not len(amplitudes) == len(frequencies) == len(phases):
            raise ValueError(f"source '{name}': amplitudes, frequencies and phases need the same length")
        self.mean = float(mean)
        terms = zip(amplitudes, frequencies, phases, strict=True)
        self._terms = [(float(a), TWO_PI * float(f), float(p)) for a, f, p in terms]

    @property
    def steady_level(self) -> float:
        return self.mean

    def value(self, t: float) -> float:
        return self.mean + sum(a * math.sin(w * t + p) for a, w, p in self._terms)

    def derivatives(self, t: float) -> tuple[float, float]:
        return (
            sum(a * w * math.cos(w * t + p) for a, w, p in self._terms),
            -sum(a * w * w * math.sin(w * t + p) for a, w, p in self._terms),
        )


class Sine(SumOfSines):
    """mean + amplitude sin(2 pi frequency t + phase)."""

    def __init__(
        self,
        name: str,
        mean: float,
        amplitude: float,
        frequency: float,
        phase: float = 0.0,
        unit: str = "",
        output: str = "value",
    ) -> None:
        super().__init__(name, mean, [amplitude], [frequency], [phase], unit, output)
        self._a, self._w, self._p = self._terms[0]

    def value(self, t: float) -> float:
        return self.mean + self._a * math.sin(self._w * t + self._p)

    def derivatives(self, t: float) -> tuple[float, float]:
        a, w, phase = self._a, self._w, self._w * t + self._p
        return a * w * math.cos(phase), -a * w * w * math.sin(phase)


class Chirp(Source):
    """mean + amplitude sin(phi(t)), frequency linear from f0 at t = 0 to f1 at t = duration (Hz), f1 after."""

    def __init__(
        self,
        name: str,
        mean: float,
        amplitude: float,
        f0: float,
        f1: float,
        duration: float,
        unit: str = "",
        output: str = "value",
    ) -> None:
        super().__init__(name, unit, output)
        if not duration > 0.0:
            raise ValueError(f"source '{name}': chirp duration = {duration!r} s: allowed > 0")
        self.mean, self.amplitude, self.f0, self.f1, self.duration = mean, amplitude, f0, f1, duration
        self._rate = (f1 - f0) / duration
        self._phase_end = TWO_PI * (f0 * duration + 0.5 * self._rate * duration**2)

    @property
    def steady_level(self) -> float:
        return self.mean

    def value(self, t: float) -> float:
        return self.mean + self.amplitude * math.sin(self._phase(t))

    def derivatives(self, t: float) -> tuple[float, float]:
        # u = A sin(phi): u' = A cos(phi) phi', u'' = A (cos(phi) phi'' - sin(phi) phi'^2)
        phase = self._phase(t)
        if t < self.duration:
            rate, acceleration = TWO_PI * (self.f0 + self._rate * t), TWO_PI * self._rate
        else:
            rate, acceleration = TWO_PI * self.f1, 0.0
        a, c, s = self.amplitude, math.cos(phase), math.sin(phase)
        return a * c * rate, a * (c * acceleration - s * rate * rate)

    def _phase(self, t: float) -> float:
        """phi(t), rad: 2 pi (f0 t + rate t^2/2) up to the sweep's end, then at f1."""
        if t <= self.duration:
            return TWO_PI * (self.f0 * t + 0.5 * self._rate * t * t)
        return self._phase_end + TWO_PI * self.f1 * (t - self.duration)


class Prbs(Source):
    """mean + amplitude x(t): a maximum-length pseudo-random binary sequence, periodic.

    x takes the levels +-1 of the m-sequence of a ``register``-bit shift register
    (``scipy.signal.max_len_seq``, its standard taps, all ones to start), one level per ``clock`` seconds,
    so its period is (2^register - 1) clock; each change of level is a half-cosine ``ramp`` (s, 0 <= ramp
    <= clock; 0: a step), so that the force and its slope are continuous for ramp > 0. Before t = 0 the
    force is ``mean`` (the steady state the run starts from) and the first level is ramped to from there.
    """

    def __init__(
        self,
        name: str,
        mean: float,
        amplitude: float,
        clock: float,
        register: int,
        ramp: float = 0.0,
        unit: str = "",
        output: str = "value",
    ) -> None:
        super().__init__(name, unit, output)
        if not (math.isfinite(clock) and clock > 0.0):
            raise ValueError(f"source '{name}': prbs clock = {clock!r} s: allowed > 0")
        if not 0.0 <= ramp <= clock:
            raise ValueError(f"source '{name}': prbs ramp = {ramp!r} s: allowed 0 to the clock, {clock!r} s")
        from scipy.signal import max_len_seq  # here: only a PRBS input needs scipy in the worker

        self.mean, self.amplitude, self.clock, self.ramp = float(mean), float(amplitude), float(clock), float(ramp)
        self._levels = 2.0 * max_len_seq(int(register))[0].astype(float) - 1.0

    @property
    def period(self) -> float:
        """(2^register - 1) clock, s."""
        return self._levels.size * self.clock

    @property
    def steady_level(self) -> float:
        return self.mean

    def _transition(self, t: float) -> tuple[float, float, float]:
        """(level before, level after, time since the change, s) of the bit holding t."""
        if t < 0.0:
            return 0.0, 0.0, math.inf
        j = math.floor(t / self.clock + 1e-9)
        before = self._levels[(j - 1) % self._levels.size] if j > 0 else 0.0
        return float(before), float(self._levels[j % self._levels.size]), t - j * self.clock

    def value(self, t: float) -> float:
        before, after, since = self._transition(t)
        if since >= self.ramp:
            return self.mean + self.amplitude * after
        return self.mean + self.amplitude * (
            before + (after - before) * 0.5 * (1.0 - math.cos(math.pi * since / self.ramp))
        )

    def derivatives(self, t: float) -> tuple[float, float]:
        before, after, since = self._transition(t)
        if since >= self.ramp:
            return 0.0, 0.0
        rate, jump = math.pi / self.ramp, self.amplitude * (after - before)
        return 0.5 * jump * rate * math.sin(rate * since), 0.5 * jump * rate * rate * math.cos(rate * since)


class Steps(Source):
    """Piecewise constant: ``initial`` before times[0], values[k] from times[k] on (s, strictly increasing)."""

    def __init__(
        self,
        name: str,
        initial: float,
        times: Sequence[float],
        values: Sequence[float],
        unit: str = "",
        output: str = "value",
    ) -> None:
        super().__init__(name, unit, output)
        if len(times) != len(values):
            raise ValueError(f"source '{name}': {len(times)} step times but {len(values)} values")
        if any(b <= a for a, b in pairwise(times)):
            raise ValueError(f"source '{name}': step times must be strictly increasing, got {list(times)}")
        self.initial = float(initial)
        self._times = [float(t) for t in times]
        self._levels = [self.initial] + [float(v) for v in values]

    @property
    def steady_level(self) -> float:
        return self.initial

    def value(self, t: float) -> float:
        return self._levels[bisect.bisect_right(self._times, t)]

    def derivatives(self, t: float) -> tuple[float, float]:
        return 0.0, 0.0

    def values(self, t: np.ndarray) -> np.ndarray:
        return np.asarray(self._levels)[np.searchsorted(self._times, t, side="right")]


class Playback(Source):
    """Linear interpolation of a table (t strictly increasing, s); the end values are held outside it. A
    scenario's CSV record is read as a measurement file is, its time unit and sample interval checked
    (:func:`cosim.io.measurements.read_record`), and played back by this source."""

    def __init__(
        self, name: str, t: Sequence[float], values: Sequence[float], unit: str = "", output: str = "value"
    ) -> None:
        super().__init__(name, unit, output)
        self._t = [float(x) for x in t]
        self._v = [float(x) for x in values]
        if len(self._t) < 2 or len(self._t) != len(self._v):
            raise ValueError(f"source '{name}': playback needs >= 2 samples and as many times as values")
        if any(b <= a for a, b in pairwise(self._t)):
            raise ValueError(f"source '{name}': playback times must be strictly increasing")

    @property
    def steady_level(self) -> float:
        return float(np.mean(self._v))

    def value(self, t: float) -> float:
        ts = self._t
        k = bisect.bisect_right(ts, t)
        if k == 0:
            return self._v[0]
        if k == len(ts):
            return self._v[-1]
        w = (t - ts[k - 1]) / (ts[k] - ts[k - 1])
        return self._v[k - 1] + w * (self._v[k] - self._v[k - 1])

    def derivatives(self, t: float) -> tuple[float, float]:
        """The slope of the segment from t on (0 outside the table), no curvature."""
        ts = self._t
        k = bisect.bisect_right(ts, t)
        if k == 0 or k == len(ts):
            return 0.0, 0.0
        return (self._v[k] - self._v[k - 1]) / (ts[k] - ts[k - 1]), 0.0
