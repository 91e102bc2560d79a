"""Our FMU against the JSV 2019 code (Aarsnes and van de Wouw) on their Coupled/ model.

The stored runs of their code (tests/data/jsv2019/, 1000, 2000 and 4000 of their cells, first-order
upwind) are compared with our FMU on the same case (tests/jsv2019.py): the same start (the steady
drilling state), the same kick (the top drive 10 % faster for 0.3 s), the same communication steps.
Their figures must converge towards ours as their grid refines.
"""

from __future__ import annotations

import importlib.util
import math

import jsv2019
import numpy as np
import pytest
from figures import report
from repo_paths import ROOT

CELLS = (1000, 2000, 4000)
RPMS = (20, 60)


@pytest.fixture(scope="module")
def records():
    return jsv2019.load_records()


@pytest.fixture(scope="module")
def fmu_with_the_regenerative_law(fmu_dir):
    missing = jsv2019.missing_variables(fmu_dir)
    if missing:
        pytest.skip(f"the FMU lacks {', '.join(missing)} (the regenerative bit law and the velocity top)")
    return fmu_dir


def test_their_runs_start_in_the_steady_drilling_state_of_the_case(records):
    """Before the kick reaches the bit (the torsional travel time L/c_t = 0.64 s) each stored run is
    the steady state jsv2019.py's constants give: V0, omega0, d = 2 pi V0/omega0 per revolution, the
    weight K_a d + W_f and torque K_t d + T_f W_f of their law (K_a = a zeta eps, K_t = a^2 eps/2,
    W_f = a l sigma, T_f = gamma mu a)."""
    omega0 = {rpm: jsv2019.top_drive_speed(rpm) for rpm in RPMS}
    assert sorted(records) == sorted((rpm, cells) for rpm in RPMS for cells in CELLS)
    for (rpm, cells), run in records.items():
        early = run["t"] < 0.3
        d = 2 * math.pi * jsv2019.HOOK_SPEED / omega0[rpm]
        wf = jsv2019.BIT_RADIUS * jsv2019.WEAR_FLAT_LENGTH * jsv2019.CONTACT_STRESS
        expected = {
            "bit_velocity": jsv2019.HOOK_SPEED,
            "bit_angular_velocity": omega0[rpm],
            "depth_of_cut": d,
            "bit_force_law": jsv2019.BIT_RADIUS * jsv2019.BIT_ZETA * jsv2019.ROCK_ENERGY * d + wf,
            "bit_torque_law": jsv2019.BIT_RADIUS**2 * jsv2019.ROCK_ENERGY / 2 * d
            + jsv2019.BIT_GEOMETRY * jsv2019.BIT_FRICTION * jsv2019.BIT_RADIUS * wf,
        }
        for name, value in expected.items():
            np.testing.assert_allclose(run[name][early], value, rtol=1e-6, err_msg=f"{rpm} rpm, {cells} cells, {name}")


def test_our_steady_drilling_state_is_theirs(records, fmu_with_the_regenerative_law):
    """Our FMU on their case starts in their steady state: the bit's speeds, weight and torque on bit
    (their law's, with our bit_geometry twice their gamma) over the first 0.3 s."""
    pairs = {
        "bit_velocity": "bit_velocity",
        "bit_angular_velocity": "bit_angular_velocity",
        "weight_on_bit": "bit_force_law",
        "torque_on_bit": "bit_torque_law",
    }
    for rpm in RPMS:
        ours = jsv2019.simulate(fmu_with_the_regenerative_law, rpm, 500, 0.3)
        theirs = records[(rpm, 1000)]
        for mine, their in pairs.items():
            np.testing.assert_allclose(ours[mine], theirs[their][0], rtol=1e-6, err_msg=f"{rpm} rpm, {mine}")


def rms_difference(ours: dict, theirs: dict, name: str, stop: float) -> float:
    """RMS of our signal minus theirs over t < stop (s) at their samples, over the std of theirs."""
    keep = theirs["t"] < stop - 1e-9
    mine = np.interp(theirs["t"][keep], ours["t"], ours[name])
    return float(np.sqrt(np.mean((mine - theirs[name][keep]) ** 2)) / np.std(theirs[name][keep]))


def extrapolated(values: list[float]) -> float:
    """The limit of a sequence at 1000, 2000, 4000 cells by its geometric remainder: f4000 - (f2000 -
    f4000) r / (1 - r), r = (f2000 - f4000) / (f1000 - f2000) the ratio of its steps: the limit if the
    steps go on shrinking by r, which steps that shrink faster leave nearer f4000. For r >= 1 (steps that
    do not shrink, equal steps to round-off included) no limit is implied: +inf, so that a bound on it
    fails."""
    f1, f2, f4 = values
    r = (f2 - f4) / (f1 - f2)
    return f4 - (f2 - f4) * r / (1 - r) if r < 1 - 1e-9 else math.inf


#: Their finest run (4000 cells) differs from ours by at most this share of the std over the first 6 s (measured
#: 0.083 at 20 rpm and 0.097 at 60 rpm; the converged model is 8 to 10 % from it, docstring below): an FMU 40 % of the
#: std away, whose differences could still fall with their refinement, fails.
FINEST_DIFFERENCE = 0.12
#: The largest ratio of successive steps (2000 -> 4000 over 1000 -> 2000 cells) at which the three differences are
#: taken as asymptotic enough to extrapolate (first order's asymptotic ratio is 1/2; 20 rpm gives 0.74, 60 rpm 0.9).
ASYMPTOTIC_RATIO = 0.8


def test_their_bit_rotation_converges_towards_ours(records, fmu_with_the_regenerative_law):
    """The bit's angular velocity over the first 6 s (the kick's torsional oscillation), ours on 8000
    cells: their run differs from it less at each refinement, their finest within FINEST_DIFFERENCE of its std,
    and, where their steps are asymptotic (ASYMPTOTIC_RATIO), the differences extrapolated to infinitely many of
    their cells (extrapolated) are under 3 % of it.

    Ours is grid-converged here (at 2000, 8000 and 16000 cells the differences to their runs agree to
    3 digits: 0.143, 0.108, 0.082 at 20 rpm, 0.154, 0.124, 0.097 at 60 rpm at their 1000, 2000, 4000
    cells); extrapolated, 0.013 and -0.14 (an RMS cannot be negative: at 60 rpm the steps shrink by 0.9, not
    yet asymptotic, and only the fall and the finest difference are held). When our torsion was first-order
    upwind on the axial grid (CFL 0.62) our 8000-cell run shared their scheme's diffusion and was 0.111, 0.070,
    0.042 from theirs (a 6 % bound at their 4000 cells held); refined to 16000 cells that scheme moved away from
    their runs (0.121, 0.082, 0.054 at 20 rpm) towards the converged one, which is 8 to 10 % of the std
    from their finest run: a tight bound on that difference alone would measure their error, not ours, and
    FINEST_DIFFERENCE only refuses an FMU far from them."""
    for rpm in RPMS:
        ours = jsv2019.simulate(fmu_with_the_regenerative_law, rpm, 8000, 6.0)
        differences = [rms_difference(ours, records[(rpm, cells)], "bit_angular_velocity", 6.0) for cells in CELLS]
        report(
            f"{rpm} rpm: RMS difference / std at their {CELLS} cells: {np.round(differences, 3)}, "
            f"extrapolated {extrapolated(differences):.3f}"
        )
        assert differences[0] > differences[1] > differences[2], differences
        assert differences[2] < FINEST_DIFFERENCE, differences
        r = (differences[1] - differences[2]) / (differences[0] - differences[1])
        if r <= ASYMPTOTIC_RATIO:  # an extrapolation of steps that shrink slowly means nothing (60 rpm: -0.14)
            assert abs(extrapolated(differences)) < 0.03, differences


def lies_beyond_their_finest(ours: float, theirs: list[float]) -> bool:
    """Whether ``ours`` lies where their refinement (values at 1000, 2000, 4000 cells) heads: for a
    monotone sequence whose steps shrink (ratio r = (f4000 - f2000)/(f2000 - f1000) < 1), beyond the
    4000-cell value on its side and at most twice the geometric remainder (f4000 - f2000) r/(1 - r)
    beyond it; for steps that do not shrink (r >= 1, not yet asymptotic: three values bound no
    remainder) beyond the 4000-cell value on its side only; for a sequence that is not monotone, within
    the range of their values. Steps that shrink more slowly than a first-order scheme's asymptotic 1/2
    are common here: a first-order scheme of ours on this case (the torsion upwind at CFL 0.62) took
    steps of 0.0090, 0.0080, 0.0060, 0.0072 1/s in the 20 rpm growth rate from 1000 to 16000 cells
    (-0.047 to -0.017 1/s), heading to our converged -0.008."""
    f1, f2, f4 = theirs
    if (f2 - f1) * (f4 - f2) <= 0:
        return min(theirs) <= ours <= max(theirs)
    ahead = (ours - f4) / (f4 - f2)
    r = (f4 - f2) / (f2 - f1)
    return ahead >= 0 and (r >= 1 or ahead <= 2 * r / (1 - r))


def test_the_judges_of_convergence_refuse_what_no_refinement_heads_to():
    """extrapolated and lies_beyond_their_finest on sequences like the stored runs' (the 20 rpm period and
    growth rate, the 60 rpm growth rate): a period of 0.01 s or a growth rate of +10 1/s beyond steps that
    shrink is refused, as is a value behind their finest, and a sequence with steps that do not shrink
    implies no limit; values within twice the geometric remainder are accepted."""
    period, growth, growing_steps = [0.8351, 0.8312, 0.8276], [-0.0656, -0.0574, -0.0511], [-0.599, -0.478, -0.347]
    assert lies_beyond_their_finest(0.8184, period) and not lies_beyond_their_finest(0.01, period)
    assert not lies_beyond_their_finest(0.8300, period)  # behind their finest
    assert lies_beyond_their_finest(-0.0400, growth) and not lies_beyond_their_finest(10.0, growth)
    assert lies_beyond_their_finest(-0.093, growing_steps) and not lies_beyond_their_finest(-0.4, growing_steps)
    assert extrapolated([0.5, 0.3, 0.1]) == math.inf and extrapolated([0.5, 0.3, 0.0]) == math.inf
    assert extrapolated([0.144, 0.108, 0.083]) == pytest.approx(0.083 - 0.025 * 0.025 / 0.036 / (1 - 0.025 / 0.036))


def test_the_first_torsional_oscillation_lies_where_their_refinement_heads(records, fmu_with_the_regenerative_law):
    """The period and the decay rate of the bit's angular velocity from 2 to 12 s, ours on 4000 cells,
    against their 1000, 2000, 4000 cells. The period lies where their refinement heads
    (lies_beyond_their_finest). The growth rate lies between their finest and 0: their first-order upwind
    scheme's numerical dissipation only adds decay, so each refinement raises it towards the model's, and
    the oscillation decays (in all of their runs and in ours). Three values give no remainder to bound it
    by: their steps shrink more slowly than geometric sequences (a first-order scheme of ours, the torsion
    upwind at CFL 0.62, took steps of 0.0090, 0.0080, 0.0060, 0.0072 1/s in the 20 rpm growth rate from
    1000 to 16000 cells, -0.047 to -0.017 1/s, heading to our converged -0.008). Measured: at 20 rpm the
    period 0.8351, 0.8312, 0.8276 s (r 0.92) and ours 0.8184 (2.6 of their last steps beyond, the bound
    23), the growth rate -0.0656, -0.0574, -0.0511 1/s and ours -0.0100; at 60 rpm the period 0.8137,
    0.8175, 0.8163 s (not monotone) and ours 0.8143, the growth rate -0.599, -0.478, -0.347 1/s and ours
    -0.093."""
    for rpm in RPMS:
        ours = jsv2019.simulate(fmu_with_the_regenerative_law, rpm, 4000, 12.0)
        *theirs, mine = [
            jsv2019.cycle(run["t"], run["bit_angular_velocity"], 2.0, 12.0)
            for run in [records[(rpm, cells)] for cells in CELLS] + [ours]
        ]
        periods, rates = [f.period for f in theirs], [f.growth_rate for f in theirs]
        report(f"{rpm} rpm, period: theirs {np.round(periods, 4)}, ours {mine.period:.4f}")
        report(f"{rpm} rpm, growth rate: theirs {np.round(rates, 4)}, ours {mine.growth_rate:.4f}")
        assert lies_beyond_their_finest(mine.period, periods), (rpm, periods, mine.period)
        assert rates[0] < rates[1] < rates[2] < mine.growth_rate < 0, (rpm, rates, mine.growth_rate)


def test_at_60_rpm_the_bit_bounces_axially_at_their_finest_grid_as_in_ours(records, fmu_with_the_regenerative_law):
    """Over 60-80 s at 60 rpm: their steady drilling decays at 1000 cells, but the axial vibration grows
    with their refinement into the bit stopping and leaving again each cycle at 4000 cells (amplitude
    above the mean speed V0); ours, on 1000 cells, bounces too, with an amplitude within a factor 2."""
    amplitudes = [
        jsv2019.cycle(records[(60, cells)]["t"], records[(60, cells)]["bit_velocity"], 60.0).amplitude
        for cells in CELLS
    ]
    ours = jsv2019.simulate(fmu_with_the_regenerative_law, 60, 1000, 80.0)
    mine = jsv2019.cycle(ours["t"], ours["bit_velocity"], 60.0).amplitude
    report(f"bit velocity amplitude (m/s): theirs {amplitudes}, ours {mine:.3e}")
    assert amplitudes[0] < amplitudes[1] < amplitudes[2]
    assert amplitudes[0] < 0.01 * jsv2019.HOOK_SPEED < jsv2019.HOOK_SPEED < amplitudes[2]
    assert jsv2019.HOOK_SPEED < mine and 0.5 < mine / amplitudes[2] < 2


def test_the_benchmark_prints_their_runs_and_ours(fmu_with_the_regenerative_law, capsys):
    """benchmarks/bench_jsv2019.py: for each speed and window, a header, their three grids and ours."""
    spec = importlib.util.spec_from_file_location("bench_jsv2019", ROOT / "benchmarks" / "bench_jsv2019.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    bench.main(["--cells", "200"])
    lines = capsys.readouterr().out.splitlines()
    titles = [line for line in lines if " rpm, V0 = 30 m/h, figures over t = " in line]
    assert len(titles) == 2 * len(RPMS) and len(lines) == len(titles) * (2 + len(CELLS) + 1)
    assert sum(line.startswith("our FMU, 200 cells") for line in lines) == len(titles)
    assert sum(line.startswith("JSV 2019, ") for line in lines) == len(titles) * len(CELLS)
