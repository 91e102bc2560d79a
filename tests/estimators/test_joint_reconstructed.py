"""The joint axial-torsional Algorithm 2 on reconstructed bit signals (issue 11, item 3's target).

The issue's target: SNR 5 on the four top signals (top force, velocity, torque, angular velocity), the paper's
well with torsion, top drive at 10 rad/s: eps from the joint fit within 3 % of the truth in sand, sandstone and
granite (11, 57, 175 MPa), with a std below the axial-only direct estimator's on the same runs. The four bit
signals are reconstructed from the noisy top ones by the linear characteristics (no Wiener smoother), with the
wall's friction when the well has it (its valid mask, the marching's noise linearized about steady sliding),
and both fits take the reconstruction's noise models out (errors in variables). One noise-free FMU run per
rock; the seeds draw the noise (docs/studies.md).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from figures import report

from cosim.run.simulation import simulate
from cosim.scenarios.loader import paper_rocks
from estimators.pipelines import estimate_direct, estimate_reconstructed_joint, linear_options
from estimators.reconstruction import BitReconstructor
from scenario_helpers import small_scenario

DT = 1e-3
SNR = 5.0
#: The issue's target: the joint mean within 3 % of the truth.
TARGET = 0.03
TOP = ("top_force", "top_velocity", "top_torque", "top_angular_velocity")
PAPER_FRICTION = {"static": 0.45, "kinetic": 0.28, "velocity": 0.25}
NO_FRICTION = {"static": 0.0, "kinetic": 0.0, "velocity": 0.25}


def scenario(rock: str, duration: float, cells: int, friction: dict):
    return small_scenario(
        duration,
        cells,
        {
            "rock": {"name": rock},
            "simulation.step": DT,
            "torsion": {"enabled": True},
            "top_drive": {"speed": 10.0},
            "friction": friction,
        },
    )


def simulated(rock: str, duration: float, cells: int, friction: dict):
    """(well, the noise-free signals) of the paper's well drilling ``rock`` with torsion at 10 rad/s."""
    sc = scenario(rock, duration, cells, friction)
    return sc.well, simulate(sc, progress=False).signals


def fits(well, signals, seeds) -> tuple[np.ndarray, np.ndarray]:
    """eps (Pa) of the joint and the axial-only fit on the same reconstructions, white noise at SNR 5 (42) on each
    top signal (sigma^2 = its variance / 5), one draw per seed (None: noise-free)."""
    t = signals["t"]
    reconstructor = BitReconstructor(well, **linear_options({"method": "characteristics", "torsion": True})).fit(t)
    sigma = {name: float(np.std(signals[name])) / np.sqrt(SNR) for name in TOP}
    joint, axial = [], []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        top = [signals[name] + (0.0 if seed is None else rng.normal(0.0, sigma[name], t.size)) for name in TOP]
        bit = reconstructor.reconstruct(t, *top)
        joint.append(estimate_reconstructed_joint(well, bit).intrinsic_energy)
        axial.append(estimate_direct(well, bit).intrinsic_energy)
    return np.array(joint), np.array(axial)


def summary(rock: str, joint: np.ndarray, axial: np.ndarray) -> str:
    """Mean +- std (over the seeds) of both fits, MPa, and the means' errors."""
    eps = paper_rocks()[rock].intrinsic_energy

    def figure(x: np.ndarray) -> str:
        spread = f" +- {x.std(ddof=1) / 1e6:.3f}" if x.size > 1 else ""
        return f"{x.mean() / 1e6:.3f}{spread} MPa ({100 * (x.mean() / eps - 1):+.2f} %)"

    return f"{rock}: joint {figure(joint)}, axial-only {figure(axial)}"


@pytest.fixture(scope="module")
def short_runs():
    """Sandstone, 10 s at 250 cells, without and with the paper's side friction."""
    return {
        name: simulated("sandstone", 10.0, 250, friction)
        for name, friction in (("free", NO_FRICTION), ("friction", PAPER_FRICTION))
    }


@pytest.mark.parametrize("case", ["free", "friction"])
def test_noise_free_reconstructed(short_runs, case) -> None:
    """Noise-free, the whole chain (reconstruction, joint fit) is within the target a fortiori."""
    well, signals = short_runs[case]
    joint, axial = fits(well, signals, [None])
    report(summary("sandstone", joint, axial))
    assert abs(joint[0] / paper_rocks()["sandstone"].intrinsic_energy - 1) < TARGET


def test_snr_5_reduced(short_runs) -> None:
    """Reduced (sandstone, 10 s, 250 cells, 4 seeds, no side friction): the joint mean within the target."""
    well, signals = short_runs["free"]
    joint, axial = fits(well, signals, range(4))
    report(summary("sandstone", joint, axial))
    assert abs(joint.mean() / paper_rocks()["sandstone"].intrinsic_energy - 1) < TARGET


ROCKS = ["sand", "sandstone", "granite"]


@pytest.mark.slow
@pytest.mark.parametrize("rock", ROCKS)
def test_snr_5_study_without_side_friction(rock) -> None:
    """The issue's target, 20 seeds, 20 s at 500 cells, torsion without side friction (docs/studies.md)."""
    well, signals = simulated(rock, 20.0, 500, NO_FRICTION)
    joint, axial = fits(well, signals, range(20))
    report(summary(rock, joint, axial))
    assert abs(joint.mean() / paper_rocks()[rock].intrinsic_energy - 1) < TARGET
    assert joint.std() < axial.std()


def test_the_noise_model_with_friction_matches_monte_carlo(short_runs) -> None:
    """The marching with the wall's friction linearized about steady sliding (its four-channel noise model)
    against the noise it actually puts into the bit signals: the covariance, after the fits' 10 Hz low-pass, of
    the difference of noisy and noise-free reconstructions (4 draws). The frictionless string's model misses the
    friction's damping, which the marching undoes, amplifying the noise."""
    from scipy.signal import butter, sosfiltfilt, sosfreqz

    from estimators.reconstruction.noise import TopNoise

    well, signals = short_runs["friction"]
    t = signals["t"]
    reconstructor = BitReconstructor(well, method="characteristics", smoother=None, torsion=True).fit(t)
    clean = reconstructor.reconstruct(t, *(signals[name] for name in TOP))
    sigma = {name: float(np.std(signals[name])) / np.sqrt(SNR) for name in TOP}
    sos = butter(2, 10.0, fs=1.0 / DT, output="sos")
    rng = np.random.default_rng(1)
    errors = []
    for _ in range(4):
        noisy = reconstructor.reconstruct(t, *(signals[name] + rng.normal(0.0, sigma[name], t.size) for name in TOP))
        errors.append(
            [
                getattr(noisy, k) - getattr(clean, k)
                for k in ("bit_velocity", "bit_force", "bit_angular_velocity", "bit_torque")
            ]
        )
    samples = sosfiltfilt(sos, np.array(errors), axis=-1).transpose(1, 0, 2).reshape(4, -1)
    measured = samples @ samples.T / samples.shape[1]
    steady = tuple(float(np.mean(signals[name])) for name in ("top_velocity", "top_force", "top_angular_velocity"))

    def lowpass(channels: int):
        return lambda f: np.eye(channels)[:, :, None] * (np.abs(sosfreqz(sos, worN=f, fs=1.0 / DT)[1]) ** 2)[None, None]

    axial_top = TopNoise(sigma["top_velocity"] ** 2, sigma["top_force"] ** 2)
    model = reconstructor.joint_noise(
        axial_top, TopNoise(sigma["top_angular_velocity"] ** 2, sigma["top_torque"] ** 2), steady
    ).then(lowpass(4), 200)
    model = model.covariance()
    report("measured", np.diag(measured), "model", np.diag(model))
    # 4 draws of 10 s of 10 Hz noise: ~800 independent samples, a variance known to sqrt(2 / 800) = 5 % and a
    # correlation to 1 / sqrt(800) = 0.035: 3 of each
    np.testing.assert_allclose(np.diag(model), np.diag(measured), rtol=0.15)

    def correlation(c: np.ndarray) -> np.ndarray:
        return c / np.sqrt(np.outer(np.diag(c), np.diag(c)))

    np.testing.assert_allclose(correlation(model), correlation(measured), atol=0.105)
    frictionless = BitReconstructor(well, method="characteristics", smoother=None, torsion=True, friction=False).fit(t)
    free = np.diag(frictionless.noise(axial_top).then(lowpass(2), 200).covariance())
    assert np.all(free < 0.5 * np.diag(measured)[:2])


@functools.cache
def friction_study(rock: str) -> tuple[np.ndarray, np.ndarray]:
    """The study with the paper's side friction: 20 seeds, 20 s at 1000 cells (at 500 the FMU's own grid error
    against the continuum the reconstruction marches moves the noise-free sand estimate by +10 %:
    docs/studies.md)."""
    well, signals = simulated(rock, 20.0, 1000, PAPER_FRICTION)
    joint, axial = fits(well, signals, range(20))
    report(summary(rock, joint, axial))
    return joint, axial


#: Where the mean target is missed with the paper's side friction (docs/studies.md).
MEAN_MISSED = pytest.mark.xfail(
    strict=True,
    reason="in sand the torque balance's eps signal is a tenth of its "
    "noise, and the compensation misses by -10 % (docs/studies.md)",
)


@pytest.mark.slow
@pytest.mark.parametrize("rock", [pytest.param("sand", marks=MEAN_MISSED), "sandstone", "granite"])
def test_snr_5_study_with_side_friction_mean(rock) -> None:
    """The issue's target's first half with the paper's side friction: the joint mean within 3 %."""
    joint, _ = friction_study(rock)
    assert abs(joint.mean() / paper_rocks()[rock].intrinsic_energy - 1) < TARGET


#: Where the spread target is missed with the paper's side friction (docs/studies.md).
SPREAD_MISSED = pytest.mark.xfail(
    strict=True,
    reason="with the wall's friction the bit torque is mostly noise at "
    "SNR 5 on the top (docs/studies.md): the joint spread is not below the axial one",
)


@pytest.mark.slow
@pytest.mark.parametrize(
    "rock", [pytest.param("sand", marks=SPREAD_MISSED), pytest.param("sandstone", marks=SPREAD_MISSED), "granite"]
)
def test_snr_5_study_with_side_friction_spread(rock) -> None:
    """The target's second half with the paper's side friction: the joint spread below the axial-only one."""
    joint, axial = friction_study(rock)
    assert joint.std() < axial.std()
