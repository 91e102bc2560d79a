"""The drillcosim command line, end to end: each command once in a subprocess, as a user runs it; the
one-line errors in this process (``in_process``, tests/cli_harness.py)."""

from __future__ import annotations

import json

import pyarrow.parquet as pq
import pytest
from cli_harness import drillcosim, in_process

from cosim.run.report import RUN_FILES, TRACKER_FILES
from cosim.scenarios.loader import load_scenario
from scenario_helpers import small_data, write_scenario


def test_run_without_arguments_writes_every_promised_file(tmp_path):
    """The main job: the paper's case through a drilling break, with its estimators; the results file is a
    measurement file that reconstruct and estimate read."""
    out = tmp_path / "run"
    result = drillcosim("run", "-o", str(out))
    assert result.returncode == 0, result.stderr
    for name in (*RUN_FILES, *TRACKER_FILES):
        assert (out / name).stat().st_size > 0, name
    table = pq.read_table(out / "results.parquet")
    assert table.num_rows == 60001
    assert table.schema.field("bit_velocity").metadata[b"unit"] == b"m/s"
    assert table.schema.field("intrinsic_energy_estimate").metadata[b"unit"] == b"Pa"
    assert {
        "top_force_true",
        "top_velocity_true",
        "weight_on_bit",
        "bit_force_estimate",
        "bit_velocity_estimate",
        "intrinsic_energy_estimate",
    } <= set(table.column_names)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["bit_drilling"]["value"] is True
    assert summary["rate_of_penetration"]["unit"] == "m/s"
    for key, unit in (
        ("intrinsic_energy_estimate", "Pa"),
        ("intrinsic_energy_estimate_before_changes", "Pa"),
        ("bit_force_q_ac", "dB"),
        ("bit_velocity_q_ac", "dB"),
        ("record_bit_force_q_ac", "dB"),
    ):
        assert summary[key]["unit"] == unit, key
    assert len(summary["intrinsic_energy_estimate_before_changes"]["value"]) == 1
    assert load_scenario(out / "scenario.toml").data == load_scenario().data
    header = (out / "results.csv").read_text().split("\n", 1)[0]
    assert header.startswith("t,top_force,top_velocity,bit_force,bit_velocity,")
    reconstructed = drillcosim("reconstruct", "default", str(out / "results.csv"), "-o", str(tmp_path / "bit.csv"))
    assert reconstructed.returncode == 0 and "bit_force: Q =" in reconstructed.stdout, reconstructed.stderr
    estimated = drillcosim("estimate", "direct", "default", str(out / "results.csv"), "--json")
    assert estimated.returncode == 0, estimated.stderr
    # the same command again, in this process (its start in a subprocess is the first run's)
    again = in_process("run", "-o", str(out), "--set", "simulation.duration=1.0")
    assert again.returncode == 1 and "holds earlier results" in again.stderr
    assert pq.read_table(out / "results.parquet").num_rows == 60001  # nothing overwritten
    assert in_process("run", "-o", str(out), "--overwrite", "--set", "simulation.duration=1.0").returncode == 0
    assert pq.read_table(out / "results.parquet").num_rows == 1001  # replaced


def test_a_warning_reaches_the_user_once_as_one_line(tmp_path):
    """The default scenario shortened before its formation change (at 20 s): the run goes on, and the loader's
    warning (it is loaded more than once) is printed once, on one line, without a source location."""
    shortened = ("--set", "simulation.duration=0.2", "--set", "simulation.cells=50", "--set", "estimators={}")
    result = in_process("run", "-o", str(tmp_path / "out"), *shortened)
    assert result.returncode == 0, result.stderr
    warned = [line for line in result.stderr.splitlines() if "warning" in line]
    assert warned == [
        "drillcosim: warning: default scenario: [[rock.changes]] #1: time = 20.0 s is after the run's end, 0.2 s "
        "([simulation] start_time 0.0 s + duration 0.2 s): the run does not drill it (lengthen the run to drill it; "
        "rock.changes = [] leaves the changes out)"
    ]


def test_simulate_writes_the_measurement_file(tmp_path):
    scenario = write_scenario(tmp_path / "s.toml", small_data(duration=2.0, cells=100))
    result = drillcosim("simulate", str(scenario), "-o", str(tmp_path / "m.csv"), "--set", "simulation.duration=1.0")
    assert result.returncode == 0, result.stderr
    lines = (tmp_path / "m.csv").read_text().splitlines()
    assert lines[0] == "t,top_force,top_velocity,bit_force,bit_velocity"
    assert len(lines) == 1 + 1001
    assert [float(x) for x in lines[2].split(",")][0] == 0.001


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("run", "missing.toml"), "missing.toml: cannot read scenario"),
        (("simulate", "BAD", "-o", "x.csv"), "unknown key 'celss'"),
        (("sweep", "missing-sweep.toml"), "cannot read sweep file"),
        (("fmu", "validate", "not-an.fmu"), "not-an.fmu"),
        (("sweep",), "the following arguments are required: sweep"),
        (("sweep", "x.toml", "--workers", "0"), "--workers = 0: allowed >= 1"),
        (("launch",), "invalid choice: 'launch'"),
        (("run", "--set", "bit.zeta"), "--set bit.zeta: expected PATH=VALUE"),
    ],
)
def test_bad_input_gives_one_line_and_a_nonzero_exit(tmp_path, args, fragment):
    data = small_data()
    data["simulation"]["celss"] = 1
    write_scenario(tmp_path / "BAD", data)
    result = in_process(*args, cwd=tmp_path)
    assert result.returncode != 0
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and fragment in result.stderr


def test_fmu_build_and_validate(tmp_path):
    built = drillcosim("fmu", "build", "-o", str(tmp_path / "D.fmu"))
    assert built.returncode == 0, built.stderr
    assert (tmp_path / "D.fmu").is_file()
    validated = drillcosim("fmu", "validate", str(tmp_path / "D.fmu"))
    assert validated.returncode == 0 and "ok" in validated.stdout


def test_sweep_command(tmp_path):
    write_scenario(tmp_path / "base.toml", small_data(duration=0.5, cells=50))
    (tmp_path / "sweep.toml").write_text(
        'base = "base.toml"\nmethod = "grid"\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.5, 0.6]\n'
    )
    result = drillcosim("sweep", "sweep.toml", "-o", "out", "--workers", "1", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "2 runs, 0 failed" in result.stdout
    assert pq.read_table(tmp_path / "out" / "results.parquet").num_rows == 2


@pytest.mark.parametrize(
    "words",
    [
        [],
        ["run"],
        ["reconstruct"],
        ["estimate"],
        ["train-ml"],
        ["study"],
        ["study", "rock-table"],
        ["study", "noise-sensitivity"],
    ],
)
def test_help_imports_no_numerical_library(words):
    """``--help`` builds the parser of the named subcommand only and imports none of the numerical
    libraries (their import is most of a second: benchmarks/bench_cli.py measures the start-up)."""
    import subprocess
    import sys

    code = (
        "import sys, contextlib, io\n"
        "from cosim.cli import parser\n"
        f"with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()):\n"
        f"    parser({words!r}).parse_args({[*words, '--help']!r})\n"
        "print(sorted(m for m in ('numpy', 'scipy', 'sklearn', 'casadi', 'fmpy', 'pyarrow', 'matplotlib')"
        " if m in sys.modules))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]", result.stdout


def test_simulate_without_estimators_imports_no_estimation_nor_plotting_library(tmp_path):
    """``drillcosim simulate`` of a scenario without ``[estimators]`` and without an SWD record (a fresh process)
    imports neither scipy, scikit-learn, CasADi nor matplotlib: they took 2 of its 2.5 s."""
    import subprocess
    import sys

    scenario = write_scenario(tmp_path / "s.toml", small_data(0.5, 50))
    code = (
        "import sys\n"
        "from cosim.cli import main\n"
        f"code = main(['simulate', {str(scenario)!r}, '-o', {str(tmp_path / 'm.csv')!r}])\n"
        "print(code, sorted(m for m in ('scipy', 'sklearn', 'casadi', 'matplotlib') if m in sys.modules))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip().splitlines()[-1] == "0 []", result.stdout + result.stderr
    assert (tmp_path / "m.csv").stat().st_size > 0


@pytest.mark.parametrize("command", ["run", "simulate", "sweep", "reconstruct", "estimate", "train-ml", "study", "fmu"])
def test_every_command_starts_as_a_console_command(command):
    """Each command's front door in a subprocess (the commands that take long run end to end above; the rest of
    their tests run in this process)."""
    result = drillcosim(command, "--help")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith(f"usage: drillcosim {command}")


@pytest.mark.parametrize("command", [("simulate",), ("reconstruct",), ("estimate", "direct"), ("estimate", "swd")])
def test_the_help_of_what_reads_or_writes_a_measurement_file_lists_its_torsion_columns(command):
    from cosim.cli.reconstruction_options import MEASUREMENT_COLUMNS

    result = in_process(*command, "-h")
    text = "".join(result.stdout.split())  # argparse wraps the column list anywhere
    assert result.returncode == 0 and MEASUREMENT_COLUMNS in text
    assert "top_torque,top_angular_velocity" in MEASUREMENT_COLUMNS and "bit_torque,bit_angular_velocity" in text
