"""The wall friction mu_k from off-bottom rotation (issue 11 item 4): the contact integral against the
closed forms it must reduce to, then the estimator on the embedded ``off_bottom`` scenario (the simulator
with the paper's friction, the bit lifted off and turning at 10 then 14 rad/s), noise-free and at SNR 5."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from figures import report

from cosim.run.simulation import simulate
from cosim.scenarios.loader import load_scenario
from estimators import FrictionEstimator
from estimators.friction import contact_integral, viscous_coefficient
from estimators.reconstruction.filtering import white_noise_variance
from estimators.well import Survey

MU_K = 0.28  # the scenario's (the paper's)
#: The issue's target at SNR 5.
TARGET = 0.05
SIGNALS = ("top_torque", "top_angular_velocity", "top_force", "top_velocity")
#: Steady windows of the scenario at 10 and at 14 rad/s (its comments: after the transients).
SLOW, FAST = (20.0, 35.0), (45.0, 65.0)


def test_contact_integral_of_a_straight_hole_is_the_weight_across_it():
    """No curvature, the string at rest axially: F_N = q_b sin(theta), so S = sum r_o q_b sin(theta) L; and the
    axial force at the bit is the top force plus the buoyed weight, the survey's closed form."""
    well = load_scenario("off_bottom").well
    straight = dataclasses.replace(well, survey=Survey.from_degrees([0.0], [30.0]))
    top_force = -900e3
    s, bit_force = contact_integral(straight, top_force, 0.0, 10.0, MU_K)
    expected = sum(
        x.outer_radius * x.area * (x.density - well.mud_density) * well.gravity * 0.5 * x.length for x in well.sections
    )
    assert s == pytest.approx(expected, rel=1e-9)
    assert bit_force == pytest.approx(top_force + float(straight.gravity_load(straight.length)[0]), rel=1e-9)
    vertical = dataclasses.replace(well, survey=Survey.from_degrees([0.0], [0.0]))
    assert contact_integral(vertical, top_force, 0.0, 10.0, MU_K)[0] == pytest.approx(0.0, abs=1e-9)


def test_a_turning_string_at_rest_axially_feels_no_axial_friction():
    """v = 0: the friction is all torsional, so the axial force at the bit is the hanging balance whatever mu_k."""
    well = load_scenario("off_bottom").well
    hanging = -float(well.gravity_load(well.length)[0]) - well.bha_weight()
    free = contact_integral(well, hanging, 0.0, 10.0, 0.0)
    rough = contact_integral(well, hanging, 0.0, 10.0, MU_K)
    assert free == pytest.approx(rough, rel=1e-12)
    assert rough[1] == pytest.approx(-well.bha_weight(), rel=1e-9)


@pytest.fixture(scope="module")
def off_bottom():
    scenario = load_scenario("off_bottom")
    signals = simulate(scenario, progress=False).signals
    return scenario.well, signals


def window(t: np.ndarray, *spans: tuple[float, float]) -> np.ndarray:
    mask = np.zeros(t.size, dtype=bool)
    for start, end in spans:
        mask |= (t >= start) & (t <= end)
    return mask


def test_the_scenario_holds_the_bit_off_bottom_at_steady_speed(off_bottom):
    _, s = off_bottom
    t = s["t"]
    assert np.all(s["bit_on_bottom"][t < 5.0] == 1.0) and np.all(s["bit_on_bottom"][t > 8.0] == 0.0)
    for span, speed in ((SLOW, 10.0), (FAST, 14.0)):
        inside = window(t, span)
        assert np.max(np.abs(s["top_angular_velocity"][inside] / speed - 1)) < 0.01
        assert np.all(s["bit_velocity"][inside] < 0.0)  # rising, slowly
        assert np.all(s["bit_velocity"][inside] > -0.05)


def test_noise_free_mu_k(off_bottom):
    well, s = off_bottom
    t = s["t"]
    signals = [s[k] for k in SIGNALS]
    for span in (SLOW, FAST):
        fit = FrictionEstimator(well).fit(t, *signals, valid=window(t, span))
        report(
            f"{span}: mu_k {fit.kinetic_friction_:.5f} ({100 * (fit.kinetic_friction_ / MU_K - 1):+.3f} %), "
            f"w(L) {fit.bit_force_:.0f} N against -W_bha {-well.bha_weight():.0f} N"
        )
        # the simulator's wall torque is within 5e-4 of the soft-string integral (its steady-sliding test); the
        # windows' remaining torsional ripple and the slow rise's drag add a little more
        assert abs(fit.kinetic_friction_ / MU_K - 1) < 5e-3
        assert abs(fit.bit_force_ / well.bha_weight() + 1) < 5e-3  # the string hangs from the top: the bit is free
        assert fit.viscous_coefficient_ == viscous_coefficient(well)
    both = FrictionEstimator(well, viscous="fit").fit(t, *signals, valid=window(t, SLOW, FAST))
    report(
        f"fitted viscous torque: mu_k {both.kinetic_friction_:.5f}, c {both.viscous_coefficient_:.1f} against "
        f"the model's {viscous_coefficient(well):.1f} N m s/rad"
    )
    assert abs(both.kinetic_friction_ / MU_K - 1) < 0.02
    assert abs(both.viscous_coefficient_ / viscous_coefficient(well) - 1) < 0.1


def test_on_bottom_the_hanging_check_fails(off_bottom):
    """Drilling (the first 5 s), the string does not hang from the top: the marched bit force is far from -W_bha."""
    well, s = off_bottom
    fit = FrictionEstimator(well).fit(s["t"], *(s[k] for k in SIGNALS), valid=window(s["t"], (1.0, 4.9)))
    assert abs(fit.bit_force_ / well.bha_weight() + 1) > 0.3


def test_friction_warns_of_the_bit_on_bottom(off_bottom):
    """The warnings of the fit: none on the steady off-bottom windows; on the drilling start (the bit on bottom)
    the weight on bit the marched force implies."""
    from estimators.pipelines import friction_warnings

    well, s = off_bottom
    for span in (SLOW, FAST):
        fit = FrictionEstimator(well).fit(s["t"], *(s[k] for k in SIGNALS), valid=window(s["t"], span))
        assert friction_warnings(fit, well) == []
    drilling = FrictionEstimator(well).fit(s["t"], *(s[k] for k in SIGNALS), valid=window(s["t"], (1.0, 4.9)))
    assert any("the bit on bottom?" in w for w in friction_warnings(drilling, well))


def test_estimate_friction_prints_the_warning(off_bottom, tmp_path):
    from cli_harness import in_process

    from cosim.io.tables import write_csv

    _, s = off_bottom
    path = tmp_path / "m.csv"
    write_csv(path, {k: s[k] for k in ("t", *SIGNALS)})
    code, out, err = in_process("estimate", "friction", "off_bottom", str(path), "--window", "1", "4.9")
    assert code == 0 and "kinetic_friction" in out and "drillcosim: warning: the window's bit force" in err
    code, out, err = in_process("estimate", "friction", "off_bottom", str(path), "--window", "20", "35", "--json")
    assert code == 0 and '"warnings": []' in out and err == ""


def noisy_estimates(well, s, seeds, viscous: str) -> np.ndarray:
    t = s["t"]
    spans = (SLOW,) if viscous == "model" else (SLOW, FAST)
    out = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        noisy = [s[k] + rng.normal(0.0, np.std(s[k]) / math.sqrt(5.0), t.size) for k in SIGNALS]
        fit = FrictionEstimator(well, viscous).fit(
            t, *noisy, valid=window(t, *spans), angular_velocity_noise=white_noise_variance(noisy[1])
        )
        out.append(fit.kinetic_friction_)
    return np.array(out)


def snr_5(off_bottom, viscous: str, seeds: int) -> None:
    """SNR 5 on the four top signals (a_rms the std of each over the whole record): mu_k's mean within the
    issue's 5 %, its spread under 5 % of mu_k."""
    well, s = off_bottom
    mu = noisy_estimates(well, s, range(seeds), viscous)
    report(f"{viscous}: mu_k {mu.mean():.5f} +- {mu.std(ddof=1):.5f} ({100 * (mu.mean() / MU_K - 1):+.2f} %)")
    assert abs(mu.mean() / MU_K - 1) < TARGET
    assert mu.std(ddof=1) < TARGET * MU_K


@pytest.mark.parametrize("viscous", ["model", "fit"])
def test_snr_5(off_bottom, viscous):
    """Reduced: 10 seeds."""
    snr_5(off_bottom, viscous, 10)


@pytest.mark.slow
@pytest.mark.parametrize("viscous", ["model", "fit"])
def test_snr_5_study(off_bottom, viscous):
    """The figures of docs/studies.md: 20 seeds."""
    snr_5(off_bottom, viscous, 20)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"speed": 1.0}, "top_angular_velocity"),
        ({"viscous": "fit"}, "two or more speeds"),
        ({"viscous": "guess"}, "viscous"),
        ({"short": True}, "len(top_force)"),
    ],
)
def test_bad_input_names_the_field(off_bottom, change, message):
    well, s = off_bottom
    inside = window(s["t"], SLOW)
    signals = [s[k][inside] for k in SIGNALS]
    if "speed" in change:
        signals[1] = np.full_like(signals[1], change["speed"])  # rim speed 0.064 m/s of the pipe: below v_c
    if "short" in change:
        signals[2] = signals[2][:-1]
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        FrictionEstimator(well, change.get("viscous", "model")).fit(s["t"][inside], *signals)
