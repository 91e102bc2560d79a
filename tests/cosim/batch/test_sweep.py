"""Sweeps: parallel = serial, kill and resume, failing runs, Dask cluster, sampling plans, checks before runs,
fingerprints and what an output directory may hold."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from cli_harness import in_process
from repo_paths import ROOT

from cosim.batch.executor import Executor
from cosim.batch.sweep import Parameter, Sweep, load_sweep, run_sweep, sweep_record
from cosim.io.output_dir import OutputError
from cosim.scenarios.loader import load_scenario
from cosim.scenarios.schema import SchemaError
from cosim.scenarios.toml_writer import dumps
from scenario_helpers import small_data, small_scenario, write_scenario

#: Columns that differ between identical runs.
TIMING = ("elapsed",)


def write_sweep(tmp_path: Path, body: str, duration: float = 1.0, cells: int = 100) -> Path:
    write_scenario(tmp_path / "base.toml", small_data(duration, cells))
    path = tmp_path / "sweep.toml"
    path.write_text('base = "base.toml"\n' + body)
    return path


GRID = """method = "grid"
store = ["top_force"]
[[parameters]]
name = "rock.intrinsic_energy"
values = [11e6, 57e6, 175e6]
[[parameters]]
name = "bit.friction_weight"
values = [6e4, 8e4]
"""


def rows(path: Path) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in TIMING} for r in pq.read_table(path).to_pylist()]


def failing_row(result) -> dict:
    """Row function failing in the run of bit.zeta = 0.5 (a failure only the run itself finds)."""
    if result.scenario.well.bit.zeta == 0.5:
        raise ValueError("no figures at zeta 0.5")
    return {"zeta_seen": result.scenario.well.bit.zeta}


@pytest.fixture(scope="module")
def serial(tmp_path_factory, fmu_path) -> list[dict]:
    tmp = tmp_path_factory.mktemp("serial")
    return rows(run_sweep(load_sweep(write_sweep(tmp, GRID)), tmp / "out", Executor(1), fmu=fmu_path))


def test_serial_grid_rows(serial):
    assert [r["run_id"] for r in serial] == list(range(6))
    assert [(r["rock.intrinsic_energy"], r["bit.friction_weight"]) for r in serial][:3] == [
        (11e6, 6e4),
        (11e6, 8e4),
        (57e6, 6e4),
    ]
    assert all(r["status"] == "ok" and r["error"] == "" for r in serial)
    assert len(serial[0]["top_force"]) == 1001
    assert serial[0]["rate_of_penetration"] > serial[2]["rate_of_penetration"] > serial[4]["rate_of_penetration"]


def test_a_run_without_estimators_imports_no_estimation_library(fmu_path):
    """A sweep worker's run of a scenario without ``[estimators]`` (a fresh process, as a pool's or Dask's
    worker) imports neither scipy nor scikit-learn: a second or two of every worker's start, which the
    estimators alone need."""
    code = (
        "import json, sys\n"
        "from cosim.batch.sweep import RunTask, canonical_json, run_task\n"
        "from scenario_helpers import small_data\n"
        f"row = run_task(RunTask(0, canonical_json(small_data(0.5, 50)), 'small', {{}}, {str(fmu_path)!r}))\n"
        "print(json.dumps([row['status'], row['error'], sorted(m for m in ('scipy', 'sklearn', 'casadi')"
        " if m in sys.modules)]))\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "tests")])}
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert result.stdout.strip() == '["ok", "", []]', result.stdout + result.stderr


def test_two_workers_give_the_serial_rows(tmp_path, fmu_path, serial):
    sweep = load_sweep(write_sweep(tmp_path, GRID))
    assert rows(run_sweep(sweep, tmp_path / "out", Executor(2), fmu=fmu_path)) == serial


def test_dask_local_cluster_gives_the_serial_rows(tmp_path, fmu_path, serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        executor = Executor(scheduler=c.scheduler_address)
        result = run_sweep(load_sweep(write_sweep(tmp_path, GRID)), tmp_path / "out", executor, fmu=fmu_path)
    assert rows(result) == serial


def test_a_failing_run_is_recorded_and_the_others_finish(tmp_path, fmu_path):
    sweep = Sweep(
        small_scenario(0.5, 50), [Parameter("bit.zeta", values=(0.6, 0.5, 0.7))], row_function=f"{__name__}:failing_row"
    )
    result = pq.read_table(run_sweep(sweep, tmp_path / "out", Executor(1), fmu=fmu_path)).to_pylist()
    assert [r["status"] for r in result] == ["ok", "error", "ok"]
    assert result[1]["error"] == "ValueError: no figures at zeta 0.5"
    assert [r["zeta_seen"] for r in result] == [0.6, None, 0.7]
    assert all(r["rate_of_penetration"] > 0 for r in result)  # the simulation itself ran in every run


def test_killed_sweep_resumes_to_the_full_duplicate_free_set(tmp_path, fmu_path):
    n_runs = 12
    body = (
        f'method = "lhs"\nsamples = {n_runs}\nseed = 3\n[[parameters]]\nname = "rock.intrinsic_energy"\n'
        "low = 11e6\nhigh = 175e6\n"
    )
    sweep = write_sweep(tmp_path, body, duration=5.0, cells=500)
    out = tmp_path / "out"
    # TMPDIR: the killed process cannot remove its extracted FMU; let it leave it here
    env = {**os.environ, "PYTHONPATH": str(ROOT), "TMPDIR": str(tmp_path)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "cosim", "sweep", str(sweep), "-o", str(out), "--workers", "1"],
        cwd=ROOT,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while len(list((out / "runs").glob("run-*.parquet"))) < 3 and time.monotonic() < deadline:
            if proc.poll() is not None:
                break
            time.sleep(0.005)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    finished = len(list((out / "runs").glob("run-*.parquet")))
    assert 3 <= finished < n_runs, "the sweep was not interrupted midway"
    assert not (out / "results.parquet").exists()
    seen = []
    result = rows(run_sweep(load_sweep(sweep), out, Executor(1), resume=True, fmu=fmu_path, on_row=seen.append))
    assert len(seen) == n_runs - finished
    assert [r["run_id"] for r in result] == list(range(n_runs))
    fresh = rows(run_sweep(load_sweep(sweep), tmp_path / "fresh", Executor(1), fmu=fmu_path))
    assert result == fresh


def test_rerun_without_resume_is_refused_and_overwrite_starts_again(tmp_path, fmu_path):
    sweep = load_sweep(write_sweep(tmp_path, 'method = "grid"\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.6]\n'))
    run_sweep(sweep, tmp_path / "out", Executor(1), fmu=fmu_path)
    with pytest.raises(OutputError, match=r"holds this sweep \(1 of 1 runs done\); use --resume"):
        run_sweep(sweep, tmp_path / "out", Executor(1), fmu=fmu_path)
    seen = []
    run_sweep(sweep, tmp_path / "out", Executor(1), resume=True, fmu=fmu_path, on_row=seen.append)
    assert seen == []  # nothing left to run
    run_sweep(sweep, tmp_path / "out", Executor(1), overwrite=True, fmu=fmu_path, on_row=seen.append)
    assert len(seen) == 1


def test_resume_or_overwrite_of_another_sweep(tmp_path, fmu_path):
    """resume continues only the same sweep; with overwrite too, another sweep's runs are replaced."""
    base = small_scenario(0.5, 50)
    first = Sweep(base, [Parameter("bit.zeta", values=(0.5, 0.6))])
    run_sweep(first, tmp_path / "out", Executor(1), fmu=fmu_path)
    other = Sweep(base, [Parameter("bit.zeta", values=(0.5, 0.7))])
    with pytest.raises(
        OutputError,
        match=r"another sweep \(the runs: run 1 was \{'bit.zeta': 0.6\}, now "
        r"\{'bit.zeta': 0.7\}\); use another directory, or --overwrite",
    ):
        run_sweep(other, tmp_path / "out", Executor(1), resume=True, fmu=fmu_path)
    result = rows(run_sweep(other, tmp_path / "out", Executor(1), resume=True, overwrite=True, fmu=fmu_path))
    assert [r["bit.zeta"] for r in result] == [0.5, 0.7]


def test_a_directory_with_other_results_is_refused(tmp_path, fmu_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "results.parquet").write_bytes(b"someone's results")
    sweep = Sweep(small_scenario(0.5, 50), [Parameter("bit.zeta", values=(0.6,))])
    with pytest.raises(OutputError, match=r"earlier results without a readable sweep.json \(results.parquet\)"):
        run_sweep(sweep, tmp_path / "out", Executor(1), resume=True, fmu=fmu_path)
    assert (tmp_path / "out" / "results.parquet").read_bytes() == b"someone's results"


def test_a_bad_output_path_is_one_line_before_any_run(tmp_path):
    write_sweep(tmp_path, 'method = "grid"\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.6]\n')
    (tmp_path / "file").write_text("")
    code, _, err = in_process("sweep", "sweep.toml", "-o", "file/out", "--workers", "1", cwd=tmp_path)
    assert code == 1 and err.strip().splitlines() == [
        "drillcosim: error: file/out: cannot write results there: a part of the path is a file, not a directory"
    ]


def test_sweep_built_in_python_is_the_files_sweep(tmp_path, fmu_path):
    from_file = load_sweep(
        write_sweep(
            tmp_path,
            'method = "lhs"\nsamples = 5\nseed = 2\n[[parameters]]\nname = "bit.zeta"\nlow = 0.4\nhigh = 0.8\n',
        )
    )
    in_python = Sweep(small_scenario(1.0, 100), [Parameter("bit.zeta", low=0.4, high=0.8)], "lhs", samples=5, seed=2)
    assert in_python.plan() == from_file.plan()
    assert sweep_record(in_python, fmu_path)["fingerprint"] == sweep_record(from_file, fmu_path)["fingerprint"]
    other_well = Sweep(small_scenario(1.0, 100, {"bha.mass": 40e3}), in_python.parameters, "lhs", samples=5, seed=2)
    assert sweep_record(other_well, fmu_path)["fingerprint"] != sweep_record(in_python, fmu_path)["fingerprint"]


@pytest.mark.parametrize(
    ("parameter", "message"),
    [
        (
            Parameter("rock.intrinsic_enrgy", values=(11e6,)),
            r"run 0 \(rock.intrinsic_enrgy = 11000000.0\): .*"
            r"unknown key 'intrinsic_enrgy'",
        ),
        (
            Parameter("simulation.cells", values=(50, 5, 60)),
            r"run 1 \(simulation.cells = 5\): .*cells = 5 is out of range",
        ),
        (Parameter("string.sections.3.length", values=(10.0,)), r"no element '3' in 'string.sections'"),
    ],
)
def test_every_planned_run_is_checked_when_the_sweep_is_made(parameter, message):
    with pytest.raises(SchemaError, match=message):
        Sweep(load_scenario(), [parameter])


def test_the_base_is_a_scenario_object():
    with pytest.raises(TypeError, match=r"base = 'default': allowed a Scenario \(e.g. load_scenario\(path\)\)"):
        Sweep("default", [Parameter("bit.zeta", values=(0.6,))])


def test_random_and_lhs_plans_are_seeded_and_in_range(tmp_path):
    for method in ("random", "lhs"):
        body = (
            f'method = "{method}"\nsamples = 50\nseed = 7\n[[parameters]]\nname = "bit.friction_weight"\n'
            'low = 5e4\nhigh = 9e4\n[[parameters]]\nname = "simulation.cells"\nlow = 50\nhigh = 500\n'
            'integer = true\nscale = "log"\n'
        )
        plan = load_sweep(write_sweep(tmp_path, body)).plan()
        assert plan == load_sweep(tmp_path / "sweep.toml").plan()
        assert all(5e4 <= p["bit.friction_weight"] <= 9e4 and 50 <= p["simulation.cells"] <= 500 for p in plan)
        assert all(isinstance(p["simulation.cells"], int) for p in plan)
    strata = sorted(int((p["bit.friction_weight"] - 5e4) / 4e4 * 50) for p in plan)
    assert strata == list(range(50))  # Latin hypercube: one sample per stratum


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('method = "grid"\n[[parameters]]\nname = "bit.zeta"\nlow = 0.1\nhigh = 1.0\n', "missing key 'values'"),
        ('method = "lhs"\n[[parameters]]\nname = "bit.zeta"\nlow = 0.1\nhigh = 1.0\n', "missing key 'samples'"),
        ('method = "sobol"\n[[parameters]]\nname = "bit.zeta"\nvalues = [1.0]\n', "method = 'sobol' is not allowed"),
        (
            'method = "grid"\nrow_function = "cosim.batch.sweep:nothing"\n[[parameters]]\nname = "bit.zeta"\n'
            "values = [1.0]\n",
            "row_function = 'cosim.batch.sweep:nothing': no such function",
        ),
        (
            'method = "grid"\n[[parameters]]\nname = "bit.zeta"\nvalues = [1.0]\n[[parameters]]\nname = "bit.zeta"\n'
            "values = [2.0]\n",
            "parameter 'bit.zeta' is given 2 times",
        ),
        ('method = "grid"\nworkers = 3\n[[parameters]]\nname = "bit.zeta"\nvalues = [1.0]\n', "unknown key 'workers'"),
        (
            'method = "grid"\nsamples = 50\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.6]\n',
            'sweep: samples = 50 is not used by method "grid": allowed with method "random" or "lhs"',
        ),
        (
            'method = "grid"\nseed = 3\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.6]\n',
            'sweep: seed = 3 is not used by method "grid"',
        ),
        (
            'method = "grid"\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.6]\nlow = 5.0\nhigh = 1.0\n',
            "parameter 'bit.zeta' low = 5.0 is not used by method \"grid\"",
        ),
        (
            'method = "grid"\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.6]\ninteger = true\n',
            "parameter 'bit.zeta' integer = True is not used by method \"grid\"",
        ),
        (
            'method = "lhs"\nsamples = 5\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.6]\nlow = 0.1\nhigh = 1.0\n',
            'parameter \'bit.zeta\' values = \\[0.6\\] is not used by method "lhs": allowed with method "grid"',
        ),
        (
            'method = "random"\nsamples = 5\n[[parameters]]\nname = "bit.zeta"\nlow = 5.0\nhigh = 1.0\n',
            "low = 5.0, high = 1.0: allowed low < high",
        ),
        (
            'method = "grid"\nstore = ["top_forse"]\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.6]\n',
            "store = 'top_forse': no such signal: allowed t, top_force, ",
        ),
    ],
)
def test_bad_sweep_files(tmp_path, body, message):
    with pytest.raises(SchemaError, match=message):
        load_sweep(write_sweep(tmp_path, body))


def test_misspelled_parameter_is_an_error_before_any_run(tmp_path):
    body = 'method = "grid"\n[[parameters]]\nname = "rock.intrinsic_enrgy"\nvalues = [11e6, 57e6]\n'
    write_sweep(tmp_path, body)
    code, out, err = in_process("sweep", "sweep.toml", "-o", "out", "--workers", "1", cwd=tmp_path)
    assert code == 1 and len(err.strip().splitlines()) == 1, err
    assert "unknown key 'intrinsic_enrgy'" in err and "rock.intrinsic_enrgy" in err
    assert not (tmp_path / "out" / "runs").exists()


def test_resume_after_the_base_scenario_changed_is_refused(tmp_path):
    write_sweep(tmp_path, 'method = "grid"\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.5, 0.6]\n', 0.5, 50)
    assert in_process("sweep", "sweep.toml", "-o", "out", "--workers", "1", cwd=tmp_path).returncode == 0
    write_scenario(tmp_path / "base.toml", small_data(0.5, 50, {"bit.friction_weight": 80e3}))
    code, _, err = in_process("sweep", "sweep.toml", "-o", "out", "--workers", "1", "--resume", cwd=tmp_path)
    assert code == 1 and len(err.strip().splitlines()) == 1, err
    assert "bit.friction_weight" in err and "71280.0 -> 80000.0" in err and "--overwrite" in err


def test_a_run_whose_bit_pulls_on_the_rock_is_flagged(tmp_path, fmu_path):
    """The axial model has no lift-off: a run driven to a negative bit velocity keeps its figures with
    status "lift_off" and the warning; the gentle run beside it stays "ok"."""
    sweep = Sweep(small_scenario(2.0, 100), [Parameter("input.amplitude", values=(1000.0, 60000.0))])
    result = pq.read_table(run_sweep(sweep, tmp_path / "out", Executor(1), fmu=fmu_path)).to_pylist()
    assert [r["status"] for r in result] == ["ok", "lift_off"]
    assert result[0]["error"] == "" and "pulls on the rock" in result[1]["error"]
    assert result[1]["bit_lift_off"] and result[1]["weight_on_bit_min"] < 0.0


def documented_sweep() -> dict:
    """The sweep file of docs/scenarios.md ("Sweep files")."""
    text = (ROOT / "docs" / "scenarios.md").read_text()
    block = text[text.index("## Sweep files") :].split("```toml\n", 1)[1].split("```", 1)[0]
    return tomllib.loads(block)


def test_the_documented_sweep_runs_and_each_run_drills_its_rock(tmp_path, monkeypatch, fmu_path):
    from cosim.cli import main

    document = documented_sweep()
    (tmp_path / "sweep.toml").write_text(dumps(document))
    sweep = load_sweep(tmp_path / "sweep.toml")
    assert not sweep.base.rock_changes and [p.name for p in sweep.parameters] == ["rock.intrinsic_energy"]
    document["samples"] = 2  # shortened: 2 runs of 2 s at 100 cells, no estimators
    document["set"] |= {"simulation.duration": 2.0, "simulation.cells": 100, "estimators": {}}
    (tmp_path / "short.toml").write_text(dumps(document))
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "short.toml", "-o", "out", "--workers", "1"]) == 0
    table = pq.read_table(tmp_path / "out" / "results.parquet").to_pydict()
    assert table["status"] == ["ok", "ok"] and all(len(f) == 2001 for f in table["top_force"])
    slow, fast = sorted(zip(table["rock.intrinsic_energy"], table["rate_of_penetration"]), reverse=True)
    assert slow[1] < fast[1]  # the harder rock drills slower: each run drills the rock it is labelled with


def test_a_sweep_of_the_initial_rock_over_a_base_with_formation_changes_is_refused(tmp_path):
    message = (
        r"sweep: parameter 'rock.intrinsic_energy' varies the rock the runs start in, but the base scenario "
        r"changes it \(\[\[rock.changes\]\]: 1, the first at 20 s to sandstone\).*rock.changes"
    )
    with pytest.raises(SchemaError, match=message):
        Sweep(load_scenario(), [Parameter("rock.intrinsic_energy", values=(11e6, 175e6))])
    document = documented_sweep()
    del document["set"]
    (tmp_path / "sweep.toml").write_text(dumps(document))
    with pytest.raises(SchemaError, match=message):
        load_sweep(tmp_path / "sweep.toml")
    assert Sweep(load_scenario(), [Parameter("rock.changes.1.intrinsic_energy", values=(11e6, 175e6))]).plan()
