"""Records quantised by their sensor: the step of a record's values, and the record dequantised.

A rig's sensor writes its values in steps of its resolution q (a hook load in steps of 0.1 klbf, 445 N, or a
converter's least significant bit). The error it leaves, within +-q/2 of the value, follows the signal: where the
signal moves by less than a step between samples (a 4 kN swing at 1 Hz sampled at 1 kHz moves 25 N a sample) it is
a slow sawtooth, not white noise. The spectral Wiener smoother's flatness test rightly does not take it for white
noise, and the reconstruction then carries it to the bit as it would white noise of the same variance q^2/12 left
unsmoothed: on the default scenario's first 20 s a hook load in steps of 500 N (an error of 138 N rms, a sixteenth
of the force's swing) gave the bit force at Q_ac 12.0 dB; on a 30 s record of the paper's well at 100 cells, 9.5 dB,
where white noise of the same 144 N, smoothed, gave 28 dB.

Dequantisation (:func:`dequantised`) is the consistent reconstruction of a quantised record: of the signals that the
sensor would have written as the record (each sample within +-q/2 of its recorded value) it seeks one the smoother
leaves as it is, by alternating projections from the record: the spectral Wiener smoother at the noise level q^2/12
(:func:`estimators.reconstruction.filtering.spectral_wiener`), then each sample put back into its cell (clipped to
+-q/2 of the record). Every iterate is a record the sensor could have written: the result is never further than a
half step from the data, whatever the signal. It is applied only where the step is the record's largest error: a
step above the record's resolution floor (:func:`estimators.reconstruction.filtering.resolution_floor`: a 16-bit
sensor's finer steps are left as they are), in a record without white noise above the step's own q^2/12 (noise that
large spreads the error over the cells, and the Wiener smoother removes both), and kept only if it leaves the
record as a quantisation error would, by a variance of at most q^2/12 (an error uniform over a cell, as a signal
moving through the cells leaves: 0.89-0.96 of it on the default scenario's hook load and hook speed in steps of 100
N to 2 kN and 1 mm/s). A record that holds its levels between jumps (the calibration's PRBS drive of the hook
load, constant between its switches) keeps an error constant between them, which the reconstruction carries as a
slow offset; there the smoother's prior is wrong at the jumps, the result leaves the record by 1.4-1.9 times q^2/12,
and the record is kept as it is (dequantised it lost 9 dB of Q_ac on the bit force in steps of 500 N). A record that
holds set levels and changes them rarely (a top-drive speed stepped from one setpoint to another, an imposed hook
speed) lies on a lattice too, trivially: its steps are multiples of the smallest. It is no sensor's rounding but the
signal itself, exact; the smoother rounds its jumps off, within +-q/2 of the record near each jump only, and leaves
it by 0.02-0.08 of q^2/12 (the JSV 2019 runs' top-drive speed, 10 % faster for its first 0.3 s; a staircase of
setpoints), where a quantised record moving through its cells is left by 0.60-0.96 of it (the default scenario's
hook load in steps of 100 N to 8 kN, two to hundreds of levels, and its hook speed in steps of 1 and 3 mm/s). So
the result is also kept only if it leaves the record by at least :data:`MIN_ERROR_SHARE` of q^2/12: dequantised, the
JSV 2019 top-drive speed put the reconstructed bit torque 0.33 of its standard deviation off their record, against
0.06 as recorded.
"""

from __future__ import annotations

import numpy as np

from estimators.reconstruction.filtering import resolution_floor, spectral_wiener, white_noise_variance

#: Alternating projections of :func:`dequantised`: on the default scenario's record in steps of 500 N the bit force
#: reached Q_ac 24.3 dB after 30, 25.7 after 60 and 25.4 after 120 (steps of 2000 N: 8.1, 10.4, 12.9 dB, from -0.7);
#: 60 cost 0.2 s for 30 s sampled at 1 kHz.
DEQUANTISE_ITERATIONS = 60
#: The values of a quantised record are whole multiples of its step apart to this fraction of the step (their
#: round-off when written in decimal and read back is far below it; a record that is not quantised has differences
#: that are no multiples of its smallest one at all).
LATTICE_TOLERANCE = 1e-6
#: Dequantised only if the record's white-noise level is at most this many times the step's q^2/12: above it the
#: noise is the larger error (a white floor from the quantisation error itself, of a noisy signal, is q^2/12).
NOISE_TO_STEP = 2.0
#: Kept only if the dequantised record leaves the recorded one by at least this share of q^2/12 (the variance of an
#: error uniform over a cell): below it the record holds set levels between rare jumps (module docstring; measured
#: 0.02-0.08 on setpoints, 0.60-0.96 on quantised records).
MIN_ERROR_SHARE = 0.25


def quantisation_step(signal: np.ndarray) -> float:
    """The step q (the signal's unit) of a record whose values lie on a lattice offset + k q: the smallest non-zero
    difference of consecutive samples, when every difference is a whole multiple of it (to
    :data:`LATTICE_TOLERANCE` of q) and q^2/12 lies above the record's
    :func:`~estimators.reconstruction.filtering.resolution_floor`; 0 otherwise (a record that is not quantised,
    or finely enough to count as its resolution, or constant)."""
    signal = np.asarray(signal, dtype=float)
    steps = np.abs(np.diff(signal))
    steps = steps[steps > 0.0]
    if steps.size == 0:
        return 0.0
    q = float(np.min(steps))
    multiples = steps / q
    if np.max(np.abs(multiples - np.round(multiples))) > LATTICE_TOLERANCE:
        return 0.0
    return q if q * q / 12.0 > resolution_floor(signal) else 0.0


def dequantised(signal: np.ndarray, dt: float, iterations: int = DEQUANTISE_ITERATIONS) -> np.ndarray:
    """``signal`` (sampled every ``dt`` s) dequantised by alternating projections (module docstring), if it is
    quantised (:func:`quantisation_step`), holds no white noise above :data:`NOISE_TO_STEP` times the step's
    q^2/12, and the result takes the record's error for a quantisation error: it leaves the record by no more than
    an error uniform over a cell would (variance q^2/12) and by at least :data:`MIN_ERROR_SHARE` of that (less: a
    record of set levels, exact between its jumps); else ``signal`` itself. The result lies within q/2 of the record
    at every sample."""
    signal = np.asarray(signal, dtype=float)
    q = quantisation_step(signal)
    if q == 0.0:
        return signal
    level = q * q / 12.0  # the variance of an error uniform over a cell
    if white_noise_variance(signal) > NOISE_TO_STEP * level:
        return signal
    low, high = signal - 0.5 * q, signal + 0.5 * q

    def noise_power(size: int) -> np.ndarray:
        return np.full(size // 2 + 1, level)

    estimate = signal
    for _ in range(iterations):
        estimate = np.clip(spectral_wiener(estimate, noise_power, dt), low, high)
    return estimate if MIN_ERROR_SHARE * level <= np.var(signal - estimate) <= level else signal
