"""``drillcosim study noise-sensitivity``: the reduced grid in CI, the paper's full grid marked slow."""

from __future__ import annotations

import numpy as np
import pytest
from cli_harness import in_process

from cosim.executor import Executor
from cosim.scenarios.loader import load_scenario
from cosim.studies.noise_sensitivity import noise_free_record, noise_sensitivity, study_scenario
from cosim.testing import small_data, small_scenario, write_scenario
from estimators.reconstruction.quality import QUALITY_FIGURES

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
    assert np.corrcoef(force - top_force, record.measured(4.0, 9.0, (0, 1, 2, 4))["top_force"] - top_force)[
        0, 1] < 0.1  # another run, other noise


def test_reduced_grid(record):
    """3 x 3 grid, 4 runs: the table's layout; quality rises with the SNRs."""
    table = noise_sensitivity(record, WIENER, snr_values=[15.0, 1.0, 5.0], runs=4, executor=Executor(1))
    np.testing.assert_array_equal(table["snr_top_force"], np.repeat([1.0, 5.0, 15.0], 3))
    np.testing.assert_array_equal(table["snr_top_velocity"], np.tile([1.0, 5.0, 15.0], 3))
    assert set(table) == {"snr_top_force", "snr_top_velocity", "runs"} | {
        f"{f}_{s}" for f in QUALITY_FIGURES for s in ("mean", "std")}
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
    code, out, err = in_process("study", "noise-sensitivity", "--scenario", str(scenario), "--runs", "2",
                                "--snr-values", "2", "10", "--workers", "1", "--kernel-cells", "100", "-o",
                                str(tmp_path / "study"))
    assert code == 0, err
    header = (tmp_path / "study" / "noise_sensitivity.csv").read_text().splitlines()[0]
    assert header.startswith("snr_top_force,snr_top_velocity,runs,q_force_mean,q_force_std")
    for name in ("bit_force_quality", "bit_velocity_quality", "bit_force_time", "bit_velocity_time"):
        assert (tmp_path / "study" / f"{name}.png").stat().st_size > 10_000, name
    assert "bit velocity min" in out and "q_ac_force_mean (dB)" in out


@pytest.mark.parametrize(("args", "fragment"), [(("--runs", "0"), "runs = 0: allowed >= 1"),
                                                (("--snr-values", "0"), "sensor snr = 0.0"),
                                                (("--workers", "0"), "--workers = 0: allowed >= 1")])
def test_bad_arguments(tmp_path, args, fragment):
    scenario = write_scenario(tmp_path / "s.toml", small_data(duration=1.0, cells=50))
    code, _, err = in_process("study", "noise-sensitivity", "--scenario", str(scenario), "--kernel-cells", "20",
                              "-o", str(tmp_path / "x"), *args)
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
        there = noise_sensitivity(record, WIENER, snr_values=[2.0, 10.0], runs=2,
                                  executor=Executor(scheduler=c.scheduler_address))
    for column, values in here.items():
        np.testing.assert_array_equal(there[column], values, err_msg=column)
