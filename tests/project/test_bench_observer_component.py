"""benchmarks/bench_observer_component.py runs and prints both ratios fmu / python (its own file: the other
benchmarks' tests are in test_benchmarks.py)."""

from __future__ import annotations

import subprocess
import sys

from repo_paths import ROOT


def test_bench_observer_component_prints_both_ratios():
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "bench_observer_component.py"), "--duration", "1", "--repeat", "1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    ratios = [line for line in done.stdout.splitlines() if "ratio fmu / python" in line]
    assert len(ratios) == 2, done.stdout
