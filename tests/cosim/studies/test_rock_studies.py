"""``study rock-table`` (Table 3) and ``study mismatch`` (Table 4): reduced size here, full size marked slow."""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np
import pytest

from cosim.cli import main
from cosim.scenarios.loader import load_scenario, paper_rocks
from cosim.studies.mismatch.paper import scenario_with_well
from cosim.studies.mismatch.wells import perturbed_well

#: Reduced sizes: runs per group (CI; the full size is the paper's 75) and the kernel grid of the reconstruction.
RUNS = 2
FAST = ("--workers", "1", "--kernel-cells", "100")


def _table(path) -> list[dict]:
    with path.open() as f:
        return list(csv.DictReader(f))


def test_rock_table_reduced(tmp_path):
    """Into a directory that does not exist yet: the study creates it before its first run."""
    out = tmp_path / "new" / "rt"
    assert main(["study", "rock-table", "-o", str(out), "--runs", str(RUNS), "--ml-runs", "0", *FAST]) == 0
    table = _table(out / "table3.csv")
    assert [row["rock"] for row in table] == list(paper_rocks())
    for row in table:
        assert int(row["runs"]) == RUNS and int(row["swd_failed"]) == 0 and int(row["direct_failed"]) == 0
        # SWD's own target is (31) of the true Vp; even 2 noisy runs land within 2 %
        assert float(row["swd_mean"]) == pytest.approx(float(row["eq31_true_vp_mpa"]), rel=0.02)
        assert math.isnan(float(row["ml_mean"])) and "not available" in row["ml_note"]
    assert len(_table(out / "runs.csv")) == 3 * RUNS
    assert "paper 57.20 / 0.32" in (out / "table3.md").read_text()
    assert (out / "table3.png").stat().st_size > 0


def test_mismatch_reduced(tmp_path, capsys):
    """Both protocols, one run a group. The user's: calibration brings the travel time of the top section from
    the given well's error (up to 10, 20, 30 %) to within 0.1 % in every run (its posterior std is 0.004 %)."""
    (tmp_path / "runs.csv").write_text("an earlier study's runs\n")
    assert main(["study", "mismatch", "-o", str(tmp_path), "--runs", "1", "--ml-runs", "0", "--overwrite", *FAST]) == 0
    assert len(_table(tmp_path / "runs.csv")) == 3  # replaced, as --overwrite asked
    table = _table(tmp_path / "table4.csv")
    assert [row["disturbance"] for row in table] == ["10 %", "20 %", "30 %"]
    assert (tmp_path / "table4.md").exists() and (tmp_path / "table4.png").stat().st_size > 0
    user = _table(tmp_path / "user_table4.csv")
    assert [row["disturbance"] for row in user] == ["10 %", "20 %", "30 %", "10 %, string only"]
    runs = _table(tmp_path / "user_runs.csv")
    assert all(abs(float(r["cal_travel_time[1]_pct"])) < 0.1 for r in runs)
    assert max(abs(float(r["assumed_travel_time[1]_pct"])) for r in runs) > 1.0
    printed = capsys.readouterr().out
    assert "the paper's protocol" in printed and "the user's protocol" in printed and "Targets" in printed


def test_perturbation_bounds_and_seeding():
    well = load_scenario().well
    a = perturbed_well(well, 0.1, np.random.default_rng(3))
    assert a == perturbed_well(well, 0.1, np.random.default_rng(3))
    pairs = [(a.bha.mass, well.bha.mass), (a.bit.zeta, well.bit.zeta), (a.mud_density, well.mud_density)]
    pairs += [(x.youngs_modulus, y.youngs_modulus) for x, y in zip(a.sections, well.sections, strict=True)]
    pairs += list(zip(a.survey.inclination, well.survey.inclination, strict=True))
    for perturbed, true in pairs:
        assert abs(perturbed - true) <= 0.1 * abs(true) + 1e-12
    assert a.bit.friction_weight == well.bit.friction_weight  # estimated, not assumed


def test_bad_sizes_are_one_line_errors(capsys):
    assert main(["study", "rock-table", "--runs", "0"]) == 1
    assert "runs = 0: allowed >= 1" in capsys.readouterr().err


#: Table 3's means at full size (docs/studies.md, "Table 3"), each against its own target. SWD's against (31) of the
#: true Vp, relative (measured -0.28, +0.07, +0.14 %; bias, not noise: its standard error is 0.01 %).
SWD_VS_EQ31 = 0.005
#: ... the direct fit's against the simulated eps in standard errors std / sqrt(N) (measured 0.6, 1.2, 2.0: unbiased
#: within its noise).
DIRECT_STANDARD_ERRORS = 3.0
#: ... the network's against the simulated eps, relative (measured +0.16, +0.94, +1.51 % with the study's own network
#: of 60 s records; the 20 s records' benchmark within 1.9 %, the worst of five networks 2.6 %; the paper's 5 to 12 %
#: off).
NETWORK_VS_TRUTH = 0.05


@pytest.mark.slow
def test_rock_table_full_size(tmp_path):
    """Table 3 at the paper's size; prints it. Asserts the targets this build meets (README, docs/studies.md): every
    std at most the paper's, every mean within :data:`SWD_VS_EQ31`, :data:`DIRECT_STANDARD_ERRORS` and
    :data:`NETWORK_VS_TRUTH` of its target."""
    assert main(["study", "rock-table", "-o", str(tmp_path)]) == 0
    for row in _table(tmp_path / "table3.csv"):
        truth, runs = float(row["true_mpa"]), int(row["runs"])
        assert float(row["swd_std"]) <= float(row["swd_paper_std"])
        assert float(row["direct_std"]) <= float(row["direct_paper_std"])
        assert float(row["swd_mean"]) == pytest.approx(float(row["eq31_true_vp_mpa"]), rel=SWD_VS_EQ31), row["rock"]
        standard_error = float(row["direct_std"]) / math.sqrt(runs)
        assert abs(float(row["direct_mean"]) - truth) <= DIRECT_STANDARD_ERRORS * standard_error, row["rock"]
        assert float(row["ml_mean"]) == pytest.approx(truth, rel=NETWORK_VS_TRUTH), row["rock"]


@pytest.mark.slow
def test_mismatch_full_size(tmp_path):
    """Both protocols at the paper's size (hours on 2 cores); the tables are in docs/studies.md."""
    assert main(["study", "mismatch", "-o", str(tmp_path)]) == 0
    assert len(_table(tmp_path / "runs.csv")) == 3 * 75
    assert len(_table(tmp_path / "user_runs.csv")) == 4 * 75


@pytest.mark.parametrize(
    "argv",
    [
        ["study", "-h"],
        ["study", "rock-table", "-h"],
        ["study", "mismatch", "-h"],
        ["estimate", "-h"],
        ["estimate", "direct", "-h"],
        ["estimate", "swd", "-h"],
    ],
)
def test_help_texts(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 0 and "usage" in capsys.readouterr().out


def test_scenario_with_a_perturbed_well_has_that_well():
    """The network's column simulates the perturbed well as the truth: every perturbed value reaches the scenario."""
    base = load_scenario()
    assert scenario_with_well(base, base.well).well == base.well
    perturbed = perturbed_well(base.well, 0.3, np.random.default_rng(5))
    rebuilt = scenario_with_well(base, perturbed).well
    assert rebuilt == dataclasses.replace(perturbed, survey=perturbed.survey.ending_at(perturbed.length))
    x = np.linspace(0.0, perturbed.length, 101)
    np.testing.assert_allclose(rebuilt.survey.inclination_at(x), perturbed.survey.inclination_at(x), atol=1e-12)
    np.testing.assert_allclose(rebuilt.gravity_load(x), perturbed.gravity_load(x), rtol=1e-12)


@pytest.fixture
def no_study_work(monkeypatch):
    """Every study's long work replaced by a failure: what is checked must be checked before it."""
    import cosim.studies.mismatch.paper as table4
    import cosim.studies.noise_sensitivity as noise
    import cosim.studies.table3_rocks as table3

    def work(*args, **kwargs):
        raise AssertionError("the study's work started")

    for module, name in ((noise, "noise_free_record"), (table3, "train_network"), (table4, "train_network")):
        monkeypatch.setattr(module, name, work)


@pytest.mark.parametrize(
    ("study", "earlier"),
    [("noise-sensitivity", "bit_force_time.png"), ("rock-table", "table3.md"), ("mismatch", "network.joblib")],
)
def test_earlier_results_are_refused_before_any_work(tmp_path, capsys, no_study_work, study, earlier):
    (tmp_path / earlier).write_text("earlier results")
    assert main(["study", study, "-o", str(tmp_path), "--runs", "1", "--workers", "1"]) == 1
    err = capsys.readouterr().err
    assert (
        err == f"drillcosim: error: {tmp_path}: holds earlier results ({earlier}); use --overwrite to replace "
        "them, or another directory\n"
    )
    assert (tmp_path / earlier).read_text() == "earlier results"


@pytest.mark.parametrize("study", ["rock-table", "mismatch"])
@pytest.mark.parametrize("snr", ["inf", "nan", "0"])
def test_a_bad_snr_is_refused_before_any_work(tmp_path, capsys, no_study_work, study, snr):
    """Not found out after the network is trained: the check is before the output directory is even made."""
    out = tmp_path / "study"
    assert main(["study", study, "-o", str(out), "--runs", "1", "--snr", snr, "--workers", "1"]) == 1
    assert capsys.readouterr().err == (f"drillcosim: error: snr = {float(snr)!r} (--snr): allowed a finite value > 0\n")
    assert not out.exists()


@pytest.mark.parametrize("study", ["noise-sensitivity", "rock-table", "mismatch"])
def test_a_bad_output_path_is_one_line_before_any_work(tmp_path, capsys, no_study_work, study):
    (tmp_path / "file").write_text("")
    out = tmp_path / "file" / "study"
    assert main(["study", study, "-o", str(out), "--runs", "1", "--workers", "1"]) == 1
    assert capsys.readouterr().err == (
        f"drillcosim: error: {out}: cannot write results there: a part of the path is a file, not a directory\n"
    )


def test_the_printed_tables_say_how_many_runs_an_algorithm_refused():
    """Mean and std are over the runs an algorithm did not refuse: the cell says how many it refused."""
    from cosim.studies.paper_tables import algorithm_cells, markdown

    rows = [{"direct_mpa": v, "direct_s": 0.1} for v in (50.0, 60.0, math.nan)]
    row = {"d": "10 %", **algorithm_cells(rows, "direct", (51.6, 6.0), 57.0)}
    assert "55.00 / 5.00, 1 refused (paper 51.60 / 6.00)" in markdown([row], "d", "d", algorithms=["direct"])
    row = {"d": "10 %", **algorithm_cells(rows[:2], "direct", (51.6, 6.0), 57.0)}
    assert "refused" not in markdown([row], "d", "d", algorithms=["direct"])
