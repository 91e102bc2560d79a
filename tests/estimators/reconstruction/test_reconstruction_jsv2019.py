"""The reconstruction on records another code made: the JSV 2019 runs (tests/data/jsv2019/, Aarsnes and van de
Wouw's MATLAB code in Octave, first-order upwind on 1000, 2000 and 4000 cells of one 2000 m pipe; their README
gives the provenance and licence).

Their records are what a rig's would be to the estimators: another model's numbers (their bit law with its
delay and stick, a massless bit), single precision, sampled every 6 ms (166.7 Hz), the top speeds imposed (the
hook speed constant, the top drive 10 % faster for the first 0.3 s). From their top force and top torque and
those speeds the bit force, bit velocity, bit torque and bit angular velocity are reconstructed (tests/jsv2019.py's
well) and compared with their bit signals after the first 10 s.

What the comparison can show: the reconstruction is exact for the wave equations, their code is not. Its
error is the mean offset of its steady state from the equations' (first order in their cells: it halves
with each doubling) plus a first-order error of the vibration. The estimates must converge to their
record as their grid refines, and to the equations' solution that their runs converge to.
"""

from __future__ import annotations

import jsv2019
import numpy as np
import pytest
from figures import report

from estimators.reconstruction import reconstruct_bit

CELLS = (1000, 2000, 4000)
RPMS = (20, 60)
SIGNALS = ("bit_velocity", "bit_force", "bit_angular_velocity", "bit_torque")
#: The start of the judged window (s): past the kick's transient (their runs are 80 s long).
SETTLED = 10.0
#: The mean offset of an estimate from their record halves with each doubling of their cells (first order): measured
#: 1.99-2.02 by both methods, but 1.76-1.89 from 2000 to 4000 cells at 60 rpm, where their vibration differs from
#: grid to grid (it dies out at 1000 cells, grows slowly at 2000, is a limit cycle 30 times larger at 4000:
#: docs/jsv2019.md) and the offset is a mean over it: the ratios allowed.
FIRST_ORDER = (1.7, 2.3)
#: At 20 rpm, where their three grids do the same (the kick's vibration dies out): the offset their grid would
#: leave at infinitely many cells (Richardson: 2 offset(4000) - offset(2000)) as a share of offset(4000), what the
#: estimate itself is off the equations' solution. Measured 0.0000-0.0005 by characteristics and 0.002-0.02 by
#: backstepping (the static error of its 500 kernel cells: test_a_constant_hook_speed_reaches_the_bit).
LIMIT_SHARE = 0.05
#: The static error allowed of a constant hook speed carried to the bit, as a share of it: measured 1.1e-6 by
#: backstepping at 6 ms, 2.4e-6 at 1 ms (its kernel grid's), 4e-15 by characteristics; before Gregory's end
#: corrections of its integrals, backstepping's 2.7e-4 and 9.6e-6.
STATIC_ERROR = 5e-6


def reconstructed(run: dict[str, np.ndarray], rpm: int, **options):
    """The bit estimates of one stored run at ``rpm`` from its top force and torque and the speeds it imposed."""
    velocity, angular_velocity = jsv2019.recorded_top_speeds(rpm, run["t"])
    return reconstruct_bit(
        jsv2019.reconstruction_well(rpm),
        run["t"],
        run["top_force"],
        velocity,
        top_torque=run["top_torque"],
        top_angular_velocity=angular_velocity,
        **options,
    )


@pytest.fixture(scope="module")
def estimates():
    """(rpm, cells, method) -> (their record on the estimate's window, the estimate) of every stored run, by the
    default reconstruction (backstepping, the Wiener smoother) and by the characteristics."""
    out = {}
    for (rpm, cells), run in jsv2019.load_records().items():
        for method in ("backstepping", "characteristics"):
            e = reconstructed(run, rpm, method=method)
            late = e.t > SETTLED
            at = np.searchsorted(run["t"], e.t[late] - 1e-9)
            truth = {name: run[name][at] for name in SIGNALS}
            out[rpm, cells, method] = truth, {name: getattr(e, name)[late] for name in SIGNALS}
    return out


def offsets(estimates, rpm: int, method: str) -> dict[str, np.ndarray]:
    """The mean of estimate - record of each signal (its unit) at each of their grids."""
    return {
        name: np.array(
            [np.mean(estimates[rpm, c, method][1][name] - estimates[rpm, c, method][0][name]) for c in CELLS]
        )
        for name in SIGNALS
    }


@pytest.mark.parametrize("rpm", RPMS)
def test_the_estimates_offsets_from_their_record_halve_as_their_grid_refines(estimates, rpm):
    for method in ("backstepping", "characteristics"):
        table = offsets(estimates, rpm, method)
        report(
            f"{rpm} rpm, {method}: mean offset at {CELLS} cells", {k: np.round(v, 9).tolist() for k, v in table.items()}
        )
        for name, offset in table.items():
            ratios = offset[:-1] / offset[1:]
            assert np.all((FIRST_ORDER[0] <= ratios) & (ratios <= FIRST_ORDER[1])), (method, name, ratios)
            if rpm == 20:
                limit = 2 * offset[-1] - offset[-2]
                assert abs(limit) <= LIMIT_SHARE * abs(offset[-1]), (method, name, offset)


@pytest.mark.parametrize("dt", [6e-3, 1e-3])
def test_a_constant_hook_speed_reaches_the_bit(dt):
    """Their pipe's steady state: a constant hook speed V0 under a constant hook load is the bit velocity, by either
    method, to STATIC_ERROR of V0, at their records' 6 ms and at 1 ms."""
    t = np.arange(round(8.0 / dt)) * dt
    for method in ("backstepping", "characteristics"):
        e = reconstruct_bit(
            jsv2019.reconstruction_well(20),
            t,
            np.full(t.size, 1e5),
            np.full(t.size, jsv2019.HOOK_SPEED),
            method=method,
            smoother=None,
        )
        error = np.max(np.abs(e.bit_velocity / jsv2019.HOOK_SPEED - 1))
        report(f"{dt * 1e3:g} ms, {method}: the bit velocity / V0 - 1 up to {error:.2e}")
        assert error <= STATIC_ERROR


def test_the_vibration_converges_to_their_record(estimates):
    """The error of the estimates once their mean offset is taken off, rms over the record's std: first order
    in their cells at 20 rpm, where their three grids do the same (measured 0.0067, 0.0034, 0.0017 of the std on
    the bit velocity), and small at their finest grid at both speeds (at most 0.045: their 60 rpm vibration
    differs from grid to grid, a 38 N swing of the bit force at 2000 cells, 1 kN at 4000)."""
    for method in ("backstepping", "characteristics"):
        for rpm in RPMS:
            table = {}
            for name in SIGNALS:
                errors = []
                for cells in CELLS:
                    truth, estimate = estimates[rpm, cells, method]
                    errors.append(np.std(estimate[name] - truth[name]) / np.std(truth[name]))
                table[name] = np.array(errors)
            report(
                f"{rpm} rpm, {method}: rms error after the offset / std",
                {k: v.round(5).tolist() for k, v in table.items()},
            )
            for name, errors in table.items():
                assert errors[-1] <= 0.05, (method, rpm, name, errors)
                if rpm == 20:
                    assert np.all(errors[:-1] / errors[1:] >= 1.6), (method, name, errors)


def test_the_smoother_and_the_dequantisation_leave_their_clean_record_alone(estimates):
    """Their record holds no white noise and their top-drive speed is a setpoint, not a sensor's rounding: the
    default reconstruction (the Wiener smoother, the dequantisation) gives the unsmoothed estimates to the last
    bit. Before the dequantisation told set levels from a quantised record, it rounded the kick off and put the
    bit torque 0.33 of its std off their record at 20 rpm and 4000 cells, against 0.06."""
    bare = reconstructed(jsv2019.load_records()[20, 4000], 20, smoother=None)
    truth, default = estimates[20, 4000, "backstepping"]
    late = bare.t > SETTLED
    for name in SIGNALS:
        np.testing.assert_array_equal(default[name], getattr(bare, name)[late])
