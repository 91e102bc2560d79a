"""The benchmarks run and print their figures, not the libraries' notices."""

from __future__ import annotations

import subprocess
import sys

from repo_paths import ROOT


def test_bench_fmu_prints_only_its_figures():
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "bench_fmu.py"), "--duration", "0.05", "--repeat", "1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    header, *figures = done.stdout.splitlines()
    assert header.startswith("DrillString FMU, paper's case")
    assert len(figures) == 5 and all("real-time factor" in line for line in figures), done.stdout
    assert done.stderr == ""


def test_bench_master_runs():
    done = subprocess.run(
        [
            sys.executable,
            str(ROOT / "benchmarks" / "bench_master.py"),
            "--duration",
            "0.05",
            "--cells",
            "50",
            "--repeat",
            "1",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert "ratio master / bare" in done.stdout.splitlines()[-1]


def test_bench_ssp_runs_the_package_and_prints_its_figures():
    done = subprocess.run(
        [
            sys.executable,
            str(ROOT / "benchmarks" / "bench_ssp.py"),
            "--duration",
            "1",
            "--cells",
            "50",
            "--repeat",
            "1",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert "ratio libcosim / master" in lines[2] and "libcosim alone" in lines[2]
    assert lines[-1].startswith("bit estimates")
