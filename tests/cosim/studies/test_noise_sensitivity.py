"""``drillcosim study noise-sensitivity``: the reduced grid in CI, the paper's full grid marked slow."""

from __future__ import annotations

import numpy as np
import pytest
from cli_harness import in_process

from cosim.batch.executor import Executor
from cosim.batch.worker_caches import frozen_options
from cosim.scenarios.loader import load_scenario
from cosim.studies.noise_sensitivity import (
    PAIRS,
    TORSION_SPEED,
    noise_free_record,
    noise_sensitivity,
    run_noise_sensitivity,
    study_scenario,
)
from estimators.reconstruction.quality import QUALITY_FIGURES, TORSION_QUALITY_FIGURES
from estimators.reconstruction.waves import torsional_sections
from scenario_helpers import small_data, small_scenario, write_scenario

WIENER = {"method": "backstepping", "kernel_cells": 100, "cutoff": None, "smoother": "wiener"}


@pytest.fixture(scope="module")
def record():
    return noise_free_record(small_scenario(duration=3.0, cells=100))


def test_default_case_is_the_paper_case_in_sand_without_sensors():
    scenario = study_scenario()
    assert scenario.intrinsic_energy == 11e6 and scenario.data["rock"]["name"] == "sand"
    assert scenario.sensors == {} and scenario.well == load_scenario().well


def test_noise_follows_the_sensor_convention(record):
    top_force, top_velocity = (record.signals[name] for name in ("top_force", "top_velocity"))
    force, velocity = record.measured(4.0, 9.0, (0, 1, 2, 3)).values()
    assert np.var(top_force) / np.var(force - top_force) == pytest.approx(4.0, rel=0.1)
    assert np.var(top_velocity) / np.var(velocity - top_velocity) == pytest.approx(9.0, rel=0.1)
    np.testing.assert_array_equal(record.measured(4.0, 9.0, (0, 1, 2, 3))["top_force"], force)  # seeded
    assert (
        np.corrcoef(force - top_force, record.measured(4.0, 9.0, (0, 1, 2, 4))["top_force"] - top_force)[0, 1] < 0.1
    )  # another run, other noise


def test_reduced_grid(record):
    """3 x 3 grid, 4 runs: the table's layout; quality rises with the SNRs."""
    table = noise_sensitivity(record, WIENER, snr_values=[15.0, 1.0, 5.0], runs=4, executor=Executor(1))
    np.testing.assert_array_equal(table["snr_top_force"], np.repeat([1.0, 5.0, 15.0], 3))
    np.testing.assert_array_equal(table["snr_top_velocity"], np.tile([1.0, 5.0, 15.0], 3))
    assert set(table) == {"snr_top_force", "snr_top_velocity", "runs"} | {
        f"{f}_{s}" for f in QUALITY_FIGURES for s in ("mean", "std")
    }
    for figure in QUALITY_FIGURES:
        mean = table[f"{figure}_mean"].reshape(3, 3)  # row: top-force SNR
        assert mean[2, 2] > mean[0, 0] + 3.0, figure
        # a less noisy top signal does not lower the quality (beyond the scatter of 4 runs); before the Wiener
        # smoother averaged its noise spectrum, q_force fell 2.5 dB from (1, 1) to (15, 1) here
        assert mean[2, 0] > mean[0, 0] - 1.0 and mean[0, 2] > mean[0, 0] - 1.0, figure
        assert np.all(table[f"{figure}_std"] > 0.0)
    again = noise_sensitivity(record, WIENER, snr_values=[1.0, 5.0, 15.0], runs=4, executor=Executor(2))
    for column, values in table.items():
        np.testing.assert_array_equal(again[column], values, err_msg=column)  # seeded, worker count irrelevant


def test_command_writes_the_table_and_the_figures(tmp_path):
    scenario = write_scenario(tmp_path / "s.toml", small_data(duration=3.0, cells=100))
    code, out, err = in_process(
        "study",
        "noise-sensitivity",
        "--scenario",
        str(scenario),
        "--runs",
        "2",
        "--snr-values",
        "2",
        "10",
        "--workers",
        "1",
        "--kernel-cells",
        "100",
        "-o",
        str(tmp_path / "study"),
    )
    assert code == 0, err
    header = (tmp_path / "study" / "noise_sensitivity.csv").read_text().splitlines()[0]
    assert header.startswith("snr_top_force,snr_top_velocity,runs,q_force_mean,q_force_std")
    for name in ("bit_force_quality", "bit_velocity_quality", "bit_force_time", "bit_velocity_time"):
        assert (tmp_path / "study" / f"{name}.png").stat().st_size > 10_000, name
    assert "bit velocity min" in out and "q_ac_force_mean (dB)" in out


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("--runs", "0"), "runs = 0: allowed >= 1"),
        (("--snr-values", "0"), "sensor snr = 0.0"),
        (("--workers", "0"), "--workers = 0: allowed >= 1"),
    ],
)
def test_bad_arguments(tmp_path, args, fragment):
    scenario = write_scenario(tmp_path / "s.toml", small_data(duration=1.0, cells=50))
    code, _, err = in_process(
        "study",
        "noise-sensitivity",
        "--scenario",
        str(scenario),
        "--kernel-cells",
        "20",
        "-o",
        str(tmp_path / "x"),
        *args,
    )
    assert code == 1 and len(err.strip().splitlines()) == 1 and fragment in err, err


@pytest.mark.slow
def test_full_study(tmp_path):
    """The paper's grid (SNR 1 to 15, 75 runs) on the paper's case in sand, default Wiener smoother: the
    paper's finding, Q_ac >= 10 dB for SNR >= 2 on both top signals (measured: 10.6 dB at least there; below
    10 dB only with a top-velocity SNR of 1, or a top-force SNR of 1 with a top-velocity SNR of 2).
    About 18 CPU minutes."""
    code, out, err = in_process("study", "noise-sensitivity", "-o", str(tmp_path))
    assert code == 0, err
    table = np.genfromtxt(tmp_path / "noise_sensitivity.csv", delimiter=",", names=True)
    assert table.size == 225 and np.all(table["runs"] == 75)
    above_two = (table["snr_top_force"] >= 2.0) & (table["snr_top_velocity"] >= 2.0)
    assert np.all(table["q_force_mean"] >= 10.0) and np.all(table["q_velocity_mean"] >= 10.0)
    assert np.all(table["q_ac_force_mean"][above_two] >= 10.0)
    assert np.all(table["q_ac_velocity_mean"] >= 10.0)


def test_a_dask_cluster_gives_the_same_table(record):
    """The reconstruction is fitted per worker through a per-process cache, which Dask workers keep too."""
    distributed = pytest.importorskip("distributed")
    here = noise_sensitivity(record, WIENER, snr_values=[2.0, 10.0], runs=2, executor=Executor(1))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        there = noise_sensitivity(
            record, WIENER, snr_values=[2.0, 10.0], runs=2, executor=Executor(scheduler=c.scheduler_address)
        )
    for column, values in here.items():
        np.testing.assert_array_equal(there[column], values, err_msg=column)


# The torsional pair (--pair torsion): top torque x top angular velocity SNR, bit torque and angular velocity.
TORSION = PAIRS["torsion"]
TORSION_FIGURES = TORSION_QUALITY_FIGURES


@pytest.fixture(scope="module")
def torsion_record():
    """The study's torsional case, 6 s (the torsional window: 6 s less twice the travel time, about 1.3 s)."""
    return noise_free_record(study_scenario(pair=TORSION).with_overrides({"simulation.duration": 6.0}), TORSION)


def test_torsion_case_is_the_paper_case_turning_at_10_rad_s_without_friction():
    scenario = study_scenario(pair=TORSION)
    assert scenario.torsion and scenario.data["top_drive"]["speed"]["value"] == TORSION_SPEED == 10.0
    assert scenario.well.friction.static == 0.0 and scenario.sensors == {}
    assert scenario.intrinsic_energy == 11e6 and scenario.well == study_scenario().well


def test_torsion_noise_is_on_the_pair_only(torsion_record):
    noisy = torsion_record.measured(4.0, 9.0, (0, 1, 2, 3))
    assert tuple(noisy) == ("top_force", "top_velocity", "top_torque", "top_angular_velocity")
    for name in ("top_force", "top_velocity"):  # the axial top signals noise-free
        np.testing.assert_array_equal(noisy[name], torsion_record.signals[name], err_msg=name)
    for name, snr in (("top_torque", 4.0), ("top_angular_velocity", 9.0)):
        clean = torsion_record.signals[name]
        assert np.var(clean) / np.var(noisy[name] - clean) == pytest.approx(snr, rel=0.1), name


def test_torsion_reduced_grid(torsion_record):
    """SNR 1 and 15, 4 runs: the table's layout; the noise-free limit; Q along each axis.

    The top drive holds the top angular velocity: its fluctuation, in torque units (times the drill pipe's
    torsional impedance Z), is a small fraction of the top torque's, and the SNR (42) scales each signal's noise
    with its own variance. So the top torque's noise dominates both bit estimates: Q rises with the top-torque
    SNR and the top-angular-velocity SNR moves it by no more than the runs' scatter."""
    options = {**WIENER, "kernel_cells": 500}
    table = noise_sensitivity(torsion_record, options, snr_values=[15.0, 1.0], runs=4, executor=Executor(1))
    np.testing.assert_array_equal(table["snr_top_torque"], [1.0, 1.0, 15.0, 15.0])
    np.testing.assert_array_equal(table["snr_top_angular_velocity"], [1.0, 15.0, 1.0, 15.0])
    assert set(table) == {"snr_top_torque", "snr_top_angular_velocity", "runs"} | {
        f"{f}_{s}" for f in TORSION_FIGURES for s in ("mean", "std")
    }
    clean = torsion_record.quality(
        torsion_record.reconstruct(
            frozen_options(options), {n: torsion_record.signals[n] for n in TORSION.reconstruction_top}
        )
    )
    impedance = torsional_sections(torsion_record.well)[0].impedance
    ratio = (
        impedance
        * np.std(torsion_record.signals["top_angular_velocity"])
        / np.std(torsion_record.signals["top_torque"])
    )
    assert ratio < 0.1  # the premise of the flat top-angular-velocity axis
    for figure in TORSION_FIGURES:
        mean, std = table[f"{figure}_mean"].reshape(2, 2), table[f"{figure}_std"].reshape(2, 2)
        if figure.startswith("q_ac"):
            assert clean[figure] >= 25.0, figure  # issue 11's noise-free target
        assert clean[figure] > mean.max() + 3.0, figure  # the noise-free limit above every noisy cell
        for low in (0, 1):  # along the top-torque axis, at either top-angular-velocity SNR
            assert mean[1, low] > mean[0, low] + 3.0, figure
        scatter = 3.0 * np.sqrt((std[:, 0] ** 2 + std[:, 1] ** 2) / 4)  # 3 sigma of a difference of two means
        assert np.all(np.abs(mean[:, 1] - mean[:, 0]) < scatter + 0.1), figure
        assert np.all(std > 0.0), figure


def test_torsion_command_writes_its_table_and_figures(tmp_path):
    data = small_data(duration=3.0, cells=100) | {"torsion": {"enabled": True}, "top_drive": {"speed": 10.0}}
    scenario = write_scenario(tmp_path / "s.toml", data)
    code, out, err = in_process(
        "study",
        "noise-sensitivity",
        "--pair",
        "torsion",
        "--scenario",
        str(scenario),
        "--runs",
        "2",
        "--snr-values",
        "2",
        "10",
        "--workers",
        "1",
        "--kernel-cells",
        "100",
        "-o",
        str(tmp_path / "study"),
    )
    assert code == 0, err
    header = (tmp_path / "study" / "noise_sensitivity_torsion.csv").read_text().splitlines()[0]
    assert header.startswith("snr_top_torque,snr_top_angular_velocity,runs,q_torque_mean,q_torque_std")
    for name in ("bit_torque_quality", "bit_angular_velocity_quality", "bit_torque_time", "bit_angular_velocity_time"):
        assert (tmp_path / "study" / f"{name}.png").stat().st_size > 10_000, name
    assert "bit angular velocity min" in out and "q_ac_torque_mean (dB); rows: top-angular-velocity SNR" in out


@pytest.mark.parametrize(
    ("extra", "args", "fragment"),
    [
        ({}, (), "torsion = off ([torsion] enabled = false) is out of range for the torsion pair"),
        (
            {
                "torsion": {"enabled": True},
                "top_drive": {"speed": 10.0},
                "friction": {"static": 0.45, "kinetic": 0.28, "velocity": 0.25},
            },
            (),
            "allowed 'characteristics'",
        ),
    ],
)
def test_torsion_refuses_a_case_it_cannot_run(tmp_path, extra, args, fragment):
    scenario = write_scenario(tmp_path / "s.toml", small_data(duration=1.0, cells=50) | extra)
    code, _, err = in_process(
        "study",
        "noise-sensitivity",
        "--pair",
        "torsion",
        "--scenario",
        str(scenario),
        "--kernel-cells",
        "20",
        "-o",
        str(tmp_path / "x"),
        *args,
    )
    assert code == 1 and len(err.strip().splitlines()) == 1 and fragment in err, err
    assert not (tmp_path / "x").exists()  # refused before the run


def test_torsion_with_friction_runs_by_the_characteristics(tmp_path):
    """A friction well with --method characteristics (the marching): the study runs, on the valid samples."""
    data = small_data(duration=3.0, cells=100) | {
        "torsion": {"enabled": True},
        "top_drive": {"speed": 10.0},
        "friction": {"static": 0.45, "kinetic": 0.28, "velocity": 0.25},
    }
    scenario = write_scenario(tmp_path / "s.toml", data)
    code, out, err = in_process(
        "study",
        "noise-sensitivity",
        "--pair",
        "torsion",
        "--scenario",
        str(scenario),
        "--method",
        "characteristics",
        "--runs",
        "1",
        "--snr-values",
        "5",
        "--workers",
        "1",
        "-o",
        str(tmp_path / "study"),
    )
    assert code == 0, err
    table = np.genfromtxt(tmp_path / "study" / "noise_sensitivity_torsion.csv", delimiter=",", names=True)
    assert np.all(np.isfinite([table[f"{f}_mean"] for f in TORSION_FIGURES]))


@pytest.mark.slow
def test_full_torsion_study(tmp_path):
    """The paper's grid (SNR 1 to 15, 75 runs) on the torsional case (module docstring), default Wiener
    smoother: the paper's success line, Q_ac >= 10 dB, in every cell; along the top-torque axis Q_ac rises
    (at least 3 dB from SNR 1 to 15 at every top-angular-velocity SNR), below the noise-free limit.
    About 15 CPU minutes."""
    result = run_noise_sensitivity(tmp_path, pair=TORSION, executor=Executor(2))
    table, record = result.table, result.record
    assert table["runs"].size == 225 and np.all(table["runs"] == 75)
    clean = record.quality(
        record.reconstruct(frozen_options(None), {n: record.signals[n] for n in TORSION.reconstruction_top})
    )
    for figure in TORSION_FIGURES:
        mean = table[f"{figure}_mean"].reshape(15, 15)  # row: top-torque SNR
        assert np.all(mean < clean[figure]), figure
        assert np.all(mean[-1, :] > mean[0, :] + 3.0), figure
        if figure.startswith("q_ac"):
            assert np.all(mean >= 10.0), figure


def test_the_command_lines_pairs_are_the_studys():
    """The command line offers the pairs it reads from cosim.studies.sizes (no import of the study): the same
    names, in the same order, as the study's PAIRS."""
    from cosim.studies.noise_sensitivity import PAIRS
    from cosim.studies.sizes import NOISE_PAIRS

    assert tuple(PAIRS) == NOISE_PAIRS
