"""Algorithm 2 on both bit balances (issue 11 item 3): the joint axial-torsional fit of eps and w_f.

Exact on signals made by the two balances themselves; on the simulator's true bit signals (the paper's
well, torsion and the paper's side friction on, 10 rad/s) against the axial-only estimator of the same
runs, noise-free and with white noise at SNR 5 on the four bit signals; the valid mask; the errors.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from figures import report

from cosim.run.simulation import simulate
from cosim.scenarios.loader import paper_rocks
from estimators import JointDirectEstimator, OnlineJointDirectEstimator
from estimators.direct import DirectEstimator
from estimators.joint_direct import BIT_SIGNALS, white_bit_noise
from scenario_helpers import paper_well, small_scenario

DT = 1e-3
EPS, W_F = 57e6, 71280.0
#: The issue's target for the joint fit at SNR 5 (mean over seeds against the truth).
TARGET = 0.03


def times(n: int) -> np.ndarray:
    """n sample times (s), every DT."""
    return np.arange(n) * DT


def model_signals(well, eps: float = EPS, friction_weight: float = W_F, n: int = 8000):
    """Bit signals that obey both balances exactly: v_b and Omega_b chosen, w(t, L) and tau(t, L) from them."""
    t = times(n)
    velocity = 0.02 + 0.006 * np.sin(2 * np.pi * 1.0 * t) + 0.002 * np.sin(2 * np.pi * 2.3 * t + 1.0)
    omega = 10.0 + 0.05 * np.sin(2 * np.pi * 0.7 * t) + 0.02 * np.cos(2 * np.pi * 1.9 * t)
    d = velocity / omega
    a, bit, bha = well.bit.radius, well.bit, well.bha
    # central differences: the fit's own derivative, so the balances hold to round-off at the samples
    force = bha.mass * np.gradient(velocity, DT) - well.bha_weight() + friction_weight + a * bit.zeta * eps * d
    torque = bha.inertia * np.gradient(omega, DT) + 0.5 * a * a * eps * d + 0.5 * bit.mu_gamma * a * friction_weight
    return force, velocity, torque, omega


@pytest.mark.parametrize("torque_offset", [True, False])
def test_batch_fit_is_exact_on_the_model(torque_offset) -> None:
    well = paper_well()
    fit = JointDirectEstimator(well, edge=0.2, torque_offset=torque_offset).fit(times(8000), *model_signals(well))
    # the filter commutes with the balances only up to the central difference of a filtered signal: round-off
    assert fit.intrinsic_energy_ == pytest.approx(EPS, rel=1e-4)
    assert fit.friction_weight_ == pytest.approx(W_F, rel=1e-4)
    assert abs(fit.torque_offset_) < 1e-3 * W_F * well.bit.radius


def test_a_constant_error_of_the_bit_torque_goes_to_the_torque_offset() -> None:
    """A static error of the torque estimate (a reconstruction's wall friction) biases the fully shared fit and
    is taken by the torque balance's own constant."""
    well = paper_well()
    force, velocity, torque, omega = model_signals(well)
    shifted = (force, velocity, torque + 300.0, omega)
    free = JointDirectEstimator(well, edge=0.2).fit(times(8000), *shifted)
    shared = JointDirectEstimator(well, edge=0.2, torque_offset=False).fit(times(8000), *shifted)
    assert free.intrinsic_energy_ == pytest.approx(EPS, rel=1e-4)
    assert free.torque_offset_ == pytest.approx(300.0, rel=1e-3)  # the estimate's excess
    assert abs(shared.intrinsic_energy_ / EPS - 1) > 0.1


def test_online_fit_is_exact_on_the_model_and_sample_by_sample_equals_track() -> None:
    well = paper_well()
    signals = model_signals(well, n=6000)
    online = OnlineJointDirectEstimator(well, DT, window=4.0)
    tracked = online.track(times(6000), *signals)
    assert np.isnan(tracked[0, 0])
    assert tracked[-1, 0] == pytest.approx(EPS, rel=1e-4) and tracked[-1, 1] == pytest.approx(W_F, rel=1e-4)
    online.reset()
    last = [online.update(*sample) for sample in zip(*signals, strict=True)][-1]
    assert last == (tracked[-1, 0], tracked[-1, 1])


def test_invalid_samples_are_not_used() -> None:
    """A stick phase (Omega_b = 0, the string's torque at will) in the middle, marked invalid, changes nothing."""
    well = paper_well()
    signals = [x.copy() for x in model_signals(well, n=12000)]
    valid = np.ones(12000, dtype=bool)
    valid[5000:6000] = False
    signals[3][5000:6000] = 0.0
    signals[2][5000:6000] = 5e4
    fit = JointDirectEstimator(well, edge=0.2).fit(times(12000), *signals, valid=valid)
    assert fit.intrinsic_energy_ == pytest.approx(EPS, rel=1e-4)
    assert fit.samples_ == 12000 - 1000 - 4 * 200
    online = OnlineJointDirectEstimator(well, DT, window=4.0).track(times(12000), *signals, valid=valid)
    assert online[-1, 0] == pytest.approx(EPS, rel=1e-4)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"valid": np.ones(10, dtype=bool)}, "valid.shape"),
        ({"omega": 0.0}, "bit_angular_velocity"),
        ({"torque": np.ones(100)}, "len(bit_torque)"),
        ({"noise": "axial only"}, "torsional_noise"),
    ],
)
def test_bad_input_names_the_field(change, message) -> None:
    well = paper_well()
    force, velocity, torque, omega = model_signals(well, n=3000)
    if "omega" in change:
        omega = omega.copy()
        omega[100] = change["omega"]
    torque = change.get("torque", torque)
    axial = white_bit_noise(DT, 1e-6, 1e4) if "noise" in change else None
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        JointDirectEstimator(well).fit(
            times(3000), force, velocity, torque, omega, valid=change.get("valid"), axial_noise=axial
        )


def test_a_well_without_torsion_is_an_error() -> None:
    well = paper_well()
    axial_only = dataclasses.replace(well, bha=dataclasses.replace(well.bha, inertia=None))
    with pytest.raises(ValueError, match="bha.inertia"):
        JointDirectEstimator(axial_only).fit(times(3000), *model_signals(well, n=3000))


def simulated(rock: str, duration: float = 10.0, cells: int = 250) -> dict[str, np.ndarray]:
    """The paper's well drilling ``rock`` with torsion and the paper's side friction at 10 rad/s."""
    scenario = small_scenario(
        duration,
        cells,
        {
            "rock": {"name": rock},
            "simulation.step": DT,
            "torsion": {"enabled": True},
            "top_drive": {"speed": 10.0},
            "friction": {"static": 0.45, "kinetic": 0.28, "velocity": 0.25},
        },
    )
    return simulate(scenario, progress=False).signals


@pytest.fixture(scope="module", params=["sand", "sandstone", "granite"])
def run(request):
    return request.param, simulated(request.param)


@pytest.fixture(scope="module", params=["sand", "sandstone", "granite"])
def full_run(request):
    """The figures of docs/studies.md: 20 s at 500 cells."""
    return request.param, simulated(request.param, 20.0, 500)


def axial_only(well, signals):
    """The axial-only Algorithm 2 (:class:`estimators.direct.DirectEstimator`) at the run's mean bit speed."""
    omega = float(np.mean(signals["bit_angular_velocity"]))
    return DirectEstimator(dataclasses.replace(well, bit=dataclasses.replace(well.bit, omega=omega)))


def test_noise_free_on_the_simulators_bit_signals(run) -> None:
    rock, signals = run
    eps = paper_rocks()[rock].intrinsic_energy
    well = paper_well()
    joint = JointDirectEstimator(well).fit(signals["t"], *(signals[k] for k in BIT_SIGNALS))
    axial = axial_only(well, signals).fit(signals["t"], signals["bit_force"], signals["bit_velocity"])
    error, axial_error = joint.intrinsic_energy_ / eps - 1, axial.intrinsic_energy_ / eps - 1
    report(
        f"{rock}: joint {100 * error:+.3f} %, axial-only {100 * axial_error:+.3f} %, w_f "
        f"{100 * (joint.friction_weight_ / well.bit.friction_weight - 1):+.3f} %, torque offset "
        f"{joint.torque_offset_:.1f} N m"
    )
    assert abs(error) <= abs(axial_error) + 1e-3  # the torque adds no model error of its own
    assert abs(joint.friction_weight_ / well.bit.friction_weight - 1) < 1e-2


def noisy_estimates(well, signals, seeds) -> tuple[np.ndarray, np.ndarray]:
    """eps (Pa) of the joint and the axial-only fit on the same noisy copies of the true bit signals (SNR 5 each)."""
    clean = [signals[k] for k in BIT_SIGNALS]
    variances = [float(np.var(x)) / 5.0 for x in clean]
    axial_noise, torsional_noise = (
        white_bit_noise(DT, variances[1], variances[0]),
        white_bit_noise(DT, variances[3], variances[2]),
    )
    axial = axial_only(well, signals)
    joint, single = [], []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        noisy = [x + rng.normal(0.0, np.sqrt(v), x.size) for x, v in zip(clean, variances, strict=True)]
        joint.append(
            JointDirectEstimator(well)
            .fit(signals["t"], *noisy, axial_noise=axial_noise, torsional_noise=torsional_noise)
            .intrinsic_energy_
        )
        single.append(axial.fit(signals["t"], noisy[0], noisy[1], noise=axial_noise).intrinsic_energy_)
    return np.array(joint), np.array(single)


def snr_5_comparison(run, seeds) -> tuple[np.ndarray, np.ndarray]:
    """The two fits' eps over ``seeds``, printed, the joint mean held to the issue's 3 %."""
    rock, signals = run
    eps = paper_rocks()[rock].intrinsic_energy
    joint, single = noisy_estimates(paper_well(), signals, seeds)
    report(
        f"{rock}: joint {joint.mean() / 1e6:.3f} +- {joint.std(ddof=1) / 1e6:.3f} MPa, axial-only "
        f"{single.mean() / 1e6:.3f} +- {single.std(ddof=1) / 1e6:.3f} MPa"
    )
    assert abs(joint.mean() / eps - 1) < TARGET
    return joint, single


def test_snr_5_on_the_bit_signals(run) -> None:
    """Reduced (8 seeds): the mean within the issue's 3 %; the spreads' comparison is the slow study below."""
    snr_5_comparison(run, range(8))


@pytest.mark.slow
def test_snr_5_study(full_run) -> None:
    """40 seeds (20 s, 500 cells; docs/studies.md): the mean within 3 % and the spread below the axial-only
    fit's on the same noise."""
    joint, single = snr_5_comparison(full_run, range(40))
    assert joint.std() < single.std()


def test_online_noise_free_on_the_simulators_bit_signals(run) -> None:
    rock, signals = run
    eps = paper_rocks()[rock].intrinsic_energy
    tracked = OnlineJointDirectEstimator(paper_well(), DT, window=5.0).track(
        signals["t"], *(signals[k] for k in BIT_SIGNALS)
    )
    batch = JointDirectEstimator(paper_well()).fit(signals["t"], *(signals[k] for k in BIT_SIGNALS))
    report(
        f"{rock}: online {100 * (tracked[-1, 0] / eps - 1):+.3f} %, batch "
        f"{100 * (batch.intrinsic_energy_ / eps - 1):+.3f} %"
    )
    assert abs(tracked[-1, 0] / eps - 1) < abs(batch.intrinsic_energy_ / eps - 1) + 2e-3


def test_online_at_snr_5_on_the_simulators_bit_signals(run) -> None:
    """One noise realization at SNR 5 on the four bit signals, the two noise models given: within the 3 % of the
    noise-free track (the simulator's own error at 250 cells, +1.8 % in sand, is the noise-free tests')."""
    rock, signals = run
    eps = paper_rocks()[rock].intrinsic_energy
    clean = [signals[k] for k in BIT_SIGNALS]
    variances = [float(np.var(x)) / 5.0 for x in clean]
    rng = np.random.default_rng(0)
    noisy = [x + rng.normal(0.0, np.sqrt(v), x.size) for x, v in zip(clean, variances, strict=True)]
    online = OnlineJointDirectEstimator(
        paper_well(),
        DT,
        window=5.0,
        axial_noise=white_bit_noise(DT, variances[1], variances[0]),
        torsional_noise=white_bit_noise(DT, variances[3], variances[2]),
    )
    final = online.track(signals["t"], *noisy)[-1, 0]
    reference = OnlineJointDirectEstimator(paper_well(), DT, window=5.0).track(signals["t"], *clean)[-1, 0]
    report(f"{rock}: online at SNR 5 {100 * (final / eps - 1):+.2f} %, noise-free {100 * (reference / eps - 1):+.2f} %")
    assert abs(final / reference - 1) < TARGET
