"""FMI 2 input interpolation (canInterpolateInputs, fmi2SetRealInputDerivatives).

The input of a communication step from t_c is the polynomial u(t_c) + u'(t_c)(t - t_c)
[+ u''(t_c)/2 (t - t_c)^2]; each internal step takes it at its new time (model.c).
The reference driven by the continuous input is the same scheme with one communication
step per internal step and the input of each step set to its value at the step's end
(``lookahead_run``): it samples the continuous input exactly where the scheme applies
it, so its difference from a run at a communication step h is the error of the input
the FMU was given, nothing else (both runs share the grid and its discretization). That
error at a grid time t_k + dt, from the last communication point t_c before it, is the
Taylor remainder of order p + 1 of u over delta = t_k + dt - t_c in (0, h]: it falls like
h^(p+1) (held input: p = 0). The fitted slope over h = 1, 0.5, 0.25 ms is p + 1 less
the drift of the sampling pattern's moment E[(delta/h)^(p+1)] between those steps (dt is
25/32 ms here, so delta/h takes 32, 16, 8 values: at most 0.13 in the slope), hence the
tolerance 0.25.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from figures import report
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

from fmu_harness import lookahead_run, open_slave, run

MEAN, AMPLITUDE, FREQUENCY = -855e3, 4e3, 1.0  # N, N, Hz: the default scenario's top force
OMEGA = 2 * math.pi * FREQUENCY
DURATION, SETTLED = 3.0, 1.0  # s: run, and start of the compared window (after the travel time)
STEPS = (1e-3, 5e-4, 2.5e-4)  # s
OUTPUTS = ("bit_force", "top_force_applied")


def force(t: float) -> float:
    return MEAN + AMPLITUDE * math.sin(OMEGA * t)


def derivatives(order: int):
    def of(t: float) -> list[float]:
        d = [AMPLITUDE * OMEGA * math.cos(OMEGA * t), -AMPLITUDE * OMEGA**2 * math.sin(OMEGA * t)]
        return d[:order]

    return of


@pytest.fixture(scope="module")
def reference(fmu_dir):
    """Bit force at the grid times of the scheme driven by the continuous input."""
    rows = lookahead_run(open_slave(fmu_dir), force, DURATION, outputs=("bit_force",))
    return rows[:, 0], rows[:, 1]


@pytest.fixture(scope="module")
def errors(fmu_dir, reference):
    """(order, h) -> (rms error of the bit force / std of the reference on the window,
    rms of the error's second difference (N), max |top_force_applied - u(t)| (N))."""
    t_ref, bit_ref = reference
    out = {}
    for order in (0, 1, 2):
        for h in STEPS:
            rows = run(
                open_slave(fmu_dir),
                force,
                DURATION,
                h,
                outputs=OUTPUTS,
                derivatives=derivatives(order) if order else None,
            )
            t, bit, applied = rows[:, 0], rows[:, 1], rows[:, 2]
            # The FMU's outputs between grid times are linear between them: so is the reference's.
            error = (bit - np.interp(t, t_ref, bit_ref))[t > SETTLED]
            std = np.std(np.interp(t[t > SETTLED], t_ref, bit_ref))
            out[order, h] = (
                np.sqrt(np.mean(error**2)) / std,
                np.sqrt(np.mean(np.diff(error, 2) ** 2)),
                np.max(np.abs(applied - np.vectorize(force)(t))),
            )
    for (order, h), (relative, jitter, applied) in out.items():
        report(
            f"order {order}, h = {h * 1e3:g} ms: bit force error {relative:.3e} of its std, "
            f"jitter {jitter:.3g} N, top_force_applied error {applied:.3g} N"
        )
    return out


def test_model_description_says_inputs_can_be_interpolated(fmu_path):
    assert read_model_description(str(fmu_path)).coSimulation.canInterpolateInputs


@pytest.mark.parametrize("order", [0, 1, 2])
def test_bit_force_error_falls_at_order_p_plus_1_in_the_step(errors, order):
    e = [errors[order, h][0] for h in STEPS]
    slope = math.log(e[0] / e[-1]) / math.log(STEPS[0] / STEPS[-1])
    assert slope == pytest.approx(order + 1, abs=0.25)


def test_first_order_derivatives_remove_the_error_and_the_jitter_at_1_ms(errors):
    held, first = errors[0, 1e-3], errors[1, 1e-3]
    # The input error drops from u' delta to u'' delta^2 / 2, by about omega h / 2 = 3e-3
    # for a sine; within a factor 5 of that for the error and its step-to-step jitter.
    bound = 5 * OMEGA * 1e-3 / 2
    assert first[0] < bound * held[0]
    assert first[1] < bound * held[1]


@pytest.mark.parametrize("order", [0, 1, 2])
def test_top_force_applied_is_the_input_polynomial_at_the_communication_point(errors, order):
    for h in STEPS:
        # Taylor remainder of a sine: at most A omega^(p+1) h^(p+1) / (p+1)!, nearly reached
        # at the sine's extremes.
        remainder = AMPLITUDE * (OMEGA * h) ** (order + 1) / math.factorial(order + 1)
        assert 0.9 * remainder < errors[order, h][2] < 1.0001 * remainder


def test_ramp_with_its_slope_matches_the_continuous_input_to_round_off(fmu_dir):
    slope = 2e5  # N/s

    def ramp(t):
        return MEAN + slope * t

    reference = lookahead_run(open_slave(fmu_dir), ramp, 0.6, outputs=("bit_force", "top_velocity"))
    rows = run(
        open_slave(fmu_dir), ramp, 0.6, 1e-3, outputs=("bit_force", "top_velocity"), derivatives=lambda t: [slope]
    )
    for k, scale in ((1, 1e5), (2, 1e-2)):
        expected = np.interp(rows[:, 0], reference[:, 0], reference[:, k])
        np.testing.assert_allclose(rows[:, k], expected, rtol=0, atol=1e-9 * scale)


def test_set_real_resets_the_derivatives_and_the_polynomial_continues_otherwise(fmu_dir):
    slave = open_slave(fmu_dir)
    vr = [slave.vr["top_force"]]
    slave.fmu.setReal(vr, [MEAN])
    slave.fmu.setRealInputDerivatives(vr * 2, [1, 2], [1e4, 2e6])
    slave.fmu.doStep(0.0, 1e-3)
    (applied,) = slave.get("top_force_applied")
    assert applied == pytest.approx(MEAN + 1e4 * 1e-3 + 1e6 * 1e-6, rel=1e-15)
    slave.fmu.doStep(1e-3, 1e-3)  # nothing set: the polynomial goes on
    (applied,) = slave.get("top_force_applied")
    assert applied == pytest.approx(MEAN + 1e4 * 2e-3 + 1e6 * 4e-6, rel=1e-15)
    slave.fmu.setRealInputDerivatives(vr, [1], [-3e4])  # re-anchored at 2 ms, u'' kept
    slave.fmu.doStep(2e-3, 1e-3)
    (applied,) = slave.get("top_force_applied")
    assert applied == pytest.approx(MEAN + 1e4 * 2e-3 + 1e6 * 4e-6 - 3e4 * 1e-3 + 1e6 * 1e-6, rel=1e-15)
    slave.fmu.setReal(vr, [MEAN])  # a new value without derivatives: held
    slave.fmu.doStep(3e-3, 1e-3)
    assert slave.get("top_force_applied") == [MEAN]


BAD_DERIVATIVES = [
    ("top_force", 3, 1.0, "order = 3 for top_force is not supported (allowed: 1 to 2)"),
    ("top_force", 0, 1.0, "order = 0 for top_force is not supported"),
    ("bit_force", 1, 1.0, "bit_force is not an input"),
    ("bha_mass", 1, 1.0, "bha_mass is not an input"),
    ("top_force", 1, math.nan, "derivative of order 1 of top_force = nan (allowed: a finite number)"),
]


@pytest.mark.parametrize(
    "name, order, value, message", BAD_DERIVATIVES, ids=[f"{n}-{o}-{v}" for n, o, v, _ in BAD_DERIVATIVES]
)
def test_bad_derivative_is_refused_with_a_message(fmu_dir, name, order, value, message):
    slave = open_slave(fmu_dir)
    with pytest.raises(FMICallException):
        slave.fmu.setRealInputDerivatives([slave.vr[name]], [order], [value])
    assert message in slave.errors()


def test_derivatives_out_of_order_are_refused(fmu_dir):
    slave = open_slave(fmu_dir)
    slave.fmu.terminate()
    with pytest.raises(FMICallException):
        slave.fmu.setRealInputDerivatives([slave.vr["top_force"]], [1], [1.0])
    assert "fmi2SetRealInputDerivatives must not be called in state 'terminated'" in slave.errors()


def test_extrapolated_input_out_of_range_fails_the_step_with_its_time(fmu_dir):
    slave = open_slave(fmu_dir)
    vr = [slave.vr["bit_omega"]]
    slave.fmu.setRealInputDerivatives(vr, [1], [-1e4])  # 5 rad/s falls through 0 within 1 ms
    with pytest.raises(FMICallException):
        slave.fmu.doStep(0.0, 1e-3)
    assert "fmi2DoStep: invalid input at t = " in slave.errors()
    assert "bit_omega = " in slave.errors()


def test_derivatives_are_part_of_the_fmu_state(fmu_dir):
    slave = open_slave(fmu_dir)
    slave.fmu.setRealInputDerivatives([slave.vr["top_force"]], [1], [5e4])
    state = slave.fmu.getFMUState()
    replays = []
    for _ in range(2):
        slave.fmu.setFMUState(state)
        for k in range(10):
            slave.fmu.doStep(k * 1e-3, 1e-3)
        replays.append(slave.get(*OUTPUTS))
    slave.fmu.freeFMUState(state)
    assert replays[0] == replays[1]
    assert replays[0][1] == pytest.approx(MEAN + 5e4 * 1e-2, rel=1e-15)
