"""``drillcosim train-ml`` and ``drillcosim estimate ml``: round trip, JSON fields, one-line errors.

The tests' shared network (``small_ml_model`` in tests/conftest.py: 16 runs of 8 s at 200 cells):
this checks the plumbing, not the accuracy (tests/cosim/batch/test_network_training.py does that).
"""

from __future__ import annotations

import json
import warnings

import pytest
from sklearn.exceptions import ConvergenceWarning

from cosim.cli import main
from scenario_helpers import SMALL_TRAINING, small_data, write_scenario


@pytest.fixture(scope="module")
def files(tmp_path_factory, small_ml_model):
    """The shared network (conftest.small_ml_model), a scenario of another well, a record of the model's own."""
    tmp = tmp_path_factory.mktemp("ml-cli")
    scenario, model = small_ml_model["scenario"], small_ml_model["model"]
    other = write_scenario(tmp / "other.toml", small_data(8.0, 200, {"string.mud_density": 1300.0}))
    regenerative = write_scenario(
        tmp / "regenerative.toml", small_data(8.0, 200, {"torsion": {"enabled": True}, "bit.law": "regenerative"})
    )
    measurements = tmp / "sandstone.csv"
    assert main(["simulate", str(scenario), "-o", str(measurements), "--set", "sensors.seed=99"]) == 0
    return {
        "scenario": scenario,
        "other": other,
        "regenerative": regenerative,
        "model": model,
        "measurements": measurements,
    }


def test_train_ml_writes_the_model_and_its_training_sweep(files, capsys):
    assert files["model"].exists()
    assert (files["model"].parent / "small.joblib.training" / "results.parquet").exists()


def test_train_ml_replaces_a_model_only_with_overwrite_and_reuses_its_own_runs(files, tmp_path, capsys):
    import shutil

    from estimators.spectral_ml import SpectralModel

    model = tmp_path / "small.joblib"
    shutil.copy(files["model"], model)
    shutil.copytree(files["model"].with_name("small.joblib.training"), tmp_path / "small.joblib.training")
    args = ["train-ml", str(files["scenario"]), "-o", str(model), *SMALL_TRAINING, "--force"]
    assert main(args) == 1
    assert f"{model}: exists; use --overwrite to replace it" in capsys.readouterr().err
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        assert main([*args, "--overwrite"]) == 0
    assert SpectralModel.load(model).provenance["runs_resumed"] == 16  # the same sweep: no run again


def test_estimate_ml_json(files, capsys):
    capsys.readouterr()
    assert main(["estimate", "ml", str(files["model"]), str(files["measurements"]), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert {"intrinsic_energy_mpa", "friction_weight", "wall_time_s"} <= set(result)
    assert 5.0 <= result["intrinsic_energy_mpa"] <= 250.0 and result["wall_time_s"] >= 0.0


def test_estimate_ml_checks_the_well(files, capsys):
    assert (
        main(["estimate", "ml", str(files["model"]), str(files["measurements"]), "--scenario", str(files["scenario"])])
        == 0
    )
    capsys.readouterr()
    assert (
        main(["estimate", "ml", str(files["model"]), str(files["measurements"]), "--scenario", str(files["other"])])
        == 1
    )
    assert "not the well this model was trained for" in capsys.readouterr().err


def test_the_network_refuses_a_bit_of_another_law_and_is_not_trained_for_one(files, tmp_path, capsys):
    """The same well but for its bit law (which the network's well fingerprint leaves out): refused by name, as is
    training on it (the sweep varies the linear law's w_f, which a regenerative bit does not have)."""
    model, regenerative = str(files["model"]), str(files["regenerative"])
    assert main(["estimate", "ml", model, str(files["measurements"]), "--scenario", regenerative]) == 1
    assert "bit.law = 'regenerative' is out of range: allowed 'linear' for the spectral network" in (
        capsys.readouterr().err
    )
    assert main(["train-ml", regenerative, "-o", str(tmp_path / "m.joblib"), *SMALL_TRAINING]) == 1
    assert "bit.law = 'regenerative' is out of range: allowed 'linear' for Algorithm 3's training" in (
        capsys.readouterr().err
    )


def test_estimate_ml_bad_files(files, capsys):
    assert main(["estimate", "ml", str(files["measurements"]), str(files["measurements"])]) == 1
    assert "not a model written by train-ml" in capsys.readouterr().err
    short = files["measurements"].with_name("short.csv")
    short.write_text("\n".join(files["measurements"].read_text().splitlines()[:2001]) + "\n")
    assert main(["estimate", "ml", str(files["model"]), str(short)]) == 1
    assert "record duration" in capsys.readouterr().err


def test_train_ml_bad_arguments(files, tmp_path, capsys):
    assert main(["train-ml", str(files["scenario"]), "-n", "10", "-o", str(tmp_path / "m"), "--grid", "huge"]) == 1
    assert "grid = 'huge'" in capsys.readouterr().err
    assert (
        main(
            [
                "train-ml",
                str(files["scenario"]),
                "-n",
                "10",
                "-o",
                str(tmp_path / "m"),
                "--friction-range",
                "40e3",
                "95e3",
            ]
        )
        == 1
    )
    assert "the bit does not drill" in capsys.readouterr().err


def test_swd_starts_from_the_networks_estimate(files, tmp_path, capsys):
    """Fusion (paper section 6.2.4): Algorithm 1's starting Vp is (31)^-1 of the network's eps."""
    from estimators.rock_relations import vp_from_intrinsic_energy
    from estimators.spectral_ml import SpectralModel
    from estimators.swd import SwdEstimator

    measurements, record = tmp_path / "m.csv", tmp_path / "swd.npz"
    swd_window = ("--set", "simulation.duration=10")  # the scenario's 8 s, lengthened to the record's 10 s window
    assert (
        main(["simulate", str(files["scenario"]), "-o", str(measurements), "--swd-out", str(record), *swd_window]) == 0
    )
    capsys.readouterr()
    assert (
        main(
            [
                "estimate",
                "swd",
                str(files["scenario"]),
                str(measurements),
                str(record),
                "--vp-init-from",
                "ml",
                "--ml-model",
                str(files["model"]),
                "--json",
                "--kernel-cells",
                "200",
            ]
        )
        == 0
    )
    result = json.loads(capsys.readouterr().out)
    from cosim.io.measurements import read_measurements

    data = read_measurements(measurements)
    model = SpectralModel.load(files["model"])
    eps, _ = model.predict_measurements(data["t"], data["top_force"], data["top_velocity"])
    low, high = SwdEstimator().vp_bounds
    assert result["vp_init"] == pytest.approx(min(max(vp_from_intrinsic_energy(eps), low), high), rel=1e-12)


def test_train_ml_refuses_the_training_runs_of_another_well(files, tmp_path, capsys):
    import shutil

    model = tmp_path / "model40.joblib"
    shutil.copytree(files["model"].with_name("small.joblib.training"), tmp_path / "model40.joblib.training")
    args = ["train-ml", str(files["scenario"]), "-o", str(model), *SMALL_TRAINING, "--set", "bha.mass=40000.0"]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "bha.mass" in err and "30000.0 -> 40000.0" in err and "--overwrite" in err, err
    assert not model.exists()


def test_estimate_ml_refuses_a_record_outside_the_training_domain(files, tmp_path, capsys):
    """The top velocity's fluctuation three times the simulated one (a mis-scaled sensor, or another string): a
    one-line error naming the feature and exit 1, not a number."""
    import numpy as np

    from cosim.io.measurements import read_measurements

    data = read_measurements(files["measurements"])
    velocity = data["top_velocity"]
    mis_scaled = tmp_path / "mis-scaled.csv"
    np.savetxt(
        mis_scaled,
        np.column_stack((data["t"], data["top_force"], 3.0 * velocity - 2.0 * velocity.mean())),
        delimiter=",",
        header="t,top_force,top_velocity",
        comments="",
    )
    capsys.readouterr()
    assert main(["estimate", "ml", str(files["model"]), str(mis_scaled)]) == 1
    err = capsys.readouterr().err
    assert f"{mis_scaled}: feature " in err and "is outside the training domain" in err, err
    assert len(err.strip().splitlines()) == 1


def test_train_ml_refuses_too_few_runs_for_its_folds_before_any_run(files, tmp_path, capsys):
    model = tmp_path / "m.joblib"
    assert main(["train-ml", str(files["scenario"]), "-n", "3", "-o", str(model), "--workers", "1"]) == 1
    assert "-n/--runs = 3: allowed >= 10 (2 runs per cross-validation fold, --cv = 5)" in capsys.readouterr().err
    assert not model.with_name("m.joblib.training").exists()  # no run made


def test_train_ml_writes_a_poor_fit_only_with_force(files, tmp_path, capsys, monkeypatch):
    """Below MIN_CV_R2 the model is not written without --force; no fit reaches 1, so a bound of 1 refuses all."""
    import shutil

    import cosim.batch.network_training

    monkeypatch.setattr(cosim.batch.network_training, "MIN_CV_R2", 1.0)
    model = tmp_path / "small.joblib"
    shutil.copytree(files["model"].with_name("small.joblib.training"), tmp_path / "small.joblib.training")
    args = ["train-ml", str(files["scenario"]), "-o", str(model), *SMALL_TRAINING]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        assert main(args) == 1
        err = capsys.readouterr().err
        assert "16 runs done" in err and "fitting the network on 16 of them" in err, err
        assert f"{model}: not written: CV R^2 = " in err and "is below 1 " in err and "--force" in err, err
        assert not model.exists()
        assert main([*args, "--force"]) == 0
    assert model.exists()
    assert "below 1: its estimates are unreliable (written anyway: --force)" in capsys.readouterr().err


def test_the_fits_workers_leave_ctrl_c_to_the_command(files, tmp_path):
    """A terminal's Ctrl-C reaches every process of the command: the CV fits' worker processes start with SIGINT
    blocked, so none prints a KeyboardInterrupt traceback, and the command reports "interrupted" alone."""
    import subprocess
    import sys

    script = f"""
import os, pathlib, warnings
from cosim.batch.network_training import fit_model, read_training_set
from cosim.scenarios.loader import load_scenario
warnings.simplefilter("ignore")
scenario = load_scenario({str(files["scenario"])!r})
data = read_training_set({str(files["model"].with_name("small.joblib.training"))!r})
fit_model(scenario, data, param_grid={{"regressor__mlp__hidden_layer_sizes": [(5,)]}}, cv=2, n_jobs=2)
for stat in pathlib.Path("/proc").glob("[0-9]*/stat"):
    try:
        parent = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        command = (stat.parent / "cmdline").read_text()
        status = (stat.parent / "status").read_text()
    except OSError:
        continue
    if parent == os.getpid() and "popen_loky" in command:
        blocked = next(line for line in status.splitlines() if line.startswith("SigBlk"))
        print(bool(int(blocked.split()[1], 16) & 2))
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300, check=True).stdout
    assert out.split() == ["True", "True"], out


def test_estimate_ml_warns_of_a_formation_change_in_the_record(files, tmp_path, capsys):
    """The network's features are the whole record's: on a record that changes rock (sandstone, granite from
    8 s) Algorithm 2's segment test on the record's reconstruction warns of it; on one rock it does not."""
    records = {}
    for name, changes in (("one_rock", "[]"), ("change", '[{time = 8.0, name = "granite"}]')):
        records[name] = tmp_path / f"{name}.csv"
        assert (
            main(
                [
                    "simulate",
                    str(files["scenario"]),
                    "-o",
                    str(records[name]),
                    "--set",
                    "simulation.duration=16",
                    "--set",
                    f"rock.changes={changes}",
                    "--set",
                    "sensors.seed=7",
                ]
            )
            == 0
        )
    capsys.readouterr()
    warned = {}
    for name, path in records.items():
        assert main(["estimate", "ml", str(files["model"]), str(path), "--json"]) == 0
        warned[name] = json.loads(capsys.readouterr().out)["warnings"]
    assert warned["one_rock"] == []
    assert (
        len(warned["change"]) == 1 and "Algorithm 2's segments say eps changes along the record" in warned["change"][0]
    )


def test_train_ml_takes_the_intrinsic_energy_range_in_mpa_and_refuses_the_old_name(tmp_path, capsys, monkeypatch):
    import cosim.batch.network_training

    def stop(scenario, runs, directory, seed, ranges, *args, **kwargs):
        raise ValueError(f"ranges {ranges.intrinsic_energy}")

    monkeypatch.setattr(cosim.batch.network_training, "train", stop)
    args = ["train-ml", "default", "-n", "10", "-o", str(tmp_path / "m.joblib"), "--workers", "1"]
    assert main([*args, "--intrinsic-energy-range", "20", "80"]) == 1
    assert "ranges (20000000.0, 80000000.0)" in capsys.readouterr().err
    with pytest.raises(SystemExit) as usage:
        main([*args, "--eps-range", "20", "80"])
    assert usage.value.code == 2
    err = capsys.readouterr().err
    assert "--eps-range is renamed --intrinsic-energy-range (LOW HIGH, MPa)" in err and len(err.splitlines()) == 1
