"""The benchmarks run and print their figures, not the libraries' notices."""

from __future__ import annotations

import subprocess
import sys

from repo_paths import ROOT


def bench(script: str, *arguments: str) -> subprocess.CompletedProcess:
    """benchmarks/``script`` run with ``arguments`` from the repository, its output captured as text."""
    command = [sys.executable, str(ROOT / "benchmarks" / script), *arguments]
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_bench_fmu_prints_only_its_figures():
    done = bench("bench_fmu.py", "--duration", "0.05", "--repeat", "1")
    assert done.returncode == 0, done.stderr
    header, *figures = done.stdout.splitlines()
    assert header.startswith("DrillString FMU, paper's case")
    assert len(figures) == 5 and all("real-time factor" in line for line in figures), done.stdout
    assert done.stderr == ""


def test_bench_fmu_against_a_revision_prints_both_and_their_ratio():
    done = bench("bench_fmu.py", "--duration", "0.05", "--repeat", "1", "--against", "HEAD")
    assert done.returncode == 0, done.stderr
    figures = done.stdout.splitlines()[1:]
    assert len(figures) == 5 and all("HEAD" in line and "ratio" in line for line in figures), done.stdout


def test_bench_machine_prints_the_limits_and_the_fmu_per_node_update():
    done = bench("bench_machine.py", "--duration", "0.05", "--repeat", "1")
    assert done.returncode == 0, done.stderr
    assert "triad_24 " in done.stdout and "mul_add " in done.stdout, done.stdout
    assert "clock cycles per node update" in done.stdout.splitlines()[-2]


def test_bench_machine_fits_the_step_and_node_costs_and_measures_a_revision_beside():
    done = bench(
        "bench_machine.py", "--duration", "0.05", "--repeat", "1", "--cells-fit", "50", "100", "--against", "HEAD"
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert sum("clock cycles per node update" in line for line in lines) == 2, done.stdout
    assert sum(line.startswith("  fit over 50, 100 cells:") for line in lines) == 2, done.stdout
    assert any(line.startswith("HEAD's FMU with torsion") for line in lines), done.stdout


def test_compare_fmu_prints_each_case_against_a_revision():
    done = bench("compare_fmu.py", "--against", "HEAD", "--duration", "0.05")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 4 and all("bit for bit: " in line and "state at the end: " in line for line in lines), lines


def test_bench_master_runs():
    done = bench("bench_master.py", "--duration", "0.05", "--cells", "50", "--repeat", "1")
    assert done.returncode == 0, done.stderr
    assert "ratio master / bare" in done.stdout.splitlines()[-1]


def test_bench_ssp_runs_the_package_and_prints_its_figures():
    done = bench("bench_ssp.py", "--duration", "1", "--cells", "50", "--repeat", "1")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert "ratio libcosim / master" in lines[2] and "libcosim alone" in lines[2]
    assert lines[-1].startswith("bit estimates")


def test_bench_observer_component_prints_both_ratios():
    done = bench("bench_observer_component.py", "--duration", "1", "--repeat", "1")
    assert done.returncode == 0, done.stderr
    ratios = [line for line in done.stdout.splitlines() if "ratio fmu / python" in line]
    assert len(ratios) == 2, done.stdout


def test_bench_held_inputs_prints_a_line_per_signal():
    done = bench("bench_held_inputs.py", "--duration", "1")
    assert done.returncode == 0, done.stderr
    header, *figures = done.stdout.splitlines()
    assert "held minus interpolated" in header
    assert [line.split(":")[0] for line in figures] == ["bit_force", "bit_velocity", "top_force", "top_velocity"]
    assert all("rms / std" in line for line in figures), done.stdout


def test_bench_cli_prints_each_start_up():
    done = bench("bench_cli.py", "--repeat", "1")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert [line.split("  ")[0] for line in lines[-3:]] == [
        "import cosim.run.simulation",
        "drillcosim simulate (no estimators)",
        "import scipy.signal, sklearn.base",
    ], done.stdout
    assert len(lines) == 13 and all(" s" in line for line in lines), done.stdout


def test_bench_online_prints_each_estimators_cost_a_sample():
    done = bench("bench_online.py", "--samples", "2000", "--repeat", "1")
    assert done.returncode == 0, done.stderr
    figures = done.stdout.splitlines()[1:]
    assert len(figures) == 3 and all(line.endswith("us a sample") for line in figures), done.stdout
